//! Where simulation and recordings differ beyond trial-to-trial variation:
//! a one-sample permutation test on held-out residual curves with the
//! family-wise error controlled across every sample of every channel
//! (Nichols & Holmes 2002; the non-parametric one-sample analyses of spm1d
//! and MNE-Python).
//!
//! **Data.** For each channel c, trial k and sample i, a residual
//! r_cki = simulated − recorded (a held-out trial predicted from its own
//! initial conditions). Under the null — the model's predictions are right
//! up to trial-to-trial variation — each trial's residual curve is as
//! likely to have either sign, so flipping the sign of whole curves (the
//! same flips on every channel, which keeps the channels' dependence)
//! gives the null distribution.
//!
//! **Statistic** at each sample: a one-sample t with a variance floor,
//! T = m / √((s² + f²)/n), m and s the mean and sample SD (n − 1) of the n
//! trials' residuals and f the channel's floor (0.5° for angles, 0.02 body
//! weights for forces, 1 mm for positions: the resolution below which a
//! difference is not worth naming). Without the floor a channel that
//! varies by a hundredth of a degree could "differ" by a thousandth.
//!
//! **Inference** ([`Inference`]), over the sign flips:
//! * `Height` (the default; spm1d's and MNE's `permutation_t_test`'s
//!   max-T): the null distribution of the largest |T| over every channel
//!   and sample; a sample's family-wise P is the share of flips whose
//!   largest |T| reaches its |T|; a window is a run of samples of one sign
//!   with P ≤ α, its P the smallest within it (at its peak). The critical
//!   |T| is reported.
//! * `Mass` (MNE's `permutation_cluster_1samp_test`): clusters are runs of
//!   T > u (or T < −u), u the cluster-forming threshold (by default
//!   Student's t two-sided 5 % critical value with n − 1 df); the null is
//!   the largest |sum of T| over every cluster of every channel, a
//!   cluster's P the share of flips reaching its |mass|. Mass favours long
//!   windows: a 200 ms drift in an angle outweighs a 15 ms impact peak ten
//!   times its height, so that held-out angles' smooth trial-to-trial
//!   drifts hide impact mismatches (rigid-recorded sidesteps against a
//!   wobbling-mass base: mass located nothing where max-T located nine
//!   windows, the vertical force's among them; docs/measured.md). Hence
//!   `Height` by default.
//!
//! With n ≤ [`Settings::max_exact_trials`] trials every one of the 2ⁿ
//! flips is enumerated (the P is exact; a flip and its negation give the
//! same statistic, so 2ⁿ⁻¹ of them stand for all and the smallest
//! attainable P is 1/2ⁿ⁻¹ — 0.0625 for five trials), otherwise
//! [`Settings::permutations`] random flips (the identity first) from a
//! seeded stream. Windows with P ≤ α are the located ones: the
//! family-wise error over all channels and samples is at most α.
//!
//! Our own code: the test is a few dozen lines over the residual arrays,
//! and checked against MNE-Python's `permutation_t_test` and
//! `permutation_cluster_1samp_test` (tests/reference/cluster.py).

use stance_sim::random::SplitMix64;

/// What the family-wise error is controlled on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inference {
    /// The largest |T| (max-T).
    Height,
    /// The largest cluster mass at a cluster-forming threshold.
    Mass,
}

impl Inference {
    pub fn parse(s: &str) -> Result<Inference, String> {
        match s {
            "height" => Ok(Inference::Height),
            "mass" => Ok(Inference::Mass),
            other => Err(format!("`{other}`: expected height or mass")),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Inference::Height => "height",
            Inference::Mass => "mass",
        }
    }
}

/// How the test is run.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    pub inference: Inference,
    /// The family-wise error rate of the windows.
    pub alpha: f64,
    /// `Mass`: the cluster-forming threshold on |T|; `None`: Student's t
    /// two-sided 5 % critical value with n − 1 degrees of freedom.
    pub threshold: Option<f64>,
    /// Enumerate every sign flip up to this many trials (2ⁿ flips).
    pub max_exact_trials: usize,
    /// Random sign flips (the identity first) beyond that.
    pub permutations: usize,
    pub seed: u64,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings { inference: Inference::Height, alpha: 0.05, threshold: None, max_exact_trials: 14, permutations: 10_000, seed: 1 }
    }
}

