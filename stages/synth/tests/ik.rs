//! Inverse kinematics to the model's own coordinates (`stance_sim::ik`)
//! against the simulator's state: a synthetic landing's C3D markers (1 mm
//! noise) fitted with the subject model calibrated on its static C3D, the
//! coordinates compared with the `q_` truth columns — the simulated state
//! itself, not anything computed by the code under test.

use stance_kinematics::jcs::Side;
use stance_kinematics::model::{Measurements, calibrate_with};
use stance_kinematics::subject::{Subject, leg_segments};
use stance_sim::scenario::Kind;
use stance_synth::{SynthOptions, draw_subjects, lasem, write_cohort};

#[path = "common/ik_problem.rs"]
mod ik_problem;
use ik_problem::{fixture_dir, opensim_problem, problem_trajectories, trajectories, vec3};

/// Per coordinate: (name, RMS error, largest error) over the frames.
type Errors = Vec<(&'static str, f64, f64)>;

fn fit(dir: &std::path::Path, subject: &stance_synth::Subject, measurements: &Measurements) -> Errors {
    let id = &subject.id;
    let standing = trajectories(&dir.join(format!("trials/{id}_static.c3d")));
    let sex = if subject.sex == "F" { stance_kinematics::inertia::Sex::Female } else { stance_kinematics::inertia::Sex::Male };
    let model = calibrate_with(&standing, "static", &lasem(), &[Side::Right], measurements).unwrap();
    let legs = vec![(Side::Right, leg_segments(&model, Side::Right, sex).unwrap())];
    let calibrated = Subject { subject: id.clone(), static_trial: "static".into(), model, legs };
    let mm = stance_sim::ik::subject_marker_model(&calibrated, subject.mass_kg, subject.height_m, &standing, "static").unwrap();
    // The standing trial itself solves to zero joint coordinates on
    // average (each frame is off by its markers' noise).
    let still: Vec<[f64; 12]> = mm.solve(&standing).iter().map(|s| mm.coordinates(&s.as_ref().unwrap().q).table_values()).collect();
    let mean: Vec<f64> = (6..12).map(|k| still.iter().map(|v| v[k]).sum::<f64>() / still.len() as f64).collect();
    assert!(mean.iter().all(|v| v.abs() < 0.05), "standing, mean joint coordinates: {mean:?}");
    let trial = trajectories(&dir.join(format!("trials/{id}_T01.c3d")));
    let solved = mm.solve(&trial);
    assert!(solved.iter().all(Option::is_some), "every frame has its markers");
    let truth = stance_table::read_table(&dir.join(format!("truth/{id}_T01.parquet"))).unwrap();
    let names = stance_table::schema::MODEL_COORDINATES.columns[5..17].iter().map(|c| c.name).collect::<Vec<_>>();
    let every = (1000.0 / trial.rate_hz).round() as usize;
    let mut out = Vec::new();
    for (k, name) in names.iter().enumerate() {
        let column = truth.f64(&format!("q_{name}")).unwrap();
        let errors: Vec<f64> = solved
            .iter()
            .enumerate()
            .map(|(f, s)| mm.coordinates(&s.as_ref().unwrap().q).table_values()[k] - column.value(f * every))
            .collect();
        let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
        out.push((*name, rms, errors.iter().fold(0.0f64, |m, e| m.max(e.abs()))));
    }
    out
}

#[test]
fn recovers_the_simulated_coordinates_from_noisy_markers() {
    let base = std::env::temp_dir().join(format!("stance-ik-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let subject = &draw_subjects(Kind::DropLanding, 1, 11)[0];
    // A lab's measured foot length: the model's own (heel to toe tip).
    let foot = stance_sim::subject::GAIT2392_FOOT_M * subject.height_m / stance_sim::subject::GAIT2392_STATURE_M;
    let measured: Measurements = [("foot_length".to_string(), foot)].into();
    let report = |e: &Errors| e.iter().map(|(n, r, m)| format!("{n} {r:.3}/{m:.3}")).collect::<Vec<_>>().join(", ");
    // Noise-free markers: what is left is the method's own error (marker
    // placement from the standing trial, the scaled model, convergence).
    let exact = base.join("exact");
    write_cohort(&exact, &SynthOptions { marker_noise_m: 0.0, ..SynthOptions::new(Kind::DropLanding, 1, 1, 11) }).unwrap();
    let method = fit(&exact, subject, &measured);
    eprintln!("IK against the simulated state (RMS/max; m or °), noise-free markers: {}", report(&method));
    for (name, rms, max) in &method {
        let bound = if name.ends_with("_m") { 1e-4 } else { 0.02 };
        assert!(*max <= bound, "{name}: largest error {max} (RMS {rms}) over {bound} on noise-free markers");
    }
    // 1 mm of white noise per coordinate, unfiltered: every coordinate
    // within 0.5° RMS, the pelvis within 5 mm.
    let noisy = base.join("noisy");
    write_cohort(&noisy, &SynthOptions::new(Kind::DropLanding, 1, 1, 11)).unwrap();
    let with = fit(&noisy, subject, &measured);
    eprintln!("IK against the simulated state, 1 mm noise, measured foot: {}", report(&with));
    let without = fit(&noisy, subject, &Measurements::new());
    eprintln!("IK against the simulated state, 1 mm noise, heel-toe markers as the foot: {}", report(&without));
    for (name, rms, max) in &with {
        let bound = if name.ends_with("_m") { 0.005 } else { 0.5 };
        assert!(*rms <= bound, "{name}: RMS {rms} (max {max}) over {bound}");
    }
    std::fs::remove_dir_all(&base).unwrap();
}

/// `stance-sim initial` from the model's coordinates: on noise-free markers
/// the posture, pelvis orientation and velocities at initial contact are
/// the state the simulation started from, and the scenario they write
/// starts from that configuration.
#[test]
fn initial_conditions_from_the_model_coordinates_are_the_simulation_s() {
    use stance_sim::initial::{InitialConditions, RateEstimate, from_coordinates, to_toml};
    let dir = std::env::temp_dir().join(format!("stance-ik-initial-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let opts = SynthOptions { marker_noise_m: 0.0, ..SynthOptions::new(Kind::DropLanding, 1, 1, 11) };
    write_cohort(&dir, &opts).unwrap();
    let subject = &draw_subjects(Kind::DropLanding, 1, 11)[0];
    let sim = stance_synth::simulate_trial(&opts, subject, 0).unwrap();
    let standing = trajectories(&dir.join("trials/S01_static.c3d"));
    let sex = stance_kinematics::inertia::Sex::Male;
    let model = calibrate_with(&standing, "static", &lasem(), &[Side::Right], &Measurements::new()).unwrap();
    let legs = vec![(Side::Right, leg_segments(&model, Side::Right, sex).unwrap())];
    let calibrated = Subject { subject: "S01".into(), static_trial: "static".into(), model, legs };
    let mm = stance_sim::ik::subject_marker_model(&calibrated, subject.mass_kg, subject.height_m, &standing, "static").unwrap();
    let trial = trajectories(&dir.join("trials/S01_T01.c3d"));
    let solved = mm.solve(&trial);
    let times: Vec<f64> = (0..trial.frames).map(|f| f as f64 / trial.rate_hz).collect();
    let batch = stance_sim::ik::coordinates_table("S01", "T01", &times, &solved, &mm).unwrap();
    let table = stance_table::Table { path: "coordinates".into(), batch, table_name: Some("model_coordinates".into()), provenance: None };
    let t = sim.rec.contact_s;
    let (posture, velocity, pelvis) = from_coordinates(&table, "coordinates", t, RateEstimate::default()).unwrap();
    let want = &sim.params.posture;
    let pairs = [
        ("hip flexion", posture.hip_flexion_deg, want.hip_flexion_deg),
        ("hip adduction", posture.hip_adduction_deg, want.hip_adduction_deg),
        ("hip rotation", posture.hip_rotation_deg, want.hip_rotation_deg),
        ("knee flexion", posture.knee_flexion_deg, want.knee_flexion_deg),
        ("ankle dorsiflexion", posture.ankle_dorsiflexion_deg, want.ankle_dorsiflexion_deg),
        ("subtalar inversion", posture.subtalar_inversion_deg, want.subtalar_inversion_deg),
    ];
    let mut line = String::new();
    for (name, got, want) in pairs {
        let (got, want) = (got.unwrap(), want.unwrap_or(0.0));
        line += &format!(" {name} {got:.3}° (simulated {want:.3}°);");
        assert!((got - want).abs() < 0.05, "{name}: {got}° from the coordinates, {want}° simulated");
    }
    eprintln!("initial posture from the model's coordinates:{line}");
    // The pelvis fell upright and without turning. The flight fit takes
    // the state at contact from the 100 ms of fall before it, which the
    // impact (that pitches the pelvis at once) does not reach: at contact
    // and 20 ms before it the rates are the ballistic ones.
    for a in [pelvis.somersault_deg, pelvis.tilt_deg, pelvis.twist_deg] {
        assert!(a.unwrap().abs() < 0.05, "{pelvis:?}");
    }
    let drop = (2.0 * 9.81 * sim.params.drop_height_m.unwrap()).sqrt();
    let (w, v) = (pelvis.angular_velocity_deg_s.unwrap(), velocity.pelvis_m_s.unwrap());
    eprintln!("pelvis at contact: angular velocity {w:?} °/s, velocity {v:?} m/s (the drop's {drop:.3} m/s down)");
    assert!(w.iter().all(|x| x.abs() < 0.5) && v[0].abs() < 0.005 && v[1].abs() < 0.005 && (v[2] + drop).abs() < 0.005, "{w:?} {v:?}");
    let (_, fall_v, fall_pelvis) = from_coordinates(&table, "coordinates", t - 0.02, RateEstimate::default()).unwrap();
    let (w, v) = (fall_pelvis.angular_velocity_deg_s.unwrap(), fall_v.pelvis_m_s.unwrap());
    let ballistic = -drop + 9.81 * 0.02;
    eprintln!("pelvis 20 ms before contact: angular velocity {w:?} °/s, velocity {v:?} m/s (ballistic {ballistic:.3} m/s)");
    assert!(w.iter().all(|x| x.abs() < 0.5), "{w:?}");
    assert!(v[0].abs() < 0.005 && v[1].abs() < 0.005 && (v[2] - ballistic).abs() < 0.005, "{v:?}");
    // Written, read back and prepared: the scenario starts where the
    // simulation did.
    let ic = InitialConditions { time_s: t, posture, velocity, pelvis };
    let text =
        to_toml(&ic, "drop-landing", &stance_sim::scenario::SubjectSpec::basic("M", subject.mass_kg, subject.height_m), "coordinates");
    let params = stance_sim::scenario::Params::parse(&text, "initial.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(params.pelvis.somersault_deg.map(|x| (x * 1e4).round()), ic.pelvis.somersault_deg.map(|x| (x * 1e4).round()));
    let prepared = stance_sim::scenario::prepare(&params).unwrap();
    let started = stance_sim::ik::coordinates_of(&prepared.sim.system.model, &prepared.sim.initial_state).table_values();
    let simulated = stance_sim::ik::coordinates_of(&prepared.sim.system.model, &sim.rec.states[(t * 1e3).round() as usize]).table_values();
    for k in 3..12 {
        assert!((started[k] - simulated[k]).abs() < 0.05, "coordinate {k}: {} started, {} simulated", started[k], simulated[k]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Writes `tests/reference/fixtures/opensim_ik/problem.json`, the input of
/// `tests/reference/opensim_ik.py`, when `STANCE_WRITE_OPENSIM_IK=1`.
#[test]
fn write_the_opensim_problem() {
    if std::env::var("STANCE_WRITE_OPENSIM_IK").as_deref() != Ok("1") {
        return;
    }
    let dir = std::env::temp_dir().join(format!("stance-ik-osim-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (mm, trial) = opensim_problem(&dir);
    let v = |x: &nalgebra::Vector3<f64>| serde_json::json!([x.x, x.y, x.z]);
    let joints: Vec<serde_json::Value> = mm
        .model
        .joints
        .iter()
        .map(|j| {
            let r = &j.placement.rot;
            let (kind, axis) = match j.kind {
                stance_body::model::JointKind::Free => ("free", None),
                stance_body::model::JointKind::Revolute { axis } => ("revolute", Some(v(&axis))),
                stance_body::model::JointKind::Prismatic { .. } => panic!("no prismatic joints in the leg"),
            };
            serde_json::json!({
                "name": j.name,
                "parent": j.parent.map(|p| mm.model.joints[p].name.clone()),
                "kind": kind,
                "axis": axis,
                "placement_position_m": v(&j.placement.pos),
                "placement_rotation": [[r[(0, 0)], r[(0, 1)], r[(0, 2)]], [r[(1, 0)], r[(1, 1)], r[(1, 2)]], [r[(2, 0)], r[(2, 1)], r[(2, 2)]]],
            })
        })
        .collect();
    let markers: Vec<serde_json::Value> = mm
        .markers
        .iter()
        .map(|m| serde_json::json!({"label": m.label, "body": mm.model.joints[m.body].name, "local_m": v(&m.local)}))
        .collect();
    let frames: Vec<Vec<Option<serde_json::Value>>> =
        (0..trial.frames).map(|f| mm.markers.iter().map(|m| trial.markers[&m.label][f].map(|p| v(&p))).collect()).collect();
    let standing = mm.coordinates(&mm.standing);
    let rot = stance_sim::ik::pelvis_rotation(&standing.pelvis_quaternion);
    let doc = serde_json::json!({
        "description": "SYNTHETIC. stance-sim's scaled right leg (12 DoF) with markers placed by stance_sim::ik from a synthetic standing trial, and one synthetic drop landing's markers (1 mm noise, as written to C3D), lab metres, Z up. Input of tests/reference/opensim_ik.py.",
        "generated_by": "STANCE_WRITE_OPENSIM_IK=1 cargo test -p stance-synth --test ik write_the_opensim_problem",
        "rate_hz": trial.rate_hz,
        "joints": joints,
        "markers": markers,
        "standing": {
            "pelvis_position_m": v(&standing.pelvis_position),
            "pelvis_rotation": [[rot[(0, 0)], rot[(0, 1)], rot[(0, 2)]], [rot[(1, 0)], rot[(1, 1)], rot[(1, 2)]], [rot[(2, 0)], rot[(2, 1)], rot[(2, 2)]]],
        },
        "frames_m": frames,
    });
    std::fs::create_dir_all(fixture_dir()).unwrap();
    std::fs::write(fixture_dir().join("problem.json"), serde_json::to_string(&doc).unwrap()).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Against OpenSim 4.6: the same model, markers and trial
/// (`problem.json`) solved by OpenSim's InverseKinematicsSolver
/// (`tests/reference/opensim_ik.py` → `opensim.json`) and by stance.
#[test]
fn matches_opensim_inverse_kinematics() {
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(fixture_dir().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))).unwrap()
    };
    let (problem, osim) = (read("problem.json"), read("opensim.json"));
    let dir = std::env::temp_dir().join(format!("stance-ik-vs-osim-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (mm, _) = opensim_problem(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
    // The committed problem is the one stance builds today.
    for (m, p) in mm.markers.iter().zip(problem["markers"].as_array().unwrap()) {
        assert_eq!(p["label"], m.label.as_str());
        assert!((vec3(&p["local_m"]) - m.local).norm() < 1e-12, "{}: the fixture is stale; regenerate it (see opensim_ik.py)", m.label);
    }
    let t = problem_trajectories(&mm, &problem);
    let solved = mm.solve(&t);
    let expected = osim["frames"].as_array().unwrap();
    assert_eq!(expected.len(), solved.len());
    let (mut joint, mut position, mut orientation, mut rms_gap) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (s, e) in solved.iter().zip(expected) {
        let s = s.as_ref().unwrap();
        for j in mm.model.joints.iter().filter(|j| j.kind != stance_body::model::JointKind::Free) {
            let theirs = e["coordinates_rad"][j.name.as_str()].as_f64().unwrap();
            joint = joint.max((s.q[j.idx_q] - theirs).abs().to_degrees());
        }
        let c = mm.coordinates(&s.q);
        position = position.max((c.pelvis_position - vec3(&e["pelvis_position_m"])).norm());
        let r = e["pelvis_rotation"].as_array().unwrap();
        let theirs = nalgebra::Matrix3::from_fn(|i, k| r[i][k].as_f64().unwrap());
        let ours = stance_sim::ik::pelvis_rotation(&c.pelvis_quaternion);
        orientation = orientation.max(nalgebra::Rotation3::from_matrix_unchecked(ours.transpose() * theirs).angle().to_degrees());
        let errors: Vec<f64> = s.residuals.iter().flatten().copied().collect();
        let ours_rms = (errors.iter().map(|x| x * x).sum::<f64>() / errors.len() as f64).sqrt();
        rms_gap = rms_gap.max(ours_rms - e["rms_marker_error_m"].as_f64().unwrap());
    }
    eprintln!(
        "against OpenSim {}: joint coordinates within {joint:.2e}°, pelvis within {:.2e} mm and {orientation:.2e}°; \
         our RMS marker error at most {:.2e} mm above OpenSim's",
        osim["versions"]["opensim"],
        position * 1e3,
        rms_gap * 1e3
    );
    assert!(joint <= 1e-4 && orientation <= 1e-4 && position <= 1e-6, "{joint}° {orientation}° {position} m");
    assert!(rms_gap <= 1e-6, "our fit's RMS marker error is {rms_gap} m above OpenSim's");
}

/// A sidestep's state at heel strike from its recording: 8 muscle-driven
/// sidesteps drawn from the calibrated S01 model (1 mm marker noise, 200
/// Hz), against the state each simulation started from — the truth
/// columns and the trial's own parameters, nothing of the code under test.
/// Two things the diagnosis's chain was built on: (1) the joint rates at
/// contact from a quadratic through the 100 ms of flight before it
/// (`RateEstimate::Flight`) on the unfiltered markers' inverse kinematics
/// are the simulated ones, where the five-frame centred slope on 20 Hz
/// low-passed markers (the study pipelines' tables) is tens of °/s off;
/// (2) a low-pass across heel strike shifts the early-stance angles, which
/// the unfiltered markers' inverse kinematics does not.
#[test]
fn a_sidestep_s_contact_state_comes_from_the_flight_before_it() {
    use stance_sim::initial::{RateEstimate, from_coordinates};
    const TRIALS: usize = 8;
    let base = std::env::temp_dir().join(format!("stance-ik-flight-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let source = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/calibrated/sidestep/S01_calibrated.toml");
    let generator = stance_sim::scenario::Params::parse(&std::fs::read_to_string(&source).unwrap(), "S01_calibrated.toml").unwrap();
    let mut opts = SynthOptions::new(Kind::Sidestep, 1, TRIALS, 5);
    opts.generators = vec![("S01_calibrated.toml".into(), generator)];
    write_cohort(&base, &opts).unwrap();
    let subject = &stance_synth::generator_subjects(&opts).unwrap()[0];
    let id = &subject.id;
    let standing = trajectories(&base.join(format!("trials/{id}_static.c3d")));
    let sex = if subject.sex == "F" { stance_kinematics::inertia::Sex::Female } else { stance_kinematics::inertia::Sex::Male };
    let model = calibrate_with(&standing, "static", &lasem(), &[Side::Right], &Measurements::new()).unwrap();
    let legs = vec![(Side::Right, leg_segments(&model, Side::Right, sex).unwrap())];
    let calibrated = Subject { subject: id.clone(), static_trial: "static".into(), model, legs };
    let mm = stance_sim::ik::subject_marker_model(&calibrated, subject.mass_kg, subject.height_m, &standing, "static").unwrap();
    let names = stance_table::schema::MODEL_COORDINATES.columns[5..17].iter().map(|c| c.name).collect::<Vec<_>>();
    // The six leg coordinates: columns 6–11 of the twelve.
    let leg = ["hip flexion", "hip adduction", "hip rotation", "knee flexion", "ankle dorsiflexion", "subtalar inversion"];
    let lowpass = stance_filter::design(2, stance_filter::Band::Lowpass(20.0), 200.0).unwrap();
    // Per method: the rate errors (°/s) summed over the trials; per marker
    // filter: the angle errors (°) of each frame of the first 30 ms.
    let mut rate_sum = [[0.0f64; 6]; 3];
    let mut early_sum = [vec![[0.0f64; 6]; 7], vec![[0.0f64; 6]; 7]];
    for k in 0..TRIALS {
        let sim = stance_synth::simulate_trial(&opts, subject, k).unwrap();
        let want = sim.params.velocity.leg_deg_s().map(|r| r.unwrap_or(0.0));
        let raw = trajectories(&base.join(format!("trials/{id}_T{:02}.c3d", k + 1)));
        let mut filtered = raw.clone();
        for samples in filtered.markers.values_mut() {
            for axis in 0..3 {
                let x: Vec<f64> = samples.iter().map(|p| p.unwrap()[axis]).collect();
                for (p, y) in samples.iter_mut().zip(lowpass.filtfilt(&x).unwrap()) {
                    p.as_mut().unwrap()[axis] = y;
                }
            }
        }
        let truth = stance_table::read_table(&base.join(format!("truth/{id}_T{:02}.parquet", k + 1))).unwrap();
        let every = (1000.0 / raw.rate_hz).round() as usize;
        let contact = (sim.rec.contact_s * raw.rate_hz).round() as usize;
        for (f, markers) in [&raw, &filtered].into_iter().enumerate() {
            let solved = mm.solve(markers);
            let times: Vec<f64> = (0..markers.frames).map(|i| i as f64 / markers.rate_hz).collect();
            let batch = stance_sim::ik::coordinates_table(id, &format!("T{:02}", k + 1), &times, &solved, &mm).unwrap();
            let table =
                stance_table::Table { path: "coordinates".into(), batch, table_name: Some("model_coordinates".into()), provenance: None };
            let estimates: &[(usize, RateEstimate)] =
                if f == 0 { &[(0, RateEstimate::default())] } else { &[(1, RateEstimate::Centred), (2, RateEstimate::default())] };
            for &(m, estimate) in estimates {
                let (_, velocity, _) = from_coordinates(&table, "coordinates", sim.rec.contact_s, estimate).unwrap();
                let got = velocity.leg_deg_s().map(Option::unwrap);
                for c in 0..6 {
                    rate_sum[m][c] += got[c] - want[c];
                }
            }
            for (i, sum) in early_sum[f].iter_mut().enumerate() {
                let frame = contact + i;
                let q = mm.coordinates(&solved[frame].as_ref().unwrap().q).table_values();
                for c in 0..6 {
                    sum[c] += q[6 + c] - truth.f64(&format!("q_{}", names[6 + c])).unwrap().value(frame * every);
                }
            }
        }
    }
    let n = TRIALS as f64;
    let worst = |m: usize| (0..6).map(|c| (rate_sum[m][c] / n).abs()).fold(0.0, f64::max);
    let label = ["flight fit, unfiltered markers", "centred slope, 20 Hz markers", "flight fit, 20 Hz markers"];
    for m in 0..3 {
        let line: Vec<String> = (0..6).map(|c| format!("{} {:+.1}", leg[c], rate_sum[m][c] / n)).collect();
        eprintln!("mean contact-rate error (°/s), {}: {}", label[m], line.join(", "));
    }
    assert!(worst(0) < 10.0, "the flight fit on unfiltered markers: {:?}", rate_sum[0]);
    assert!(worst(2) < 25.0, "the flight fit on 20 Hz markers: {:?}", rate_sum[2]);
    assert!(worst(1) > 50.0, "the centred slope across the impact: {:?}", rate_sum[1]);
    // The mean angle error over the first 30 ms after contact (200 Hz
    // frames 0–6), its largest per coordinate.
    let early: Vec<[f64; 6]> =
        (0..2).map(|f| std::array::from_fn(|c| early_sum[f].iter().map(|s| (s[c] / n).abs()).fold(0.0, f64::max))).collect();
    for (f, name) in ["unfiltered", "20 Hz low-passed"].iter().enumerate() {
        let line: Vec<String> = (0..6).map(|c| format!("{} {:.2}", leg[c], early[f][c])).collect();
        eprintln!("largest mean angle error (°) over 0–30 ms after contact, {name} markers: {}", line.join(", "));
    }
    assert!(early[0].iter().all(|e| *e < 0.5), "unfiltered: {:?}", early[0]);
    assert!(early[1].iter().fold(0.0f64, |m, e| m.max(*e)) > 1.0, "20 Hz: {:?}", early[1]);
    std::fs::remove_dir_all(&base).unwrap();
}
