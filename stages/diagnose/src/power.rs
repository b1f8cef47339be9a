//! What a diagnosis of this many trials can find: the smallest P values
//! its tests can give, whether they can reach α at all, and the smallest
//! effect it detects with 80 % power.
//!
//! With n held-out trials the location's sign-flip test has 2ⁿ⁻¹ distinct
//! flips (each also standing for its negation), so its smallest P is
//! 1/2ⁿ⁻¹; the candidates' one-sided paired test has 2ⁿ, smallest 1/2ⁿ,
//! and Holm's correction over k candidates makes the best candidate's
//! smallest P k/2ⁿ. Five trials cannot locate anything at α = 0.05
//! (1/16 = 0.0625), whatever the mismatch's size.
//!
//! The **minimum detectable effect** is the mean held-out residual, in
//! units of the floored between-trial SD √(SD² + floor²) that the
//! location's T divides by, that one channel's sample must have for |T| to
//! pass the test's critical value (the max-T null's, which corrects across
//! every channel and sample) with 80 % probability, T taken as Student's
//! statistic of n normal residuals: noncentral t with n − 1 degrees of
//! freedom and noncentrality δ√n. It approximates the permutation test's
//! power by the normal model's (where the floor dominates the SD, T is
//! smaller than Student's and the effect needed larger); under cluster-mass
//! inference it is not given (the critical value is a cluster's mass, not a
//! |T|). The noncentral t's tail is integrated here, since statrs
//! has no noncentral t: P(T' > c) = E[Φ̄(c·√(V/ν) − δ√n)], V ~ χ²(ν),
//! checked against SciPy's `nct` (tests/reference/power.py).

use statrs::function::erf::erfc;
use statrs::function::gamma::ln_gamma;

/// The power the minimum detectable effect is stated at.
pub const POWER: f64 = 0.8;

/// Φ̄(x) = P(Z > x), Z standard normal.
fn normal_sf(x: f64) -> f64 {
    0.5 * erfc(x / std::f64::consts::SQRT_2)
}

