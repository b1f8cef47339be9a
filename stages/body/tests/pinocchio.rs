//! RNEA, ABA, CRBA, forward kinematics, joint forces and point Jacobians
//! against Pinocchio 4.1.0 on random URDF trees (tests/reference/
//! multibody.py → fixtures/multibody: 5–30 DoF, revolute joints with
//! arbitrary axes, prismatic and fixed joints, free-flyer roots). Within
//! 1e-9 of each quantity's largest magnitude.

use std::path::Path;

use nalgebra::DMatrix;
use serde_json::Value;
use stance_body::algorithms::{Data, aba, crba, forward_kinematics, point_jacobian, rnea};
use stance_body::spatial::V3;
use stance_body::urdf::{Root, parse};

fn nums(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[track_caller]
fn close(ours: &[f64], theirs: &[f64], what: &str) -> f64 {
    assert_eq!(ours.len(), theirs.len(), "{what}: length");
    let scale = theirs.iter().fold(1e-12f64, |m, v| m.max(v.abs()));
    let err = ours.iter().zip(theirs).map(|(a, b)| (a - b).abs()).fold(0.0f64, f64::max) / scale;
    assert!(err <= 1e-9, "{what}: relative error {err:e}\n ours   {ours:?}\n theirs {theirs:?}");
    err
}

#[test]
fn matches_pinocchio_on_random_trees() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/reference/fixtures/multibody");
    let mut worst: f64 = 0.0;
    let mut models = 0;
    for name in ["m0", "m1", "m2", "m3", "m4", "m5", "m6"] {
        let fx: Value = serde_json::from_str(&std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap()).unwrap();
        let urdf = std::fs::read_to_string(dir.join(fx["urdf"].as_str().unwrap())).unwrap();
        let root = if fx["free_flyer_root"].as_bool().unwrap_or(false) { Root::Free } else { Root::Fixed };
        let model = parse(&urdf, root).unwrap_or_else(|e| panic!("{name}: {e}"));
        let names: Vec<&str> = fx["joint_names"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
        assert_eq!(model.joints.iter().map(|j| j.name.as_str()).collect::<Vec<_>>(), names, "{name}: joint order");
        assert_eq!((model.nq as u64, model.nv as u64), (fx["nq"].as_u64().unwrap(), fx["nv"].as_u64().unwrap()));
        let mut d = Data::new(&model);
        let nv = model.nv;
        for (s, st) in fx["states"].as_array().unwrap().iter().enumerate() {
            let (q, v, tau, a) = (nums(&st["q"]), nums(&st["v"]), nums(&st["tau"]), nums(&st["a"]));
            let mut w = |x: f64| worst = worst.max(x);
            aba(&model, &mut d, &q, &v, &tau, None);
            w(close(&d.ddq, &nums(&st["aba"]), &format!("{name}[{s}] aba")));
            rnea(&model, &mut d, &q, &v, &a, None);
            w(close(&d.tau, &nums(&st["rnea"]), &format!("{name}[{s}] rnea")));
            let f: Vec<f64> = d.f.iter().flat_map(|f| f.to_vector().iter().copied().collect::<Vec<_>>()).collect();
            let theirs_f: Vec<f64> = st["f_local"].as_array().unwrap().iter().flat_map(nums).collect();
            w(close(&f, &theirs_f, &format!("{name}[{s}] joint forces")));
            crba(&model, &mut d, &q);
            let m: Vec<f64> = (0..nv * nv).map(|k| d.mass[(k / nv, k % nv)]).collect();
            w(close(&m, &nums(&st["crba"]), &format!("{name}[{s}] crba")));
            forward_kinematics(&model, &mut d, &q, &v, &a);
            let omi: Vec<f64> = d
                .o_m_i
                .iter()
                .flat_map(|x| {
                    let r = DMatrix::from_column_slice(3, 3, x.rot.as_slice());
                    let mut o: Vec<f64> = (0..9).map(|k| r[(k / 3, k % 3)]).collect();
                    o.extend(x.pos.iter());
                    o
                })
                .collect();
            let theirs_omi: Vec<f64> = st["oMi"].as_array().unwrap().iter().flat_map(nums).collect();
            w(close(&omi, &theirs_omi, &format!("{name}[{s}] placements")));
            let vl: Vec<f64> = d.v.iter().flat_map(|m| m.to_vector().iter().copied().collect::<Vec<_>>()).collect();
            w(close(&vl, &st["v_local"].as_array().unwrap().iter().flat_map(nums).collect::<Vec<_>>(), &format!("{name}[{s}] velocities")));
            let al: Vec<f64> = d.a.iter().flat_map(|m| m.to_vector().iter().copied().collect::<Vec<_>>()).collect();
            w(close(
                &al,
                &st["a_local"].as_array().unwrap().iter().flat_map(nums).collect::<Vec<_>>(),
                &format!("{name}[{s}] accelerations"),
            ));
            let mut jac = vec![0.0; 6 * nv];
            let last = model.joints.iter().position(|j| j.name == fx["jacobian_joint"].as_str().unwrap()).unwrap();
            point_jacobian(&model, &d, last, &V3::zeros(), &mut jac);
            w(close(&jac, &nums(&st["jacobian_last"]), &format!("{name}[{s}] jacobian")));
        }
        models += 1;
    }
    eprintln!("{models} models: worst relative difference from Pinocchio {worst:.1e}");
}
