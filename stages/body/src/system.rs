//! A simulated system: the multibody model with foot–ground contact
//! elements, wobbling masses, joint torques and (optionally) muscles, as an
//! ODE in the state y = [q (nq), v (nv), extra states].

use crate::algorithms::{Data, aba, crba, forward_kinematics, point_jacobian, point_velocity};
use crate::contact::{ContactParameters, ground_force, ground_force_jacobians};
use crate::integrate::Ode;
use crate::model::{Model, configuration_rate, normalize};
use crate::spatial::{Force, V3};
use crate::wobbling::Wobble;

/// A contact element: a point fixed to a body (local coordinates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    pub body: usize,
    pub point: V3,
}

/// Generalized forces from outside the rigid bodies (muscles, controllers),
/// with their own first-order states.
pub trait Actuation {
    /// Number of extra states.
    fn states(&self) -> usize;
    /// Add generalized forces to `tau` and fill the extra states' rates.
    fn apply(&mut self, model: &Model, t: f64, q: &[f64], v: &[f64], x: &[f64], tau: &mut [f64], dx: &mut [f64]);
    /// Per-actuator outputs of the last evaluation (muscle forces), for records.
    fn outputs(&self) -> &[f64] {
        &[]
    }
    /// The extra states' linearisation at the last evaluation, for
    /// [`System::step_linearly_implicit`]: ∂ẋᵢ/∂xᵢ and the rate's change
    /// along the current motion with x held, dẋᵢ/dt|ₓ (empty: zero). An
    /// approximation keeps the step consistent; its stability and accuracy
    /// at large steps depend on it.
    fn rate_linearisation(&self) -> (&[f64], &[f64]) {
        (&[], &[])
    }
    /// Joint-space stiffness and damping of the generalized forces this
    /// actuation adds, as (velocity index, ∂τ/∂q, ∂τ/∂q̇) on the diagonal,
    /// which [`System::step_linearly_implicit`] takes implicitly (a stiff
    /// controller on the light foot segments needs it).
    fn joint_impedance(&self) -> &[(usize, f64, f64)] {
        &[]
    }
}

pub struct System<'a> {
    pub model: Model,
    pub data: Data,
    pub contacts: Vec<ContactPoint>,
    pub contact: ContactParameters,
    pub wobbles: Vec<Wobble>,
    /// Viscous damping on every revolute/prismatic joint (N m s/rad), 0 by default.
    pub joint_damping: f64,
    pub actuation: Option<&'a mut dyn Actuation>,
    tau: Vec<f64>,
    f_ext: Vec<Force>,
    zeros: Vec<f64>,
    /// Total ground reaction force of the last evaluation (world, N).
    pub grf: V3,
    /// Centre of pressure of the last evaluation (world; NaN when unloaded).
    pub cop: V3,
    /// Moment of the ground reaction about the world origin (N m).
    pub ground_moment: V3,
    /// The ground's impulse (N s) and angular impulse about the world
    /// origin (N m s) that [`System::step_linearly_implicit`] has applied
    /// since [`System::take_impulse`] — the linearised contact wrench the
    /// step actually integrated, so momentum changes by exactly these (plus
    /// gravity's), where the sampled `grf` differs from them by O(h).
    impulse: (V3, V3),
    scratch: Vec<f64>,
    /// Per body: its origin's Jacobian in the current step (contact bodies).
    body_jac: Vec<Vec<f64>>,
    implicit: Option<ImplicitWorkspace>,
    /// While set, the contact pass also accumulates each body's contact
    /// stiffness and damping (for [`System::step_linearly_implicit`]).
    linearise: bool,
    /// Per body: the contacts' 6×6 stiffness ∂F/∂x and damping ∂F/∂v on its
    /// world-aligned twist at its origin, and whether any contact is active.
    k6: Vec<nalgebra::Matrix6<f64>>,
    d6: Vec<nalgebra::Matrix6<f64>>,
    active: Vec<bool>,
}

