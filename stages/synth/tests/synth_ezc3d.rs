//! ezc3d reads the bundled synthetic recordings as stance-c3d does
//! (fixture from `tests/reference/synth_ezc3d.py`).

use std::path::Path;

#[test]
fn ezc3d_reads_the_bundled_synthetic_trial_as_we_do() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let fixture: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("tests/reference/fixtures/synth_ezc3d.json")).unwrap()).unwrap();
    let path = root.join(fixture["file"].as_str().unwrap());
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(
        bytes.len() as u64,
        fixture["bytes"].as_u64().unwrap(),
        "data/trials/S01_T01.c3d changed: rerun tests/reference/synth_ezc3d.py"
    );
    let c = stance_c3d::read_file(&path).unwrap();
    assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    let strings = |k: &str| fixture[k].as_array().unwrap().iter().map(|v| v.as_str().unwrap().to_string()).collect::<Vec<_>>();
    assert_eq!(c.points.labels, strings("point_labels"));
    assert_eq!(c.analogs.labels, strings("analog_labels"));
    assert_eq!(c.analogs.units, strings("analog_units"));
    assert_eq!(c.points.units, fixture["point_units"].as_str().unwrap());
    assert_eq!(
        (c.points.frames, c.analogs.samples),
        (fixture["n_frames"].as_u64().unwrap() as usize, fixture["n_samples"].as_u64().unwrap() as usize)
    );
    assert_eq!((c.points.rate_hz, c.analogs.rate_hz), (fixture["point_rate"].as_f64().unwrap(), fixture["analog_rate"].as_f64().unwrap()));
    let mut n = 0;
    for p in fixture["points"].as_array().unwrap() {
        let (f, k) = (p[0].as_u64().unwrap() as usize, p[1].as_u64().unwrap() as usize);
        let ours = c.points.xyz[c.points.index(f, k)];
        for d in 0..3 {
            // ezc3d scales the stored float32 in double precision (an ulp).
            let theirs = p[2][d].as_f64().unwrap();
            assert!((ours[d] as f64 - theirs).abs() <= 1e-12 * theirs.abs().max(1.0), "point {k} frame {f}: {} vs {theirs}", ours[d]);
        }
        n += 1;
    }
    for a in fixture["analogs"].as_array().unwrap() {
        let (s, ch) = (a[0].as_u64().unwrap() as usize, a[1].as_u64().unwrap() as usize);
        let ours = c.analogs.values[s * c.analogs.channels + ch];
        let theirs = a[2].as_f64().unwrap();
        assert!((ours - theirs).abs() <= 1e-6 * theirs.abs().max(1e-6), "analog {ch} sample {s}: {ours} vs {theirs}");
        n += 1;
    }
    assert_eq!(n, 440 + 590);
    let plates = c.force_platforms().unwrap();
    assert_eq!(plates.len(), 1);
    let ev = &fixture["events"][0];
    let e = c.events.iter().find(|e| e.label == ev["label"].as_str().unwrap()).unwrap();
    assert!((e.time_s - ev["time_s"].as_f64().unwrap()).abs() < 1e-6);
}
