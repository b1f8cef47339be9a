//! How large a hidden effect is in the recordings, for the benchmark on
//! concealed effects: the same trial draws recorded with the effect on and
//! off.
//!
//! **Paired size S**: the largest difference the effect makes to any
//! channel's mean curve (the 12 calibration variables over the 200 ms
//! after heel strike), divided by the between-trial SD of the draws without
//! it, with the location's floors under the SD (0.5° for angles, 0.02 body
//! weights for forces): S = max over channels and samples of
//! |mean_on − mean_off| / max(SD_off, floor).
//!
//! **Concealment**: the summary metrics a lab would report — peak vertical
//! force, peak knee flexion and the average loading rate (the vertical
//! force's rise from heel strike to its largest value in the first 100 ms,
//! over that time) — each trial's with the effect on minus off, the mean of
//! those differences in SDs of the metric over the trials without it (not
//! floored). An effect is concealed when every |difference| is below 1 SD
//! (a metric that cannot be computed, NaN, counts as not concealed). (The total
//! energy dissipated needs inverse dynamics' joint powers, which the
//! diagnosis's chain does not run: not computed here.)

use stance_calibrate::targets::TrialCurves;

use crate::locate::channels;

/// One summary metric's change.
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    pub name: &'static str,
    pub unit: &'static str,
    pub off_mean: f64,
    pub off_sd: f64,
    pub on_mean: f64,
    /// The mean paired difference (on − off) over the off SD.
    pub difference_sd: f64,
}

/// The effect's size in a pair of recordings.
#[derive(Debug, Clone, PartialEq)]
pub struct Size {
    /// S, and where it is: channel name, sample (ms after heel strike).
    pub s: f64,
    pub channel: &'static str,
    pub sample: usize,
    /// S of each channel (the channels' order).
    pub per_channel: Vec<(&'static str, f64)>,
    pub metrics: Vec<Metric>,
    pub trials: usize,
}

impl Size {
    /// Whether every summary metric differs by less than one SD.
    pub fn concealed(&self) -> bool {
        self.metrics.iter().all(|m| m.difference_sd.abs() < 1.0)
    }

    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "s": self.s,
            "channel": self.channel,
            "sample": self.sample,
            "trials": self.trials,
            "per_channel": self.per_channel.iter().map(|(c, s)| serde_json::json!({"channel": c, "s": s})).collect::<Vec<_>>(),
            "concealed": self.concealed(),
            "metrics": self.metrics.iter().map(|m| serde_json::json!({
                "metric": m.name, "unit": m.unit, "off_mean": m.off_mean, "off_sd": m.off_sd, "on_mean": m.on_mean,
                "difference_sd": m.difference_sd,
            })).collect::<Vec<_>>(),
            "not_computed": ["ted_j_per_kg: needs inverse dynamics' joint powers"],
        })
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

use stance_stats::inference::sd;

/// Peak vertical force (N), peak knee flexion (deg), average loading rate
/// (N/s) of one trial's curves.
fn summary(c: &TrialCurves) -> [f64; 3] {
    let fz: Vec<f64> = c.values.iter().map(|r| r[11]).collect();
    let knee = c.values.iter().map(|r| r[6]).fold(f64::NEG_INFINITY, f64::max);
    let step = stance_calibrate::targets::STEP_S;
    let early = &fz[..fz.len().min((0.1 / step).round() as usize + 1)];
    let (k, peak) = early.iter().enumerate().fold((0, f64::NEG_INFINITY), |(bk, b), (i, &f)| if f > b { (i, f) } else { (bk, b) });
    let rate = if k > 0 { (peak - fz[0]) / (k as f64 * step) } else { f64::NAN };
    [fz.iter().copied().fold(f64::NEG_INFINITY, f64::max), knee, rate]
}

