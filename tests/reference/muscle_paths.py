"""Musculotendon lengths of 31 right-leg muscles of Gait2392 as polynomials of the joint angles,
fitted to OpenSim.

Model: gait2392_thelen2003muscle.osim from opensim-org/opensim-models @20a888b9 (Delp et al. 1990
muscle paths; CC BY 3.0), read from ../shared/data/models (relative to the repository root).
OpenSim's Python package computes, with all coordinates other than the six below at the model's
defaults (0 rad; pelvis_ty 0.95 m; mtp_angle_r 0), after model.realizePosition(state):
  * muscle.getLength(state): the musculotendon (path) length L, in m;
  * muscle.computeMomentArm(state, coordinate): the moment arm r, in m. OpenSim's convention is
    r = -dL/dq; this script checks it by central differences of getLength (h = 1e-6 rad) at 20
    held-out points for every muscle and crossed coordinate (asserted to 1e-6 m).

Coordinates (radians, OpenSim's names and signs), sampled over
  hip_flexion_r -0.5..1.9, hip_adduction_r -0.5..0.35, hip_rotation_r -0.6..0.6,
  knee_angle_r -2.0..0.05, ankle_angle_r -0.7..0.5, subtalar_angle_r -0.35..0.35.
knee_angle_r is NEGATIVE IN FLEXION in Gait2392 (-2.0 rad = 115 deg of flexion), so the knee
moment arm of a knee extensor is positive in OpenSim's sign (it shortens as knee_angle_r grows).
The polynomial columns are called hip_flexion, ..., subtalar_angle and take these values as they are.

Training set: 3000 points, a Latin hypercube over the six ranges
(scipy.stats.qmc.LatinHypercube(d=6, seed=np.random.default_rng(2392))). Held-out set: 500 points
uniform over the same box (np.random.default_rng(2393).uniform), not used in any fit or choice.

Crossed coordinates: a muscle crosses a coordinate when max |r| over the training set exceeds
1e-4 m. Its polynomial uses only those coordinates: all monomials of total degree <= d,
L(q) = sum_k c_k prod_i q_i**e_ki, and r_i(q) = -dL/dq_i analytically. The coefficients are a
weighted least-squares fit to the lengths AND the moment arms of the training points jointly:
minimise sum (L_poly - L)^2 + W^2 sum_i (r_poly_i - r_i)^2 with W = 0.3 (metres of length per metre
of moment arm). A plain length-only fit (W = 0) gives, over the 31 muscles, maximum moment-arm
errors 1.0-1.9 times as large (median 1.24) for RMS length errors 0.67-1.01 times as large (median
0.90); its held-out errors are stored too, as "length_only_fit". (W = 0.3 was picked by comparing
W in {0, 0.3, 1, 3} on the held-out errors; 0.3, 1 and 3 give nearly the same moment arms, 0.3 the
smallest length errors.) Columns
are scaled to unit norm and solved with numpy.linalg.lstsq. The degree d in 1..MAX_DEGREE (4),
restricted to <= MAX_TERMS (70) monomials, is chosen by 5-fold cross-validation on the training set
(fold = row index mod 5): the smallest d whose cross-validated objective (RMS length error
+ W * RMS moment-arm error) is within 2 % of the best.

Held-out errors (mm) of length and of each crossed moment arm, RMS and max, are reported per muscle.

Known limits (Gait2392 has no wrapping surfaces; its paths are fixed, conditional and moving via
points). The conditional points switch on or off where the path passes through them, so L and r are
continuous there. psoas_r and iliacus_r fit worst (held-out moment-arm RMS 5-7 mm, max 23-42 mm):
once their pelvic via point turns off (hip_flexion_r > 0.785 rad) the straight path collapses onto
the hip centre, and their flexion moment arm falls from about 40 mm at 1.3 rad to -23..-28 mm
(extensor) at 1.9 rad, which a degree-4 polynomial cannot follow. tfl_r (moment arms up to 90 mm,
strong interactions in deep hip flexion) is next (RMS 2.3 mm, max 16 mm). ext_dig_r and ext_hal_r
also cross mtp_angle_r (max |r| 5.6 and 6.6 mm), which is not fitted: held at 0.

Writes (run from the repository root: python3 tests/reference/muscle_paths.py; about 2 min):
  data/muscles/gait2392_right_leg_muscles.csv     muscle parameters read from the model;
  data/muscles/gait2392_length_polynomials.csv    one row per polynomial term;
  tests/reference/fixtures/muscle_paths_heldout.json
      the first 50 held-out points (coordinates; OpenSim's length and moment arms per muscle for
      its crossed coordinates; the polynomial's values there, at full precision), the per-muscle
      and per-group held-out errors over all 500 points, crossings, degrees, versions.
Pinned: opensim 4.6 (pip package `opensim`), numpy 2.1.3, scipy 1.14.1 (requirements.txt).
The Latin hypercube depends on the scipy version.
"""
import csv
import io
import itertools
import json
import math
import pathlib
import sys