impl<'a> System<'a> {
    pub fn new(model: Model) -> System<'a> {
        let data = Data::new(&model);
        let (n, nv) = (model.joints.len(), model.nv);
        System { model, data, contacts: vec![], contact: ContactParameters::default(), wobbles: vec![], joint_damping: 0.0, actuation: None, tau: vec![0.0; nv], f_ext: vec![Force::zero(); n], zeros: vec![0.0; nv], grf: V3::zeros(), cop: V3::zeros(), ground_moment: V3::zeros(), impulse: (V3::zeros(), V3::zeros()), scratch: Vec::new(), body_jac: vec![vec![0.0; 6 * nv]; n], implicit: None, linearise: false, k6: vec![nalgebra::Matrix6::zeros(); n], d6: vec![nalgebra::Matrix6::zeros(); n], active: vec![false; n] }
    }

    pub fn nq(&self) -> usize {
        self.model.nq
    }
    pub fn nv(&self) -> usize {
        self.model.nv
    }

    /// Contact forces at the current q, v (fills f_ext, grf, cop; with
    /// `linearise`, also k6, d6 and active).
    fn contact_forces(&mut self, q: &[f64], v: &[f64]) {
        forward_kinematics(&self.model, &mut self.data, q, v, &self.zeros);
        self.f_ext.iter_mut().for_each(|f| *f = Force::zero());
        if self.linearise {
            self.k6.iter_mut().chain(self.d6.iter_mut()).for_each(|m| m.fill(0.0));
            self.active.iter_mut().for_each(|a| *a = false);
        }
        let (mut total, mut moment_z, mut moment) = (V3::zeros(), V3::zeros(), V3::zeros());
        for c in &self.contacts {
            let (p, vel) = point_velocity(&self.data, c.body, &c.point);
            if p.z >= 0.0 {
                continue;
            }
            let f = if self.linearise {
                // A point at r from the body origin moves with G·twist,
                // G = [I, −[r]×], so the body's blocks gain Gᵀ·∂F·G.
                let (f, dp, dvel) = ground_force_jacobians(&self.contact, &p, &vel);
                let r = p - self.data.o_m_i[c.body].pos;
                add_point_block(&mut self.k6[c.body], &dp, &r);
                add_point_block(&mut self.d6[c.body], &dvel, &r);
                self.active[c.body] = true;
                f
            } else {
                ground_force(&self.contact, &p, &vel)
            };
            if f == V3::zeros() {
                continue;
            }
            total += f;
            moment_z += V3::new(p.x * f.z, p.y * f.z, 0.0);
            moment += p.cross(&f);
            let rt = self.data.o_m_i[c.body].rot.transpose();
            let fl = rt * f;
            self.f_ext[c.body] += Force { lin: fl, ang: c.point.cross(&fl) };
        }
        self.grf = total;
        self.ground_moment = moment;
        self.cop = if total.z > 1e-9 { V3::new(moment_z.x / total.z, moment_z.y / total.z, 0.0) } else { V3::new(f64::NAN, f64::NAN, 0.0) };
    }
}

impl Ode for System<'_> {
    fn dim(&self) -> usize {
        self.model.nq + self.model.nv + self.actuation.as_ref().map_or(0, |a| a.states())
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let (nq, nv) = (self.model.nq, self.model.nv);
        self.applied_forces(t, y, dy);
        let (q, v) = (&y[..nq], &y[nq..nq + nv]);
        aba(&self.model, &mut self.data, q, v, &self.tau, Some(&self.f_ext));
        dy[nq..nq + nv].copy_from_slice(&self.data.ddq);
    }

    fn project(&self, y: &mut [f64]) {
        normalize(&self.model, &mut y[..self.model.nq]);
    }
}

impl System<'_> {
    /// Everything of the right-hand side but the accelerations: contact
    /// forces (f_ext), applied generalized forces (tau), the configuration
    /// rate and the extra states' rates into `dy` (its velocity part is
    /// left alone).
    fn applied_forces(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let (nq, nv) = (self.model.nq, self.model.nv);
        let (q, rest) = y.split_at(nq);
        let (v, x) = rest.split_at(nv);
        self.contact_forces(q, v);
        self.tau.iter_mut().for_each(|t| *t = 0.0);
        for w in &self.wobbles {
            w.apply(&self.model, q, v, &mut self.tau);
        }
        if self.joint_damping > 0.0 {
            for j in &self.model.joints {
                if j.kind != crate::model::JointKind::Free {
                    self.tau[j.idx_v] -= self.joint_damping * v[j.idx_v];
                }
            }
        }
        let (dq, drest) = dy.split_at_mut(nq);
        let (_, dx) = drest.split_at_mut(nv);
        if let Some(a) = self.actuation.as_mut() {
            a.apply(&self.model, t, q, v, x, &mut self.tau, dx);
        }
        configuration_rate(&self.model, q, v, dq);
    }
}

