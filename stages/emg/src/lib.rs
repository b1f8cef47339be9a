//! `stance-emg`: EMG to muscle activation, as Xu et al. 2024 does it.
//!
//! Per muscle (an analog channel):
//! 1. remove the offset (the channel's mean);
//! 2. band-pass 10–400 Hz: a 2nd-order Butterworth design, which the band
//!    transform makes 4 poles (Xu et al. 2024's "fourth-order"), run both ways;
//! 3. full-wave rectify;
//! 4. low-pass 6 Hz (2nd-order design, both ways): the linear envelope;
//! 5. normalise by the muscle's MVC reference → excitation e(t): the peak of
//!    the MVC trial's envelope (`envelope_peak`, default) or the peak of a
//!    moving RMS of its band-passed signal (`rms_peak`, window configurable);
//! 6. neural activation, Xu et al. 2024 eq. 1 (Lloyd & Besier 2003):
//!    u(t) = α·e(t − d) − β1·u(t − 1) − β2·u(t − 2), with d = 10 ms,
//!    β1 = C1 + C2, β2 = C1·C2, α = 1 + β1 + β2 (unit gain at rest), stable
//!    for |C1|, |C2| < 1 — other values are an error. Before the first
//!    sample e and u are zero. C1 = C2 = −0.9 by default: critically
//!    damped, poles at 0.9 per sample, which at 1 kHz is an impulse response
//!    (n + 1)·0.9ⁿ peaking at 8–9 ms (a 9.5 ms time constant per pole) and
//!    decaying over ≈ 50 ms — the time scale of
//!    muscle activation (Thelen 2003: 15 ms rise, 50 ms decay). The
//!    coefficients are per sample: at 2 kHz the same response needs
//!    √0.9 ≈ 0.949. (Earlier versions defaulted to −0.5, poles at 0.5: a
//!    response peaking within 1 ms at 1 kHz (1.4 ms time constant), no
//!    activation dynamics at all; on simulated
//!    muscles it led their activation by 10–30 ms.) Calibrate them per
//!    subject for real work;
//! 7. activation, Xu et al. 2024 eq. 2: a = (e^{A·u} − 1)/(e^{A} − 1), A = 1.5 by
//!    default; computed with expm1, and a = u in the limit A → 0.
//!
//! The filtering is `stance-filter`'s (SciPy-exact) design and zero-lag pass.

use stance_filter::{Band, design};

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MvcMethod {
    EnvelopePeak,
    /// Moving RMS of the band-passed signal over this window (s).
    RmsPeak(f64),
}

#[derive(Debug, Clone, PartialEq)]
pub struct EmgParams {
    pub bandpass_hz: (f64, f64),
    pub bandpass_order: usize,
    pub envelope_hz: f64,
    pub envelope_order: usize,
    pub delay_s: f64,
    pub c1: f64,
    pub c2: f64,
    pub shape: f64,
    pub mvc: MvcMethod,
}