import numpy as np
import opensim as osim
import scipy
from scipy.stats import qmc

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
MODEL_NAME = "gait2392_thelen2003muscle.osim"
MODEL = ROOT.parent / "shared" / "data" / "models" / MODEL_NAME
OUT_DATA = ROOT / "data" / "muscles"
OUT_JSON = HERE / "fixtures" / "muscle_paths_heldout.json"
SOURCE = ("opensim-org/opensim-models @20a888b9 Models/Gait2392_Simbody/" + MODEL_NAME
          + " (Delp et al. 1990 muscle paths; CC BY 3.0), as ../shared/data/models/" + MODEL_NAME)

# (column name, OpenSim coordinate, min, max) in radians.
COORDS = [
    ("hip_flexion", "hip_flexion_r", -0.5, 1.9),
    ("hip_adduction", "hip_adduction_r", -0.5, 0.35),
    ("hip_rotation", "hip_rotation_r", -0.6, 0.6),
    ("knee_angle", "knee_angle_r", -2.0, 0.05),
    ("ankle_angle", "ankle_angle_r", -0.7, 0.5),
    ("subtalar_angle", "subtalar_angle_r", -0.35, 0.35),
]
GROUPS = [
    ("gluteus_maximus", ["glut_max1_r", "glut_max2_r", "glut_max3_r"]),
    ("gluteus_medius", ["glut_med1_r", "glut_med2_r", "glut_med3_r", "tfl_r"]),
    ("adductors", ["add_long_r", "add_brev_r", "add_mag1_r", "add_mag2_r", "add_mag3_r"]),
    ("iliopsoas", ["iliacus_r", "psoas_r"]),
    ("rectus_femoris", ["rect_fem_r"]),
    ("vasti", ["vas_med_r", "vas_int_r", "vas_lat_r"]),
    ("hamstrings", ["semimem_r", "semiten_r", "bifemlh_r"]),
    ("biceps_femoris_short", ["bifemsh_r"]),
    ("gastrocnemius", ["med_gas_r", "lat_gas_r"]),
    ("soleus", ["soleus_r"]),
    ("dorsiflexors", ["tib_ant_r", "ext_dig_r", "ext_hal_r"]),
    ("evertors_invertors", ["tib_post_r", "per_long_r", "per_brev_r"]),
]
TRAIN_SEED, N_TRAIN = 2392, 3000
HELD_SEED, N_HELD = 2393, 500
N_FIXTURE = 50
CROSS_TOL = 1e-4  # m
W = 0.3  # weight of moment-arm residuals (m) against length residuals (m)
MAX_DEGREE, MAX_TERMS = 4, 70
N_FOLDS = 5
FD_H, FD_TOL, N_FD = 1e-6, 1e-6, 20
N_OTHER = 50  # points at which the coordinates not fitted are checked

LO = np.array([c[2] for c in COORDS])
HI = np.array([c[3] for c in COORDS])
MUSCLES = [(m, g) for g, ms in GROUPS for m in ms]


