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
    jac: Vec<f64>,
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
        System { model, data, contacts: vec![], contact: ContactParameters::default(), wobbles: vec![], joint_damping: 0.0, actuation: None, tau: vec![0.0; nv], f_ext: vec![Force::zero(); n], zeros: vec![0.0; nv], grf: V3::zeros(), cop: V3::zeros(), ground_moment: V3::zeros(), impulse: (V3::zeros(), V3::zeros()), scratch: Vec::new(), jac: vec![0.0; 6 * nv], implicit: None, linearise: false, k6: vec![nalgebra::Matrix6::zeros(); n], d6: vec![nalgebra::Matrix6::zeros(); n], active: vec![false; n] }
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
        w.k.fill(0.0);
        w.d.fill(0.0);
        for b in 0..nb {
            if !self.active[b] {
                continue;
            }
            point_jacobian(&self.model, &self.data, b, &V3::zeros(), &mut self.jac);
            let jac = &self.jac;
            // K += Jᵀ·K₆·J and D += Jᵀ·D₆·J, over the columns J touches.
            let cols: &mut Vec<usize> = &mut w.cols;
            cols.clear();
            cols.extend((0..nv).filter(|&c| (0..6).any(|r| jac[r * nv + c] != 0.0)));
            for &c in cols.iter() {
                for r in 0..6 {
                    let (mut sk, mut sd) = (0.0, 0.0);
                    for s in 0..6 {
                        sk += self.k6[b][(r, s)] * jac[s * nv + c];
                        sd += self.d6[b][(r, s)] * jac[s * nv + c];
                    }
                    w.kj[r * nv + c] = sk;
                    w.dj[r * nv + c] = sd;
                }
            }
            for &i in cols.iter() {
                for &c in cols.iter() {
                    let (mut sk, mut sd) = (0.0, 0.0);
                    for r in 0..6 {
                        sk += jac[r * nv + i] * w.kj[r * nv + c];
                        sd += jac[r * nv + i] * w.dj[r * nv + c];
                    }
                    w.k[i * nv + c] += sk;
                    w.d[i * nv + c] += sd;
                }
            }
        }
        if let Some(a) = self.actuation.as_ref() {
            for &(i, k, d) in a.joint_impedance() {
                w.k[i * nv + i] += k;
                w.d[i * nv + i] += d;
            }
        }
        crba(&self.model, &mut self.data, &y[..nq]);
        // (M − h·D − h²·K)·Δv = h·(M·a + h·K·v), solved in place; the
        // velocity part of dy holds M·a.
        let (ma, v) = (&dy[nq..nq + nv], &y[nq..nq + nv]);
        for i in 0..nv {
            let mut r = ma[i];
            for j in 0..nv {
                w.lhs[i * nv + j] = self.data.mass[(i, j)] - h * w.d[i * nv + j] - h * h * w.k[i * nv + j];
                r += h * w.k[i * nv + j] * v[j];
            }
            w.rhs[i] = h * r;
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
            point_jacobian(&self.model, &self.data, b, &V3::zeros(), &mut self.jac);
            let mut twist_new = nalgebra::Vector6::<f64>::zeros();
            let mut twist_delta = nalgebra::Vector6::<f64>::zeros();
            for r in 0..6 {
                for c in 0..nv {
                    twist_new[r] += self.jac[r * nv + c] * w.v_new[c];
                    twist_delta[r] += self.jac[r * nv + c] * w.rhs[c];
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
    dj: Vec<f64>,
    k: Vec<f64>,
    d: Vec<f64>,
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
            dj: vec![0.0; 6 * nv],
            k: vec![0.0; nv * nv],
            d: vec![0.0; nv * nv],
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
/// overwriting `b` with the solution; false when singular.
fn solve_in_place(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs())).expect("n > 0");
        if a[pivot * n + col].abs() < 1e-300 {
            return false;
        }
        if pivot != col {
            for k in 0..n {
                a.swap(col * n + k, pivot * n + k);
            }
            b.swap(col, pivot);
        }
        let d = a[col * n + col];
        for row in col + 1..n {
            let f = a[row * n + col] / d;
            if f != 0.0 {
                for k in col..n {
                    a[row * n + k] -= f * a[col * n + k];
                }
                b[row] -= f * b[col];
            }
        }
    }
    for row in (0..n).rev() {
        let mut s = b[row];
        for k in row + 1..n {
            s -= a[row * n + k] * b[k];
        }
        b[row] = s / a[row * n + row];
    }
    true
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
