//! `diagnosis.json`: what the diagnosis found, for people and programs.
//!
//! Top-level keys: `subject`, `scenario`, `base`, `trials`, `folds` (each
//! fold's training and held-out trials and its calibration), `heldout`
//! (each trial's fold and whether its prediction diverged), `test` (the
//! cluster test: statistic, threshold, α, permutations, exact or not, the
//! smallest attainable P), `located` (the windows: channel, t_start_s,
//! t_end_s, peak_sd, peak_physical, unit, p, explained_by, signature),
//! `candidates` (each fitted candidate: kind, whether accepted and why, its
//! parameters with value, unit, bounds, null and 95 % interval, the
//! held-out errors of base and model on the windows and overall, the
//! improvement, P and P after Holm, the worst channel; then the library's
//! candidates not built, `testable: false` with the reason), `left_out`
//! (the accepted candidates' names), `ambiguous` (name pairs),
//! `unexplained` (a located window no accepted candidate explains),
//! `effects` (the extended model's outcomes against the base's), `model`
//! (where `model.toml` was written), `base_refit` (the base given the
//! candidates' stimulation refit, which they are scored against),
//! `acceptance` (the verdict's settings) and `library`.

use serde_json::{Value, json};

use crate::folds::CrossValidation;
use crate::locate::Located;

/// What the JSON says of the candidate library in this build.
pub const LIBRARY: &str = "candidates fitted one at a time per fold jointly with the stimulation (parameters, stimulation refit, parameters again; the base given the same refit), accepted by a paired sign-flip test on the held-out trials with Holm's correction; combining several accepted candidates is not built yet";

/// The JSON of a diagnosis.
pub struct Context<'a> {
    pub subject: &'a str,
    pub scenario: &'a str,
    pub base: &'a str,
    pub cv: &'a CrossValidation,
    pub located: &'a Located,
    /// The trials tested (their predictions did not diverge), in order.
    pub tested: &'a [String],
    /// The candidates' verdict, when any were fitted.
    pub explained: Option<&'a crate::explain::Explained>,
    pub effects: Value,
    /// Where the extended model was written.
    pub model: Option<&'a str>,
    pub settings: &'a crate::accept::Settings,
}

