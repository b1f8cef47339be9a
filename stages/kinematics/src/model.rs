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
//!   Z in the plane of X and the metatarsal heads pointing right (or, with
//!   the marker set's `mediolateral = "shank"`, in the plane of X and the
//!   shank's Z axis, as Plug-in Gait).
//!
//! Joint angles are then [`crate::jcs`]'s.

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Vector3};

use crate::jcs::{Joint, Side, joint_angles_deg};
use crate::markerset::{Landmark, MarkerSet, SegmentMarkers, label};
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

/// Each frame's time in a `markers` table (the first row of the frame's),
/// `frame / rate` for a frame with no row.
pub fn frame_times(table: &stance_table::Table, t: &Trajectories) -> Result<Vec<f64>, stance_table::TableError> {
    let (frame, time) = (table.i64("frame")?, table.f64("time_s")?);
    let mut out: Vec<Option<f64>> = vec![None; t.frames];
    for r in 0..table.num_rows() {
        let f = frame.value(r);
        if let Some(slot) = usize::try_from(f).ok().and_then(|f| out.get_mut(f))
            && slot.is_none()
        {
            *slot = Some(time.value(r));
        }
    }
    Ok(out.into_iter().enumerate().map(|(f, v)| v.unwrap_or(f as f64 / t.rate_hz)).collect())
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ModelError {
    #[error("{trial}: segment `{segment}`: marker `{marker}` ({role}) is not in the trial")]
    Missing { trial: String, segment: String, marker: String, role: String },
    #[error("{trial}: segment `{segment}`: marker `{marker}` ({role}) is never visible")]
    NeverVisible { trial: String, segment: String, marker: String, role: String },
    #[error(
        "{trial}: segment `{segment}` is not tracked in any frame (fewer than 3 of its markers {markers:?} visible at once; absent from the trial: {absent:?})"
    )]
    Untracked { trial: String, segment: String, markers: Vec<String>, absent: Vec<String> },
    #[error(
        "{trial}: segment `{segment}`: the marker set's chord needs the subject measurement `{name}` (or `{sided}`), in metres: pass --measurement {name}=VALUE"
    )]
    Measurement { trial: String, segment: String, name: String, sided: String },
    #[error(
        "{trial}: segment `{segment}`: the chord function has no solution (width {width} m, offset {offset} m from the lateral marker): check the width's units (metres) and the wand marker"
    )]
    Chord { trial: String, segment: String, width: f64, offset: f64 },
    #[error(
        "{trial}: segment `{segment}`: the measurement foot_length = {measured} m is {percent:.0} % of the heel → toe marker distance ({markers:.3} m): expected 80–150 % (heel to the tip of the longest toe, in metres)"
    )]
    FootLength { trial: String, segment: String, measured: f64, markers: f64, percent: f64 },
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
    /// The foot's medio-lateral axis comes from the shank (Plug-in Gait).
    pub foot_axis_from_shank: bool,
    /// Measured foot lengths (heel to the tip of the longest toe, the
    /// `foot_length` measurement) per side, which replace the heel → toe
    /// marker distance as the foot's segment length.
    pub measured_foot_length_m: Vec<(Side, f64)>,
}

