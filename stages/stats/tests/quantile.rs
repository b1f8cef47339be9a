//! `stance_stats::inference::quantile` against numpy 2.1.3's
//! `numpy.quantile` (default linear method): tests/reference/quantile.py →
//! fixtures/quantile.json, samples of 1 to 50 values, some with ties.

#[test]
fn quantiles_match_numpy() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/reference/fixtures/quantile.json");
    let fixture: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let floats = |v: &serde_json::Value| -> Vec<f64> { v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect() };
    let cases = fixture["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 10);
    for case in cases {
        let mut x = floats(&case["x"]);
        x.sort_by(f64::total_cmp);
        for (q, expected) in floats(&case["q"]).into_iter().zip(floats(&case["quantile"])) {
            let got = stance_stats::inference::quantile(&x, q).unwrap();
            assert!((got - expected).abs() <= 1e-12 * expected.abs().max(1.0), "n = {}, q = {q}: {got} vs numpy's {expected}", x.len());
        }
    }
    assert_eq!(stance_stats::inference::quantile(&[], 0.5), None);
}