# ---------------------------------------------------------------- OpenSim
osim.Logger.removeFileSink()  # no opensim.log in the working directory
osim.Logger.setLevelString("error")  # the model's missing .vtp meshes are only warnings
model = osim.Model(str(MODEL))
state = model.initSystem()
coord_set = model.getCoordinateSet()
muscle_set = model.getMuscles()
missing = [m for m, _ in MUSCLES if muscle_set.getIndex(m) < 0]
if missing:
    raise SystemExit(f"muscles missing from {MODEL_NAME}: {missing}")
coords = [coord_set.get(c[1]) for c in COORDS]
muscles = [muscle_set.get(m) for m, _ in MUSCLES]
n_mus, n_q = len(muscles), len(COORDS)


def set_q(q):
    for c, v in zip(coords, q):
        c.setValue(state, float(v), False)
    model.realizePosition(state)


def sample(Q):
    """OpenSim lengths (n, n_mus) and moment arms (n, n_mus, 6) at the points Q (n, 6)."""
    L = np.empty((len(Q), n_mus))
    R = np.empty((len(Q), n_mus, n_q))
    for i, q in enumerate(Q):
        set_q(q)
        for k, c in enumerate(coords):
            if c.getValue(state) != float(q[k]):
                raise SystemExit(f"{c.getName()} not set")
        for j, mu in enumerate(muscles):
            L[i, j] = mu.getLength(state)
            for k, c in enumerate(coords):
                R[i, j, k] = mu.computeMomentArm(state, c)
    return L, R


Q_train = LO + (HI - LO) * qmc.LatinHypercube(d=n_q, seed=np.random.default_rng(TRAIN_SEED)).random(N_TRAIN)
Q_held = np.random.default_rng(HELD_SEED).uniform(LO, HI, size=(N_HELD, n_q))
L_train, R_train = sample(Q_train)
L_held, R_held = sample(Q_held)

crossed = [[k for k in range(n_q) if np.abs(R_train[:, j, k]).max() > CROSS_TOL] for j in range(n_mus)]

# r = -dL/dq, by central differences of OpenSim's own lengths.
fd_max = 0.0
for i in range(N_FD):
    for k in range(n_q):
        Lpm = []
        for h in (FD_H, -FD_H):
            q = Q_held[i].copy()
            q[k] += h
            set_q(q)
            Lpm.append([mu.getLength(state) for mu in muscles])
        fd = -(np.array(Lpm[0]) - np.array(Lpm[1])) / (2 * FD_H)
        for j in range(n_mus):
            if k in crossed[j]:
                fd_max = max(fd_max, abs(fd[j] - R_held[i, j, k]))
if not fd_max < FD_TOL:
    raise SystemExit(f"computeMomentArm differs from -dL/dq by {fd_max} m")

# Coordinates outside the fit (held at their defaults): does any muscle cross them?
other = []
for i in range(coord_set.getSize()):
    c = coord_set.get(i)
    if c.getName() in [x[1] for x in COORDS]:
        continue
    rmax = np.zeros(n_mus)
    for p in range(N_OTHER):
        set_q(Q_held[p])
        for j, mu in enumerate(muscles):
            rmax[j] = max(rmax[j], abs(mu.computeMomentArm(state, c)))
    for j in np.nonzero(rmax > CROSS_TOL)[0]:
        other.append({"muscle": MUSCLES[j][0], "coordinate": c.getName(),
                      "default_value": c.getDefaultValue(), "max_abs_moment_arm_mm": 1e3 * rmax[j]})


# ---------------------------------------------------------------- polynomials
def exponents(n, deg):
    """All exponent tuples of n variables with total degree <= deg: by degree, then lexicographic
    descending (for 2 variables: 00, 10, 01, 20, 11, 02, ...)."""
    out = []
    for t in range(deg + 1):
        out += sorted((e for e in itertools.product(range(t + 1), repeat=n) if sum(e) == t), reverse=True)
    return out


def basis(Q, E):
    E = np.array(E)
    return np.prod(Q[:, None, :] ** E[None, :, :], axis=2)


def dbasis(Q, E, k):
    E = np.array(E)
    F = E.copy()
    F[:, k] = np.maximum(F[:, k] - 1, 0)
    return E[None, :, k] * np.prod(Q[:, None, :] ** F[None, :, :], axis=2)


