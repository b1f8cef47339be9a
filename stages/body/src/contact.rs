//! Foot–ground contact: point elements against the ground plane z = 0 with
//! a nonlinear viscoelastic normal force (Hunt & Crossley 1975) and
//! regularised Coulomb friction.
//!
//! For penetration δ = −z > 0 and its rate δ̇ = −ż:
//! F_n = max(0, k·δⁿ·(1 + c·δ̇)), and the tangential force opposes the
//! sliding velocity v_t: F_t = −μ·F_n·v_t/√(|v_t|² + v_ε²), so |F_t| ≤ μ·F_n
//! always, with full Coulomb friction once sliding exceeds v_ε.

use serde::Deserialize;

use crate::spatial::V3;

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactParameters {
    /// Stiffness k (N/mⁿ).
    pub stiffness: f64,
    /// Exponent n (1.5 for Hertzian contact).
    pub exponent: f64,
    /// Hunt–Crossley damping c (s/m).
    pub damping: f64,
    /// Friction coefficient μ.
    pub friction: f64,
    /// Regularisation velocity v_ε (m/s).
    pub slip_velocity: f64,
}

impl Default for ContactParameters {
    /// Per element: k = 1e5 N/m^1.5, so an 80 kg body standing on half of
    /// the 91 elements sinks ≈ 3 mm (a shoe sole's compression), Hunt–Crossley
    /// c = 1 s/m, μ = 0.8, v_ε = 10 cm/s. Scenario parameters may override.
    ///
    /// v_ε is set by the step, not by taste: the linearly implicit step
    /// linearises friction about the step's start, which holds only while a
    /// step changes the sliding velocity by less than about v_ε. A landing's
    /// impact accelerations (~200 m/s²) change it by ~10 cm/s in a 0.5 ms
    /// step; with v_ε = 1 cm/s the stick–slip linearisation chattered with
    /// period two and held friction at its Coulomb bound (lateral forces of
    /// 2.5 body weights where 0.1 ms steps gave 0.1). The price is creep:
    /// a shear of 10 % of μF_n slides at ~1 cm/s.
    fn default() -> Self {
        ContactParameters { stiffness: 1.0e5, exponent: 1.5, damping: 1.0, friction: 0.8, slip_velocity: 0.1 }
    }
}

/// The ground's force on a point at world position `p` moving at `v`.
pub fn ground_force(c: &ContactParameters, p: &V3, v: &V3) -> V3 {
    let depth = -p.z;
    if depth <= 0.0 {
        return V3::zeros();
    }
    let rate = -v.z;
    let fn_ = (c.stiffness * powers(depth, c.exponent).0 * (1.0 + c.damping * rate)).max(0.0);
    let vt = V3::new(v.x, v.y, 0.0);
    let ft = -vt * (c.friction * fn_ / (vt.norm_squared() + c.slip_velocity * c.slip_velocity).sqrt());
    V3::new(ft.x, ft.y, fn_)
}

/// δⁿ and δⁿ⁻¹, with Hertz's n = 1.5 by a square root instead of `powf`.
fn powers(depth: f64, n: f64) -> (f64, f64) {
    if n == 1.5 {
        let r = depth.sqrt();
        (depth * r, r)
    } else {
        let p = depth.powf(n - 1.0);
        (p * depth, p)
    }
}

/// Static penetration of a rigid body of weight W on N elements.
pub fn static_penetration(c: &ContactParameters, weight_n: f64, elements: usize) -> f64 {
    (weight_n / (elements as f64 * c.stiffness)).powf(1.0 / c.exponent)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn friction_is_bounded_and_normal_force_is_nonnegative() {
        let c = ContactParameters::default();
        for (z, vz, vx) in [(-0.002, -1.0, 3.0), (-0.001, 0.5, -0.001), (-0.003, 0.0, 0.0), (0.01, -1.0, 1.0), (-0.002, 5000.0, 1.0)] {
            let f = ground_force(&c, &V3::new(0.0, 0.0, z), &V3::new(vx, 0.2, vz));
            let ft = (f.x * f.x + f.y * f.y).sqrt();
            assert!(f.z >= 0.0 && ft <= c.friction * f.z * (1.0 + 1e-12), "{f:?}");
        }
        // Penetrating faster gives more force; separating fast gives none.
        let slow = ground_force(&c, &V3::new(0.0, 0.0, -0.002), &V3::zeros()).z;
        let fast = ground_force(&c, &V3::new(0.0, 0.0, -0.002), &V3::new(0.0, 0.0, -1.0)).z;
        assert!(fast > slow && ground_force(&c, &V3::new(0.0, 0.0, -0.002), &V3::new(0.0, 0.0, 2.0)).z == 0.0);
    }
}

