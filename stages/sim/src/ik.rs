//! Inverse kinematics to the simulation model's own 12 coordinates
//! (`stance-sim ik`): the subject's scaled leg — the one `stance-sim`
//! simulates — fitted to each frame's markers by weighted least squares
//! over the model's virtual markers, as OpenSim's InverseKinematics does,
//! warm-started frame to frame.
//!
//! * **The model** is [`crate::subject::subject_leg_with`] for the subject's
//!   sex and mass, its thigh, shank and foot scaled to the static
//!   calibration's segment lengths (`segment_parameters`; the foot's is the
//!   measured foot length where one was given), without wobbling masses (the
//!   skeleton is what markers see).
//! * **The standing pose is the model's zero** (McLean et al. 2008: "a
//!   standing trial was first collected with all joints in the neutral
//!   (assumed zero rotation) position", and the solved rotations are
//!   "normalized to each subject's standing (neutral) pose"). In the static
//!   trial the model's pelvis takes the ISB pelvis frame's axes (X anterior,
//!   Y up, Z right: the Gait2392 pelvis's own), placed so that its right
//!   hip joint lies on the calibration's hip centre; every joint coordinate
//!   is zero. Each tracking marker is then fixed to its segment's body where
//!   the static trial (mean over its frames) puts it — OpenSim's marker
//!   placement with the model's pose given rather than solved. The hip,
//!   knee, ankle and subtalar coordinates of a trial are therefore
//!   normalised to standing by construction.
//! * **Each frame** minimises Σ wᵢ‖pᵢ(q) − mᵢ‖² over the visible markers
//!   (every weight 1) by Levenberg–Marquardt steps on the configuration
//!   (the pelvis's free joint on SE(3), the revolute joints additively),
//!   with the engine's analytic point Jacobians; it starts from the previous
//!   frame's solution, or at the first frame and after a gap from the
//!   standing pose moved onto the pelvis markers (their rigid fit,
//!   `stance_kinematics::pose::fit`) with the hip and knee flexed 0–90° in
//!   16 combinations, keeping the best fit (the straight leg alone can land
//!   a flexed limb in the mirror minimum, thigh turned 180°). A frame needs three visible
//!   pelvis markers and two on each other segment; others are left empty.
//! * **Rates** are central differences of neighbouring solved frames: the
//!   joints' in °/s, the pelvis's velocity in the lab (m/s) and its angular
//!   velocity in lab axes (°/s, from R(t+h)·R(t−h)ᵀ).
//!
//! Right leg only, as the simulation model.

use nalgebra::{DMatrix, DVector, Matrix3, UnitQuaternion, Vector3};
use stance_body::algorithms::{Data, forward_kinematics, point_jacobian};
use stance_body::model::{Model, integrate};
use stance_body::spatial::V3;
use stance_kinematics::jcs::Side;
use stance_kinematics::model::{SubjectModel, Trajectories, limb_frames};

use crate::leg::{LegJoints, joints};

#[derive(Debug, thiserror::Error)]
pub enum IkError {
    #[error("{0}")]
    Input(String),
}

fn input(m: impl Into<String>) -> IkError {
    IkError::Input(m.into())
}

/// A marker fixed in a body of the model: label, body (joint) index, its
/// position in the body's frame (m) and its weight.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelMarker {
    pub label: String,
    pub body: usize,
    pub local: V3,
    pub weight: f64,
}

/// The four segments the markers ride on.
pub const SEGMENTS: [&str; 4] = ["pelvis", "thigh", "shank", "foot"];

/// A model with its markers placed from a standing trial.
#[derive(Debug, Clone)]
pub struct MarkerModel {
    pub model: Model,
    pub markers: Vec<ModelMarker>,
    /// The model's configuration in the standing trial.
    pub standing: Vec<f64>,
}

/// The 12 coordinates of one frame in the units the tables use: the
/// pelvis's origin in the lab (m) and its orientation as a unit quaternion
/// [x, y, z, w] of the free joint; hip flexion, adduction, rotation, knee
/// (Gait2392's sign: negative is flexion), ankle (talocrural, dorsiflexion
/// positive), subtalar (inversion positive), rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coordinates {
    pub pelvis_position: V3,
    pub pelvis_quaternion: [f64; 4],
    pub joints: [f64; 6],
}

