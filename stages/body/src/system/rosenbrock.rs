//! The second-order step: ROS2, the two-stage Rosenbrock W-method of
//! Verwer, Spee, Blom and Hundsdorfer (1999, SIAM J. Sci. Comput. 20,
//! 1456–1480), γ = 1 + 1/√2,
//!
//! ```text
//! (I − γh·W)·k₁ = f(tₙ, yₙ) + γh·fₜ
//! (I − γh·W)·k₂ = f(tₙ + h, yₙ + h·k₁) − 2·k₁ − γh·fₜ
//! yₙ₊₁ = yₙ + h·(3/2·k₁ + 1/2·k₂)
//! ```
//!
//! A W-method is second order for *any* matrix W, so W is the linearly
//! implicit Euler step's own linearisation, built once per step at yₙ: the
//! contacts' stiffness K and damping D, the actuation's joint impedance
//! and the joint damping on (q, v), the muscle states' diagonal on x, and
//! fₜ the muscle states' rate along the motion
//! ([`super::Actuation::rate_linearisation`]'s forcing, used as W's coupling of x
//! to the motion). It is L-stable, so the foot's stiff contact stays as
//! stable as with [`System::step_linearly_implicit`], and the explicit
//! parts (muscle forces, wobbling masses, gravity) are taken to second
//! order where the Euler step takes them to first. Why it is our own code:
//! the step has to be solved on the multibody structure (M·Δv with
//! M − γh·D − γ²h²·K from CRBA and the contact Jacobians, the free joint
//! on its group, the muscles' diagonal), which no ODE crate's dense
//! Rosenbrock exposes; the method itself is twelve lines.
//!
//! On (q, v) with M·v̇ = F(q, v), writing δᵢ = γh·k_{v,i}, each stage solves
//! the Euler step's system with γh for h:
//!
//! ```text
//! (M − γh·D − γ²h²·K)·δ₁ = γh·(F(yₙ) + γh·K·v)           k_{q,1} = v + δ₁
//! (M − γh·D − γ²h²·K)·δ₂ = γh·(M·r_v + γh·K·r_q)         k_{q,2} = r_q + δ₂
//! r_v = a(y_s) − 2·δ₁/(γh),  r_q = v_s − 2·k_{q,1},  y_s = yₙ + h·k₁
//! ```
//!
//! with a(y_s) from ABA at the stage (M stays the one of yₙ, as W does).
//! The second stage costs one more evaluation of the applied forces, one
//! ABA and one more solve, no Jacobian. The ground's impulse is the
//! linearised contact force each stage integrated: with the contact force
//! as the only force and M constant over the step (exactly so for one free
//! body; approximately otherwise, as for the Euler step), M·(v_{n+1} − vₙ) =
//! h/2·(c₁ + c₂), c₁ = c(yₙ) +
//! K·γh·k_{q,1} + D·δ₁ and c₂ = c(y_s) + K·γh·k_{q,2} + D·δ₂ (what
//! [`System::take_impulse`] returns, as for the Euler step).

use super::{System, solve_in_place};
use crate::algorithms::aba;
use crate::integrate::Ode;
use crate::model::integrate;
use crate::spatial::V3;

/// ROS2's γ = 1 + 1/√2 (L-stable).
pub const GAMMA: f64 = 1.0 + std::f64::consts::FRAC_1_SQRT_2;

/// The second stage's scratch, reused across steps (sized on first use:
/// the actuation's state count is known only then).
#[derive(Debug, Clone, Default)]
pub(super) struct Rosenbrock2Workspace {
    /// The stage matrix M − γh·D − γ²h²·K (the solve overwrites its copy).
    matrix: Vec<f64>,
    delta1: Vec<f64>,
    delta2: Vec<f64>,
    kq1: Vec<f64>,
    rq: Vec<f64>,
    k_rq: Vec<f64>,
    increment: Vec<f64>,
    stage: Vec<f64>,
    dy: Vec<f64>,
    kx1: Vec<f64>,
    diagonal: Vec<f64>,
    forcing: Vec<f64>,
    impedance: Vec<(usize, f64, f64)>,
    origins: Vec<V3>,
    /// [`System::advance_adaptive`]'s copy of the state before a step.
    saved: Vec<f64>,
}