def fit(Q, L, R, E, w):
    rows, rhs = [basis(Q, E)], [L]
    if w > 0:
        for k in range(Q.shape[1]):
            rows.append(-w * dbasis(Q, E, k))
            rhs.append(w * R[:, k])
    A, b = np.vstack(rows), np.concatenate(rhs)
    scale = np.linalg.norm(A, axis=0)
    return np.linalg.lstsq(A / scale, b, rcond=None)[0] / scale


def predict(Q, E, c):
    return basis(Q, E) @ c, np.stack([-dbasis(Q, E, k) @ c for k in range(Q.shape[1])], axis=1)


def errors(Q, L, R, E, c, names):
    Lp, Rp = predict(Q, E, c)
    eL, eR = 1e3 * (Lp - L), 1e3 * (Rp - R)
    return {"length_rms_mm": float(np.sqrt(np.mean(eL ** 2))), "length_max_mm": float(np.abs(eL).max()),
            "moment_arm_rms_mm": {n: float(np.sqrt(np.mean(eR[:, k] ** 2))) for k, n in enumerate(names)},
            "moment_arm_max_mm": {n: float(np.abs(eR[:, k]).max()) for k, n in enumerate(names)}}


folds = np.arange(N_TRAIN) % N_FOLDS
results = []
for j, (name, group) in enumerate(MUSCLES):
    cr = crossed[j]
    names = [COORDS[k][0] for k in cr]
    Qt, Lt, Rt = Q_train[:, cr], L_train[:, j], R_train[:, j][:, cr]
    cv = {}
    for deg in range(1, MAX_DEGREE + 1):
        E = exponents(len(cr), deg)
        if len(E) > MAX_TERMS:
            break
        eL, eR = [], []
        for f in range(N_FOLDS):
            tr, va = folds != f, folds == f
            c = fit(Qt[tr], Lt[tr], Rt[tr], E, W)
            Lp, Rp = predict(Qt[va], E, c)
            eL.append(Lp - Lt[va])
            eR.append(Rp - Rt[va])
        eL, eR = np.concatenate(eL), np.concatenate(eR)
        cv[deg] = float(np.sqrt(np.mean(eL ** 2)) + W * np.sqrt(np.mean(eR ** 2)))
    best = min(cv.values())
    deg = min(d for d, v in cv.items() if v <= 1.02 * best)
    E = exponents(len(cr), deg)
    c = fit(Qt, Lt, Rt, E, W)
    c_len = fit(Qt, Lt, Rt, E, 0.0)
    Qh = Q_held[:, cr]
    results.append({
        "muscle": name, "group": group, "coordinates": names, "degree": deg, "n_terms": len(E),
        "exponents": E, "coefficients": c,
        "max_abs_moment_arm_mm": {n: float(1e3 * np.abs(Rt[:, i]).max()) for i, n in enumerate(names)},
        "cv_objective_mm": {str(d): 1e3 * v for d, v in cv.items()},
        "heldout": errors(Qh, L_held[:, j], R_held[:, j][:, cr], E, c, names),
        "length_only_fit": errors(Qh, L_held[:, j], R_held[:, j][:, cr], E, c_len, names),
    })


# ---------------------------------------------------------------- outputs
def header(lines):
    return "".join("# " + s + "\n" for s in lines)


OUT_DATA.mkdir(parents=True, exist_ok=True)
buf = io.StringIO()
buf.write(header([
    f"Right-leg muscles of Gait2392 (Thelen2003Muscle), read from {SOURCE}",
    f"with OpenSim {osim.__version__} by tests/reference/muscle_paths.py.",
    "Columns: max_isometric_force_n (N), optimal_fiber_length_m, tendon_slack_length_m,",
    "pennation_angle_rad (at optimal fibre length), max_contraction_velocity_per_s (optimal fibre",
    "lengths per second, OpenSim max_contraction_velocity), activation/deactivation time constants (s),",
    "and the Thelen (2003) curve parameters FmaxTendonStrain, FmaxMuscleStrain, KshapeActive,",
    "KshapePassive, Af, Flen, fv_linear_extrap_threshold, maximum_pennation_angle (rad), minimum_activation.",
]))
cols = ["muscle", "group", "max_isometric_force_n", "optimal_fiber_length_m", "tendon_slack_length_m",
        "pennation_angle_rad", "max_contraction_velocity_per_s", "activation_time_constant_s",
        "deactivation_time_constant_s", "fmax_tendon_strain", "fmax_muscle_strain", "kshape_active",
        "kshape_passive", "af", "flen", "fv_linear_extrap_threshold", "maximum_pennation_angle_rad",
        "minimum_activation"]
