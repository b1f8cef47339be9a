//! The ACL's nonlinear, strain-rate-dependent constitutive law (Xu et al. 2024,
//! eq. 13; De Vita & Slaughter 2006): collagen fibres straighten one by one,
//! their straightening strains Weibull-distributed, and each straight fibre
//! is a spring K in parallel with a dashpot η:
//!
//! σ(ε, ε̇) = ∫₀^ε f_W(s) [K(ε − s) + η ε̇] ds   (ε > 0; σ = 0 for ε ≤ 0)
//!
//! with the Weibull density f_W(s) = α β^{−α} s^{α−1} e^{−(s/β)^α} and its
//! distribution function F_W(s) = 1 − e^{−(s/β)^α}.
//!
//! **Closed form.** The viscous part is η ε̇ ∫₀^ε f_W = η ε̇ F_W(ε). The
//! elastic part, by parts (u = ε − s, dv = f_W ds):
//! ∫₀^ε f_W(s)(ε − s) ds = [F_W(s)(ε − s)]₀^ε + ∫₀^ε F_W(s) ds = ∫₀^ε F_W(s) ds.
//! With x = (ε/β)^α and the substitution u = (s/β)^α (s = β u^{1/α},
//! ds = (β/α) u^{1/α−1} du):
//! ∫₀^ε e^{−(s/β)^α} ds = (β/α) γ(1/α, x), γ the lower incomplete gamma
//! function, so
//!
//! **σ = K [ε − β Γ(1 + 1/α) P(1/α, x)] + η ε̇ (1 − e^{−x})**,
//!
//! P = γ/Γ the regularised lower incomplete gamma (statrs). For small x the
//! bracket is the difference of two nearly equal numbers, so there (x ≤ 4)
//! the same integral is summed from the exponential series instead:
//! ∫₀^ε F_W = ε Σ_{n≥1} (−1)^{n+1} xⁿ / (n! (nα + 1)), exact term by term
//! and well conditioned while x is small. `1 − e^{−x}` is `−expm1(−x)`.
//!
//! A ligament cannot push: when fast shortening (ε̇ < 0) would make the sum
//! negative, σ is 0.
//!
//! **Magnitudes.** With Xu et al. 2024's literal constants (K = 70 MPa,
//! η = 20 MPa·s, α = 4.5, β = 0.3) and A = 20.7 mm², σ·A at 10 % strain and
//! no strain rate is 0.19 N — the fibres have barely begun to straighten —
//! while the study reports peak ACL forces near 1200 N. The study scales the
//! law so the bundle reaches its maximum isometric force at a reference
//! strain (15 %); [`Scaling`] offers both.

use serde::Serialize;

/// Material constants of eq. 13.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Law {
    pub k_pa: f64,
    pub eta_pa_s: f64,
    pub alpha: f64,
    pub beta: f64,
}

impl Default for Law {
    /// Xu et al. 2024's values.
    fn default() -> Self {
        Law { k_pa: 70e6, eta_pa_s: 20e6, alpha: 4.5, beta: 0.3 }
    }
}

impl Law {
    /// Weibull distribution function F_W(ε): the fraction of fibres straight.
    pub fn recruited(&self, strain: f64) -> f64 {
        if strain <= 0.0 {
            return 0.0;
        }
        -(-(strain / self.beta).powf(self.alpha)).exp_m1()
    }

    /// ∫₀^ε F_W(s) ds (see the module doc).
    pub fn integrated_recruitment(&self, strain: f64) -> f64 {
        if strain <= 0.0 {
            return 0.0;
        }
        let x = (strain / self.beta).powf(self.alpha);
        if x <= 4.0 {
            let (mut sum, mut term) = (0.0, 1.0);
            for n in 1..200 {
                term *= x / n as f64; // xⁿ/n!
                let add = term / (n as f64 * self.alpha + 1.0);
                sum += if n % 2 == 1 { add } else { -add };
                if add < 1e-18 * sum.abs() {
                    break;
                }
            }
            strain * sum
        } else {
            let a = 1.0 / self.alpha;
            strain - self.beta * statrs::function::gamma::gamma(1.0 + a) * statrs::function::gamma::gamma_lr(a, x)
        }
    }

