//! Static calibration and per-frame segment kinematics (CAST, as Visual3D).
//!
//! **Calibration** (static trial): each segment's technical frame is the lab
//! orientation at its tracking markers' centroid; the tracking markers and
//! the anatomical landmarks are stored in it. Joint centres:
//! * hip — Harrington et al. (2007, J. Biomech. 40:595–602), the regression
//!   on pelvic depth PD (mid-ASIS to sacrum), pelvic width PW (ASIS to ASIS)
//!   and leg length LL (ASIS to medial malleolus), in mm in the ISB pelvis
//!   frame from mid-ASIS: x = −0.24·PD − 9.9, y = −0.16·PW − 0.04·LL − 7.1,
//!   z = ±(0.28·PD + 0.16·PW + 7.9);
//! * knee — midpoint of the epicondyles; ankle — midpoint of the malleoli.
//!
//! **Per frame**: each cluster's pose (Söderkvist & Wedin) carries its
//! landmarks into the lab; anatomical frames follow Wu et al. (2002), axes
//! X anterior, Y superior, Z right:
//! * pelvis: origin mid-ASIS, Z from left to right ASIS, Y ⟂ to the plane
//!   of the ASISs and the sacrum;
//! * thigh: origin hip centre, Y from knee to hip centre, Z in the plane of
//!   Y and the epicondyles pointing right;
//! * shank: origin ankle centre, Y from ankle to knee centre, Z in the plane
//!   of Y and the malleoli pointing right;
//! * foot: origin heel, X from heel towards the metatarsal heads' midpoint,
//!   Z in the plane of X and the metatarsal heads pointing right.
//!
//! Joint angles are then [`crate::jcs`]'s.

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Vector3};

use crate::jcs::{Joint, Side, joint_angles_deg};
use crate::markerset::{MarkerSet, label};
use crate::pose::fit;

/// Marker trajectories: label → position per frame (metres, lab).
#[derive(Debug, Clone, Default)]
pub struct Trajectories {
    pub frames: usize,
    pub rate_hz: f64,
    pub markers: BTreeMap<String, Vec<Option<Vector3<f64>>>>,
}

