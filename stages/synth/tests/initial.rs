//! Initial conditions from a recording (`stance_sim::initial`): on a
//! synthetic landing, the posture read from its joint angles at initial
//! contact is the posture the simulation started from, and the pelvis
//! velocity read from its markers is the drop's.

use stance_sim::initial::{InitialConditions, RateEstimate, from_angles, pelvis_velocity, to_toml};
use stance_sim::scenario::{Kind, Params, prepare};
use stance_synth::{SynthOptions, draw_subjects, simulate_trial, write_cohort};

#[test]
fn a_landing_s_initial_conditions_are_recovered_from_its_recording() {
    let dir = std::env::temp_dir().join(format!("stance-initial-{}", std::process::id()));
    let opts = SynthOptions::new(Kind::DropLanding, 1, 1, 21);
    write_cohort(&dir, &opts).unwrap();
    let subject = &draw_subjects(Kind::DropLanding, 1, 21)[0];
    let sim = simulate_trial(&opts, subject, 0).unwrap();
    let truth = stance_table::read_table(&dir.join("truth/S01_T01.parquet")).unwrap();
    // The JCS angles at contact against the model coordinates the
    // simulation started from.
    let (posture, velocity) = from_angles(&truth, "truth", "R", sim.rec.contact_s, RateEstimate::default()).unwrap();
    let p = &sim.params.posture;
    let pairs = [
        ("hip flexion", posture.hip_flexion_deg, p.hip_flexion_deg),
        ("hip adduction", posture.hip_adduction_deg, p.hip_adduction_deg),
        ("knee flexion", posture.knee_flexion_deg, p.knee_flexion_deg),
        ("ankle dorsiflexion", posture.ankle_dorsiflexion_deg, p.ankle_dorsiflexion_deg),
    ];
    let mut line = String::new();
    for (name, got, want) in pairs {
        let (got, want) = (got.unwrap(), want.unwrap());
        line += &format!(" {name} {got:.2}° (model {want:.2}°);");
        // Hip and knee: the JCS and the model's axes nearly agree; the
        // ankle's oblique talocrural axis makes its JCS angle differ more.
        let tol = if name.starts_with("ankle") { 6.0 } else { 1.5 };
        assert!((got - want).abs() < tol, "{name}: {got:.2}° from the angles, {want:.2}° in the model");
    }
    eprintln!("initial posture:{line}");
    // The leg falls rigidly: joint rates at contact are small (the flight
    // fit takes them from the 100 ms of fall before it).
    assert!(velocity.knee_flexion_deg_s.unwrap().abs() < 60.0 && velocity.hip_flexion_deg_s.unwrap().abs() < 60.0, "{velocity:?}");
    // The pelvis velocity from the markers at 200 Hz (the flight fit over
    // the 100 ms of fall, which the impact does not slow): the drop's
    // √(2gh) downwards.
    let v =
        pelvis_velocity(&dir.join("trials/S01_T01.c3d"), &["RASI", "LASI", "SACR"], sim.rec.contact_s, RateEstimate::default()).unwrap();
    let drop = (2.0 * 9.81 * sim.params.drop_height_m.unwrap()).sqrt();
    eprintln!("pelvis velocity at contact {v:?} m/s (the drop's {:.3} m/s down)", drop);
    assert!(v[0].abs() < 0.05 && v[1].abs() < 0.1 && (v[2] + drop).abs() < 0.05, "{v:?}");
    // The parameters read back and prepare a scenario.
    let ic = InitialConditions {
        time_s: sim.rec.contact_s,
        posture,
        velocity: stance_sim::scenario::VelocitySpec { pelvis_m_s: Some(v), ..velocity },
        pelvis: Default::default(),
    };
    let text = to_toml(&ic, "drop-landing", &stance_sim::scenario::SubjectSpec::basic("M", subject.mass_kg, subject.height_m), "truth");
    let params = Params::parse(&text, "initial.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    let back = params.velocity.pelvis_m_s.unwrap();
    assert!((0..3).all(|k| (back[k] - v[k]).abs() < 1e-4), "{back:?} vs {v:?}");
    prepare(&params).unwrap();
    // Missing markers are named.
    let e = pelvis_velocity(&dir.join("trials/S01_T01.c3d"), &["RASI", "XYZ"], sim.rec.contact_s, RateEstimate::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("no marker `XYZ`"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