impl System<'_> {
    /// One linearly implicit Euler step of length h: the contact forces are
    /// linearised in the positions and velocities of their points (stiffness
    /// K = Σ Jᵀ·∂F/∂p·J, damping D = Σ Jᵀ·∂F/∂v·J, J the points' linear
    /// Jacobians) and taken implicitly,
    /// (M − h·D − h²·K)·Δv = h·(M·a + h·K·v), v ← v + Δv, q ← q ⊕ h·v,
    /// with M from CRBA and M·a = τ − b from RNEA (no forward dynamics);
    /// everything else (muscle forces, wobbling masses, gravity) is explicit.
    /// The extra states (activations, fibre lengths) step by Rosenbrock–Euler
    /// on their own diagonal ([`Actuation::rate_linearisation`]), so stiff
    /// tendons neither blow up nor lag. Stable for the foot's stiff contact at
    /// millisecond steps where explicit methods need tens of microseconds;
    /// first order. One evaluation of the applied forces per step, no
    /// allocation. (A θ-method variant, θ = ½…¾, was tried and was no more
    /// accurate: the error comes from the explicit parts.)
    pub fn step_linearly_implicit(&mut self, t: f64, y: &mut [f64], h: f64) {
        let (nq, nv) = (self.model.nq, self.model.nv);
        let n = self.dim();
        let nb = self.model.joints.len();
        let mut dy = std::mem::take(&mut self.scratch);
        dy.resize(n, 0.0);
        self.linearise = true;
        self.applied_forces(t, y, &mut dy);
        self.linearise = false;
        // M·a = τ − b(q, v, f_ext): RNEA at zero acceleration gives b, so the
        // step needs no forward dynamics (CRBA below gives M).
        crate::algorithms::rnea(&self.model, &mut self.data, &y[..nq], &y[nq..nq + nv], &self.zeros, Some(&self.f_ext));
        for i in 0..nv {
            dy[nq + i] = self.tau[i] - self.data.tau[i];
        }
        let mut w = self.implicit.take().unwrap_or_else(|| ImplicitWorkspace::new(nv, nq));
        crba(&self.model, &mut self.data, &y[..nq]);
        // (M − h·D − h²·K)·Δv = h·(M·a + h·K·v), assembled per contact body
        // as Jᵀ·H₆·J with H₆ = h·D₆ + h²·K₆ (one product instead of two),
        // and h·K·v as Jᵀ·K₆·(J·v); the velocity part of dy holds M·a.
        let (ma, v) = (&dy[nq..nq + nv], &y[nq..nq + nv]);
        for (i, row) in w.lhs.chunks_exact_mut(nv).enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = self.data.mass[(i, j)];
            }
        }
        w.kv.fill(0.0);
        for b in 0..nb {
            if !self.active[b] {
                continue;
            }
            point_jacobian(&self.model, &self.data, b, &V3::zeros(), &mut self.body_jac[b]);
            let jac = &self.body_jac[b];
            let cols: &mut Vec<usize> = &mut w.cols;
            cols.clear();
            cols.extend((0..nv).filter(|&c| (0..6).any(|r| jac[r * nv + c] != 0.0)));
            let h6 = self.d6[b] * h + self.k6[b] * (h * h);
            let mut twist = nalgebra::Vector6::<f64>::zeros();
            for &c in cols.iter() {
                for r in 0..6 {
                    twist[r] += jac[r * nv + c] * v[c];
                }
                for r in 0..6 {
                    let mut x = 0.0;
                    for q in 0..6 {
                        x += h6[(r, q)] * jac[q * nv + c];
                    }
                    w.kj[r * nv + c] = x;
                }
            }
            let k_twist = self.k6[b] * twist;
            for &i in cols.iter() {
                let row = &mut w.lhs[i * nv..(i + 1) * nv];
                for &c in cols.iter() {
                    let mut x = 0.0;
                    for r in 0..6 {
                        x += jac[r * nv + i] * w.kj[r * nv + c];
                    }
                    row[c] -= x;
                }
                w.kv[i] += (0..6).map(|r| jac[r * nv + i] * k_twist[r]).sum::<f64>();
            }
        }
        if let Some(a) = self.actuation.as_ref() {
            for &(i, k, d) in a.joint_impedance() {
                w.lhs[i * nv + i] -= h * d + h * h * k;
                w.kv[i] += k * v[i];
            }
        }
        for i in 0..nv {
            w.rhs[i] = h * (ma[i] + h * w.kv[i]);
        }
        if !solve_in_place(&mut w.lhs, &mut w.rhs, nv) {
            // Singular (never for a positive definite M and dissipative
            // contact): fall back to M alone.
            for i in 0..nv {
                for j in 0..nv {
                    w.lhs[i * nv + j] = self.data.mass[(i, j)];
                }
                w.rhs[i] = h * ma[i];
            }
            solve_in_place(&mut w.lhs, &mut w.rhs, nv);
        }
        for i in 0..nv {
            w.v_new[i] = v[i] + w.rhs[i];
        }
        // The contact wrench the step integrated: per body, the sampled
        // wrench plus K₆·(h·J·v_new) + D₆·(J·Δv) (world-aligned, at the
        // body origin; Gᵀ maps a point force to [f; r × f]).
        for b in 0..nb {
            if !self.active[b] {
                continue;
            }
            let jac = &self.body_jac[b];
            let mut twist_new = nalgebra::Vector6::<f64>::zeros();
            let mut twist_delta = nalgebra::Vector6::<f64>::zeros();
            for r in 0..6 {
                for c in 0..nv {
                    twist_new[r] += jac[r * nv + c] * w.v_new[c];
                    twist_delta[r] += jac[r * nv + c] * w.rhs[c];
                }
            }
            let extra = self.k6[b] * (twist_new * h) + self.d6[b] * twist_delta;
            let o = &self.data.o_m_i[b];
            let (f, m) = (o.rot * self.f_ext[b].lin + extra.fixed_rows::<3>(0), o.rot * self.f_ext[b].ang + extra.fixed_rows::<3>(3));
            self.impulse.0 += f * h;
            self.impulse.1 += (m + o.pos.cross(&f)) * h;
        }
        crate::model::integrate(&self.model, &y[..nq], &w.v_new, h, &mut w.q_new);
        y[..nq].copy_from_slice(&w.q_new);
        y[nq..nq + nv].copy_from_slice(&w.v_new);
        // The extra states by Rosenbrock–Euler on their own diagonal,
        // x ← x + h·(ẋ + h·dẋ/dt|ₓ)/(1 − h·∂ẋ/∂x): stable for stiff fibres,
        // which then follow their musculotendon length without lag.
        let (diagonal, forcing) = self.actuation.as_ref().map_or((&[][..], &[][..]), |a| a.rate_linearisation());
        for i in nq + nv..n {
            let k = i - nq - nv;
            let j = diagonal.get(k).copied().unwrap_or(0.0).min(0.0);
            let ft = forcing.get(k).copied().unwrap_or(0.0);
            y[i] += h * (dy[i] + h * ft) / (1.0 - h * j);
        }
        self.project(y);
        self.scratch = dy;
        self.implicit = Some(w);
    }
}

