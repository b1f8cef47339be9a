//! The calibration problem's evaluations: one prepared model, many
//! stimulations, each in a reused workspace with the same result bit for
//! bit as in a fresh one (so the optimiser may spread them over threads),
//! and eq. 1 zero exactly at the targets' own curves.

use stance_calibrate::objective::{PARAMETERS, Problem, objective, parameter_names, stimulation};
use stance_calibrate::targets::{SAMPLES, Targets};
use stance_sim::initial::InitialConditions;
use stance_sim::scenario::Params;

fn params() -> Params {
    Params::parse(
        r#"
scenario = "drop-landing"
subject = { sex = "M", mass_kg = 80.0, height_m = 1.80 }
drop_height_m = 0.3
posture = { hip_flexion_deg = 20.0, knee_flexion_deg = 15.0, ankle_dorsiflexion_deg = -25.0 }
default_stimulation = 0.2
"#,
        "test",
    )
    .unwrap()
}

fn targets(mean: Vec<[f64; 12]>) -> Targets {
    Targets {
        subject: "S01".into(),
        trials: vec!["T01".into(), "T02".into(), "T03".into()],
        sd: vec![[1.0; 12]; SAMPLES],
        mean,
        sd_mean: [1.0; 12],
        initial: InitialConditions { time_s: 0.0, posture: Default::default(), velocity: Default::default(), pelvis: Default::default() },
        lowpass_hz: None,
    }
}

#[test]
fn evaluations_are_reproducible_in_a_reused_workspace() {
    let placeholder = targets(vec![[0.0; 12]; SAMPLES]);
    let problem = Problem::new(placeholder, &params()).unwrap();
    let p0 = vec![0.2; PARAMETERS];
    let mut p1 = p0.clone();
    p1[..5].iter_mut().for_each(|x| *x = 0.3); // gluteus maximus, all five nodes
    let mut fresh = problem.workspace();
    let c0 = problem.curves(&stimulation(&p0), &mut fresh).unwrap();
    assert_eq!(c0.len(), SAMPLES);
    let mut reused = problem.workspace();
    let c1 = problem.curves(&stimulation(&p1), &mut reused).unwrap();
    let again = problem.curves(&stimulation(&p0), &mut reused).unwrap();
    assert_eq!(c0, again, "a reused workspace changed the result");
    assert_ne!(c0, c1, "the stimulation has no effect");
    // eq. 1 at the targets' own curves is zero; elsewhere it is not.
    let own = Problem::new(targets(c0.clone()), &params()).unwrap();
    let mut data = own.workspace();
    assert_eq!(own.evaluate(&p0, &mut data).total, 0.0);
    let j1 = own.evaluate(&p1, &mut data);
    assert!(j1.total > 0.0 && j1.total.is_finite(), "{j1:?}");
    assert_eq!(j1.total, objective(&own.targets, &c1).total);
    // A simulation cut short counts as infinitely far.
    assert_eq!(objective(&own.targets, &c1[..100]).total, f64::INFINITY);
    let names = parameter_names();
    assert_eq!(names.len(), PARAMETERS);
    assert_eq!(names[0], "gluteus_maximus@0ms");
    assert_eq!(names[59], format!("{}@200ms", stance_body::muscles::GROUPS[11]));
}

#[test]
fn a_controlled_model_is_refused() {
    let mut p = params();
    p.control = Some(Default::default());
    let e = Problem::new(targets(vec![[0.0; 12]; SAMPLES]), &p).err().unwrap().to_string();
    assert!(e.contains("muscle-driven"), "{e}");
}

#[test]
fn a_trial_is_predicted_from_its_own_initial_conditions() {
    use stance_calibrate::fit::{PREDICTION_SAMPLES, prediction};
    use stance_calibrate::targets::TrialCurves;
    let p0 = vec![0.2; PARAMETERS];
    let calibrated = params();
    // A trial that started from another posture, simulated with the
    // calibrated stimulation: its own curves.
    let mut other = params();
    other.posture.knee_flexion_deg = Some(25.0);
    other.posture.hip_flexion_deg = Some(28.0);
    let own = Problem::new(targets(vec![[0.0; 12]; SAMPLES]), &other).unwrap();
    let mut data = own.workspace();
    let curves = own.curves(&stimulation(&p0), &mut data).unwrap();
    let ic =
        |p: &Params| InitialConditions { time_s: 0.0, posture: p.posture.clone(), velocity: p.velocity.clone(), pelvis: p.pelvis.clone() };
    let trial = TrialCurves {
        subject: "S01".into(),
        trial: "T02".into(),
        heel_strike_s: 0.3,
        values: curves.clone(),
        initial: ic(&other),
        lowpass_hz: None,
    };
    let problem = Problem::new(targets(vec![[0.0; 12]; SAMPLES]), &calibrated).unwrap();
    let (rows, diverged) = prediction(&problem, &calibrated, &p0, &trial, 80.0).unwrap();
    assert!(diverged.is_none());
    assert_eq!(rows.len(), 12);
    for r in &rows {
        assert_eq!((r.trial.as_str(), r.kind), ("T02", "prediction"));
        assert!((r.window_s - 0.1).abs() < 1e-12 && PREDICTION_SAMPLES == 101);
        assert_eq!(r.rms, 0.0, "{}: the prediction is not the simulation from the trial's own initial conditions", r.variable);
    }
    // From the calibrated (mean) initial conditions instead, it differs.
    let at_mean = TrialCurves { initial: ic(&calibrated), ..trial };
    let (rows, _) = prediction(&problem, &calibrated, &p0, &at_mean, 80.0).unwrap();
    let knee = rows.iter().find(|r| r.variable == "knee_flexion_deg").unwrap();
    assert!(knee.rms > 1.0, "{knee:?}");
    // The GRF rows are in body weights as well; the angles' are not.
    assert!(rows[11].rms_body_weights.is_some() && rows[0].rms_body_weights.is_none());
}
