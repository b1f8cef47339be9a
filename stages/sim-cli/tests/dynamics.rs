//! `stance-sim dynamics` writes Pinocchio 4.1.0's numbers (tests/reference/
//! multibody.py → fixtures/multibody) for a states table, within 1e-9 of
//! each quantity's largest magnitude, and names the right flag when the
//! table does not fit the model.

use std::path::Path;

use serde_json::Value;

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

/// `stance-sim dynamics` on a states table of the free-flyer model.
#[test]
fn dynamics_command_writes_pinocchios_numbers() {
    use arrow_array::{ArrayRef, Float64Array, RecordBatch};
    use arrow_schema::{DataType, Field, Schema};
    use std::collections::HashMap;
    use std::sync::Arc;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/reference/fixtures/multibody");
    let fx: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("m4.json")).unwrap()).unwrap();
    let states = fx["states"].as_array().unwrap();
    let (nq, nv) = (fx["nq"].as_u64().unwrap() as usize, fx["nv"].as_u64().unwrap() as usize);
    let mut fields = Vec::new();
    let mut cols: Vec<ArrayRef> = Vec::new();
    for (prefix, key, n) in [("q", "q", nq), ("v", "v", nv), ("tau", "tau", nv), ("a", "a", nv)] {
        for k in 0..n {
            let meta: HashMap<String, String> =
                [("unit".to_string(), "SI".to_string()), ("role".to_string(), "value".to_string())].into_iter().collect();
            fields.push(Field::new(format!("{prefix}{k}"), DataType::Float64, false).with_metadata(meta));
            cols.push(Arc::new(Float64Array::from(states.iter().map(|s| nums(&s[key])[k]).collect::<Vec<_>>())));
        }
    }
    let tmp = std::env::temp_dir().join(format!("stance-sim-dyn-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let input = tmp.join("states.parquet");
    stance_table::write_named(
        &input,
        "states",
        &RecordBatch::try_new(Arc::new(Schema::new(fields)), cols).unwrap(),
        &stance_table::Provenance::new("test", "0", serde_json::json!({})),
    )
    .unwrap();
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
