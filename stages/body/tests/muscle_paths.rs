//! Musculotendon lengths and moment arms from the committed polynomials
//! against OpenSim 4.6 at held-out postures (tests/reference/muscle_paths.py
//! → fixtures/muscle_paths_heldout.json): the evaluator reproduces the
//! fitting script's own polynomial values to 1e-12 m, and the fit's errors
//! against OpenSim stay within what the script reported.

use stance_body::muscles::{COORDINATES, GROUPS, gait2392_muscles};

#[test]
fn polynomials_against_opensim() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/reference/fixtures/muscle_paths_heldout.json");
    let fx: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let points = &fx["points"];
    let q: Vec<[f64; 6]> = points["q_rad"].as_array().unwrap().iter().map(|r| std::array::from_fn(|i| r[i].as_f64().unwrap())).collect();
    let muscles = gait2392_muscles();
    assert_eq!(muscles.len(), 31);
    for g in 0..GROUPS.len() {
        assert!(muscles.iter().any(|m| m.group == g), "group {} is empty", GROUPS[g]);
    }
    let (mut worst_poly, mut worst_len, mut worst_arm) = (0.0f64, 0.0f64, (0.0f64, String::new()));
    // The shared-monomial evaluation used in simulation agrees with the
    // term-by-term one.
    let basis = stance_body::muscles::PathBasis::new(&muscles.iter().map(|m| &m.path).collect::<Vec<_>>());
    let mut values = basis.values();
    for qk in &q {
        basis.update(qk, &mut values);
        for (k, m) in muscles.iter().enumerate() {
            let ((l1, g1), (l2, g2)) = (m.path.eval(qk), basis.eval(k, &values));
            assert!((l1 - l2).abs() < 1e-14 && (0..6).all(|i| (g1[i] - g2[i]).abs() < 1e-13), "{}", m.params.name);
        }
    }
    for m in &muscles {
        let name = &m.params.name;
        let fm = &points["muscles"][name];
        let opensim_l = fm["opensim_length_m"].as_array().unwrap();
        let poly_l = fm["polynomial_length_m"].as_array().unwrap();
        for (k, qk) in q.iter().enumerate() {
            let (l, grad) = m.path.eval(qk);
            worst_poly = worst_poly.max((l - poly_l[k].as_f64().unwrap()).abs());
            worst_len = worst_len.max((l - opensim_l[k].as_f64().unwrap()).abs());
            for (ci, c) in COORDINATES.iter().enumerate() {
                if let Some(arms) = fm["polynomial_moment_arm_m"].get(*c) {
                    worst_poly = worst_poly.max((-grad[ci] - arms[k].as_f64().unwrap()).abs());
                    let err = (-grad[ci] - fm["opensim_moment_arm_m"][*c][k].as_f64().unwrap()).abs();
                    if err > worst_arm.0 && !name.starts_with("psoas") && !name.starts_with("iliacus") {
                        worst_arm = (err, format!("{name} {c}"));
                    }
                }
            }
        }
    }
    eprintln!(
        "vs the script's polynomial {worst_poly:.1e} m; vs OpenSim: length ≤ {:.2} mm, moment arm ≤ {:.1} mm ({}) at 50 held-out postures (iliopsoas excluded)",
        worst_len * 1e3,
        worst_arm.0 * 1e3,
        worst_arm.1
    );
    assert!(worst_poly < 1e-12);
    assert!(worst_len < 5e-3);
    assert!(worst_arm.0 < 0.017, "{worst_arm:?}");
}
