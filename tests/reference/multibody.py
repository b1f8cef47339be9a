"""Random kinematic trees as URDF files, and Pinocchio's rigid-body dynamics on them.

SYNTHETIC models. numpy.random.default_rng(8) builds seven URDF trees (m0..m6, in that order),
then draws four states per model (m0's first), Pinocchio parses them (pin.buildModelFromUrdf; m4 and m6 with
pin.JointModelFreeFlyer() as root joint) and computes, for each state (q, v, tau, a):

* "aba":   pin.aba(model, data, q, v, tau), the forward dynamics (joint accelerations);
* "rnea":  pin.rnea(model, data, q, v, a), the inverse dynamics (joint efforts), gravity included;
* "crba":  pin.crba(model, data, q), the joint-space mass matrix, lower triangle filled as
           np.triu(M) + np.triu(M, 1).T, row-major nv*nv;
* after pin.forwardKinematics(model, data, q, v, a), for each joint i >= 1 (Pinocchio order):
  "oMi"     data.oMi[i], 12 numbers: rotation row-major (9), then translation (3), i.e. the joint
            frame in the world (x_world = R x_local + t);
  "v_local" data.v[i].vector, the body's spatial velocity in the joint's local frame,
            [linear, angular]; linear is the velocity of the point at the joint frame origin;
  "a_local" data.a[i].vector, the body's SPATIAL acceleration in the local frame, [linear,
            angular], gravity NOT included. Its linear part is not the classical acceleration of
            the joint origin: classical = a.linear + v.angular x v.linear (local coordinates);
* "f_local": after pin.rnea, data.f[i].vector, [force, moment]: the spatial force that the parent
            exerts on body i through joint i (equivalently: the net wrench needed to move the whole
            subtree rooted at i, gravity included), expressed in joint i's local frame with the
            moment taken about joint i's frame origin. The joint effort is its projection on the
            motion subspace: tau[idx_v(i)] = S_i^T f[i] (revolute: axis . moment; prismatic:
            axis . force; free flyer: tau[0:6] = f[1] exactly);
* "jacobian_last": pin.computeJointJacobians(model, data, q), then pin.getJointJacobian(model,
            data, model.njoints - 1, pin.LOCAL_WORLD_ALIGNED): 6 x nv, row-major. Rows 0-2 give
            the world-frame velocity of the last joint's frame origin, rows 3-5 its world-frame
            angular velocity ("jacobian_joint" names that joint).

Writes tests/reference/fixtures/multibody/<name>.urdf and <name>.json for m0..m6. Run from the
repository root:

    python3 tests/reference/multibody.py

Needs pin==4.1.0 (Pinocchio) and numpy (see requirements.txt); about 2 s.

The models
* m0: 5 DoF serial chain, revolute joints with random unit axes (JointModelRevoluteUnaligned).
* m1: 12 DoF "pelvis with two legs": root link pelvis, two 6-joint chains r_* and l_*
      (revolute random axes and prismatic random axes). The right leg is written first in the file.
* m2: 20 DoF random tree (each link attached to a random earlier link), revolute and prismatic
      joints with random axes, plus 3 fixed joints, none on the root link (two of them in
      series, with a moving joint below them).
* m3: 30 DoF random tree, revolute and prismatic, random axes.
* m4: free-flyer root + 6 revolute joints in a chain: nv = 12, nq = 13.
* m5: 8 DoF chain of revolute joints with axes exactly +x, +y or +z (JointModelRX/RY/RZ).
* m6: free-flyer root + 10-joint random tree (revolute and prismatic): nv = 16, nq = 17.
In the random trees joint names are "j<NN>_<child link>" with NN a random permutation, and links
and joints are written to the file in a random order, so neither the file order nor the creation
order is Pinocchio's order. No continuous joints: Pinocchio parses a URDF "continuous" joint as
JointModelRUBX/RUBY/RUBZ or JointModelRevoluteUnboundedUnaligned, with nq = 2 (q = [cos, sin])
and nv = 1, so q would no longer be one number per DoF.
Link inertials: mass uniform in [0.3, 8] kg; <inertial><origin xyz> the COM, uniform in a 0.2 m
ball; principal moments 0.2 (b+c, a+c, a+b) kg m^2 with a, b, c uniform in [0.01, 0.5] (the
triangle inequality holds); about half the links (chosen at random) write them as ixx, iyy, izz
with a random <origin rpy>, the others as the full tensor R diag R^T (ixy, ixz, iyz non-zero)
with rpy = 0.
Joint <origin>: xyz uniform in a 0.5 m ball, rpy uniform in [-pi, pi]^3. Limits: +-1000 (rad or
m), effort and velocity 1e6; Pinocchio's algorithms never clamp anyway.

States: q uniform in [-pi, pi] per revolute joint, [-0.5, 0.5] per prismatic joint; the free
flyer's translation uniform in [-1, 1]^3 and a random unit quaternion (normalised N(0,1)^4) in
Pinocchio's order (x, y, z, w); v ~ N(0, 1), tau ~ N(0, 5^2) (sd 5), a ~ N(0, 1). Gravity is
Pinocchio's default, model.gravity.linear = (0, 0, -9.81) ("gravity" in the JSON).

How Pinocchio 4.1.0 reads a URDF (checked on these files and on small probes while writing this):
* Joint order: a depth-first, pre-order walk of the link tree from the root link; the children
  of a link are visited in lexicographic (byte-wise std::string) order of their JOINT names
  (urdfdom keeps joints in a std::map keyed by name), not in the order joints or links appear in
  the file and not by child-link name. A fixed joint takes part in that walk (its child's subtree
  is visited where its name sorts) but makes no Pinocchio joint. idx_q/idx_v follow that order.
  Joint i's name is the URDF joint's name; its body is the joint's child link, and the joint
  frame is the child link's frame.
* Axes: only an axis written exactly as (1 0 0), (0 1 0) or (0 0 1) becomes RX/RY/RZ (PX/PY/PZ
  for prismatic); anything else, (-1 0 0) or (0 2 0) included, becomes the Unaligned joint with
  the axis normalised.
* Fixed joints: no joint is made. The child link's inertia, moved into the parent's frame
  through the fixed joint's origin, is added to the parent body's inertia (model.inertias of the
  nearest moving ancestor joint), a FIXED_JOINT frame and a BODY frame are added, and the
  children of the fixed child get the fixed joint's placement composed into their
  jointPlacements. Two fixed joints in series compose.
* Root link inertia: fixed base (no root joint) -> the root link is fixed to the universe and its
  inertia goes to model.inertias[0], which no algorithm uses (it does not move); it is recorded
  as "universe_inertia". With the free-flyer root joint ("root_joint", joint 1) the root link is
  the free flyer's body and its inertia is model.inertias[1].
* Poses: urdfdom turns <origin rpy> into a quaternion (R = Rz(yaw) Ry(pitch) Rx(roll)), Pinocchio
  turns that back into a matrix: equal to the direct product to ~1e-16.
* Inertias: Pinocchio stores each body as mass, lever (COM in the joint frame) and the rotational
  inertia about the COM in the joint frame, I = R_origin I_urdf R_origin^T ("inertias").
Free flyer (JointModelFreeFlyer, nq = 7, nv = 6): q = [x, y, z, qx, qy, qz, qw], where (x, y, z)
is the position of the body frame's origin in the WORLD frame and the unit quaternion its
orientation (oMi[1] = (R(quat), (x, y, z)) exactly); v = [linear, angular] is the body's spatial
velocity in its LOCAL frame (data.v[1] == v[0:6]): linear = velocity of the body origin in body
coordinates, angular = body angular velocity in body coordinates; a[0:6] is likewise the local
spatial acceleration (not the classical one) and tau[0:6] the local wrench [force, moment about
the body origin] (== f_local[0]).

Extra fields per model: "joint_axes" (unit axis in the joint frame; null for the free flyer),
"joint_placements" (model.jointPlacements[i], the joint frame in its parent joint's frame,
12 numbers as oMi), "inertias" (model.inertias[i]: mass, lever, inertia about the COM row-major),
"universe_inertia", "fixed_frames" (FIXED_JOINT frames: name, parent joint, placement in it).
"self_check" holds the maxima of what is asserted: rnea(aba(tau)) = tau; crba @ a + nle = rnea;
solve(crba, tau - nle) = aba; S^T f_local = rnea; J v = the last frame's world velocity; the
free-flyer conventions above; and an independent numpy Newton-Euler recursion over the URDF as
written (world frame, classical accelerations, fixed links kept as separate rigid bodies, not
merged), which must give Pinocchio's oMi, v_local, a_local, f_local and rnea.
"""
import json
import math
import pathlib

