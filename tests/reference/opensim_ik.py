"""OpenSim 4.6's InverseKinematicsSolver on the problem stance's inverse kinematics solves.

SYNTHETIC data. Reads tests/reference/fixtures/opensim_ik/problem.json (written by
`STANCE_WRITE_OPENSIM_IK=1 cargo test -p stance-synth --test ik write_the_opensim_problem`):
stance-sim's scaled 12-DoF right leg (joints with their placements and axes), the markers
fixed in its bodies, and one synthetic drop landing's measured markers. Builds the same
model in OpenSim (a FreeJoint pelvis; each revolute joint a PinJoint whose frames turn its
Z axis onto the joint's axis), adds the markers, and tracks every frame with
InverseKinematicsSolver (all marker weights 1, accuracy 1e-10), starting from the standing
pose and warm-starting frame to frame, as OpenSim's InverseKinematicsTool does.

Writes tests/reference/fixtures/opensim_ik/opensim.json: per frame the revolute coordinates
(rad, by stance's joint names), the pelvis origin (m) and rotation matrix (lab), and the
RMS marker error (m). Run from the repository root:

    python3 tests/reference/opensim_ik.py

Needs opensim==4.6 and numpy (requirements.txt). Deterministic.
"""
import json
import math
import pathlib

import numpy as np
import opensim as osim

HERE = pathlib.Path(__file__).resolve().parent
DIR = HERE / "fixtures" / "opensim_ik"


def rotation_onto_z(axis):
    """A rotation matrix whose Z column is the unit axis."""
    z = np.asarray(axis, float) / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return np.column_stack([x, y, z])


def body_fixed_xyz(r):
    """Body-fixed X-Y-Z angles of a rotation matrix (OpenSim's FreeJoint / Simbody's default)."""
    beta = math.asin(max(-1.0, min(1.0, r[0, 2])))
    alpha = math.atan2(-r[1, 2], r[2, 2])
    gamma = math.atan2(-r[0, 1], r[0, 0])
    return alpha, beta, gamma


def build(problem):
    model = osim.Model()
    model.setName("stance_right_leg")
    bodies = {}
    for j in problem["joints"]:
        body = osim.Body(j["name"], 1.0, osim.Vec3(0), osim.Inertia(0.01, 0.01, 0.01))
        model.addBody(body)
        bodies[j["name"]] = body
        parent = model.getGround() if j["parent"] is None else bodies[j["parent"]]
        if j["kind"] == "free":
            joint = osim.FreeJoint(j["name"] + "_joint", parent, body)
        else:
            # The pin turns about its frames' Z: orient both frames so Z is the joint's axis
            # (given in the child body's frame, which the placement rotates into the parent's).
            ra = rotation_onto_z(j["axis"])
            placement = np.asarray(j["placement_rotation"], float)
            joint = osim.PinJoint(j["name"] + "_joint",
                                  parent, osim.Vec3(*j["placement_position_m"]), osim.Vec3(*body_fixed_xyz(placement @ ra)),
                                  body, osim.Vec3(0), osim.Vec3(*body_fixed_xyz(ra)))
            joint.updCoordinate().setName(j["name"])
            joint.updCoordinate().setRangeMin(-10.0)
            joint.updCoordinate().setRangeMax(10.0)
        model.addJoint(joint)
    for m in problem["markers"]:
        model.addMarker(osim.Marker(m["label"], bodies[m["body"]], osim.Vec3(*m["local_m"])))
    model.finalizeConnections()
    return model


def load():
    return json.loads((DIR / "problem.json").read_text())


def prepare(problem):
    """The OpenSim model, its solver and a state at the first frame, assembled from standing."""
    model = build(problem)
    state = model.initSystem()
    labels = [m["label"] for m in problem["markers"]]
    rate = problem["rate_hz"]
    table = osim.TimeSeriesTableVec3()
    table.setColumnLabels(labels)
    for f, frame in enumerate(problem["frames_m"]):
        row = osim.RowVectorVec3(len(labels))
        for i, p in enumerate(frame):
            row[i] = osim.Vec3(*p) if p is not None else osim.Vec3(float("nan"))
        table.appendRow(f / rate, row)
    table.addTableMetaDataString("DataRate", str(rate))
    table.addTableMetaDataString("Units", "m")
    weights = osim.SetMarkerWeights()
    for label in labels:
        weights.cloneAndAppend(osim.MarkerWeight(label, 1.0))
    markers_ref = osim.MarkersReference(table, weights)
    coords_ref = osim.SimTKArrayCoordinateReference()
    solver = osim.InverseKinematicsSolver(model, markers_ref, coords_ref, math.inf)
    solver.setAccuracy(1e-10)
    # Start from the standing pose: the pelvis where stance stands it, every joint at zero.
    free = model.getJointSet().get(problem["joints"][0]["name"] + "_joint")
    pelvis_r = np.asarray(problem["standing"]["pelvis_rotation"], float)
    angles = body_fixed_xyz(pelvis_r)
    for k in range(3):
        free.get_coordinates(k).setValue(state, angles[k], False)
        free.get_coordinates(3 + k).setValue(state, problem["standing"]["pelvis_position_m"][k], False)
    for j in problem["joints"][1:]:
        model.getCoordinateSet().get(j["name"]).setValue(state, 0.0, False)
    times = list(table.getIndependentColumn())
    state.setTime(times[0])
    solver.assemble(state)
    return {"problem": problem, "model": model, "solver": solver, "state": state, "times": times}


def track(prepared, record=True):
    """Track every frame (warm-started); with `record`, each frame's coordinates and errors."""
    problem, model, solver, state = prepared["problem"], prepared["model"], prepared["solver"], prepared["state"]
    pelvis_body = model.getBodySet().get(problem["joints"][0]["name"])
    out = []
    for t in prepared["times"]:
        state.setTime(t)
        solver.track(state)
        if not record:
            out.append(None)
            continue
        model.realizePosition(state)
        coords = {j["name"]: model.getCoordinateSet().get(j["name"]).getValue(state) for j in problem["joints"][1:]}
        xf = pelvis_body.getTransformInGround(state)
        p = xf.p()
        rm = xf.R().asMat33()
        rot = [[rm.get(i, j) for j in range(3)] for i in range(3)]
        errors = [solver.computeCurrentMarkerError(solver.getMarkerNameForIndex(i)) for i in range(solver.getNumMarkersInUse())]
        out.append({
            "time_s": t,
            "coordinates_rad": coords,
            "pelvis_position_m": [p.get(0), p.get(1), p.get(2)],
            "pelvis_rotation": rot,
            "rms_marker_error_m": math.sqrt(sum(e * e for e in errors) / len(errors)),
        })
    return out


def main():
    out = track(prepare(load()))
    doc = {
        "description": "OpenSim's InverseKinematicsSolver on problem.json (see tests/reference/opensim_ik.py)",
        "versions": {"opensim": osim.GetVersion(), "numpy": np.__version__},
        "problem_sha256": __import__("hashlib").sha256((DIR / "problem.json").read_bytes()).hexdigest(),
        "accuracy": 1e-10,
        "frames": out,
    }
    (DIR / "opensim.json").write_text(json.dumps(doc, indent=1) + "\n")
    worst = max(f["rms_marker_error_m"] for f in out)
    print(f"{len(out)} frames; worst RMS marker error {worst * 1e3:.3f} mm")


if __name__ == "__main__":
    main()
