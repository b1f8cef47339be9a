"""A known-truth single-leg landing for stance's inverse dynamics, solved by Pinocchio.

SYNTHETIC data. The skeleton is defined by static markers through stance's own definitions
(stages/kinematics/src/model.rs): pelvis frame from RASI/LASI/SACR, the Harrington (2007) hip
centre, the knee and ankle centres as the epicondyle and malleolus midpoints, and the ISB thigh,
shank and foot frames. A Pinocchio model (free-flyer pelvis, spherical hip, knee and ankle) has
those frames as its bodies and de Leva (1996, male) inertia, as stages/dynamics/src/inertia.rs
and limb.rs use. A smooth landing-like motion is prescribed analytically (q, v, a exact), a
ground reaction is put on the foot, and pin.rnea gives the joint moments. The markers follow
the bodies rigidly.

Writes tests/reference/fixtures/leg_truth/{static.c3d, landing.c3d, truth.json}. Run from the
repository root:

    python3 tests/reference/leg_truth.py

Deterministic (no randomness; about 6 s). Self-checks (each asserted, numbers in truth.json "self_check"):
* the joint centres and frames rebuilt from the markers as stance does (calibration on the
  static trial, Söderkvist–Wedin cluster fits in the dynamic trial) equal the model's;
* Pinocchio's poses equal the analytic kinematics, and its v and a equal central differences
  of q and v (pin.difference), so the analytic derivatives are right;
* an independent Newton–Euler recursion in numpy (stance's proximal_load formulas, lab frame)
  equals pin.rnea's joint moments and forces;
* landing.c3d read back by ezc3d (and by a numpy port of stance's type-2 reader) gives the
  prescribed ground reaction, centre of pressure and free moment.
Informative, not asserted: "stance_chain_unfiltered_from_c3d", a numpy port of limb.rs and
derivatives.rs run on the C3D as read (100 Hz central differences, no filter), against the truth.

Only the right leg exists (RASI, LASI, SACR and the R* markers); there is no left leg.
Needs pin==4.1.0 (Pinocchio) and ezc3d==1.7.2, see requirements.txt.
"""
import hashlib
import json
import math
import pathlib

import ezc3d
import numpy as np
import pinocchio as pin

HERE = pathlib.Path(__file__).resolve().parent
OUT = HERE / "fixtures" / "leg_truth"

BODY_MASS = 75.0
SEX = "male"
G = 9.81
GRAVITY = np.array([0.0, 0.0, -G])
RATE = 100.0
N_FRAMES = 120  # 1.2 s: 0.1 s still, 1.0 s of motion, 0.1 s still
SPF = 10  # analog samples per frame
ANALOG_RATE = RATE * SPF
T0, DUR = 0.1, 1.0  # motion (and contact) start, motion duration
BW = BODY_MASS * G

# de Leva (1996) Table 4, male, as stages/dynamics/src/inertia.rs:
# mass fraction, COM fraction from the first endpoint, rg sagittal (about the medio-lateral Z axis),
# transverse (about the third axis), longitudinal (about the long axis: Y for thigh and shank; the foot's
# axes are X heel -> metatarsal heads, Z right, so its long axis is X and its transverse axis Y).
DE_LEVA = {
    "thigh": (0.1416, 0.4095, 0.329, 0.329, 0.149),
    "shank": (0.0433, 0.4395, 0.251, 0.246, 0.102),
    "foot": (0.0137, 0.4415, 0.257, 0.245, 0.124),
}
ENDPOINTS = {"thigh": ("hip_centre", "knee_centre"), "shank": ("knee_centre", "ankle_centre"), "foot": ("heel", "toe")}

# Static pose, lab mm (X forward, Y left, Z up; the subject faces +X, so right is -Y). Every value
# is exact in float32, so the C3D stores exactly these numbers and the model is built from them.
# PD = 165 mm and PW = 252.5 mm put the Harrington hip centre at x = 10.5 mm, y = -94.5 mm
# (exact), directly above the knee and ankle centres: all joints neutral, frames aligned.
STATIC_MM = {
    "RASI": (60.0, -126.25, 1000.0),
    "LASI": (60.0, 126.25, 1000.0),
    "SACR": (-105.0, 0.0, 1000.0),
    "RTHLP": (5.0, -165.0, 800.0),
    "RTHLD": (0.0, -162.0, 630.0),
    "RTHAP": (75.0, -100.0, 780.0),
    "RTHAD": (70.0, -92.0, 640.0),
    "RLEPI": (10.5, -144.5, 500.0),
    "RMEPI": (10.5, -44.5, 500.0),
    "RTIAP": (62.0, -88.0, 420.0),
    "RTIAD": (58.0, -84.0, 230.0),
    "RTILAT": (0.0, -160.0, 320.0),
    "RLMAL": (10.5, -129.5, 80.0),
    "RMMAL": (10.5, -59.5, 80.0),
    "RHEEL": (-46.0, -97.0, 30.0),
    "RMFS": (60.0, -95.0, 75.0),
    "RMFL": (70.0, -140.0, 40.0),
    "RP5MT": (130.0, -132.0, 30.0),
    "RP1MT": (150.0, -62.0, 30.0),
    "RTOE": (210.0, -89.0, 30.0),
}
BODY_OF = {
    "pelvis": ["RASI", "LASI", "SACR"],
    "thigh": ["RTHLP", "RTHLD", "RTHAP", "RTHAD", "RLEPI", "RMEPI"],
    "shank": ["RTIAP", "RTIAD", "RTILAT", "RLMAL", "RMMAL"],
    "foot": ["RHEEL", "RMFS", "RMFL", "RP5MT", "RP1MT", "RTOE"],
}
# Tracking markers (data/markersets/lasem.toml, right side); the landmarks RLEPI, RMEPI, RLMAL,
# RMMAL are only in the static trial (CAST).
TRACKING = {
    "pelvis": ["RASI", "LASI", "SACR"],
    "thigh": ["RTHLP", "RTHLD", "RTHAP", "RTHAD"],
    "shank": ["RTIAP", "RTIAD", "RTILAT"],
    "foot": ["RHEEL", "RMFS", "RMFL", "RP5MT", "RP1MT", "RTOE"],
}
DYNAMIC_MARKERS = [m for b in ("pelvis", "thigh", "shank", "foot") for m in TRACKING[b]]
STATIC_MARKERS = list(STATIC_MM)

# Force plate (lab mm): AMTI-style axes (x = lab X, y = -lab Y, z = -lab Z), transducer 40 mm below
# the surface, 600 x 400 mm, corners ordered as stages/stance/src/demo.rs.
PLATE_CENTRE_MM = np.array([400.0, -100.0, 0.0])
PLATE_HALF_MM = (300.0, 200.0)
PLATE_ORIGIN_MM = np.array([0.0, 0.0, -40.0])