import numpy as np
import pinocchio as pin

HERE = pathlib.Path(__file__).resolve().parent
OUT = HERE / "fixtures" / "multibody"
SEED = 8
N_STATES = 4
LIMIT = 1000.0
TOL = 1e-9  # relative to max(1, magnitude) for the self-checks

rng = np.random.default_rng(SEED)


# ---------------------------------------------------------------- small rotation helpers
def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_matrix(rpy):
    return rot_z(rpy[2]) @ rot_y(rpy[1]) @ rot_x(rpy[0])


def axis_angle(u, t):
    k = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    return np.eye(3) + math.sin(t) * k + (1.0 - math.cos(t)) * (k @ k)


def quat_matrix(x, y, z, w):
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def f(x):
    return repr(float(x))


def fv(v):
    return " ".join(f(x) for x in v)


# ---------------------------------------------------------------- random model pieces
def random_unit():
    u = rng.standard_normal(3)
    return u / np.linalg.norm(u)


def random_in_ball(radius):
    return random_unit() * radius * rng.uniform() ** (1.0 / 3.0)


def random_rpy():
    return rng.uniform(-math.pi, math.pi, 3)


def random_inertial():
    mass = rng.uniform(0.3, 8.0)
    com = random_in_ball(0.2)
    a, b, c = rng.uniform(0.01, 0.5, 3)
    principal = 0.2 * np.array([b + c, a + c, a + b])
    rpy = random_rpy()
    if rng.uniform() < 0.5:  # diagonal tensor in a rotated inertial frame
        tensor, origin_rpy = np.diag(principal), rpy
    else:  # full tensor, rpy = 0
        r = rpy_matrix(rpy)
        tensor, origin_rpy = r @ np.diag(principal) @ r.T, np.zeros(3)
    return {"mass": mass, "com": com, "rpy": origin_rpy, "tensor": tensor}