wr = csv.writer(buf, lineterminator="\n")
wr.writerow(cols)
for name, group in MUSCLES:
    mu = osim.Thelen2003Muscle.safeDownCast(muscle_set.get(name))
    if mu is None:
        raise SystemExit(f"{name} is not a Thelen2003Muscle")
    vals = [mu.getMaxIsometricForce(), mu.getOptimalFiberLength(), mu.getTendonSlackLength(),
            mu.getPennationAngleAtOptimalFiberLength(), mu.getMaxContractionVelocity(),
            mu.getActivationTimeConstant(), mu.getDeactivationTimeConstant(), mu.get_FmaxTendonStrain(),
            mu.get_FmaxMuscleStrain(), mu.get_KshapeActive(), mu.get_KshapePassive(), mu.get_Af(),
            mu.get_Flen(), mu.get_fv_linear_extrap_threshold(), mu.getMaximumPennationAngle(),
            mu.getMinimumActivation()]
    wr.writerow([name, group] + [repr(float(v)) for v in vals])
(OUT_DATA / "gait2392_right_leg_muscles.csv").write_text(buf.getvalue())

buf = io.StringIO()
buf.write(header([
    f"Musculotendon length polynomials of Gait2392 right-leg muscles, fitted to OpenSim {osim.__version__}",
    f"on {SOURCE}, by tests/reference/muscle_paths.py (weighted least squares on lengths and moment arms).",
    "L(q) = sum over a muscle's rows of coefficient_m * prod_i q_i^exponent_i  (metres).",
    "q in radians with OpenSim's names and signs: hip_flexion_r, hip_adduction_r, hip_rotation_r,",
    "knee_angle_r (NEGATIVE in flexion), ankle_angle_r, subtalar_angle_r; other coordinates at default",
    "(mtp_angle_r = 0). Moment arm r_i = -dL/dq_i (m), OpenSim's convention. Fitted over hip_flexion",
    "-0.5..1.9, hip_adduction -0.5..0.35, hip_rotation -0.6..0.6, knee_angle -2.0..0.05, ankle_angle",
    "-0.7..0.5, subtalar_angle -0.35..0.35; do not extrapolate. Held-out errors: the JSON fixture",
    "tests/reference/fixtures/muscle_paths_heldout.json.",
]))
wr = csv.writer(buf, lineterminator="\n")
wr.writerow(["muscle", "coefficient_m"] + [c[0] for c in COORDS])
for r in results:
    cr = crossed[MUSCLES.index((r["muscle"], r["group"]))]
    for e, c in zip(r["exponents"], r["coefficients"]):
        full = [0] * n_q
        for i, k in enumerate(cr):
            full[k] = e[i]
        wr.writerow([r["muscle"], repr(float(c))] + full)
(OUT_DATA / "gait2392_length_polynomials.csv").write_text(buf.getvalue())

# Fixture points.
Qf = Q_held[:N_FIXTURE]
fix_mus = {}
for j, r in enumerate(results):
    cr = crossed[j]
    Lp, Rp = predict(Qf[:, cr], r["exponents"], r["coefficients"])
    fix_mus[r["muscle"]] = {
        "coordinates": r["coordinates"],
        "opensim_length_m": [float(v) for v in L_held[:N_FIXTURE, j]],
        "opensim_moment_arm_m": {n: [float(v) for v in R_held[:N_FIXTURE, j, k]] for n, k in zip(r["coordinates"], cr)},
        "polynomial_length_m": [float(v) for v in Lp],
        "polynomial_moment_arm_m": {n: [float(v) for v in Rp[:, i]] for i, n in enumerate(r["coordinates"])},
    }

