//! Held-out predictions of the base model by K-fold cross-validation over a
//! subject's trials.
//!
//! **Folds.** The trials in name order, trial i in fold i mod K, so that
//! the split depends only on the trials' names (K ≤ n; each training set
//! keeps at least [`stance_calibrate::targets::MIN_TRIALS`] trials for its
//! between-trial SD).
//!
//! **Per fold** the base is calibrated to the training trials only: their
//! ensemble (McLean et al. 2008 eq. 1's targets), their mean initial
//! conditions, the annealing of the 60 stimulation parameters from the
//! base's own stimulation within the budget ([`stance_calibrate::fit`];
//! each fold's chains seeded `seed + 1000·fold`, so the result does not
//! depend on the number of threads). With a budget of no evaluations the
//! base's stimulation is used as it is (a model calibrated elsewhere, or a
//! known generator). Each held-out trial is then predicted from its own
//! initial conditions (at its heel strike) over the targets' 200 ms with
//! the fold's stimulation: no fitted quantity has seen it.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use stance_calibrate::fit::{Budget, calibrate, predicted_curves};
use stance_calibrate::objective::{Problem, parameters};
use stance_calibrate::targets::{MIN_TRIALS, SAMPLES, Targets, TrialCurves, ensemble};
use stance_sim::scenario::Params;

use crate::DiagnoseError;

/// One held-out trial's prediction.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldOut {
    pub trial: String,
    pub fold: usize,
    /// The 12 variables at 1 ms from heel strike; `Err`: the simulation
    /// diverged (why).
    pub simulated: Result<Vec<[f64; 12]>, String>,
}

/// One fold's calibration of the base.
#[derive(Debug, Clone, PartialEq)]
pub struct FoldFit {
    pub fold: usize,
    pub training: Vec<String>,
    pub heldout: Vec<String>,
    /// Eq. 1 on the training targets at the start and after the annealing.
    pub start_objective: f64,
    pub objective: f64,
    pub evaluations: usize,
    /// The fold's stimulation (60 parameters, group-major).
    pub stimulation: Vec<f64>,
    /// The training trials' targets and the base at their initial
    /// conditions (what a candidate is fitted to).
    pub targets: Targets,
    pub params: Params,
}

/// The cross-validation's folds and held-out predictions (in the trials'
/// name order).
#[derive(Debug, Clone, PartialEq)]
pub struct CrossValidation {
    pub folds: Vec<FoldFit>,
    pub heldout: Vec<HeldOut>,
    /// The base calibrated to every trial (fold number K, chains seeded
    /// `seed + 1000·K`; no held-out trials): the diagnosis's `model.toml`
    /// and its candidates' estimates. Only when asked for.
    pub full: Option<FoldFit>,
}

/// Fold of each of `n` trials (in name order): i mod `k`.
pub fn assign(n: usize, k: usize) -> Vec<usize> {
    (0..n).map(|i| i % k.max(1)).collect()
}

/// Check a K against n trials.
pub fn check(n: usize, k: usize) -> Result<(), DiagnoseError> {
    if k < 2 || k > n {
        return Err(DiagnoseError::Input(format!("--folds {k} with {n} trials: expected 2 to {n} folds")));
    }
    // The largest fold is ceil(n / k) trials.
    let training = n - n.div_ceil(k);
    if training < MIN_TRIALS {
        return Err(DiagnoseError::Input(format!(
            "--folds {k} with {n} trials leaves {training} training trial(s) in a fold: each fold's calibration needs at least {MIN_TRIALS} (use fewer folds or more trials)"
        )));
    }
    Ok(())
}

/// The base's parameters at a set of initial conditions.
pub fn at_initial(base: &Params, initial: &stance_sim::initial::InitialConditions) -> Params {
    let mut p = base.clone();
    p.posture = initial.posture.clone();
    p.velocity = initial.velocity.clone();
    p.pelvis = initial.pelvis.clone();
    p
}