fn finite(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

pub fn to_json(c: &Context) -> Value {
    let l = c.located;
    let located: Vec<Value> = l
        .windows
        .iter()
        .enumerate()
        .map(|(i, w)| {
            let ch = &l.channels[w.channel];
            json!({
                "channel": ch.name,
                "t_start_s": w.t_start_s(),
                "t_end_s": w.t_end_s(),
                "peak_time_s": w.peak as f64 * stance_calibrate::targets::STEP_S,
                "peak_sd": finite(w.peak_sd),
                "peak_physical": finite(w.peak_physical),
                "unit": ch.unit,
                "p": w.p,
                "explained_by": c.explained.and_then(|e| e.explained_by[i].map(|a| e.modelled[a].candidate.name)),
                "signature": {
                    "direction": w.direction(),
                    "mass": w.mass,
                    "lag_s": w.lag_s,
                    "lag_correlation": w.lag_correlation,
                    "dominant_hz": w.dominant_hz,
                    "duration_s": (w.end - w.start) as f64 * stance_calibrate::targets::STEP_S,
                },
            })
        })
        .collect();
    let folds: Vec<Value> =
        c.cv.folds
            .iter()
            .map(|f| {
                json!({
                    "fold": f.fold + 1,
                    "training": f.training,
                    "heldout": f.heldout,
                    "start_objective": finite(f.start_objective),
                    "objective": finite(f.objective),
                    "evaluations": f.evaluations,
                })
            })
            .collect();
    let heldout: Vec<Value> =
        c.cv.heldout.iter().map(|h| json!({ "trial": h.trial, "fold": h.fold + 1, "diverged": h.simulated.as_ref().err() })).collect();
    json!({
        "subject": c.subject,
        "scenario": c.scenario,
        "base": c.base,
        "trials": c.tested,
        "folds": folds,
        "heldout": heldout,
        "test": {
            "statistic": "T = mean residual / sqrt((s^2 + floor^2) / n) over the held-out trials; sign flips of whole trials",
            "inference": l.test.inference.name(),
            "threshold": finite(l.test.threshold),
            "threshold_means": match l.test.inference {
                crate::cluster::Inference::Height => "the critical |T|: samples at or above it have a family-wise P at most alpha",
                crate::cluster::Inference::Mass => "the cluster-forming threshold on |T|",
            },
            "alpha": l.alpha,
            "permutations": l.test.permutations,
            "exact": l.test.exact,
            "p_min": l.test.p_min,
            "channels": l.channels.iter().map(|ch| json!({ "channel": ch.name, "unit": ch.unit, "floor": ch.floor })).collect::<Vec<_>>(),
        },
        "located": located,
        "base_refit": c.explained.map(|e| json!({
            "about": "the base given the candidates' stimulation refit (the same budget and seeds): what the candidates are scored against",
            "heldout_rms": e.scores.first().map(|s| finite(s.rms_base)),
            "heldout_rms_overall": e.scores.first().map(|s| finite(s.rms_base_overall)),
            "training": e.base.folds.iter().chain(e.base.full.iter()).map(|f| json!({
                "fold": if f.fold < c.cv.folds.len() { json!(f.fold + 1) } else { json!("all") },
                "start_objective": finite(f.start_objective),
                "objective": finite(f.objective),
                "evaluations": f.evaluations,
            })).collect::<Vec<_>>(),
        })),
        "candidates": candidates(c),
        "left_out": c.explained.and_then(|e| e.verdict.accepted.map(|a| vec![e.modelled[a].candidate.name])).unwrap_or_default(),
        "ambiguous": c.explained.and_then(|e| e.verdict.ambiguous.map(|(a, b)| vec![[e.modelled[a].candidate.name, e.modelled[b].candidate.name]])).unwrap_or_default(),
        "unexplained": c.explained.map_or(!l.windows.is_empty(), |e| e.unexplained),
        "acceptance": {
            "test": "one-sided paired sign-flip permutation test of the held-out error on the located windows, base minus model, over the tested trials; Holm's correction across the fitted candidates",
            "alpha": c.settings.alpha,
            "worse": c.settings.worse,
            "worse_rule": c.settings.worse_rule.name(),
            "worse_test": "per channel, one-sided paired sign-flip permutation test that the tested trials' errors exceed (1 + worse) times the base's; Holm's correction across the channels",
            "margin": c.settings.margin,
            "min_improvement": c.settings.min_improvement,
            "explained": crate::accept::EXPLAINED,
        },
        "effects": c.effects,
        "model": c.model,
        "library": LIBRARY,
    })
}

/// The candidates: the fitted ones, then the library's not built.
fn candidates(c: &Context) -> Vec<Value> {
    let mut out = Vec::new();
    if let Some(e) = c.explained {
        for (i, m) in e.modelled.iter().enumerate() {
            let s = &e.scores[i];
            let cand = &m.candidate;
            let nulls = cand.null(&c.cv.folds[0].params);
            let mut parameters = serde_json::Map::new();
            for (j, q) in cand.parameters.iter().enumerate() {
                parameters.insert(
                    q.name.to_string(),
                    json!({
                        "value": m.full.as_ref().map(|f| f.values[j]),
                        "unit": q.unit,
                        "lower": q.lower,
                        "upper": q.upper,
                        "null": nulls.get(j).copied(),
                        "ci_low": finite(m.interval[j].0),
                        "ci_high": finite(m.interval[j].1),
                        "folds": m.folds.iter().map(|f| f.values[j]).collect::<Vec<_>>(),
                    }),
                );
            }
            let worst = s.worst_channel();
            out.push(json!({
                "name": cand.name,
                "kind": cand.side.name(),
                "about": cand.about,
                "testable": true,
                "accepted": e.verdict.accepted == Some(i),
                "why": e.verdict.why[i],
                "parameters": parameters,
                "heldout_rms_base": finite(s.rms_base),
                "heldout_rms_model": if e.diverged[i] { Value::Null } else { finite(s.rms_model) },
                "heldout_rms_base_overall": finite(s.rms_base_overall),
                "heldout_rms_model_overall": if e.diverged[i] { Value::Null } else { finite(s.rms_model_overall) },
                "improvement": finite(s.improvement),
                "improvement_overall": finite(s.improvement_overall),
                "mean_residual_removed": finite(s.removed),
                "windows_removed": s.window_removed.iter().map(|x| finite(*x)).collect::<Vec<_>>(),
                "worst_channel": { "channel": c.located.channels.get(worst.0).map(|ch| ch.name), "change": finite(worst.1 - 1.0) },
                "channels": c.located.channels.iter().enumerate().map(|(j, ch)| serde_json::json!({
                    "channel": ch.name,
                    "change": finite(s.channel_ratio[j] - 1.0),
                    "bias_change": finite(s.channel_bias_ratio[j] - 1.0),
                    "worse_p_holm": s.channel_worse_p_holm.get(j).copied(),
                })).collect::<Vec<_>>(),
                "p": s.p,
                "p_exact": s.exact,
                "p_holm": e.verdict.p_holm.get(i),
                "diverged": e.diverged[i],
                "training": m.folds.iter().chain(m.full.iter()).map(|f| json!({
                    "fold": if f.fold < c.cv.folds.len() { json!(f.fold + 1) } else { json!("all") },
                    "base_objective": finite(f.start_objective),
                    "objective": finite(f.objective),
                    "evaluations": f.evaluations,
                })).collect::<Vec<_>>(),
            }));
        }
    }
    for (name, why) in crate::candidates::NOT_BUILT {
        out.push(json!({ "name": name, "testable": false, "accepted": false, "why": why }));
    }
    out
}
