//! A type-4 force platform written by `stance_c3d::build` (volts and a 6×6
//! calibration matrix with cross-talk), read by ezc3d 1.7.2
//! (`tests/reference/c3d_type4.py`) and by us: the forces and centres of
//! pressure agree. The fixture file is the writer's current output
//! (regenerate with STANCE_REGENERATE_FIXTURES=1, then rerun the script).

use std::path::{Path, PathBuf};

use stance_c3d::build::{PlateSpec, RecordingSpec, recording};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/reference/fixtures").join(name)
}

/// 20 frames at 100 Hz, 10 analog samples per frame: a force that rises,
/// tilts and moves its centre of pressure across the plate.
fn spec() -> RecordingSpec {
    let gain = [500.0, 500.0, 1000.0, 3e5, 3e5, 1.5e5];
    let mut cal = [[0.0; 6]; 6];
    for (r, row) in cal.iter_mut().enumerate() {
        for (k, v) in row.iter_mut().enumerate() {
            *v = if r == k { gain[r] } else { 0.004 * (r as f64 - 2.5 * k as f64) * gain[r] };
        }
    }
    let plate = PlateSpec {
        centre_mm: [300.0, 200.0, 0.0],
        half_mm: [300.0, 200.0],
        origin_mm: [1.5, -2.0, -41.0],
        zero_frames: [1, 2],
        cal_matrix: Some(cal),
    };
    let (frames, per) = (20usize, 10usize);
    let mut values = Vec::new();
    for s in 0..frames * per {
        let x = s as f64 / (frames * per) as f64;
        let f = [40.0 * x, -25.0 * x, 100.0 + 900.0 * x];
        let cop = [0.15 + 0.3 * x, 0.1 + 0.15 * x, 0.0];
        let tz = 3.0 * x;
        let m = [cop[1] * f[2] - cop[2] * f[1], cop[2] * f[0] - cop[0] * f[2], cop[0] * f[1] - cop[1] * f[0] + tz];
        values.extend(plate.recorded(plate.channels(f, m)).unwrap());
    }
    RecordingSpec {
        name: "type4".into(),
        software: "stance test (SYNTHETIC)".into(),
        video_hz: 100.0,
        labels: vec!["A".into()],
        xyz_m: (0..frames).map(|k| [k as f64 * 0.01, 0.0, 0.1]).collect(),
        analog_per_frame: per,
        analog_labels: ["Fx1", "Fy1", "Fz1", "Mx1", "My1", "Mz1"].map(String::from).to_vec(),
        analog_units: ["V"; 6].map(String::from).to_vec(),
        analog_values: values,
        plate: Some(plate),
        events: vec![],
    }
}

#[test]
fn a_written_type4_plate_reads_as_ezc3d_reads_it() {
    let bytes = recording(&spec()).to_bytes();
    if std::env::var("STANCE_REGENERATE_FIXTURES").is_ok() {
        std::fs::write(fixture("stance_type4.c3d"), &bytes).unwrap();
    }
    let committed = std::fs::read(fixture("stance_type4.c3d")).expect("fixture present");
    assert!(
        committed == bytes,
        "the writer's output changed: regenerate with STANCE_REGENERATE_FIXTURES=1 cargo test -p stance-c3d --test type4, then run tests/reference/c3d_type4.py"
    );
    let fx: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("stance_type4_ezc3d.json")).expect("fixture present")).unwrap();
    use sha2::Digest;
    assert_eq!(
        fx["sha256"].as_str().unwrap(),
        format!("{:x}", sha2::Sha256::digest(&committed)),
        "the ezc3d fixture describes another file: rerun tests/reference/c3d_type4.py"
    );
    let c = stance_c3d::C3d::from_bytes(&committed).unwrap();
    let plates = c.force_platforms().unwrap();
    assert_eq!((plates[0].kind, plates[0].warnings.len()), (4, 0), "{:?}", plates[0].warnings);
    // ezc3d applies no FORCE_PLATFORM:ZERO baseline; neither do we here.
    let opts = stance_c3d::forceplate::WrenchOptions { cop_threshold_n: 10.0, zero_baseline: false };
    let w = c.wrenches(&plates[0], &opts).unwrap();
    let (force, cop) = (fx["force_n"].as_array().unwrap(), fx["cop_mm"].as_array().unwrap());
    assert_eq!(w.len(), force.len());
    let (mut worst_f, mut worst_cop) = (0.0f64, 0.0f64);
    for (k, wk) in w.iter().enumerate() {
        let f: Vec<f64> = force[k].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let p: Vec<f64> = cop[k].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        for a in 0..3 {
            worst_f = worst_f.max((wk.force_n[a] - f[a]).abs());
        }
        let ours = wk.cop_m.unwrap();
        for a in 0..2 {
            worst_cop = worst_cop.max((ours[a] * 1e3 - p[a]).abs());
        }
    }
    eprintln!("type-4 plate, stance vs ezc3d: force ≤ {worst_f:.2e} N, COP ≤ {worst_cop:.2e} mm apart");
    assert!(worst_f < 1e-3 && worst_cop < 1e-3, "{worst_f} N, {worst_cop} mm");
}
