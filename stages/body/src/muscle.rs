//! Three-element Hill muscles: a contractile element (active force–length
//! and force–velocity), a parallel elastic element, and a series-elastic
//! tendon (compliant, or rigid as an option), with first-order activation
//! dynamics and piecewise-linear stimulation.
//!
//! Constants are Gait2392's Thelen2003Muscle properties (the same for all
//! its muscles: `data/muscles/gait2392_right_leg_muscles.csv`). Curves, with
//! l̃ = l_M/l_M0 and ṽ = v_M/(v_max·l_M0) (shortening < 0):
//! * active force–length (Thelen 2003): f_L = exp(−(l̃ − 1)²/γ), γ = 0.5;
//! * passive (Thelen 2003): f_PE = (exp(k_PE(l̃ − 1)/ε₀) − 1)/(exp(k_PE) − 1)
//!   for l̃ > 1, else 0; k_PE = 4, ε₀ = 0.6;
//! * force–velocity: Hill's hyperbola when shortening,
//!   f_V = (1 + ṽ)/(1 − ṽ/A_f) (A_f = 0.3, f_V(−1) = 0), and when
//!   lengthening f_V = F_len − (F_len − 1)·c/(c + ṽ) with c = (F_len − 1)/
//!   (1 + 1/A_f) so value and slope are continuous at ṽ = 0 (F_len = 1.8);
//! * tendon (Thelen 2003): strain ε = (l_T − l_Ts)/l_Ts, f_T = 0 for ε ≤ 0,
//!   F_toe·(exp(k_toe·ε/ε_toe) − 1)/(exp(k_toe) − 1) up to ε_toe = 0.609·ε₀T,
//!   then linear k_lin(ε − ε_toe) + F_toe, F_toe = 0.33, k_toe = 3,
//!   k_lin = 1.712/ε₀T, ε₀T = 0.033 (strain at F_max);
//! * pennation at constant thickness: l_M sin α = l_M0 sin α₀.
//!
//! Contraction dynamics (compliant tendon): the state is the fibre length;
//! the tendon force F_T(l_MT − l_M cos α) balances the fibre force along the
//! tendon, (a·f_L·f_V + f_PE + β ṽ)·F₀·cos α, solved for ṽ (β = 0.1, a small
//! fibre damping that keeps the equilibrium solvable at zero activation, as
//! Millard et al. 2013's damped model does). With a rigid tendon, l_M follows
//! from l_MT and the force is the fibre's at that length and velocity.
//!
//! Activation (Thelen 2003 / Winters 1995): ȧ = (u − a)/τ, τ = τ_a(0.5 + 1.5a)
//! when u > a, τ_d/(0.5 + 1.5a) otherwise (τ_a = 10 ms, τ_d = 40 ms).

use serde::Deserialize;

/// A musculotendon unit's parameters (SI; v_max in optimal fibre lengths
/// per second).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct MuscleParameters {
    pub name: String,
    pub max_isometric_force_n: f64,
    pub optimal_fiber_length_m: f64,
    pub tendon_slack_length_m: f64,
    pub pennation_angle_rad: f64,
    pub max_contraction_velocity: f64,
}

pub const GAMMA: f64 = 0.5;
pub const K_PE: f64 = 4.0;
pub const EPS0_M: f64 = 0.6;
pub const A_F: f64 = 0.3;
pub const F_LEN: f64 = 1.8;
pub const EPS0_T: f64 = 0.033;
pub const DAMPING: f64 = 0.1;
pub const TAU_ACT: f64 = 0.01;
pub const TAU_DEACT: f64 = 0.04;
/// The lowest activation (as OpenSim's Thelen model clamps it).
pub const MIN_ACTIVATION: f64 = 0.01;

pub fn active_force_length(l: f64) -> f64 {
    (-(l - 1.0).powi(2) / GAMMA).exp()
}

pub fn passive_force_length(l: f64) -> f64 {
    if l <= 1.0 { 0.0 } else { ((K_PE * (l - 1.0) / EPS0_M).exp() - 1.0) / (K_PE.exp() - 1.0) }
}