impl SubjectModel {
    /// The measured foot length of a side, if one was given.
    pub fn measured_foot_length(&self, side: Side) -> Option<f64> {
        self.measured_foot_length_m.iter().find(|(s, _)| *s == side).map(|(_, l)| *l)
    }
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

/// Mean static position of a landmark (a marker or the midpoint of several).
fn landmark_position(
    t: &Trajectories,
    trial: &str,
    segment: &str,
    spec: &Landmark,
    side: char,
    role: &str,
) -> Result<Vector3<f64>, ModelError> {
    let labels = spec.labels(side);
    let mut sum = Vector3::zeros();
    for m in &labels {
        sum += mean_position(t, trial, segment, m, role)?;
    }
    Ok(sum / labels.len() as f64)
}

/// Plug-in Gait's chord function: the joint centre `J` in the plane of the
/// proximal joint centre `p`, the wand `w` and the lateral marker `m`, at
/// `offset` from `m`, with `(p − J) ⟂ (m − J)`, on the side of the line
/// `m p` away from the wand (the wand sits lateral of that line).
///
/// With `L = |p − m|` and `u = (p − m)/L`, the right angle at `J` puts it at
/// angle `θ = acos(offset/L)` from `u`: `J = m + offset·(cos θ·u + sin θ·v)`,
/// `v` the in-plane unit normal to `u` pointing away from the wand.
pub fn chord_centre(p: Vector3<f64>, w: Vector3<f64>, m: Vector3<f64>, offset: f64) -> Option<Vector3<f64>> {
    let l = (p - m).norm();
    if !(offset > 0.0 && offset < l) {
        return None;
    }
    let u = (p - m) / l;
    let to_wand = w - m;
    let perp = to_wand - u * to_wand.dot(&u);
    if perp.norm() < 1e-9 {
        return None;
    }
    let v = -perp / perp.norm();
    let cos = offset / l;
    let sin = (1.0 - cos * cos).sqrt();
    Some(m + (u * cos + v * sin) * offset)
}

fn segment_model(
    t: &Trajectories,
    trial: &str,
    name: &str,
    tracking: &[String],
    landmarks: &[(String, Vector3<f64>)],
    chain: &[(&str, Vector3<f64>)],
) -> Result<SegmentModel, ModelError> {
    let mut means = Vec::new();
    for m in tracking {
        if let Some(point) = m.strip_prefix('@') {
            let Some((_, p)) = chain.iter().find(|(k, _)| *k == point) else {
                return Err(ModelError::Missing {
                    trial: trial.into(),
                    segment: name.into(),
                    marker: m.clone(),
                    role: "chain point".into(),
                });
            };
            means.push(*p);
        } else {
            means.push(mean_position(t, trial, name, m, "tracking")?);
        }
    }
    let centroid = means.iter().fold(Vector3::zeros(), |s, v| s + v) / means.len() as f64;
    let local_landmarks = landmarks.iter().map(|(role, p)| (role.clone(), p - centroid)).collect();
    Ok(SegmentModel {
        name: name.to_string(),
        tracking: tracking.to_vec(),
        local_tracking: means.iter().map(|m| m - centroid).collect(),
        local_landmarks,
    })
}

/// Subject measurements (metres) by name: `knee_width` applies to both
/// sides, `right_knee_width` / `left_knee_width` to one and take precedence.
pub type Measurements = BTreeMap<String, f64>;

/// The optional measurements stance knows besides the marker set's chord
/// widths: `foot_length`, heel to the tip of the longest toe (de Leva's
/// foot), which replaces the heel → toe marker distance.
pub const OPTIONAL_MEASUREMENTS: [&str; 1] = ["foot_length"];

/// Parses `NAME=VALUE` command-line measurements (metres). An empty value
/// (`NAME=`, e.g. a blank manifest cell) means not measured.
pub fn parse_measurements(items: &[String]) -> Result<Measurements, String> {
    let mut m = Measurements::new();
    for item in items {
        let (name, value) =
            item.split_once('=').ok_or_else(|| format!("--measurement `{item}`: expected NAME=VALUE (metres), e.g. knee_width=0.105"))?;
        if value.trim().is_empty() {
            continue;
        }
        let v: f64 = value.trim().parse().map_err(|_| format!("--measurement `{item}`: `{value}` is not a number"))?;
        if !(v.is_finite() && v > 0.0 && v < 3.0) {
            return Err(format!("--measurement `{item}`: {v} is not a length in metres (expected 0–3 m; millimetres must be converted)"));
        }
        m.insert(name.trim().to_string(), v);
    }
    Ok(m)
}

/// The names in `m` that are neither one of `known` nor its sided form.
pub fn unknown_measurements<'a>(m: &'a Measurements, known: &[String]) -> Vec<&'a str> {
    m.keys()
        .map(String::as_str)
        .filter(|k| {
            let bare = k.strip_prefix("right_").or_else(|| k.strip_prefix("left_")).unwrap_or(k);
            !known.iter().any(|n| n == k || n == bare)
        })
        .collect()
}

fn optional_measurement(m: &Measurements, name: &str, side: Side) -> Option<f64> {
    m.get(&format!("{}_{name}", side_name(side))).or_else(|| m.get(name)).copied()
}

