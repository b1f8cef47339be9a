//! The `physics` table: given at the model's own values it is the model bit
//! for bit (what a diagnosis's nested candidates rely on: their null is the
//! base exactly); wobbling masses of share 0 are the rigid model; every
//! field changes the simulation; the table reads back from its TOML; out of
//! range values are one clear error.

use stance_sim::scenario::{Params, Physics, Sample, run};

const SIDESTEP: &str = r#"
scenario = "sidestep"
subject = { sex = "F", mass_kg = 61.0, height_m = 1.68 }
posture = { hip_flexion_deg = 45.0, hip_adduction_deg = -10.0, knee_flexion_deg = 20.0, ankle_dorsiflexion_deg = 10.0 }
default_stimulation = 0.3
duration_s = 0.06
step_s = 0.0005
joint_limits = true
"#;

fn params(extra: &str) -> Params {
    Params::parse(&format!("{SIDESTEP}{extra}"), "test.toml").unwrap_or_else(|e| panic!("{e}"))
}

fn samples(p: &Params) -> Vec<Sample> {
    run(p).unwrap_or_else(|e| panic!("{e}")).samples
}

fn bits(s: &[Sample]) -> Vec<u64> {
    s.iter().flat_map(|x| [x.grf.x, x.grf.y, x.grf.z].into_iter().chain(x.angles_deg).chain(x.knee)).map(f64::to_bits).collect()
}

#[test]
fn the_models_own_values_are_the_model_exactly() {
    let base = bits(&samples(&params("")));
    let defaults = "physics = { wobble_share = 0.9, wobble_frequency_hz = 15.0, wobble_damping_per_s = 30.0, foot_friction = 0.8, contact_stiffness_n_per_m15 = 100000.0, contact_damping_s_per_m = 1.0, joint_damping_nms_per_rad = 0.0, end_range_stiffness_nm_per_deg = 10.0, heel_pad_stiffness_n_per_m15 = 100000.0, heel_pad_damping_s_per_m = 1.0, heel_pad_exponent = 1.5, foot_slip_velocity_m_s = 0.1, leg_mass_scale = 1.0, leg_com_shift = 0.0 }\n";
    assert_eq!(bits(&samples(&params(defaults))), base, "the defaults given changed the simulation");
    assert_eq!(bits(&samples(&params("physics = {}\n"))), base);
    // Wobbling masses of no mass: the rigid model.
    let rigid = SIDESTEP.replace("height_m = 1.68 }", "height_m = 1.68, wobbling_masses = false }");
    let rigid = bits(&samples(&Params::parse(&rigid, "rigid.toml").unwrap()));
    assert_ne!(rigid, base);
    assert_eq!(bits(&samples(&params("physics = { wobble_share = 0.0, wobble_frequency_hz = 9.0 }\n"))), rigid);
}

#[test]
fn every_field_changes_the_simulation() {
    let base = samples(&params(""));
    for field in [
        "wobble_share = 0.6",
        "wobble_frequency_hz = 8.0",
        "wobble_damping_per_s = 80.0",
        "foot_friction = 0.3",
        "contact_stiffness_n_per_m15 = 30000.0",
        "contact_damping_s_per_m = 3.0",
        "joint_damping_nms_per_rad = 2.0",
        "heel_pad_stiffness_n_per_m15 = 20000.0",
        "heel_pad_damping_s_per_m = 4.0",
        "heel_pad_exponent = 2.2",
        "foot_slip_velocity_m_s = 0.4",
        "leg_mass_scale = 1.3",
        "leg_com_shift = 0.08",
    ] {
        let s = samples(&params(&format!("physics = {{ {field} }}\n")));
        let d = s.iter().zip(&base).map(|(a, b)| (a.grf - b.grf).norm()).fold(0.0, f64::max);
        assert!(d > 1.0, "{field}: the GRF moved by {d} N at most");
    }
    // Joint damping slows the knee's flexion after contact.
    let damped = samples(&params("physics = { joint_damping_nms_per_rad = 5.0 }\n"));
    let rate = |s: &[Sample]| s[40].angles_deg[6] - s[10].angles_deg[6];
    assert!(rate(&damped).abs() < rate(&base).abs(), "knee flexion over 10–40 ms: damped {} vs {}", rate(&damped), rate(&base));
    // The end-range stiffness acts past a joint's range: an ankle started
    // 5° beyond its 20° of dorsiflexion is pushed back harder when stiffer.
    let beyond = |extra: &str| {
        let text = format!("{}{extra}", SIDESTEP.replace("ankle_dorsiflexion_deg = 10.0", "ankle_dorsiflexion_deg = 25.0"));
        samples(&Params::parse(&text, "beyond.toml").unwrap())
    };
    let (soft, stiff) = (beyond(""), beyond("physics = { end_range_stiffness_nm_per_deg = 100.0 }\n"));
    let ankle = |s: &[Sample]| s[10].angles_deg[7];
    assert!(ankle(&stiff) < ankle(&soft) - 0.5, "ankle dorsiflexion at 10 ms: stiff {} vs {}", ankle(&stiff), ankle(&soft));
}