/// One solved frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Solved {
    pub q: Vec<f64>,
    /// Per model marker: the distance between the model's marker and the
    /// measured one (m), `None` where the marker was not visible.
    pub residuals: Vec<Option<f64>>,
}

/// An angle in (−π, π]; unchanged (bit for bit) when already in it.
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a > -PI && a <= PI { a } else { a - TAU * ((a - PI) / TAU).ceil() }
}

/// Hip and knee flexions (deg) a fresh start tries, each with each.
pub const START_FLEXIONS_DEG: [f64; 4] = [0.0, 30.0, 60.0, 90.0];

fn segment_body(j: &LegJoints, segment: usize) -> usize {
    [j.pelvis, j.hip[2], j.knee, j.subtalar][segment]
}

/// Mean of the visible samples of a marker, `None` if never visible.
fn mean_position(samples: &[Option<Vector3<f64>>]) -> Option<Vector3<f64>> {
    let seen: Vec<Vector3<f64>> = samples.iter().flatten().copied().collect();
    (!seen.is_empty()).then(|| seen.iter().fold(Vector3::zeros(), |s, v| s + v) / seen.len() as f64)
}

/// The nearest rotation to a matrix (polar decomposition by SVD).
fn nearest_rotation(m: &Matrix3<f64>) -> Matrix3<f64> {
    let svd = m.svd(true, true);
    let (u, vt) = (svd.u.expect("u"), svd.v_t.expect("v_t"));
    let mut r = u * vt;
    if r.determinant() < 0.0 {
        let mut u2 = u;
        u2.column_mut(2).neg_mut();
        r = u2 * vt;
    }
    r
}

/// Place the markers of `subject`'s right-leg segments on `model` from the
/// standing trial `standing` (named `trial` in messages): the model at its
/// zero joint coordinates, the pelvis on the calibration's pelvis frame and
/// hip centre.
pub fn place_markers(model: Model, subject: &SubjectModel, standing: &Trajectories, trial: &str) -> Result<MarkerModel, IkError> {
    let j = joints(&model);
    let (_, limb) = subject
        .limbs
        .iter()
        .find(|(s, _)| *s == Side::Right)
        .ok_or_else(|| input(format!("{trial}: the subject model has no right leg; the simulation model is a right leg")))?;
    let frames: Vec<_> = limb_frames(subject, Side::Right, standing).into_iter().flatten().collect();
    if frames.is_empty() {
        return Err(input(format!("{trial}: no frame of the standing trial has the pelvis and right leg tracked")));
    }
    let n = frames.len() as f64;
    let axes = nearest_rotation(&(frames.iter().fold(Matrix3::zeros(), |s, f| s + f.pelvis.axes) / n));
    let hip = frames.iter().fold(Vector3::zeros(), |s, f| s + f.hip_centre) / n;
    let mut q = model.neutral();
    let pq = model.joints[j.pelvis].idx_q;
    let hip_in_pelvis = model.joints[j.hip[0]].placement.pos;
    let origin = hip - axes * hip_in_pelvis;
    let quat = UnitQuaternion::from_matrix(&axes).into_inner();
    q[pq..pq + 3].copy_from_slice(origin.as_slice());
    q[pq + 3..pq + 7].copy_from_slice(&[quat.i, quat.j, quat.k, quat.w]);
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &q, &vec![0.0; model.nv], &vec![0.0; model.nv]);
    let mut markers = Vec::new();
    let segments = [&subject.pelvis, &limb[0], &limb[1], &limb[2]];
    for (k, segment) in segments.iter().enumerate() {
        let body = segment_body(&j, k);
        let pose = &data.o_m_i[body];
        let mut placed = 0;
        for label in &segment.tracking {
            let Some(samples) = standing.markers.get(label) else { continue };
            let Some(m) = mean_position(samples) else { continue };
            if markers.iter().any(|x: &ModelMarker| &x.label == label) {
                continue;
            }
            markers.push(ModelMarker { label: label.clone(), body, local: pose.rot.transpose() * (m - pose.pos), weight: 1.0 });
            placed += 1;
        }
        let need = if k == 0 { 3 } else { 2 };
        if placed < need {
            return Err(input(format!(
                "{trial}: the {} has {placed} tracking markers seen in the standing trial; inverse kinematics needs {need}",
                SEGMENTS[k]
            )));
        }
    }
    Ok(MarkerModel { model, markers, standing: q })
}

