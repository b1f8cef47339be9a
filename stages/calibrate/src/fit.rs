//! The calibration itself: the 60 stimulation parameters annealed against
//! eq. 1 (Corana et al. 1987 / Goffe et al. 1994, [`stance_sim::anneal`],
//! McLean et al. 2008's method), and the fit per variable.
//!
//! **Chains.** The evaluation budget is split over independent annealing
//! chains from the same start, each with its own seed
//! (`seed + chain`), run in parallel (rayon, one workspace per chain); the
//! best chain's parameters are kept (the lowest J, the lower chain number on
//! a tie). Each chain is deterministic, so the result is bit-identical on
//! any number of threads.
//!
//! **Schedule.** Goffe's defaults for 60 parameters (300 step adjustments
//! of 20 sweeps per temperature: 360 000 evaluations before the first
//! cooling) do not fit a budget of minutes at 4–8 ms an evaluation, so a
//! temperature here is [`ADJUSTMENTS`] adjustments of [`CYCLES`] sweeps
//! (1 200 evaluations), cooled by Goffe's 0.85, from T₀ = [`T0_FRACTION`]
//! of the start's J. Steps start at a quarter of the [0, 1] box.
//!
//! **Restart.** Each chain's state at the start of each temperature (and
//! its outcome when it ends) goes to a checkpoint callback; a calibration
//! given those saves goes on from them and ends bit for bit as the
//! uninterrupted one ([`crate::checkpoint`] keeps them in a file).
//!
//! **Fit** ([`fit_table`]): per variable, the RMS over the 200 samples of
//! the simulation's difference from the target mean, in SD_j and in the
//! variable's unit (and body weights for the GRF). **Prediction**
//! ([`prediction`]): the same for one trial over 0–100 ms, simulated from
//! that trial's own initial conditions with the calibrated stimulation
//! (McLean et al. 2008's test of the calibrated model).

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use stance_sim::anneal::{Outcome, Settings, State, minimise_with, resume};

use stance_sim::scenario::{Params, ScenarioError, prepare};

use crate::objective::{Objective, PARAMETERS, Problem, simulated_curves, stimulation};
use crate::targets::{SAMPLES, STEP_S, TrialCurves, VARIABLES};

/// Sweeps over all parameters between step adjustments.
pub const CYCLES: usize = 5;
/// Step adjustments per temperature.
pub const ADJUSTMENTS: usize = 4;
/// The starting temperature as a fraction of the start's J.
pub const T0_FRACTION: f64 = 0.05;

/// What a calibration found.
#[derive(Debug, Clone)]
pub struct Calibrated {
    pub parameters: Vec<f64>,
    pub objective: Objective,
    pub start_objective: f64,
    /// Evaluations over all chains.
    pub evaluations: usize,
    /// Each chain's best J, in chain order.
    pub chain_values: Vec<f64>,
    pub best_chain: usize,
}

/// The evaluation budget and annealing schedule of a calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Objective evaluations over all chains.
    pub evaluations: usize,
    pub chains: usize,
    /// Chain c anneals with seed `seed + c`.
    pub seed: u64,
    /// Goffe's NS: sweeps between step adjustments.
    pub cycles: usize,
    /// Goffe's NT: step adjustments per temperature.
    pub adjustments: usize,
}

impl Budget {
    /// `evaluations` over `chains` chains with this module's schedule.
    pub fn new(evaluations: usize, chains: usize, seed: u64) -> Budget {
        Budget { evaluations, chains, seed, cycles: CYCLES, adjustments: ADJUSTMENTS }
    }
}

/// A chain's saved progress: where it stood at the start of its latest
/// temperature, or its outcome once it ended.
#[derive(Debug, Clone, PartialEq)]
pub enum ChainSave {
    Running(State),
    Finished(Outcome),
}