def random_origin():
    return {"xyz": random_in_ball(0.5), "rpy": random_rpy()}


def joint(name, jtype, parent, child, axis=None):
    j = {"name": name, "type": jtype, "parent": parent, "child": child}
    j.update(random_origin())
    if jtype != "fixed":
        j["axis"] = random_unit() if axis is None else np.array(axis, dtype=float)
    return j


def new_link(name):
    return {"name": name, "inertial": random_inertial()}


def chain(prefix, root, types, axes=None):
    links, joints, parent = [], [], root
    for k, t in enumerate(types):
        child = f"{prefix}link{k + 1}"
        links.append(new_link(child))
        joints.append(joint(f"{prefix}joint{k + 1}", t, parent, child, None if axes is None else axes[k]))
        parent = child
    return links, joints


def random_tree(n, types, fixed=()):
    """n links below root link b00; link k hangs on a random earlier link. `fixed`: indices
    (1..n) whose joint is fixed; fixed[0] and fixed[2] hang on a random non-root link, fixed[1]
    on fixed[0], and the link after fixed[1] on fixed[1]."""
    parents = [None] + [int(rng.integers(0, k)) for k in range(1, n + 1)]
    if fixed:  # none on the root link (that would fix it to the universe), two in series
        parents[fixed[0]] = int(rng.integers(1, fixed[0]))
        parents[fixed[2]] = int(rng.integers(1, fixed[2]))
        parents[fixed[1]] = fixed[0]
        parents[fixed[1] + 1] = fixed[1]
    perm = rng.permutation(n) + 1
    links = [new_link("b00")]
    joints = []
    it = iter(types)
    for k in range(1, n + 1):
        child = f"b{k:02d}"
        links.append(new_link(child))
        t = "fixed" if k in fixed else next(it)
        joints.append(joint(f"j{perm[k - 1]:02d}_{child}", t, f"b{parents[k]:02d}", child))
    order_l = rng.permutation(len(links))
    order_j = rng.permutation(len(joints))
    return [links[i] for i in order_l], [joints[i] for i in order_j]


