//! A simulated system: the multibody model with foot–ground contact
//! elements, wobbling masses, joint torques and (optionally) muscles, as an
//! ODE in the state y = [q (nq), v (nv), extra states].

use nalgebra::{DMatrix, DVector};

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
}

impl<'a> System<'a> {
    pub fn new(model: Model) -> System<'a> {
        let data = Data::new(&model);
        let (n, nv) = (model.joints.len(), model.nv);
        System { model, data, contacts: vec![], contact: ContactParameters::default(), wobbles: vec![], joint_damping: 0.0, actuation: None, tau: vec![0.0; nv], f_ext: vec![Force::zero(); n], zeros: vec![0.0; nv], grf: V3::zeros(), cop: V3::zeros(), scratch: Vec::new(), jac: vec![0.0; 6 * nv] }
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
        let mut dy = std::mem::take(&mut self.scratch);
        dy.resize(n, 0.0);
        self.rhs(t, y, &mut dy);
        let (q, v) = (&y[..nq], &y[nq..nq + nv]);
        // The placements and velocities of this state (aba left them).
        // Each body's contacts add to a 6×6 stiffness and damping on its
        // world-aligned twist at its origin: a point at r from the origin
        // moves with G·twist, G = [I, −[r]×], so K₆ += Gᵀ·∂F/∂p·G.
        let nb = self.model.joints.len();
        let mut k6 = vec![nalgebra::Matrix6::<f64>::zeros(); nb];
        let mut d6 = vec![nalgebra::Matrix6::<f64>::zeros(); nb];
        let mut active = vec![false; nb];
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
            k6[c.body] += g.transpose() * dp * g;
            d6[c.body] += g.transpose() * dvel * g;
            active[c.body] = true;
        }
        let mut k = DMatrix::<f64>::zeros(nv, nv);
        let mut d = DMatrix::<f64>::zeros(nv, nv);
        for b in (0..nb).filter(|&b| active[b]) {
            point_jacobian(&self.model, &self.data, b, &V3::zeros(), &mut self.jac);
            let j = DMatrix::from_row_slice(6, nv, &self.jac);
            let (kj, dj) = (DMatrix::from_column_slice(6, 6, k6[b].as_slice()) * &j, DMatrix::from_column_slice(6, 6, d6[b].as_slice()) * &j);
            k += j.transpose() * kj;
            d += j.transpose() * dj;
        }
        crba(&self.model, &mut self.data, q);
        let m = &self.data.mass;
        let a = DVector::from_column_slice(&dy[nq..nq + nv]);
        let vv = DVector::from_column_slice(v);
        let rhs = (m * &a + &k * &vv * h) * h;
        let lhs = m - &d * h - &k * (h * h);
        let dv = lhs.lu().solve(&rhs).unwrap_or_else(|| &a * h);
        let v_new: Vec<f64> = (0..nv).map(|i| v[i] + dv[i]).collect();
        let mut q_new = vec![0.0; nq];
        crate::model::integrate(&self.model, q, &v_new, h, &mut q_new);
        y[..nq].copy_from_slice(&q_new);
        y[nq..nq + nv].copy_from_slice(&v_new);
        for i in nq + nv..n {
            y[i] += h * dy[i];
        }
        self.project(y);
        self.scratch = dy;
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