#[derive(Debug, thiserror::Error)]
pub enum FitError {
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Anneal(#[from] stance_sim::anneal::AnnealError),
}

/// Anneal the stimulation from `start` within `budget`. `saved` holds each
/// chain's saved progress (empty, or one entry per chain): a chain goes on
/// from it (bit for bit as if it had not stopped) or, finished, is not run
/// again. `checkpoint(chain, save)` is called at the start of each
/// temperature and when a chain ends; `done` counts the evaluations (for
/// a progress display; saved chains count theirs at once).
pub fn calibrate(
    problem: &Problem,
    start: &[f64],
    budget: &Budget,
    saved: &[Option<ChainSave>],
    done: &AtomicUsize,
    checkpoint: &(dyn Fn(usize, &ChainSave) + Sync),
) -> Result<Calibrated, FitError> {
    let Budget { evaluations, chains, seed, cycles, adjustments } = *budget;
    if start.len() != PARAMETERS {
        return Err(FitError::Input(format!("{} start parameters, expected {PARAMETERS}", start.len())));
    }
    if chains == 0 || evaluations < chains {
        return Err(FitError::Input(format!("{evaluations} evaluations over {chains} chains: give at least one evaluation per chain")));
    }
    if cycles == 0 || adjustments == 0 {
        return Err(FitError::Input(format!("{cycles} cycles and {adjustments} adjustments per temperature: give at least one of each")));
    }
    if !saved.is_empty() && saved.len() != chains {
        return Err(FitError::Input(format!("{} saved chains for a calibration of {chains}", saved.len())));
    }
    let mut data = problem.workspace();
    let start_objective = problem.evaluate(start, &mut data).total;
    if !start_objective.is_finite() {
        return Err(FitError::Input(
            "the starting stimulation's simulation diverges: start from one that simulates the 200 ms (e.g. every group at 0.2)".into(),
        ));
    }
    let per_chain = evaluations / chains;
    let outcomes: Vec<Result<Outcome, FitError>> = (0..chains)
        .into_par_iter()
        .map(|c| {
            let mut data = problem.workspace();
            let mut settings = Settings::goffe(PARAMETERS, per_chain, seed.wrapping_add(c as u64));
            settings.cycles = cycles;
            settings.adjustments = adjustments;
            settings.temperature = T0_FRACTION * start_objective.max(1e-9);
            settings.initial_step = 0.25;
            let f = |p: &[f64]| {
                done.fetch_add(1, Ordering::Relaxed);
                problem.evaluate(p, &mut data).total
            };
            let save = |s: &State| checkpoint(c, &ChainSave::Running(s.clone()));
            let (lower, upper) = (&[0.0; PARAMETERS], &[1.0; PARAMETERS]);
            let outcome = match saved.get(c).cloned().flatten() {
                Some(ChainSave::Finished(o)) => {
                    done.fetch_add(o.evaluations, Ordering::Relaxed);
                    return Ok(o);
                }
                Some(ChainSave::Running(s)) => {
                    done.fetch_add(s.evaluations, Ordering::Relaxed);
                    resume(f, s, lower, upper, &settings, save)?
                }
                None => minimise_with(f, start, lower, upper, &settings, save)?,
            };
            checkpoint(c, &ChainSave::Finished(outcome.clone()));
            Ok(outcome)
        })
        .collect();
    let outcomes: Vec<Outcome> = outcomes.into_iter().collect::<Result<_, _>>()?;
    let chain_values: Vec<f64> = outcomes.iter().map(|o| o.value).collect();
    let best_chain = (0..chains).min_by(|&a, &b| chain_values[a].total_cmp(&chain_values[b]).then(a.cmp(&b))).unwrap_or(0);
    let best = &outcomes[best_chain];
    let objective = problem.evaluate(&best.best, &mut data);
    Ok(Calibrated {
        parameters: best.best.clone(),
        objective,
        start_objective,
        evaluations: outcomes.iter().map(|o| o.evaluations).sum(),
        chain_values,
        best_chain,
    })
}

/// Samples of a prediction: 0–100 ms after heel strike at 1 ms.
pub const PREDICTION_SAMPLES: usize = 101;

/// One variable's fit or prediction: RMS over its window in SD_j, in its
/// unit, and (GRF) in body weights.
#[derive(Debug, Clone, PartialEq)]
pub struct VariableFit {
    /// `mean` for the fit to the targets, else the predicted trial.
    pub trial: String,
    /// `fit` or `prediction`.
    pub kind: &'static str,
    pub variable: &'static str,
    pub unit: &'static str,
    /// The compared window after heel strike (s): its last sample's time.
    pub window_s: f64,
    pub rms_sd: f64,
    pub rms: f64,
    pub rms_body_weights: Option<f64>,
}

/// RMS per variable of `simulated − measured` over the first `samples`
/// rows (`f64::INFINITY` where the simulation has fewer).
fn rms_table(
    problem: &Problem,
    simulated: &[[f64; 12]],
    measured: &[[f64; 12]],
    samples: usize,
    mass_kg: f64,
    trial: &str,
    kind: &'static str,
) -> Vec<VariableFit> {
    let sd = &problem.targets.sd_mean;
    VARIABLES
        .iter()
        .enumerate()
        .map(|(j, (variable, unit))| {
            let rms = if simulated.len() < samples || measured.len() < samples {
                f64::INFINITY
            } else {
                ((0..samples).map(|i| (measured[i][j] - simulated[i][j]).powi(2)).sum::<f64>() / samples as f64).sqrt()
            };
            VariableFit {
                trial: trial.to_string(),
                kind,
                variable,
                unit,
                window_s: (samples - 1) as f64 * STEP_S,
                rms_sd: rms / sd[j],
                rms,
                rms_body_weights: (j >= 9).then(|| rms / (mass_kg * 9.81)),
            }
        })
        .collect()
}

/// The fit of simulated curves to the targets' mean, per variable, over
/// the 200 samples.
pub fn fit_table(problem: &Problem, simulated: &[[f64; 12]], mass_kg: f64) -> Vec<VariableFit> {
    rms_table(problem, simulated, &problem.targets.mean, SAMPLES, mass_kg, "mean", "fit")
}

/// A model's simulation from a trial's own initial conditions: `params`
/// (subject, scenario, model options) at the trial's initial conditions,
/// driven by the stimulation `parameters`, over `samples` samples at 1 ms
/// from its own Force On, low-passed as the trial's curves were. The outer
/// error is a parameter file that does not prepare; the inner one a
/// simulation that diverged (why, and when).
pub fn predicted_curves(
    params: &Params,
    parameters: &[f64],
    trial: &TrialCurves,
    samples: usize,
) -> Result<Result<Vec<[f64; 12]>, String>, ScenarioError> {
    let initial = &trial.initial;
    let mut p = params.clone();
    p.posture = initial.posture.clone();
    p.velocity = initial.velocity.clone();
    p.pelvis = initial.pelvis.clone();
    p.duration_s = Some(crate::objective::duration_for(samples));
    let prepared = prepare(&p)?;
    let mut data = prepared.sim.data.clone();
    Ok(simulated_curves(&prepared, &stimulation(parameters), &mut data, trial.lowpass_hz).map_err(|e| e.to_string()))
}

/// One trial's prediction: the calibrated model (`params`, the parameters
/// the calibration started from, with the calibrated stimulation
/// `parameters`) simulated from the trial's own initial conditions over
/// 0–100 ms and compared with that trial, per variable, in the targets'
/// SD_j. A prediction that diverges has infinite errors (and `diverged`
/// says when).
pub fn prediction(
    problem: &Problem,
    params: &Params,
    parameters: &[f64],
    trial: &TrialCurves,
    mass_kg: f64,
) -> Result<(Vec<VariableFit>, Option<String>), ScenarioError> {
    let (simulated, diverged) = match predicted_curves(params, parameters, trial, PREDICTION_SAMPLES)? {
        Ok(c) => (c, None),
        Err(e) => (Vec::new(), Some(e)),
    };
    Ok((rms_table(problem, &simulated, &trial.values, PREDICTION_SAMPLES, mass_kg, &trial.trial, "prediction"), diverged))
}

/// The parameters as TOML that `stance-sim run` (and a calibration) reads
/// back: the scenario, subject (with its model options), initial conditions
/// and duration of `p`, its physics, joint-range limits on, and
/// `stimulation` (the 60 parameters) per group — in shortest round-trip
/// decimals, so the file simulates exactly what was calibrated.
pub fn calibrated_toml(p: &Params, stimulation: &[f64], header: &str) -> Result<String, ScenarioError> {
    use std::fmt::Write;
    let subject = p.subject.as_ref().ok_or_else(|| ScenarioError::Params("the parameters have no subject".into()))?;
    let ic = stance_sim::initial::InitialConditions {
        time_s: 0.0,
        posture: p.posture.clone(),
        velocity: p.velocity.clone(),
        pelvis: p.pelvis.clone(),
    };
    let scenario = match p.scenario {
        stance_sim::scenario::Kind::Sidestep => "sidestep",
        stance_sim::scenario::Kind::DropLanding => "drop-landing",
    };
    let mut text = String::new();
    for line in header.lines() {
        let _ = writeln!(text, "# {line}");
    }
    text.push_str(&stance_sim::initial::to_toml(&ic, scenario, subject, "the targets"));
    if let Some(h) = p.drop_height_m {
        let _ = writeln!(text, "drop_height_m = {h}");
    }
    if let Some(v) = p.speed_m_s {
        let _ = writeln!(text, "speed_m_s = {v}");
    }
    if let Some(s) = p.step_s {
        let _ = writeln!(text, "step_s = {s}");
    }
    // Long enough for the curves from the simulation's own Force On.
    let _ = writeln!(text, "duration_s = {:.3}", crate::objective::duration_for(SAMPLES));
    let _ = writeln!(text, "joint_limits = true");
    if let Some(v) = &p.variability {
        text.push_str(&stance_sim::perturb::to_toml(v));
    }
    if let Some(ph) = &p.physics {
        text.push_str(&ph.to_toml());
    }
    let groups: Vec<String> = stance_body::muscles::GROUPS
        .iter()
        .zip(stimulation.chunks(5))
        .map(|(g, v)| format!("{g} = [{}]", v.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(", ")))
        .collect();
    let _ = writeln!(text, "stimulation = {{ {} }}", groups.join(", "));
    Ok(text)
}
