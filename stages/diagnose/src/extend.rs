//! Modelling a candidate: its parameters fitted in every fold on the
//! training trials only, each held-out trial predicted by its fold's
//! extended model, and the estimate on every trial with its confidence
//! interval.
//!
//! **Objective.** eq. 1 on the fold's training targets with the located
//! windows' terms weighted so that they count as much as all the others
//! together ([`window_weights`]), plus a guard: each variable's unweighted
//! term beyond 1.05² times the calibrated base's is penalised
//! ([`GUARD_RATIO`], [`GUARD_WEIGHT`]; the acceptance's "no channel more
//! than 5 % worse" asked of the training fit). The fit is asked to explain
//! the mismatch without giving up the rest. (The windows were located from
//! held-out residuals; the training trials' own curves are what is fitted.)
//!
//! **Fit**, in each fold on the training trials' targets, jointly
//! with the stimulation the candidate interacts with, by alternating:
//! 1. the candidate's parameters with the fold's calibrated stimulation
//!    held: eq. 1 at the null ([`crate::candidates::Candidate::null`], the
//!    base) and at [`SCAN`] points of a Halton sequence over the bounds,
//!    then a bounded Nelder–Mead search ([`crate::simplex`]) from the best
//!    of them;
//! 2. the 60 stimulation parameters with the candidate's held: an annealing
//!    restart of `refit` evaluations from the fold's stimulation
//!    ([`stance_calibrate::fit::calibrate`], seeded `seed + 1000·fold + 1`)
//!    against eq. 1 as it is (unweighted: weighing the windows here too let
//!    the stimulation trade the other channels for them — on the
//!    wobbling-mass proof a pelvis angle 16 % worse held out), kept when it
//!    lowers the fit's objective; then the refitted base's stimulation at
//!    the candidate's null (the refitted base itself, below) where that is
//!    lower still;
//! 3. the candidate's parameters again (half the search budget) from where
//!    step 2 ended.
//!
//! **The base gets the same.** So that an extended model is not better
//! merely for its extra annealing, the base is given the same restart (the
//! same budget and seed, at its null): the candidates are scored against
//! that refitted base ([`BASE`], a candidate with no parameters), which is
//! fitted first and offered to every candidate at its null (step 2). Every
//! step keeps its start when nothing beats it, so on its training trials an
//! extended model is never worse than the refitted base: only the held-out
//! trials can tell. (Before the base was offered, a candidate whose own
//! refit found a worse stimulation could end above the refitted base on
//! its training trials, and be scored against a base it never was: on a
//! benchmark case with the foot's friction hidden, `foot_friction` came out
//! 6 % worse held out.)
//!
//! **Estimate.** The same fit on every trial (the base calibrated to them
//! all, [`crate::folds::CrossValidation::full`]), with the folds' mean
//! estimate as one more scan point, is the estimate; its 95 %
//! interval is the delete-a-group jackknife over the K folds (each fold's
//! fit leaves one group of trials out): θ ± t₀.₉₇₅,K−1 · √((K−1)/K ·
//! Σ(θ_f − θ̄)²), clipped to the bounds.
//!
//! Every fit is deterministic (a fixed start; the refit's annealing chains
//! seeded as above), so the results do not depend on the number of
//! threads.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use stance_calibrate::fit::{Budget, calibrate, predicted_curves};
use stance_calibrate::objective::Problem;
use stance_calibrate::targets::{SAMPLES, TrialCurves};

use crate::DiagnoseError;
use crate::candidates::{Candidate, Side};
use crate::folds::{CrossValidation, FoldFit, HeldOut};

/// The initial simplex step in the parameters' unit range.
pub const STEP: f64 = 0.15;
/// The guard's allowance: a variable's unweighted eq. 1 term may grow to
/// 1.05² of the calibrated base's (its RMS by 5 %, the acceptance's limit on
/// the held-out trials) before it is penalised …
pub const GUARD_RATIO: f64 = 1.05 * 1.05;
/// … by this many times the excess.
pub const GUARD_WEIGHT: f64 = 10.0;
/// Halton points tried besides the null before the simplex search.
pub const SCAN: usize = 8;
/// The base as a candidate with no parameters (refitted like the others).
pub const BASE: &str = "base";