/// One window of the observed residuals: a cluster (`Mass`), a run of
/// samples at or above the critical |T| (`Height`).
#[derive(Debug, Clone, PartialEq)]
pub struct Cluster {
    pub channel: usize,
    /// First and last sample (inclusive).
    pub start: usize,
    pub end: usize,
    /// Sum of T over the window (signed: positive where the simulation is above the recordings).
    pub mass: f64,
    /// The largest |T| in it.
    pub peak_t: f64,
    /// Family-wise corrected P.
    pub p: f64,
}

/// The test's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub inference: Inference,
    /// T per channel and sample.
    pub statistic: Vec<Vec<f64>>,
    /// `Height`: each sample's family-wise P; `Mass`: empty.
    pub p_samples: Vec<Vec<f64>>,
    /// `Height`: the critical |T| (the smallest largest-|T| of the null
    /// whose P is at most α; +∞ when no P can be, with too few trials);
    /// `Mass`: the cluster-forming threshold.
    pub threshold: f64,
    /// `Mass`: every cluster of the observed data; `Height`: every window
    /// at P ≤ α; by channel then start.
    pub clusters: Vec<Cluster>,
    /// Sign flips evaluated (identity included; exact: 2ⁿ⁻¹, each standing
    /// for itself and its negation).
    pub permutations: usize,
    /// Whether every flip was enumerated.
    pub exact: bool,
    /// The smallest P the test can give with these flips.
    pub p_min: f64,
}

/// T at each sample of one channel's residuals (`rows[k][i]`, trial k,
/// sample i), each trial's curve multiplied by `signs[k]`.
pub fn statistic(rows: &[Vec<f64>], signs: &[f64], floor: f64, out: &mut Vec<f64>) {
    let n = rows.len() as f64;
    let samples = rows.first().map_or(0, Vec::len);
    out.clear();
    for i in 0..samples {
        let mean = rows.iter().zip(signs).map(|(r, s)| s * r[i]).sum::<f64>() / n;
        let var = rows.iter().zip(signs).map(|(r, s)| (s * r[i] - mean).powi(2)).sum::<f64>() / (n - 1.0);
        out.push(mean / ((var + floor * floor) / n).sqrt());
    }
}

/// The clusters of one channel's T: (start, end inclusive, mass).
pub fn clusters(t: &[f64], threshold: f64) -> Vec<(usize, usize, f64)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < t.len() {
        let sign = if t[i] > threshold {
            1.0
        } else if t[i] < -threshold {
            -1.0
        } else {
            i += 1;
            continue;
        };
        let start = i;
        let mut mass = 0.0;
        while i < t.len() && sign * t[i] > threshold {
            mass += t[i];
            i += 1;
        }
        out.push((start, i - 1, mass));
    }
    out
}

