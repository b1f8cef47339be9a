//! Winter's residual analysis (Winter 2009, *Biomechanics and Motor Control
//! of Human Movement*, §3.4.4.3): choose a low-pass cutoff per channel.
//!
//! For each cutoff f on a grid, the residual R(f) = √(mean((x − x̂_f)²)),
//! x̂_f the zero-lag low-pass of x at f. At high cutoffs R(f) falls along a
//! straight line, the noise that passes; its intercept at f = 0 estimates the
//! noise amplitude a. The chosen cutoff is where R(f) first drops to a (the
//! signal distortion equals the noise passed), interpolated linearly between
//! grid points.
//!
//! Our concrete choices (Winter leaves them to the reader): the grid runs
//! from 0.5 Hz in 0.5 Hz steps up to 0.45·fs; the noise line is the
//! least-squares line through the grid points at or above 0.25·fs.

use crate::butterworth::{Band, TooShort, design};

#[derive(Debug, Clone, PartialEq)]
pub struct ResidualAnalysis {
    pub cutoffs_hz: Vec<f64>,
    pub residuals: Vec<f64>,
    /// Intercept a of the noise line (the signal's unit).
    pub noise_rms: f64,
    /// Slope of the noise line (unit per Hz).
    pub noise_slope: f64,
    /// Where R(f) first reaches the noise level; `None` if it never does.
    pub chosen_hz: Option<f64>,
}

/// The default grid for a sample rate.
pub fn grid(fs_hz: f64) -> Vec<f64> {
    let top = 0.45 * fs_hz;
    (1..).map(|k| 0.5 * k as f64).take_while(|f| *f <= top).collect()
}

pub fn residual_analysis(x: &[f64], fs_hz: f64, order: usize) -> Result<ResidualAnalysis, TooShort> {
    let cutoffs = grid(fs_hz);
    let mut residuals = Vec::with_capacity(cutoffs.len());
    for &f in &cutoffs {
        let sos = design(order, Band::Lowpass(f), fs_hz).expect("grid inside (0, fs/2)");
        let y = sos.filtfilt(x)?;
        let ss: f64 = x.iter().zip(&y).map(|(a, b)| (a - b) * (a - b)).sum();
        residuals.push((ss / x.len() as f64).sqrt());
    }
    // Noise line through the high-frequency part.
    let noise: Vec<(f64, f64)> = cutoffs.iter().zip(&residuals).filter(|(f, _)| **f >= 0.25 * fs_hz).map(|(f, r)| (*f, *r)).collect();
    let n = noise.len() as f64;
    let (mf, mr) = (noise.iter().map(|p| p.0).sum::<f64>() / n, noise.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = noise.iter().map(|(f, r)| (f - mf) * (r - mr)).sum();
    let sxx: f64 = noise.iter().map(|(f, _)| (f - mf) * (f - mf)).sum();
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let intercept = mr - slope * mf;
    let mut chosen = None;
    for k in 0..residuals.len() {
        if residuals[k] <= intercept {
            chosen = Some(if k == 0 {
                cutoffs[0]
            } else {
                // Linear interpolation between grid points k−1 and k.
                let (r0, r1) = (residuals[k - 1], residuals[k]);
                let (f0, f1) = (cutoffs[k - 1], cutoffs[k]);
                f0 + (r0 - intercept) / (r0 - r1) * (f1 - f0)
            });
            break;
        }
    }
    Ok(ResidualAnalysis { cutoffs_hz: cutoffs, residuals, noise_rms: intercept, noise_slope: slope, chosen_hz: chosen })
}