/// Calibrate the base to `training` (fold `f`: chains seeded `seed + 1000·f`).
fn calibrate_fold(
    f: usize,
    training: &[TrialCurves],
    held: &[&TrialCurves],
    base: &Params,
    budget: &Budget,
    done: &AtomicUsize,
) -> Result<FoldFit, DiagnoseError> {
    let targets = ensemble(training)?;
    let params = at_initial(base, &targets.initial);
    let problem = Problem::new(targets.clone(), &params).map_err(|e| DiagnoseError::Input(format!("fold {}: {e}", f + 1)))?;
    let start = parameters(&problem.prepared.sim.muscles.stimulation);
    let mut data = problem.workspace();
    let start_objective = problem.evaluate(&start, &mut data).total;
    let (stimulation, objective, evaluations) = if budget.evaluations == 0 {
        (start.clone(), start_objective, 0)
    } else {
        let b = Budget { seed: budget.seed.wrapping_add(1000 * f as u64), ..*budget };
        let c = calibrate(&problem, &start, &b, &[], done, &|_, _| {})?;
        (c.parameters, c.objective.total, c.evaluations)
    };
    Ok(FoldFit {
        fold: f,
        training: training.iter().map(|t| t.trial.clone()).collect(),
        heldout: held.iter().map(|t| t.trial.clone()).collect(),
        start_objective,
        objective,
        evaluations,
        stimulation,
        targets,
        params,
    })
}

/// Cross-validate `base` (muscle-driven parameters: subject, model options
/// and the starting stimulation; its initial conditions are replaced by
/// each fold's) over `curves` with `k` folds; `done` counts the
/// evaluations (for a progress display); `with_full` also calibrates the
/// base to every trial ([`CrossValidation::full`]).
pub fn cross_validate(
    curves: &[TrialCurves],
    base: &Params,
    k: usize,
    budget: &Budget,
    with_full: bool,
    done: &AtomicUsize,
) -> Result<CrossValidation, DiagnoseError> {
    let mut order: Vec<&TrialCurves> = curves.iter().collect();
    order.sort_by(|a, b| a.trial.cmp(&b.trial));
    check(order.len(), k)?;
    let fold_of = assign(order.len(), k);
    let mut folds = Vec::with_capacity(k);
    let mut heldout = Vec::with_capacity(order.len());
    for f in 0..k {
        let training: Vec<TrialCurves> = order.iter().zip(&fold_of).filter(|(_, g)| **g != f).map(|(c, _)| (*c).clone()).collect();
        let held: Vec<&TrialCurves> = order.iter().zip(&fold_of).filter(|(_, g)| **g == f).map(|(c, _)| *c).collect();
        let fit = calibrate_fold(f, &training, &held, base, budget, done)?;
        let predictions: Vec<Result<HeldOut, DiagnoseError>> = held
            .par_iter()
            .map(|t| {
                let simulated = predicted_curves(&fit.params, &fit.stimulation, t, SAMPLES)
                    .map_err(|e| DiagnoseError::Input(format!("{} {}: {e}", t.subject, t.trial)))?;
                done.fetch_add(1, Ordering::Relaxed);
                Ok(HeldOut { trial: t.trial.clone(), fold: f, simulated })
            })
            .collect();
        for p in predictions {
            heldout.push(p?);
        }
        folds.push(fit);
    }
    let full = if with_full {
        let all: Vec<TrialCurves> = order.iter().map(|c| (*c).clone()).collect();
        Some(calibrate_fold(k, &all, &[], base, budget, done)?)
    } else {
        None
    };
    heldout.sort_by(|a, b| a.trial.cmp(&b.trial));
    Ok(CrossValidation { folds, heldout, full })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folds_take_every_kth_trial_and_keep_enough_training_trials() {
        assert_eq!(assign(7, 3), vec![0, 1, 2, 0, 1, 2, 0]);
        assert!(check(12, 4).is_ok() && check(4, 4).is_ok());
        let e = check(5, 2).unwrap_err().to_string();
        assert!(e.contains("leaves 2 training trial(s)"), "{e}");
        assert!(check(6, 1).unwrap_err().to_string().contains("expected 2 to 6 folds"));
        assert!(check(6, 7).is_err());
    }
}