/// The base as a candidate: nothing to fit, the stimulation refitted.
pub fn base_candidate() -> Candidate {
    Candidate {
        name: BASE,
        side: Side::Physics,
        about: "the base model itself, given the candidates' stimulation refit",
        parameters: vec![],
    }
}

/// The fits' budgets and what they weigh.
#[derive(Debug, Clone, PartialEq)]
pub struct Budgets {
    /// eq. 1's weights (sample i, variable j) in the parameters' searches
    /// (the stimulation refit is unweighted): the located windows' samples
    /// weigh as much as all the others together ([`window_weights`]);
    /// `None`: eq. 1 as it is.
    pub weights: Option<std::sync::Arc<Vec<[f64; 12]>>>,
    /// eq. 1 evaluations of the candidate's parameters (the scan and the
    /// first search; the second search has half).
    pub search: usize,
    /// Annealing evaluations of the stimulation refit (0: none).
    pub refit: usize,
    pub chains: usize,
    pub seed: u64,
}

/// Weights that make the located windows' samples (channel, first, last)
/// weigh as much in eq. 1 as all its other terms together: 1 everywhere,
/// plus (terms / window terms) inside the windows. `None` without windows.
pub fn window_weights(windows: &[(usize, usize, usize)]) -> Option<Vec<[f64; 12]>> {
    let mut inside = vec![[false; 12]; SAMPLES];
    for &(c, s, e) in windows {
        for row in inside.iter_mut().take(e.min(SAMPLES - 1) + 1).skip(s) {
            row[c] = true;
        }
    }
    let n = inside.iter().flatten().filter(|x| **x).count();
    if n == 0 {
        return None;
    }
    let extra = (12 * SAMPLES) as f64 / n as f64;
    Some(inside.iter().map(|r| std::array::from_fn(|j| if r[j] { 1.0 + extra } else { 1.0 })).collect())
}

/// The i-th point (from 1) of the Halton sequence in `dims` dimensions.
fn halton(i: usize, dims: usize) -> Vec<f64> {
    const PRIMES: [usize; 6] = [2, 3, 5, 7, 11, 13];
    (0..dims)
        .map(|d| {
            let (b, mut f, mut r, mut k) = (PRIMES[d % PRIMES.len()], 1.0, 0.0, i);
            while k > 0 {
                f /= b as f64;
                r += f * (k % b) as f64;
                k /= b;
            }
            r
        })
        .collect()
}

/// One fit of a candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The fold (K: every trial).
    pub fold: usize,
    pub values: Vec<f64>,
    /// The stimulation it was fitted with (60 parameters).
    pub stimulation: Vec<f64>,
    /// The fits' objective (eq. 1, weighted as [`Budgets::weights`]) on
    /// the training targets at the null with the fold's stimulation (the
    /// base as calibrated) and at the fit.
    pub start_objective: f64,
    pub objective: f64,
    pub evaluations: usize,
}

/// A candidate modelled.
#[derive(Debug, Clone, PartialEq)]
pub struct Modelled {
    pub candidate: Candidate,
    pub folds: Vec<Fit>,
    /// Held-out predictions of the tested trials (name order).
    pub heldout: Vec<HeldOut>,
    /// The fit on every trial and its interval per parameter.
    pub full: Option<Fit>,
    pub interval: Vec<(f64, f64)>,
}

/// The problem of a fold's training targets with the candidate at
/// `values` (`None`: the extended parameters are invalid).
pub fn problem_at(c: &Candidate, fit: &FoldFit, values: &[f64]) -> Option<Problem> {
    let mut problem = Problem::new(fit.targets.clone(), &c.apply(&fit.params, values)).ok()?;
    if c.side == Side::Measurement {
        let (c, v) = (c.clone(), values.to_vec());
        problem.adjust = Some(std::sync::Arc::new(move |curves: &mut [[f64; 12]]| c.adjust(&v, curves)));
    }
    Some(problem)
}