fn measurement(m: &Measurements, name: &str, side: Side, trial: &str, segment: &str) -> Result<f64, ModelError> {
    let sided = format!("{}_{name}", side_name(side));
    optional_measurement(m, name, side).ok_or_else(|| ModelError::Measurement {
        trial: trial.into(),
        segment: segment.into(),
        name: name.into(),
        sided,
    })
}

/// Calibrate a subject from the static trial (no subject measurements).
pub fn calibrate(t: &Trajectories, trial: &str, set: &MarkerSet, sides: &[Side]) -> Result<SubjectModel, ModelError> {
    calibrate_with(t, trial, set, sides, &Measurements::new())
}

/// Calibrate a subject from the static trial and the subject measurements
/// the marker set's chords need.
pub fn calibrate_with(
    t: &Trajectories,
    trial: &str,
    set: &MarkerSet,
    sides: &[Side],
    measurements: &Measurements,
) -> Result<SubjectModel, ModelError> {
    let all = |seg: &SegmentMarkers, segment: &str, s: char| -> Result<Vec<(String, Vector3<f64>)>, ModelError> {
        seg.landmarks.iter().map(|(k, v)| Ok((k.clone(), landmark_position(t, trial, segment, v, s, k)?))).collect()
    };
    let p = &set.pelvis;
    let rasi = landmark_position(t, trial, "pelvis", &p.landmarks["right_asis"], 'R', "right_asis")?;
    let lasi = landmark_position(t, trial, "pelvis", &p.landmarks["left_asis"], 'L', "left_asis")?;
    let sacrum = landmark_position(t, trial, "pelvis", &p.landmarks["sacrum"], 'R', "sacrum")?;
    let (origin, rot) = pelvis_frame(rasi, lasi, sacrum);
    let (pw, pd) = ((rasi - lasi).norm(), (origin - sacrum).norm());
    let mut hips = Vec::new();
    let mut limbs = Vec::new();
    for &side in sides {
        let s = side_char(side);
        let segment = |kind: &str| format!("{}_{kind}", side_name(side));
        let mut thigh_lm = all(&set.thigh, &segment("thigh"), s)?;
        let mut shank_lm = all(&set.shank, &segment("shank"), s)?;
        let mut foot_lm = all(&set.foot, &segment("foot"), s)?;
        let get = |lm: &[(String, Vector3<f64>)], k: &str| lm.iter().find(|(n, _)| n == k).map(|(_, v)| *v);
        let lepi = get(&thigh_lm, "lateral_epicondyle").expect("required by the marker set");
        let lmal = get(&shank_lm, "lateral_malleolus").expect("required by the marker set");
        // Leg length for Harrington: ASIS to medial malleolus, or to the
        // lateral malleolus where the set has no medial one (Plug-in Gait).
        let asis = if side == Side::Right { rasi } else { lasi };
        let leg_length = (asis - get(&shank_lm, "medial_malleolus").unwrap_or(lmal)).norm();
        let hjc = origin + rot * harrington_hip(pd, pw, leg_length, side);
        let centre = |seg: &SegmentMarkers,
                      name: &str,
                      proximal: Vector3<f64>,
                      lateral: Vector3<f64>,
                      lm: &mut Vec<(String, Vector3<f64>)>,
                      medial: &str|
         -> Result<Vector3<f64>, ModelError> {
            match &seg.chord {
                None => Ok((lateral + get(lm, medial).expect("required without a chord")) / 2.0),
                Some(c) => {
                    let width = measurement(measurements, &c.width, side, trial, name)?;
                    let wand = mean_position(t, trial, name, &label(&c.wand, s), "chord wand")?;
                    let offset = width / 2.0 + set.marker_diameter_m / 2.0;
                    let j = chord_centre(proximal, wand, lateral, offset).ok_or_else(|| ModelError::Chord {
                        trial: trial.into(),
                        segment: name.into(),
                        width,
                        offset,
                    })?;
                    lm.retain(|(k, _)| k != medial);
                    lm.push((medial.to_string(), 2.0 * j - lateral));
                    Ok(j)
                }
            }
        };
        let kjc = centre(&set.thigh, &segment("thigh"), hjc, lepi, &mut thigh_lm, "medial_epicondyle")?;
        let ajc = centre(&set.shank, &segment("shank"), kjc, lmal, &mut shank_lm, "medial_malleolus")?;
        let mepi = get(&thigh_lm, "medial_epicondyle").expect("set above");
        if get(&foot_lm, "first_metatarsal").is_none() || get(&foot_lm, "fifth_metatarsal").is_none() {
            let toe = get(&foot_lm, "toe").expect("required by the marker set");
            foot_lm.retain(|(k, _)| k != "first_metatarsal" && k != "fifth_metatarsal");
            foot_lm.push(("first_metatarsal".into(), toe - (lmal - ajc)));
            foot_lm.push(("fifth_metatarsal".into(), toe + (lmal - ajc)));
        }
        hips.push((side, hjc));
        thigh_lm.extend([("hip_centre".to_string(), hjc), ("knee_centre".to_string(), kjc)]);
        shank_lm.extend([
            ("knee_centre".to_string(), kjc),
            ("ankle_centre".to_string(), ajc),
            ("lateral_epicondyle".to_string(), lepi),
            ("medial_epicondyle".to_string(), mepi),
        ]);
        foot_lm.push(("ankle_centre".to_string(), ajc));
        let tracking = |seg: &SegmentMarkers| -> Vec<String> { seg.tracking.iter().map(|m| label(m, s)).collect() };
        let thigh = segment_model(t, trial, &segment("thigh"), &tracking(&set.thigh), &thigh_lm, &[("hip_centre", hjc)])?;
        let shank = segment_model(t, trial, &segment("shank"), &tracking(&set.shank), &shank_lm, &[("knee_centre", kjc)])?;
        let foot = segment_model(t, trial, &segment("foot"), &tracking(&set.foot), &foot_lm, &[("ankle_centre", ajc)])?;
        if let Some(measured) = optional_measurement(measurements, "foot_length", side) {
            let markers = (get(&foot_lm, "toe").expect("required by the marker set") - get(&foot_lm, "heel").expect("required")).norm();
            let percent = 100.0 * measured / markers;
            if !(80.0..=150.0).contains(&percent) {
                return Err(ModelError::FootLength { trial: trial.into(), segment: segment("foot"), measured, markers, percent });
            }
        }
        limbs.push((side, [thigh, shank, foot]));
    }
    let mut pelvis_lm = vec![("right_asis".to_string(), rasi), ("left_asis".to_string(), lasi), ("sacrum".to_string(), sacrum)];
    pelvis_lm.extend(hips.iter().map(|(side, h)| (format!("{}_hip_centre", side_name(*side)), *h)));
    let pelvis_tracking: Vec<String> = p.tracking.iter().map(|m| label(m, 'R')).collect();
    let pelvis = segment_model(t, trial, "pelvis", &pelvis_tracking, &pelvis_lm, &[])?;
    let foot_axis_from_shank = set.foot.mediolateral == Some(crate::markerset::Mediolateral::Shank);
    let measured_foot_length_m = sides.iter().filter_map(|&s| Some((s, optional_measurement(measurements, "foot_length", s)?))).collect();
    Ok(SubjectModel { pelvis, limbs, pelvic_width_m: pw, pelvic_depth_m: pd, foot_axis_from_shank, measured_foot_length_m })
}