# Prescribed motion (degrees / metres): start value, change over the motion, bump amplitude.
# Joint angles are the Cardan Z-X-Y angles (alpha, beta, gamma) of the distal frame relative to the
# proximal one (stance's jcs.rs); clinical: hip flexion = alpha, knee flexion = -alpha, ankle
# dorsiflexion = alpha; adduction / inversion = beta, internal rotation = gamma (right side).
PROFILE = {
    "pelvis": [(0.0, -5.0, 0.0), (0.0, 2.0, 1.0), (0.0, 3.0, 2.0)],  # anterior tilt (-alpha), obliquity, rotation
    "hip": [(20.0, 30.0, 0.0), (2.0, 4.0, 1.5), (-3.0, 7.0, 2.0)],  # flexion 20->50, adduction, internal rot.
    "knee": [(-10.0, -60.0, 0.0), (1.0, -3.0, 1.0), (2.0, 6.0, -1.5)],  # flexion 10->70 (alpha = -flexion)
    "ankle": [(-25.0, 40.0, 0.0), (6.0, -5.0, 2.0), (3.0, -5.0, 1.5)],  # 25 plantarflexion -> 15 dorsiflexion
}
PELVIS_TRANSLATION = [(0.0, 0.08, 0.0), (0.0, 0.0, -0.01), (0.0, -0.15, 0.0)]  # forward 8 cm, sway, down 15 cm


# ---------------------------------------------------------------- time profiles (exact derivatives)
def smooth(t):
    """Quintic smoothstep S(u), u = (t - T0)/DUR clipped to [0, 1], and dS/dt, d2S/dt2 (C2)."""
    u = (t - T0) / DUR
    if u <= 0.0:
        return 0.0, 0.0, 0.0
    if u >= 1.0:
        return 1.0, 0.0, 0.0
    return (10 * u**3 - 15 * u**4 + 6 * u**5, (30 * u**2 - 60 * u**3 + 30 * u**4) / DUR,
            (60 * u - 180 * u**2 + 120 * u**3) / DUR**2)


def bump(t):
    """B(u) = 64 u^3 (1-u)^3 (peak 1 at mid-motion, zero velocity and acceleration at the ends)."""
    u = (t - T0) / DUR
    if u <= 0.0 or u >= 1.0:
        return 0.0, 0.0, 0.0
    w = u * (1 - u)
    dw, ddw = 1 - 2 * u, -2.0
    return 64 * w**3, 192 * w**2 * dw / DUR, (384 * w * dw**2 + 192 * w**2 * ddw) / DUR**2


def dof(spec, t):
    """Value, first and second derivative of start + change*S + amplitude*B."""
    (s, ds, dds), (b, db, ddb) = smooth(t), bump(t)
    x0, dx, amp = spec
    return x0 + dx * s + amp * b, dx * ds + amp * db, dx * dds + amp * ddb


def angles(name, t):
    """Cardan angles (rad) and their first two derivatives."""
    v = np.array([dof(s, t) for s in PROFILE[name]])
    return np.radians(v[:, 0]), np.radians(v[:, 1]), np.radians(v[:, 2])


# ---------------------------------------------------------------- rotations
def rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def cardan(q):
    return rz(q[0]) @ rx(q[1]) @ ry(q[2])


def body_rate(q, dq, ddq):
    """Angular velocity and its time derivative, both in the rotated (body) frame, of
    R = Rz(a) Rx(b) Ry(c): w = a'(-sc cb, sb, cc cb) + b'(cc, 0, sc) + c'(0, 1, 0)."""
    (a, b, c), (da, db, dc), (dda, ddb, ddc) = q, dq, ddq
    sb, cb, sc, cc = math.sin(b), math.cos(b), math.sin(c), math.cos(c)
    ez = np.array([-sc * cb, sb, cc * cb])
    ex = np.array([cc, 0.0, sc])
    w = da * ez + db * ex + dc * np.array([0.0, 1.0, 0.0])
    dez = np.array([-cc * dc * cb + sc * sb * db, cb * db, -sc * dc * cb - cc * sb * db])
    dex = np.array([-sc * dc, 0.0, cc * dc])
    dw = dda * ez + da * dez + ddb * ex + db * dex + ddc * np.array([0.0, 1.0, 0.0])
    return w, dw


def cardan_zxy(prox, dist):
    """stance's jcs::cardan_zxy (radians)."""
    r = prox.T @ dist
    return np.array([math.atan2(-r[0, 1], r[1, 1]), math.asin(max(-1.0, min(1.0, r[2, 1]))), math.atan2(-r[2, 0], r[2, 2])])


def clinical_deg(joint, prox, dist):
    """stance's jcs::joint_angles_deg for the right side."""
    a, b, g = np.degrees(cardan_zxy(prox, dist))
    return [-a if joint == "knee" else a, b, g]


# ---------------------------------------------------------------- stance's static definitions (model.rs)
def unit(v):
    return v / np.linalg.norm(v)


def frame_y(y, z_hint):
    y = unit(y)
    x = unit(np.cross(y, z_hint))
    return np.column_stack([x, y, np.cross(x, y)])


def frame_x(x, z_hint):
    x = unit(x)
    y = unit(np.cross(z_hint, x))
    return np.column_stack([x, y, np.cross(x, y)])


def pelvis_frame(rasi, lasi, sacr):
    origin = (rasi + lasi) / 2.0
    z = unit(rasi - lasi)
    y = unit(np.cross(z, origin - sacr))
    return origin, np.column_stack([np.cross(y, z), y, z])


def harrington_hip(pd, pw, ll):
    """model.rs harrington_hip, right side, metres in the pelvis frame."""
    pd, pw, ll = pd * 1e3, pw * 1e3, ll * 1e3
    return np.array([-0.24 * pd - 9.9, -0.16 * pw - 0.04 * ll - 7.1, 0.28 * pd + 0.16 * pw + 7.9]) * 1e-3


def skeleton(mk):
    """Joint centres and anatomical frames from static landmark positions (dict name -> lab m)."""
    o, rp = pelvis_frame(mk["RASI"], mk["LASI"], mk["SACR"])
    pw, pd = np.linalg.norm(mk["RASI"] - mk["LASI"]), np.linalg.norm(o - mk["SACR"])
    ll = np.linalg.norm(mk["RASI"] - mk["RMMAL"])
    hjc = o + rp @ harrington_hip(pd, pw, ll)
    kjc = (mk["RLEPI"] + mk["RMEPI"]) / 2.0
    ajc = (mk["RLMAL"] + mk["RMMAL"]) / 2.0
    heads = (mk["RP1MT"] + mk["RP5MT"]) / 2.0
    return {
        "pelvic_depth_m": pd, "pelvic_width_m": pw, "leg_length_m": ll,
        "pelvis": (o, rp),
        "thigh": (hjc, frame_y(hjc - kjc, mk["RLEPI"] - mk["RMEPI"])),
        "shank": (ajc, frame_y(kjc - ajc, mk["RLMAL"] - mk["RMMAL"])),
        "foot": (mk["RHEEL"], frame_x(heads - mk["RHEEL"], mk["RP5MT"] - mk["RP1MT"])),
        "hip_centre": hjc, "knee_centre": kjc, "ankle_centre": ajc, "heel": mk["RHEEL"], "toe": mk["RTOE"],
    }


def soderkvist(local, lab):
    """stance's pose::fit: R, t minimising sum |R a + t - b|^2."""
    a_mean, b_mean = local.mean(axis=0), lab.mean(axis=0)
    c = (lab - b_mean).T @ (local - a_mean)
    u, _, vt = np.linalg.svd(c)
    r = u @ np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))]) @ vt
    return r, b_mean - r @ a_mean