/// The fit's objective of the candidate at `values` with `stimulation` on a
/// fold's training targets: eq. 1 weighted by `weights`, plus the guard
/// ([`GUARD_WEIGHT`] × each variable's unweighted eq. 1 term beyond
/// [`GUARD_RATIO`] times the calibrated base's, `guard`), so that the fit
/// does not buy the windows with another channel.
pub fn training_objective(
    c: &Candidate,
    fit: &FoldFit,
    values: &[f64],
    stimulation: &[f64],
    weights: &Option<std::sync::Arc<Vec<[f64; 12]>>>,
    guard: Option<&[f64; 12]>,
) -> f64 {
    per_variable(c, fit, values, stimulation, weights).map_or(f64::INFINITY, |(total, plain)| {
        total + guard.map_or(0.0, |g| GUARD_WEIGHT * plain.iter().zip(g).map(|(j, b)| (j - GUARD_RATIO * b).max(0.0)).sum::<f64>())
    })
}

/// The weighted eq. 1 and the unweighted terms per variable (`None`: the
/// extension is invalid or the simulation diverged).
fn per_variable(
    c: &Candidate,
    fit: &FoldFit,
    values: &[f64],
    stimulation: &[f64],
    weights: &Option<std::sync::Arc<Vec<[f64; 12]>>>,
) -> Option<(f64, [f64; 12])> {
    let problem = problem_at(c, fit, values)?;
    let mut curves = problem.curves(&stance_calibrate::objective::stimulation(stimulation), &mut problem.workspace()).ok()?;
    if let Some(a) = &problem.adjust {
        a(&mut curves);
    }
    let plain = stance_calibrate::objective::objective(&problem.targets, &curves);
    let total = match weights {
        Some(w) => stance_calibrate::objective::weighted_objective(&problem.targets, &curves, w).total,
        None => plain.total,
    };
    total.is_finite().then_some((total, plain.per_variable))
}

/// The candidate's parameters with the stimulation held: the scan (when
/// `scan`) and a simplex search from `from` (values), whose objective the
/// caller has (`start_value`, counted in `budget`). Returns the best values,
/// their objective and the evaluations made.
#[allow(clippy::too_many_arguments)]
fn search(
    c: &Candidate,
    fit: &FoldFit,
    (from, start_value): (&[f64], f64),
    stimulation: &[f64],
    budget: usize,
    scan: bool,
    also: Option<&[f64]>,
    weights: &Option<std::sync::Arc<Vec<[f64; 12]>>>,
    guard: Option<&[f64; 12]>,
    done: &AtomicUsize,
) -> (Vec<f64>, f64, usize) {
    let start: Vec<f64> = c.parameters.iter().zip(from).map(|(q, v)| q.to_unit(*v)).collect();
    let values_of = |u: &[f64]| -> Vec<f64> {
        // At the start point exactly the start's values (not their unit-range round trip).
        if u == start.as_slice() { from.to_vec() } else { c.parameters.iter().zip(u).map(|(q, x)| q.from_unit(*x)).collect() }
    };
    // The start counts against the budget; the caller evaluated it.
    let used = std::cell::Cell::new(1usize);
    let mut f = |u: &[f64]| {
        done.fetch_add(1, Ordering::Relaxed);
        used.set(used.get() + 1);
        training_objective(c, fit, &values_of(u), stimulation, weights, guard)
    };
    let (mut best, mut best_value) = (start.clone(), start_value);
    if scan {
        let mut points: Vec<Vec<f64>> = (1..=SCAN).map(|i| halton(i, start.len())).collect();
        if let Some(a) = also {
            points.insert(0, c.parameters.iter().zip(a).map(|(q, v)| q.to_unit(*v)).collect());
        }
        for u in points.into_iter().take(budget.saturating_sub(1)) {
            let v = f(&u);
            if v < best_value {
                (best, best_value) = (u, v);
            }
        }
    }
    let left = budget.saturating_sub(used.get());
    let found = crate::simplex::minimise(&mut f, &best, STEP, left);
    let (u, value) = if found.value < best_value { (found.x, found.value) } else { (best, best_value) };
    (values_of(&u), value, used.get() - 1)
}

