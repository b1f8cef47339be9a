//! From the modelled candidates to the diagnosis's verdict: each
//! candidate's held-out residuals in the locating's SD units, its score
//! against the base given the same stimulation refit
//! ([`crate::extend::BASE`]; [`crate::accept::score`]), the verdict
//! ([`crate::accept::decide`]) and which located window the accepted
//! candidate explains.

use crate::accept::{self, Score, Verdict};
use crate::extend::Modelled;
use crate::locate::Located;

/// The verdict over the candidates.
#[derive(Debug, Clone, PartialEq)]
pub struct Explained {
    /// The base refitted as the candidates were (what they are scored
    /// against).
    pub base: Modelled,
    pub modelled: Vec<Modelled>,
    pub scores: Vec<Score>,
    /// Whether a held-out prediction of the candidate diverged (its score
    /// is then the base's, and it is not accepted).
    pub diverged: Vec<bool>,
    pub verdict: Verdict,
    /// Per located window: the candidate explaining it.
    pub explained_by: Vec<Option<usize>>,
    /// A window was located that no accepted candidate explains.
    pub unexplained: bool,
}

/// The located base's held-out residuals r[c][k][i] in SD units.
pub fn base_residuals_sd(l: &Located) -> Vec<Vec<Vec<f64>>> {
    l.residuals
        .iter()
        .enumerate()
        .map(|(c, trials)| trials.iter().map(|r| r.iter().enumerate().map(|(i, x)| x / sd_at(l, c, i)).collect()).collect())
        .collect()
}

fn sd_at(l: &Located, c: usize, i: usize) -> f64 {
    l.curves[c].recorded_sd[i].max(l.channels[c].floor)
}

/// A modelled candidate's held-out residuals r[c][k][i] in the locating's
/// SD units; `None` when a prediction diverged.
pub fn residuals_sd(m: &Modelled, l: &Located, recorded: &[&[[f64; 12]]]) -> Option<Vec<Vec<Vec<f64>>>> {
    let sim: Vec<&[[f64; 12]]> = m.heldout.iter().map(|h| h.simulated.as_ref().ok().map(Vec::as_slice)).collect::<Option<_>>()?;
    if sim.len() != recorded.len() {
        return None;
    }
    let samples = l.residuals.first().and_then(|c| c.first()).map_or(0, Vec::len);
    Some(
        (0..l.channels.len())
            .map(|c| {
                (0..recorded.len()).map(|k| (0..samples).map(|i| (sim[k][i][c] - recorded[k][i][c]) / sd_at(l, c, i)).collect()).collect()
            })
            .collect(),
    )
}

/// Score and judge the candidates against the refitted `base`;
/// `recorded[k]` the tested trials' curves in the order the locating had
/// them. Should the refitted base's own prediction diverge, the located
/// base's residuals stand in for it.
pub fn explain(base: Modelled, modelled: Vec<Modelled>, l: &Located, recorded: &[&[[f64; 12]]], settings: &accept::Settings) -> Explained {
    let reference = residuals_sd(&base, l, recorded).unwrap_or_else(|| base_residuals_sd(l));
    let windows: Vec<(usize, usize, usize)> = l.windows.iter().map(|w| (w.channel, w.start, w.end)).collect();
    let mut scores = Vec::with_capacity(modelled.len());
    let mut diverged = Vec::with_capacity(modelled.len());
    for m in &modelled {
        match residuals_sd(m, l, recorded) {
            Some(model) => {
                diverged.push(false);
                scores.push(accept::score(&reference, &model, &windows, settings));
            }
            None => {
                diverged.push(true);
                scores.push(accept::score(&reference, &reference, &windows, settings));
            }
        }
    }
    let names: Vec<&str> = l.channels.iter().map(|c| c.name).collect();
    let candidates: Vec<&str> = modelled.iter().map(|m| m.candidate.name).collect();
    let verdict = accept::decide(&scores, &diverged, !windows.is_empty(), &candidates, &names, settings);
    let explained_by: Vec<Option<usize>> =
        (0..windows.len()).map(|w| verdict.accepted.filter(|&a| scores[a].window_removed[w] >= accept::EXPLAINED)).collect();
    let unexplained = explained_by.iter().any(Option::is_none);
    Explained { base, modelled, scores, diverged, verdict, explained_by, unexplained }
}

/// The outcomes a biomechanist reads off a model, simulated from the
/// every-trial mean initial conditions with the every-trial stimulation:
/// McLean et al. 2008's peak external valgus moment and anterior drawer
/// over 0–100 ms of stance, the peak vertical ground-reaction force over
/// 0–100 ms and the peak knee flexion over 0–199 ms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcomes {
    pub valgus_nm: f64,
    pub anterior_drawer_n: f64,
    pub vertical_grf_n: f64,
    pub knee_flexion_deg: f64,
}

/// [`Outcomes`] of `params` (at its initial conditions) with the 60
/// stimulation parameters.
pub fn outcomes(params: &stance_sim::scenario::Params, stimulation: &[f64]) -> Result<Outcomes, String> {
    let mut p = params.clone();
    p.stimulation = stance_body::muscles::GROUPS
        .iter()
        .zip(stimulation.chunks(5))
        .map(|(g, v)| (g.to_string(), [v[0], v[1], v[2], v[3], v[4]]))
        .collect();
    p.duration_s = Some((stance_calibrate::targets::SAMPLES - 1) as f64 * stance_calibrate::targets::STEP_S);
    let run = stance_sim::scenario::run(&p).map_err(|e| e.to_string())?;
    let peaks = stance_sim::peaks::knee_peaks(&run.samples, 0.1).ok_or("no samples in 0–100 ms")?;
    let early = run.samples.iter().filter(|s| s.time_s < 0.1 - 1e-9);
    Ok(Outcomes {
        valgus_nm: peaks.valgus_nm,
        anterior_drawer_n: peaks.anterior_drawer_n,
        vertical_grf_n: early.map(|s| s.grf.z).fold(f64::NEG_INFINITY, f64::max),
        knee_flexion_deg: run.samples.iter().map(|s| s.angles_deg[6]).fold(f64::NEG_INFINITY, f64::max),
    })
}
