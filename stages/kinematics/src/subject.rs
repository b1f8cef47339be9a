//! The subject model as tables: a static calibration ([`SubjectModel`])
//! written once per static trial as `subject_model` (every segment's
//! tracking markers and landmarks in its technical frame) and
//! `segment_parameters` (the leg segments' lengths between their endpoints
//! and de Leva's inertial fractions for the subject's sex), and read back
//! by every later stage instead of recalibrating from the static trial.
//!
//! Coordinates go through Parquet as f64 unchanged, so a model read back
//! tracks a trial to the same bits as the model calibrated in-process.

use std::collections::BTreeMap;

use arrow_array::Array;
use nalgebra::Vector3;
use stance_table::schema::{SEGMENT_PARAMETERS, SUBJECT_MODEL};
use stance_table::{Table, TableBuilder};

use crate::inertia::{Segment, SegmentParameters, Sex, de_leva};
use crate::jcs::Side;
use crate::model::{SegmentModel, SubjectModel};

#[derive(Debug, thiserror::Error)]
pub enum SubjectError {
    #[error(transparent)]
    Table(#[from] stance_table::TableError),
    #[error(transparent)]
    Build(#[from] stance_table::builder::BuildError),
    #[error("{path}: {message}")]
    Content { path: String, message: String },
}

fn content(t: &Table, message: impl Into<String>) -> SubjectError {
    SubjectError::Content { path: t.path.display().to_string(), message: message.into() }
}

fn side_name(side: Side) -> &'static str {
    match side {
        Side::Right => "right",
        Side::Left => "left",
    }
}

fn side_code(side: Side) -> &'static str {
    match side {
        Side::Right => "R",
        Side::Left => "L",
    }
}

const KINDS: [&str; 3] = ["thigh", "shank", "foot"];

/// The `subject_model` rows of a calibrated model.
pub fn model_table(model: &SubjectModel, subject: &str, static_trial: &str) -> Result<arrow_array::RecordBatch, SubjectError> {
    let mut segments: Vec<&SegmentModel> = vec![&model.pelvis];
    for (_, limb) in &model.limbs {
        segments.extend(limb.iter());
    }
    let (mut seg, mut role, mut point, mut order, mut xyz) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), [Vec::new(), Vec::new(), Vec::new()]);
    let mut push = |s: &str, r: &str, p: &str, k: usize, v: &Vector3<f64>| {
        seg.push(s.to_string());
        role.push(r.to_string());
        point.push(p.to_string());
        order.push(k as i64);
        for c in 0..3 {
            xyz[c].push(Some(v[c]));
        }
    };
    for s in segments {
        for (k, (m, v)) in s.tracking.iter().zip(&s.local_tracking).enumerate() {
            push(&s.name, "tracking", m, k, v);
        }
        for (k, (name, v)) in s.local_landmarks.iter().enumerate() {
            push(&s.name, "landmark", name, k, v);
        }
    }
    let mut b = TableBuilder::new(&SUBJECT_MODEL, seg.len());
    b.text("subject", subject)?
        .text("trial", static_trial)?
        .texts("segment", &seg)?
        .texts("role", &role)?
        .texts("point", &point)?
        .ints("order", order)?;
    let [x, y, z] = xyz;
    b.floats("x_m", x)?.floats("y_m", y)?.floats("z_m", z)?;
    Ok(b.finish()?)
}

/// The leg segments' static lengths: thigh hip → knee centre, shank knee →
/// ankle centre, foot heel → toe, from the calibration's points (the
/// segment's own landmarks, so in one frame) — the foot's replaced by its
/// measured length where one was given. The flag says the foot's is measured.
fn static_lengths(model: &SubjectModel, side: Side, limb: &[SegmentModel; 3]) -> Option<([f64; 3], bool)> {
    let lm = |s: &SegmentModel, k: &str| s.local_landmarks.get(k).copied();
    let measured = model.measured_foot_length(side);
    Some((
        [
            (lm(&limb[0], "hip_centre")? - lm(&limb[0], "knee_centre")?).norm(),
            (lm(&limb[1], "knee_centre")? - lm(&limb[1], "ankle_centre")?).norm(),
            match measured {
                Some(l) => l,
                None => (lm(&limb[2], "toe")? - lm(&limb[2], "heel")?).norm(),
            },
        ],
        measured.is_some(),
    ))
}

