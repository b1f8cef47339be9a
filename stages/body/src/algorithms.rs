//! Featherstone's (2008) recursive algorithms in local joint frames, as
//! Pinocchio computes them: forward kinematics, RNEA (inverse dynamics and
//! the full spatial force transmitted across each joint), CRBA (the joint-
//! space mass matrix) and ABA (forward dynamics), plus point kinematics and
//! point Jacobians. [`Data`] is the reusable workspace: nothing allocates
//! per call.

use nalgebra::{DMatrix, Matrix6, Vector6};

use crate::model::{JointKind, Model, joint_motion, joint_transform, subspace_column};
use crate::spatial::{Force, Inertia, Motion, Se3, V3};

/// Per-call results and scratch space for one model.
#[derive(Debug, Clone)]
pub struct Data {
    /// Joint frame in the parent joint's frame, at the current q.
    pub li_m_i: Vec<Se3>,
    /// Joint frame in the world.
    pub o_m_i: Vec<Se3>,
    /// Spatial velocity of each body, local frame.
    pub v: Vec<Motion>,
    /// Spatial acceleration of each body, local frame (gravity not
    /// included, as Pinocchio's `data.a`).
    pub a: Vec<Motion>,
    /// Force transmitted from the parent to each body across its joint
    /// (local frame, about the joint origin), after [`rnea`].
    pub f: Vec<Force>,
    pub tau: Vec<f64>,
    pub ddq: Vec<f64>,
    pub mass: DMatrix<f64>,
    a_gf: Vec<Motion>,
    c: Vec<Motion>,
    ia: Vec<Matrix6<f64>>,
    pa: Vec<Vector6<f64>>,
    u6: Vec<Matrix6<f64>>,
    dinv6: Vec<Matrix6<f64>>,
    uu: Vec<Vector6<f64>>,
    ucol: Vec<Vector6<f64>>,
    dinv: Vec<f64>,
    composite: Vec<Inertia>,
}

impl Data {
    pub fn new(model: &Model) -> Data {
        let n = model.joints.len();
        Data {
            li_m_i: vec![Se3::identity(); n],
            o_m_i: vec![Se3::identity(); n],
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            tau: vec![0.0; model.nv],
            ddq: vec![0.0; model.nv],
            mass: DMatrix::zeros(model.nv, model.nv),
            a_gf: vec![Motion::zero(); n],
            c: vec![Motion::zero(); n],
            ia: vec![Matrix6::zeros(); n],
            pa: vec![Vector6::zeros(); n],
            u6: vec![Matrix6::zeros(); n],
            dinv6: vec![Matrix6::zeros(); n],
            uu: vec![Vector6::zeros(); n],
            ucol: vec![Vector6::zeros(); n],
            dinv: vec![0.0; n],
            composite: vec![Inertia::zero(); n],
        }
    }
}

fn gravity_motion(model: &Model) -> Motion {
    Motion::new(-model.gravity, V3::zeros())
}

fn q_slice<'a>(model: &Model, i: usize, q: &'a [f64]) -> &'a [f64] {
    let j = &model.joints[i];
    &q[j.idx_q..j.idx_q + j.kind.nq()]
}

fn v_slice<'a>(model: &Model, i: usize, v: &'a [f64]) -> &'a [f64] {
    let j = &model.joints[i];
    &v[j.idx_v..j.idx_v + j.kind.nv()]
}

/// Joint i's placement, world pose and velocity from its parent's (already
/// computed), and its acceleration from the parent's acceleration
/// `parent_acc` (parent frame).
fn forward_step(model: &Model, data: &mut Data, i: usize, q: &[f64], v: &[f64], a: &[f64], parent_acc: Motion) -> Motion {
    let j = &model.joints[i];
    data.li_m_i[i] = j.placement.compose(&joint_transform(&j.kind, q_slice(model, i, q)));
    let vj = joint_motion(&j.kind, v_slice(model, i, v));
    let aj = joint_motion(&j.kind, v_slice(model, i, a));
    let (vp, op) = match j.parent {
        Some(p) => (data.v[p], data.o_m_i[p]),
        None => (Motion::zero(), Se3::identity()),
    };
    data.o_m_i[i] = op.compose(&data.li_m_i[i]);
    data.v[i] = data.li_m_i[i].act_inv_motion(&vp) + vj;
    data.li_m_i[i].act_inv_motion(&parent_acc) + aj + data.v[i].cross(&vj)
}

/// Placements, velocities and accelerations (without gravity) of every body.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: &[f64]) {
    for i in 0..model.joints.len() {
        let ap = model.joints[i].parent.map_or(Motion::zero(), |p| data.a[p]);
        data.a[i] = forward_step(model, data, i, q, v, a, ap);
    }
}