fn lengthening_c() -> f64 {
    (F_LEN - 1.0) / (1.0 + 1.0 / A_F)
}

/// Force–velocity multiplier; ṽ < −1 gives 0.
pub fn force_velocity(v: f64) -> f64 {
    if v <= -1.0 {
        0.0
    } else if v <= 0.0 {
        (1.0 + v) / (1.0 - v / A_F)
    } else {
        let c = lengthening_c();
        F_LEN - (F_LEN - 1.0) * c / (c + v)
    }
}

/// ṽ for a force–velocity multiplier f ∈ [0, F_len).
pub fn inverse_force_velocity(f: f64) -> f64 {
    if f <= 0.0 {
        -1.0
    } else if f <= 1.0 {
        // f(1 − v/A) = 1 + v  ⇒  v = (f − 1)/(1 + f/A)
        (f - 1.0) / (1.0 + f / A_F)
    } else {
        let c = lengthening_c();
        let f = f.min(F_LEN - 1e-9);
        c * (F_LEN - 1.0) / (F_LEN - f) - c
    }
}

pub fn tendon_force_length(strain: f64) -> f64 {
    if strain <= 0.0 {
        return 0.0;
    }
    let (f_toe, k_toe): (f64, f64) = (0.33, 3.0);
    let eps_toe = 0.609 * EPS0_T;
    let k_lin = 1.712 / EPS0_T;
    if strain <= eps_toe {
        f_toe / (k_toe.exp() - 1.0) * ((k_toe * strain / eps_toe).exp() - 1.0)
    } else {
        k_lin * (strain - eps_toe) + f_toe
    }
}

/// Activation rate ȧ for excitation u and activation a.
pub fn activation_rate(u: f64, a: f64) -> f64 {
    let u = u.clamp(MIN_ACTIVATION, 1.0);
    (u - a) / activation_time_constant(u, a)
}

/// The time constant τ of [`activation_rate`] (s); −1/τ approximates
/// ∂ȧ/∂a for linearly implicit steps.
pub fn activation_time_constant(u: f64, a: f64) -> f64 {
    if u.clamp(MIN_ACTIVATION, 1.0) > a { TAU_ACT * (0.5 + 1.5 * a) } else { TAU_DEACT / (0.5 + 1.5 * a) }
}

/// Piecewise-linear stimulation through nodes (times ascending), held
/// constant outside them, clamped to [0, 1].
pub fn stimulation(times_s: &[f64], values: &[f64], t: f64) -> f64 {
    let k = times_s.partition_point(|x| *x <= t);
    let v = if k == 0 {
        values[0]
    } else if k >= times_s.len() {
        values[values.len() - 1]
    } else {
        let (t0, t1) = (times_s[k - 1], times_s[k]);
        values[k - 1] + (values[k] - values[k - 1]) * (t - t0) / (t1 - t0)
    };
    v.clamp(0.0, 1.0)
}

/// Pennation angle at a fibre length (constant thickness).
pub fn pennation(p: &MuscleParameters, l_m: f64) -> f64 {
    let h = p.optimal_fiber_length_m * p.pennation_angle_rad.sin();
    (h / l_m.max(h + 1e-9)).clamp(0.0, 0.9999).asin()
}

/// The fibre-length rate and tendon force of a compliant-tendon muscle at
/// musculotendon length `l_mt`, fibre length `l_m` and activation `a`.
pub fn contraction(p: &MuscleParameters, l_mt: f64, l_m: f64, a: f64) -> (f64, f64) {
    let (v, f, _) = contraction_with_slope(p, l_mt, l_m, a);
    (v, f)
}

/// The derivatives of a compliant muscle's fibre velocity (s⁻¹).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FibreSlopes {
    /// ∂v_M/∂l_M: negative where the tendon pulls the fibre back towards
    /// equilibrium.
    pub fibre: f64,
    /// ∂v_M/∂l_MT.
    pub musculotendon: f64,
}

