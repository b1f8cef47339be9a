//! The EMG chain against SciPy on real EMG channels of the public corpus
//! (fixtures from `tests/reference/emg.py`): envelope, MVC references,
//! excitation, neural activation and activation to 1e-9.

use stance_emg::{EmgParams, MvcMethod, envelope, mvc_reference, process};

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn matches_scipy_on_real_emg() {
    let Some(corpus) = stance_table::testdata::shared_data("c3d") else {
        return;
    };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/reference/fixtures/emg.json");
    let fx: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mut worst = 0.0f64;
    for case in fx["cases"].as_array().unwrap() {
        let c3d = stance_c3d::read_file(&corpus.join(case["file"].as_str().unwrap())).unwrap();
        let ch = c3d.analogs.labels.iter().position(|l| l == case["channel"].as_str().unwrap()).unwrap();
        let raw: Vec<f64> = (0..c3d.analogs.samples).map(|s| c3d.analogs.value(s, ch)).collect();
        let fs = case["fs"].as_f64().unwrap();
        assert_eq!(fs, c3d.analogs.rate_hz);
        let band = floats(&case["band"]);
        let mut p = EmgParams {
            bandpass_hz: (band[0], band[1]),
            c1: fx["c1"].as_f64().unwrap(),
            c2: fx["c2"].as_f64().unwrap(),
            shape: fx["shape"].as_f64().unwrap(),
            delay_s: fx["delay_s"].as_f64().unwrap(),
            ..EmgParams::default()
        };
        let env = envelope(&raw, fs, &p).unwrap();
        let mvc = env.iter().copied().fold(f64::MIN, f64::max);
        let want_mvc = case["mvc_envelope_peak"].as_f64().unwrap();
        assert!((mvc - want_mvc).abs() <= 1e-9 * want_mvc, "{mvc} vs {want_mvc}");
        assert!((mvc_reference(&raw, fs, &p).unwrap() - want_mvc).abs() <= 1e-9 * want_mvc);
        p.mvc = MvcMethod::RmsPeak(0.1);
        let rms = mvc_reference(&raw, fs, &p).unwrap();
        let want_rms = case["mvc_rms_peak"].as_f64().unwrap();
        assert!((rms - want_rms).abs() <= 1e-9 * want_rms, "rms {rms} vs {want_rms}");
        let a = process(&raw, fs, mvc, &p).unwrap();
        let idx: Vec<usize> = case["index"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
        for (name, ours, scale) in [
            ("envelope", &a.envelope, mvc),
            ("excitation", &a.excitation, 1.0),
            ("neural", &a.neural, 1.0),
            ("activation", &a.activation, 1.0),
        ] {
            for (k, want) in idx.iter().zip(floats(&case[name])) {
                let err = (ours[*k] - want).abs() / scale;
                worst = worst.max(err);
                assert!(err <= 1e-9, "{} {}: {name}[{k}] {} vs {want}", case["file"], case["channel"], ours[*k]);
            }
        }
    }
    eprintln!("7 real EMG channels: worst difference {worst:.1e} (of the MVC reference)");
}