/// Inverse dynamics: τ = M(q)q̈ + C(q, q̇)q̇ + g(q) − Σ Jᵀf_ext. `f_ext` (if
/// given) are external forces on each body, local frame. Fills `data.tau`
/// and the transmitted joint forces `data.f`.
pub fn rnea(model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: &[f64], f_ext: Option<&[Force]>) {
    let g = gravity_motion(model);
    for i in 0..model.joints.len() {
        // The root's "parent" accelerates at −g: gravity as a fictitious
        // acceleration of the world (Featherstone's trick).
        let ap = model.joints[i].parent.map_or(g, |p| data.a_gf[p]);
        data.a_gf[i] = forward_step(model, data, i, q, v, a, ap);
        let inertia = &model.inertias[i];
        data.f[i] = inertia.apply(&data.a_gf[i]) + data.v[i].cross_force(&inertia.apply(&data.v[i]));
        if let Some(fe) = f_ext {
            data.f[i] = data.f[i] - fe[i];
        }
    }
    for i in (0..model.joints.len()).rev() {
        let j = &model.joints[i];
        for k in 0..j.kind.nv() {
            data.tau[j.idx_v + k] = subspace_column(&j.kind, k).dot(&data.f[i]);
        }
        if let Some(p) = j.parent {
            let fp = data.li_m_i[i].act_force(&data.f[i]);
            data.f[p] += fp;
        }
    }
}

/// The joint-space mass matrix M(q) into `data.mass` (both triangles).
pub fn crba(model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.joints.len();
    for i in 0..n {
        let j = &model.joints[i];
        data.li_m_i[i] = j.placement.compose(&joint_transform(&j.kind, q_slice(model, i, q)));
        data.composite[i] = model.inertias[i];
    }
    for i in (0..n).rev() {
        let ji = &model.joints[i];
        for k in 0..ji.kind.nv() {
            let mut f = data.composite[i].apply(&subspace_column(&ji.kind, k));
            let col = ji.idx_v + k;
            for k2 in 0..ji.kind.nv() {
                data.mass[(ji.idx_v + k2, col)] = subspace_column(&ji.kind, k2).dot(&f);
            }
            let mut jj = i;
            while let Some(p) = model.joints[jj].parent {
                f = data.li_m_i[jj].act_force(&f);
                let jp = &model.joints[p];
                for k2 in 0..jp.kind.nv() {
                    let m = subspace_column(&jp.kind, k2).dot(&f);
                    data.mass[(jp.idx_v + k2, col)] = m;
                    data.mass[(col, jp.idx_v + k2)] = m;
                }
                jj = p;
            }
        }
        if let Some(p) = ji.parent {
            let moved = data.composite[i].transformed(&data.li_m_i[i]);
            data.composite[p] = data.composite[p].add(&moved);
        }
    }
}

/// The force transform child → parent as a 6×6 matrix: [R, 0; [p]×R, R].
fn force_matrix(x: &Se3) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&x.rot);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(crate::spatial::skew(&x.pos) * x.rot));
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&x.rot);
    m
}

fn motion_of(v: &Vector6<f64>) -> Motion {
    Motion::from_vector(v)
}

/// Forward dynamics: q̈ = M⁻¹(τ − C q̇ − g + Σ Jᵀ f_ext), into `data.ddq`
/// (also fills `data.v`, `data.a` without gravity and the placements).
pub fn aba(model: &Model, data: &mut Data, q: &[f64], v: &[f64], tau: &[f64], f_ext: Option<&[Force]>) {
    let n = model.joints.len();
    for i in 0..n {
        let j = &model.joints[i];
        data.li_m_i[i] = j.placement.compose(&joint_transform(&j.kind, q_slice(model, i, q)));
        let vj = joint_motion(&j.kind, v_slice(model, i, v));
        let (vp, op) = match j.parent {
            Some(p) => (data.v[p], data.o_m_i[p]),
            None => (Motion::zero(), Se3::identity()),
        };
        data.o_m_i[i] = op.compose(&data.li_m_i[i]);
        data.v[i] = data.li_m_i[i].act_inv_motion(&vp) + vj;
        data.c[i] = data.v[i].cross(&vj);
        let inertia = &model.inertias[i];
        data.ia[i] = inertia.matrix();
        let mut pa = data.v[i].cross_force(&inertia.apply(&data.v[i]));
        if let Some(fe) = f_ext {
            pa = pa - fe[i];
        }
        data.pa[i] = pa.to_vector();
    }
    for i in (0..n).rev() {
        let j = &model.joints[i];
        let ia = data.ia[i];
        let (ia_a, pa_a);
        match j.kind {
            JointKind::Free => {
                let dinv = ia.try_inverse().unwrap_or_else(Matrix6::zeros);
                let u: Vector6<f64> = Vector6::from_column_slice(&tau[j.idx_v..j.idx_v + 6]) - data.pa[i];
                data.u6[i] = ia;
                data.dinv6[i] = dinv;
                data.uu[i] = u;
                ia_a = Matrix6::zeros();
                // Ia = IA − U·D⁻¹·Uᵀ = 0 and U·D⁻¹·u = u for S = I₆.
                pa_a = data.pa[i] + u;
            }
            _ => {
                let s = subspace_column(&j.kind, 0).to_vector();
                let u_col = ia * s;
                let d = s.dot(&u_col);
                let dinv = if d.abs() > 0.0 { 1.0 / d } else { 0.0 };
                let u = tau[j.idx_v] - s.dot(&data.pa[i]);
                data.ucol[i] = u_col;
                data.dinv[i] = dinv;
                data.uu[i][0] = u;
                ia_a = ia - u_col * u_col.transpose() * dinv;
                pa_a = data.pa[i] + ia_a * data.c[i].to_vector() + u_col * (u * dinv);
            }
        }
        if let Some(p) = j.parent {
            let xf = force_matrix(&data.li_m_i[i]);
            data.ia[p] += xf * ia_a * xf.transpose();
            data.pa[p] += xf * pa_a;
        }
    }
    let g = gravity_motion(model);
    for i in 0..n {
        let j = &model.joints[i];
        let ap = match j.parent {
            Some(p) => data.a_gf[p],
            None => g,
        };
        let a_prime = (data.li_m_i[i].act_inv_motion(&ap) + data.c[i]).to_vector();
        match j.kind {
            JointKind::Free => {
                let qdd = data.dinv6[i] * (data.uu[i] - data.u6[i].transpose() * a_prime);
                data.ddq[j.idx_v..j.idx_v + 6].copy_from_slice(qdd.as_slice());
                data.a_gf[i] = motion_of(&(a_prime + qdd));
            }
            _ => {
                let s = subspace_column(&j.kind, 0).to_vector();
                let qdd = data.dinv[i] * (data.uu[i][0] - data.ucol[i].dot(&a_prime));
                data.ddq[j.idx_v] = qdd;
                data.a_gf[i] = motion_of(&(a_prime + s * qdd));
            }
        }
    }
    // Accelerations without gravity, as forward kinematics reports them.
    for i in 0..n {
        let gi = data.o_m_i[i].act_inv_motion(&g);
        data.a[i] = data.a_gf[i] - gi;
    }
}