class StanceModel:
    """model.rs calibrate + limb_frames for the right side (numpy port for the self-check)."""

    def __init__(self, static_means):
        s = skeleton(static_means)
        self.static = s
        extra = {
            "pelvis": {},
            "thigh": {"hip_centre": s["hip_centre"], "knee_centre": s["knee_centre"]},
            "shank": {"knee_centre": s["knee_centre"], "ankle_centre": s["ankle_centre"],
                      "lateral_epicondyle": static_means["RLEPI"], "medial_epicondyle": static_means["RMEPI"]},
            "foot": {"ankle_centre": s["ankle_centre"]},
        }
        landmarks = {
            "pelvis": {"right_asis": "RASI", "left_asis": "LASI", "sacrum": "SACR"},
            "thigh": {"lateral_epicondyle": "RLEPI", "medial_epicondyle": "RMEPI"},
            "shank": {"lateral_malleolus": "RLMAL", "medial_malleolus": "RMMAL"},
            "foot": {"heel": "RHEEL", "toe": "RTOE", "first_metatarsal": "RP1MT", "fifth_metatarsal": "RP5MT"},
        }
        self.seg = {}
        for name, tracking in TRACKING.items():
            means = np.array([static_means[m] for m in tracking])
            centroid = means.mean(axis=0)
            lm = {role: static_means[m] - centroid for role, m in landmarks[name].items()}
            lm.update({role: p - centroid for role, p in extra[name].items()})
            self.seg[name] = (tracking, means - centroid, lm)

    def frame(self, markers):
        """LimbFrames of one frame from lab marker positions (dict name -> m)."""
        at = {}
        for name, (tracking, local, lm) in self.seg.items():
            r, t = soderkvist(local, np.array([markers[m] for m in tracking]))
            at[name] = {k: r @ v + t for k, v in lm.items()}
        pl, th, sh, ft = at["pelvis"], at["thigh"], at["shank"], at["foot"]
        heads = (ft["first_metatarsal"] + ft["fifth_metatarsal"]) / 2.0
        return {
            "pelvis": pelvis_frame(pl["right_asis"], pl["left_asis"], pl["sacrum"]),
            "thigh": (th["hip_centre"], frame_y(th["hip_centre"] - th["knee_centre"], th["lateral_epicondyle"] - th["medial_epicondyle"])),
            "shank": (sh["ankle_centre"], frame_y(sh["knee_centre"] - sh["ankle_centre"], sh["lateral_malleolus"] - sh["medial_malleolus"])),
            "foot": (ft["heel"], frame_x(heads - ft["heel"], ft["fifth_metatarsal"] - ft["first_metatarsal"])),
            "hip_centre": th["hip_centre"], "knee_centre": th["knee_centre"], "ankle_centre": sh["ankle_centre"],
            "heel": ft["heel"], "toe": ft["toe"],
        }


# ---------------------------------------------------------------- the static skeleton and the model
STATIC_M = {k: np.array([float(np.float32(v)) for v in xyz]) / 1000.0 for k, xyz in STATIC_MM.items()}
for k, xyz in STATIC_MM.items():
    assert all(float(np.float32(v)) == v for v in xyz), k
SK = skeleton(STATIC_M)
BODIES = ["pelvis", "thigh", "shank", "foot"]
PARENT = {"thigh": "pelvis", "shank": "thigh", "foot": "shank"}
JOINT_OF = {"thigh": "hip", "shank": "knee", "foot": "ankle"}
# Joint frames in the static pose: at the joint centre (pelvis: mid-ASIS), with the child's axes.
JOINT_ORIGIN_STATIC = {"pelvis": SK["pelvis"][0], "thigh": SK["hip_centre"], "shank": SK["knee_centre"], "foot": SK["ankle_centre"]}
AXES_STATIC = {b: SK[b][1] for b in BODIES}
# Constant rotation from the parent's axes to the child's in the static pose (identity up to rounding).
P_REL = {b: AXES_STATIC[PARENT[b]].T @ AXES_STATIC[b] for b in PARENT}


def de_leva_inertia(name, m, length):
    """Principal inertia about the COM in the segment's own axes (see DE_LEVA)."""
    _, _, rg_sag, rg_tr, rg_long = DE_LEVA[name]
    sag, tr, lon = (m * (rg * length) ** 2 for rg in (rg_sag, rg_tr, rg_long))
    if name == "foot":
        return np.diag([lon, tr, sag])
    return np.diag([tr, lon, sag])


def segment_parameters():
    lengths = {
        "thigh": np.linalg.norm(SK["hip_centre"] - SK["knee_centre"]),
        "shank": np.linalg.norm(SK["knee_centre"] - SK["ankle_centre"]),
        "foot": np.linalg.norm(SK["toe"] - SK["heel"]),
    }
    out = {}
    for name, (mf, cf, rg_sag, rg_tr, rg_long) in DE_LEVA.items():
        m, length = mf * BODY_MASS, lengths[name]
        a, b = (SK[e] for e in ENDPOINTS[name])
        com = a + cf * (b - a)
        inertia = de_leva_inertia(name, m, length)
        out[name] = {"mass": m, "length": length, "com_static": com, "inertia": inertia,
                     "com_fraction": cf, "rg": (rg_sag, rg_tr, rg_long)}
    # Pelvis (the root; its inertia does not enter the leg's joint loads): de Leva's lower trunk mass.
    o = SK["pelvis"][0]
    out["pelvis"] = {"mass": 0.1117 * BODY_MASS, "length": None, "com_static": o + AXES_STATIC["pelvis"] @ np.array([-0.06, -0.03, 0.0]),
                     "inertia": np.diag([0.060, 0.055, 0.070]), "com_fraction": None, "rg": None}
    for b in BODIES:
        out[b]["com_local"] = AXES_STATIC[b].T @ (out[b]["com_static"] - JOINT_ORIGIN_STATIC[b])
    return out


SEG = segment_parameters()


def build_pinocchio():
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, 0.0, -G, 0.0, 0.0, 0.0]))
    ids = {}
    ids["pelvis"] = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "pelvis_root")
    for b in ["thigh", "shank", "foot"]:
        p = PARENT[b]
        placement = pin.SE3(P_REL[b], AXES_STATIC[p].T @ (JOINT_ORIGIN_STATIC[b] - JOINT_ORIGIN_STATIC[p]))
        ids[b] = model.addJoint(ids[p], pin.JointModelSpherical(), placement, JOINT_OF[b])
    for b in BODIES:
        model.appendBodyToJoint(ids[b], pin.Inertia(SEG[b]["mass"], SEG[b]["com_local"], SEG[b]["inertia"]), pin.SE3.Identity())
    return model, ids


MODEL, JID = build_pinocchio()
FOOT_AXES_LOCAL_POINT = {k: AXES_STATIC["foot"].T @ (SK[k] - SK["ankle_centre"]) for k in ("heel", "toe")}
MARKER_LOCAL = {m: (b, AXES_STATIC[b].T @ (STATIC_M[m] - JOINT_ORIGIN_STATIC[b])) for b, ms in BODY_OF.items() for m in ms}


# ---------------------------------------------------------------- analytic kinematics (lab frame)
def pelvis_translation(t):
    v = np.array([dof(s, t) for s in PELVIS_TRANSLATION])
    return v[:, 0], v[:, 1], v[:, 2]


SHIFT = np.zeros(3)  # set below: puts the foot on the plate