/// The subject's scaled leg (no wobbling masses) with its markers placed
/// from the standing trial: the thigh, shank and foot lengths from the
/// calibration's `segment_parameters`.
pub fn subject_marker_model(
    subject: &stance_kinematics::subject::Subject,
    mass_kg: f64,
    height_m: f64,
    standing: &Trajectories,
    trial: &str,
) -> Result<MarkerModel, IkError> {
    let leg = subject.leg(Side::Right).ok_or_else(|| {
        input(format!("{trial}: subject {}'s model has no right leg; the simulation model is a right leg", subject.subject))
    })?;
    let [thigh, shank, foot] = leg.lengths_m;
    let a =
        crate::subject::Anthropometrics { sex: leg.sex, mass_kg, height_m, thigh_m: Some(thigh), shank_m: Some(shank), foot_m: Some(foot) };
    let model = crate::subject::subject_leg_with(&a, false).map_err(|e| input(format!("subject {}: {e}", subject.subject)))?.model;
    place_markers(model, &subject.model, standing, trial)
}

impl MarkerModel {
    fn joints(&self) -> LegJoints {
        joints(&self.model)
    }

    /// The markers' world positions at `q`.
    pub fn marker_positions(&self, q: &[f64]) -> Vec<V3> {
        let mut data = Data::new(&self.model);
        let zero = vec![0.0; self.model.nv];
        forward_kinematics(&self.model, &mut data, q, &zero, &zero);
        self.markers.iter().map(|m| data.o_m_i[m.body].transform_point(&m.local)).collect()
    }

