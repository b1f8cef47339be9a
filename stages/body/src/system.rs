//! A simulated system, split as MuJoCo splits `mjModel` and `mjData`:
//!
//! * [`SystemModel`] — what is simulated: the multibody [`Model`], the
//!   contact elements and their parameters, the wobbling masses, joint
//!   damping. Built once, never mutated by a simulation, so one model is
//!   shared by reference (`&` or `Arc`) by every simulation on every thread
//!   (Monte Carlo, calibration).
//! * [`SystemData`] — one simulation's workspace: the multibody algorithms'
//!   [`Data`], the generalized and external forces, the contact
//!   linearisation, the step's scratch, and the outputs of the last
//!   evaluation (ground reaction, centre of pressure, impulse). Allocated
//!   once per thread and reused; nothing allocates in a step.
//! * [`System`] — a simulation in progress: a model, a workspace and the
//!   actuation (muscles, controllers) with its own states, as an ODE in the
//!   state y = [q (nq), v (nv), extra states].
//!
//! A right-hand side and a step are short lists of named passes:
//! kinematics, contact, passive forces (wobbling masses, joint damping),
//! actuation, then either the assembly of forward dynamics (ABA) or, for
//! the linearly implicit step, the momentum rate (RNEA), the mass matrix
//! (CRBA), the implicit assembly, the solve, the impulse and the advance of
//! the states.

use crate::algorithms::{Data, aba, crba, forward_kinematics, point_jacobian, point_velocity, rnea};
use crate::contact::{ContactParameters, ground_force, ground_force_jacobians};
use crate::integrate::Ode;
use crate::model::{JointKind, Model, configuration_rate, integrate, normalize};
use crate::spatial::{Force, M3, V3, skew};
use crate::wobbling::Wobble;

mod rosenbrock;
pub use rosenbrock::{Adaptive, GAMMA as ROS2_GAMMA};

/// The fixed-step integrator of a simulation: [`System::step`] dispatches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// [`System::step_linearly_implicit`]: first order, one evaluation
    /// per step.
    #[default]
    Euler,
    /// [`System::step_rosenbrock2`]: second order (ROS2), two evaluations
    /// and one linearisation per step.
    Ros2,
}

impl Integrator {
    /// The name a parameter file and the command line use.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Euler => "euler",
            Integrator::Ros2 => "ros2",
        }
    }

    /// The integrator of a name ([`Integrator::name`]).
    pub fn parse(name: &str) -> Option<Integrator> {
        [Integrator::Euler, Integrator::Ros2].into_iter().find(|i| i.name() == name)
    }
}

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
    #[allow(clippy::too_many_arguments)] // the state as (q, v, x) and the outputs (τ, ẋ), as the ODE splits them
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

/// What is simulated: immutable during simulation, shared by every
/// simulation of it.
#[derive(Debug, Clone)]
pub struct SystemModel {
    pub model: Model,
    pub contacts: Vec<ContactPoint>,
    pub contact: ContactParameters,
    /// Elements with contact laws of their own (a heel pad under the
    /// heel's elements): element `i` uses `element_contact[i]` where it is
    /// `Some`, [`SystemModel::contact`] otherwise (and where the vector is
    /// shorter, as it is empty by default).
    pub element_contact: Vec<Option<ContactParameters>>,
    pub wobbles: Vec<Wobble>,
    /// Viscous damping on every revolute joint (N m s/rad), 0 by default;
    /// taken implicitly by [`System::step_linearly_implicit`], like the
    /// actuation's joint impedance. Prismatic joints (a wobbling mass's
    /// own spring–damper) and the free joint are left alone.
    pub joint_damping: f64,
}

impl SystemModel {
    /// The multibody model alone: no contacts, no wobbling masses, default
    /// contact parameters, no joint damping.
    pub fn new(model: Model) -> SystemModel {
        SystemModel {
            model,
            contacts: vec![],
            contact: ContactParameters::default(),
            element_contact: vec![],
            wobbles: vec![],
            joint_damping: 0.0,
        }
    }

    /// The contact law of element `i`.
    pub fn contact_of(&self, i: usize) -> &ContactParameters {
        self.element_contact.get(i).and_then(Option::as_ref).unwrap_or(&self.contact)
    }

    pub fn nq(&self) -> usize {
        self.model.nq
    }

    pub fn nv(&self) -> usize {
        self.model.nv
    }
}