/// A calibrated leg's segments for the inverse dynamics: the static
/// lengths and de Leva's fractions for the sex (what `segment_parameters`
/// holds for the side).
pub fn leg_segments(model: &SubjectModel, side: Side, sex: Sex) -> Option<LegSegments> {
    let (_, limb) = model.limbs.iter().find(|(s, _)| *s == side)?;
    Some(LegSegments {
        sex,
        lengths_m: static_lengths(model, side, limb)?.0,
        parameters: [Segment::Thigh, Segment::Shank, Segment::Foot].map(|s| de_leva(sex, s)),
    })
}

/// The `segment_parameters` rows: per calibrated side, thigh, shank and foot.
pub fn parameters_table(
    model: &SubjectModel,
    subject: &str,
    static_trial: &str,
    sex: Sex,
) -> Result<arrow_array::RecordBatch, SubjectError> {
    let mut rows: Vec<(Side, usize, f64, SegmentParameters, &str)> = Vec::new();
    for (side, limb) in &model.limbs {
        let (lengths, measured_foot) = static_lengths(model, *side, limb).expect("a calibrated limb has its joint centres, heel and toe");
        for (k, segment) in [Segment::Thigh, Segment::Shank, Segment::Foot].into_iter().enumerate() {
            let source = if k == 2 && measured_foot { "measurement" } else { "landmarks" };
            rows.push((*side, k, lengths[k], de_leva(sex, segment), source));
        }
    }
    let n = rows.len();
    let endpoints = [("hip_centre", "knee_centre"), ("knee_centre", "ankle_centre"), ("heel", "toe")];
    let axis = |k: usize| if k == 2 && model.foot_axis_from_shank { "shank" } else { "landmarks" };
    let mut b = TableBuilder::new(&SEGMENT_PARAMETERS, n);
    b.text("subject", subject)?.text("trial", static_trial)?.text("sex", if sex == Sex::Female { "F" } else { "M" })?;
    b.texts("side", &rows.iter().map(|r| side_code(r.0)).collect::<Vec<_>>())?;
    b.texts("segment", &rows.iter().map(|r| KINDS[r.1]).collect::<Vec<_>>())?;
    b.texts("proximal", &rows.iter().map(|r| endpoints[r.1].0).collect::<Vec<_>>())?;
    b.texts("distal", &rows.iter().map(|r| endpoints[r.1].1).collect::<Vec<_>>())?;
    b.texts("mediolateral_axis", &rows.iter().map(|r| axis(r.1)).collect::<Vec<_>>())?;
    b.floats("length_m", rows.iter().map(|r| Some(r.2)))?;
    b.texts("length_source", &rows.iter().map(|r| r.4).collect::<Vec<_>>())?;
    b.floats("mass_fraction", rows.iter().map(|r| Some(r.3.mass_fraction)))?;
    b.floats("com_fraction", rows.iter().map(|r| Some(r.3.com_fraction)))?;
    b.floats("rg_sagittal", rows.iter().map(|r| Some(r.3.rg_sagittal)))?;
    b.floats("rg_transverse", rows.iter().map(|r| Some(r.3.rg_transverse)))?;
    b.floats("rg_longitudinal", rows.iter().map(|r| Some(r.3.rg_longitudinal)))?;
    Ok(b.finish()?)
}

/// A leg's segment parameters as the inverse dynamics uses them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegSegments {
    pub sex: Sex,
    /// Thigh, shank, foot.
    pub lengths_m: [f64; 3],
    pub parameters: [SegmentParameters; 3],
}

