//! `stance-stats` subcommands on tables, end to end through the binary:
//! gathering per-trial tables, listwise deletion, --mean-by, --manifest,
//! and bad input named.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use stance_table::{Provenance, read_table, write_named};

fn field(name: &str, ty: DataType, unit: &str, role: &str) -> Field {
    let meta: HashMap<String, String> =
        [("unit".to_string(), unit.to_string()), ("role".to_string(), role.to_string())].into_iter().collect();
    Field::new(name, ty, true).with_metadata(meta)
}

/// A user table: subject, trial, condition, x (deg), y (N), z (N).
fn table(dir: &Path, name: &str, rows: &[(&str, &str, &str, Option<f64>, Option<f64>, Option<f64>)]) -> PathBuf {
    let schema = Schema::new(vec![
        field("subject", DataType::Utf8, "", "key"),
        field("trial", DataType::Utf8, "", "key"),
        field("condition", DataType::Utf8, "", "key"),
        field("x_deg", DataType::Float64, "deg", "value"),
        field("y_n", DataType::Float64, "N", "value"),
        field("z_n", DataType::Float64, "N", "value"),
    ]);
    let cols: Vec<ArrayRef> = vec![
        Arc::new(StringArray::from(rows.iter().map(|r| r.0).collect::<Vec<_>>())),
        Arc::new(StringArray::from(rows.iter().map(|r| r.1).collect::<Vec<_>>())),
        Arc::new(StringArray::from(rows.iter().map(|r| r.2).collect::<Vec<_>>())),
        Arc::new(Float64Array::from(rows.iter().map(|r| r.3).collect::<Vec<_>>())),
        Arc::new(Float64Array::from(rows.iter().map(|r| r.4).collect::<Vec<_>>())),
        Arc::new(Float64Array::from(rows.iter().map(|r| r.5).collect::<Vec<_>>())),
    ];
    let path = dir.join(name);
    write_named(
        &path,
        "user_table",
        &RecordBatch::try_new(Arc::new(schema), cols).unwrap(),
        &Provenance::new("test", "0", serde_json::json!({})),
    )
    .unwrap();
    path
}

