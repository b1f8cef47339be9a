//! Butterworth design and zero-lag filtering against SciPy
//! (fixtures from `tests/reference/butterworth.py`, versions pinned in
//! `tests/reference/requirements.txt`).

use stance_filter::{Band, design};

fn fixture() -> serde_json::Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/reference/fixtures/butterworth.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("fixture present")).unwrap()
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn matches_scipy_butter_sos_and_sosfiltfilt() {
    let fx = fixture();
    let cases = fx["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 36);
    let (mut worst_sos, mut worst_y) = (0.0f64, 0.0f64);
    for c in cases {
        let band = if c["band"] == "lowpass" { Band::Lowpass } else { Band::Highpass };
        let order = c["order"].as_u64().unwrap() as usize;
        let (fs, fc) = (c["fs"].as_f64().unwrap(), c["cutoff"].as_f64().unwrap());
        let sos = design(order, fc, fs, band).unwrap();
        let expected: Vec<Vec<f64>> = c["sos"].as_array().unwrap().iter().map(floats).collect();
        assert_eq!(sos.sections.len(), expected.len(), "sections, {c:?}");
        for (got, want) in sos.sections.iter().zip(&expected) {
            for (g, w) in got.iter().zip(want) {
                let err = (g - w).abs() / w.abs().max(1e-3);
                worst_sos = worst_sos.max(err);
                assert!(err < 1e-9, "{band:?} order {order} fs {fs} fc {fc}: sos {got:?} vs {want:?}");
            }
        }
        let y = sos.filtfilt(&floats(&c["x"])).unwrap();
        let want = floats(&c["y"]);
        for (g, w) in y.iter().zip(&want) {
            let err = (g - w).abs();
            worst_y = worst_y.max(err);
            assert!(err < 1e-9, "{band:?} order {order} fs {fs} fc {fc}: y {g} vs {w}");
        }
    }
    eprintln!("worst relative SOS error {worst_sos:.2e}, worst absolute output error {worst_y:.2e}");
}