/// A subject model read back: the calibration and the segment parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Subject {
    pub subject: String,
    /// The static trial it was calibrated from.
    pub static_trial: String,
    pub model: SubjectModel,
    pub legs: Vec<(Side, LegSegments)>,
}

impl Subject {
    /// The calibrated sides.
    pub fn sides(&self) -> Vec<Side> {
        self.model.limbs.iter().map(|(s, _)| *s).collect()
    }

    pub fn leg(&self, side: Side) -> Option<&LegSegments> {
        self.legs.iter().find(|(s, _)| *s == side).map(|(_, l)| l)
    }

    /// From the `subject_model` and `segment_parameters` tables of one
    /// calibration.
    pub fn from_tables(model: &Table, parameters: &Table) -> Result<Subject, SubjectError> {
        for (t, want) in [(model, SUBJECT_MODEL.name), (parameters, SEGMENT_PARAMETERS.name)] {
            if t.table_name.as_deref() != Some(want) {
                return Err(content(t, format!("is a `{}` table, expected `{want}`", t.table_name.as_deref().unwrap_or("foreign"))));
            }
            if t.num_rows() == 0 {
                return Err(content(t, "has no rows"));
            }
        }
        let (subject, trial) = (model.str("subject")?.value(0).to_string(), model.str("trial")?.value(0).to_string());
        let (ps, pt) = (parameters.str("subject")?.value(0), parameters.str("trial")?.value(0));
        if (ps, pt) != (subject.as_str(), trial.as_str()) {
            return Err(content(
                parameters,
                format!("is subject {ps}'s calibration from `{pt}`, but the model {} is {subject}'s from `{trial}`", model.path.display()),
            ));
        }
        let (seg, role, point, order) = (model.str("segment")?, model.str("role")?, model.str("point")?, model.i64("order")?);
        let (x, y, z) = (model.f64("x_m")?, model.f64("y_m")?, model.f64("z_m")?);
        // segment → (tracking by order, landmarks)
        let mut parts: BTreeMap<String, (Vec<(i64, String, Vector3<f64>)>, BTreeMap<String, Vector3<f64>>)> = BTreeMap::new();
        for r in 0..model.num_rows() {
            if x.is_null(r) || y.is_null(r) || z.is_null(r) {
                return Err(content(
                    model,
                    format!("row {r}: {} `{}` of `{}` has no position", role.value(r), point.value(r), seg.value(r)),
                ));
            }
            let v = Vector3::new(x.value(r), y.value(r), z.value(r));
            let entry = parts.entry(seg.value(r).to_string()).or_default();
            match role.value(r) {
                "tracking" => entry.0.push((order.value(r), point.value(r).to_string(), v)),
                "landmark" => {
                    entry.1.insert(point.value(r).to_string(), v);
                }
                other => return Err(content(model, format!("row {r}: role `{other}`: expected `tracking` or `landmark`"))),
            }
        }
        let take = |parts: &mut BTreeMap<String, (Vec<(i64, String, Vector3<f64>)>, BTreeMap<String, Vector3<f64>>)>,
                    name: &str|
         -> Result<SegmentModel, SubjectError> {
            let (mut tracking, local_landmarks) = parts.remove(name).ok_or_else(|| content(model, format!("has no segment `{name}`")))?;
            tracking.sort_by_key(|t| t.0);
            if tracking.len() < 3 {
                return Err(content(model, format!("segment `{name}` has {} tracking markers; a cluster needs 3", tracking.len())));
            }
            Ok(SegmentModel {
                name: name.to_string(),
                tracking: tracking.iter().map(|t| t.1.clone()).collect(),
                local_tracking: tracking.iter().map(|t| t.2).collect(),
                local_landmarks,
            })
        };
        let pelvis = take(&mut parts, "pelvis")?;
        let mut limbs = Vec::new();
        for side in [Side::Right, Side::Left] {
            let names = KINDS.map(|k| format!("{}_{k}", side_name(side)));
            if names.iter().all(|n| !parts.contains_key(n)) {
                continue;
            }
            limbs.push((side, [take(&mut parts, &names[0])?, take(&mut parts, &names[1])?, take(&mut parts, &names[2])?]));
        }
        if let Some(extra) = parts.keys().next() {
            return Err(content(model, format!("segment `{extra}` is not one stance models (pelvis, right_/left_ thigh, shank, foot)")));
        }
        let pelvis_lm =
            |k: &str| pelvis.local_landmarks.get(k).copied().ok_or_else(|| content(model, format!("the pelvis has no landmark `{k}`")));
        let (rasi, lasi, sacrum) = (pelvis_lm("right_asis")?, pelvis_lm("left_asis")?, pelvis_lm("sacrum")?);
        let mid = (rasi + lasi) / 2.0;
        // The segment parameters per side.
        let (pside, pseg, sex_col, axis) =
            (parameters.str("side")?, parameters.str("segment")?, parameters.str("sex")?, parameters.str("mediolateral_axis")?);
        let length_source = parameters.str("length_source")?;
        let mut measured_foot_length_m = Vec::new();
        let cols: Vec<&arrow_array::Float64Array> =
            ["length_m", "mass_fraction", "com_fraction", "rg_sagittal", "rg_transverse", "rg_longitudinal"]
                .iter()
                .map(|c| parameters.f64(c))
                .collect::<Result<_, _>>()?;
        let mut legs = Vec::new();
        let mut foot_axis_from_shank = false;
        for (side, _) in &limbs {
            let mut lengths = [f64::NAN; 3];
            let mut params =
                [SegmentParameters { mass_fraction: 0.0, com_fraction: 0.0, rg_sagittal: 0.0, rg_transverse: 0.0, rg_longitudinal: 0.0 };
                    3];
            let mut sex = None;
            for (k, kind) in KINDS.iter().enumerate() {
                let r = (0..parameters.num_rows()).find(|&r| pside.value(r) == side_code(*side) && pseg.value(r) == *kind).ok_or_else(
                    || content(parameters, format!("no {} {kind} row for the calibrated {} leg", side_code(*side), side_name(*side))),
                )?;
                let v: Vec<f64> = cols.iter().map(|c| c.value(r)).collect();
                lengths[k] = v[0];
                params[k] = SegmentParameters {
                    mass_fraction: v[1],
                    com_fraction: v[2],
                    rg_sagittal: v[3],
                    rg_transverse: v[4],
                    rg_longitudinal: v[5],
                };
                sex = Some(match sex_col.value(r) {
                    "F" => Sex::Female,
                    "M" => Sex::Male,
                    other => return Err(content(parameters, format!("row {r}: sex `{other}`: expected F or M"))),
                });
                match (k, length_source.value(r)) {
                    (2, "measurement") => measured_foot_length_m.push((*side, v[0])),
                    (_, "landmarks") => {}
                    (_, other) => {
                        return Err(content(
                            parameters,
                            format!("row {r}: length_source `{other}`: expected `landmarks` (or `measurement` for a foot)"),
                        ));
                    }
                }
                if k == 2 {
                    foot_axis_from_shank = match axis.value(r) {
                        "shank" => true,
                        "landmarks" => false,
                        other => {
                            return Err(content(
                                parameters,
                                format!("row {r}: mediolateral_axis `{other}`: expected `landmarks` or `shank`"),
                            ));
                        }
                    };
                }
            }
            legs.push((*side, LegSegments { sex: sex.expect("three rows"), lengths_m: lengths, parameters: params }));
        }
        let model = SubjectModel {
            pelvis,
            limbs,
            pelvic_width_m: (rasi - lasi).norm(),
            pelvic_depth_m: (mid - sacrum).norm(),
            foot_axis_from_shank,
            measured_foot_length_m,
        };
        Ok(Subject { subject, static_trial: trial, model, legs })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::markerset::MarkerSet;
    use crate::model::{Trajectories, calibrate};

    /// A static trial of the LASEM set with every marker still, the right
    /// leg only (positions made up, roughly a standing leg).
    fn static_trial() -> (Trajectories, MarkerSet) {
        let set = MarkerSet::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/markersets/lasem.toml")).unwrap();
        let place: [(&str, [f64; 3]); 18] = [
            ("RASI", [0.12, -0.12, 1.0]),
            ("LASI", [0.12, 0.12, 1.0]),
            ("SACR", [-0.05, 0.0, 1.02]),
            ("RTHLP", [0.05, -0.15, 0.75]),
            ("RTHLD", [0.05, -0.15, 0.62]),
            ("RTHAP", [0.1, -0.11, 0.72]),
            ("RTHAD", [0.09, -0.11, 0.6]),
            ("RLEPI", [0.02, -0.16, 0.52]),
            ("RMEPI", [0.02, -0.06, 0.52]),
            ("RTIAP", [0.08, -0.1, 0.38]),
            ("RTIAD", [0.07, -0.1, 0.24]),
            ("RTILAT", [0.03, -0.15, 0.3]),
            ("RLMAL", [0.0, -0.14, 0.09]),
            ("RMMAL", [0.0, -0.06, 0.09]),
            ("RHEEL", [-0.05, -0.1, 0.05]),
            ("RMFS", [0.05, -0.08, 0.06]),
            ("RMFL", [0.05, -0.14, 0.05]),
            ("RP5MT", [0.12, -0.15, 0.03]),
        ];
        let extra: [(&str, [f64; 3]); 2] = [("RP1MT", [0.14, -0.07, 0.03]), ("RTOE", [0.17, -0.1, 0.04])];
        let mut t = Trajectories { frames: 3, rate_hz: 100.0, markers: Default::default() };
        for (m, p) in place.into_iter().chain(extra) {
            t.markers.insert(m.to_string(), vec![Some(Vector3::new(p[0], p[1], p[2])); 3]);
        }
        (t, set)
    }

    fn table_of(batch: arrow_array::RecordBatch, name: &str) -> Table {
        Table { path: format!("{name}.parquet").into(), batch, table_name: Some(name.into()), provenance: None }
    }

    #[test]
    fn a_model_read_back_is_the_model_written() {
        let (t, set) = static_trial();
        let model = match calibrate(&t, "static", &set, &[Side::Right]) {
            Ok(m) => m,
            Err(e) => panic!("{e} (markers: {:?})", t.markers.keys().collect::<Vec<_>>()),
        };
        let m = table_of(model_table(&model, "S01", "static").unwrap(), "subject_model");
        let p = table_of(parameters_table(&model, "S01", "static", Sex::Female).unwrap(), "segment_parameters");
        let back = Subject::from_tables(&m, &p).unwrap();
        assert_eq!(back.model.pelvis, model.pelvis);
        assert_eq!(back.model.limbs, model.limbs);
        assert_eq!(back.model.foot_axis_from_shank, model.foot_axis_from_shank);
        assert!(
            (back.model.pelvic_width_m - model.pelvic_width_m).abs() < 1e-12
                && (back.model.pelvic_depth_m - model.pelvic_depth_m).abs() < 1e-12
        );
        let leg = back.leg(Side::Right).unwrap();
        assert_eq!(leg.sex, Sex::Female);
        assert_eq!(leg.parameters[1], de_leva(Sex::Female, Segment::Shank));
        // The shank from the knee centre (the epicondyles' midpoint) to the
        // ankle centre (the malleoli's).
        let expected: f64 = (Vector3::new(0.02, -0.11, 0.52) - Vector3::new(0.0, -0.10, 0.09)).norm();
        assert!((leg.lengths_m[1] - expected).abs() < 1e-12, "{} vs {expected}", leg.lengths_m[1]);
        assert_eq!(back.sides(), vec![Side::Right]);
    }

    #[test]
    fn foreign_or_mismatched_tables_are_named() {
        let (t, set) = static_trial();
        let model = calibrate(&t, "static", &set, &[Side::Right]).unwrap();
        let m = table_of(model_table(&model, "S01", "static").unwrap(), "subject_model");
        let p = table_of(parameters_table(&model, "S02", "static", Sex::Male).unwrap(), "segment_parameters");
        let e = Subject::from_tables(&m, &p).unwrap_err().to_string();
        assert!(e.contains("S02's calibration") && e.contains("S01's"), "{e}");
        let wrong = table_of(model_table(&model, "S01", "static").unwrap(), "markers");
        let e = Subject::from_tables(&wrong, &p).unwrap_err().to_string();
        assert!(e.contains("a `markers` table, expected `subject_model`"), "{e}");
    }

    /// A measured foot length replaces the heel → toe marker distance, is
    /// marked as measured, survives the round trip, and one outside
    /// 80–150 % of the marker distance (centimetres, a typo) is refused.
    #[test]
    fn a_measured_foot_length_replaces_the_markers() {
        use crate::model::{calibrate_with, parse_measurements};
        let (t, set) = static_trial();
        let markers: f64 = (Vector3::new(0.17, -0.1, 0.04) - Vector3::new(-0.05, -0.1, 0.05)).norm();
        let plain = calibrate(&t, "static", &set, &[Side::Right]).unwrap();
        assert!((leg_segments(&plain, Side::Right, Sex::Male).unwrap().lengths_m[2] - markers).abs() < 1e-12);
        let measured = parse_measurements(&["right_foot_length=0.264".into(), "knee_width=".into()]).unwrap();
        assert_eq!(measured.len(), 1, "an empty value is not a measurement");
        let model = calibrate_with(&t, "static", &set, &[Side::Right], &measured).unwrap();
        assert_eq!(leg_segments(&model, Side::Right, Sex::Male).unwrap().lengths_m[2], 0.264);
        let p = table_of(parameters_table(&model, "S01", "static", Sex::Male).unwrap(), "segment_parameters");
        let source = p.str("length_source").unwrap();
        assert_eq!((0..3).map(|r| source.value(r)).collect::<Vec<_>>(), ["landmarks", "landmarks", "measurement"]);
        let m = table_of(model_table(&model, "S01", "static").unwrap(), "subject_model");
        let back = Subject::from_tables(&m, &p).unwrap();
        assert_eq!(back.model.measured_foot_length(Side::Right), Some(0.264));
        assert_eq!(back.leg(Side::Right).unwrap().lengths_m[2], 0.264);
        // The other side's measurement does not apply.
        let left = parse_measurements(&["left_foot_length=0.264".into()]).unwrap();
        let model = calibrate_with(&t, "static", &set, &[Side::Right], &left).unwrap();
        assert!((leg_segments(&model, Side::Right, Sex::Male).unwrap().lengths_m[2] - markers).abs() < 1e-12);
        let cm = parse_measurements(&["foot_length=0.0264".into()]).unwrap();
        let e = calibrate_with(&t, "static", &set, &[Side::Right], &cm).unwrap_err().to_string();
        assert!(e.contains("right_foot") && e.contains("foot_length = 0.0264 m") && e.contains("expected 80–150 %"), "{e}");
    }

    #[test]
    fn unknown_measurement_names_are_found() {
        let m = crate::model::parse_measurements(&["right_foot_length=0.25".into(), "foot_lenght=0.25".into(), "knee_width=0.1".into()])
            .unwrap();
        let known = vec!["knee_width".to_string(), "foot_length".to_string()];
        assert_eq!(crate::model::unknown_measurements(&m, &known), vec!["foot_lenght"]);
    }
}
