//! A simulated system: the multibody model with foot–ground contact
//! elements, wobbling masses, joint torques and (optionally) muscles, as an
//! ODE in the state y = [q (nq), v (nv), extra states].

use crate::algorithms::{Data, aba, crba, forward_kinematics, point_jacobian, point_kinematics};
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
    scratch: Vec<f64>,
    jac: Vec<f64>,
    implicit: Option<ImplicitWorkspace>,
}

impl<'a> System<'a> {
    pub fn new(model: Model) -> System<'a> {
        let data = Data::new(&model);
        let (n, nv) = (model.joints.len(), model.nv);
        System { model, data, contacts: vec![], contact: ContactParameters::default(), wobbles: vec![], joint_damping: 0.0, actuation: None, tau: vec![0.0; nv], f_ext: vec![Force::zero(); n], zeros: vec![0.0; nv], grf: V3::zeros(), cop: V3::zeros(), scratch: Vec::new(), jac: vec![0.0; 6 * nv], implicit: None }
    }

    pub fn nq(&self) -> usize {
        self.model.nq
    }
    pub fn nv(&self) -> usize {
        self.model.nv
    }

    /// Contact forces at the current q, v (fills f_ext, grf, cop).
    fn contact_forces(&mut self, q: &[f64], v: &[f64]) {
        forward_kinematics(&self.model, &mut self.data, q, v, &self.zeros);
        self.f_ext.iter_mut().for_each(|f| *f = Force::zero());
        let (mut total, mut moment_z) = (V3::zeros(), V3::zeros());
        for c in &self.contacts {
            let (p, vel, _) = point_kinematics(&self.data, c.body, &c.point);
            let f = ground_force(&self.contact, &p, &vel);
            if f == V3::zeros() {
                continue;
            }
            total += f;
            moment_z += V3::new(p.x * f.z, p.y * f.z, 0.0);
            let rt = self.data.o_m_i[c.body].rot.transpose();
            let fl = rt * f;
            self.f_ext[c.body] += Force { lin: fl, ang: c.point.cross(&fl) };
        }
        self.grf = total;
        self.cop = if total.z > 1e-9 { V3::new(moment_z.x / total.z, moment_z.y / total.z, 0.0) } else { V3::new(f64::NAN, f64::NAN, 0.0) };
    }
}

impl Ode for System<'_> {
    fn dim(&self) -> usize {
        self.model.nq + self.model.nv + self.actuation.as_ref().map_or(0, |a| a.states())
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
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
        let (dv, dx) = drest.split_at_mut(nv);
        if let Some(a) = self.actuation.as_mut() {
            a.apply(&self.model, t, q, v, x, &mut self.tau, dx);
        }
        configuration_rate(&self.model, q, v, dq);
        aba(&self.model, &mut self.data, q, v, &self.tau, Some(&self.f_ext));
        dv.copy_from_slice(&self.data.ddq);
    }

    fn project(&self, y: &mut [f64]) {
        normalize(&self.model, &mut y[..self.model.nq]);
    }
}

impl System<'_> {
    /// One linearly implicit Euler step of length h: the contact forces are
    /// linearised in the positions and velocities of their points (stiffness
    /// K = Σ Jᵀ·∂F/∂p·J, damping D = Σ Jᵀ·∂F/∂v·J, J the points' linear
    /// Jacobians) and taken implicitly,
    /// (M − h·D − h²·K)·Δv = h·(M·a + h·K·v), v ← v + Δv, q ← q ⊕ h·v;
    /// everything else (muscles, wobbling masses, gravity) is explicit, the
    /// extra states step by explicit Euler. Stable for the foot's stiff
    /// contact at millisecond steps where explicit methods need tens of
    /// microseconds; first order.
    pub fn step_linearly_implicit(&mut self, t: f64, y: &mut [f64], h: f64) {
        let (nq, nv) = (self.model.nq, self.model.nv);
        let n = self.dim();
        let nb = self.model.joints.len();
        let mut dy = std::mem::take(&mut self.scratch);
        dy.resize(n, 0.0);
        self.rhs(t, y, &mut dy);
        let mut w = self.implicit.take().unwrap_or_else(|| ImplicitWorkspace::new(nb, nv, nq));
        // The placements and velocities of this state (aba left them).
        // Each body's contacts add to a 6×6 stiffness and damping on its
        // world-aligned twist at its origin: a point at r from the origin
        // moves with G·twist, G = [I, −[r]×], so K₆ += Gᵀ·∂F/∂p·G.
        for b in 0..nb {
            w.k6[b].fill(0.0);
            w.d6[b].fill(0.0);
            w.active[b] = false;
        }
        for c in &self.contacts {
            let (p, vel, _) = point_kinematics(&self.data, c.body, &c.point);
            if p.z >= 0.0 {
                continue;
            }
            let (_, dp, dvel) = ground_force_jacobians(&self.contact, &p, &vel);
            let r = p - self.data.o_m_i[c.body].pos;
            let mut g = nalgebra::Matrix3x6::<f64>::zeros();
            g.fixed_view_mut::<3, 3>(0, 0).copy_from(&nalgebra::Matrix3::identity());
            g.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-crate::spatial::skew(&r)));
            w.k6[c.body] += g.transpose() * dp * g;
            w.d6[c.body] += g.transpose() * dvel * g;
            w.active[c.body] = true;
        }
        w.k.fill(0.0);
        w.d.fill(0.0);
        for b in 0..nb {
            if !w.active[b] {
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
                        sk += w.k6[b][(r, s)] * jac[s * nv + c];
                        sd += w.d6[b][(r, s)] * jac[s * nv + c];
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
        crba(&self.model, &mut self.data, &y[..nq]);
        // (M − h·D − h²·K)·Δv = h·(M·a + h·K·v), solved in place.
        let (a, v) = (&dy[nq..nq + nv], &y[nq..nq + nv]);
        for i in 0..nv {
            let mut r = 0.0;
            for j in 0..nv {
                let m = self.data.mass[(i, j)];
                w.lhs[i * nv + j] = m - h * w.d[i * nv + j] - h * h * w.k[i * nv + j];
                r += m * a[j] + h * w.k[i * nv + j] * v[j];
            }
            w.rhs[i] = h * r;
        }
        if !solve_in_place(&mut w.lhs, &mut w.rhs, nv) {
            for i in 0..nv {
                w.rhs[i] = h * a[i];
            }
        }
        for i in 0..nv {
            w.v_new[i] = v[i] + w.rhs[i];
        }
        crate::model::integrate(&self.model, &y[..nq], &w.v_new, h, &mut w.q_new);
        y[..nq].copy_from_slice(&w.q_new);
        y[nq..nq + nv].copy_from_slice(&w.v_new);
        for i in nq + nv..n {
            y[i] += h * dy[i];
        }
        self.project(y);
        self.scratch = dy;
        self.implicit = Some(w);
    }
}

/// Scratch for [`System::step_linearly_implicit`], reused across steps.
#[derive(Debug, Clone)]
struct ImplicitWorkspace {
    k6: Vec<nalgebra::Matrix6<f64>>,
    d6: Vec<nalgebra::Matrix6<f64>>,
    active: Vec<bool>,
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
    fn new(nb: usize, nv: usize, nq: usize) -> Self {
        ImplicitWorkspace {
            k6: vec![nalgebra::Matrix6::zeros(); nb],
            d6: vec![nalgebra::Matrix6::zeros(); nb],
            active: vec![false; nb],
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
