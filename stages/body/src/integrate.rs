//! Integrators for stiff contact.
//!
//! * [`dopri5`] — the Dormand–Prince 5(4) embedded Runge–Kutta pair with
//!   adaptive steps (Hairer, Nørsett & Wanner 1993, §II.4; FSAL) and mixed
//!   absolute/relative error control; [`dopri5_until`] adds event location:
//!   a sign change of an event function within an accepted step is located
//!   by bisection on the step's cubic Hermite interpolant (from y and y' at
//!   both ends, which FSAL provides; O(h⁴)), and the state there is returned.
//! * [`semi_implicit_euler`] — fixed-step symplectic Euler (v first, then q
//!   with the new v): one derivative evaluation per step, stable for stiff
//!   springs when h < 2/ω, cheap but first order.
//!
//! A third, for systems with stiff contact, is
//! [`crate::system::System::step_linearly_implicit`]. Which to use is chosen
//! by benchmark (`cargo bench -p stance-sim --bench leg`): see the crate doc.

/// An ODE y' = f(t, y).
pub trait Ode {
    fn dim(&self) -> usize;
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]);
    /// Project y back onto its manifold after a step (unit quaternions).
    fn project(&self, _y: &mut [f64]) {}
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    pub rtol: f64,
    pub atol: f64,
    pub h_init: f64,
    pub h_max: f64,
    pub max_steps: usize,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances { rtol: 1e-6, atol: 1e-8, h_init: 1e-4, h_max: 1e-3, max_steps: 1_000_000 }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stats {
    pub accepted: usize,
    pub rejected: usize,
    pub evaluations: usize,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum IntegrationError {
    #[error("the step size fell below {h:e} s at t = {t} s: the system is too stiff for these tolerances (or it blew up)")]
    StepTooSmall { t: f64, h: f64 },
    #[error("more than {0} steps")]
    TooManySteps(usize),
    #[error("the state became non-finite at t = {0} s")]
    NonFinite(f64),
}

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// Scratch for [`dopri5`], reusable across runs of the same dimension.
#[derive(Debug, Clone)]
pub struct Workspace {
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    y_new: Vec<f64>,
}

impl Workspace {
    pub fn new(n: usize) -> Workspace {
        Workspace { k: std::array::from_fn(|_| vec![0.0; n]), tmp: vec![0.0; n], y_new: vec![0.0; n] }
    }
}

/// Integrate from t0 to t_end. `observe(t, y)` is called at t0 and after
/// every accepted step; returning `false` stops the integration there.
/// Returns the final time and the statistics.
pub fn dopri5<O: Ode>(
    ode: &mut O,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    tol: &Tolerances,
    ws: &mut Workspace,
    observe: impl FnMut(f64, &[f64]) -> bool,
) -> Result<(f64, Stats), IntegrationError> {
    dopri5_until(ode, t0, y, t_end, tol, ws, observe, None::<fn(f64, &[f64]) -> f64>)
}

/// [`dopri5`] that stops where `event(t, y)` changes sign (located within
/// the step as described in the module doc; `y` is then the interpolated
/// state at the event and the returned time the event's).
#[allow(clippy::too_many_arguments)]
pub fn dopri5_until<O: Ode, E: Fn(f64, &[f64]) -> f64>(
    ode: &mut O,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    tol: &Tolerances,
    ws: &mut Workspace,
    mut observe: impl FnMut(f64, &[f64]) -> bool,
    event: Option<E>,
) -> Result<(f64, Stats), IntegrationError> {
    let n = ode.dim();
    let mut stats = Stats::default();
    let mut t = t0;
    let mut h = tol.h_init.min(t_end - t0);
    if !observe(t, y) {
        return Ok((t, stats));
    }
    ode.rhs(t, y, &mut ws.k[0]);
    stats.evaluations += 1;
    let mut steps = 0;
    while t < t_end - 1e-15 * t_end.abs().max(1.0) {
        steps += 1;
        if steps > tol.max_steps {
            return Err(IntegrationError::TooManySteps(tol.max_steps));
        }
        h = h.min(t_end - t).min(tol.h_max);
        let stage = |ws: &mut Workspace, coeffs: &[(usize, f64)], y: &[f64], h: f64| {
            for i in 0..n {
                let mut s = y[i];
                for &(k, c) in coeffs {
                    s += h * c * ws.k[k][i];
                }
                ws.tmp[i] = s;
            }
        };
        stage(ws, &[(0, A21)], y, h);
        ode.rhs(t + C2 * h, &ws.tmp, &mut ws.k[1]);
        stage(ws, &[(0, A31), (1, A32)], y, h);
        ode.rhs(t + C3 * h, &ws.tmp, &mut ws.k[2]);
        stage(ws, &[(0, A41), (1, A42), (2, A43)], y, h);
        ode.rhs(t + C4 * h, &ws.tmp, &mut ws.k[3]);
        stage(ws, &[(0, A51), (1, A52), (2, A53), (3, A54)], y, h);
        ode.rhs(t + C5 * h, &ws.tmp, &mut ws.k[4]);
        stage(ws, &[(0, A61), (1, A62), (2, A63), (3, A64), (4, A65)], y, h);
        ode.rhs(t + h, &ws.tmp, &mut ws.k[5]);
        for i in 0..n {
            ws.y_new[i] = y[i] + h * (A71 * ws.k[0][i] + A73 * ws.k[2][i] + A74 * ws.k[3][i] + A75 * ws.k[4][i] + A76 * ws.k[5][i]);
        }
        ode.rhs(t + h, &ws.y_new, &mut ws.k[6]);
        stats.evaluations += 6;
        let mut err: f64 = 0.0;
        for i in 0..n {
            let e = h * (E1 * ws.k[0][i] + E3 * ws.k[2][i] + E4 * ws.k[3][i] + E5 * ws.k[4][i] + E6 * ws.k[5][i] + E7 * ws.k[6][i]);
            let sc = tol.atol + tol.rtol * y[i].abs().max(ws.y_new[i].abs());
            err += (e / sc) * (e / sc);
        }
        let err = (err / n as f64).sqrt();
        if !err.is_finite() {
            h *= 0.1;
            stats.rejected += 1;
            if h < 1e-14 {
                return Err(IntegrationError::NonFinite(t));
            }
            continue;
        }
        if err <= 1.0 {
            if let Some(ev) = &event {
                let (g0, g1) = (ev(t, y), ev(t + h, &ws.y_new));
                if g0.signum() != g1.signum() && g1 != 0.0 || g1 == 0.0 && g0 != 0.0 {
                    // Cubic Hermite between (y, k0) and (y_new, k6).
                    let interp = |theta: f64, out: &mut Vec<f64>| {
                        let (t2, t3) = (theta * theta, theta * theta * theta);
                        let (h00, h10, h01, h11) = (2.0 * t3 - 3.0 * t2 + 1.0, t3 - 2.0 * t2 + theta, -2.0 * t3 + 3.0 * t2, t3 - t2);
                        for i in 0..n {
                            out[i] = h00 * y[i] + h10 * h * ws.k[0][i] + h01 * ws.y_new[i] + h11 * h * ws.k[6][i];
                        }
                    };
                    let (mut lo, mut hi) = (0.0, 1.0);
                    let mut buf = ws.tmp.clone();
                    for _ in 0..60 {
                        let mid = 0.5 * (lo + hi);
                        interp(mid, &mut buf);
                        if ev(t + mid * h, &buf).signum() == g0.signum() {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    interp(hi, &mut buf);
                    y.copy_from_slice(&buf);
                    ode.project(y);
                    stats.accepted += 1;
                    observe(t + hi * h, y);
                    return Ok((t + hi * h, stats));
                }
            }
            t += h;
            y.copy_from_slice(&ws.y_new);
            ode.project(y);
            ws.k.swap(0, 6);
            if ode.dim() != 0 && ws.k[0].iter().any(|v| !v.is_finite()) {
                return Err(IntegrationError::NonFinite(t));
            }
            stats.accepted += 1;
            if !observe(t, y) {
                return Ok((t, stats));
            }
            let factor = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
            h *= factor;
        } else {
            stats.rejected += 1;
            h *= (0.9 * err.powf(-0.2)).clamp(0.1, 1.0);
            if h < 1e-12 {
                return Err(IntegrationError::StepTooSmall { t, h });
            }
        }
    }
    Ok((t, stats))
}

/// Fixed-step symplectic Euler for a state [q (nq), v and first-order
/// extras]: `rhs` fills the derivative of the whole state; v and the extras
/// step first, then q with q̇ of the new velocities (`qdot(y, dq)`).
#[allow(clippy::too_many_arguments)]
pub fn semi_implicit_euler(
    nq: usize,
    y: &mut [f64],
    t0: f64,
    t_end: f64,
    h: f64,
    rhs: &mut dyn FnMut(f64, &[f64], &mut [f64]),
    qdot: &dyn Fn(&[f64], &mut [f64]),
    project: &dyn Fn(&mut [f64]),
    mut observe: impl FnMut(f64, &[f64]) -> bool,
) -> Stats {
    let n = y.len();
    let mut dy = vec![0.0; n];
    let mut dq = vec![0.0; nq];
    let mut stats = Stats::default();
    let mut t = t0;
    if !observe(t, y) {
        return stats;
    }
    while t < t_end - 1e-12 * h {
        let step = h.min(t_end - t);
        rhs(t, y, &mut dy);
        stats.evaluations += 1;
        for i in nq..n {
            y[i] += step * dy[i];
        }
        qdot(y, &mut dq);
        for i in 0..nq {
            y[i] += step * dq[i];
        }
        project(y);
        t += step;
        stats.accepted += 1;
        if !observe(t, y) {
            break;
        }
    }
    stats
}
