//! The studies' inferential statistics on plain samples: Pearson correlation,
//! normality (Shapiro–Wilk, Kolmogorov–Smirnov with the Lilliefors
//! correction), one-way ANOVA with effect sizes, the Friedman test with
//! Kendall's W, Wilcoxon signed-rank, and Holm/Bonferroni corrections.
//! Checked against SciPy, pingouin and statsmodels (tests/reference/stats.py).

use crate::dist::{Z_975, chi2_upper, f_upper, normal_upper};

/// The mean, refined by one pass over the residuals (exact to about an ulp
/// even when the spread is tiny against the values, where moments would
/// otherwise inherit the rounding of a plain sum).
fn mean(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let m0 = x.iter().sum::<f64>() / n;
    m0 + x.iter().map(|v| v - m0).sum::<f64>() / n
}

/// Sample standard deviation (n − 1).
pub fn sd(x: &[f64]) -> f64 {
    let m = mean(x);
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() as f64 - 1.0)).sqrt()
}

/// The `q` quantile (0–1) of values sorted ascending, linear between order
/// statistics (h = (n − 1) q: numpy's default `method="linear"`, R's type
/// 7); `None` for no values.
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let h = (n - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// Ranks 1..n with ties given their average rank.
pub fn ranks(x: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..x.len()).collect();
    idx.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut r = vec![0.0; x.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && x[idx[j + 1]] == x[idx[i]] {
            j += 1;
        }
        let avg = (i + j) as f64 / 2.0 + 1.0;
        for k in i..=j {
            r[idx[k]] = avg;
        }
        i = j + 1;
    }
    r
}

