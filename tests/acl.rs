//! `stance-acl` in the default pipeline on a generated cohort, the law on
//! its own, and its bad input.

use std::process::Command;

use stance_e2e::{bin_dir, demo_project};

fn acl(args: &[&str], dir: &std::path::Path) -> (bool, String, String) {
    let o = Command::new(bin_dir().join("stance-acl")).args(args).current_dir(dir).output().unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn law_alone_prints_json() {
    let dir = std::env::temp_dir();
    let (ok, out, err) = acl(&["law", "--strain", "0.1", "--scaling", "absolute"], &dir);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    // σ(0.1, 0) with Xu et al. 2024's constants, as SciPy's quadrature gives it
    // (tests/reference/fixtures/acl_law.json); × 20.7 mm².
    let fixture: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(stance_e2e::repo_root().join("tests/reference/fixtures/acl_law.json")).unwrap())
            .unwrap();
    let scipy = fixture["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["K_pa"] == 70e6 && c["alpha"] == 4.5 && c["strain"] == 0.1 && c["strain_rate_per_s"] == 0.0)
        .unwrap()["stress_pa"]
        .as_f64()
        .unwrap();
    assert!((v["stress_pa"].as_f64().unwrap() - scipy).abs() < 1e-9 * scipy, "{out}");
    assert!((v["force_n"].as_f64().unwrap() - scipy * 20.7e-6).abs() < 1e-12 * scipy);
    let (ok, out, _) = acl(&["law", "--strain", "0.15", "--bundle", "pl"], &dir);
    assert!(ok);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!((v["force_n"].as_f64().unwrap() - 1600.0).abs() < 1e-9, "{out}");
    assert_eq!(v["scaling"]["scaling"], "max_isometric_at_reference_strain");
    let (ok, out, _) = acl(&["law", "--strain", "-0.02", "--strain-rate", "5"], &dir);
    assert!(ok && serde_json::from_str::<serde_json::Value>(&out).unwrap()["force_n"] == 0.0);
    let (ok, _, err) = acl(&["law", "--strain", "0.1", "--reference-strain", "15"], &dir);
    assert!(!ok && err.contains("--reference-strain") && err.contains("0.15"), "{err}");
}

#[test]
fn acl_stage_in_the_default_pipeline_and_bad_input() {
    let p = demo_project("acl", 2, 1);
    let r = p.stance(&["run"]);
    assert_eq!(r.code, Some(0), "{r:?}");
    let m = stance_table::read_table(&p.path("out/acl/S01_T01_acl_metrics.parquet")).unwrap();
    let id = stance_table::read_table(&p.path("out/id/S01_T01_metrics.parquet")).unwrap();
    use arrow_array::Array;
    // One writer per column: stance-id's landing_metrics has no ACL column,
    // stance-acl's acl_metrics none of stance-id's but the keys.
    assert!(id.batch.column_by_name("paf_n").is_none() && m.batch.column_by_name("ted_j_kg").is_none());
    assert_eq!(m.table_name.as_deref(), Some("acl_metrics"));
    let paf = m.f64("paf_n").unwrap().value(0);
    let mass = id.f64("body_mass_kg").unwrap().value(0);
    assert!(paf >= 0.0 && (m.f64("paf_n_kg").unwrap().value(0) - paf / mass).abs() < 1e-9);
    assert!(!m.bool("acl_injury_anterior_shear").unwrap().is_null(0));
    let prov = m.provenance.as_ref().unwrap();
    assert_eq!(prov.params["scaling_name"], "max_isometric_at_reference_strain");
    // The per-frame table: strain is (L − Lr)/Lr and stretch L/Lr, the total
    // force the sum of the bundles.
    let t = stance_table::read_table(&p.path("out/acl/S01_T01_acl.parquet")).unwrap();
    let (l, e, lam) = (t.f64("am_length_m").unwrap(), t.f64("am_strain").unwrap(), t.f64("am_stretch").unwrap());
    let (fa, fp, f) = (t.f64("am_force_n").unwrap(), t.f64("pl_force_n").unwrap(), t.f64("acl_force_n").unwrap());
    let rest = prov.params["rest_length_m"]["am"].as_f64().unwrap();
    let mut rows = 0;
    for i in 0..t.num_rows() {
        if e.is_null(i) {
            continue;
        }
        rows += 1;
        assert!(((l.value(i) - rest) / rest - e.value(i)).abs() < 1e-12);
        assert!((lam.value(i) - 1.0 - e.value(i)).abs() < 1e-12);
        assert!((fa.value(i) + fp.value(i) - f.value(i)).abs() < 1e-9);
    }
    assert!(rows > 50);

    // Bad input, each named.
    let base = |extra: &[&str]| -> Vec<String> {
        let mut a: Vec<String> = [
            "run",
            "--poses",
            "out/kinematics/S01_T01_poses.parquet",
            "--static-poses",
            "out/subjects/S01_static_poses.parquet",
            "--kinetics",
            "out/id/S01_T01_kinetics.parquet",
            "--metrics",
            "out/id/S01_T01_metrics.parquet",
            "--out",
            "out/x_acl.parquet",
            "--out-metrics",
            "out/x_metrics.parquet",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let run = |extra: &[&str]| {
        let args = base(extra);
        acl(&args.iter().map(String::as_str).collect::<Vec<_>>(), &p.path("."))
    };
    let (ok, _, err) = run(&[]);
    assert!(ok, "{err}");
    let (ok, _, err) = run(&["--rest-length", "0.03,0.023"]);
    assert!(!ok && err.contains("--rest-length") && err.contains("millimetres"), "{err}");
    let (ok, _, err) = run(&["--window-ms=0"]);
    assert!(!ok && err.contains("--window-ms"), "{err}");
    // Metrics of another table kind: the column it needs is named.
    let mut wrong = base(&[]);
    assert_eq!(wrong[7], "--metrics");
    wrong[8] = "out/id/S01_T01_kinetics.parquet".into();
    let (ok, _, err) = acl(&wrong.iter().map(String::as_str).collect::<Vec<_>>(), &p.path("."));
    assert!(!ok && err.contains("S01_T01_kinetics.parquet") && err.contains("expected `landing_metrics`"), "{err}");
    // Muscle forces: a constant 1000 N quadriceps pull at a constant 20°
    // patellar-tendon angle adds 1000·sin 20° to the drawer in every frame.
    let base_acl = stance_table::read_table(&p.path("out/x_acl.parquet")).unwrap();
    let n = base_acl.num_rows();
    use std::sync::Arc;
    let frames: Vec<i64> = (0..n as i64).collect();
    let batch = arrow_array::RecordBatch::try_new(
        Arc::new(stance_table::schema::KNEE_MUSCLE_FORCES.arrow_schema()),
        vec![
            Arc::new(arrow_array::StringArray::from(vec!["S01"; n])),
            Arc::new(arrow_array::StringArray::from(vec!["T01"; n])),
            Arc::new(arrow_array::StringArray::from(vec!["R"; n])),
            Arc::new(arrow_array::Int64Array::from(frames)),
            Arc::new(arrow_array::Float64Array::from(base_acl.f64("time_s").unwrap().values().to_vec())),
            Arc::new(arrow_array::Float64Array::from(vec![1000.0; n])),
            Arc::new(arrow_array::Float64Array::from(vec![0.0; n])),
        ],
    )
    .unwrap();
    stance_table::write_table(
        &p.path("out/muscles.parquet"),
        &stance_table::schema::KNEE_MUSCLE_FORCES,
        &batch,
        &stance_table::Provenance::new("test", "0", serde_json::json!({})),
    )
    .unwrap();
    p.write("angles.csv", "# constant, for the test\nknee_flexion_deg,patellar_tendon_angle_deg,hamstring_angle_deg\n0,20,0\n150,20,0\n");
    let (ok, _, err) = run(&["--muscle-forces", "out/muscles.parquet"]);
    assert!(!ok && err.contains("--tendon-angles"), "{err}");
    let (ok, _, err) = run(&["--muscle-forces", "out/muscles.parquet", "--tendon-angles", "angles.csv"]);
    assert!(ok, "{err}");
    let with = stance_table::read_table(&p.path("out/x_acl.parquet")).unwrap();
    let (a, b) = (base_acl.f64("anterior_shear_n").unwrap(), with.f64("anterior_shear_n").unwrap());
    let mut compared = 0;
    for i in 0..n {
        if !a.is_null(i) {
            assert!((b.value(i) - a.value(i) - 1000.0 * 20f64.to_radians().sin()).abs() < 1e-9);
            compared += 1;
        }
    }
    assert!(compared > 50);
    // No output is left behind by a failed run.
    std::fs::remove_file(p.path("out/x_acl.parquet")).unwrap();
    let (ok, _, _) = run(&["--rest-length", "3"]);
    assert!(!ok && !p.path("out/x_acl.parquet").exists());
}