/// One simulation's workspace and the outputs of its last evaluation.
/// Reusable across simulations of the same model ([`SystemData::reset`]
/// is applied when a [`System`] takes it), one per thread.
#[derive(Debug, Clone)]
pub struct SystemData {
    /// The multibody algorithms' workspace (kinematics, RNEA, CRBA, ABA).
    pub multibody: Data,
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
    tau: Vec<f64>,
    f_ext: Vec<Force>,
    zeros: Vec<f64>,
    /// The state's rate (the step's scratch; its velocity part holds M·a).
    dy: Vec<f64>,
    /// Per body: its origin's Jacobian in the current step (contact bodies).
    body_jac: Vec<Vec<f64>>,
    implicit: ImplicitWorkspace,
    /// While set, the contact pass also accumulates each body's contact
    /// stiffness and damping (for [`System::step_linearly_implicit`]).
    linearise: bool,
    /// Per body: the contacts' 6×6 stiffness ∂F/∂x and damping ∂F/∂v on its
    /// world-aligned twist at its origin, and whether any contact is active.
    k6: Vec<nalgebra::Matrix6<f64>>,
    d6: Vec<nalgebra::Matrix6<f64>>,
    active: Vec<bool>,
    /// [`System::step_rosenbrock2`]'s second-stage scratch.
    rosenbrock: rosenbrock::Rosenbrock2Workspace,
}

impl SystemData {
    pub fn new(system: &SystemModel) -> SystemData {
        let model = &system.model;
        let (n, nq, nv) = (model.joints.len(), model.nq, model.nv);
        SystemData {
            multibody: Data::new(model),
            grf: V3::zeros(),
            cop: V3::zeros(),
            ground_moment: V3::zeros(),
            impulse: (V3::zeros(), V3::zeros()),
            tau: vec![0.0; nv],
            f_ext: vec![Force::zero(); n],
            zeros: vec![0.0; nv],
            dy: Vec::new(),
            body_jac: vec![vec![0.0; 6 * nv]; n],
            implicit: ImplicitWorkspace::new(nv, nq),
            linearise: false,
            k6: vec![nalgebra::Matrix6::zeros(); n],
            d6: vec![nalgebra::Matrix6::zeros(); n],
            active: vec![false; n],
            rosenbrock: Default::default(),
        }
    }

    /// Forget the last simulation: outputs and the impulse to zero, the
    /// step's scratch cleared, so a reused workspace gives the same bits
    /// as a fresh one.
    pub fn reset(&mut self) {
        self.grf = V3::zeros();
        self.cop = V3::zeros();
        self.ground_moment = V3::zeros();
        self.impulse = (V3::zeros(), V3::zeros());
        self.dy.clear();
        self.linearise = false;
    }
}

/// A simulation in progress: a shared model, this simulation's workspace
/// and its actuation.
pub struct System<'a> {
    pub model: &'a SystemModel,
    pub data: &'a mut SystemData,
    pub actuation: Option<&'a mut dyn Actuation>,
}