def mixed_types(n, p_prismatic=0.3):
    return ["prismatic" if rng.uniform() < p_prismatic else "revolute" for _ in range(n)]


def build_models():
    models = {}
    # m0: 5 DoF serial chain, random axes.
    links, joints = chain("", "base", ["revolute"] * 5)
    models["m0"] = {"root": "base", "links": [new_link("base")] + links, "joints": joints, "free_flyer": False}
    # m1: pelvis with two 6-joint legs (right leg written first; Pinocchio puts l_* first).
    pelvis = new_link("pelvis")
    leg = ["revolute", "revolute", "revolute", "prismatic", "revolute", "revolute"]
    names = ["hip_flex", "hip_add", "hip_rot", "thigh_slide", "knee", "ankle"]
    links, joints = [pelvis], []
    for side in ("r", "l"):
        parent = "pelvis"
        for nm, t in zip(names, leg):
            child = f"{side}_{nm}_link"
            links.append(new_link(child))
            joints.append(joint(f"{side}_{nm}", t, parent, child))
            parent = child
    models["m1"] = {"root": "pelvis", "links": links, "joints": joints, "free_flyer": False}
    # m2: 20 DoF random tree with 3 fixed joints (23 links below the root).
    f0 = int(rng.integers(3, 10))
    f2 = int(rng.integers(13, 23))
    links, joints = random_tree(23, mixed_types(20), fixed=(f0, f0 + 1, f2))
    models["m2"] = {"root": "b00", "links": links, "joints": joints, "free_flyer": False}
    # m3: 30 DoF random tree.
    links, joints = random_tree(30, mixed_types(30))
    models["m3"] = {"root": "b00", "links": links, "joints": joints, "free_flyer": False}
    # m4: free flyer + 6 revolute chain.
    links, joints = chain("", "trunk", ["revolute"] * 6)
    models["m4"] = {"root": "trunk", "links": [new_link("trunk")] + links, "joints": joints, "free_flyer": True}
    # m5: 8 revolute joints with axes exactly +x, +y or +z (each appears).
    picks = list(rng.permutation([0, 1, 2] + [int(i) for i in rng.integers(0, 3, 5)]))
    axes = [np.eye(3)[i] for i in picks]
    links, joints = chain("", "base", ["revolute"] * 8, axes)
    models["m5"] = {"root": "base", "links": [new_link("base")] + links, "joints": joints, "free_flyer": False}
    # m6: free flyer + 10-joint random tree.
    links, joints = random_tree(10, mixed_types(10))
    models["m6"] = {"root": "b00", "links": links, "joints": joints, "free_flyer": True}
    return models