/// [`contraction`] and the fibre velocity's derivatives, from the implicit
/// function G(ṽ, l_M, l_MT) = a·f_L·f_V(ṽ) + βṽ − (f_T/cos α − f_PE) = 0:
/// ∂ṽ/∂x = −G_x/G_ṽ. Linearly implicit steps use them to take the stiff
/// fibre dynamics implicitly.
pub fn contraction_with_slope(p: &MuscleParameters, l_mt: f64, l_m: f64, a: f64) -> (f64, f64, FibreSlopes) {
    let l0 = p.optimal_fiber_length_m;
    let h = l0 * p.pennation_angle_rad.sin();
    // cos α = √(1 − sin²α) without the inverse sine ([`pennation`]'s clamp).
    let sin_a = (h / l_m.max(h + 1e-9)).clamp(0.0, 0.9999);
    let cos_a = (1.0 - sin_a * sin_a).sqrt();
    let l_ts = p.tendon_slack_length_m;
    let l_t = l_mt - l_m * cos_a;
    let strain = (l_t - l_ts) / l_ts;
    let f_t = tendon_force_length(strain);
    let l_norm = l_m / l0;
    let (fl, fpe) = (active_force_length(l_norm), passive_force_length(l_norm));
    let target = f_t / cos_a - fpe;
    let a = a.max(MIN_ACTIVATION);
    // f_T = (a·fl·fv + fpe + β ṽ)·cos α  →  solve for ṽ by Newton on the
    // monotone g(ṽ) = a·fl·f_V(ṽ) + β ṽ − (f_T/cos α − fpe).
    let v = solve_velocity(a * fl, target);
    // d(l_M cos α)/dl_M = 1/cos α and d(1/cos α)/dl_M = −h²/(l_M² − h²)^{3/2}
    // (constant thickness), so with l_T = l_MT − l_M cos α:
    let width2 = (l_m * l_m - h * h).max(1e-12);
    let d_inv_cos = -h * h / (width2 * width2.sqrt());
    let stiffness = tendon_stiffness(strain) / l_ts;
    let d_ft = -stiffness / cos_a;
    let d_target = d_ft / cos_a + f_t * d_inv_cos - passive_stiffness(l_norm) / l0;
    let d_fl = -2.0 * (l_norm - 1.0) / GAMMA * fl / l0;
    let g_l = a * d_fl * force_velocity(v) - d_target;
    let g_v = a * fl * force_velocity_slope(v) + DAMPING;
    let scale = p.max_contraction_velocity * l0;
    let g_mt = -stiffness / cos_a;
    (v * scale, f_t * p.max_isometric_force_n, FibreSlopes { fibre: -g_l / g_v * scale, musculotendon: -g_mt / g_v * scale })
}

/// d f_T / dε.
fn tendon_stiffness(strain: f64) -> f64 {
    if strain <= 0.0 {
        return 0.0;
    }
    let (f_toe, k_toe): (f64, f64) = (0.33, 3.0);
    let eps_toe = 0.609 * EPS0_T;
    if strain <= eps_toe { f_toe / (k_toe.exp() - 1.0) * (k_toe / eps_toe) * (k_toe * strain / eps_toe).exp() } else { 1.712 / EPS0_T }
}

/// d f_PE / dl̃.
fn passive_stiffness(l: f64) -> f64 {
    if l <= 1.0 { 0.0 } else { K_PE / EPS0_M * (K_PE * (l - 1.0) / EPS0_M).exp() / (K_PE.exp() - 1.0) }
}

/// d f_V / dṽ.
fn force_velocity_slope(v: f64) -> f64 {
    if v <= -1.0 {
        0.0
    } else if v <= 0.0 {
        let d = 1.0 - v / A_F;
        (d + (1.0 + v) / A_F) / (d * d)
    } else {
        let c = lengthening_c();
        (F_LEN - 1.0) * c / ((c + v) * (c + v))
    }
}