impl System<'_> {
    /// The ground's impulse and angular impulse (about the world origin)
    /// integrated by the linearly implicit steps since the last call; resets
    /// them.
    pub fn take_impulse(&mut self) -> (V3, V3) {
        std::mem::replace(&mut self.impulse, (V3::zeros(), V3::zeros()))
    }
}

/// Scratch for [`System::step_linearly_implicit`], reused across steps.
#[derive(Debug, Clone)]
struct ImplicitWorkspace {
    cols: Vec<usize>,
    kj: Vec<f64>,
    kv: Vec<f64>,
    lhs: Vec<f64>,
    rhs: Vec<f64>,
    v_new: Vec<f64>,
    q_new: Vec<f64>,
}

impl ImplicitWorkspace {
    fn new(nv: usize, nq: usize) -> Self {
        ImplicitWorkspace {
            cols: Vec::with_capacity(nv),
            kj: vec![0.0; 6 * nv],
            kv: vec![0.0; nv],
            lhs: vec![0.0; nv * nv],
            rhs: vec![0.0; nv],
            v_new: vec![0.0; nv],
            q_new: vec![0.0; nq],
        }
    }
}

/// k6 += Gᵀ·A·G for G = [I, −[r]×]: [[A, −A[r]×], [[r]×A, −[r]×A[r]×]].
fn add_point_block(k6: &mut nalgebra::Matrix6<f64>, a: &crate::spatial::M3, r: &V3) {
    let s = crate::spatial::skew(r);
    let a_s = a * s;
    let mut tl = k6.fixed_view_mut::<3, 3>(0, 0);
    tl += a;
    let mut tr = k6.fixed_view_mut::<3, 3>(0, 3);
    tr -= a_s;
    let mut bl = k6.fixed_view_mut::<3, 3>(3, 0);
    bl += s * a;
    let mut br = k6.fixed_view_mut::<3, 3>(3, 3);
    br -= s * a_s;
}