def kinematics(t):
    """Per body: joint-frame origin X (pelvis: mid-ASIS), its velocity and acceleration, axes R,
    lab angular velocity w and acceleration al, plus the generalized q, v, a for Pinocchio."""
    k = {}
    d, dd, ddd = pelvis_translation(t)
    qa, dqa, ddqa = angles("pelvis", t)
    wb, dwb = body_rate(qa, dqa, ddqa)
    r = AXES_STATIC["pelvis"] @ cardan(qa)
    x = SK["pelvis"][0] + SHIFT + d
    k["pelvis"] = {"X": x, "V": dd, "A": ddd, "R": r, "w": r @ wb, "al": r @ dwb}
    quat = pin.Quaternion(r).coeffs()
    q = [x, quat]
    v = [r.T @ dd, wb]
    a = [r.T @ ddd - np.cross(wb, r.T @ dd), dwb]
    for b in ["thigh", "shank", "foot"]:
        p = k[PARENT[b]]
        lever = p["R"] @ (AXES_STATIC[PARENT[b]].T @ (JOINT_ORIGIN_STATIC[b] - JOINT_ORIGIN_STATIC[PARENT[b]]))
        x = p["X"] + lever
        vel = p["V"] + np.cross(p["w"], lever)
        acc = p["A"] + np.cross(p["al"], lever) + np.cross(p["w"], np.cross(p["w"], lever))
        qj, dqj, ddqj = angles(JOINT_OF[b], t)
        wj, dwj = body_rate(qj, dqj, ddqj)
        r = p["R"] @ P_REL[b] @ cardan(qj)
        w = p["w"] + r @ wj
        al = p["al"] + np.cross(w, r @ wj) + r @ dwj
        k[b] = {"X": x, "V": vel, "A": acc, "R": r, "w": w, "al": al, "w_rel_local": wj, "cardan": qj}
        q.append(pin.Quaternion(cardan(qj)).coeffs())
        v.append(wj)
        a.append(dwj)
    k["q"], k["v"], k["a"] = np.concatenate(q), np.concatenate(v), np.concatenate(a)
    return k


def point(kb, local):
    """Lab position, velocity and acceleration of a body-fixed point (local: body axes from X)."""
    r = kb["R"] @ local
    return (kb["X"] + r, kb["V"] + np.cross(kb["w"], r),
            kb["A"] + np.cross(kb["al"], r) + np.cross(kb["w"], np.cross(kb["w"], r)))


def markers_at(k):
    return {m: point(k[b], loc)[0] for m, (b, loc) in MARKER_LOCAL.items()}


# Place the trial (a shift rounded to mm): the heel-toe midpoint, averaged over the frames, over the
# plate centre, and the lowest foot marker of the whole trial 20 mm above the plate surface (z = 0).
_mk = [markers_at(kinematics(f / RATE)) for f in range(N_FRAMES)]
_mid = np.mean([(m["RHEEL"] + m["RTOE"]) / 2.0 for m in _mk], axis=0)
_low = min(m[k][2] for m in _mk for k in BODY_OF["foot"])
SHIFT = np.round(np.array([PLATE_CENTRE_MM[0] / 1000.0 - _mid[0], PLATE_CENTRE_MM[1] / 1000.0 - _mid[1], 0.020 - _low]) * 1000.0) / 1000.0


# ---------------------------------------------------------------- ground reaction (analytic in t)
def ground(t):
    """Lab-frame reaction on the foot: force (N), centre of pressure (m, on z = 0), free moment
    about lab Z (N m). None up to contact (t <= T0), where it is exactly zero."""
    tau = t - T0
    if tau <= 0.0:
        return None
    tp = 0.06
    ramp_u = min(tau / 0.05, 1.0)
    ramp = 10 * ramp_u**3 - 15 * ramp_u**4 + 6 * ramp_u**5
    x = tau / tp
    fz = BW * (ramp + 2.0 * x * x * math.exp(2.0 * (1.0 - x)))  # 3 BW at 60 ms, then to 1 BW
    s = smooth(t)[0]
    force = np.array([fz * (-0.08 + 0.14 * s), fz * 0.03 * (1.0 - 2.0 * s), fz])
    # COP along the foot: from 15 % to 90 % of heel -> metatarsal-head midpoint, projected on z = 0.
    k = kinematics(t)
    mk = markers_at(k)
    heads = (mk["RP1MT"] + mk["RP5MT"]) / 2.0
    c = mk["RHEEL"] + (0.15 + 0.75 * s) * (heads - mk["RHEEL"])
    cop = np.array([c[0], c[1], 0.0])
    tz = 0.002 * fz * math.cos(math.pi * s)
    return force, cop, tz


def plate_axes():
    c, h = PLATE_CENTRE_MM, PLATE_HALF_MM
    corners = np.array([[c[0] + h[0], c[1] - h[1], 0.0], [c[0] - h[0], c[1] - h[1], 0.0],
                        [c[0] - h[0], c[1] + h[1], 0.0], [c[0] + h[0], c[1] + h[1], 0.0]])
    x = unit(corners[0] - corners[1])
    z = unit(np.cross(x, corners[0] - corners[3]))
    return corners, np.column_stack([x, np.cross(z, x), z])


CORNERS_MM, R_PLATE = plate_axes()


def channels(g):
    """Type-2 channels (plate axes; N and N mm about the transducer) from a lab reaction."""
    if g is None:
        return np.zeros(6)
    f, cop, tz = g
    fp = R_PLATE.T @ f
    r = R_PLATE.T @ (cop * 1000.0 - CORNERS_MM.mean(axis=0))
    m_centre = np.cross(r, fp) + R_PLATE.T @ np.array([0.0, 0.0, tz * 1000.0])
    return np.concatenate([fp, m_centre + np.cross(PLATE_ORIGIN_MM, fp)])


def stance_type2(ch, corners_mm, origin_mm):
    """forceplate.rs type 2 (lab force N, COP m, free moment about lab Z N m), numpy port."""
    c = corners_mm / 1000.0
    x = unit(c[0] - c[1])
    z = unit(np.cross(x, c[0] - c[3]))
    r = np.column_stack([x, np.cross(z, x), z])
    o = origin_mm / 1000.0
    if o[2] > 0:
        o = -o
    f, m = ch[:3], ch[3:] / 1000.0
    mc = m - np.cross(o, f)
    rx_, ry_ = -mc[1] / f[2], mc[0] / f[2]
    tzp = mc[2] - (rx_ * f[1] - ry_ * f[0])
    return r @ f, c.mean(axis=0) + r @ np.array([rx_, ry_, 0.0]), (r @ np.array([0.0, 0.0, tzp]))[2]


# ---------------------------------------------------------------- Pinocchio truth and independent Newton-Euler
def pin_solve(k, g):
    data = MODEL.createData()
    fext = pin.StdVec_Force()
    for _ in range(MODEL.njoints):
        fext.append(pin.Force.Zero())
    if g is not None:
        f, cop, tz = g
        rf, a = k["foot"]["R"], k["foot"]["X"]
        fext[JID["foot"]] = pin.Force(rf.T @ f, rf.T @ (np.cross(cop - a, f) + np.array([0.0, 0.0, tz])))
    tau = pin.rnea(MODEL, data, k["q"], k["v"], k["a"], fext)
    pin.forwardKinematics(MODEL, data, k["q"], k["v"], k["a"])  # oMi, v (rnea fills them too)
    return data, tau.copy()


