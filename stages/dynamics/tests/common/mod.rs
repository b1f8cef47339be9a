//! Helpers shared by the real-data `stance-id` tests.

use std::path::{Path, PathBuf};

use stance_filter::{Band, FilterSpec, ShortRuns, filter_table};
use stance_table::{Provenance, read_table, schema, write_named, write_table};

#[allow(dead_code)]
/// Import a recording and filter it as the default pipeline does (markers
/// 10 Hz, forces 20 Hz, 4th-order zero-lag): the markers and forces tables.
/// The import's events (with the contacts on the unfiltered force) are
/// written beside them as `{name}_events.parquet`.
pub fn prepare(dir: &Path, subject: &str, name: &str, c3d: &Path) -> (PathBuf, PathBuf) {
    let opts = stance_import::ImportOptions::new(subject, name);
    let imp = stance_import::import(c3d, &opts).unwrap();
    let prov = Provenance::new("test", "0", serde_json::json!({}));
    let (m, f) = (dir.join(format!("{name}_markers_raw.parquet")), dir.join(format!("{name}_forces_raw.parquet")));
    write_table(&m, &schema::MARKERS, &imp.markers, &prov).unwrap();
    write_table(&f, &schema::FORCES, &imp.forces, &prov).unwrap();
    write_table(&dir.join(format!("{name}_events.parquet")), &schema::EVENTS, &imp.events, &prov).unwrap();
    let spec = |hz: f64, columns: Option<Vec<String>>| FilterSpec {
        band: Band::Lowpass(hz),
        order: 2,
        correct_passes: false,
        columns,
        sample_rate_hz: None,
        max_gap: 10,
        auto_cutoff: false,
        residual_report: false,
        short_runs: ShortRuns::Drop,
    };
    let out = |raw: &Path, s: &FilterSpec, name: &str| {
        let t = read_table(raw).unwrap();
        let (batch, _, _) = filter_table(&t, s).unwrap();
        let p = raw.with_file_name(name);
        write_named(&p, t.table_name.as_deref().unwrap(), &batch, &prov).unwrap();
        p
    };
    let xyz = Some(vec!["x_m".into(), "y_m".into(), "z_m".into()]);
    (out(&m, &spec(10.0, xyz), &format!("{name}_markers.parquet")), out(&f, &spec(20.0, None), &format!("{name}_forces.parquet")))
}

/// Pearson correlation of two equally long series.
#[allow(dead_code)]
pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    cov / (a.iter().map(|x| (x - ma).powi(2)).sum::<f64>() * b.iter().map(|y| (y - mb).powi(2)).sum::<f64>()).sqrt()
}

/// The subject model of a static markers table and the segment poses of a
/// trial's, written as `stance-kinematics calibrate` and `run` write them
/// (through the kinematics library): the subject model, segment
/// parameters and poses tables.
#[allow(dead_code)]
pub fn model_and_poses(
    dir: &Path,
    static_markers: &Path,
    markers: &Path,
    marker_set: &Path,
    sex: stance_kinematics::inertia::Sex,
    measurements: &[&str],
) -> (PathBuf, PathBuf, PathBuf) {
    use stance_kinematics::jcs::Side;
    use stance_kinematics::model::{Trajectories, calibrate_with, frame_times, limb_frames, parse_measurements};
    let set = stance_kinematics::markerset::MarkerSet::load(marker_set).unwrap();
    let measurements = parse_measurements(&measurements.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap();
    let st = read_table(static_markers).unwrap();
    let t = Trajectories::from_table(&st).unwrap();
    let sides: Vec<Side> =
        [Side::Right, Side::Left].into_iter().filter(|&s| calibrate_with(&t, "static", &set, &[s], &measurements).is_ok()).collect();
    let model = calibrate_with(&t, "static", &set, &sides, &measurements).unwrap();
    let (subject, trial) = (st.str("subject").unwrap().value(0).to_string(), st.str("trial").unwrap().value(0).to_string());
    let prov = Provenance::new("test", "0", serde_json::json!({}));
    let (m, s, p) = (dir.join(format!("{trial}_model.parquet")), dir.join(format!("{trial}_segments.parquet")), dir.join("poses.parquet"));
    write_table(&m, &schema::SUBJECT_MODEL, &stance_kinematics::subject::model_table(&model, &subject, &trial).unwrap(), &prov).unwrap();
    write_table(
        &s,
        &schema::SEGMENT_PARAMETERS,
        &stance_kinematics::subject::parameters_table(&model, &subject, &trial, sex).unwrap(),
        &prov,
    )
    .unwrap();
    let dt = read_table(markers).unwrap();
    let d = Trajectories::from_table(&dt).unwrap();
    let frames: Vec<(Side, Vec<_>)> = sides.iter().map(|&side| (side, limb_frames(&model, side, &d))).collect();
    let batch = stance_kinematics::poses::poses_table(&subject, dt.str("trial").unwrap().value(0), &frame_times(&dt, &d).unwrap(), &frames)
        .unwrap();
    write_table(&p, &schema::SEGMENT_POSES, &batch, &prov).unwrap();
    (m, s, p)
}
