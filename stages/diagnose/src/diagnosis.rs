//! `diagnosis.json`: what the diagnosis found, for people and programs.
//!
//! Top-level keys: `subject`, `scenario`, `base`, `trials`, `folds` (each
//! fold's training and held-out trials and its calibration), `heldout`
//! (each trial's fold and whether its prediction diverged), `test` (the
//! cluster test: statistic, threshold, α, permutations, exact or not, the
//! smallest attainable P), `located` (the windows: channel, t_start_s,
//! t_end_s, peak_sd, peak_physical, unit, p, explained_by, signature),
//! `candidates`, `left_out`, `ambiguous`, `unexplained`, `effects` and
//! `library` (what of the candidate library exists). Until the candidate
//! library is built, `candidates` and `left_out` are empty, every located
//! window's `explained_by` is null, and `unexplained` is true whenever a
//! window was located.

use serde_json::{Value, json};

use crate::folds::CrossValidation;
use crate::locate::Located;

/// What the JSON says of the candidate library in this build.
pub const LIBRARY: &str = "not built yet: this build locates mismatches only; candidate physics, their fits and the cross-validated acceptance are the diagnosis's next milestones";

/// The JSON of a diagnosis.
pub struct Context<'a> {
    pub subject: &'a str,
    pub scenario: &'a str,
    pub base: &'a str,
    pub cv: &'a CrossValidation,
    pub located: &'a Located,
    /// The trials tested (their predictions did not diverge), in order.
    pub tested: &'a [String],
}

fn finite(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

pub fn to_json(c: &Context) -> Value {
    let l = c.located;
    let located: Vec<Value> = l
        .windows
        .iter()
        .map(|w| {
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
                "explained_by": Value::Null,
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
        "candidates": [],
        "left_out": [],
        "ambiguous": [],
        "unexplained": !l.windows.is_empty(),
        "effects": Value::Null,
        "library": LIBRARY,
    })
}
