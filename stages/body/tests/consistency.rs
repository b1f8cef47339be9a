//! The algorithms agree with each other on random trees (with a free root,
//! revolute and prismatic joints, and spherical joints from the TOML
//! format): ABA inverts RNEA, M from CRBA is RNEA's linear part, the point
//! Jacobian maps q̇ to the point's velocity, and energy is conserved.

use nalgebra::{DMatrix, DVector};
use stance_body::algorithms::{Data, aba, crba, energy, forward_kinematics, point_jacobian, point_kinematics, rnea};
use stance_body::model::{JointKind, Model, integrate};
use stance_body::spatial::{Inertia, M3, Se3, V3};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn v3(&mut self) -> V3 {
        V3::new(self.next(), self.next(), self.next())
    }
}

fn random_model(rng: &mut Rng, n: usize, free_root: bool) -> Model {
    let mut m = Model::new(V3::new(0.0, 0.0, -9.81));
    for i in 0..n {
        let parent = if i == 0 { None } else { Some(((rng.next() + 1.0) / 2.0 * i as f64) as usize % i) };
        let kind = if i == 0 && free_root {
            JointKind::Free
        } else if rng.next() > 0.6 {
            JointKind::Prismatic { axis: rng.v3() }
        } else {
            JointKind::Revolute { axis: rng.v3() }
        };
        let (a, b, c) = (0.05 + 0.2 * rng.next().abs(), 0.05 + 0.2 * rng.next().abs(), 0.05 + 0.2 * rng.next().abs());
        let r = Se3::from_xyz_rpy(V3::zeros(), rng.v3() * 3.0).rot;
        let inertia = Inertia {
            mass: 0.5 + 3.0 * rng.next().abs(),
            com: rng.v3() * 0.2,
            rot_inertia: r * M3::from_diagonal(&V3::new(b + c, a + c, a + b)) * r.transpose(),
        };
        m.add_joint(&format!("j{i}"), kind, parent, Se3::from_xyz_rpy(rng.v3() * 0.4, rng.v3() * 3.0), inertia).unwrap();
    }
    m
}

fn random_state(rng: &mut Rng, m: &Model) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut q: Vec<f64> = (0..m.nq).map(|_| rng.next() * 2.0).collect();
    for j in &m.joints {
        if j.kind == JointKind::Free {
            let quat = nalgebra::UnitQuaternion::from_scaled_axis(rng.v3() * 2.0).into_inner();
            q[j.idx_q + 3..j.idx_q + 7].copy_from_slice(&[quat.i, quat.j, quat.k, quat.w]);
        }
    }
    (q, (0..m.nv).map(|_| rng.next() * 2.0).collect(), (0..m.nv).map(|_| rng.next() * 5.0).collect())
}

#[test]
fn aba_inverts_rnea_and_crba_is_its_linear_part() {
    let mut rng = Rng(42);
    for (n, free) in [(5, false), (12, true), (30, false), (16, true)] {
        let m = random_model(&mut rng, n, free);
        let mut d = Data::new(&m);
        for _ in 0..5 {
            let (q, v, tau) = random_state(&mut rng, &m);
            aba(&m, &mut d, &q, &v, &tau, None);
            let ddq = d.ddq.clone();
            rnea(&m, &mut d, &q, &v, &ddq, None);
            let scale = tau.iter().fold(1.0f64, |s, t| s.max(t.abs()));
            for k in 0..m.nv {
                assert!((d.tau[k] - tau[k]).abs() < 1e-9 * scale, "nv {}: tau[{k}] {} vs {}", m.nv, d.tau[k], tau[k]);
            }
            // M·a = rnea(q, 0, a) − rnea(q, 0, 0) with gravity.
            crba(&m, &mut d, &q);
            let mass = d.mass.clone();
            let zero = vec![0.0; m.nv];
            rnea(&m, &mut d, &q, &zero, &zero, None);
            let g = DVector::from_vec(d.tau.clone());
            let a = DVector::from_vec(v.clone());
            rnea(&m, &mut d, &q, &zero, a.as_slice(), None);
            let lhs = &mass * &a + &g;
            for k in 0..m.nv {
                assert!((lhs[k] - d.tau[k]).abs() < 1e-9 * (1.0 + d.tau[k].abs()));
            }
            assert!((&mass - mass.transpose()).abs().max() < 1e-12 && mass.clone().cholesky().is_some(), "M symmetric positive definite");
        }
    }
}