impl Default for EmgParams {
    fn default() -> Self {
        EmgParams {
            bandpass_hz: (10.0, 400.0),
            bandpass_order: 2,
            envelope_hz: 6.0,
            envelope_order: 2,
            delay_s: 0.010,
            c1: -0.9,
            c2: -0.9,
            shape: 1.5,
            mvc: MvcMethod::EnvelopePeak,
        }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum EmgError {
    #[error("{0}")]
    Design(#[from] stance_filter::butterworth::DesignError),
    #[error("{0}")]
    TooShort(#[from] stance_filter::butterworth::TooShort),
    #[error("C1 = {c1} and C2 = {c2}: the activation recursion is stable only for |C1| < 1 and |C2| < 1")]
    Unstable { c1: f64, c2: f64 },
    #[error("the MVC reference is {0}; it must be positive")]
    Mvc(f64),
    #[error("the signal holds missing or non-finite samples; EMG channels must be complete")]
    Missing,
}

/// The processed signals of one muscle.
#[derive(Debug, Clone, PartialEq)]
pub struct Activation {
    pub envelope: Vec<f64>,
    pub excitation: Vec<f64>,
    pub neural: Vec<f64>,
    pub activation: Vec<f64>,
}

fn band_passed(raw: &[f64], fs: f64, p: &EmgParams) -> Result<Vec<f64>, EmgError> {
    if raw.iter().any(|v| !v.is_finite()) {
        return Err(EmgError::Missing);
    }
    let mean = raw.iter().sum::<f64>() / raw.len().max(1) as f64;
    let centred: Vec<f64> = raw.iter().map(|v| v - mean).collect();
    let sos = design(p.bandpass_order, Band::Bandpass(p.bandpass_hz.0, p.bandpass_hz.1), fs)?;
    Ok(sos.filtfilt(&centred)?)
}

/// Steps 1–4: the linear envelope, in the channel's unit.
pub fn envelope(raw: &[f64], fs: f64, p: &EmgParams) -> Result<Vec<f64>, EmgError> {
    let rectified: Vec<f64> = band_passed(raw, fs, p)?.iter().map(|v| v.abs()).collect();
    let sos = design(p.envelope_order, Band::Lowpass(p.envelope_hz), fs)?;
    Ok(sos.filtfilt(&rectified)?)
}

/// The MVC reference of a muscle from its MVC recording.
pub fn mvc_reference(raw: &[f64], fs: f64, p: &EmgParams) -> Result<f64, EmgError> {
    let value = match p.mvc {
        MvcMethod::EnvelopePeak => envelope(raw, fs, p)?.into_iter().fold(f64::MIN, f64::max),
        MvcMethod::RmsPeak(window_s) => {
            let x = band_passed(raw, fs, p)?;
            let w = ((window_s * fs).round() as usize).clamp(1, x.len());
            let mut sum: f64 = x[..w].iter().map(|v| v * v).sum();
            let mut best = sum;
            for k in w..x.len() {
                sum += x[k] * x[k] - x[k - w] * x[k - w];
                best = best.max(sum);
            }
            (best.max(0.0) / w as f64).sqrt()
        }
    };
    if !(value > 0.0 && value.is_finite()) {
        return Err(EmgError::Mvc(value));
    }
    Ok(value)
}

/// Step 6, Xu et al. 2024 eq. 1.
pub fn neural_activation(e: &[f64], fs: f64, delay_s: f64, c1: f64, c2: f64) -> Result<Vec<f64>, EmgError> {
    if !(c1.abs() < 1.0 && c2.abs() < 1.0) {
        return Err(EmgError::Unstable { c1, c2 });
    }
    let (b1, b2) = (c1 + c2, c1 * c2);
    let alpha = 1.0 + b1 + b2;
    let d = (delay_s * fs).round() as usize;
    let mut u = vec![0.0; e.len()];
    for t in 0..e.len() {
        let input = if t >= d { e[t - d] } else { 0.0 };
        let u1 = if t >= 1 { u[t - 1] } else { 0.0 };
        let u2 = if t >= 2 { u[t - 2] } else { 0.0 };
        u[t] = alpha * input - b1 * u1 - b2 * u2;
    }
    Ok(u)
}

/// Step 7, Xu et al. 2024 eq. 2.
pub fn muscle_activation(u: &[f64], shape: f64) -> Vec<f64> {
    if shape.abs() < 1e-9 {
        return u.to_vec();
    }
    let denominator = shape.exp_m1();
    u.iter().map(|v| (shape * v).exp_m1() / denominator).collect()
}

/// The whole chain for one muscle, given its MVC reference.
pub fn process(raw: &[f64], fs: f64, mvc: f64, p: &EmgParams) -> Result<Activation, EmgError> {
    if !(mvc > 0.0 && mvc.is_finite()) {
        return Err(EmgError::Mvc(mvc));
    }
    let envelope = envelope(raw, fs, p)?;
    let excitation: Vec<f64> = envelope.iter().map(|v| v / mvc).collect();
    let neural = neural_activation(&excitation, fs, p.delay_s, p.c1, p.c2)?;
    let activation = muscle_activation(&neural, p.shape);
    Ok(Activation { envelope, excitation, neural, activation })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recursion_has_unit_gain_and_rejects_unstable_parameters() {
        let e = vec![0.6; 400];
        let u = neural_activation(&e, 1000.0, 0.010, -0.5, -0.5).unwrap();
        assert!(u[..10].iter().all(|v| *v == 0.0), "10 ms delay at 1 kHz");
        assert!((u[399] - 0.6).abs() < 1e-12, "{}", u[399]);
        assert_eq!(neural_activation(&e, 1000.0, 0.01, 1.0, 0.2), Err(EmgError::Unstable { c1: 1.0, c2: 0.2 }));
        assert!(neural_activation(&e, 1000.0, 0.01, -0.3, -1.2).is_err());
    }

    #[test]
    fn activation_shape_and_its_linear_limit() {
        let u = [0.0, 0.25, 0.5, 1.0];
        let a = muscle_activation(&u, 1.5);
        assert_eq!(a[0], 0.0);
        assert!((a[3] - 1.0).abs() < 1e-15);
        assert!(a[2] < 0.5, "convex for A > 0");
        let lin = muscle_activation(&u, 0.0);
        assert_eq!(lin, u.to_vec());
        let near = muscle_activation(&u, 1e-6);
        assert!(near.iter().zip(&u).all(|(x, y)| (x - y).abs() < 1e-6));
    }
}