/// ṽ with af·f_V(ṽ) + β·ṽ = target: safeguarded Newton from the undamped
/// solution (g is increasing, so a bracket keeps every step inside).
fn solve_velocity(af: f64, target: f64) -> f64 {
    let g = |v: f64| af * force_velocity(v) + DAMPING * v - target;
    let (mut lo, mut hi) = (-40.0f64, 40.0f64);
    let mut v = if af > 1e-9 { inverse_force_velocity(target / af).clamp(-1.0, 20.0) } else { target / DAMPING };
    v = v.clamp(lo, hi);
    for _ in 0..60 {
        let gv = g(v);
        if gv.abs() < 1e-12 {
            break;
        }
        if gv > 0.0 {
            hi = v;
        } else {
            lo = v;
        }
        let step = gv / (af * force_velocity_slope(v) + DAMPING);
        let next = v - step;
        v = if next > lo && next < hi { next } else { 0.5 * (lo + hi) };
        if hi - lo < 1e-14 {
            break;
        }
    }
    v
}

/// Tendon force (N) with a rigid tendon, from musculotendon length and
/// lengthening velocity.
pub fn rigid_tendon_force(p: &MuscleParameters, l_mt: f64, v_mt: f64, a: f64) -> f64 {
    let h = p.optimal_fiber_length_m * p.pennation_angle_rad.sin();
    let along = (l_mt - p.tendon_slack_length_m).max(1e-6);
    let l_m = (along * along + h * h).sqrt();
    let cos_a = along / l_m;
    let v_m = v_mt * cos_a;
    let l_norm = l_m / p.optimal_fiber_length_m;
    let v_norm = v_m / (p.max_contraction_velocity * p.optimal_fiber_length_m);
    let f = a.max(MIN_ACTIVATION) * active_force_length(l_norm) * force_velocity(v_norm) + passive_force_length(l_norm) + DAMPING * v_norm;
    f.max(0.0) * cos_a * p.max_isometric_force_n
}

