//! `stance-emg` end to end on the real EMG of BMClab/Gait.c3d.

use std::path::PathBuf;
use std::process::Command;
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray};
use stance_table::{Provenance, read_table, schema, write_table, write_table_with_metadata};

fn setup(name: &str) -> Option<(PathBuf, PathBuf)> {
    let file = stance_table::testdata::shared_data("c3d/BMClab/Gait.c3d")?;
    let d = std::env::temp_dir().join(format!("stance-emg-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let opts = stance_import::ImportOptions::new("S1", "gait");
    let imported = stance_import::import(&file, &opts).unwrap();
    let prov = Provenance::new("test", "0", serde_json::json!({}));
    let analogs = d.join("analogs.parquet");
    write_table_with_metadata(&analogs, &schema::ANALOGS, &imported.analogs, &prov, &[]).unwrap();
    Some((d, analogs))
}

fn emg(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_stance-emg")).args(args).output().unwrap()
}

#[test]
fn activation_of_two_muscles_with_the_trial_as_its_own_mvc() {
    let Some((d, analogs)) = setup("mvc") else { return };
    let out = d.join("emg.parquet");
    let a = analogs.to_str().unwrap();
    let r = emg(&[a, "--out", out.to_str().unwrap(), "--muscle", "vastus=LVAS", "tibialis=LTIB", "--mvc", a]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let t = read_table(&out).unwrap();
    assert_eq!(t.num_rows(), 2 * 4870);
    let exc = t.f64("excitation").unwrap();
    let act = t.f64("activation").unwrap();
    let peak = exc.values().iter().fold(f64::MIN, |m, v| m.max(*v));
    assert!((peak - 1.0).abs() < 1e-12, "the trial is its own MVC: peak excitation {peak}");
    assert!(act.values().iter().all(|v| *v < 1.0 + 1e-9));
    let p = t.provenance.unwrap();
    assert_eq!(p.inputs.len(), 2);
    assert_eq!(p.params["muscles"]["vastus"]["channel"], "LVAS");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn errors_name_the_muscle_and_the_remedy() {
    let Some((d, analogs)) = setup("errors") else { return };
    let (a, out) = (analogs.to_str().unwrap(), d.join("emg.parquet"));
    let o = out.to_str().unwrap();
    let err = |r: std::process::Output| String::from_utf8_lossy(&r.stderr).into_owned();
    let e = err(emg(&[a, "--out", o, "--muscle", "vastus=LVAS"]));
    assert!(e.contains("muscle `vastus`") && e.contains("--mvc-fallback trial-peak"), "{e}");
    let e = err(emg(&[a, "--out", o, "--muscle", "vastus=NOPE", "--mvc-fallback", "trial-peak"]));
    assert!(e.contains("no analog channel `NOPE`"), "{e}");
    let e = err(emg(&[a, "--out", o, "--muscle", "vastus=LVAS", "--mvc-fallback", "trial-peak", "--c1", "1.2"]));
    assert!(e.contains("stable only"), "{e}");
    let e = err(emg(&[a, "--out", o, "--muscle", "vastus=LVAS", "--mvc-fallback", "trial-peak", "--bandpass", "10", "600"]));
    assert!(e.contains("Nyquist"), "{e}");
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn time_normalised_to_101_points_between_two_events() {
    let Some((d, analogs)) = setup("phase") else { return };
    let events = d.join("events.parquet");
    let s = |v: Vec<&str>| Arc::new(StringArray::from(v)) as ArrayRef;
    let batch = RecordBatch::try_new(
        Arc::new(schema::EVENTS.arrow_schema()),
        vec![
            s(vec!["S1", "S1"]),
            s(vec!["gait", "gait"]),
            s(vec!["Foot Strike", "Foot Off"]),
            s(vec!["Left", "Left"]),
            Arc::new(Float64Array::from(vec![1.0, 1.6])),
            s(vec!["", ""]),
            s(vec!["EVENT", "EVENT"]),
        ],
    )
    .unwrap();
    write_table(&events, &schema::EVENTS, &batch, &Provenance::new("test", "0", serde_json::json!({}))).unwrap();
    let (out, phase) = (d.join("emg.parquet"), d.join("phase.parquet"));
    let r = emg(&[
        analogs.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--muscle",
        "vastus=LVAS",
        "--mvc-fallback",
        "trial-peak",
        "--events",
        events.to_str().unwrap(),
        "--from",
        "Foot Strike:Left",
        "--to",
        "Foot Off",
        "--out-phase",
        phase.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let p = read_table(&phase).unwrap();
    assert_eq!(p.num_rows(), 101);
    assert_eq!(p.i64("percent").unwrap().value(100), 100);
    // 0 % is the sample at 1.0 s, exactly.
    let full = read_table(&out).unwrap();
    let at_1s = full.f64("activation").unwrap().value(1000);
    assert!((p.f64("activation").unwrap().value(0) - at_1s).abs() < 1e-12);
    std::fs::remove_dir_all(&d).unwrap();
}