def urdf_text(name, spec):
    out = [f'<?xml version="1.0"?>', f'<robot name="{name}">']
    for link in spec["links"]:
        i = link["inertial"]
        t = i["tensor"]
        out += [
            f'  <link name="{link["name"]}">',
            "    <inertial>",
            f'      <origin xyz="{fv(i["com"])}" rpy="{fv(i["rpy"])}"/>',
            f'      <mass value="{f(i["mass"])}"/>',
            f'      <inertia ixx="{f(t[0, 0])}" ixy="{f(t[0, 1])}" ixz="{f(t[0, 2])}" '
            f'iyy="{f(t[1, 1])}" iyz="{f(t[1, 2])}" izz="{f(t[2, 2])}"/>',
            "    </inertial>",
            "  </link>",
        ]
    for j in spec["joints"]:
        out += [
            f'  <joint name="{j["name"]}" type="{j["type"]}">',
            f'    <origin xyz="{fv(j["xyz"])}" rpy="{fv(j["rpy"])}"/>',
            f'    <parent link="{j["parent"]}"/>',
            f'    <child link="{j["child"]}"/>',
        ]
        if j["type"] != "fixed":
            ax = j["axis"]
            # Aligned axes are written as exact integers so Pinocchio picks RX/RY/RZ.
            axs = " ".join(str(int(x)) for x in ax) if np.count_nonzero(ax) == 1 else fv(ax)
            out += [
                f'    <axis xyz="{axs}"/>',
                f'    <limit lower="{-LIMIT}" upper="{LIMIT}" effort="1e6" velocity="1e6"/>',
            ]
        out.append("  </joint>")
    out.append("</robot>")
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------- Pinocchio queries
def joint_kind(jm):
    s = jm.shortname()
    if s == "JointModelFreeFlyer":
        return "free", None
    if s in ("JointModelRX", "JointModelRY", "JointModelRZ"):
        return "revolute", np.eye(3)["XYZ".index(s[-1])]
    if s in ("JointModelPX", "JointModelPY", "JointModelPZ"):
        return "prismatic", np.eye(3)["XYZ".index(s[-1])]
    if s == "JointModelRevoluteUnaligned":
        return "revolute", np.array(jm.extract().axis)
    if s == "JointModelPrismaticUnaligned":
        return "prismatic", np.array(jm.extract().axis)
    raise ValueError(f"unexpected joint {s}")


def se3_list(m):
    return [float(x) for x in np.asarray(m.rotation).reshape(-1)] + [float(x) for x in m.translation]


def inertia_dict(i):
    return {"mass": float(i.mass), "lever": [float(x) for x in i.lever],
            "inertia": [float(x) for x in np.asarray(i.inertia).reshape(-1)]}


def random_state(model):
    q = np.zeros(model.nq)
    for jm in model.joints[1:]:
        kind, _ = joint_kind(jm)
        if kind == "free":
            q[jm.idx_q:jm.idx_q + 3] = rng.uniform(-1.0, 1.0, 3)
            quat = rng.standard_normal(4)
            q[jm.idx_q + 3:jm.idx_q + 7] = quat / np.linalg.norm(quat)
        elif kind == "revolute":
            q[jm.idx_q] = rng.uniform(-math.pi, math.pi)
        else:
            q[jm.idx_q] = rng.uniform(-0.5, 0.5)
    v = rng.standard_normal(model.nv)
    tau = 5.0 * rng.standard_normal(model.nv)
    a = rng.standard_normal(model.nv)
    return q, v, tau, a


