//! Xu et al. 2024's normalised injury risk and its balance point.
//!
//! Each risk variable v (e.g. peak ACL force, peak ankle inversion) is
//! normalised over the sample, R = (v − min)/(max − min), and fitted against
//! the predictor x (e.g. AICA) by least squares. Where two fitted lines
//! cross inside the predictor's range is the **balanced** value (Xu et al. 2024:
//! 34.09° AICA). Xu et al. 2024 call 30–40° the balanced range without defining
//! it; here it is where the two lines differ by at most a tolerance on the
//! normalised scale (default 0.1): x* ± tolerance/|slope_a − slope_b|,
//! clipped to the data range.

use crate::inference::{Pearson, pearson};

#[derive(Debug, Clone, PartialEq)]
pub struct RiskFit {
    pub min: f64,
    pub max: f64,
    /// The normalised risk against x.
    pub fit: Pearson,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Balance {
    pub x: f64,
    pub risk: f64,
    pub low: f64,
    pub high: f64,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RiskError {
    #[error("`{0}` is constant over the sample: it cannot be normalised")]
    Constant(String),
    #[error("fewer than 3 complete cases")]
    TooFew,
    #[error("the fitted lines of `{a}` and `{b}` are parallel: they never cross")]
    Parallel { a: String, b: String },
    #[error("the fitted lines of `{a}` and `{b}` cross at {x:.4}, outside the data range {lo:.4}–{hi:.4} of the predictor")]
    Outside { a: String, b: String, x: f64, lo: f64, hi: f64 },
}

/// Normalise `v` to 0–1 and fit it against `x` (complete pairs).
pub fn fit(name: &str, v: &[f64], x: &[f64]) -> Result<RiskFit, RiskError> {
    let (min, max) = v.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &a| (lo.min(a), hi.max(a)));
    if !(max > min) {
        return Err(RiskError::Constant(name.into()));
    }
    let norm: Vec<f64> = v.iter().map(|a| (a - min) / (max - min)).collect();
    let fit = pearson(x, &norm).ok_or(RiskError::TooFew)?;
    Ok(RiskFit { min, max, fit })
}

/// The crossing of two fitted risk lines and the balanced range.
pub fn balance(a: (&str, &RiskFit), b: (&str, &RiskFit), x_range: (f64, f64), tolerance: f64) -> Result<Balance, RiskError> {
    let (sa, sb) = (a.1.fit.slope, b.1.fit.slope);
    let (ia, ib) = (a.1.fit.intercept, b.1.fit.intercept);
    let ds = sa - sb;
    if ds.abs() < 1e-15 * (sa.abs() + sb.abs()).max(1e-300) {
        return Err(RiskError::Parallel { a: a.0.into(), b: b.0.into() });
    }
    let x = (ib - ia) / ds;
    let (lo, hi) = x_range;
    if !(x >= lo && x <= hi) {
        return Err(RiskError::Outside { a: a.0.into(), b: b.0.into(), x, lo, hi });
    }
    let half = tolerance / ds.abs();
    Ok(Balance { x, risk: ia + sa * x, low: (x - half).max(lo), high: (x + half).min(hi) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_lines() {
        let x: Vec<f64> = (0..11).map(|k| 20.0 + 2.0 * k as f64).collect();
        // Rising and falling risks crossing at x = 30.
        let up: Vec<f64> = x.iter().map(|v| v - 20.0).collect();
        let down: Vec<f64> = x.iter().map(|v| 40.0 - v).collect();
        let (fu, fd) = (fit("up", &up, &x).unwrap(), fit("down", &down, &x).unwrap());
        let b = balance(("up", &fu), ("down", &fd), (20.0, 40.0), 0.1).unwrap();
        assert!((b.x - 30.0).abs() < 1e-12 && (b.risk - 0.5).abs() < 1e-12);
        // Slopes ±0.05 per unit: |difference| ≤ 0.1 within ±1 of the crossing.
        assert!((b.low - 29.0).abs() < 1e-12 && (b.high - 31.0).abs() < 1e-12);
        let shifted: Vec<f64> = x.iter().map(|v| v + 100.0).collect();
        let e = balance(("up", &fu), ("down", &fd), (shifted[0], shifted[10]), 0.1).unwrap_err();
        assert!(matches!(e, RiskError::Outside { .. }));
        assert!(matches!(balance(("up", &fu), ("up2", &fu), (20.0, 40.0), 0.1), Err(RiskError::Parallel { .. })));
        assert_eq!(fit("c", &[1.0; 5], &x[..5]).unwrap_err(), RiskError::Constant("c".into()));
    }
}