/// Fit `c` to one fold jointly with the stimulation (the module's three
/// steps; for [`BASE`], the refit alone).
/// `also`: another start point (values) for the search (the folds' mean
/// estimate, for the fit on every trial). `base`: the refitted base's
/// stimulation, whose objective at the candidate's null (the refitted base
/// exactly) the fit is never left worse than: so a candidate is scored
/// against a base it could have been.
pub fn fit_fold(
    c: &Candidate,
    fit: &FoldFit,
    budgets: &Budgets,
    also: Option<&[f64]>,
    base: Option<&[f64]>,
    done: &AtomicUsize,
) -> Result<Fit, DiagnoseError> {
    let null = c.null(&fit.params);
    // The calibrated base: the start, and its own terms the guard's
    // reference (so the guard adds nothing there).
    let at_null = per_variable(c, fit, &null, &fit.stimulation, &budgets.weights);
    let guard = at_null.map(|(_, p)| p);
    let start_objective = at_null.map_or(f64::INFINITY, |(total, _)| total);
    let objective_at =
        |values: &[f64], stimulation: &[f64]| training_objective(c, fit, values, stimulation, &budgets.weights, guard.as_ref());
    let mut evaluations = 1;
    let (mut values, mut objective) = (null.clone(), start_objective);
    if !c.parameters.is_empty() {
        let (v, j, n) =
            search(c, fit, (&null, start_objective), &fit.stimulation, budgets.search, true, also, &budgets.weights, guard.as_ref(), done);
        evaluations += n;
        if j < objective {
            (values, objective) = (v, j);
        }
    }
    let mut stimulation = fit.stimulation.clone();
    if budgets.refit > 0
        && let Some(problem) = problem_at(c, fit, &values)
    {
        let b = Budget::new(budgets.refit, budgets.chains.max(1), budgets.seed.wrapping_add(1000 * fit.fold as u64 + 1));
        let r = calibrate(&problem, &stimulation, &b, &[], done, &|_, _| {})?;
        evaluations += r.evaluations + 1;
        // Kept when it lowers the fit's objective (not only eq. 1).
        let j = objective_at(&values, &r.parameters);
        if j < objective {
            stimulation = r.parameters;
            objective = j;
        }
        // The refitted base, as this candidate at its null.
        if let Some(b) = base {
            evaluations += 1;
            let j = objective_at(&null, b);
            if j < objective {
                (values, stimulation, objective) = (null.clone(), b.to_vec(), j);
            }
        }
        if !c.parameters.is_empty() {
            let (v, j, n) =
                search(c, fit, (&values, objective), &stimulation, budgets.search / 2, false, None, &budgets.weights, guard.as_ref(), done);
            evaluations += n;
            if j < objective {
                (values, objective) = (v, j);
            }
        }
    }
    Ok(Fit { fold: fit.fold, values, stimulation, start_objective, objective, evaluations })
}