# ---------------------------------------------------------------- independent numpy recursion
def newton_euler(spec, q_of, g):
    """World-frame Newton-Euler over the URDF as written. q_of(joint name) -> (q, qd, qdd).
    Returns per-link pose, velocity (v_origin, w), acceleration (classical a_origin without
    gravity, alpha) and transmitted wrench (f, n about the link origin), all in the world frame."""
    links = {l["name"]: l for l in spec["links"]}
    by_child = {j["child"]: j for j in spec["joints"]}
    children = {}
    for j in spec["joints"]:
        children.setdefault(j["parent"], []).append(j["child"])
    st = {}
    root = spec["root"]
    if spec["free_flyer"]:
        qf, vf, af = q_of("root_joint")
        r = quat_matrix(*qf[3:7])
        st[root] = {"R": r, "p": qf[0:3].copy(), "v": r @ vf[0:3], "w": r @ vf[3:6],
                    "a": r @ (af[0:3] + np.cross(vf[3:6], vf[0:3])), "al": r @ af[3:6]}
    else:
        st[root] = {"R": np.eye(3), "p": np.zeros(3), "v": np.zeros(3), "w": np.zeros(3),
                    "a": np.zeros(3), "al": np.zeros(3)}
    order = [root]
    for name in order:  # breadth-first: parents before children
        for c in children.get(name, []):
            j = by_child[c]
            p = st[name]
            r0 = p["R"] @ rpy_matrix(j["rpy"])
            o = p["p"] + p["R"] @ j["xyz"]
            w, al = p["w"].copy(), p["al"].copy()
            s = {"R": r0}
            if j["type"] == "fixed":
                qj = qd = qdd = 0.0
                u = np.zeros(3)
            else:
                qj, qd, qdd = (float(x[0]) for x in q_of(j["name"]))
                u = r0 @ (j["axis"] / np.linalg.norm(j["axis"]))
            lin_d = lin_dd = np.zeros(3)
            if j["type"] == "revolute":
                s["R"] = r0 @ axis_angle(j["axis"] / np.linalg.norm(j["axis"]), qj)
                w = w + u * qd
                al = al + np.cross(p["w"], u * qd) + u * qdd
            elif j["type"] == "prismatic":
                o = o + u * qj
                lin_d, lin_dd = u * qd, u * qdd
            rr = o - p["p"]
            s["p"] = o
            s["w"], s["al"] = w, al
            s["v"] = p["v"] + np.cross(p["w"], rr) + lin_d
            s["a"] = (p["a"] + np.cross(p["al"], rr) + np.cross(p["w"], np.cross(p["w"], rr))
                      + 2.0 * np.cross(p["w"], lin_d) + lin_dd)
            s["u"], s["type"], s["joint"] = u, j["type"], j["name"]
            st[c] = s
            order.append(c)
    for name in reversed(order):
        s = st[name]
        i = links[name]["inertial"]
        rb = s["R"] @ rpy_matrix(i["rpy"])
        c_rel = s["R"] @ i["com"]
        iw = rb @ i["tensor"] @ rb.T
        w, al = s["w"], s["al"]
        a_c = (s["a"] - g) + np.cross(al, c_rel) + np.cross(w, np.cross(w, c_rel))
        force = i["mass"] * a_c
        moment = iw @ al + np.cross(w, iw @ w) + np.cross(c_rel, force)
        for c in children.get(name, []):
            force = force + st[c]["f"]
            moment = moment + st[c]["n"] + np.cross(st[c]["p"] - s["p"], st[c]["f"])
        s["f"], s["n"] = force, moment
    return st


def rel_err(x, y):
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    return float(np.abs(x - y).max() / max(1.0, np.abs(y).max())) if x.size else 0.0