impl<'a> System<'a> {
    /// A simulation of `model` in the workspace `data` (reset here), with
    /// no actuation.
    pub fn new(model: &'a SystemModel, data: &'a mut SystemData) -> System<'a> {
        data.reset();
        System { model, data, actuation: None }
    }

    /// The same, actuated (muscles, controllers).
    pub fn actuated(model: &'a SystemModel, data: &'a mut SystemData, actuation: &'a mut dyn Actuation) -> System<'a> {
        let mut s = System::new(model, data);
        s.actuation = Some(actuation);
        s
    }

    pub fn nq(&self) -> usize {
        self.model.model.nq
    }

    pub fn nv(&self) -> usize {
        self.model.model.nv
    }

    /// Kinematics pass: every body's pose and velocity at (q, v).
    fn kinematics(&mut self, q: &[f64], v: &[f64]) {
        let d = &mut *self.data;
        forward_kinematics(&self.model.model, &mut d.multibody, q, v, &d.zeros);
    }

    /// Contact pass: the contact elements' forces at the current kinematics
    /// (fills f_ext, grf, cop; with `linearise`, also k6, d6 and active).
    fn contact(&mut self) {
        let (m, d) = (self.model, &mut *self.data);
        d.f_ext.iter_mut().for_each(|f| *f = Force::zero());
        if d.linearise {
            // Only the bodies in contact at the last linearisation carry
            // nonzero blocks (the others were cleared when they left it).
            for b in 0..d.active.len() {
                if d.active[b] {
                    d.k6[b].fill(0.0);
                    d.d6[b].fill(0.0);
                    d.active[b] = false;
                }
            }
        }
        let (mut total, mut moment_z, mut moment) = (V3::zeros(), V3::zeros(), V3::zeros());
        for (i, c) in m.contacts.iter().enumerate() {
            let (p, vel) = point_velocity(&d.multibody, c.body, &c.point);
            if p.z >= 0.0 {
                continue;
            }
            let law = m.contact_of(i);
            let f = if d.linearise {
                // A point at r from the body origin moves with G·twist,
                // G = [I, −[r]×], so the body's blocks gain Gᵀ·∂F·G.
                let (f, dp, dvel) = ground_force_jacobians(law, &p, &vel);
                let r = p - d.multibody.o_m_i[c.body].pos;
                add_point_block(&mut d.k6[c.body], &dp, &r);
                add_point_block(&mut d.d6[c.body], &dvel, &r);
                d.active[c.body] = true;
                f
            } else {
                ground_force(law, &p, &vel)
            };
            if f == V3::zeros() {
                continue;
            }
            total += f;
            moment_z += V3::new(p.x * f.z, p.y * f.z, 0.0);
            moment += p.cross(&f);
            let rt = d.multibody.o_m_i[c.body].rot.transpose();
            let fl = rt * f;
            d.f_ext[c.body] += Force { lin: fl, ang: c.point.cross(&fl) };
        }
        d.grf = total;
        d.ground_moment = moment;
        d.cop = if total.z > 1e-9 { V3::new(moment_z.x / total.z, moment_z.y / total.z, 0.0) } else { V3::new(f64::NAN, f64::NAN, 0.0) };
    }

    /// Passive pass: the wobbling masses' spring–dampers and joint damping
    /// into tau (cleared first).
    fn passive(&mut self, q: &[f64], v: &[f64]) {
        let (m, d) = (self.model, &mut *self.data);
        d.tau.iter_mut().for_each(|t| *t = 0.0);
        for w in &m.wobbles {
            w.apply(&m.model, q, v, &mut d.tau);
        }
        if m.joint_damping > 0.0 {
            for j in &m.model.joints {
                if matches!(j.kind, JointKind::Revolute { .. }) {
                    d.tau[j.idx_v] -= m.joint_damping * v[j.idx_v];
                }
            }
        }
    }

    /// Everything of the right-hand side but the accelerations: kinematics,
    /// contact forces (f_ext), passive and actuation forces (tau), the
    /// configuration rate and the extra states' rates into `dy` (its
    /// velocity part is left alone).
    fn applied_forces(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let (nq, nv) = (self.nq(), self.nv());
        let (q, rest) = y.split_at(nq);
        let (v, x) = rest.split_at(nv);
        self.kinematics(q, v);
        self.contact();
        self.passive(q, v);
        let (dq, drest) = dy.split_at_mut(nq);
        let (_, dx) = drest.split_at_mut(nv);
        if let Some(a) = self.actuation.as_mut() {
            a.apply(&self.model.model, t, q, v, x, &mut self.data.tau, dx);
        }
        configuration_rate(&self.model.model, q, v, dq);
    }

    /// The ground reaction (the ground's force on the body, world axes) at
    /// a state, by the contact model at its positions and velocities: what
    /// the next step's contact pass will find there. Only the kinematics of
    /// the workspace is touched, which every step recomputes.
    pub fn ground_reaction(&mut self, y: &[f64]) -> V3 {
        let (nq, nv) = (self.nq(), self.nv());
        self.kinematics(&y[..nq], &y[nq..nq + nv]);
        let (m, d) = (self.model, &*self.data);
        let mut total = V3::zeros();
        for (i, c) in m.contacts.iter().enumerate() {
            let (p, vel) = point_velocity(&d.multibody, c.body, &c.point);
            if p.z < 0.0 {
                total += ground_force(m.contact_of(i), &p, &vel);
            }
        }
        total
    }

    /// The ground's impulse and angular impulse (about the world origin)
    /// integrated by the linearly implicit steps since the last call; resets
    /// them.
    pub fn take_impulse(&mut self) -> (V3, V3) {
        std::mem::replace(&mut self.data.impulse, (V3::zeros(), V3::zeros()))
    }
}

impl Ode for System<'_> {
    fn dim(&self) -> usize {
        self.nq() + self.nv() + self.actuation.as_ref().map_or(0, |a| a.states())
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let (nq, nv) = (self.nq(), self.nv());
        self.applied_forces(t, y, dy);
        let (q, v) = (&y[..nq], &y[nq..nq + nv]);
        let d = &mut *self.data;
        aba(&self.model.model, &mut d.multibody, q, v, &d.tau, Some(&d.f_ext));
        dy[nq..nq + nv].copy_from_slice(&d.multibody.ddq);
    }

    fn project(&self, y: &mut [f64]) {
        normalize(&self.model.model, &mut y[..self.model.model.nq]);
    }
}