def newton_euler(k, g):
    """stance's proximal_load, foot -> shank -> thigh, from the analytic lab kinematics."""
    if g is None:
        dist = (np.zeros(3), np.zeros(3), np.zeros(3))
    else:
        f, cop, tz = g
        dist = (f, np.array([0.0, 0.0, tz]), cop)
    out = {}
    for b in ["foot", "shank", "thigh"]:
        s, kb = SEG[b], k[b]
        c, _, ac = point(kb, s["com_local"])
        inertia = kb["R"] @ s["inertia"] @ kb["R"].T
        fd, md, rd = dist
        rp = kb["X"]
        force = s["mass"] * ac - s["mass"] * GRAVITY - fd
        moment = inertia @ kb["al"] + np.cross(kb["w"], inertia @ kb["w"]) - np.cross(rp - c, force) - md - np.cross(rd - c, fd)
        out[JOINT_OF[b]] = (force, moment)
        dist = (-force, -moment, rp)
    return out


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    times = np.arange(N_FRAMES) / RATE
    checks = {}

    # ---- kinematics, markers, truth per frame
    per = {key: [] for key in ("k", "g", "data", "tau", "markers")}
    for t in times:
        k = kinematics(t)
        g = ground(t)
        data, tau = pin_solve(k, g)
        per["k"].append(k)
        per["g"].append(g)
        per["data"].append(data)
        per["tau"].append(tau)
        per["markers"].append(markers_at(k))

    # ---- check: Pinocchio's poses equal the analytic ones; v, a equal central differences
    pose_err = 0.0
    for k, data in zip(per["k"], per["data"]):
        for b in BODIES:
            m = data.oMi[JID[b]]
            pose_err = max(pose_err, np.abs(m.translation - k[b]["X"]).max(), np.abs(m.rotation - k[b]["R"]).max())
            w_lab = m.rotation @ data.v[JID[b]].angular
            pose_err = max(pose_err, np.abs(w_lab - k[b]["w"]).max())
    checks["pinocchio_pose_vs_analytic_max"] = pose_err
    assert pose_err < 1e-12, pose_err
    # Central differences with a step of 1e-5 s for v and 1e-7 s for a: the profiles are C2, so at
    # 0.1 s and 1.1 s the jerk jumps and the difference of v is off by about 16 h (rad/s^2).
    h, ha = 1e-5, 1e-7
    dv_err, da_err = 0.0, 0.0
    for t in times[1:-1]:
        km, k0, kp = kinematics(t - h), kinematics(t), kinematics(t + h)
        v_fd = pin.difference(MODEL, km["q"], kp["q"]) / (2 * h)
        a_fd = (kinematics(t + ha)["v"] - kinematics(t - ha)["v"]) / (2 * ha)
        dv_err = max(dv_err, np.abs(v_fd - k0["v"]).max())
        da_err = max(da_err, np.abs(a_fd - k0["a"]).max())
    checks["v_vs_central_difference_of_q_max"] = dv_err
    checks["a_vs_central_difference_of_v_max"] = da_err
    assert dv_err < 1e-7 and da_err < 1e-5, (dv_err, da_err)

    # ---- check: COM accelerations by finite differences of positions (the analytic point() chain)
    com_err = 0.0
    for t in times[1:-1]:
        ks = [kinematics(t + e) for e in (-1e-5, 0.0, 1e-5)]
        for b in ["thigh", "shank", "foot"]:
            p = [point(kk[b], SEG[b]["com_local"]) for kk in ks]
            fd = (p[2][0] - 2 * p[1][0] + p[0][0]) / 1e-10
            com_err = max(com_err, np.abs(fd - p[1][2]).max())
    checks["com_acceleration_vs_second_difference_max"] = com_err
    assert com_err < 1e-3, com_err

    # ---- truth from pin.rnea, and the independent Newton-Euler
    joints = ["hip", "knee", "ankle"]
    body_of_joint = {"hip": "thigh", "knee": "shank", "ankle": "foot"}
    truth = {key: {j: [] for j in joints} for key in ("moment_lab_nm", "moment_distal_nm", "moment_proximal_nm",
                                                      "force_lab_n", "force_distal_n", "power_w", "sagittal_power_w",
                                                      "angles_deg", "cardan_zxy_deg")}
    ne_m_err, ne_f_err, pow_err, ang_err, tau_f_err = 0.0, 0.0, 0.0, 0.0, 0.0
    for k, g, data, tau in zip(per["k"], per["g"], per["data"], per["tau"]):
        ne = newton_euler(k, g)
        for j in joints:
            b = body_of_joint[j]
            jid = JID[b]
            r = data.oMi[jid].rotation
            rpar = data.oMi[JID[PARENT[b]]].rotation
            iv = MODEL.joints[jid].idx_v
            m_local = tau[iv:iv + 3]
            f_local = data.f[jid].linear
            tau_f_err = max(tau_f_err, np.abs(data.f[jid].angular - m_local).max())
            m_lab, f_lab = r @ m_local, r @ f_local
            ne_m_err = max(ne_m_err, np.abs(m_lab - ne[j][1]).max())
            ne_f_err = max(ne_f_err, np.abs(f_lab - ne[j][0]).max())
            w_child = r @ data.v[jid].angular
            w_parent = rpar @ data.v[JID[PARENT[b]]].angular
            power = float(m_lab @ (w_child - w_parent))
            pow_err = max(pow_err, abs(power - float(m_local @ k["v"][iv:iv + 3])))
            z = r[:, 2]
            truth["moment_lab_nm"][j].append(m_lab)
            truth["moment_distal_nm"][j].append(m_local)
            truth["moment_proximal_nm"][j].append(rpar.T @ m_lab)
            truth["force_lab_n"][j].append(f_lab)
            truth["force_distal_n"][j].append(f_local)
            truth["power_w"][j].append(power)
            truth["sagittal_power_w"][j].append(float((m_lab @ z) * ((w_child - w_parent) @ z)))
            truth["angles_deg"][j].append(clinical_deg(j, rpar, r))
            cz = np.degrees(cardan_zxy(rpar, r))
            truth["cardan_zxy_deg"][j].append(cz)
            ang_err = max(ang_err, np.abs(cz - np.degrees(k[b]["cardan"])).max())
    checks["pin_tau_equals_data_f_angular_max"] = tau_f_err
    checks["newton_euler_numpy_vs_pin_moment_max_nm"] = ne_m_err
    checks["newton_euler_numpy_vs_pin_force_max_n"] = ne_f_err
    checks["power_lab_vs_tau_dot_v_max_w"] = pow_err
    checks["angles_from_frames_vs_prescribed_max_deg"] = ang_err
    assert tau_f_err < 1e-9 and ne_m_err < 1e-8 and ne_f_err < 1e-8 and pow_err < 1e-8 and ang_err < 1e-6, checks

    # ---- the C3D files
    static_path, landing_path = OUT / "static.c3d", OUT / "landing.c3d"
    write_c3d(static_path, STATIC_MARKERS, [STATIC_M] * int(RATE), None)
    analog = np.array([channels(ground(s / ANALOG_RATE)) for s in range(N_FRAMES * SPF)])
    write_c3d(landing_path, DYNAMIC_MARKERS, per["markers"], analog)

    # ---- check: stance's reconstruction from the markers equals the model
    st = ezc3d.c3d(str(static_path))
    labels = [s.strip() for s in st["parameters"]["POINT"]["LABELS"]["value"]]
    pts = st["data"]["points"]
    static_read = {m: pts[:3, labels.index(m), :].mean(axis=1) / 1000.0 for m in STATIC_MARKERS}
    checks["static_c3d_readback_max_m"] = max(float(np.abs(static_read[m] - STATIC_M[m]).max()) for m in STATIC_MARKERS)
    assert checks["static_c3d_readback_max_m"] < 1e-12
    stance = StanceModel(static_read)
    cal_err = 0.0
    for key in ("hip_centre", "knee_centre", "ankle_centre", "heel", "toe"):
        cal_err = max(cal_err, np.abs(stance.static[key] - SK[key]).max())
    for b in BODIES:
        cal_err = max(cal_err, np.abs(stance.static[b][0] - SK[b][0]).max(), np.abs(stance.static[b][1] - SK[b][1]).max())
    checks["static_calibration_vs_model_max"] = cal_err
    assert cal_err < 1e-9, cal_err

    def truth_frames(k):
        heel = point(k["foot"], FOOT_AXES_LOCAL_POINT["heel"])[0]
        toe = point(k["foot"], FOOT_AXES_LOCAL_POINT["toe"])[0]
        return {"pelvis": (k["pelvis"]["X"], k["pelvis"]["R"]), "thigh": (k["thigh"]["X"], k["thigh"]["R"]),
                "shank": (k["foot"]["X"], k["shank"]["R"]), "foot": (heel, k["foot"]["R"]),
                "hip_centre": k["thigh"]["X"], "knee_centre": k["shank"]["X"], "ankle_centre": k["foot"]["X"],
                "heel": heel, "toe": toe}

    def frame_error(rec, tru):
        pos = max(np.abs(rec[key] - tru[key]).max() for key in ("hip_centre", "knee_centre", "ankle_centre", "heel", "toe"))
        pos = max(pos, max(np.abs(rec[b][0] - tru[b][0]).max() for b in BODIES))
        rot = max(np.abs(rec[b][1] - tru[b][1]).max() for b in BODIES)
        return pos, rot

    dyn = ezc3d.c3d(str(landing_path), extract_forceplat_data=True)
    dlabels = [s.strip() for s in dyn["parameters"]["POINT"]["LABELS"]["value"]]
    dpts = dyn["data"]["points"]
    e64, e32, a32 = [0.0, 0.0], [0.0, 0.0], 0.0
    for f, k in enumerate(per["k"]):
        tru = truth_frames(k)
        rec = stance.frame(per["markers"][f])
        e64 = [max(a, b) for a, b in zip(e64, frame_error(rec, tru))]
        rec32 = stance.frame({m: dpts[:3, dlabels.index(m), f] / 1000.0 for m in DYNAMIC_MARKERS})
        e32 = [max(a, b) for a, b in zip(e32, frame_error(rec32, tru))]
        for j, (p, d) in {"hip": ("pelvis", "thigh"), "knee": ("thigh", "shank"), "ankle": ("shank", "foot")}.items():
            a32 = max(a32, np.abs(np.array(clinical_deg(j, rec32[p][1], rec32[d][1])) - truth["angles_deg"][j][f]).max())
    checks["dynamic_reconstruction_float64_markers"] = {"position_max_m": e64[0], "axes_max": e64[1]}
    checks["dynamic_reconstruction_c3d_float32_markers"] = {"position_max_m": e32[0], "axes_max": e32[1], "angles_max_deg": a32}
    assert e64[0] < 1e-9 and e64[1] < 1e-9, e64
    assert e32[0] < 1e-5 and e32[1] < 1e-5, e32
    ezc3d_pts_err = max(float(np.abs(dpts[:3, dlabels.index(m), f] / 1000.0 - per["markers"][f][m]).max())
                        for f in range(N_FRAMES) for m in DYNAMIC_MARKERS)
    checks["landing_c3d_marker_float32_rounding_max_m"] = ezc3d_pts_err

    # ---- check: the plate read back gives the prescribed reaction
    plat = dyn["data"]["platform"][0]
    an = dyn["data"]["analogs"][0]
    assert plat["unit_force"] == "N" and plat["unit_moment"] == "Nmm" and plat["unit_position"] == "mm", plat["unit_moment"]
    corners_read = np.array(dyn["parameters"]["FORCE_PLATFORM"]["CORNERS"]["value"])[:, :, 0].T
    origin_read = np.array(dyn["parameters"]["FORCE_PLATFORM"]["ORIGIN"]["value"])[:, 0]
    ef, ec, et, sf, sc, stz = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    n_loaded = 0
    for s in range(N_FRAMES * SPF):
        g = ground(s / ANALOG_RATE)
        if g is None:
            assert np.all(an[:6, s] == 0.0)
            continue
        f, cop, tz = g
        rf, rc, rt = stance_type2(an[:6, s].astype(float), corners_read, origin_read)
        sf, sc, stz = max(sf, np.abs(rf - f).max()), max(sc, np.abs(rc - cop).max()), max(stz, abs(rt - tz))
        if f[2] > 10.0 and s % SPF == 0:
            n_loaded += 1
            ef = max(ef, np.abs(plat["force"][:, s] - f).max())
            ec = max(ec, np.abs(plat["center_of_pressure"][:, s] / 1000.0 - cop).max())
            et = max(et, abs(plat["Tz"][2, s] / 1000.0 - tz))
    checks["plate_ezc3d_at_frames"] = {"frames": n_loaded, "force_max_n": ef, "cop_max_m": ec, "tz_max_nm": et}
    checks["plate_stance_type2_port_all_samples"] = {"force_max_n": sf, "cop_max_m": sc, "tz_max_nm": stz}
    assert ef < 1e-3 and ec < 1e-4 and et < 1e-3 and sf < 1e-3 and sc < 1e-4 and stz < 1e-3, checks

    # ---- informative: stance's chain (limb.rs, derivatives.rs) on the C3D as read, no filtering
    checks["stance_chain_unfiltered_from_c3d"] = stance_chain(stance, dyn, dlabels, truth)

    # ---- truth.json
    write_truth(times, per, truth, checks, static_path, landing_path)
    for key, v in checks.items():
        print(f"{key}: {v}")