    /// The standing pose moved rigidly onto the visible pelvis markers.
    fn start(&self, observed: &[Option<V3>]) -> Option<Vec<f64>> {
        let j = self.joints();
        let standing = self.marker_positions(&self.standing);
        let (a, b): (Vec<V3>, Vec<Option<V3>>) =
            self.markers.iter().enumerate().filter(|(_, m)| m.body == j.pelvis).map(|(i, _)| (standing[i], observed[i])).unzip();
        let (fitted, _) = stance_kinematics::pose::fit(&a, &b).ok()?;
        let (r, t) = (fitted.rotation, fitted.translation);
        let mut q = self.standing.clone();
        let pq = self.model.joints[j.pelvis].idx_q;
        let p0 = V3::new(q[pq], q[pq + 1], q[pq + 2]);
        let q0 = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[pq + 6], q[pq + 3], q[pq + 4], q[pq + 5]));
        let rot = UnitQuaternion::from_matrix(&r) * q0;
        let p = r * p0 + t;
        q[pq..pq + 3].copy_from_slice(p.as_slice());
        let v = rot.into_inner();
        q[pq + 3..pq + 7].copy_from_slice(&[v.i, v.j, v.k, v.w]);
        Some(q)
    }

    /// Whether a frame has enough markers: three on the pelvis, two on each
    /// other segment.
    fn enough(&self, observed: &[Option<V3>]) -> bool {
        let j = self.joints();
        (0..4).all(|k| {
            let body = segment_body(&j, k);
            let seen = self.markers.iter().zip(observed).filter(|(m, o)| m.body == body && o.is_some()).count();
            seen >= if k == 0 { 3 } else { 2 }
        })
    }

    /// Weighted squared error and residual vector at `q`.
    fn cost(&self, data: &mut Data, zero: &[f64], q: &[f64], observed: &[Option<V3>]) -> f64 {
        forward_kinematics(&self.model, data, q, zero, zero);
        self.markers
            .iter()
            .zip(observed)
            .filter_map(|(m, o)| Some(m.weight * (data.o_m_i[m.body].transform_point(&m.local) - (*o)?).norm_squared()))
            .sum()
    }

    /// Solve one frame from `q0` (Levenberg–Marquardt).
    pub fn solve_frame(&self, q0: &[f64], observed: &[Option<V3>]) -> Solved {
        let nv = self.model.nv;
        let zero = vec![0.0; nv];
        let mut data = Data::new(&self.model);
        let mut q = q0.to_vec();
        let mut cost = self.cost(&mut data, &zero, &q, observed);
        let mut mu = 1e-6;
        let mut jac = vec![0.0; 6 * nv];
        let mut trial = vec![0.0; q.len()];
        let (mut h, mut g) = (DMatrix::<f64>::zeros(nv, nv), DVector::<f64>::zeros(nv));
        'iterate: for _ in 0..100 {
            forward_kinematics(&self.model, &mut data, &q, &zero, &zero);
            // Normal equations JᵀWJ and JᵀWr over the visible markers.
            h.fill(0.0);
            g.fill(0.0);
            for (m, o) in self.markers.iter().zip(observed) {
                let Some(o) = o else { continue };
                point_jacobian(&self.model, &data, m.body, &m.local, &mut jac);
                let r = data.o_m_i[m.body].transform_point(&m.local) - o;
                for a in 0..nv {
                    let ja = [jac[a], jac[nv + a], jac[2 * nv + a]];
                    g[a] += m.weight * (ja[0] * r.x + ja[1] * r.y + ja[2] * r.z);
                    for b in 0..nv {
                        h[(a, b)] += m.weight * (ja[0] * jac[b] + ja[1] * jac[nv + b] + ja[2] * jac[2 * nv + b]);
                    }
                }
            }
            for _ in 0..20 {
                let mut damped = h.clone();
                for k in 0..nv {
                    damped[(k, k)] += mu * (h[(k, k)] + 1e-9);
                }
                let Some(step) = damped.cholesky().map(|c| c.solve(&(-&g))) else {
                    mu *= 10.0;
                    continue;
                };
                integrate(&self.model, &q, step.as_slice(), 1.0, &mut trial);
                let c = self.cost(&mut data, &zero, &trial, observed);
                if c <= cost {
                    q.copy_from_slice(&trial);
                    cost = c;
                    mu = (mu / 3.0).max(1e-12);
                    if step.amax() < 1e-10 {
                        break 'iterate;
                    }
                    continue 'iterate;
                }
                mu *= 4.0;
            }
            // No step lowers the cost: converged as far as it goes.
            break;
        }
        // The residuals at the solution (the last cost evaluation may have
        // been a rejected trial).
        forward_kinematics(&self.model, &mut data, &q, &zero, &zero);
        let residuals =
            self.markers.iter().zip(observed).map(|(m, o)| o.map(|o| (data.o_m_i[m.body].transform_point(&m.local) - o).norm())).collect();
        Solved { q, residuals }
    }

    /// A frame with no previous solution to start from: solved from the
    /// standing pose moved onto the pelvis markers with the hip and knee
    /// flexed by each of [`START_FLEXIONS_DEG`] in turn, keeping the
    /// smallest weighted error (the earliest start unless a later one is
    /// better by more than one part in 10⁹). From the
    /// straight standing leg alone a flexed limb (a sidestep's flight) can
    /// fall into the mirror minimum with the thigh turned 180°.
    fn solve_fresh(&self, observed: &[Option<V3>]) -> Option<Solved> {
        let base = self.start(observed)?;
        let j = self.joints();
        let (hip, knee) = (self.model.joints[j.hip[0]].idx_q, self.model.joints[j.knee].idx_q);
        let mut best: Option<(f64, Solved)> = None;
        for h in START_FLEXIONS_DEG {
            for k in START_FLEXIONS_DEG {
                let mut q0 = base.clone();
                q0[hip] = h.to_radians();
                // Gait2392's knee angle is minus flexion.
                q0[knee] = -k.to_radians();
                let s = self.solve_frame(&q0, observed);
                // The weighted error at the solution, from its residuals.
                let c: f64 = self.markers.iter().zip(&s.residuals).filter_map(|(m, r)| r.map(|r| m.weight * r * r)).sum();
                // Only a clearly better minimum replaces an earlier start's
                // (the same minimum reached from two starts differs in the
                // last bits).
                if best.as_ref().is_none_or(|(b, _)| c < *b * (1.0 - 1e-9)) {
                    best = Some((c, s));
                }
            }
        }
        // An angle and the angle ± 360° are the same pose but not the same
        // coordinate: a start far from the solution can converge to, say, a
        // hip flexion of −314° for +46°, which would corrupt the trial's
        // mean and SD. Every revolute coordinate is brought into
        // (−180°, 180°]; the frames warm-started from this one follow on
        // continuously.
        best.map(|(_, mut s)| {
            for joint in &self.model.joints {
                if let stance_body::model::JointKind::Revolute { .. } = joint.kind {
                    s.q[joint.idx_q] = wrap_angle(s.q[joint.idx_q]);
                }
            }
            s
        })
    }

    /// The observed positions of the model's markers in frame `f`.
    pub fn observed(&self, t: &Trajectories, f: usize) -> Vec<Option<V3>> {
        self.markers.iter().map(|m| t.markers.get(&m.label).and_then(|s| s[f])).collect()
    }

    /// Solve every frame of a trial, warm-started frame to frame.
    pub fn solve(&self, t: &Trajectories) -> Vec<Option<Solved>> {
        let mut previous: Option<Vec<f64>> = None;
        (0..t.frames)
            .map(|f| {
                let observed = self.observed(t, f);
                if !self.enough(&observed) {
                    previous = None;
                    return None;
                }
                let s = match previous.take() {
                    Some(q0) => self.solve_frame(&q0, &observed),
                    None => self.solve_fresh(&observed)?,
                };
                previous = Some(s.q.clone());
                Some(s)
            })
            .collect()
    }

    /// The 12 coordinates of a configuration.
    pub fn coordinates(&self, q: &[f64]) -> Coordinates {
        coordinates_of(&self.model, q)
    }
}

