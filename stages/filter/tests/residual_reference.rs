//! Winter's residual analysis against the same procedure on SciPy's filters
//! (fixtures from `tests/reference/residual_analysis.py`).

use stance_filter::residual::residual_analysis;

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn matches_the_scipy_reference() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/reference/fixtures/residual_analysis.json");
    let fx: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    for c in fx["cases"].as_array().unwrap() {
        let fs = c["fs"].as_f64().unwrap();
        let a = residual_analysis(&floats(&c["x"]), fs, c["order"].as_u64().unwrap() as usize).unwrap();
        assert_eq!(a.cutoffs_hz, floats(&c["cutoffs"]), "grid at {fs} Hz");
        let scale = a.residuals[0];
        for (got, want) in a.residuals.iter().zip(floats(&c["residuals"])) {
            assert!((got - want).abs() <= 1e-9 * scale, "{got} vs {want}");
        }
        assert!((a.noise_rms - c["noise_rms"].as_f64().unwrap()).abs() <= 1e-9 * scale);
        let want = c["chosen_hz"].as_f64();
        match (a.chosen_hz, want) {
            (Some(g), Some(w)) => assert!((g - w).abs() < 1e-6, "chosen {g} vs {w} Hz"),
            (g, w) => assert_eq!(g, w),
        }
        eprintln!("{fs} Hz: chosen cutoff {:?} Hz, noise {:.3e}", a.chosen_hz, a.noise_rms);
    }
}
