//! The closed-form law against SciPy's adaptive quadrature of eq. 13
//! (tests/reference/acl_law.py → fixtures/acl_law.json; 224 cases, two
//! parameter sets, ε 1e-4 … 0.5, ε̇ 0 … 50 s⁻¹).

use stance_acl::law::Law;

#[test]
fn closed_form_matches_scipy_quad() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/reference/fixtures/acl_law.json");
    let fixture: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let cases = fixture["cases"].as_array().unwrap();
    assert!(cases.len() >= 200);
    let mut worst: f64 = 0.0;
    for c in cases {
        let f = |k: &str| c[k].as_f64().unwrap();
        let law = Law { k_pa: f("K_pa"), eta_pa_s: f("eta_pa_s"), alpha: f("alpha"), beta: f("beta") };
        let (e, r) = (f("strain"), f("strain_rate_per_s"));
        let (elastic, viscous) = law.parts(e, r);
        for (ours, theirs, what) in
            [(law.stress(e, r), f("stress_pa"), "stress"), (elastic, f("elastic_pa"), "elastic"), (viscous, f("viscous_pa"), "viscous")]
        {
            let rel = if theirs == 0.0 { ours.abs() } else { (ours - theirs).abs() / theirs.abs() };
            worst = worst.max(rel);
            assert!(rel <= 1e-8, "{what} at ε {e}, ε̇ {r}, {law:?}: {ours} vs SciPy {theirs} ({rel:e})");
        }
    }
    eprintln!("closed form vs scipy.integrate.quad: worst relative difference {worst:.1e} over {} cases", cases.len());
}