impl Trajectories {
    /// From a `markers` table (metres, long layout).
    pub fn from_table(table: &stance_table::Table) -> Result<Trajectories, stance_table::TableError> {
        let (marker, frame, time) = (table.str("marker")?, table.i64("frame")?, table.f64("time_s")?);
        let (x, y, z) = (table.f64("x_m")?, table.f64("y_m")?, table.f64("z_m")?);
        use arrow_array::Array;
        let frames = (0..table.num_rows()).map(|r| frame.value(r) + 1).max().unwrap_or(0).max(0) as usize;
        let mut t = Trajectories { frames, ..Default::default() };
        let (mut t0, mut t1) = (None::<(i64, f64)>, None::<(i64, f64)>);
        for r in 0..table.num_rows() {
            let f = frame.value(r);
            if f < 0 {
                continue;
            }
            let track = t.markers.entry(marker.value(r).to_string()).or_insert_with(|| vec![None; frames]);
            if x.is_valid(r) && y.is_valid(r) && z.is_valid(r) {
                track[f as usize] = Some(Vector3::new(x.value(r), y.value(r), z.value(r)));
            }
            let tv = (f, time.value(r));
            if t0.is_none_or(|a| f < a.0) {
                t0 = Some(tv);
            }
            if t1.is_none_or(|a| f > a.0) {
                t1 = Some(tv);
            }
        }
        if let (Some(a), Some(b)) = (t0, t1)
            && b.0 > a.0
        {
            t.rate_hz = (b.0 - a.0) as f64 / (b.1 - a.1);
        }
        Ok(t)
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ModelError {
    #[error("{trial}: segment `{segment}`: marker `{marker}` ({role}) is not in the trial")]
    Missing { trial: String, segment: String, marker: String, role: String },
    #[error("{trial}: segment `{segment}`: marker `{marker}` ({role}) is never visible")]
    NeverVisible { trial: String, segment: String, marker: String, role: String },
    #[error("{trial}: segment `{segment}` is not tracked in any frame (fewer than 3 of its markers {markers:?} visible at once; absent from the trial: {absent:?})")]
    Untracked { trial: String, segment: String, markers: Vec<String>, absent: Vec<String> },
}

#[derive(Debug, Clone, PartialEq)]
pub struct SegmentModel {
    pub name: String,
    pub tracking: Vec<String>,
    pub local_tracking: Vec<Vector3<f64>>,
    pub local_landmarks: BTreeMap<String, Vector3<f64>>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SubjectModel {
    pub pelvis: SegmentModel,
    /// thigh, shank, foot for each side calibrated.
    pub limbs: Vec<(Side, [SegmentModel; 3])>,
    pub pelvic_width_m: f64,
    pub pelvic_depth_m: f64,
}

fn side_char(side: Side) -> char {
    match side {
        Side::Right => 'R',
        Side::Left => 'L',
    }
}

fn side_name(side: Side) -> &'static str {
    match side {
        Side::Right => "right",
        Side::Left => "left",
    }
}

fn mean_position(t: &Trajectories, trial: &str, segment: &str, marker: &str, role: &str) -> Result<Vector3<f64>, ModelError> {
    let Some(track) = t.markers.get(marker) else {
        return Err(ModelError::Missing { trial: trial.into(), segment: segment.into(), marker: marker.into(), role: role.into() });
    };
    let valid: Vec<Vector3<f64>> = track.iter().flatten().copied().collect();
    if valid.is_empty() {
        return Err(ModelError::NeverVisible { trial: trial.into(), segment: segment.into(), marker: marker.into(), role: role.into() });
    }
    Ok(valid.iter().fold(Vector3::zeros(), |s, v| s + v) / valid.len() as f64)
}

fn unit(v: Vector3<f64>) -> Vector3<f64> {
    v / v.norm()
}

/// ISB-style frame from an origin, a primary axis and a helper in its plane.
/// `primary` is Y (thigh, shank) or X (foot, pelvis uses its own).
fn frame_y(y: Vector3<f64>, z_hint: Vector3<f64>) -> Matrix3<f64> {
    let y = unit(y);
    let x = unit(y.cross(&z_hint));
    let z = x.cross(&y);
    Matrix3::from_columns(&[x, y, z])
}

fn frame_x(x: Vector3<f64>, z_hint: Vector3<f64>) -> Matrix3<f64> {
    let x = unit(x);
    let y = unit(z_hint.cross(&x));
    let z = x.cross(&y);
    Matrix3::from_columns(&[x, y, z])
}

/// The ISB pelvis frame from the two ASIS and the sacrum.
pub fn pelvis_frame(rasi: Vector3<f64>, lasi: Vector3<f64>, sacrum: Vector3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
    let origin = (rasi + lasi) / 2.0;
    let z = unit(rasi - lasi);
    let y = unit(z.cross(&(origin - sacrum)));
    let x = y.cross(&z);
    (origin, Matrix3::from_columns(&[x, y, z]))
}

/// Harrington et al. (2007) hip centre in the pelvis frame, metres.
pub fn harrington_hip(pelvic_depth_m: f64, pelvic_width_m: f64, leg_length_m: f64, side: Side) -> Vector3<f64> {
    let (pd, pw, ll) = (pelvic_depth_m * 1e3, pelvic_width_m * 1e3, leg_length_m * 1e3);
    let sign = if side == Side::Right { 1.0 } else { -1.0 };
    Vector3::new(-0.24 * pd - 9.9, -0.16 * pw - 0.04 * ll - 7.1, sign * (0.28 * pd + 0.16 * pw + 7.9)) * 1e-3
}

fn segment_model(
    t: &Trajectories,
    trial: &str,
    name: &str,
    tracking: &[String],
    landmarks: &[(String, String)],
    extra: &[(&str, Vector3<f64>)],
) -> Result<SegmentModel, ModelError> {
    let mut means = Vec::new();
    for m in tracking {
        means.push(mean_position(t, trial, name, m, "tracking")?);
    }
    let centroid = means.iter().fold(Vector3::zeros(), |s, v| s + v) / means.len() as f64;
    let mut local_landmarks = BTreeMap::new();
    for (role, marker) in landmarks {
        local_landmarks.insert(role.clone(), mean_position(t, trial, name, marker, role)? - centroid);
    }
    for (role, p) in extra {
        local_landmarks.insert(role.to_string(), p - centroid);
    }
    Ok(SegmentModel {
        name: name.to_string(),
        tracking: tracking.to_vec(),
        local_tracking: means.iter().map(|m| m - centroid).collect(),
        local_landmarks,
    })
}

/// Calibrate a subject from the static trial.
pub fn calibrate(t: &Trajectories, trial: &str, set: &MarkerSet, sides: &[Side]) -> Result<SubjectModel, ModelError> {
    let lm = |seg: &crate::markerset::SegmentMarkers, s: char| -> Vec<(String, String)> {
        seg.landmarks.iter().map(|(k, v)| (k.clone(), label(v, s))).collect()
    };
    let p = &set.pelvis;
    let rasi = mean_position(t, trial, "pelvis", &label(&p.landmarks["right_asis"], 'R'), "right_asis")?;
    let lasi = mean_position(t, trial, "pelvis", &label(&p.landmarks["left_asis"], 'L'), "left_asis")?;
    let sacrum = mean_position(t, trial, "pelvis", &label(&p.landmarks["sacrum"], 'R'), "sacrum")?;
    let (origin, rot) = pelvis_frame(rasi, lasi, sacrum);
    let (pw, pd) = ((rasi - lasi).norm(), (origin - sacrum).norm());
    let mut hips = Vec::new();
    let mut limbs = Vec::new();
    for &side in sides {
        let s = side_char(side);
        let segment = |kind: &str| format!("{}_{kind}", side_name(side));
        let mmal = mean_position(t, trial, &segment("shank"), &label(&set.shank.landmarks["medial_malleolus"], s), "medial_malleolus")?;
        let lmal = mean_position(t, trial, &segment("shank"), &label(&set.shank.landmarks["lateral_malleolus"], s), "lateral_malleolus")?;
        let mepi = mean_position(t, trial, &segment("thigh"), &label(&set.thigh.landmarks["medial_epicondyle"], s), "medial_epicondyle")?;
        let lepi = mean_position(t, trial, &segment("thigh"), &label(&set.thigh.landmarks["lateral_epicondyle"], s), "lateral_epicondyle")?;
        let asis = if side == Side::Right { rasi } else { lasi };
        let hjc = origin + rot * harrington_hip(pd, pw, (asis - mmal).norm(), side);
        let kjc = (mepi + lepi) / 2.0;
        let ajc = (mmal + lmal) / 2.0;
        hips.push((side, hjc));
        let tracking = |seg: &crate::markerset::SegmentMarkers| -> Vec<String> { seg.tracking.iter().map(|m| label(m, s)).collect() };
        let thigh = segment_model(t, trial, &segment("thigh"), &tracking(&set.thigh), &lm(&set.thigh, s), &[("hip_centre", hjc), ("knee_centre", kjc)])?;
        let shank = segment_model(t, trial, &segment("shank"), &tracking(&set.shank), &lm(&set.shank, s), &[("knee_centre", kjc), ("ankle_centre", ajc), ("lateral_epicondyle", lepi), ("medial_epicondyle", mepi)])?;
        let foot = segment_model(t, trial, &segment("foot"), &tracking(&set.foot), &lm(&set.foot, s), &[("ankle_centre", ajc)])?;
        limbs.push((side, [thigh, shank, foot]));
    }
    let extra: Vec<(String, Vector3<f64>)> = hips.iter().map(|(side, h)| (format!("{}_hip_centre", side_name(*side)), *h)).collect();
    let extra_ref: Vec<(&str, Vector3<f64>)> = extra.iter().map(|(k, v)| (k.as_str(), *v)).collect();
    let pelvis_tracking: Vec<String> = p.tracking.iter().map(|m| label(m, 'R')).collect();
    let pelvis_landmarks: Vec<(String, String)> = p.landmarks.iter().map(|(k, v)| (k.clone(), label(v, if k.starts_with("left") { 'L' } else { 'R' }))).collect();
    let pelvis = segment_model(t, trial, "pelvis", &pelvis_tracking, &pelvis_landmarks, &extra_ref)?;
    Ok(SubjectModel { pelvis, limbs, pelvic_width_m: pw, pelvic_depth_m: pd })
}

/// Anatomical frames of one frame of a trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnatomicalFrame {
    pub origin: Vector3<f64>,
    pub axes: Matrix3<f64>,
}

fn landmarks_at(seg: &SegmentModel, t: &Trajectories, frame: usize) -> Option<BTreeMap<String, Vector3<f64>>> {
    let lab: Vec<Option<Vector3<f64>>> = seg
        .tracking
        .iter()
        .map(|m| t.markers.get(m).and_then(|track| track.get(frame).copied().flatten()))
        .collect();
    let (pose, _) = fit(&seg.local_tracking, &lab).ok()?;
    Some(seg.local_landmarks.iter().map(|(k, v)| (k.clone(), pose.apply(v))).collect())
}

/// Check that every segment of the sides is tracked in at least one frame.
pub fn check_tracked(model: &SubjectModel, sides: &[Side], t: &Trajectories, trial: &str) -> Result<(), ModelError> {
    let mut segments = vec![&model.pelvis];
    for (side, limb) in &model.limbs {
        if sides.contains(side) {
            segments.extend(limb.iter());
        }
    }
    for seg in segments {
        let tracked = (0..t.frames).any(|f| {
            seg.tracking
                .iter()
                .filter(|m| t.markers.get(*m).and_then(|tr| tr.get(f).copied().flatten()).is_some())
                .count()
                >= 3
        });
        if !tracked {
            return Err(ModelError::Untracked {
                trial: trial.into(),
                segment: seg.name.clone(),
                markers: seg.tracking.clone(),
                absent: seg.tracking.iter().filter(|m| !t.markers.contains_key(*m)).cloned().collect(),
            });
        }
    }
    Ok(())
}

/// The anatomical frames and joint centres of one limb (and the pelvis) in
/// one frame, lab coordinates, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbFrames {
    pub pelvis: AnatomicalFrame,
    pub thigh: AnatomicalFrame,
    pub shank: AnatomicalFrame,
    pub foot: AnatomicalFrame,
    pub hip_centre: Vector3<f64>,
    pub knee_centre: Vector3<f64>,
    pub ankle_centre: Vector3<f64>,
    pub heel: Vector3<f64>,
    pub toe: Vector3<f64>,
}