    /// Nominal stress σ(ε, ε̇) in Pa: eq. 13 in closed form.
    pub fn stress(&self, strain: f64, strain_rate: f64) -> f64 {
        if strain <= 0.0 {
            return 0.0;
        }
        let s = self.k_pa * self.integrated_recruitment(strain) + self.eta_pa_s * strain_rate * self.recruited(strain);
        s.max(0.0)
    }

    /// The elastic (K) and viscous (η ε̇) parts of σ, unclamped.
    pub fn parts(&self, strain: f64, strain_rate: f64) -> (f64, f64) {
        if strain <= 0.0 {
            return (0.0, 0.0);
        }
        (self.k_pa * self.integrated_recruitment(strain), self.eta_pa_s * strain_rate * self.recruited(strain))
    }
}

/// One ACL bundle's mechanical parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BundleParameters {
    pub name: &'static str,
    /// Mean physiological cross-section (m²).
    pub area_m2: f64,
    /// Maximum isometric force (N).
    pub max_isometric_n: f64,
    /// Xu et al. 2024's rest length (m).
    pub seed_rest_length_m: f64,
}

/// Xu et al. 2024: anteromedial bundle, 20.7 mm², 1500 N, rest length 30 mm.
pub const ANTEROMEDIAL: BundleParameters =
    BundleParameters { name: "am", area_m2: 20.7e-6, max_isometric_n: 1500.0, seed_rest_length_m: 0.030 };
/// Xu et al. 2024: posterolateral bundle, 19.3 mm², 1600 N, rest length 23.36 mm.
pub const POSTEROLATERAL: BundleParameters =
    BundleParameters { name: "pl", area_m2: 19.3e-6, max_isometric_n: 1600.0, seed_rest_length_m: 0.02336 };

/// How stress becomes force.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "scaling", rename_all = "snake_case")]
pub enum Scaling {
    /// F = σ·A with the literal constants.
    Absolute,
    /// F = F_max · σ(ε, ε̇) / σ(ε_ref, ε̇_ref): the bundle carries its
    /// maximum isometric force at the reference strain and rate (Xu et al. 2024:
    /// 15 %).
    MaxIsometricAtReferenceStrain { reference_strain: f64, reference_strain_rate_per_s: f64 },
}

impl Scaling {
    pub fn name(&self) -> &'static str {
        match self {
            Scaling::Absolute => "absolute",
            Scaling::MaxIsometricAtReferenceStrain { .. } => "max_isometric_at_reference_strain",
        }
    }
}