/// Student's t two-sided critical value at `alpha` with `df` degrees of
/// freedom (bisection on the upper tail).
pub fn t_critical(alpha: f64, df: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1e3f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if stance_stats::dist::t_two_sided(mid, df) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The largest |mass| over every channel's clusters with these signs.
fn largest_mass(residuals: &[Vec<Vec<f64>>], floors: &[f64], signs: &[f64], threshold: f64, t: &mut Vec<f64>) -> f64 {
    let mut largest = 0.0f64;
    for (rows, floor) in residuals.iter().zip(floors) {
        statistic(rows, signs, *floor, t);
        for (_, _, m) in clusters(t, threshold) {
            largest = largest.max(m.abs());
        }
    }
    largest
}

/// The largest |T| over every channel and sample with these signs.
fn largest_t(residuals: &[Vec<Vec<f64>>], floors: &[f64], signs: &[f64], t: &mut Vec<f64>) -> f64 {
    let mut largest = 0.0f64;
    for (rows, floor) in residuals.iter().zip(floors) {
        statistic(rows, signs, *floor, t);
        largest = t.iter().fold(largest, |a, x| a.max(x.abs()));
    }
    largest
}

/// The null distribution of `of(signs)` over the sign flips (the identity
/// first), and whether it is exact.
fn null_distribution(n: usize, settings: &Settings, mut of: impl FnMut(&[f64]) -> f64) -> Result<(Vec<f64>, bool), String> {
    let exact = n <= settings.max_exact_trials;
    let mut null = Vec::new();
    let mut signs = vec![1.0; n];
    if exact {
        // A flip and its negation give the same statistic: half of the 2ⁿ
        // (the last trial's sign fixed) stand for all of them.
        for m in 0u64..(1u64 << (n - 1)) {
            for (k, s) in signs.iter_mut().enumerate() {
                *s = if m >> k & 1 == 1 { -1.0 } else { 1.0 };
            }
            null.push(of(&signs));
        }
    } else {
        if settings.permutations < 2 {
            return Err(format!("{} permutations: give at least 2", settings.permutations));
        }
        let mut rng = SplitMix64::new(settings.seed);
        null.push(of(&signs));
        for _ in 1..settings.permutations {
            for s in signs.iter_mut() {
                *s = if rng.next_u64() >> 63 == 1 { -1.0 } else { 1.0 };
            }
            null.push(of(&signs));
        }
    }
    Ok((null, exact))
}

/// The share of `null` at or above `x`.
fn p_of(null: &[f64], x: f64) -> f64 {
    null.iter().filter(|m| **m >= x).count() as f64 / null.len() as f64
}

/// The test on `residuals[c][k][i]` (channel c, trial k, sample i) with
/// each channel's floor.
pub fn test(residuals: &[Vec<Vec<f64>>], floors: &[f64], settings: &Settings) -> Result<Outcome, String> {
    if residuals.is_empty() || residuals.len() != floors.len() {
        return Err(format!("{} channels and {} floors: give one floor per channel", residuals.len(), floors.len()));
    }
    let n = residuals[0].len();
    if n < 3 {
        return Err(format!("{n} trials: the test needs at least 3 held-out trials"));
    }
    for (c, rows) in residuals.iter().enumerate() {
        let samples = rows.first().map_or(0, Vec::len);
        if rows.len() != n || samples == 0 || rows.iter().any(|r| r.len() != samples) {
            return Err(format!("channel {c}: expected {n} trials of equal length"));
        }
        if rows.iter().flatten().any(|x| !x.is_finite()) {
            return Err(format!("channel {c}: a residual is not finite"));
        }
    }
    if let Some(c) = floors.iter().position(|f| !(*f > 0.0 && f.is_finite())) {
        return Err(format!("channel {c}: the floor {} must be positive", floors[c]));
    }
    if !(settings.alpha > 0.0 && settings.alpha < 1.0) {
        return Err(format!("alpha {}: expected a probability between 0 and 1", settings.alpha));
    }
    let mut t = Vec::new();
    let identity = vec![1.0; n];
    let statistic_all: Vec<Vec<f64>> = residuals
        .iter()
        .zip(floors)
        .map(|(rows, floor)| {
            statistic(rows, &identity, *floor, &mut t);
            t.clone()
        })
        .collect();
    match settings.inference {
        Inference::Mass => {
            let threshold = settings.threshold.unwrap_or_else(|| t_critical(0.05, (n - 1) as f64));
            if !(threshold > 0.0 && threshold.is_finite()) {
                return Err(format!("cluster-forming threshold {threshold}: expected a positive number"));
            }
            let (null, exact) = null_distribution(n, settings, |signs| largest_mass(residuals, floors, signs, threshold, &mut t))?;
            let mut observed = Vec::new();
            for (c, tc) in statistic_all.iter().enumerate() {
                for (start, end, mass) in clusters(tc, threshold) {
                    let peak_t = tc[start..=end].iter().fold(0.0f64, |a, x| a.max(x.abs()));
                    observed.push(Cluster { channel: c, start, end, mass, peak_t, p: p_of(&null, mass.abs()) });
                }
            }
            Ok(Outcome {
                inference: Inference::Mass,
                statistic: statistic_all,
                p_samples: Vec::new(),
                threshold,
                clusters: observed,
                permutations: null.len(),
                exact,
                p_min: 1.0 / null.len() as f64,
            })
        }
        Inference::Height => {
            let (null, exact) = null_distribution(n, settings, |signs| largest_t(residuals, floors, signs, &mut t))?;
            let p_samples: Vec<Vec<f64>> = statistic_all.iter().map(|tc| tc.iter().map(|x| p_of(&null, x.abs())).collect()).collect();
            let mut sorted = null.clone();
            sorted.sort_by(f64::total_cmp);
            let critical = sorted.iter().copied().find(|h| p_of(&null, *h) <= settings.alpha).unwrap_or(f64::INFINITY);
            let mut windows = Vec::new();
            for (c, (tc, pc)) in statistic_all.iter().zip(&p_samples).enumerate() {
                let mut i = 0;
                while i < tc.len() {
                    if pc[i] > settings.alpha {
                        i += 1;
                        continue;
                    }
                    let (start, sign) = (i, tc[i].signum());
                    let (mut mass, mut peak_t, mut p) = (0.0, 0.0f64, 1.0f64);
                    while i < tc.len() && pc[i] <= settings.alpha && tc[i].signum() == sign {
                        mass += tc[i];
                        peak_t = peak_t.max(tc[i].abs());
                        p = p.min(pc[i]);
                        i += 1;
                    }
                    windows.push(Cluster { channel: c, start, end: i - 1, mass, peak_t, p });
                }
            }
            Ok(Outcome {
                inference: Inference::Height,
                statistic: statistic_all,
                p_samples,
                threshold: critical,
                clusters: windows,
                permutations: null.len(),
                exact,
                p_min: 1.0 / null.len() as f64,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clusters_are_runs_beyond_the_threshold_of_one_sign() {
        let t = [0.0, 3.0, 4.0, -3.0, -2.5, 1.0, 2.1, 0.0, 2.5];
        assert_eq!(clusters(&t, 2.0), vec![(1, 2, 7.0), (3, 4, -5.5), (6, 6, 2.1), (8, 8, 2.5)]);
        assert!(clusters(&t, 10.0).is_empty());
    }

    fn noise(n: usize, samples: usize, seed: u64) -> Vec<Vec<f64>> {
        let mut rng = SplitMix64::new(seed);
        (0..n).map(|_| (0..samples).map(|_| rng.normal()).collect()).collect()
    }

    #[test]
    fn a_shift_in_one_window_is_found_there_and_noise_is_not() {
        let mut shifted = noise(10, 100, 3);
        for row in &mut shifted {
            for x in &mut row[40..60] {
                *x += 3.0;
            }
        }
        let residuals = [noise(10, 100, 4), shifted];
        for inference in [Inference::Height, Inference::Mass] {
            let out = test(&residuals, &[0.1, 0.1], &Settings { inference, ..Settings::default() }).unwrap();
            assert!(out.exact && out.permutations == 512 && (out.p_min - 1.0 / 512.0).abs() < 1e-15);
            let found: Vec<&Cluster> = out.clusters.iter().filter(|c| c.p <= 0.05).collect();
            assert_eq!(found.len(), 1, "{inference:?}: {:?}", out.clusters);
            let w = found[0];
            assert!(w.channel == 1 && w.start >= 38 && w.end <= 61 && w.end >= w.start + 15 && w.mass > 0.0, "{inference:?}: {w:?}");
            assert!((w.p - out.p_min).abs() < 1e-15, "the strongest possible evidence");
        }
    }

    #[test]
    fn random_flips_are_seeded_and_bad_input_is_refused() {
        let r = [noise(16, 50, 5)];
        let s = Settings { permutations: 500, ..Settings::default() };
        let a = test(&r, &[0.1], &s).unwrap();
        assert!(!a.exact && a.permutations == 500);
        assert_eq!(a, test(&r, &[0.1], &s).unwrap());
        assert!(test(&[noise(2, 10, 1)], &[0.1], &s).unwrap_err().contains("at least 3"));
        assert!(test(&[noise(5, 10, 1)], &[0.0], &s).unwrap_err().contains("floor"));
        let mut bad = noise(5, 10, 1);
        bad[2][3] = f64::NAN;
        assert!(test(&[bad], &[0.1], &s).unwrap_err().contains("not finite"));
    }
}
