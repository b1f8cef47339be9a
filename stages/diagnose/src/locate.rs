//! Locating the mismatch: the held-out residuals per channel, normalised by
//! the recordings' between-trial SD, and the windows where the permutation
//! cluster test ([`crate::cluster`]) finds them beyond trial-to-trial
//! variation, each with its signature.
//!
//! **Channels** ([`channels`]): McLean et al. 2008's 12 calibration
//! variables (the model's nine rotations, deg; the landing plate's three
//! ground-reaction components in the lab, N — medio-lateral and
//! antero-posterior among them). Each has a floor under its between-trial
//! SD: 0.5° for angles, 0.02 body weights for forces (1 mm for the
//! positions to come). Not yet channels: the centre of pressure, the foot,
//! thigh-cluster and shank-cluster markers, EMG (the diagnosis issue's next
//! milestones).
//!
//! **Residual** of trial k at sample i: simulated − recorded (the held-out
//! prediction minus the trial's own curve), in the channel's unit, and in
//! SD units: divided by max(SD_i, floor), SD_i the recordings' between-trial
//! SD at that sample over the tested trials.
//!
//! **A located window** is a window of the test with P ≤ α: its first and last
//! sample's times after heel strike, the peak of the mean residual within
//! it (in SD units and in the channel's unit), and its **signature**: the
//! direction (the simulation above or below the recordings), the lag that
//! best aligns the simulated mean with the recorded mean around the window
//! (cross-correlation over ±[`MAX_LAG_SAMPLES`] ms; positive: the
//! simulation is late) with that correlation, and the dominant frequency
//! of the mean residual over the window (its largest DFT magnitude after
//! removing the window's mean; the resolution is 1/window length).

use stance_calibrate::targets::{STEP_S, VARIABLES};

use crate::cluster::{Outcome, Settings, test};

/// A channel: name, unit and the floor under its between-trial SD.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    pub name: &'static str,
    pub unit: &'static str,
    pub floor: f64,
}

/// The floor under an angle's between-trial SD (deg).
pub const ANGLE_FLOOR_DEG: f64 = 0.5;
/// The floor under a force's between-trial SD (body weights).
pub const FORCE_FLOOR_BW: f64 = 0.02;
/// The floor under a position's between-trial SD (m).
pub const POSITION_FLOOR_M: f64 = 1e-3;
/// The largest lag the signature's cross-correlation tries (samples, 1 ms).
pub const MAX_LAG_SAMPLES: usize = 20;

/// The channels of a subject of `mass_kg`.
pub fn channels(mass_kg: f64) -> Vec<Channel> {
    VARIABLES
        .iter()
        .map(|(name, unit)| Channel { name, unit, floor: if *unit == "N" { FORCE_FLOOR_BW * mass_kg * 9.81 } else { ANGLE_FLOOR_DEG } })
        .collect()
}

/// Per channel and sample, over the tested trials.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelCurves {
    pub recorded_mean: Vec<f64>,
    pub recorded_sd: Vec<f64>,
    pub simulated_mean: Vec<f64>,
    pub simulated_sd: Vec<f64>,
    pub residual_mean: Vec<f64>,
    /// The mean residual over max(SD, floor).
    pub residual_mean_sd: Vec<f64>,
}

/// A located window.
#[derive(Debug, Clone, PartialEq)]
pub struct Window {
    pub channel: usize,
    pub start: usize,
    pub end: usize,
    /// The sample of the largest |mean residual| in SD units.
    pub peak: usize,
    pub peak_sd: f64,
    pub peak_physical: f64,
    pub mass: f64,
    pub p: f64,
    /// The simulated mean's lag behind the recorded mean (s) and the
    /// correlation at it; `None` where the window is too short to tell.
    pub lag_s: Option<f64>,
    pub lag_correlation: Option<f64>,
    pub dominant_hz: Option<f64>,
}