/// A bundle's force (N) at a strain and strain rate.
pub fn force(law: &Law, bundle: &BundleParameters, scaling: &Scaling, strain: f64, strain_rate: f64) -> f64 {
    match *scaling {
        Scaling::Absolute => law.stress(strain, strain_rate) * bundle.area_m2,
        Scaling::MaxIsometricAtReferenceStrain { reference_strain, reference_strain_rate_per_s } => {
            bundle.max_isometric_n * law.stress(strain, strain_rate) / law.stress(reference_strain, reference_strain_rate_per_s)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Adaptive Simpson quadrature of eq. 13's integrand itself.
    fn quadrature(law: &Law, e: f64, rate: f64) -> f64 {
        let f = |s: f64| {
            if s <= 0.0 {
                return 0.0;
            }
            law.alpha
                * law.beta.powf(-law.alpha)
                * s.powf(law.alpha - 1.0)
                * (-(s / law.beta).powf(law.alpha)).exp()
                * (law.k_pa * (e - s) + law.eta_pa_s * rate)
        };
        #[allow(clippy::too_many_arguments)] // the adaptive Simpson recursion carries its interval's values
        fn simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, fa: f64, fm: f64, fb: f64, whole: f64, tol: f64, depth: u32) -> f64 {
            let m = (a + b) / 2.0;
            let (lm, rm) = ((a + m) / 2.0, (m + b) / 2.0);
            let (flm, frm) = (f(lm), f(rm));
            let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
            let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
            if depth == 0 || (left + right - whole).abs() <= 15.0 * tol {
                return left + right + (left + right - whole) / 15.0;
            }
            simpson(f, a, m, fa, flm, fm, left, tol / 2.0, depth - 1) + simpson(f, m, b, fm, frm, fb, right, tol / 2.0, depth - 1)
        }
        let (fa, fm, fb) = (f(0.0), f(e / 2.0), f(e));
        let whole = e / 6.0 * (fa + 4.0 * fm + fb);
        let scale = law.k_pa * e + law.eta_pa_s * rate;
        simpson(&f, 0.0, e, fa, fm, fb, whole, 1e-15 * scale.max(1.0), 50)
    }

    #[test]
    fn closed_form_matches_quadrature_of_eq_13() {
        let law = Law::default();
        let mut worst: f64 = 0.0;
        for i in 1..=50 {
            let e = 0.01 * i as f64;
            for rate in [0.0, 0.5, 1.0, 5.0, 10.0, 25.0, 50.0] {
                let (c, q) = (law.stress(e, rate), quadrature(&law, e, rate));
                let rel = (c - q).abs() / q;
                worst = worst.max(rel);
                assert!(rel <= 1e-8, "ε {e} ε̇ {rate}: closed {c} vs quadrature {q} ({rel:e})");
            }
        }
        eprintln!("closed form vs adaptive Simpson: worst relative difference {worst:.1e}");
    }

    #[test]
    fn zero_continuous_and_monotone() {
        let law = Law::default();
        assert_eq!(law.stress(0.0, 10.0), 0.0);
        assert_eq!(law.stress(-0.05, 10.0), 0.0);
        // Continuous at 0: tiny strains give tiny stresses.
        assert!(law.stress(1e-9, 50.0) < 1e-20 && law.stress(1e-9, 50.0) >= 0.0);
        // Either side of the series/gamma switch (x = 4) agrees.
        let e4 = law.beta * 4f64.powf(1.0 / law.alpha);
        let (below, above) = (law.integrated_recruitment(e4 * (1.0 - 1e-12)), law.integrated_recruitment(e4 * (1.0 + 1e-12)));
        assert!((below - above).abs() / below < 1e-10, "{below} vs {above}");
        let mut prev = 0.0;
        for i in 1..=500 {
            let e = 0.001 * i as f64;
            let s = law.stress(e, 0.0);
            assert!(s > prev, "not increasing in strain at {e}");
            prev = s;
            let mut prev_r = s;
            for rate in [1.0, 5.0, 20.0, 50.0] {
                let sr = law.stress(e, rate);
                assert!(sr > prev_r, "not increasing in rate at {e}, {rate}");
                prev_r = sr;
            }
        }
    }

    #[test]
    fn magnitudes_and_scaling() {
        let law = Law::default();
        let absolute = force(&law, &ANTEROMEDIAL, &Scaling::Absolute, 0.10, 0.0);
        assert!(absolute > 0.1 && absolute < 0.3, "{absolute}");
        let scaled = Scaling::MaxIsometricAtReferenceStrain { reference_strain: 0.15, reference_strain_rate_per_s: 0.0 };
        for b in [ANTEROMEDIAL, POSTEROLATERAL] {
            assert!((force(&law, &b, &scaled, 0.15, 0.0) - b.max_isometric_n).abs() < 1e-9);
            assert!(force(&law, &b, &scaled, 0.10, 0.0) < b.max_isometric_n);
        }
        // Fast shortening cannot make the ligament push.
        assert_eq!(law.stress(0.05, -1e6), 0.0);
    }
}
