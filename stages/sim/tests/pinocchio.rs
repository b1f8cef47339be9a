//! RNEA, ABA, CRBA, forward kinematics, joint forces and point Jacobians
//! against Pinocchio 4.1.0 on random URDF trees (tests/reference/
//! multibody.py → fixtures/multibody: 5–30 DoF, revolute joints with
//! arbitrary axes, prismatic and fixed joints, free-flyer roots). Within
//! 1e-9 of each quantity's largest magnitude.

use std::path::Path;

use nalgebra::DMatrix;
use serde_json::Value;
use stance_sim::algorithms::{Data, aba, crba, forward_kinematics, point_jacobian, rnea};
use stance_sim::spatial::V3;
use stance_sim::urdf::{Root, parse};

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
            let omi: Vec<f64> = d.o_m_i.iter().flat_map(|x| { let r = DMatrix::from_column_slice(3, 3, x.rot.as_slice()); let mut o: Vec<f64> = (0..9).map(|k| r[(k / 3, k % 3)]).collect(); o.extend(x.pos.iter()); o }).collect();
            let theirs_omi: Vec<f64> = st["oMi"].as_array().unwrap().iter().flat_map(nums).collect();
            w(close(&omi, &theirs_omi, &format!("{name}[{s}] placements")));
            let vl: Vec<f64> = d.v.iter().flat_map(|m| m.to_vector().iter().copied().collect::<Vec<_>>()).collect();
            w(close(&vl, &st["v_local"].as_array().unwrap().iter().flat_map(nums).collect::<Vec<_>>(), &format!("{name}[{s}] velocities")));
            let al: Vec<f64> = d.a.iter().flat_map(|m| m.to_vector().iter().copied().collect::<Vec<_>>()).collect();
            w(close(&al, &st["a_local"].as_array().unwrap().iter().flat_map(nums).collect::<Vec<_>>(), &format!("{name}[{s}] accelerations")));
            let mut jac = vec![0.0; 6 * nv];
            let last = model.joints.iter().position(|j| j.name == fx["jacobian_joint"].as_str().unwrap()).unwrap();
            point_jacobian(&model, &d, last, &V3::zeros(), &mut jac);
            w(close(&jac, &nums(&st["jacobian_last"]), &format!("{name}[{s}] jacobian")));
        }
        models += 1;
    }
    eprintln!("{models} models: worst relative difference from Pinocchio {worst:.1e}");
}

/// `stance-sim dynamics` on a states table of the free-flyer model.
#[test]
fn dynamics_command_writes_pinocchios_numbers() {
    use std::collections::HashMap;
    use std::sync::Arc;
    use arrow_array::{ArrayRef, Float64Array, RecordBatch};
    use arrow_schema::{DataType, Field, Schema};
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/reference/fixtures/multibody");
    let fx: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("m4.json")).unwrap()).unwrap();
    let states = fx["states"].as_array().unwrap();
    let (nq, nv) = (fx["nq"].as_u64().unwrap() as usize, fx["nv"].as_u64().unwrap() as usize);
    let mut fields = Vec::new();
    let mut cols: Vec<ArrayRef> = Vec::new();
    for (prefix, key, n) in [("q", "q", nq), ("v", "v", nv), ("tau", "tau", nv), ("a", "a", nv)] {
        for k in 0..n {
            let meta: HashMap<String, String> = [("unit".to_string(), "SI".to_string()), ("role".to_string(), "value".to_string())].into_iter().collect();
            fields.push(Field::new(format!("{prefix}{k}"), DataType::Float64, false).with_metadata(meta));
            cols.push(Arc::new(Float64Array::from(states.iter().map(|s| nums(&s[key])[k]).collect::<Vec<_>>())));
        }
    }
    let tmp = std::env::temp_dir().join(format!("stance-sim-dyn-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let input = tmp.join("states.parquet");
    stance_table::write_named(&input, "states", &RecordBatch::try_new(Arc::new(Schema::new(fields)), cols).unwrap(), &stance_table::Provenance::new("test", "0", serde_json::json!({}))).unwrap();
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_stance-sim"))
            .args(["dynamics", "--model"])
            .arg(dir.join("m4.urdf"))
            .args(extra)
            .arg("--states")
            .arg(&input)
            .arg("--out")
            .arg(tmp.join("out.parquet"))
            .output()
            .unwrap()
    };
    let o = run(&["--free-root"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = stance_table::read_table(&tmp.join("out.parquet")).unwrap();
    for (r, st) in states.iter().enumerate() {
        let aba_ours: Vec<f64> = (0..nv).map(|k| t.f64(&format!("aba_a{k}")).unwrap().value(r)).collect();
        close(&aba_ours, &nums(&st["aba"]), "cli aba");
        let rnea_ours: Vec<f64> = (0..nv).map(|k| t.f64(&format!("rnea_tau{k}")).unwrap().value(r)).collect();
        close(&rnea_ours, &nums(&st["rnea"]), "cli rnea");
        let m: Vec<f64> = (0..nv * nv).map(|k| t.f64(&format!("mass_{}_{}", k / nv, k % nv)).unwrap().value(r)).collect();
        close(&m, &nums(&st["crba"]), "cli crba");
    }
    // Without --free-root the model has other columns: a clear error.
    let o = run(&[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--free-root"), "{err}");
    std::fs::remove_dir_all(&tmp).unwrap();
}
