//! The immutable multibody model (MuJoCo's model/data split): a tree of
//! joints, each carrying one body, in an order where parents come first.
//! Joint i connects body `parent[i]` (or the fixed world) to body i; its
//! placement is the joint frame at q = 0 in the parent joint's frame, and
//! the body's inertia is expressed in the joint frame.
//!
//! Joint kinds, with Pinocchio's conventions:
//! * revolute about any unit axis (nq = nv = 1); S = [0; a];
//! * prismatic along any unit axis (nq = nv = 1); S = [a; 0];
//! * free (6 DoF): q = [x, y, z, qx, qy, qz, qw] (translation in the parent
//!   frame, unit quaternion), v = [linear; angular] in the body's own frame
//!   (nq = 7, nv = 6), S = I₆.
//!
//! Universal and spherical joints are built as two or three revolute joints
//! about successive axes (a Cardan sequence, so their coordinates are joint
//! angles) with massless intermediate bodies; ABA handles those because the
//! articulated inertia of the subtree beyond them is not singular.

use nalgebra::{Quaternion, UnitQuaternion};

use crate::spatial::{Inertia, M3, Motion, Se3, V3};

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointKind {
    Revolute { axis: V3 },
    Prismatic { axis: V3 },
    Free,
}

impl JointKind {
    pub fn nq(&self) -> usize {
        match self {
            JointKind::Free => 7,
            _ => 1,
        }
    }
    pub fn nv(&self) -> usize {
        match self {
            JointKind::Free => 6,
            _ => 1,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Parent joint (body) index, `None` for the world.
    pub parent: Option<usize>,
    pub placement: Se3,
    pub idx_q: usize,
    pub idx_v: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub joints: Vec<Joint>,
    pub inertias: Vec<Inertia>,
    pub nq: usize,
    pub nv: usize,
    pub gravity: V3,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ModelError {
    #[error("joint `{joint}`: {message}")]
    Joint { joint: String, message: String },
    #[error("body `{body}`: {message}")]
    Body { body: String, message: String },
    #[error("{0}")]
    Structure(String),
}

impl Model {
    pub fn new(gravity: V3) -> Model {
        Model { joints: Vec::new(), inertias: Vec::new(), nq: 0, nv: 0, gravity }
    }

    /// Append a joint and its body; returns its index.
    pub fn add_joint(
        &mut self,
        name: &str,
        kind: JointKind,
        parent: Option<usize>,
        placement: Se3,
        inertia: Inertia,
    ) -> Result<usize, ModelError> {
        let err = |m: &str| ModelError::Joint { joint: name.into(), message: m.into() };
        if let Some(p) = parent
            && p >= self.joints.len()
        {
            return Err(err("its parent must come before it"));
        }
        let kind = match kind {
            JointKind::Revolute { axis } | JointKind::Prismatic { axis }
                if !(axis.norm() > 1e-12) || !axis.iter().all(|v| v.is_finite()) =>
            {
                return Err(err("its axis is zero or not finite"));
            }
            JointKind::Revolute { axis } => JointKind::Revolute { axis: axis.normalize() },
            JointKind::Prismatic { axis } => JointKind::Prismatic { axis: axis.normalize() },
            k => k,
        };
        check_inertia(&inertia).map_err(|m| ModelError::Body { body: name.into(), message: m })?;
        if self.joints.iter().any(|j| j.name == name) {
            return Err(err("the name is used twice"));
        }
        self.joints.push(Joint { name: name.into(), kind, parent, placement, idx_q: self.nq, idx_v: self.nv });
        self.inertias.push(inertia);
        self.nq += kind.nq();
        self.nv += kind.nv();
        Ok(self.joints.len() - 1)
    }

    /// The neutral configuration (zeros; identity quaternions).
    pub fn neutral(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.nq];
        for j in &self.joints {
            if j.kind == JointKind::Free {
                q[j.idx_q + 6] = 1.0;
            }
        }
        q
    }

    pub fn total_mass(&self) -> f64 {
        self.inertias.iter().map(|i| i.mass).sum()
    }
}

fn check_inertia(i: &Inertia) -> Result<(), String> {
    if !(i.mass >= 0.0 && i.mass.is_finite()) {
        return Err(format!("mass {} kg is not a non-negative number", i.mass));
    }
    let sym = (i.rot_inertia - i.rot_inertia.transpose()).abs().max();
    if sym > 1e-9 * i.rot_inertia.abs().max().max(1e-12) {
        return Err("rotational inertia is not symmetric".into());
    }
    let eig = i.rot_inertia.symmetric_eigenvalues();
    let tol = 1e-12 * eig.abs().max().max(1e-12);
    if eig.iter().any(|e| *e < -tol) {
        return Err(format!("rotational inertia has a negative principal moment ({:?})", eig.as_slice()));
    }
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    if a + b < c - tol || a + c < b - tol || b + c < a - tol {
        return Err(format!("principal moments {:?} violate the triangle inequality", eig.as_slice()));
    }
    Ok(())
}

/// The joint's own transform at configuration `q` (the joint's slice).
pub fn joint_transform(kind: &JointKind, q: &[f64]) -> Se3 {
    match kind {
        JointKind::Revolute { axis } => {
            let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(*axis), q[0]);
            Se3::new(r.into_inner(), V3::zeros())
        }
        JointKind::Prismatic { axis } => Se3::new(M3::identity(), axis * q[0]),
        JointKind::Free => {
            let quat = UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
            Se3::new(quat.to_rotation_matrix().into_inner(), V3::new(q[0], q[1], q[2]))
        }
    }
}

/// The joint's velocity S·q̇ as a spatial motion in its own frame.
pub fn joint_motion(kind: &JointKind, v: &[f64]) -> Motion {
    match kind {
        JointKind::Revolute { axis } => Motion::new(V3::zeros(), axis * v[0]),
        JointKind::Prismatic { axis } => Motion::new(axis * v[0], V3::zeros()),
        JointKind::Free => Motion::new(V3::new(v[0], v[1], v[2]), V3::new(v[3], v[4], v[5])),
    }
}

/// Column k of the joint's motion subspace S.
pub fn subspace_column(kind: &JointKind, k: usize) -> Motion {
    match kind {
        JointKind::Revolute { axis } => Motion::new(V3::zeros(), *axis),
        JointKind::Prismatic { axis } => Motion::new(*axis, V3::zeros()),
        JointKind::Free => {
            let mut v = [0.0; 6];
            v[k] = 1.0;
            Motion::new(V3::new(v[0], v[1], v[2]), V3::new(v[3], v[4], v[5]))
        }
    }
}

/// q ⊕ v·dt: the configuration after moving with velocity v for dt (the
/// free joint's quaternion by the exponential map of its local angular
/// velocity, its translation by the local linear velocity rotated).
pub fn integrate(model: &Model, q: &[f64], v: &[f64], dt: f64, out: &mut [f64]) {
    out.copy_from_slice(q);
    for j in &model.joints {
        let (iq, iv) = (j.idx_q, j.idx_v);
        match j.kind {
            JointKind::Free => {
                let quat = UnitQuaternion::from_quaternion(Quaternion::new(q[iq + 6], q[iq + 3], q[iq + 4], q[iq + 5]));
                let lin = V3::new(v[iv], v[iv + 1], v[iv + 2]) * dt;
                let ang = V3::new(v[iv + 3], v[iv + 4], v[iv + 5]) * dt;
                // SE(3) exponential of the local twist (Pinocchio's integrate).
                let theta = ang.norm();
                let (a, b) = if theta < 1e-8 {
                    (1.0 - theta * theta / 6.0, 0.5 - theta * theta / 24.0)
                } else {
                    (theta.sin() / theta, (1.0 - theta.cos()) / (theta * theta))
                };
                let c = if theta < 1e-8 { 1.0 / 6.0 - theta * theta / 120.0 } else { (1.0 - a) / (theta * theta) };
                let w = crate::spatial::skew(&ang);
                let vmat = M3::identity() + w * b + w * w * c;
                let _ = a;
                let dp = quat.to_rotation_matrix().into_inner() * (vmat * lin);
                let dq = UnitQuaternion::from_scaled_axis(ang);
                let new = quat * dq;
                out[iq] = q[iq] + dp.x;
                out[iq + 1] = q[iq + 1] + dp.y;
                out[iq + 2] = q[iq + 2] + dp.z;
                let qn = new.into_inner();
                out[iq + 3] = qn.i;
                out[iq + 4] = qn.j;
                out[iq + 5] = qn.k;
                out[iq + 6] = qn.w;
            }
            _ => out[iq] = q[iq] + v[iv] * dt,
        }
    }
}

/// q̇ from v: v itself for revolute and prismatic joints; for a free joint
/// the translation rate R·v_lin and the quaternion rate ½·q⊗(0, ω_local).
pub fn configuration_rate(model: &Model, q: &[f64], v: &[f64], dq: &mut [f64]) {
    for j in &model.joints {
        let (iq, iv) = (j.idx_q, j.idx_v);
        match j.kind {
            JointKind::Free => {
                let quat = Quaternion::new(q[iq + 6], q[iq + 3], q[iq + 4], q[iq + 5]);
                let unit = UnitQuaternion::from_quaternion(quat);
                let lin = unit.to_rotation_matrix() * V3::new(v[iv], v[iv + 1], v[iv + 2]);
                let w = Quaternion::new(0.0, v[iv + 3], v[iv + 4], v[iv + 5]);
                let qd = quat * w * 0.5;
                dq[iq..iq + 3].copy_from_slice(lin.as_slice());
                dq[iq + 3] = qd.i;
                dq[iq + 4] = qd.j;
                dq[iq + 5] = qd.k;
                dq[iq + 6] = qd.w;
            }
            _ => dq[iq] = v[iv],
        }
    }
}

/// Renormalise the free joints' quaternions in place.
pub fn normalize(model: &Model, q: &mut [f64]) {
    for j in &model.joints {
        if j.kind == JointKind::Free {
            let s = &mut q[j.idx_q + 3..j.idx_q + 7];
            let n = s.iter().map(|x| x * x).sum::<f64>().sqrt();
            s.iter_mut().for_each(|x| *x /= n);
        }
    }
}