impl Window {
    pub fn t_start_s(&self) -> f64 {
        self.start as f64 * STEP_S
    }
    pub fn t_end_s(&self) -> f64 {
        self.end as f64 * STEP_S
    }
    /// `above` where the simulation is above the recordings.
    pub fn direction(&self) -> &'static str {
        if self.mass > 0.0 { "above" } else { "below" }
    }
}

/// What the locating found.
#[derive(Debug, Clone, PartialEq)]
pub struct Located {
    pub channels: Vec<Channel>,
    /// residuals[c][k][i]: channel c, tested trial k, sample i.
    pub residuals: Vec<Vec<Vec<f64>>>,
    pub curves: Vec<ChannelCurves>,
    pub test: Outcome,
    pub alpha: f64,
    pub windows: Vec<Window>,
}

/// The mean and sample SD (`stance_stats::inference::sd`) of values.
fn mean_sd(x: impl Iterator<Item = f64>) -> (f64, f64) {
    let v: Vec<f64> = x.collect();
    (v.iter().sum::<f64>() / v.len() as f64, stance_stats::inference::sd(&v))
}

/// Pearson correlation of two equal-length slices (`None` when either is flat).
fn correlation(a: &[f64], b: &[f64]) -> Option<f64> {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    (saa > 0.0 && sbb > 0.0).then(|| sab / (saa * sbb).sqrt())
}

/// The lag (samples) of `simulated` behind `recorded` over `start..=end`
/// that maximises their correlation, within ±`MAX_LAG_SAMPLES` and the
/// curves' length; `None` for a window under 5 samples.
pub fn lag(recorded: &[f64], simulated: &[f64], start: usize, end: usize) -> Option<(i64, f64)> {
    if end < start + 4 {
        return None;
    }
    let n = recorded.len() as i64;
    let mut best: Option<(i64, f64)> = None;
    let max = MAX_LAG_SAMPLES as i64;
    for l in -max..=max {
        // The recorded window against the simulated one shifted by l
        // (both within the curves).
        let lo = (start as i64).max(-l);
        let hi = (end as i64).min(n - 1 - l);
        if hi < lo + 4 {
            continue;
        }
        let r: Vec<f64> = (lo..=hi).map(|i| recorded[i as usize]).collect();
        let s: Vec<f64> = (lo..=hi).map(|i| simulated[(i + l) as usize]).collect();
        if let Some(c) = correlation(&r, &s)
            && best.is_none_or(|(_, bc)| c > bc)
        {
            best = Some((l, c));
        }
    }
    best
}

/// The frequency (Hz) of the largest DFT magnitude of `x` (sampled at 1 ms)
/// after removing its mean; `None` for fewer than 4 samples.
pub fn dominant_frequency(x: &[f64]) -> Option<f64> {
    let n = x.len();
    if n < 4 {
        return None;
    }
    let m = x.iter().sum::<f64>() / n as f64;
    let mut best = (0usize, -1.0f64);
    for k in 1..=n / 2 {
        let (mut re, mut im) = (0.0, 0.0);
        for (i, v) in x.iter().enumerate() {
            let a = -2.0 * std::f64::consts::PI * (k * i) as f64 / n as f64;
            re += (v - m) * a.cos();
            im += (v - m) * a.sin();
        }
        let mag = re * re + im * im;
        if mag > best.1 {
            best = (k, mag);
        }
    }
    Some(best.0 as f64 / (n as f64 * STEP_S))
}

