//! The inverse-kinematics problem the tests and the benchmark share: a
//! synthetic cohort's C3D read into trajectories, and the scaled model with
//! its markers placed from the standing trial.

use stance_kinematics::jcs::Side;
use stance_kinematics::model::{Measurements, Trajectories, calibrate_with};
use stance_kinematics::subject::{Subject, leg_segments};
use stance_sim::scenario::Kind;
use stance_synth::{SynthOptions, draw_subjects, lasem, write_cohort};

/// A C3D's markers (metres), every label, invisible samples `None`.
pub fn trajectories(path: &std::path::Path) -> Trajectories {
    let c = stance_c3d::read_file(path).unwrap();
    let p = &c.points;
    let to_m = stance_c3d::length_to_m(&p.units).unwrap();
    let mut t = Trajectories { frames: p.frames, rate_hz: p.rate_hz, markers: Default::default() };
    for (i, label) in p.labels.iter().enumerate() {
        let samples = (0..p.frames)
            .map(|f| {
                let k = f * p.count + i;
                (p.residual[k] >= 0.0).then(|| nalgebra::Vector3::from_iterator(p.xyz[k].iter().map(|v| *v as f64 * to_m)))
            })
            .collect();
        t.markers.insert(label.trim().to_string(), samples);
    }
    t
}

/// The fitted model, its markers and a noisy synthetic trial, as the
/// OpenSim comparison's inputs see them.
pub fn opensim_problem(dir: &std::path::Path) -> (stance_sim::ik::MarkerModel, Trajectories) {
    let opts = SynthOptions::new(Kind::DropLanding, 1, 1, 11);
    write_cohort(dir, &opts).unwrap();
    let subject = &draw_subjects(Kind::DropLanding, 1, 11)[0];
    let standing = trajectories(&dir.join("trials/S01_static.c3d"));
    let model = calibrate_with(&standing, "static", &lasem(), &[Side::Right], &Measurements::new()).unwrap();
    let legs = vec![(Side::Right, leg_segments(&model, Side::Right, stance_kinematics::inertia::Sex::Male).unwrap())];
    let calibrated = Subject { subject: "S01".into(), static_trial: "static".into(), model, legs };
    let mm = stance_sim::ik::subject_marker_model(&calibrated, subject.mass_kg, subject.height_m, &standing, "static").unwrap();
    (mm, trajectories(&dir.join("trials/S01_T01.c3d")))
}

pub fn fixture_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/reference/fixtures/opensim_ik")
}

/// The committed problem's measured markers (`problem.json`), in the
/// model's marker order.
pub fn problem_trajectories(mm: &stance_sim::ik::MarkerModel, problem: &serde_json::Value) -> Trajectories {
    let frames = problem["frames_m"].as_array().unwrap();
    let mut t = Trajectories { frames: frames.len(), rate_hz: problem["rate_hz"].as_f64().unwrap(), markers: Default::default() };
    for (i, m) in mm.markers.iter().enumerate() {
        t.markers.insert(m.label.clone(), frames.iter().map(|f| (!f[i].is_null()).then(|| vec3(&f[i]))).collect());
    }
    t
}

/// A JSON [x, y, z].
pub fn vec3(v: &serde_json::Value) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), v[2].as_f64().unwrap())
}