impl System<'_> {
    /// One step of `integrator`.
    pub fn step(&mut self, integrator: Integrator, t: f64, y: &mut [f64], h: f64) {
        match integrator {
            Integrator::Euler => self.step_linearly_implicit(t, y, h),
            Integrator::Ros2 => self.step_rosenbrock2(t, y, h),
        }
    }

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
        let dy = self.linearised_stage(t, y, h);
        self.solve_implicit(y, &dy, h);
        self.accumulate_impulse(h);
        self.advance(y, &dy, h);
        self.data.dy = dy;
    }

    /// The passes up to the solve, shared by the Euler and ROS2 steps: the
    /// applied forces with the contacts linearised, the momentum rate, the
    /// mass matrix and the implicit assembly (M − h·D − h²·K and its right
    /// side) at (t, y). Returns the state's rate (its velocity part M·a),
    /// the workspace's scratch, to be handed back to `data.dy`.
    fn linearised_stage(&mut self, t: f64, y: &[f64], h: f64) -> Vec<f64> {
        let n = self.dim();
        let mut dy = std::mem::take(&mut self.data.dy);
        dy.resize(n, 0.0);
        self.data.linearise = true;
        self.applied_forces(t, y, &mut dy);
        self.data.linearise = false;
        self.momentum_rate(y, &mut dy);
        let nq = self.nq();
        crba(&self.model.model, &mut self.data.multibody, &y[..nq]);
        self.assemble_implicit(y, &dy, h);
        dy
    }

    /// Momentum-rate pass: M·a = τ − b(q, v, f_ext) into the velocity part
    /// of `dy`. RNEA at zero acceleration gives b, so the step needs no
    /// forward dynamics (CRBA gives M).
    fn momentum_rate(&mut self, y: &[f64], dy: &mut [f64]) {
        let (nq, nv) = (self.nq(), self.nv());
        let d = &mut *self.data;
        rnea(&self.model.model, &mut d.multibody, &y[..nq], &y[nq..nq + nv], &d.zeros, Some(&d.f_ext));
        for i in 0..nv {
            dy[nq + i] = d.tau[i] - d.multibody.tau[i];
        }
    }

    /// Implicit assembly: (M − h·D − h²·K) and h·(M·a + h·K·v), per contact
    /// body as Jᵀ·H₆·J with H₆ = h·D₆ + h²·K₆ (one product instead of two),
    /// and h·K·v as Jᵀ·K₆·(J·v); the actuation's joint impedance on the
    /// diagonal.
    fn assemble_implicit(&mut self, y: &[f64], dy: &[f64], h: f64) {
        let (nq, nv) = (self.nq(), self.nv());
        let nb = self.model.model.joints.len();
        let d = &mut *self.data;
        let w = &mut d.implicit;
        let (ma, v) = (&dy[nq..nq + nv], &y[nq..nq + nv]);
        for (i, row) in w.lhs.chunks_exact_mut(nv).enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = d.multibody.mass[(i, j)];
            }
        }
        w.kv.fill(0.0);
        for b in 0..nb {
            if !d.active[b] {
                continue;
            }
            point_jacobian(&self.model.model, &d.multibody, b, &V3::zeros(), &mut d.body_jac[b]);
            let jac = &d.body_jac[b];
            let cols: &mut Vec<usize> = &mut w.cols;
            cols.clear();
            cols.extend((0..nv).filter(|&c| (0..6).any(|r| jac[r * nv + c] != 0.0)));
            let h6 = d.d6[b] * h + d.k6[b] * (h * h);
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
            let k_twist = d.k6[b] * twist;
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
            for &(i, k, dmp) in a.joint_impedance() {
                w.lhs[i * nv + i] -= h * dmp + h * h * k;
                w.kv[i] += k * v[i];
            }
        }
        if self.model.joint_damping > 0.0 {
            for j in &self.model.model.joints {
                if matches!(j.kind, JointKind::Revolute { .. }) {
                    w.lhs[j.idx_v * nv + j.idx_v] += h * self.model.joint_damping;
                }
            }
        }
        for i in 0..nv {
            w.rhs[i] = h * (ma[i] + h * w.kv[i]);
        }
    }

    /// Solve pass: Δv into `rhs` and v + Δv into `v_new`. Singular (never
    /// for a positive definite M and dissipative contact): M alone.
    fn solve_implicit(&mut self, y: &[f64], dy: &[f64], h: f64) {
        let (nq, nv) = (self.nq(), self.nv());
        let d = &mut *self.data;
        let w = &mut d.implicit;
        if !solve_in_place(&mut w.lhs, &mut w.rhs, nv) {
            for i in 0..nv {
                for j in 0..nv {
                    w.lhs[i * nv + j] = d.multibody.mass[(i, j)];
                }
                w.rhs[i] = h * dy[nq + i];
            }
            solve_in_place(&mut w.lhs, &mut w.rhs, nv);
        }
        for i in 0..nv {
            w.v_new[i] = y[nq + i] + w.rhs[i];
        }
    }

    /// Impulse pass: the contact wrench the step integrated, per body the
    /// sampled wrench plus K₆·(h·J·v_new) + D₆·(J·Δv) (world-aligned, at
    /// the body origin; Gᵀ maps a point force to [f; r × f]), times h.
    fn accumulate_impulse(&mut self, h: f64) {
        let nv = self.nv();
        let nb = self.model.model.joints.len();
        let d = &mut *self.data;
        let w = &mut d.implicit;
        for b in 0..nb {
            if !d.active[b] {
                continue;
            }
            let jac = &d.body_jac[b];
            let mut twist_new = nalgebra::Vector6::<f64>::zeros();
            let mut twist_delta = nalgebra::Vector6::<f64>::zeros();
            for r in 0..6 {
                for c in 0..nv {
                    twist_new[r] += jac[r * nv + c] * w.v_new[c];
                    twist_delta[r] += jac[r * nv + c] * w.rhs[c];
                }
            }
            let extra = d.k6[b] * (twist_new * h) + d.d6[b] * twist_delta;
            let o = &d.multibody.o_m_i[b];
            let (f, m) = (o.rot * d.f_ext[b].lin + extra.fixed_rows::<3>(0), o.rot * d.f_ext[b].ang + extra.fixed_rows::<3>(3));
            d.impulse.0 += f * h;
            d.impulse.1 += (m + o.pos.cross(&f)) * h;
        }
    }

    /// Advance pass: q ← q ⊕ h·v_new, v ← v_new, and the extra states by
    /// Rosenbrock–Euler on their own diagonal,
    /// x ← x + h·(ẋ + h·dẋ/dt|ₓ)/(1 − h·∂ẋ/∂x): stable for stiff fibres,
    /// which then follow their musculotendon length without lag.
    fn advance(&mut self, y: &mut [f64], dy: &[f64], h: f64) {
        let (nq, nv) = (self.nq(), self.nv());
        let n = dy.len();
        let w = &mut self.data.implicit;
        integrate(&self.model.model, &y[..nq], &w.v_new, h, &mut w.q_new);
        y[..nq].copy_from_slice(&w.q_new);
        y[nq..nq + nv].copy_from_slice(&w.v_new);
        let (diagonal, forcing) = self.actuation.as_ref().map_or((&[][..], &[][..]), |a| a.rate_linearisation());
        for i in nq + nv..n {
            let k = i - nq - nv;
            let j = diagonal.get(k).copied().unwrap_or(0.0).min(0.0);
            let ft = forcing.get(k).copied().unwrap_or(0.0);
            y[i] += h * (dy[i] + h * ft) / (1.0 - h * j);
        }
        self.project(y);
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
#[inline(always)]
fn add_point_block(k6: &mut nalgebra::Matrix6<f64>, a: &M3, r: &V3) {
    let s = skew(r);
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

impl System<'_> {
    /// The force each body receives from its parent across its joint (local
    /// joint frame, about the joint origin; the full spatial wrench, the
    /// joint's constraint components included) in state `y` at time `t`:
    /// the accelerations of the dynamics, then RNEA with the contact forces.
    pub fn joint_wrenches(&mut self, t: f64, y: &[f64]) -> Vec<Force> {
        let (nq, nv) = (self.nq(), self.nv());
        let mut dy = vec![0.0; self.dim()];
        self.rhs(t, y, &mut dy);
        let a = dy[nq..nq + nv].to_vec();
        let d = &mut *self.data;
        rnea(&self.model.model, &mut d.multibody, &y[..nq], &y[nq..nq + nv], &a, Some(&d.f_ext));
        d.multibody.f.clone()
    }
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