def stance_chain(stance, dyn, dlabels, truth):
    """A numpy port of stages/dynamics/src/limb.rs + derivatives.rs run on landing.c3d as ezc3d
    reads it (float32 markers, the plate by the type-2 port at sample 10 f), without filtering:
    what an unfiltered Rust chain should reproduce, and how far 100 Hz differences are from the
    truth. Returns the largest differences from the truth over frames 2..117."""
    pts, an = dyn["data"]["points"], dyn["data"]["analogs"][0]
    lf = [stance.frame({m: pts[:3, dlabels.index(m), f] / 1000.0 for m in DYNAMIC_MARKERS}) for f in range(N_FRAMES)]
    corners = np.array(dyn["parameters"]["FORCE_PLATFORM"]["CORNERS"]["value"])[:, :, 0].T
    origin = np.array(dyn["parameters"]["FORCE_PLATFORM"]["ORIGIN"]["value"])[:, 0]

    def median(v):
        return sorted(v)[len(v) // 2]

    lengths = {"thigh": median([np.linalg.norm(f["hip_centre"] - f["knee_centre"]) for f in lf]),
               "shank": median([np.linalg.norm(f["knee_centre"] - f["ankle_centre"]) for f in lf]),
               "foot": median([np.linalg.norm(f["toe"] - f["heel"]) for f in lf])}
    ends = {"thigh": ("hip_centre", "knee_centre"), "shank": ("knee_centre", "ankle_centre"), "foot": ("heel", "toe")}
    h = 1.0 / RATE

    def vee(m):
        return np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]]) / 2.0

    state = {}
    for b in BODIES:
        ax = [f[b][1] for f in lf]
        w = [None] + [vee((ax[t + 1] - ax[t - 1]) / (2 * h) @ ax[t].T) for t in range(1, N_FRAMES - 1)] + [None]
        al = [None, None] + [(w[t + 1] - w[t - 1]) / (2 * h) for t in range(2, N_FRAMES - 2)] + [None, None]
        state[b] = {"axes": ax, "w": w, "al": al}
        if b in ends:
            mf, cf, *_ = DE_LEVA[b]
            m, length = mf * BODY_MASS, lengths[b]
            a, e = ends[b]
            com = [f[a] + cf * (f[e] - f[a]) for f in lf]
            acc = [None] + [(com[t + 1] - 2 * com[t] + com[t - 1]) / h**2 for t in range(1, N_FRAMES - 1)] + [None]
            state[b].update(mass=m, com=com, acc=acc,
                            inertia=de_leva_inertia(b, m, length))
    err = {j: {"moment_lab_max_nm": 0.0, "force_lab_max_n": 0.0, "power_max_w": 0.0} for j in ("hip", "knee", "ankle")}
    for t in range(2, N_FRAMES - 2):
        f, cop, tz = stance_type2(an[:6, t * SPF].astype(float), corners, origin)
        dist = (f, np.array([0.0, 0.0, tz]), cop) if f[2] > 10.0 else (np.zeros(3), np.zeros(3), lf[t]["heel"])
        for b, j, point_key in (("foot", "ankle", "ankle_centre"), ("shank", "knee", "knee_centre"), ("thigh", "hip", "hip_centre")):
            s = state[b]
            r = s["axes"][t]
            inertia = r @ s["inertia"] @ r.T
            rp = lf[t][point_key]
            fd, md, rd = dist
            force = s["mass"] * s["acc"][t] - s["mass"] * GRAVITY - fd
            moment = (inertia @ s["al"][t] + np.cross(s["w"][t], inertia @ s["w"][t]) - np.cross(rp - s["com"][t], force)
                      - md - np.cross(rd - s["com"][t], fd))
            power = moment @ (s["w"][t] - state[PARENT[b]]["w"][t])
            e = err[j]
            e["moment_lab_max_nm"] = max(e["moment_lab_max_nm"], float(np.abs(moment - truth["moment_lab_nm"][j][t]).max()))
            e["force_lab_max_n"] = max(e["force_lab_max_n"], float(np.abs(force - truth["force_lab_n"][j][t]).max()))
            e["power_max_w"] = max(e["power_max_w"], abs(float(power) - truth["power_w"][j][t]))
            dist = (-force, -moment, rp)
    for j in err:
        err[j]["moment_lab_peak_nm"] = float(np.abs(np.array(truth["moment_lab_nm"][j])).max())
    return err