/// Locate the mismatch of `simulated[k]` against `recorded[k]` (trial k's
/// 12 variables at 1 ms from heel strike, equal lengths) on `channels`.
pub fn locate(
    recorded: &[&[[f64; 12]]],
    simulated: &[&[[f64; 12]]],
    channels: Vec<Channel>,
    settings: &Settings,
) -> Result<Located, String> {
    let alpha = settings.alpha;
    if recorded.len() != simulated.len() {
        return Err(format!("{} recorded and {} simulated trials", recorded.len(), simulated.len()));
    }
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(format!("alpha {alpha}: expected a probability between 0 and 1"));
    }
    let samples = recorded.iter().chain(simulated).map(|c| c.len()).min().unwrap_or(0);
    let residuals: Vec<Vec<Vec<f64>>> = (0..channels.len())
        .map(|c| recorded.iter().zip(simulated).map(|(r, s)| (0..samples).map(|i| s[i][c] - r[i][c]).collect()).collect())
        .collect();
    let floors: Vec<f64> = channels.iter().map(|c| c.floor).collect();
    let outcome = test(&residuals, &floors, settings)?;
    let curves: Vec<ChannelCurves> = (0..channels.len())
        .map(|c| {
            let mut cc = ChannelCurves {
                recorded_mean: vec![],
                recorded_sd: vec![],
                simulated_mean: vec![],
                simulated_sd: vec![],
                residual_mean: vec![],
                residual_mean_sd: vec![],
            };
            for i in 0..samples {
                let (rm, rs) = mean_sd(recorded.iter().map(|r| r[i][c]));
                let (sm, ss) = mean_sd(simulated.iter().map(|s| s[i][c]));
                let (em, _) = mean_sd(residuals[c].iter().map(|r| r[i]));
                cc.recorded_mean.push(rm);
                cc.recorded_sd.push(rs);
                cc.simulated_mean.push(sm);
                cc.simulated_sd.push(ss);
                cc.residual_mean.push(em);
                cc.residual_mean_sd.push(em / rs.max(channels[c].floor));
            }
            cc
        })
        .collect();
    let mut windows: Vec<Window> = outcome
        .clusters
        .iter()
        .filter(|k| k.p <= alpha)
        .map(|k| {
            let cc = &curves[k.channel];
            let peak =
                (k.start..=k.end).max_by(|a, b| cc.residual_mean_sd[*a].abs().total_cmp(&cc.residual_mean_sd[*b].abs())).unwrap_or(k.start);
            let lagged = lag(&cc.recorded_mean, &cc.simulated_mean, k.start, k.end);
            Window {
                channel: k.channel,
                start: k.start,
                end: k.end,
                peak,
                peak_sd: cc.residual_mean_sd[peak],
                peak_physical: cc.residual_mean[peak],
                mass: k.mass,
                p: k.p,
                lag_s: lagged.map(|(l, _)| l as f64 * STEP_S),
                lag_correlation: lagged.map(|(_, c)| c),
                dominant_hz: dominant_frequency(&cc.residual_mean[k.start..=k.end]),
            }
        })
        .collect();
    // Strongest first: P, then |mass|, then channel and start.
    windows.sort_by(|a, b| {
        a.p.total_cmp(&b.p).then(b.mass.abs().total_cmp(&a.mass.abs())).then(a.channel.cmp(&b.channel)).then(a.start.cmp(&b.start))
    });
    Ok(Located { channels, residuals, curves, test: outcome, alpha, windows })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lag_and_the_frequency_are_what_was_put_in() {
        let f = |t: f64| (-(t - 60.0).powi(2) / 200.0).exp();
        let recorded: Vec<f64> = (0..200).map(|i| f(i as f64)).collect();
        let late: Vec<f64> = (0..200).map(|i| f(i as f64 - 7.0)).collect();
        let (l, c) = lag(&recorded, &late, 40, 90).unwrap();
        assert!(l == 7 && c > 0.999, "{l} {c}");
        let (l, _) = lag(&late, &recorded, 40, 90).unwrap();
        assert_eq!(l, -7);
        assert!(lag(&recorded, &late, 40, 42).is_none());
        // 50 Hz over 100 ms (five periods).
        let x: Vec<f64> = (0..100).map(|i| 1.0 + (2.0 * std::f64::consts::PI * 50.0 * i as f64 * STEP_S).sin()).collect();
        assert!((dominant_frequency(&x).unwrap() - 50.0).abs() < 1e-9);
    }

    #[test]
    fn channels_have_their_floors() {
        let c = channels(70.0);
        assert_eq!(c.len(), 12);
        assert_eq!((c[6].name, c[6].floor), ("knee_flexion_deg", 0.5));
        assert!((c[11].floor - 0.02 * 70.0 * 9.81).abs() < 1e-12 && c[11].unit == "N");
    }
}