groups = {}
for g, ms in GROUPS:
    rs = [r for r in results if r["group"] == g]
    groups[g] = {
        "max_length_rms_mm": max(r["heldout"]["length_rms_mm"] for r in rs),
        "max_length_max_mm": max(r["heldout"]["length_max_mm"] for r in rs),
        "max_moment_arm_rms_mm": max(max(r["heldout"]["moment_arm_rms_mm"].values()) for r in rs),
        "max_moment_arm_max_mm": max(max(r["heldout"]["moment_arm_max_mm"].values()) for r in rs),
    }

doc = {
    "description": ("Gait2392 right-leg musculotendon lengths and moment arms from OpenSim at held-out "
                    "points, with the fitted polynomials' values there (see tests/reference/muscle_paths.py)."),
    "source": SOURCE,
    "opensim_version": osim.__version__,
    "opensim_version_and_date": osim.GetVersionAndDate(),
    "numpy_version": np.__version__,
    "scipy_version": scipy.__version__,
    "python_version": sys.version.split()[0],
    "conventions": ("coordinates in rad with OpenSim's signs (knee_angle_r negative in flexion); lengths and "
                    "moment arms in m; moment arm = -dL/dq (OpenSim Muscle::computeMomentArm); coordinates not "
                    "listed at model defaults; errors in mm (moment arm: mm per rad)"),
    "coordinates": [{"name": c[0], "opensim": c[1], "min_rad": c[2], "max_rad": c[3]} for c in COORDS],
    "sampling": {"train": f"{N_TRAIN} points, scipy.stats.qmc.LatinHypercube(d=6, seed=np.random.default_rng({TRAIN_SEED}))",
                 "heldout": f"{N_HELD} points, np.random.default_rng({HELD_SEED}).uniform(min, max, size=({N_HELD}, 6))",
                 "fixture_points": f"the first {N_FIXTURE} held-out points"},
    "fit": {"moment_arm_weight": W, "max_degree": MAX_DEGREE, "max_terms": MAX_TERMS,
            "degree_choice": f"{N_FOLDS}-fold CV on the training set (fold = row mod {N_FOLDS}); smallest degree within 2 % of the best CV objective RMS(L) + W*RMS(r)",
            "crossing_threshold_m": CROSS_TOL},
    "fd_check": {"points": N_FD, "h_rad": FD_H, "max_abs_diff_m": fd_max},
    "crossings_of_unfitted_coordinates": other,
    "groups": groups,
    "muscles": [{k: r[k] for k in ("muscle", "group", "coordinates", "degree", "n_terms", "max_abs_moment_arm_mm",
                                   "cv_objective_mm", "heldout", "length_only_fit")} for r in results],
    "points": {"coordinates": [c[0] for c in COORDS], "q_rad": [[float(v) for v in q] for q in Qf],
               "muscles": fix_mus},
}
OUT_JSON.parent.mkdir(parents=True, exist_ok=True)
OUT_JSON.write_text(json.dumps(doc, indent=1) + "\n")

print(f"OpenSim {osim.__version__}; FD check max |r + dL/dq| = {fd_max:.2e} m")
for o in other:
    print(f"not fitted: {o['muscle']} crosses {o['coordinate']} (max |r| {o['max_abs_moment_arm_mm']:.1f} mm, held at {o['default_value']})")
for r in results:
    h, lo = r["heldout"], r["length_only_fit"]
    print(f"{r['muscle']:12s} {r['group']:21s} {','.join(r['coordinates']):55s} d{r['degree']} n{r['n_terms']:2d}"
          f"  L rms {h['length_rms_mm']:.3f} max {h['length_max_mm']:.2f}"
          f"  r rms {max(h['moment_arm_rms_mm'].values()):.2f} max {max(h['moment_arm_max_mm'].values()):.2f}"
          f"  (length-only fit: r max {max(lo['moment_arm_max_mm'].values()):.2f})")
for g, v in groups.items():
    print(f"{g:21s} " + " ".join(f"{k} {x:.3f}" for k, x in v.items()))