def write_c3d(path, labels, frames, analog):
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [RATE]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
    c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    pts = np.ones((4, len(labels), len(frames)))
    for f, mk in enumerate(frames):
        for i, m in enumerate(labels):
            pts[:3, i, f] = mk[m] * 1000.0
    c["data"]["points"] = pts
    c.add_parameter("MANUFACTURER", "COMPANY", ["stance"])
    c.add_parameter("MANUFACTURER", "SOFTWARE", ["tests/reference/leg_truth.py (SYNTHETIC)"])
    c.add_parameter("STANCE", "SYNTHETIC", 1)
    c.add_parameter("SUBJECTS", "NAMES", ["LEG_TRUTH"])
    if analog is not None:
        c["parameters"]["ANALOG"]["RATE"]["value"] = [ANALOG_RATE]
        c["parameters"]["ANALOG"]["LABELS"]["value"] = ("Fx1", "Fy1", "Fz1", "Mx1", "My1", "Mz1")
        c["parameters"]["ANALOG"]["UNITS"]["value"] = ["N", "N", "N", "Nmm", "Nmm", "Nmm"]
        c["data"]["analogs"] = analog.T[np.newaxis, :, :]
        # Set the FORCE_PLATFORM parameters ezc3d pre-creates, so they keep their C3D types
        # (add_parameter would store integer lists as FLOAT). Arrays are written first index fastest.
        fp = c["parameters"]["FORCE_PLATFORM"]
        fp["USED"]["value"] = np.array([1])
        fp["TYPE"]["value"] = np.array([2])
        fp["ZERO"]["value"] = np.array([1, 10])
        fp["CHANNEL"]["value"] = np.arange(1, 7).reshape(6, 1)
        fp["CORNERS"]["value"] = CORNERS_MM.T.reshape(3, 4, 1)
        fp["ORIGIN"]["value"] = PLATE_ORIGIN_MM.reshape(3, 1)  # CAL_MATRIX stays ezc3d's empty default
    c.write(str(path))


def vec(v):
    return [float(x) for x in v]