/// The effect's size between `on` and `off`, the same draws (paired by
/// trial name; each must have the other's trials).
pub fn effect_size(on: &[TrialCurves], off: &[TrialCurves], mass_kg: f64) -> Result<Size, String> {
    let mut pairs = Vec::new();
    for a in on {
        let b = off.iter().find(|b| b.trial == a.trial).ok_or_else(|| format!("trial {} has no draw without the effect", a.trial))?;
        pairs.push((a, b));
    }
    if pairs.len() != off.len() || pairs.len() < 3 {
        return Err(format!("{} paired trials ({} without the effect): expected the same trials, at least 3", pairs.len(), off.len()));
    }
    let n = pairs.len() as f64;
    let chans = channels(mass_kg);
    let samples = pairs.iter().map(|(a, b)| a.values.len().min(b.values.len())).min().unwrap_or(0);
    let (mut best, mut per_channel) = ((0.0, 0usize, 0usize), Vec::new());
    for (j, ch) in chans.iter().enumerate() {
        let mut s_j = 0.0f64;
        for i in 0..samples {
            let on_mean = pairs.iter().map(|(a, _)| a.values[i][j]).sum::<f64>() / n;
            let off: Vec<f64> = pairs.iter().map(|(_, b)| b.values[i][j]).collect();
            let s = (on_mean - mean(&off)).abs() / sd(&off).max(ch.floor);
            if s > s_j {
                s_j = s;
            }
            if s > best.0 {
                best = (s, j, i);
            }
        }
        per_channel.push((ch.name, s_j));
    }
    let on_metrics: Vec<[f64; 3]> = pairs.iter().map(|(a, _)| summary(a)).collect();
    let off_metrics: Vec<[f64; 3]> = pairs.iter().map(|(_, b)| summary(b)).collect();
    let names = [("peak_vertical_force", "N"), ("peak_knee_flexion", "deg"), ("average_loading_rate", "N/s")];
    let metrics = names
        .iter()
        .enumerate()
        .map(|(k, (name, unit))| {
            let off: Vec<f64> = off_metrics.iter().map(|m| m[k]).collect();
            let on: Vec<f64> = on_metrics.iter().map(|m| m[k]).collect();
            let d: Vec<f64> = on.iter().zip(&off).map(|(a, b)| a - b).collect();
            Metric { name, unit, off_mean: mean(&off), off_sd: sd(&off), on_mean: mean(&on), difference_sd: mean(&d) / sd(&off) }
        })
        .collect();
    Ok(Size { s: best.0, channel: chans[best.1].name, sample: best.2, per_channel, metrics, trials: pairs.len() })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(name: &str, f: impl Fn(usize, usize) -> f64) -> TrialCurves {
        TrialCurves {
            subject: "S".into(),
            trial: name.into(),
            heel_strike_s: 0.0,
            values: (0..200).map(|i| std::array::from_fn(|j| f(i, j))).collect(),
            initial: stance_sim::initial::InitialConditions {
                time_s: 0.0,
                posture: Default::default(),
                velocity: Default::default(),
                pelvis: Default::default(),
            },
            lowpass_hz: None,
        }
    }

    #[test]
    fn the_size_is_the_largest_mean_shift_over_the_floored_sd() {
        // Three draws whose knee angle differs by 0, 1, 2° (SD 1°); the
        // effect adds 3° to the knee at 50 ms and 20 N to the vertical
        // force everywhere (below the force floor of 0.02 · 60 · 9.81 N).
        let off: Vec<TrialCurves> = (0..3).map(|k| trial(&format!("T{k}"), |_, j| if j == 6 { k as f64 } else { 500.0 })).collect();
        let on: Vec<TrialCurves> = (0..3)
            .map(|k| {
                trial(&format!("T{k}"), |i, j| match j {
                    6 => k as f64 + if i == 50 { 3.0 } else { 0.0 },
                    11 => 520.0,
                    _ => 500.0,
                })
            })
            .collect();
        let s = effect_size(&on, &off, 60.0).unwrap();
        assert_eq!((s.channel, s.sample), ("knee_flexion_deg", 50));
        assert!((s.s - 3.0).abs() < 1e-12, "{}", s.s);
        let grf = s.per_channel.iter().find(|c| c.0 == "grf_z_n").unwrap().1;
        assert!((grf - 20.0 / (0.02 * 60.0 * 9.81)).abs() < 1e-9, "{grf}");
        // The peak knee flexion moves by 3° (3 SD): not concealed.
        assert!(!s.concealed());
        assert!(effect_size(&on[..2], &off[..2], 60.0).is_err());
    }
}