/// A heel pad of another exponent n: its elements' force at rest is
/// k·δ_r^1.5·(δ/δ_r)ⁿ (δ_r = 3 mm, the law's documented form), the rest of
/// the sole Hertzian as before.
#[test]
fn a_heel_pad_of_another_exponent_keeps_its_force_at_3_mm() {
    use stance_body::contact::ground_force;
    use stance_body::spatial::V3;
    let (k, n) = (40000.0, 2.2);
    let p = params(&format!("physics = {{ heel_pad_stiffness_n_per_m15 = {k}, heel_pad_exponent = {n} }}\n"));
    let prepared = stance_sim::scenario::prepare(&p).unwrap();
    let system = &prepared.sim.system;
    let heel = stance_sim::leg::heel_elements();
    let force = |c: &stance_body::contact::ContactParameters, depth: f64| ground_force(c, &V3::new(0.0, 0.0, -depth), &V3::zeros()).z;
    for i in 0..system.element_contact.len() {
        match &system.element_contact[i] {
            Some(pad) => {
                assert!(heel.contains(&i), "element {i} is not under the heel");
                for (depth, want) in [
                    (0.003, k * 0.003f64.powf(1.5)),
                    (0.006, k * 0.003f64.powf(1.5) * 2f64.powf(n)),
                    (0.0015, k * 0.003f64.powf(1.5) * 0.5f64.powf(n)),
                ] {
                    let got = force(pad, depth);
                    assert!((got - want).abs() <= 1e-9 * want, "element {i} at {depth} m: {got} N, the law says {want}");
                }
            }
            None => assert!(!heel.contains(&i), "heel element {i} has no pad"),
        }
    }
    let (sole, want) = (force(&system.contact, 0.003), 1e5 * 0.003f64.powf(1.5));
    assert!((sole - want).abs() <= 1e-12 * want, "the rest of the sole: {sole} N, Hertz's law {want}");
}

#[test]
fn the_table_reads_back_from_its_toml() {
    let p =
        Physics { wobble_share: Some(0.731), foot_friction: Some(0.55), joint_damping_nms_per_rad: Some(1.0 / 3.0), ..Default::default() };
    let back = params(&p.to_toml()).physics.unwrap();
    assert_eq!(back, p);
    assert_eq!(Physics::default().to_toml(), "");
}

#[test]
fn out_of_range_values_are_one_clear_error() {
    for (extra, want) in [
        ("physics = { foot_friction = 0.0 }\n", "physics.foot_friction = 0: expected 0.05–3"),
        ("physics = { wobble_share = 1.2 }\n", "physics.wobble_share = 1.2: expected 0–0.95"),
        ("physics = { joint_damping_nms_per_rad = -1.0 }\n", "physics.joint_damping_nms_per_rad = -1: expected 0–50"),
    ] {
        let e = run(&params(extra)).err().expect("out of range").to_string();
        assert!(e.contains(want), "{e}");
    }
    let rigid = SIDESTEP.replace("height_m = 1.68 }", "height_m = 1.68, wobbling_masses = false }");
    let e = run(&Params::parse(&format!("{rigid}physics = {{ wobble_share = 0.5 }}\n"), "x").unwrap()).err().unwrap().to_string();
    assert!(e.contains("needs wobbling masses"), "{e}");
    let e = Params::parse(&format!("{SIDESTEP}physics = {{ friction = 0.5 }}\n"), "model.toml").unwrap_err().to_string();
    assert!(e.contains("model.toml") && e.contains("friction"), "{e}");
}