fn stats(args: &[&str]) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_stance-stats")).args(args).output().unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn subcommands_on_gathered_tables() {
    let dir = std::env::temp_dir().join(format!("stance-stats-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let d = |p: &Path| p.to_str().unwrap().to_string();
    // Two files of one kind: 4 subjects × 2 trials, y = 2x + 1 exactly,
    // z falling with x; one missing y.
    let mut files = Vec::new();
    for (k, trial) in ["T1", "T2"].iter().enumerate() {
        let rows: Vec<_> = (0..4)
            .map(|s| {
                let x = 10.0 + 5.0 * s as f64 + k as f64;
                let subj = ["S1", "S2", "S3", "S4"][s];
                (subj, *trial, ["a", "b"][k], Some(x), (s != 3 || k != 1).then_some(2.0 * x + 1.0), Some(40.0 - x + 0.1 * (s * s) as f64))
            })
            .collect();
        files.push(table(&dir, &format!("{trial}.parquet"), &rows));
    }
    let out = dir.join("corr.parquet");
    let (ok, err) = stats(&["correlate", &d(&files[0]), &d(&files[1]), "--predictor", "x_deg", "--out", &d(&out)]);
    assert!(ok, "{err}");
    let t = read_table(&out).unwrap();
    assert_eq!(t.num_rows(), 2);
    let (var, n, r, slope) = (t.str("variable").unwrap(), t.i64("n").unwrap(), t.f64("r").unwrap(), t.f64("slope").unwrap());
    assert_eq!(var.value(0), "y_n");
    assert_eq!(n.value(0), 7, "listwise: the missing y drops one pair");
    assert!((r.value(0) - 1.0).abs() < 1e-12 && (slope.value(0) - 2.0).abs() < 1e-12);
    assert_eq!(t.str("variable_unit").unwrap().value(0), "N");
    assert!(r.value(1) < -0.9);
    // Means per subject first: 4 rows.
    let (ok, err) = stats(&["correlate", &d(&files[0]), &d(&files[1]), "--predictor", "x_deg", "--mean-by", "subject", "--out", &d(&out)]);
    assert!(ok, "{err}");
    assert_eq!(read_table(&out).unwrap().i64("n").unwrap().value(1), 4);

    // Compare by a manifest column.
    let manifest = dir.join("cohort.csv");
    std::fs::write(
        &manifest,
        "# comment\nsubject,trial,file,sex\nS1,T1,a,F\nS1,T2,b,F\nS2,T1,c,M\nS2,T2,d,M\nS3,T1,e,F\nS3,T2,f,F\nS4,T1,g,M\nS4,T2,h,M\n",
    )
    .unwrap();
    let cmp = dir.join("cmp.parquet");
    let (ok, err) = stats(&["compare", &d(&files[0]), &d(&files[1]), "--manifest", &d(&manifest), "--group", "sex", "--out", &d(&cmp)]);
    assert!(ok, "{err}");
    let c = read_table(&cmp).unwrap();
    assert_eq!(c.num_rows(), 6, "3 variables × 2 groups");
    assert_eq!(c.str("group").unwrap().value(0), "F");
    assert!((c.f64("alpha_bonferroni").unwrap().value(0) - 0.05 / 3.0).abs() < 1e-15);
    let (ok, err) = stats(&["compare", &d(&files[0]), "--group", "sex", "--out", &d(&cmp)]);
    assert!(!ok && err.contains("sex") && err.contains("--manifest"), "{err}");

    // Friedman: conditions a/b are one per trial; blocks are subjects.
    let fr = dir.join("fr.parquet");
    let pw = dir.join("pw.parquet");
    let (ok, err) = stats(&[
        "friedman",
        &d(&files[0]),
        &d(&files[1]),
        "--block",
        "subject",
        "--condition",
        "condition",
        "--value",
        "z_n",
        "--out",
        &d(&fr),
        "--out-pairwise",
        &d(&pw),
    ]);
    assert!(ok, "{err}");
    let f = read_table(&fr).unwrap();
    assert_eq!(f.num_rows(), 2);
    assert_eq!(f.i64("n_blocks").unwrap().value(0), 4);
    // z falls by 1 from a to b in every block: b ranks first everywhere.
    assert_eq!(f.f64("mean_rank").unwrap().value(0), 2.0);
    assert_eq!(read_table(&pw).unwrap().str("method").unwrap().value(0), "exact");
    // Two values per block and condition: named, with the fix.
    let (ok, err) = stats(&[
        "friedman",
        &d(&files[0]),
        &d(&files[1]),
        "--block",
        "condition",
        "--condition",
        "trial",
        "--value",
        "z_n",
        "--out",
        &d(&fr),
    ]);
    assert!(!ok && err.contains("--mean-by"), "{err}");

    // Risk: y rises and z falls with x, so their normalised lines cross.
    let risk = dir.join("risk.parquet");
    let (ok, err) =
        stats(&["risk", &d(&files[0]), &d(&files[1]), "--risk", "y_n", "--risk", "z_n", "--against", "x_deg", "--out", &d(&risk)]);
    assert!(ok, "{err}");
    let rk = read_table(&risk).unwrap();
    let bv = rk.f64("balanced_value").unwrap().value(0);
    assert!((10.0..26.0).contains(&bv) && rk.f64("balanced_low").unwrap().value(0) <= bv);
    let (ok, err) = stats(&["risk", &d(&files[0]), "--risk", "y_n", "--against", "x_deg", "--out", &d(&risk)]);
    assert!(!ok && err.contains("two --risk"), "{err}");
    // Too few cases once averaged by subject: a table with null fits and a
    // warning naming why, not a failed stage.
    let (ok, err) = stats(&[
        "risk",
        &d(&files[0]),
        &d(&files[1]),
        "--risk",
        "y_n",
        "--risk",
        "z_n",
        "--against",
        "x_deg",
        "--mean-by",
        "condition",
        "--out",
        &d(&risk),
    ]);
    assert!(ok, "{err}");
    assert!(err.contains("warning:") && err.contains("fewer than 3 complete cases"), "{err}");
    let rk = read_table(&risk).unwrap();
    use arrow_array::Array;
    assert!(rk.f64("slope").unwrap().is_null(0) && rk.f64("balanced_value").unwrap().is_null(0));
    assert_eq!(rk.provenance.unwrap().params["warnings"].as_array().unwrap().len(), 2);

    // Normality, and bad input.
    let norm = dir.join("norm.parquet");
    assert!(stats(&["normality", &d(&files[0]), &d(&files[1]), "--out", &d(&norm)]).0);
    assert_eq!(read_table(&norm).unwrap().i64("n").unwrap().value(1), 7);
    let (ok, err) = stats(&["correlate", &d(&files[0]), "--predictor", "aica_deg", "--out", &d(&out)]);
    assert!(!ok && err.contains("aica_deg") && err.contains("x_deg"), "{err}");
    let (ok, err) = stats(&["correlate", &d(&files[0]), &d(&norm), "--predictor", "x_deg", "--out", &d(&out)]);
    // A table of another analysis (it shares no key to join on) is named.
    assert!(!ok && err.contains("norm.parquet") && err.contains("shares no key column"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