/// [`ground_force`] and its derivatives with respect to the point's world
/// position and velocity (∂F/∂p, ∂F/∂v), for linearly implicit steps.
pub fn ground_force_jacobians(c: &ContactParameters, p: &V3, v: &V3) -> (V3, crate::spatial::M3, crate::spatial::M3) {
    use crate::spatial::M3;
    let zero = (V3::zeros(), M3::zeros(), M3::zeros());
    let depth = -p.z;
    if depth <= 0.0 {
        return zero;
    }
    let rate = -v.z;
    let s = 1.0 + c.damping * rate;
    let (dn, dn1) = powers(depth, c.exponent);
    let kd = c.stiffness * dn;
    let fn_ = kd * s;
    if fn_ <= 0.0 {
        return zero;
    }
    // ∂Fn/∂z and ∂Fn/∂ż (δ = −z, δ̇ = −ż).
    let dfn_dz = -c.stiffness * c.exponent * dn1 * s;
    let dfn_dvz = -kd * c.damping;
    let (vx, vy) = (v.x, v.y);
    let w = (vx * vx + vy * vy + c.slip_velocity * c.slip_velocity).sqrt();
    let (ux, uy) = (vx / w, vy / w);
    let f = V3::new(-c.friction * fn_ * ux, -c.friction * fn_ * uy, fn_);
    let mut dp = M3::zeros();
    dp[(0, 2)] = -c.friction * ux * dfn_dz;
    dp[(1, 2)] = -c.friction * uy * dfn_dz;
    dp[(2, 2)] = dfn_dz;
    let mut dv = M3::zeros();
    let g = -c.friction * fn_ / w;
    dv[(0, 0)] = g * (1.0 - ux * ux);
    dv[(0, 1)] = -g * ux * uy;
    dv[(1, 0)] = -g * ux * uy;
    dv[(1, 1)] = g * (1.0 - uy * uy);
    dv[(0, 2)] = -c.friction * ux * dfn_dvz;
    dv[(1, 2)] = -c.friction * uy * dfn_dvz;
    dv[(2, 2)] = dfn_dvz;
    (f, dp, dv)
}

#[cfg(test)]
mod jacobian_tests {
    use super::*;

    #[test]
    fn contact_jacobians_match_finite_differences() {
        let c = ContactParameters::default();
        let (p, v) = (V3::new(0.01, -0.02, -0.003), V3::new(0.05, -0.02, -0.4));
        let (f, dp, dv) = ground_force_jacobians(&c, &p, &v);
        assert!((f - ground_force(&c, &p, &v)).norm() < 1e-9 * f.norm());
        let h = 1e-8;
        for k in 0..3 {
            let mut e = V3::zeros();
            e[k] = h;
            let fd_p = (ground_force(&c, &(p + e), &v) - ground_force(&c, &(p - e), &v)) / (2.0 * h);
            let fd_v = (ground_force(&c, &p, &(v + e)) - ground_force(&c, &p, &(v - e))) / (2.0 * h);
            assert!((fd_p - dp.column(k)).norm() < 1e-5 * dp.norm().max(1.0), "∂F/∂p col {k}: {fd_p:?} vs {:?}", dp.column(k));
            assert!((fd_v - dv.column(k)).norm() < 1e-5 * dv.norm().max(1.0), "∂F/∂v col {k}");
        }
    }
}