/// The fibre length at which a compliant muscle is in static equilibrium
/// (ṽ = 0) at `l_mt` and activation `a`, by bisection.
pub fn equilibrium_fiber_length(p: &MuscleParameters, l_mt: f64, a: f64) -> f64 {
    let h = p.optimal_fiber_length_m * p.pennation_angle_rad.sin();
    let (mut lo, mut hi) = (h.max(0.05 * p.optimal_fiber_length_m) * 1.0001, (l_mt - 0.0).max(h * 1.001));
    // f_T(l_mt − l_m cos α) − (a fl + fpe) cos α is decreasing in l_m.
    let r = |l_m: f64| {
        let alpha = pennation(p, l_m);
        let ft = tendon_force_length((l_mt - l_m * alpha.cos() - p.tendon_slack_length_m) / p.tendon_slack_length_m);
        let ln = l_m / p.optimal_fiber_length_m;
        ft - (a.max(MIN_ACTIVATION) * active_force_length(ln) + passive_force_length(ln)) * alpha.cos()
    };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if r(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vastus() -> MuscleParameters {
        MuscleParameters {
            name: "vas_lat_r".into(),
            max_isometric_force_n: 1871.0,
            optimal_fiber_length_m: 0.084,
            tendon_slack_length_m: 0.157,
            pennation_angle_rad: 0.0872665,
            max_contraction_velocity: 10.0,
        }
    }

    #[test]
    fn curves_follow_their_equations() {
        assert_eq!(active_force_length(1.0), 1.0);
        assert!((active_force_length(1.5) - (-0.25f64 / GAMMA).exp()).abs() < 1e-15);
        assert_eq!(passive_force_length(0.9), 0.0);
        assert!((passive_force_length(1.6) - 1.0).abs() < 1e-12, "f_PE(1 + ε₀) = 1");
        assert_eq!(force_velocity(0.0), 1.0);
        assert_eq!(force_velocity(-1.0), 0.0);
        assert!(force_velocity(10.0) < F_LEN && force_velocity(10.0) > 1.7);
        // Continuous slope at 0: 1 + 1/A_f from both sides.
        let h = 1e-7;
        let (left, right) = ((force_velocity(0.0) - force_velocity(-h)) / h, (force_velocity(h) - force_velocity(0.0)) / h);
        let slope = 1.0 + 1.0 / A_F;
        assert!((left - slope).abs() < 1e-5 && (right - slope).abs() < 1e-5, "{left} {right}");
        for v in [-0.9, -0.5, -0.1, 0.0, 0.2, 1.0, 5.0] {
            assert!((inverse_force_velocity(force_velocity(v)) - v).abs() < 1e-9, "{v}");
        }
        // Tendon: F_max at ε₀T, continuous at the toe.
        assert!((tendon_force_length(EPS0_T) - 1.0).abs() < 0.01);
        let et = 0.609 * EPS0_T;
        assert!((tendon_force_length(et - 1e-12) - tendon_force_length(et + 1e-12)).abs() < 1e-9);
    }

    #[test]
    fn isometric_equilibrium() {
        let p = vastus();
        for a in [0.01, 0.3, 1.0] {
            for l_mt in [0.22, 0.24, 0.26] {
                let l_m = equilibrium_fiber_length(&p, l_mt, a);
                let (v, f) = contraction(&p, l_mt, l_m, a);
                assert!(v.abs() < 1e-6, "a {a} l_mt {l_mt}: fibre velocity {v} at equilibrium");
                assert!(f >= 0.0 && f < 1.9 * p.max_isometric_force_n);
            }
        }
        // Fully active at optimal length with a slack-length tendon + strain:
        // force near F₀·cos α.
        let l_m = p.optimal_fiber_length_m;
        let alpha = pennation(&p, l_m);
        let l_t = p.tendon_slack_length_m * (1.0 + EPS0_T * 0.999);
        let l_mt = l_t + l_m * alpha.cos();
        let (_, f) = contraction(&p, l_mt, l_m, 1.0);
        assert!((f / p.max_isometric_force_n - 1.0).abs() < 0.02, "{f}");
    }

    #[test]
    fn fibre_velocity_slope_matches_finite_differences() {
        let p = vastus();
        let mut checked = 0;
        for a in [0.01, 0.2, 0.8] {
            for l_mt in [0.22, 0.24, 0.26] {
                let l_eq = equilibrium_fiber_length(&p, l_mt, a);
                for s in [0.97, 1.0, 1.02] {
                    let l_m = l_eq * s;
                    let (_, _, slope) = contraction_with_slope(&p, l_mt, l_m, a);
                    let d = 1e-8;
                    let fd = (contraction(&p, l_mt, l_m + d, a).0 - contraction(&p, l_mt, l_m - d, a).0) / (2.0 * d);
                    assert!((slope.fibre - fd).abs() <= 1e-4 * fd.abs().max(1.0), "a {a} l_mt {l_mt} l_m {l_m}: {slope:?} vs {fd}");
                    assert!(slope.fibre < 0.0, "the tendon pulls the fibre back");
                    let fd = (contraction(&p, l_mt + d, l_m, a).0 - contraction(&p, l_mt - d, l_m, a).0) / (2.0 * d);
                    assert!((slope.musculotendon - fd).abs() <= 1e-4 * fd.abs().max(1.0), "∂v/∂l_MT: {slope:?} vs {fd}");
                    assert!(slope.musculotendon >= 0.0, "stretching the tendon lengthens the fibre");
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 27);
    }

    #[test]
    fn activation_and_stimulation() {
        assert!(activation_rate(1.0, 0.01) > 0.0 && activation_rate(0.0, 0.5) < 0.0);
        // Rise is faster than decay.
        assert!(activation_rate(1.0, 0.5).abs() > activation_rate(0.0, 0.5).abs());
        let t = [0.0, 0.05, 0.1, 0.15, 0.2];
        let v = [0.1, 0.5, 0.9, 0.4, 0.2];
        assert!((stimulation(&t, &v, 0.025) - 0.3).abs() < 1e-12);
        assert_eq!(stimulation(&t, &v, 0.3), 0.2);
        assert_eq!(stimulation(&t, &[1.5; 5], 0.1), 1.0);
    }
}