/// Anatomical frames of one frame of a trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnatomicalFrame {
    pub origin: Vector3<f64>,
    pub axes: Matrix3<f64>,
}

/// A segment's landmarks in the lab in one frame; `chain` is the proximal
/// joint centre (`@…` tracking point) in that frame, where the set uses it.
fn landmarks_at(seg: &SegmentModel, t: &Trajectories, frame: usize, chain: Option<Vector3<f64>>) -> Option<BTreeMap<String, Vector3<f64>>> {
    let lab: Vec<Option<Vector3<f64>>> = seg
        .tracking
        .iter()
        .map(|m| if m.starts_with('@') { chain } else { t.markers.get(m).and_then(|track| track.get(frame).copied().flatten()) })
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
                .filter(|m| m.starts_with('@') || t.markers.get(*m).and_then(|tr| tr.get(f).copied().flatten()).is_some())
                .count()
                >= 3
        });
        if !tracked {
            return Err(ModelError::Untracked {
                trial: trial.into(),
                segment: seg.name.clone(),
                markers: seg.tracking.clone(),
                absent: seg.tracking.iter().filter(|m| !m.starts_with('@') && !t.markers.contains_key(*m)).cloned().collect(),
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
    /// The knee centre as the thigh carries it (femoral).
    pub knee_centre: Vector3<f64>,
    /// The knee centre as the shank carries it (tibial); it differs from
    /// `knee_centre` by the apparent tibiofemoral translation.
    pub tibial_knee_centre: Vector3<f64>,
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
            let pl = landmarks_at(&model.pelvis, t, f, None)?;
            let th = landmarks_at(thigh, t, f, pl.get(&format!("{}_hip_centre", side_name(side))).copied())?;
            let sh = landmarks_at(shank, t, f, Some(th["knee_centre"]))?;
            let ft = landmarks_at(foot, t, f, Some(sh["ankle_centre"]))?;
            let (pelvis_origin, pelvis) = pelvis_frame(pl["right_asis"], pl["left_asis"], pl["sacrum"]);
            // Z hints point right on both sides: lateral minus medial on the
            // right, medial minus lateral on the left.
            let femur = frame_y(th["hip_centre"] - th["knee_centre"], (th["lateral_epicondyle"] - th["medial_epicondyle"]) * right);
            let tibia = frame_y(sh["knee_centre"] - sh["ankle_centre"], (sh["lateral_malleolus"] - sh["medial_malleolus"]) * right);
            let heads = (ft["first_metatarsal"] + ft["fifth_metatarsal"]) / 2.0;
            let foot_z = if model.foot_axis_from_shank {
                tibia.column(2).into_owned()
            } else {
                (ft["fifth_metatarsal"] - ft["first_metatarsal"]) * right
            };
            let foot_axes = frame_x(heads - ft["heel"], foot_z);
            Some(LimbFrames {
                pelvis: AnatomicalFrame { origin: pelvis_origin, axes: pelvis },
                thigh: AnatomicalFrame { origin: th["hip_centre"], axes: femur },
                shank: AnatomicalFrame { origin: sh["ankle_centre"], axes: tibia },
                foot: AnatomicalFrame { origin: ft["heel"], axes: foot_axes },
                hip_centre: th["hip_centre"],
                knee_centre: th["knee_centre"],
                tibial_knee_centre: sh["knee_centre"],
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

    #[test]
    fn chord_centre_is_at_the_offset_with_a_right_angle_away_from_the_wand() {
        // Right thigh, lab X forward, Y left, Z up: hip centre above, lateral
        // knee marker to the right (−Y), wand on the lateral thigh.
        let hip = Vector3::new(0.0, 0.0, 0.9);
        let kne = Vector3::new(0.01, -0.06, 0.5);
        let thi = Vector3::new(0.02, -0.12, 0.7);
        let offset = 0.0595;
        let j = chord_centre(hip, thi, kne, offset).unwrap();
        assert!(((j - kne).norm() - offset).abs() < 1e-12);
        assert!((hip - j).dot(&(kne - j)).abs() < 1e-12);
        // In the plane of the three points, medial of the knee marker.
        let n = (thi - kne).cross(&(hip - kne));
        assert!((j - kne).dot(&n).abs() < 1e-12);
        assert!(j.y > kne.y);
        // No solution when the offset exceeds the hip–knee distance (a width
        // given in millimetres, say).
        assert!(chord_centre(hip, thi, kne, 105.0).is_none());
        // Collinear wand: the plane is undefined.
        assert!(chord_centre(hip, (hip + kne) / 2.0, kne, offset).is_none());
    }

    #[test]
    fn measurements_parse_and_reject_millimetres() {
        let m = parse_measurements(&["knee_width=0.105".into(), "right_ankle_width=0.055".into()]).unwrap();
        assert_eq!(m["knee_width"], 0.105);
        assert!(parse_measurements(&["knee_width=105".into()]).unwrap_err().contains("millimetres"));
        assert!(parse_measurements(&["knee_width".into()]).unwrap_err().contains("NAME=VALUE"));
        assert_eq!(measurement(&m, "ankle_width", Side::Right, "t", "s").unwrap(), 0.055);
        let err = measurement(&m, "ankle_width", Side::Left, "t", "left_shank").unwrap_err().to_string();
        assert!(err.contains("ankle_width") && err.contains("left_shank"), "{err}");
    }
}