/// The 12 coordinates of a configuration of the leg model (its first
/// `nq` values; wobbling masses' coordinates after them are ignored).
pub fn coordinates_of(model: &Model, q: &[f64]) -> Coordinates {
    let j = joints(model);
    let pq = model.joints[j.pelvis].idx_q;
    let at = |joint: usize| q[model.joints[joint].idx_q];
    Coordinates {
        pelvis_position: V3::new(q[pq], q[pq + 1], q[pq + 2]),
        pelvis_quaternion: [q[pq + 3], q[pq + 4], q[pq + 5], q[pq + 6]],
        joints: [at(j.hip[0]), at(j.hip[1]), at(j.hip[2]), at(j.knee), at(j.ankle), at(j.subtalar)],
    }
}

impl Coordinates {
    /// The 12 values in `model_coordinates`' units and signs: pelvis
    /// position (m), somersault, tilt, twist, hip flexion, adduction,
    /// rotation, knee flexion (Gait2392's knee angle negated), ankle
    /// dorsiflexion, subtalar inversion (degrees).
    pub fn table_values(&self) -> [f64; 12] {
        let [som, tilt, twist] = crate::scenario::pelvis_angles_deg(&self.pelvis_quaternion);
        let p = self.pelvis_position;
        let [hf, ha, hr, k, a, st] = self.joints.map(f64::to_degrees);
        [p.x, p.y, p.z, som, tilt, twist, hf, ha, hr, -k, a, st]
    }
}

/// The pelvis's rotation matrix from the free joint's quaternion [x, y, z, w].
pub fn pelvis_rotation(quat_xyzw: &[f64; 4]) -> Matrix3<f64> {
    let [x, y, z, w] = *quat_xyzw;
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z)).to_rotation_matrix().into_inner()
}

/// Rates by central differences of neighbouring solved frames (`h` the
/// frame interval): the six joint rates (rad/s), the pelvis's velocity (m/s,
/// lab) and angular velocity (rad/s, lab axes). `None` at the ends and next
/// to unsolved frames.
pub fn rates(c: &[Option<Coordinates>], h: f64) -> Vec<Option<([f64; 6], V3, V3)>> {
    (0..c.len())
        .map(|f| {
            let (a, b) = (c.get(f.checked_sub(1)?)?.as_ref()?, c.get(f + 1)?.as_ref()?);
            c[f].as_ref()?;
            let joints = std::array::from_fn(|k| (b.joints[k] - a.joints[k]) / (2.0 * h));
            let v = (b.pelvis_position - a.pelvis_position) / (2.0 * h);
            let dr = pelvis_rotation(&b.pelvis_quaternion) * pelvis_rotation(&a.pelvis_quaternion).transpose();
            let w = nalgebra::Rotation3::from_matrix_unchecked(dr).scaled_axis() / (2.0 * h);
            Some((joints, v, w))
        })
        .collect()
}