/// Per-frame anatomical frames of one side; `None` where a segment is not
/// tracked.
pub fn limb_frames(model: &SubjectModel, side: Side, t: &Trajectories) -> Vec<Option<LimbFrames>> {
    let Some((_, [thigh, shank, foot])) = model.limbs.iter().find(|(s, _)| *s == side) else {
        return vec![None; t.frames];
    };
    let right = if side == Side::Right { 1.0 } else { -1.0 };
    (0..t.frames)
        .map(|f| {
            let pl = landmarks_at(&model.pelvis, t, f)?;
            let th = landmarks_at(thigh, t, f)?;
            let sh = landmarks_at(shank, t, f)?;
            let ft = landmarks_at(foot, t, f)?;
            let (pelvis_origin, pelvis) = pelvis_frame(pl["right_asis"], pl["left_asis"], pl["sacrum"]);
            // Z hints point right on both sides: lateral minus medial on the
            // right, medial minus lateral on the left.
            let femur = frame_y(th["hip_centre"] - th["knee_centre"], (th["lateral_epicondyle"] - th["medial_epicondyle"]) * right);
            let tibia = frame_y(sh["knee_centre"] - sh["ankle_centre"], (sh["lateral_malleolus"] - sh["medial_malleolus"]) * right);
            let heads = (ft["first_metatarsal"] + ft["fifth_metatarsal"]) / 2.0;
            let foot_axes = frame_x(heads - ft["heel"], (ft["fifth_metatarsal"] - ft["first_metatarsal"]) * right);
            Some(LimbFrames {
                pelvis: AnatomicalFrame { origin: pelvis_origin, axes: pelvis },
                thigh: AnatomicalFrame { origin: th["hip_centre"], axes: femur },
                shank: AnatomicalFrame { origin: sh["ankle_centre"], axes: tibia },
                foot: AnatomicalFrame { origin: ft["heel"], axes: foot_axes },
                hip_centre: th["hip_centre"],
                knee_centre: th["knee_centre"],
                ankle_centre: sh["ankle_centre"],
                heel: ft["heel"],
                toe: ft["toe"],
            })
        })
        .collect()
}