/// Gaussian elimination with partial pivoting on a row-major n×n `a`,
/// overwriting `b` with the solution; false when singular. (Rows are sliced
/// so the inner loops carry no bounds checks.)
fn solve_in_place(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    for col in 0..n {
        let mut pivot = col;
        let mut best = a[col * n + col].abs();
        for i in col + 1..n {
            let v = a[i * n + col].abs();
            if v > best {
                best = v;
                pivot = i;
            }
        }
        if best < 1e-300 {
            return false;
        }
        if pivot != col {
            let (upper, lower) = a.split_at_mut(pivot * n);
            upper[col * n..col * n + n].swap_with_slice(&mut lower[..n]);
            b.swap(col, pivot);
        }
        let (head, tail) = a.split_at_mut((col + 1) * n);
        let prow = &head[col * n + col..col * n + n];
        let (d, bc) = (prow[0], b[col]);
        let len = prow.len();
        for (r, row) in tail.chunks_exact_mut(n).enumerate() {
            let f = row[col] / d;
            if f != 0.0 {
                let x = &mut row[col..col + len];
                for k in 0..len {
                    x[k] -= f * prow[k];
                }
                b[col + 1 + r] -= f * bc;
            }
        }
    }
    for row in (0..n).rev() {
        let r = &a[row * n..row * n + n];
        let s: f64 = b[row] - r[row + 1..].iter().zip(&b[row + 1..]).map(|(x, y)| x * y).sum::<f64>();
        b[row] = s / r[row];
    }
    true
}

#[cfg(test)]
mod solve_tests {
    #[test]
    fn solves_with_pivoting() {
        // A permuted, non-symmetric system with a zero leading entry.
        let n = 4;
        let a0 = [0.0, 2.0, 1.0, -1.0, 3.0, 1.0, 0.0, 2.0, 1.0, -1.0, 4.0, 0.5, 2.0, 0.0, 1.0, 3.0];
        let x = [1.0, -2.0, 0.5, 3.0];
        let mut b: Vec<f64> = (0..n).map(|i| (0..n).map(|j| a0[i * n + j] * x[j]).sum()).collect();
        let mut a = a0.to_vec();
        assert!(super::solve_in_place(&mut a, &mut b, n));
        for i in 0..n {
            assert!((b[i] - x[i]).abs() < 1e-12, "{b:?}");
        }
        let mut singular = vec![1.0, 2.0, 2.0, 4.0];
        assert!(!super::solve_in_place(&mut singular, &mut [1.0, 2.0], 2));
    }
}

impl System<'_> {
    /// The force each body receives from its parent across its joint (local
    /// joint frame, about the joint origin; the full spatial wrench, the
    /// joint's constraint components included) in state `y` at time `t`:
    /// the accelerations of the dynamics, then RNEA with the contact forces.
    pub fn joint_wrenches(&mut self, t: f64, y: &[f64]) -> Vec<Force> {
        let (nq, nv) = (self.model.nq, self.model.nv);
        let mut dy = vec![0.0; self.dim()];
        self.rhs(t, y, &mut dy);
        let a = dy[nq..nq + nv].to_vec();
        let f_ext = self.f_ext.clone();
        crate::algorithms::rnea(&self.model, &mut self.data, &y[..nq], &y[nq..nq + nv], &a, Some(&f_ext));
        self.data.f.clone()
    }
}
