//! Tail probabilities from the incomplete beta and gamma functions (statrs),
//! computed as upper tails directly so small P-values keep their relative
//! precision (1 − CDF would lose them below ~1e-16). The normal tail uses
//! libm's `erfc` (musl's, accurate to an ulp): statrs 0.18's `erfc` is off by
//! up to ~1e-10 relative (4.5e-11 at z = 1.96), too coarse for P-values
//! checked against SciPy to 1e-8 after further arithmetic.

use statrs::function::beta::beta_reg;
use statrs::function::gamma::gamma_ur;

/// Two-sided P of Student's t with `df` degrees of freedom:
/// I_{df/(df+t²)}(df/2, 1/2).
pub fn t_two_sided(t: f64, df: f64) -> f64 {
    if !t.is_finite() {
        return if t.is_nan() { f64::NAN } else { 0.0 };
    }
    beta_reg(df / 2.0, 0.5, df / (df + t * t))
}

/// Upper tail of F(d1, d2): I_{d2/(d2+d1·F)}(d2/2, d1/2).
pub fn f_upper(f: f64, d1: f64, d2: f64) -> f64 {
    if f.is_nan() {
        return f64::NAN;
    }
    if f <= 0.0 {
        return 1.0;
    }
    if f.is_infinite() {
        return 0.0;
    }
    beta_reg(d2 / 2.0, d1 / 2.0, d2 / (d2 + d1 * f))
}

/// Upper tail of χ²(k): Q(k/2, x/2).
pub fn chi2_upper(x: f64, k: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x <= 0.0 {
        return 1.0;
    }
    gamma_ur(k / 2.0, x / 2.0)
}

/// Upper tail of the standard normal, erfc(z/√2)/2.
pub fn normal_upper(z: f64) -> f64 {
    0.5 * libm::erfc(z / std::f64::consts::SQRT_2)
}

/// The standard normal quantile of 0.975 (two-sided 95 %).
pub const Z_975: f64 = 1.959_963_984_540_054;

#[cfg(test)]
mod tests {
    use super::*;

    /// Identities between the distributions (their values against SciPy
    /// are the reference tests' job): F(1, df) is t², χ²(1) is z², and the
    /// far tails keep their relative precision.
    #[test]
    fn identities() {
        for (t, df) in [(0.3, 3.0), (2.0, 10.0), (7.5, 40.0)] {
            assert!((f_upper(t * t, 1.0, df) - t_two_sided(t, df)).abs() < 1e-14 * t_two_sided(t, df).max(1e-300));
        }
        for z in [0.1, Z_975, 3.0, 10.0, 20.0] {
            let (c, n) = (chi2_upper(z * z, 1.0), 2.0 * normal_upper(z));
            assert!((c / n - 1.0).abs() < 1e-12, "z {z}: χ² {c:e} vs normal {n:e}");
        }
        assert_eq!(normal_upper(0.0), 0.5);
        assert_eq!((t_two_sided(0.0, 5.0), f_upper(0.0, 2.0, 5.0), chi2_upper(0.0, 3.0)), (1.0, 1.0, 1.0));
    }
}
