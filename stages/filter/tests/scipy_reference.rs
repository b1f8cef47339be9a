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
    assert_eq!(cases.len(), 4 * 8 * 4);
    let (mut worst_sos, mut worst_y) = (0.0f64, 0.0f64);
    let mut failures = Vec::new();
    let mut worst_other = 0.0f64;
    for c in cases {
        let order = c["order"].as_u64().unwrap() as usize;
        let fs = c["fs"].as_f64().unwrap();
        let fc = floats(&c["cutoff"]);
        let band = match c["band"].as_str().unwrap() {
            "lowpass" => Band::Lowpass(fc[0]),
            "highpass" => Band::Highpass(fc[0]),
            "bandpass" => Band::Bandpass(fc[0], fc[1]),
            _ => Band::Bandstop(fc[0], fc[1]),
        };
        let sos = design(order, band, fs).unwrap();
        let expected: Vec<Vec<f64>> = c["sos"].as_array().unwrap().iter().map(floats).collect();
        assert_eq!(sos.sections.len(), expected.len(), "sections, {c:?}");
        for (got, want) in sos.sections.iter().zip(&expected) {
            for (g, w) in got.iter().zip(want) {
                let err = (g - w).abs() / w.abs().max(1e-3);
                worst_sos = worst_sos.max(err);
                assert!(err < 1e-9, "{band:?} order {order} fs {fs}: sos {got:?} vs {want:?}");
            }
        }
        let x = floats(&c["x"]);
        let range = x.iter().fold(f64::MIN, |m, v| m.max(*v)) - x.iter().fold(f64::MAX, |m, v| m.min(*v));
        let y = sos.filtfilt(&x).unwrap();
        let want = floats(&c["y"]);
        let err = y.iter().zip(&want).map(|(g, w)| (g - w).abs() / range).fold(0.0f64, f64::max);
        worst_y = worst_y.max(err);
        // One case is ill-conditioned beyond float64: a 16-pole band-stop
        // leaving 0–1 Hz at 200 Hz (poles at radius 0.97). Its coefficients
        // agree with SciPy's to 2e-15, and the output to 7e-9 of the range;
        // it is held to 1e-8, every other case to 1e-9.
        let tolerance = if matches!(band, Band::Bandstop(a, b) if a == 1.0 && b == 90.0) && order == 8 { 1e-8 } else { 1e-9 };
        if tolerance == 1e-9 {
            worst_other = worst_other.max(err);
        }
        if err >= tolerance {
            failures.push(format!("{band:?} order {order} fs {fs}: output differs by {err:.1e} of the range"));
        }
    }
    eprintln!(
        "worst relative SOS error {worst_sos:.2e}, worst output error {worst_y:.2e} of the signal range ({worst_other:.2e} without the ill-conditioned case)"
    );
    assert!(failures.is_empty(), "{failures:#?}");
}