# ---------------------------------------------------------------- main
def run_model(name, spec, checks):
    urdf_path = OUT / f"{name}.urdf"
    urdf_path.write_text(urdf_text(name, spec))
    if spec["free_flyer"]:
        model = pin.buildModelFromUrdf(str(urdf_path), pin.JointModelFreeFlyer())
    else:
        model = pin.buildModelFromUrdf(str(urdf_path))
    kinds = [joint_kind(jm) for jm in model.joints[1:]]
    names = list(model.names)[1:]
    nj = model.njoints
    last = nj - 1
    g = np.array(model.gravity.linear)
    links = {l["name"]: l for l in spec["links"]}
    by_name = {j["name"]: j for j in spec["joints"]}

    # The parse: masses (fixed children merged), and the exactness of the written numbers.
    total_written = sum(l["inertial"]["mass"] for l in spec["links"])
    total_parsed = sum(model.inertias[i].mass for i in range(nj))
    c = {"mass_total_rel": abs(total_parsed - total_written) / total_written}
    xyz_exact = True
    for i in range(1, nj):
        j = by_name.get(names[i - 1])
        if j is not None:  # not the free flyer; a fixed parent joint composes its placement in
            parent_joint = next((k for k in spec["joints"] if k["child"] == j["parent"]), None)
            if parent_joint is None or parent_joint["type"] != "fixed":
                xyz_exact &= bool(np.array_equal(model.jointPlacements[i].translation, j["xyz"]))
    c["joint_origin_xyz_parsed_exactly"] = xyz_exact
    assert xyz_exact, name
    assert c["mass_total_rel"] < 1e-14, (name, c)

    # Pinocchio order = depth-first pre-order, children sorted by joint name.
    kids = {}
    for j in spec["joints"]:
        kids.setdefault(j["parent"], []).append(j)
    expect = ["root_joint"] if spec["free_flyer"] else []

    def walk(link):
        for j in sorted(kids.get(link, []), key=lambda j: j["name"].encode()):
            if j["type"] != "fixed":
                expect.append(j["name"])
            walk(j["child"])
    walk(spec["root"])
    assert expect == names, (name, expect, names)
    c["order_is_depth_first_by_joint_name"] = True

    states = []
    err = {k: 0.0 for k in ("aba_roundtrip", "crba_nle", "aba_solve", "tau_from_f", "jacobian",
                            "numpy_oMi", "numpy_v", "numpy_a", "numpy_f", "numpy_tau", "free_flyer")}
    for _ in range(N_STATES):
        q, v, tau, a = random_state(model)
        d = model.createData()
        ddq = pin.aba(model, d, q, v, tau).copy()
        d = model.createData()
        tau_rnea = pin.rnea(model, d, q, v, a).copy()
        f_local = [d.f[i].vector.copy() for i in range(1, nj)]
        d = model.createData()
        mm = pin.crba(model, d, q).copy()
        mm = np.triu(mm) + np.triu(mm, 1).T
        d = model.createData()
        pin.forwardKinematics(model, d, q, v, a)
        omi = [d.oMi[i].copy() for i in range(1, nj)]
        v_local = [d.v[i].vector.copy() for i in range(1, nj)]
        a_local = [d.a[i].vector.copy() for i in range(1, nj)]
        d = model.createData()
        pin.computeJointJacobians(model, d, q)
        jac = pin.getJointJacobian(model, d, last, pin.LOCAL_WORLD_ALIGNED).copy()

        # Self-consistency.
        nle = pin.nonLinearEffects(model, model.createData(), q, v)
        err["aba_roundtrip"] = max(err["aba_roundtrip"], rel_err(pin.rnea(model, model.createData(), q, v, ddq), tau))
        err["crba_nle"] = max(err["crba_nle"], rel_err(mm @ a + nle, tau_rnea))
        err["aba_solve"] = max(err["aba_solve"], rel_err(np.linalg.solve(mm, tau - nle), ddq))
        for i, (jm, (kind, ax)) in enumerate(zip(model.joints[1:], kinds)):
            fi = f_local[i]
            proj = fi if kind == "free" else [ax @ (fi[3:6] if kind == "revolute" else fi[0:3])]
            err["tau_from_f"] = max(err["tau_from_f"], rel_err(proj, tau_rnea[jm.idx_v:jm.idx_v + jm.nv]))
        r_last = omi[-1].rotation
        world_vel = np.concatenate([r_last @ v_local[-1][0:3], r_last @ v_local[-1][3:6]])
        err["jacobian"] = max(err["jacobian"], rel_err(jac @ v, world_vel))
        if spec["free_flyer"]:
            e = max(rel_err(omi[0].translation, q[0:3]),
                    rel_err(omi[0].rotation, quat_matrix(*q[3:7])),
                    rel_err(v_local[0], v[0:6]), rel_err(a_local[0], a[0:6]),
                    rel_err(f_local[0], tau_rnea[0:6]))
            err["free_flyer"] = max(err["free_flyer"], e)

        # Independent recursion over the written URDF.
        def q_of(jname):
            i = names.index(jname) + 1
            jm = model.joints[i]
            return (q[jm.idx_q:jm.idx_q + jm.nq], v[jm.idx_v:jm.idx_v + jm.nv], a[jm.idx_v:jm.idx_v + jm.nv])
        st = newton_euler(spec, q_of, g)
        child_of = {j["name"]: j["child"] for j in spec["joints"]}
        if spec["free_flyer"]:
            child_of["root_joint"] = spec["root"]
        for i, jname in enumerate(names):
            s = st[child_of[jname]]
            rt = s["R"].T
            err["numpy_oMi"] = max(err["numpy_oMi"], rel_err(omi[i].rotation, s["R"]),
                                   rel_err(omi[i].translation, s["p"]))
            wl = rt @ s["w"]
            vl = rt @ s["v"]
            err["numpy_v"] = max(err["numpy_v"], rel_err(v_local[i], np.concatenate([vl, wl])))
            # spatial linear acceleration = classical - w x v (local coordinates)
            al = np.concatenate([rt @ s["a"] - np.cross(wl, vl), rt @ s["al"]])
            err["numpy_a"] = max(err["numpy_a"], rel_err(a_local[i], al))
            err["numpy_f"] = max(err["numpy_f"], rel_err(f_local[i], np.concatenate([rt @ s["f"], rt @ s["n"]])))
            jm = model.joints[i + 1]
            if kinds[i][0] == "free":
                t = np.concatenate([rt @ s["f"], rt @ s["n"]])
            elif kinds[i][0] == "revolute":
                t = [s["u"] @ s["n"]]
            else:
                t = [s["u"] @ s["f"]]
            err["numpy_tau"] = max(err["numpy_tau"], rel_err(t, tau_rnea[jm.idx_v:jm.idx_v + jm.nv]))

        states.append({
            "q": q.tolist(), "v": v.tolist(), "tau": tau.tolist(), "a": a.tolist(),
            "aba": ddq.tolist(), "rnea": tau_rnea.tolist(), "crba": mm.reshape(-1).tolist(),
            "oMi": [se3_list(m) for m in omi],
            "v_local": [x.tolist() for x in v_local],
            "a_local": [x.tolist() for x in a_local],
            "f_local": [x.tolist() for x in f_local],
            "jacobian_last": jac.reshape(-1).tolist(),
        })
    for k, e in err.items():
        assert e < TOL, (name, k, e)
    c.update(err)
    checks[name] = c

    fixed_frames = [{"name": fr.name, "parent_joint": int(fr.parentJoint), "placement": se3_list(fr.placement)}
                    for fr in model.frames if fr.type == pin.FrameType.FIXED_JOINT and fr.name != "universe"]
    doc = {
        "urdf": f"{name}.urdf",
        "pinocchio": pin.__version__,
        "numpy": np.__version__,
        "seed": SEED,
        "free_flyer_root": spec["free_flyer"],
        "root_link": spec["root"],
        "nq": model.nq,
        "nv": model.nv,
        "joint_names": names,
        "joint_types": [jm.shortname() for jm in model.joints[1:]],
        "idx_q": [jm.idx_q for jm in model.joints[1:]],
        "idx_v": [jm.idx_v for jm in model.joints[1:]],
        "parents": [int(p) for p in list(model.parents)[1:]],
        "gravity": [float(x) for x in g],
        "joint_axes": [None if ax is None else [float(x) for x in ax] for _, ax in kinds],
        "joint_placements": [se3_list(model.jointPlacements[i]) for i in range(1, nj)],
        "inertias": [inertia_dict(model.inertias[i]) for i in range(1, nj)],
        "universe_inertia": inertia_dict(model.inertias[0]),
        "fixed_frames": fixed_frames,
        "jacobian_joint": names[-1],
        "self_check": c,
        "states": states,
    }
    (OUT / f"{name}.json").write_text(json.dumps(doc))
    return model


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    specs = build_models()
    checks = {}
    for name, spec in specs.items():
        model = run_model(name, spec, checks)
        print(f"{name}: nq={model.nq} nv={model.nv} joints={model.njoints - 1} "
              f"max self-check err={max(v for v in checks[name].values() if isinstance(v, float)):.2e}")
    print(f"wrote {len(specs)} models to {OUT}")


if __name__ == "__main__":
    main()
