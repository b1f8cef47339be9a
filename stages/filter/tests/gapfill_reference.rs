//! Gap filling against SciPy's natural cubic spline (fixtures from
//! `tests/reference/gapfill.py`): filled values, what stays missing, edges.

use stance_filter::gaps::fill_gaps;

fn floats(v: &serde_json::Value) -> Vec<Option<f64>> {
    v.as_array().unwrap().iter().map(|x| x.as_f64()).collect()
}

#[test]
fn matches_scipy_cubic_spline_fill() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/reference/fixtures/gapfill.json");
    let fx: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let (mut worst, mut filled, mut missing) = (0.0f64, 0usize, 0usize);
    for (i, c) in fx["cases"].as_array().unwrap().iter().enumerate() {
        let t: Vec<f64> = floats(&c["t"]).into_iter().map(Option::unwrap).collect();
        let mut x = floats(&c["x"]);
        let want = floats(&c["y"]);
        let max_gap = c["max_gap"].as_u64().unwrap() as usize;
        let before = x.iter().filter(|v| v.is_none()).count();
        fill_gaps(&mut x, &t, max_gap);
        for (k, (got, w)) in x.iter().zip(&want).enumerate() {
            match (got, w) {
                (Some(g), Some(w)) => {
                    worst = worst.max((g - w).abs());
                    assert!((g - w).abs() < 1e-9, "case {i} sample {k}: {g} vs {w}");
                }
                (None, None) => missing += 1,
                _ => panic!("case {i} sample {k}: filled {got:?}, SciPy {w:?}"),
            }
        }
        filled += before - x.iter().filter(|v| v.is_none()).count();
    }
    eprintln!("{filled} samples filled, {missing} left missing; worst difference {worst:.1e}");
    assert!(filled > 50 && missing > 20, "the fixture exercises both");
}