def write_truth(times, per, truth, checks, static_path, landing_path):
    segments = {}
    for b in BODIES:
        s = SEG[b]
        segments[b] = {
            "mass_kg": s["mass"],
            "length_m": s["length"],
            "endpoints": list(ENDPOINTS[b]) if b in ENDPOINTS else None,
            "com_fraction": s["com_fraction"],
            "radii_of_gyration_sagittal_transverse_longitudinal": list(s["rg"]) if s["rg"] else None,
            "com_static_lab_m": vec(s["com_static"]),
            "com_in_joint_frame_m": vec(s["com_local"]),
            "inertia_com_diag_xyz_kgm2": vec(np.diag(s["inertia"])),
        }
    static_frames = {b: {"origin_m": vec(SK[b][0]), "axes_columns": [vec(SK[b][1][:, i]) for i in range(3)]} for b in BODIES}
    frames = {
        "time_s": vec(times),
        "angles_deg": {j: [vec(v) for v in truth["angles_deg"][j]] for j in truth["angles_deg"]},
        "cardan_zxy_deg": {j: [vec(v) for v in truth["cardan_zxy_deg"][j]] for j in truth["cardan_zxy_deg"]},
    }
    for key in ("moment_lab_nm", "moment_distal_nm", "moment_proximal_nm", "force_lab_n", "force_distal_n"):
        frames[key] = {j: [vec(v) for v in truth[key][j]] for j in truth[key]}
    frames["power_w"] = {j: vec(truth["power_w"][j]) for j in truth["power_w"]}
    frames["sagittal_power_w"] = {j: vec(truth["sagittal_power_w"][j]) for j in truth["sagittal_power_w"]}
    frames["grf"] = {
        "force_n": [vec(g[0]) if g else [0.0, 0.0, 0.0] for g in per["g"]],
        "cop_m": [vec(g[1]) if g else None for g in per["g"]],
        "free_moment_z_nm": [float(g[2]) if g else 0.0 for g in per["g"]],
    }
    kin = {"joint_centres_m": {}, "segments": {}}
    for j, b in (("hip", "thigh"), ("knee", "shank"), ("ankle", "foot")):
        kin["joint_centres_m"][j] = [vec(k[b]["X"]) for k in per["k"]]
    kin["heel_m"] = [vec(point(k["foot"], FOOT_AXES_LOCAL_POINT["heel"])[0]) for k in per["k"]]
    kin["toe_m"] = [vec(point(k["foot"], FOOT_AXES_LOCAL_POINT["toe"])[0]) for k in per["k"]]
    for b in BODIES:
        origin = {"pelvis": lambda k: k["pelvis"]["X"], "thigh": lambda k: k["thigh"]["X"],
                  "shank": lambda k: k["foot"]["X"], "foot": lambda k: point(k["foot"], FOOT_AXES_LOCAL_POINT["heel"])[0]}[b]
        kin["segments"][b] = {
            "origin_m": [vec(origin(k)) for k in per["k"]],
            "axes_columns": [[vec(k[b]["R"][:, i]) for i in range(3)] for k in per["k"]],
            "com_m": [vec(point(k[b], SEG[b]["com_local"])[0]) for k in per["k"]],
            "com_acceleration_mps2": [vec(point(k[b], SEG[b]["com_local"])[2]) for k in per["k"]],
            "omega_radps": [vec(k[b]["w"]) for k in per["k"]],
            "alpha_radps2": [vec(k[b]["al"]) for k in per["k"]],
        }
    doc = {
        "description": "SYNTHETIC known-truth single-leg landing (right leg) for stance's inverse dynamics; "
                       "joint loads by pinocchio.rnea. Generated by tests/reference/leg_truth.py.",
        "versions": {"pinocchio": pin.__version__, "ezc3d": getattr(ezc3d, "__version__", "unknown"), "numpy": np.__version__},
        "files": {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in (static_path, landing_path)},
        "conventions": {
            "lab": "metres, X forward (direction of progression), Y left, Z up; gravity (0, 0, -9.81) m/s^2",
            "frames": "per-frame values are at t = frame/100 s, frame 0-based, 120 frames; the motion runs from 0.1 s "
                      "to 1.1 s and the pose is still before and after",
            "segment_axes": "ISB axes as stages/kinematics/src/model.rs (X anterior, Y proximal/long, Z right); "
                            "axes_columns = [X, Y, Z] as lab vectors (the columns of the rotation matrix)",
            "angles_deg": "jcs.rs joint_angles_deg, right side: Cardan Z-X-Y of distal relative to proximal; "
                          "hip [flexion+, adduction+, internal rotation+], knee [flexion+ (= -alpha), adduction (varus)+, "
                          "internal rotation+], ankle [dorsiflexion+, inversion+, internal rotation+]; "
                          "cardan_zxy_deg = raw [alpha, beta, gamma]; proximal of hip = pelvis",
            "loads": "internal load the proximal segment applies on the distal one (newton_euler.rs proximal_load): "
                     "force_lab_n (N) and moment about the joint centre moment_lab_nm (N m) in lab axes; *_distal = "
                     "components in the distal segment's axes (thigh for hip, shank for knee, foot for ankle), "
                     "moment_proximal_nm = components in the proximal segment's axes (pelvis, thigh, shank)",
            "powers": "power_w = M_lab . (omega_distal - omega_proximal) (W); sagittal_power_w = (M . Z_d)((omega_d - omega_p) . Z_d) "
                      "with Z_d the distal segment's Z axis, as limb.rs",
            "grf": "ground reaction on the foot, lab: force_n (N), cop_m on the plate surface z = 0 (null where no contact, "
                   "t < 0.1 s, where force is exactly 0), free_moment_z_nm about lab Z through the COP (N m)",
            "joint_centres": "hip = Harrington 2007 from the static trial, knee = epicondyle midpoint, ankle = malleolus "
                             "midpoint, carried rigidly by the segments; segment origins: pelvis mid-ASIS, thigh hip centre, "
                             "shank ankle centre, foot heel marker",
            "inertia": "de Leva 1996 male, thigh HJC->KJC, shank KJC->AJC, foot HEEL->TOE marker; COM on that line at "
                       "com_fraction from the first endpoint; inertia about the COM diagonal in the segment's ISB axes "
                       "[thigh, shank: Ixx = m (rg_transverse L)^2, Iyy = m (rg_longitudinal L)^2; foot (long along X): "
                       "Ixx = m (rg_longitudinal L)^2, Iyy = m (rg_transverse L)^2; all: Izz = m (rg_sagittal L)^2]; "
                       "com_in_joint_frame_m: COM in the segment's axes from its proximal joint centre (pelvis: mid-ASIS)",
            "markers_m": "exact (float64) dynamic marker positions, lab metres; landing.c3d stores them in float32 mm",
            "c3d": "static.c3d: 100 frames of the static pose (20 markers incl. RLEPI RMEPI RLMAL RMMAL), 100 Hz, mm. "
                   "landing.c3d: 16 tracking markers (no epicondyle/malleolus markers), 100 Hz, mm, residual 0; "
                   "one type-2 plate at 1000 Hz, channels Fx1..Mz1 (N, Nmm) in plate axes (x = lab X, y = -lab Y, "
                   "z = -lab Z) about the transducer, ORIGIN (0, 0, -40) mm, ZERO [1, 10] (all-zero frames); "
                   "analog sample s is at t = s/1000 s; STANCE:SYNTHETIC = 1",
        },
        "subject": {"body_mass_kg": BODY_MASS, "sex": SEX, "side": "right"},
        "rate_hz": RATE, "frames_count": N_FRAMES, "analog_rate_hz": ANALOG_RATE, "contact_time_s": T0,
        "plate": {"corners_mm": [vec(c) for c in CORNERS_MM], "origin_mm": vec(PLATE_ORIGIN_MM),
                  "centre_mm": vec(CORNERS_MM.mean(axis=0))},
        "static": {
            "markers_m": {m: vec(STATIC_M[m]) for m in STATIC_MARKERS},
            "pelvic_depth_m": SK["pelvic_depth_m"], "pelvic_width_m": SK["pelvic_width_m"], "leg_length_m": SK["leg_length_m"],
            "hip_centre_in_pelvis_m": vec(harrington_hip(SK["pelvic_depth_m"], SK["pelvic_width_m"], SK["leg_length_m"])),
            "hip_centre_m": vec(SK["hip_centre"]), "knee_centre_m": vec(SK["knee_centre"]), "ankle_centre_m": vec(SK["ankle_centre"]),
            "segments": static_frames,
        },
        "model": {"segments": segments, "trial_shift_m": vec(SHIFT),
                  "prescribed_cardan_deg": {k: [list(s) for s in v] for k, v in PROFILE.items()},
                  "prescribed_pelvis_translation_m": [list(s) for s in PELVIS_TRANSLATION],
                  "profile": "value(t) = start + change*S(u) + bump*64 u^3 (1-u)^3, S = 10u^3 - 15u^4 + 6u^5, "
                             "u = clip((t - 0.1)/1.0, 0, 1); entries [start, change, bump]"},
        "per_frame": frames,
        "kinematics": kin,
        "markers_m": {m: [vec(mk[m]) for mk in per["markers"]] for m in DYNAMIC_MARKERS},
        "self_check": checks,
    }
    with open(OUT / "truth.json", "w") as fh:
        json.dump(doc, fh, indent=1)
        fh.write("\n")


if __name__ == "__main__":
    main()