/// World position, velocity and classical acceleration of a point fixed to
/// body `i` (local coordinates), after [`forward_kinematics`] or [`aba`].
pub fn point_kinematics(data: &Data, i: usize, p_local: &V3) -> (V3, V3, V3) {
    let o = &data.o_m_i[i];
    let (v, a) = (data.v[i], data.a[i]);
    let vp = v.lin + v.ang.cross(p_local);
    let ap = a.lin + a.ang.cross(p_local) + v.ang.cross(&vp);
    (o.transform_point(p_local), o.rot * vp, o.rot * ap)
}

/// World position and velocity of a point on body `i` ([`point_kinematics`]
/// without the acceleration).
pub fn point_velocity(data: &Data, i: usize, p_local: &V3) -> (V3, V3) {
    let o = &data.o_m_i[i];
    let v = data.v[i];
    (o.transform_point(p_local), o.rot * (v.lin + v.ang.cross(p_local)))
}

/// The 6 × nv Jacobian of a point on body `i` in world-aligned axes at the
/// point ([linear; angular], Pinocchio's LOCAL_WORLD_ALIGNED), into `jac`
/// (row-major 6 × nv); needs the placements of the current q.
pub fn point_jacobian(model: &Model, data: &Data, i: usize, p_local: &V3, jac: &mut [f64]) {
    let nv = model.nv;
    jac.iter_mut().for_each(|x| *x = 0.0);
    let p_world = data.o_m_i[i].transform_point(p_local);
    let mut k = Some(i);
    while let Some(jj) = k {
        let j = &model.joints[jj];
        for c in 0..j.kind.nv() {
            let m = data.o_m_i[jj].act_motion(&subspace_column(&j.kind, c));
            let lin = m.lin + m.ang.cross(&p_world);
            let col = j.idx_v + c;
            for r in 0..3 {
                jac[r * nv + col] = lin[r];
                jac[(r + 3) * nv + col] = m.ang[r];
            }
        }
        k = j.parent;
    }
}

/// Kinetic plus gravitational potential energy (gravity along
/// `model.gravity`), after [`forward_kinematics`].
pub fn energy(model: &Model, data: &Data) -> f64 {
    let mut e = 0.0;
    for (i, inertia) in model.inertias.iter().enumerate() {
        let v = data.v[i];
        e += 0.5 * v.dot(&inertia.apply(&v));
        let com_world = data.o_m_i[i].transform_point(&inertia.com);
        e -= inertia.mass * model.gravity.dot(&com_world);
    }
    e
}

/// The whole model's centre of mass and its velocity (world), after
/// [`forward_kinematics`].
pub fn centre_of_mass(model: &Model, data: &Data) -> (V3, V3) {
    let (mut x, mut v, mut m) = (V3::zeros(), V3::zeros(), 0.0);
    for (i, inertia) in model.inertias.iter().enumerate() {
        let (p, pv) = point_velocity(data, i, &inertia.com);
        x += p * inertia.mass;
        v += pv * inertia.mass;
        m += inertia.mass;
    }
    (x / m, v / m)
}