/// Σ (t³ − t) over groups of tied values.
fn tie_sum(x: &[f64]) -> f64 {
    let mut s: Vec<f64> = x.to_vec();
    s.sort_by(f64::total_cmp);
    let mut total = 0.0;
    let mut i = 0;
    while i < s.len() {
        let mut j = i;
        while j + 1 < s.len() && s[j + 1] == s[i] {
            j += 1;
        }
        let t = (j - i + 1) as f64;
        total += t * t * t - t;
        i = j + 1;
    }
    total
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pearson {
    pub n: usize,
    pub r: f64,
    pub r2: f64,
    pub p: f64,
    pub ci_low: f64,
    pub ci_high: f64,
    pub slope: f64,
    pub intercept: f64,
    pub mean_x: f64,
    pub sd_x: f64,
    pub mean_y: f64,
    pub sd_y: f64,
}

/// Pearson's r of complete pairs (n ≥ 3): two-sided P from Student's t with
/// n − 2 df, 95 % CI by Fisher's z (tanh(atanh r ± 1.96/√(n − 3)), none for
/// n = 3), and the least-squares line y = intercept + slope·x.
pub fn pearson(x: &[f64], y: &[f64]) -> Option<Pearson> {
    let n = x.len();
    if n < 3 || y.len() != n {
        return None;
    }
    let (mx, my) = (mean(x), mean(y));
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (dx, dy) = (a - mx, b - my);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    if sxx == 0.0 || syy == 0.0 {
        return None;
    }
    let r = (sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0);
    let df = n as f64 - 2.0;
    let one_minus_r2 = (1.0 - r) * (1.0 + r);
    let p = if one_minus_r2 <= 0.0 { 0.0 } else { statrs::function::beta::beta_reg(df / 2.0, 0.5, one_minus_r2) };
    let (ci_low, ci_high) = if n > 3 && r.abs() < 1.0 {
        let (z, se) = (r.atanh(), 1.0 / (n as f64 - 3.0).sqrt());
        ((z - Z_975 * se).tanh(), (z + Z_975 * se).tanh())
    } else {
        (f64::NAN, f64::NAN)
    };
    let slope = sxy / sxx;
    Some(Pearson {
        n,
        r,
        r2: r * r,
        p,
        ci_low,
        ci_high,
        slope,
        intercept: my - slope * mx,
        mean_x: mx,
        sd_x: (sxx / (n as f64 - 1.0)).sqrt(),
        mean_y: my,
        sd_y: (syy / (n as f64 - 1.0)).sqrt(),
    })
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normality {
    pub n: usize,
    pub shapiro_w: f64,
    pub shapiro_p: f64,
    pub ks_d: f64,
    /// Dallal–Wilkinson (1986) approximation of the Lilliefors P.
    pub lilliefors_p: f64,
    /// The approximation is calibrated for P ≤ 0.1 only; above, P is
    /// reported as at least 0.1 (`lilliefors_p` = 0.1, this flag true).
    pub lilliefors_p_is_lower_bound: bool,
}

// Algorithm AS R94 (Royston 1995), with its companions AS 111 (normal
// quantiles) and AS 66 (normal tail), as published: the coefficients a_i
// and the P-value are the algorithm's own approximations, so the results
// are those of SPSS, R and SciPy, which all use it.

fn poly(c: &[f64], x: f64) -> f64 {
    // c[0] + c[1]·x + c[2]·x² + …
    c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
}

fn as111_quantile(p: f64) -> f64 {
    let q = p - 0.5;
    if q.abs() <= 0.42 {
        let r = q * q;
        return q * (((-25.44106049637 * r + 41.39119773534) * r - 18.61500062529) * r + 2.50662823884)
            / ((((3.13082909833 * r - 21.06224101826) * r + 23.08336743743) * r - 8.47351093090) * r + 1.0);
    }
    let r = if q > 0.0 { 1.0 - p } else { p };
    if r <= 0.0 {
        return 0.0;
    }
    let r = (-r.ln()).sqrt();
    let v =
        (((2.32121276858 * r + 4.85014127135) * r - 2.29796479134) * r - 2.78718931138) / ((1.63706781897 * r + 3.54388924762) * r + 1.0);
    if q < 0.0 { -v } else { v }
}

fn as66_upper(z: f64) -> f64 {
    let (mut x, mut upper) = (z, true);
    if !(x > 0.0) {
        upper = false;
        x = -x;
    }
    if !(x <= 7.0 || (upper && x <= 38.0)) {
        return if upper { 0.0 } else { 1.0 };
    }
    let y = 0.5 * x * x;
    let tail = if x <= 1.28 {
        0.5 - x
            * (0.398942280444
                - 0.399903438504 * y / (y + 5.75885480458 - 29.8213557808 / (y + 2.62433121679 + 48.6959930692 / (y + 5.92885724438))))
    } else {
        0.398942280385 * (-y).exp()
            / (x - 3.8052e-8
                + 1.00000615302
                    / (x + 3.98064794e-4
                        + 1.98615381364
                            / (x - 0.151679116635
                                + 5.29330324926
                                    / (x + 4.8385912808 - 15.1508972451 / (x + 0.742380924027 + 30.789933034 / (x + 3.99019417011))))))
    };
    if upper { tail } else { 1.0 - tail }
}

/// Shapiro–Wilk W and P (AS R94), 3 ≤ n ≤ 5000; `None` for fewer than 3
/// values or no spread.
pub fn shapiro_wilk(x: &[f64]) -> Option<(f64, f64)> {
    let n = x.len();
    if n < 3 {
        return None;
    }
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    let range = s[n - 1] - s[0];
    if range < 1e-19 {
        return None;
    }
    let half = n / 2;
    let an = n as f64;
    // Coefficients for the largest half: a[0] for x(n), a[1] for x(n−1), …
    let mut a = vec![0.0; half];
    if n == 3 {
        a[0] = std::f64::consts::FRAC_1_SQRT_2;
    } else {
        let m: Vec<f64> = (0..half).map(|i| -as111_quantile((i as f64 + 1.0 - 0.375) / (an + 0.25))).collect();
        let summ2 = 2.0 * m.iter().map(|v| v * v).sum::<f64>();
        let ssumm2 = summ2.sqrt();
        let rsn = 1.0 / an.sqrt();
        let a1 = poly(&[0.0, 0.221157, -0.147981, -2.071190, 4.434685, -2.706056], rsn) + m[0] / ssumm2;
        let (first, fac) = if n > 5 {
            let a2 = m[1] / ssumm2 + poly(&[0.0, 0.042981, -0.293762, -1.752461, 5.682633, -3.582633], rsn);
            let fac = ((summ2 - 2.0 * m[0] * m[0] - 2.0 * m[1] * m[1]) / (1.0 - 2.0 * a1 * a1 - 2.0 * a2 * a2)).sqrt();
            a[1] = a2;
            (2, fac)
        } else {
            (1, ((summ2 - 2.0 * m[0] * m[0]) / (1.0 - 2.0 * a1 * a1)).sqrt())
        };
        a[0] = a1;
        for i in first..half {
            a[i] = m[i] / fac;
        }
    }
    // Full antisymmetric coefficient vector against the ascending sample:
    // coef(i) = −a[i] for the smallest, +a[n−1−i] for the largest.
    let coef = |i: usize| -> f64 {
        if i < half {
            -a[i]
        } else if n % 2 == 1 && i == half {
            0.0
        } else {
            a[n - 1 - i]
        }
    };
    // W = 1 − w1, with w1 computed from centred, range-scaled values for
    // precision near W = 1.
    let xs: Vec<f64> = s.iter().map(|v| v / range).collect();
    let (sa, sx) = ((0..n).map(coef).sum::<f64>() / an, xs.iter().sum::<f64>() / an);
    let (mut ssa, mut ssx, mut sax) = (0.0, 0.0, 0.0);
    for (i, xi) in xs.iter().enumerate() {
        let (da, dx) = (coef(i) - sa, xi - sx);
        ssa += da * da;
        ssx += dx * dx;
        sax += da * dx;
    }
    let ssassx = (ssa * ssx).sqrt();
    // Rounding can take w1 just below 0 for a perfectly normal-looking
    // sample: W = 1, P = 1 then.
    let w1 = ((ssassx - sax) * (ssassx + sax) / (ssa * ssx)).max(0.0);
    let w = 1.0 - w1;
    if w1 == 0.0 {
        return Some((1.0, 1.0));
    }
    if n == 3 {
        if w < 0.75 {
            return Some((0.75, 0.0));
        }
        return Some((w, 1.0 - 6.0 / std::f64::consts::PI * w.sqrt().acos()));
    }
    let y = w1.ln();
    let (z_y, m, s) = if n <= 11 {
        let gamma = poly(&[-2.273, 0.459], an);
        if y >= gamma {
            // AS R94's "obvious" non-normality: SciPy reports 1e-19 (R 1e-99).
            return Some((w, 1e-19));
        }
        (-(gamma - y).ln(), poly(&[0.5440, -0.39978, 0.025054, -6.714e-4], an), poly(&[1.3822, -0.77857, 0.062767, -0.0020322], an).exp())
    } else {
        let xx = an.ln();
        (y, poly(&[-1.5861, -0.31082, -0.083751, 0.0038915], xx), poly(&[-0.4803, -0.082676, 0.0030302], xx).exp())
    };
    Some((w, as66_upper((z_y - m) / s)))
}

/// Dallal & Wilkinson (1986) approximation of the Lilliefors P for the
/// Kolmogorov–Smirnov D of a normal fit (n > 100 rescaled as they give).
pub fn lilliefors_dallal_wilkinson(d: f64, n: usize) -> f64 {
    let (mut d, mut n) = (d, n as f64);
    if n > 100.0 {
        d *= (n / 100.0).powf(0.49);
        n = 100.0;
    }
    (-7.01256 * d * d * (n + 2.78019) + 2.99587 * d * (n + 2.78019).sqrt() - 0.122119 + 0.974598 / n.sqrt() + 1.67997 / n).exp()
}

/// Kolmogorov–Smirnov D of the sample against the normal with its own mean
/// and SD (n − 1).
pub fn ks_normal_d(x: &[f64]) -> Option<f64> {
    let n = x.len();
    if n < 2 {
        return None;
    }
    let (m, s) = (mean(x), sd(x));
    if s == 0.0 || !s.is_finite() {
        return None;
    }
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    let mut d: f64 = 0.0;
    for (i, xi) in v.iter().enumerate() {
        let cdf = 1.0 - normal_upper((xi - m) / s);
        d = d.max((i as f64 + 1.0) / n as f64 - cdf).max(cdf - i as f64 / n as f64);
    }
    Some(d)
}

/// Shapiro–Wilk and Lilliefors-corrected Kolmogorov–Smirnov. The Lilliefors
/// P needs n ≥ 5 (NaN below: Dallal & Wilkinson's approximation is not
/// calibrated there).
pub fn normality(x: &[f64]) -> Option<Normality> {
    let (w, pw) = shapiro_wilk(x)?;
    let d = ks_normal_d(x)?;
    if x.len() < 5 {
        return Some(Normality {
            n: x.len(),
            shapiro_w: w,
            shapiro_p: pw,
            ks_d: d,
            lilliefors_p: f64::NAN,
            lilliefors_p_is_lower_bound: false,
        });
    }
    let p = lilliefors_dallal_wilkinson(d, x.len());
    let bound = p > 0.1;
    Some(Normality {
        n: x.len(),
        shapiro_w: w,
        shapiro_p: pw,
        ks_d: d,
        lilliefors_p: if bound { 0.1 } else { p },
        lilliefors_p_is_lower_bound: bound,
    })
}

#[derive(Debug, Clone, PartialEq)]
pub struct Anova {
    pub f: f64,
    pub df_between: f64,
    pub df_within: f64,
    pub p: f64,
    /// η² = SS_between / SS_total.
    pub eta2: f64,
    pub means: Vec<f64>,
    pub sds: Vec<f64>,
    pub ns: Vec<usize>,
    /// Two groups only: Cohen's d = (m₁ − m₂)/s_pooled, Hedges' g =
    /// d·(1 − 3/(4(n₁ + n₂) − 9)), and r = t/√(t² + df) with t the pooled
    /// two-sample t (= √F with d's sign).
    pub cohen_d: Option<f64>,
    pub hedges_g: Option<f64>,
    pub effect_r: Option<f64>,
}

/// One-way ANOVA of k ≥ 2 groups, each of at least one value and at least
/// k + 1 values in all.
pub fn anova(groups: &[Vec<f64>]) -> Option<Anova> {
    let k = groups.len();
    let n: usize = groups.iter().map(Vec::len).sum();
    if k < 2 || n <= k || groups.iter().any(Vec::is_empty) {
        return None;
    }
    let all: Vec<f64> = groups.iter().flatten().copied().collect();
    let grand = mean(&all);
    let means: Vec<f64> = groups.iter().map(|g| mean(g)).collect();
    let ssb: f64 = groups.iter().zip(&means).map(|(g, m)| g.len() as f64 * (m - grand).powi(2)).sum();
    let ssw: f64 = groups.iter().zip(&means).map(|(g, m)| g.iter().map(|v| (v - m).powi(2)).sum::<f64>()).sum();
    let (dfb, dfw) = ((k - 1) as f64, (n - k) as f64);
    let f = (ssb / dfb) / (ssw / dfw);
    let sds: Vec<f64> = groups.iter().map(|g| if g.len() > 1 { sd(g) } else { f64::NAN }).collect();
    let ns: Vec<usize> = groups.iter().map(Vec::len).collect();
    let (mut cohen_d, mut hedges_g, mut effect_r) = (None, None, None);
    if k == 2 && ns[0] > 1 && ns[1] > 1 {
        let (n1, n2) = (ns[0] as f64, ns[1] as f64);
        let pooled = (((n1 - 1.0) * sds[0].powi(2) + (n2 - 1.0) * sds[1].powi(2)) / (n1 + n2 - 2.0)).sqrt();
        let d = (means[0] - means[1]) / pooled;
        let t = d / (1.0 / n1 + 1.0 / n2).sqrt();
        cohen_d = Some(d);
        hedges_g = Some(d * (1.0 - 3.0 / (4.0 * (n1 + n2) - 9.0)));
        effect_r = Some(t / (t * t + n1 + n2 - 2.0).sqrt());
    }
    Some(Anova {
        f,
        df_between: dfb,
        df_within: dfw,
        p: f_upper(f, dfb, dfw),
        eta2: ssb / (ssb + ssw),
        means,
        sds,
        ns,
        cohen_d,
        hedges_g,
        effect_r,
    })
}

#[derive(Debug, Clone, PartialEq)]
pub struct Friedman {
    pub n_blocks: usize,
    pub chi2: f64,
    pub df: f64,
    pub p: f64,
    pub kendall_w: f64,
    pub mean_ranks: Vec<f64>,
}

/// Friedman's test on complete blocks (rows) × conditions (columns), ranks
/// within each block with ties averaged and the tie-corrected statistic;
/// Kendall's W = χ²/(n(k − 1)).
pub fn friedman(blocks: &[Vec<f64>]) -> Option<Friedman> {
    let n = blocks.len();
    let k = blocks.first()?.len();
    if n < 2 || k < 2 || blocks.iter().any(|b| b.len() != k) {
        return None;
    }
    let mut rank_sums = vec![0.0; k];
    let mut ties = 0.0;
    for b in blocks {
        for (j, r) in ranks(b).iter().enumerate() {
            rank_sums[j] += r;
        }
        ties += tie_sum(b);
    }
    let (nf, kf) = (n as f64, k as f64);
    let ssr: f64 = rank_sums.iter().map(|r| r * r).sum();
    let raw = 12.0 / (nf * kf * (kf + 1.0)) * ssr - 3.0 * nf * (kf + 1.0);
    let correction = 1.0 - ties / (nf * kf * (kf * kf - 1.0));
    if correction <= 0.0 {
        return None;
    }
    let chi2 = raw / correction;
    let df = kf - 1.0;
    Some(Friedman {
        n_blocks: n,
        chi2,
        df,
        p: chi2_upper(chi2, df),
        kendall_w: chi2 / (nf * df),
        mean_ranks: rank_sums.iter().map(|r| r / nf).collect(),
    })
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WilcoxonMethod {
    Exact,
    Normal,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wilcoxon {
    /// Pairs with a non-zero difference.
    pub n: usize,
    /// min(W₊, W₋).
    pub statistic: f64,
    pub p: f64,
    pub method: WilcoxonMethod,
}

/// The exact null distribution of W₊ for n untied ranks: P(T = s) for
/// s = 0 … n(n+1)/2, by counting subsets of 1..n by their sum.
fn signed_rank_pmf(n: usize) -> Vec<f64> {
    let max = n * (n + 1) / 2;
    let mut counts = vec![0.0f64; max + 1];
    counts[0] = 1.0;
    for r in 1..=n {
        for s in (r..=max).rev() {
            counts[s] += counts[s - r];
        }
    }
    let total = 2f64.powi(n as i32);
    counts.iter().map(|c| c / total).collect()
}

/// Wilcoxon signed-rank test of paired samples, two-sided, as SciPy 1.14's
/// defaults: zero differences dropped before ranking (|d| ranked with ties
/// averaged); the exact null distribution of W₊ when there are at most 50
/// pairs and no zero difference — with tied ranks too, taking
/// P = min(1, 2·min(P(T ≥ ⌊W₊⌋), P(T ≤ ⌈W₊⌉))) — else the normal
/// approximation with the tie-corrected variance
/// n(n+1)(2n+1)/24 − Σ(t³ − t)/48 and no continuity correction.
pub fn wilcoxon(x: &[f64], y: &[f64]) -> Option<Wilcoxon> {
    if x.len() != y.len() {
        return None;
    }
    let diffs: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).collect();
    let had_zero = diffs.contains(&0.0);
    let pairs = diffs.len();
    let d: Vec<f64> = diffs.into_iter().filter(|d| *d != 0.0).collect();
    let n = d.len();
    if n == 0 {
        return None;
    }
    let abs: Vec<f64> = d.iter().map(|v| v.abs()).collect();
    let r = ranks(&abs);
    let w_plus: f64 = d.iter().zip(&r).filter(|(v, _)| **v > 0.0).map(|(_, r)| r).sum();
    let total = (n * (n + 1)) as f64 / 2.0;
    let t = w_plus.min(total - w_plus);
    if pairs <= 50 && !had_zero {
        let pmf = signed_rank_pmf(n);
        let (lo, hi) = (w_plus.floor() as usize, w_plus.ceil() as usize);
        let sf: f64 = pmf[lo..].iter().sum();
        let cdf: f64 = pmf[..=hi].iter().sum();
        return Some(Wilcoxon { n, statistic: t, p: (2.0 * sf.min(cdf)).min(1.0), method: WilcoxonMethod::Exact });
    }
    let nf = n as f64;
    let mean = nf * (nf + 1.0) / 4.0;
    let var = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - tie_sum(&abs) / 48.0;
    let z = (w_plus - mean) / var.sqrt();
    Some(Wilcoxon { n, statistic: t, p: (2.0 * normal_upper(z.abs())).min(1.0), method: WilcoxonMethod::Normal })
}

/// Holm's step-down adjusted P-values (capped at 1), in the input order.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut idx: Vec<usize> = (0..m).collect();
    idx.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut out = vec![0.0; m];
    let mut running: f64 = 0.0;
    for (rank, &i) in idx.iter().enumerate() {
        running = running.max(((m - rank) as f64 * p[i]).min(1.0));
        out[i] = running;
    }
    out
}

/// Bonferroni-adjusted P-values (capped at 1).
pub fn bonferroni(p: &[f64]) -> Vec<f64> {
    p.iter().map(|v| (v * p.len() as f64).min(1.0)).collect()
}

/// SPSS's skewness G1 and excess kurtosis G2 (bias-corrected), n ≥ 3 / 4.
pub fn skewness_kurtosis(x: &[f64]) -> (Option<f64>, Option<f64>) {
    let n = x.len() as f64;
    let m = mean(x);
    let m2 = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n;
    let m3 = x.iter().map(|v| (v - m).powi(3)).sum::<f64>() / n;
    let m4 = x.iter().map(|v| (v - m).powi(4)).sum::<f64>() / n;
    if m2 == 0.0 {
        return (None, None);
    }
    let g1 = m3 / m2.powf(1.5);
    let g2 = m4 / (m2 * m2) - 3.0;
    let skew = (n >= 3.0).then(|| (n * (n - 1.0)).sqrt() / (n - 2.0) * g1);
    let kurt = (n >= 4.0).then(|| ((n + 1.0) * g2 + 6.0) * (n - 1.0) / ((n - 2.0) * (n - 3.0)));
    (skew, kurt)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranks_average_ties() {
        assert_eq!(ranks(&[3.0, 1.0, 3.0, 2.0]), vec![3.5, 1.0, 3.5, 2.0]);
    }

    #[test]
    fn exact_signed_rank_small() {
        // n = 5, T = 0: P = 2/32 two-sided.
        let w = wilcoxon(&[1.0, 2.0, 3.0, 4.0, 5.0], &[0.0; 5]).unwrap();
        assert_eq!(w.method, WilcoxonMethod::Exact);
        assert!((w.p - 2.0 / 32.0).abs() < 1e-15 && w.statistic == 0.0);
    }
}