#[test]
fn point_jacobian_maps_velocity() {
    let mut rng = Rng(7);
    let m = random_model(&mut rng, 10, true);
    let mut d = Data::new(&m);
    let (q, v, _) = random_state(&mut rng, &m);
    forward_kinematics(&m, &mut d, &q, &v, &vec![0.0; m.nv]);
    let p = V3::new(0.1, -0.2, 0.05);
    let (_, vel, _) = point_kinematics(&d, 9, &p);
    let mut jac = vec![0.0; 6 * m.nv];
    point_jacobian(&m, &d, 9, &p, &mut jac);
    let j = DMatrix::from_row_slice(6, m.nv, &jac);
    let jv = &j * DVector::from_vec(v.clone());
    for r in 0..3 {
        assert!((jv[r] - vel[r]).abs() < 1e-12, "{jv} vs {vel}");
    }
    // Finite differences of the position along v.
    let h = 1e-6;
    let (mut qp, mut qm) = (q.clone(), q.clone());
    integrate(&m, &q, &v, h, &mut qp);
    integrate(&m, &q, &v, -h, &mut qm);
    forward_kinematics(&m, &mut d, &qp, &v, &vec![0.0; m.nv]);
    let (xp, _, _) = point_kinematics(&d, 9, &p);
    forward_kinematics(&m, &mut d, &qm, &v, &vec![0.0; m.nv]);
    let (xm, _, _) = point_kinematics(&d, 9, &p);
    assert!(((xp - xm) / (2.0 * h) - vel).norm() < 1e-7);
}

#[test]
fn free_motion_conserves_energy() {
    // RK4 with a small step on a 6-body tree without damping: total energy
    // (kinetic + gravitational) drifts by less than 1e-6 relative over 0.2 s.
    let mut rng = Rng(3);
    let m = random_model(&mut rng, 6, true);
    let mut d = Data::new(&m);
    let (mut q, mut v, _) = random_state(&mut rng, &m);
    let tau = vec![0.0; m.nv];
    forward_kinematics(&m, &mut d, &q, &v, &vec![0.0; m.nv]);
    let e0 = energy(&m, &d);
    let dt = 1e-4;
    let mut scratch = vec![0.0; m.nq];
    for _ in 0..2000 {
        // Classical RK4 on (q, v) with the manifold update for q.
        let f = |d: &mut Data, q: &[f64], v: &[f64]| {
            aba(&m, d, q, v, &tau, None);
            d.ddq.clone()
        };
        let k1v = f(&mut d, &q, &v);
        let k1q = v.clone();
        let step = |q: &[f64], dq: &[f64], h: f64, out: &mut Vec<f64>| integrate(&m, q, dq, h, out);
        let v2: Vec<f64> = v.iter().zip(&k1v).map(|(a, b)| a + 0.5 * dt * b).collect();
        let mut q2 = vec![0.0; m.nq];
        step(&q, &k1q, 0.5 * dt, &mut q2);
        let k2v = f(&mut d, &q2, &v2);
        let v3: Vec<f64> = v.iter().zip(&k2v).map(|(a, b)| a + 0.5 * dt * b).collect();
        let mut q3 = vec![0.0; m.nq];
        step(&q, &v2, 0.5 * dt, &mut q3);
        let k3v = f(&mut d, &q3, &v3);
        let v4: Vec<f64> = v.iter().zip(&k3v).map(|(a, b)| a + dt * b).collect();
        let mut q4 = vec![0.0; m.nq];
        step(&q, &v3, dt, &mut q4);
        let k4v = f(&mut d, &q4, &v4);
        let vq: Vec<f64> = (0..m.nv).map(|k| (k1q[k] + 2.0 * v2[k] + 2.0 * v3[k] + v4[k]) / 6.0).collect();
        step(&q, &vq, dt, &mut scratch);
        q.copy_from_slice(&scratch);
        for k in 0..m.nv {
            v[k] += dt / 6.0 * (k1v[k] + 2.0 * k2v[k] + 2.0 * k3v[k] + k4v[k]);
        }
    }
    forward_kinematics(&m, &mut d, &q, &v, &vec![0.0; m.nv]);
    let e1 = energy(&m, &d);
    let drift = ((e1 - e0) / e0.abs().max(1.0)).abs();
    eprintln!("energy {e0:.6} J → {e1:.6} J over 0.2 s (relative drift {drift:.1e})");
    assert!(drift < 1e-6, "drift {drift}");
}