/// P(|T'| > c) for T' noncentral t with `df` degrees of freedom and
/// noncentrality `nc` (two-sided: the test's |T|).
pub fn nct_two_sided(c: f64, df: f64, nc: f64) -> f64 {
    // V = u², u's density 2u·f_χ²(u²) = u^(ν−1) e^(−u²/2) / (2^(ν/2−1) Γ(ν/2)).
    let log_norm = (df / 2.0 - 1.0) * std::f64::consts::LN_2 + ln_gamma(df / 2.0);
    let density = |u: f64| {
        if u > 0.0 {
            ((df - 1.0) * u.ln() - u * u / 2.0 - log_norm).exp()
        } else if df == 1.0 {
            // u⁰ at u = 0: √(2/π).
            (-log_norm).exp()
        } else {
            0.0
        }
    };
    let upper = (df + 40.0 * (2.0 * df).sqrt() + 80.0).sqrt();
    let steps = 4000usize;
    let h = upper / steps as f64;
    let integrand = |u: f64| {
        let s = u / df.sqrt();
        density(u) * (normal_sf(c * s - nc) + normal_sf(c * s + nc))
    };
    // Simpson's rule.
    let mut sum = integrand(0.0) + integrand(upper);
    for i in 1..steps {
        sum += integrand(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    (sum * h / 3.0).clamp(0.0, 1.0)
}

/// The smallest standardised mean δ (mean / SD) that n trials detect with
/// probability `power` at critical |T| `critical`; `None` where the
/// critical value is infinite (the test cannot reach α).
pub fn detectable_effect(n: usize, critical: f64, power: f64) -> Option<f64> {
    if n < 2 || !critical.is_finite() {
        return None;
    }
    let (df, root_n) = ((n - 1) as f64, (n as f64).sqrt());
    let at = |delta: f64| nct_two_sided(critical, df, delta * root_n);
    let (mut lo, mut hi) = (0.0, 1.0);
    while at(hi) < power {
        hi *= 2.0;
        if hi > 1e6 {
            return None;
        }
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if at(mid) < power {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// What n held-out trials and k candidates can give at α.
#[derive(Debug, Clone, PartialEq)]
pub struct Power {
    pub trials: usize,
    pub alpha: f64,
    /// The location's smallest attainable P.
    pub locate_p_min: f64,
    /// The location's critical |T| (+∞: none).
    pub critical_t: f64,
    /// The minimum detectable effect ([`POWER`]), in SD units; `None`: no
    /// effect of any size can be located.
    pub detectable_sd: Option<f64>,
    /// The candidates' paired test: the smallest P, and after Holm over
    /// the k candidates fitted.
    pub accept_p_min: f64,
    pub accept_p_min_holm: f64,
    pub candidates: usize,
}

impl Power {
    /// From the location's test (its smallest P and critical |T|), the
    /// trials tested and the candidates fitted (the paired test is exact up
    /// to 16 trials, random flips beyond: `permutations` of them).
    pub fn new(trials: usize, alpha: f64, (locate_p_min, critical_t): (f64, f64), candidates: usize, permutations: usize) -> Power {
        let accept_p_min = if trials <= 16 { 0.5f64.powi(trials as i32) } else { 1.0 / (permutations + 1) as f64 };
        Power {
            trials,
            alpha,
            locate_p_min,
            critical_t,
            detectable_sd: detectable_effect(trials, critical_t, POWER),
            accept_p_min,
            accept_p_min_holm: (accept_p_min * candidates.max(1) as f64).min(1.0),
            candidates,
        }
    }

    /// Whether any window can be located.
    pub fn locatable(&self) -> bool {
        self.locate_p_min <= self.alpha
    }

    /// Whether any candidate can be accepted.
    pub fn acceptable(&self) -> bool {
        self.accept_p_min_holm <= self.alpha
    }

    /// What the diagnosis can say, in a sentence.
    pub fn statement(&self) -> String {
        let n = self.trials;
        if !self.locatable() {
            return format!(
                "{n} held-out trials: the smallest P the location can give is {:.4} > α = {}, so no mismatch of any size can be located; \"nothing beyond trial-to-trial variation\" has no power here (the least number of trials that can locate one at this α is {})",
                self.locate_p_min,
                self.alpha,
                least_trials(self.alpha)
            );
        }
        let mut s = match self.detectable_sd {
            Some(d) => format!(
                "{n} held-out trials: a window is located with about {:.0} % probability where the mean residual is at least {d:.2} floored between-trial SD (critical |T| {:.2}; the normal model's approximation)",
                100.0 * POWER,
                self.critical_t
            ),
            None => format!("{n} held-out trials: smallest location P {:.4}", self.locate_p_min),
        };
        if self.candidates > 0 && !self.acceptable() {
            s += &format!(
                "; no candidate can be accepted: the paired test's smallest P is {:.4}, {:.4} after Holm over {} candidates (> α)",
                self.accept_p_min, self.accept_p_min_holm, self.candidates
            );
        }
        s
    }

    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "trials": self.trials,
            "alpha": self.alpha,
            "locate_p_min": self.locate_p_min,
            "locatable": self.locatable(),
            "critical_t": if self.critical_t.is_finite() { serde_json::json!(self.critical_t) } else { serde_json::Value::Null },
            "detectable_sd": self.detectable_sd,
            "detectable_power": POWER,
            "candidates": self.candidates,
            "accept_p_min": self.accept_p_min,
            "accept_p_min_holm": self.accept_p_min_holm,
            "acceptable": self.acceptable(),
            "statement": self.statement(),
        })
    }
}

/// The fewest trials whose location can reach α (1/2ⁿ⁻¹ ≤ α).
pub fn least_trials(alpha: f64) -> usize {
    (2..64).find(|&n| 0.5f64.powi(n as i32 - 1) <= alpha).unwrap_or(64)
}