/// Model every candidate: fitted per fold (and on every trial when the
/// cross-validation has that fit), the tested trials predicted held out.
pub fn model_candidates(
    candidates: &[Candidate],
    cv: &CrossValidation,
    tested: &[&TrialCurves],
    budgets: &Budgets,
    done: &AtomicUsize,
) -> Result<Vec<Modelled>, DiagnoseError> {
    let k = cv.folds.len();
    // The refitted base first (where the list starts with it), so that
    // every candidate's fit also considers it at the candidate's null.
    let with_base = candidates.first().is_some_and(|c| c.name == BASE);
    let base_folds: Vec<Fit> = if with_base {
        (0..k).into_par_iter().map(|f| fit_fold(&candidates[0], &cv.folds[f], budgets, None, None, done)).collect::<Result<Vec<_>, _>>()?
    } else {
        Vec::new()
    };
    let base_of = |f: usize| base_folds.get(f).map(|b| b.stimulation.as_slice());
    // Every other (candidate, fold) pair in parallel; collected in order.
    let first = usize::from(with_base);
    let jobs: Vec<(usize, usize)> = (first..candidates.len()).flat_map(|c| (0..k).map(move |f| (c, f))).collect();
    let others: Vec<Fit> =
        jobs.par_iter().map(|&(c, f)| fit_fold(&candidates[c], &cv.folds[f], budgets, None, base_of(f), done)).collect::<Result<_, _>>()?;
    let mut fold_fits = base_folds;
    fold_fits.extend(others);
    // Then every candidate on every trial, also from its folds' mean (the
    // base first, as above).
    let full_fit = |c: usize, base: Option<&[f64]>| -> Result<Option<Fit>, DiagnoseError> {
        let Some(full) = &cv.full else { return Ok(None) };
        let mine = &fold_fits[c * k..(c + 1) * k];
        let mean: Vec<f64> =
            (0..candidates[c].parameters.len()).map(|j| mine.iter().map(|f| f.values[j]).sum::<f64>() / k as f64).collect();
        fit_fold(&candidates[c], full, budgets, Some(&mean), base, done).map(Some)
    };
    let mut full_fits: Vec<Option<Fit>> = if with_base { vec![full_fit(0, None)?] } else { Vec::new() };
    let base_stimulation = full_fits.first().and_then(Option::as_ref).map(|b| b.stimulation.clone());
    let others: Vec<Option<Fit>> =
        (first..candidates.len()).into_par_iter().map(|c| full_fit(c, base_stimulation.as_deref())).collect::<Result<_, _>>()?;
    full_fits.extend(others);
    let mut out = Vec::with_capacity(candidates.len());
    for (ci, c) in candidates.iter().enumerate() {
        let folds: Vec<Fit> = fold_fits[ci * k..(ci + 1) * k].to_vec();
        let full = full_fits[ci].clone();
        let heldout: Vec<Result<HeldOut, DiagnoseError>> = tested
            .par_iter()
            .map(|t| {
                let h = cv.heldout.iter().find(|h| h.trial == t.trial).expect("a tested trial is held out in a fold");
                let fold = &cv.folds[h.fold];
                let (values, stimulation) = (&folds[h.fold].values, &folds[h.fold].stimulation);
                let simulated = predicted_curves(&c.apply(&fold.params, values), stimulation, t, SAMPLES)
                    .map_err(|e| DiagnoseError::Input(format!("{} {} with {}: {e}", t.subject, t.trial, c.name)))?
                    .map(|mut s| {
                        c.adjust(values, &mut s);
                        s
                    });
                done.fetch_add(1, Ordering::Relaxed);
                Ok(HeldOut { trial: t.trial.clone(), fold: h.fold, simulated })
            })
            .collect();
        let heldout = heldout.into_iter().collect::<Result<Vec<_>, _>>()?;
        let interval = match &full {
            Some(full) => jackknife(&folds, full, c),
            None => vec![(f64::NAN, f64::NAN); c.parameters.len()],
        };
        out.push(Modelled { candidate: c.clone(), folds, heldout, full, interval });
    }
    Ok(out)
}

/// The delete-a-group jackknife's 95 % interval around the full fit.
fn jackknife(folds: &[Fit], full: &Fit, c: &Candidate) -> Vec<(f64, f64)> {
    let k = folds.len() as f64;
    let t = crate::cluster::t_critical(0.05, k - 1.0);
    c.parameters
        .iter()
        .enumerate()
        .map(|(j, q)| {
            let mean = folds.iter().map(|f| f.values[j]).sum::<f64>() / k;
            let var = (k - 1.0) / k * folds.iter().map(|f| (f.values[j] - mean).powi(2)).sum::<f64>();
            let half = t * var.sqrt();
            let v = full.values[j];
            ((v - half).max(q.lower), (v + half).min(q.upper))
        })
        .collect()
}