/// Step-size control for [`System::advance_adaptive`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adaptive {
    /// The largest error estimate a step may have (rad, m, and relative
    /// for the velocities; see [`System::advance_adaptive`]).
    pub tolerance: f64,
    /// The longest step (s).
    pub max_step_s: f64,
    /// The shortest step (s): the longest halved until it is not longer;
    /// a step this short is taken whatever its error.
    pub min_step_s: f64,
}

impl Adaptive {
    /// How many halvings from the longest step to the shortest.
    fn levels(&self) -> u32 {
        let mut k = 0;
        while k < 20 && self.max_step_s / (1u64 << k) as f64 > self.min_step_s * (1.0 + 1e-9) {
            k += 1;
        }
        k
    }
}

impl System<'_> {
    /// One ROS2 step of length h (see the module doc): second order, as
    /// stable as [`System::step_linearly_implicit`] for the stiff contact,
    /// about 1.5 times its cost. No allocation after the first step.
    pub fn step_rosenbrock2(&mut self, t: f64, y: &mut [f64], h: f64) {
        self.rosenbrock2(t, y, h, false);
    }

    /// The step with ROS2's error estimate: the difference from its
    /// embedded first-order solution yₙ + h·k₁, h/2·(k₁ + k₂), in the
    /// mechanical states only, as max |eᵢ| over the positions (tangent
    /// coordinates: rad, m) and max |eᵢ|/(1 + |vᵢ|) over the velocities.
    /// The muscle states are left out: they are stiff, their L-stable
    /// stages damp what the first-order estimate would flag, and the
    /// loads a simulation reports are the mechanics'.
    fn rosenbrock2(&mut self, t: f64, y: &mut [f64], h: f64, estimate: bool) -> f64 {
        let n = self.dim();
        let (nq, nv) = (self.nq(), self.nv());
        let nx = n - nq - nv;
        let nb = self.model.model.joints.len();
        let gh = GAMMA * h;
        let mut r = std::mem::take(&mut self.data.rosenbrock);
        r.matrix.resize(nv * nv, 0.0);
        for b in [&mut r.delta1, &mut r.delta2, &mut r.kq1, &mut r.rq, &mut r.k_rq, &mut r.increment] {
            b.resize(nv, 0.0);
        }
        r.stage.resize(n, 0.0);
        r.dy.resize(n, 0.0);
        for b in [&mut r.kx1, &mut r.diagonal, &mut r.forcing] {
            b.resize(nx, 0.0);
        }
        r.origins.resize(nb, V3::zeros());

        // Stage 1 at yₙ: the Euler step's evaluation and linearisation.
        let dy = self.linearised_stage(t, y, gh);
        r.matrix.copy_from_slice(&self.data.implicit.lhs);
        r.impedance.clear();
        r.diagonal.fill(0.0);
        r.forcing.fill(0.0);
        if let Some(a) = self.actuation.as_ref() {
            r.impedance.extend_from_slice(a.joint_impedance());
            let (diagonal, forcing) = a.rate_linearisation();
            for k in 0..nx {
                r.diagonal[k] = diagonal.get(k).copied().unwrap_or(0.0).min(0.0);
                r.forcing[k] = forcing.get(k).copied().unwrap_or(0.0);
            }
        }
        for b in 0..nb {
            r.origins[b] = self.data.multibody.o_m_i[b].pos;
        }
        self.solve_implicit(y, &dy, gh);
        let w = &self.data.implicit;
        for i in 0..nv {
            r.delta1[i] = w.rhs[i];
            r.kq1[i] = y[nq + i] + w.rhs[i];
        }
        // The first stage's contact wrench: c(yₙ) + K·γh·k_{q,1} + D·δ₁.
        for i in 0..nv {
            r.increment[i] = gh * r.kq1[i];
        }
        self.add_impulse(0.5 * h, true, Some((&r.increment, &r.delta1, &r.origins)));

        // The stage state y_s = yₙ + h·k₁.
        for i in 0..nv {
            r.increment[i] = h * r.kq1[i];
        }
        integrate(&self.model.model, &y[..nq], &r.increment, 1.0, &mut r.stage[..nq]);
        for i in 0..nv {
            r.stage[nq + i] = y[nq + i] + r.delta1[i] / GAMMA;
        }
        for k in 0..nx {
            let i = nq + nv + k;
            r.kx1[k] = (dy[i] + gh * r.forcing[k]) / (1.0 - gh * r.diagonal[k]);
            r.stage[i] = y[i] + h * r.kx1[k];
        }
        self.project(&mut r.stage);

        // Stage 2 at (tₙ + h, y_s): the applied forces and ABA's accelerations.
        self.applied_forces(t + h, &r.stage, &mut r.dy);
        {
            let d = &mut *self.data;
            aba(&self.model.model, &mut d.multibody, &r.stage[..nq], &r.stage[nq..nq + nv], &d.tau, Some(&d.f_ext));
        }
        // c(y_s), sampled at the stage's own poses.
        self.add_impulse(0.5 * h, true, None);
        for i in 0..nv {
            r.rq[i] = r.stage[nq + i] - 2.0 * r.kq1[i];
        }
        self.stiffness_times(&r.rq, &r.impedance, &mut r.k_rq);
        {
            let d = &mut *self.data;
            let w = &mut d.implicit;
            let (mass, ddq) = (&d.multibody.mass, &d.multibody.ddq);
            // M·r_v into `increment` (free until the final update).
            for i in 0..nv {
                r.increment[i] = (0..nv).map(|j| mass[(i, j)] * (ddq[j] - 2.0 * r.delta1[j] / gh)).sum::<f64>();
                w.rhs[i] = gh * (r.increment[i] + gh * r.k_rq[i]);
            }
            w.lhs.copy_from_slice(&r.matrix);
            if !solve_in_place(&mut w.lhs, &mut w.rhs, nv) {
                // As the Euler step: M alone where the stage matrix is singular.
                for i in 0..nv {
                    for j in 0..nv {
                        w.lhs[i * nv + j] = mass[(i, j)];
                    }
                    w.rhs[i] = gh * r.increment[i];
                }
                solve_in_place(&mut w.lhs, &mut w.rhs, nv);
            }
        }
        // The second stage's implicit part: K·γh·k_{q,2} + D·δ₂, at yₙ's
        // linearisation and poses; k_{q,2} = r_q + δ₂ kept in rq.
        r.delta2.copy_from_slice(&self.data.implicit.rhs);
        for i in 0..nv {
            r.rq[i] += r.delta2[i];
            r.increment[i] = gh * r.rq[i];
        }
        self.add_impulse(0.5 * h, false, Some((&r.increment, &r.delta2, &r.origins)));

        // yₙ₊₁ = yₙ + h·(3/2·k₁ + 1/2·k₂).
        for i in 0..nv {
            r.increment[i] = h * (1.5 * r.kq1[i] + 0.5 * r.rq[i]);
            r.stage[nq + i] = y[nq + i] + (1.5 * r.delta1[i] + 0.5 * r.delta2[i]) / GAMMA;
        }
        {
            let w = &mut self.data.implicit;
            integrate(&self.model.model, &y[..nq], &r.increment, 1.0, &mut w.q_new);
            y[..nq].copy_from_slice(&w.q_new);
        }
        y[nq..nq + nv].copy_from_slice(&r.stage[nq..nq + nv]);
        for k in 0..nx {
            let i = nq + nv + k;
            let kx2 = (r.dy[i] - 2.0 * r.kx1[k] - gh * r.forcing[k]) / (1.0 - gh * r.diagonal[k]);
            y[i] += h * (1.5 * r.kx1[k] + 0.5 * kx2);
        }
        self.project(y);
        let mut error = 0.0f64;
        if estimate {
            for i in 0..nv {
                let eq = 0.5 * h * (r.kq1[i] + r.rq[i]);
                let ev = 0.5 * (r.delta1[i] + r.delta2[i]) / GAMMA;
                error = error.max(eq.abs()).max(ev.abs() / (1.0 + y[nq + i].abs()));
            }
        }
        self.data.dy = dy;
        self.data.rosenbrock = r;
        error
    }

    /// Advance from `t` to `t_end` by ROS2 steps chosen by their error
    /// estimate ([`Adaptive`]): steps of `control.max_step_s`/2ᵏ, each
    /// landing on a multiple of itself, so a simulation's steps depend only
    /// on its own state (deterministic, the same on any thread). `step` is
    /// the step to try first (the last one accepted; it is updated).
    /// Returns the steps taken and rejected.
    pub fn advance_adaptive(&mut self, t: f64, t_end: f64, y: &mut [f64], step: &mut f64, control: &Adaptive) -> (usize, usize) {
        let levels = control.levels();
        let unit = control.max_step_s / (1u64 << levels) as f64;
        let total = ((t_end - t) / unit).round() as u64;
        let max_units = 1u64 << levels;
        let mut hu = ((*step / unit).round() as u64).clamp(1, max_units).next_power_of_two().min(max_units);
        let mut saved = std::mem::take(&mut self.data.rosenbrock.saved);
        saved.resize(y.len(), 0.0);
        let (mut p, mut taken, mut rejected) = (0u64, 0usize, 0usize);
        while p < total {
            while p % hu != 0 || p + hu > total {
                hu /= 2;
            }
            saved.copy_from_slice(y);
            let impulse = self.data.impulse;
            let (t0, h) = (t + p as f64 * unit, hu as f64 * unit);
            let error = self.rosenbrock2(t0, y, h, true);
            if !(error <= control.tolerance) && hu > 1 {
                y.copy_from_slice(&saved);
                self.data.impulse = impulse;
                hu /= 2;
                rejected += 1;
                continue;
            }
            p += hu;
            taken += 1;
            // Second order: the error grows about fourfold with the step.
            if error <= 0.25 * control.tolerance && hu < max_units && p % (2 * hu) == 0 {
                hu *= 2;
            }
        }
        self.data.rosenbrock.saved = saved;
        *step = hu as f64 * unit;
        (taken, rejected)
    }

    /// out = K·x: the contacts' Σ Jᵀ·K₆·J·x at the last linearisation plus
    /// the saved joint impedance's stiffness.
    fn stiffness_times(&self, x: &[f64], impedance: &[(usize, f64, f64)], out: &mut [f64]) {
        let nv = self.nv();
        let d = &*self.data;
        out.fill(0.0);
        for b in 0..d.active.len() {
            if !d.active[b] {
                continue;
            }
            let jac = &d.body_jac[b];
            let mut twist = nalgebra::Vector6::<f64>::zeros();
            for rr in 0..6 {
                twist[rr] = (0..nv).map(|c| jac[rr * nv + c] * x[c]).sum();
            }
            let kt = d.k6[b] * twist;
            for (i, o) in out.iter_mut().enumerate() {
                *o += (0..6).map(|rr| jac[rr * nv + i] * kt[rr]).sum::<f64>();
            }
        }
        for &(i, k, _) in impedance {
            out[i] += k * x[i];
        }
    }

    /// Add `scale` × a contact wrench to the ground's impulse: with
    /// `sampled`, the contact forces of the last evaluation at the current
    /// poses; with `implicit` = (dq, dv, origins), K₆·(J·dq) + D₆·(J·dv)
    /// per body in contact at the last linearisation, about those origins.
    fn add_impulse(&mut self, scale: f64, sampled: bool, implicit: Option<(&[f64], &[f64], &[V3])>) {
        let nv = self.nv();
        let d = &mut *self.data;
        for b in 0..self.model.model.joints.len() {
            if sampled {
                let o = &d.multibody.o_m_i[b];
                let (f, m) = (o.rot * d.f_ext[b].lin, o.rot * d.f_ext[b].ang);
                d.impulse.0 += f * scale;
                d.impulse.1 += (m + o.pos.cross(&f)) * scale;
            }
            if let Some((dq, dv, origins)) = implicit {
                if !d.active[b] {
                    continue;
                }
                let jac = &d.body_jac[b];
                let (mut tq, mut tv) = (nalgebra::Vector6::<f64>::zeros(), nalgebra::Vector6::<f64>::zeros());
                for rr in 0..6 {
                    for c in 0..nv {
                        tq[rr] += jac[rr * nv + c] * dq[c];
                        tv[rr] += jac[rr * nv + c] * dv[c];
                    }
                }
                let extra = d.k6[b] * tq + d.d6[b] * tv;
                let (f, m) = (V3::new(extra[0], extra[1], extra[2]), V3::new(extra[3], extra[4], extra[5]));
                d.impulse.0 += f * scale;
                d.impulse.1 += (m + origins[b].cross(&f)) * scale;
            }
        }
    }
}