/// Per-frame joint angles (degrees) of one side: hip, knee, ankle ×
/// [sagittal, frontal, transverse]; `None` where a segment is not tracked.
pub fn joint_angles(model: &SubjectModel, side: Side, t: &Trajectories) -> Vec<Option<[[f64; 3]; 3]>> {
    angles_of(side, &limb_frames(model, side, t))
}

/// Joint angles of already computed limb frames.
pub fn angles_of(side: Side, frames: &[Option<LimbFrames>]) -> Vec<Option<[[f64; 3]; 3]>> {
    frames
        .iter()
        .map(|l| {
            let l = l.as_ref()?;
            Some([
                joint_angles_deg(Joint::Hip, side, &l.pelvis.axes, &l.thigh.axes),
                joint_angles_deg(Joint::Knee, side, &l.thigh.axes, &l.shank.axes),
                joint_angles_deg(Joint::Ankle, side, &l.shank.axes, &l.foot.axes),
            ])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn harrington_hip_is_posterior_inferior_and_lateral() {
        let r = harrington_hip(0.15, 0.25, 0.9, Side::Right);
        let l = harrington_hip(0.15, 0.25, 0.9, Side::Left);
        assert!(r.x < 0.0 && r.y < 0.0 && r.z > 0.0 && l.z < 0.0);
        assert!((r.x - (-0.24 * 150.0 - 9.9) * 1e-3).abs() < 1e-15);
        // Typical adult: about 7–9 cm from mid-ASIS laterally.
        assert!((0.07..0.1).contains(&r.z), "{}", r.z);
    }
}