/// The `model_coordinates` table of a solved trial (`times` per frame).
pub fn coordinates_table(
    subject: &str,
    trial: &str,
    times: &[f64],
    solved: &[Option<Solved>],
    mm: &MarkerModel,
) -> Result<arrow_array::RecordBatch, stance_table::builder::BuildError> {
    use stance_table::schema::MODEL_COORDINATES as S;
    let n = solved.len();
    let coords: Vec<Option<Coordinates>> = solved.iter().map(|s| s.as_ref().map(|s| mm.coordinates(&s.q))).collect();
    let h = if times.len() > 1 { (times[times.len() - 1] - times[0]) / (times.len() - 1) as f64 } else { 1.0 };
    let rates = rates(&coords, h);
    let mut b = stance_table::TableBuilder::new(&S, n);
    b.text("subject", subject)?.text("trial", trial)?.text("side", "R")?;
    b.ints("frame", 0..n as i64)?.floats("time_s", times.iter().map(|t| Some(*t)))?;
    let values: Vec<Option<[f64; 12]>> = coords.iter().map(|c| c.map(|c| c.table_values())).collect();
    for (k, column) in S.columns[5..17].iter().enumerate() {
        b.floats(column.name, values.iter().map(|v| v.map(|v| v[k])))?;
    }
    for (k, name) in ["pelvis_qx", "pelvis_qy", "pelvis_qz", "pelvis_qw"].iter().enumerate() {
        b.floats(name, coords.iter().map(|c| c.map(|c| c.pelvis_quaternion[k])))?;
    }
    for (k, name) in ["pelvis_vx_m_s", "pelvis_vy_m_s", "pelvis_vz_m_s"].iter().enumerate() {
        b.floats(name, rates.iter().map(|r| r.map(|r| r.1[k])))?;
    }
    for (k, name) in ["pelvis_wx_deg_s", "pelvis_wy_deg_s", "pelvis_wz_deg_s"].iter().enumerate() {
        b.floats(name, rates.iter().map(|r| r.map(|r| r.2[k].to_degrees())))?;
    }
    let joint_rates = [
        ("hip_flexion_deg_s", 1.0),
        ("hip_adduction_deg_s", 1.0),
        ("hip_rotation_deg_s", 1.0),
        ("knee_flexion_deg_s", -1.0),
        ("ankle_dorsiflexion_deg_s", 1.0),
        ("subtalar_inversion_deg_s", 1.0),
    ];
    for (k, (name, sign)) in joint_rates.iter().enumerate() {
        b.floats(name, rates.iter().map(|r| r.map(|r| sign * r.0[k].to_degrees())))?;
    }
    let errors = |s: &Solved| -> Vec<f64> { s.residuals.iter().flatten().copied().collect() };
    b.floats(
        "rms_marker_error_m",
        solved.iter().map(|s| {
            s.as_ref().map(|s| {
                let e = errors(s);
                (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
            })
        }),
    )?;
    b.floats("max_marker_error_m", solved.iter().map(|s| s.as_ref().map(|s| errors(s).into_iter().fold(0.0, f64::max))))?;
    b.ints("markers_used", solved.iter().map(|s| s.as_ref().map_or(0, |s| errors(s).len() as i64)))?;
    b.finish()
}

/// The `marker_errors` table: per model marker and frame.
pub fn errors_table(
    subject: &str,
    trial: &str,
    times: &[f64],
    solved: &[Option<Solved>],
    mm: &MarkerModel,
) -> Result<arrow_array::RecordBatch, stance_table::builder::BuildError> {
    let j = joints(&mm.model);
    let segment = |body: usize| SEGMENTS[(0..4).find(|&k| segment_body(&j, k) == body).unwrap_or(0)];
    let (mut marker, mut seg, mut frame, mut time, mut error) = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (i, m) in mm.markers.iter().enumerate() {
        for (f, s) in solved.iter().enumerate() {
            marker.push(m.label.as_str());
            seg.push(segment(m.body));
            frame.push(f as i64);
            time.push(Some(times[f]));
            error.push(s.as_ref().and_then(|s| s.residuals[i]));
        }
    }
    let mut b = stance_table::TableBuilder::new(&stance_table::schema::MARKER_ERRORS, marker.len());
    b.text("subject", subject)?.text("trial", trial)?.texts("marker", &marker)?.texts("segment", &seg)?;
    b.ints("frame", frame)?.floats("time_s", time)?.floats("error_m", error)?;
    b.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_wrap_into_minus_pi_to_pi() {
        use std::f64::consts::PI;
        for (a, want) in
            [(0.5, 0.5), (PI, PI), (-PI, PI), (1.5 * PI, -0.5 * PI), (-314f64.to_radians(), 46f64.to_radians()), (5.0 * PI, PI)]
        {
            assert!((wrap_angle(a) - want).abs() < 1e-12, "{a} -> {} (want {want})", wrap_angle(a));
        }
        assert_eq!(wrap_angle(0.3f64.next_up()), 0.3f64.next_up(), "an angle in range is kept bit for bit");
    }
}
