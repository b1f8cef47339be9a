//! `stance-kinematics` bad input: each a clear message naming what is missing.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use arrow_array::{Array, ArrayRef, BooleanArray, RecordBatch};
use stance_table::{Provenance, schema::MARKERS, write_table};

fn shared() -> Option<PathBuf> {
    stance_table::testdata::shared_data("c3d/psbiomech_lasem/Baseline")
}

/// A recording's markers table (through the import library, as the
/// pipeline's import stage builds it), without the labels in `drop`.
fn markers(c3d: &Path, out: &Path, drop: &[&str]) {
    let opts = stance_import::ImportOptions::new("FAILT01", "t");
    let batch = stance_import::import(c3d, &opts).unwrap().markers;
    let label = batch.column_by_name("marker").unwrap().as_any().downcast_ref::<arrow_array::StringArray>().unwrap();
    let keep = BooleanArray::from((0..batch.num_rows()).map(|i| !drop.contains(&label.value(i))).collect::<Vec<_>>());
    let cols: Vec<ArrayRef> = batch.columns().iter().map(|c| arrow_select::filter::filter(c.as_ref(), &keep).unwrap()).collect();
    let kept = RecordBatch::try_new(Arc::new(MARKERS.arrow_schema()), cols).unwrap();
    assert!(drop.is_empty() || kept.column(0).len() < batch.num_rows());
    write_table(out, &MARKERS, &kept, &Provenance::new("test", "0", serde_json::json!({}))).unwrap();
}

#[test]
fn missing_markers_are_named() {
    let Some(d) = shared() else { return };
    let tmp = std::env::temp_dir().join(format!("stance-kin-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let set = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/markersets/lasem.toml");
    let kin = |args: &[&std::ffi::OsStr]| {
        let o = Command::new(env!("CARGO_BIN_EXE_stance-kinematics")).args(args).output().unwrap();
        (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let (model, segments) = (tmp.join("model.parquet"), tmp.join("segments.parquet"));
    let run = |stat: &Path, dynamic: &Path| {
        let (ok, err) = kin(&[
            "calibrate".as_ref(),
            stat.as_os_str(),
            "--marker-set".as_ref(),
            set.as_os_str(),
            "--sex".as_ref(),
            "M".as_ref(),
            "--sides".as_ref(),
            "R".as_ref(),
            "--out-model".as_ref(),
            model.as_os_str(),
            "--out-segments".as_ref(),
            segments.as_os_str(),
        ]);
        if !ok {
            return (ok, err);
        }
        let (poses, angles) = (tmp.join("poses.parquet"), tmp.join("angles.parquet"));
        kin(&[
            "run".as_ref(),
            dynamic.as_os_str(),
            "--subject-model".as_ref(),
            model.as_os_str(),
            "--segments".as_ref(),
            segments.as_os_str(),
            "--out-poses".as_ref(),
            poses.as_os_str(),
            "--out-angles".as_ref(),
            angles.as_os_str(),
        ])
    };
    let (stat, stat_no_mepi, dynamic, dynamic_no_thigh) =
        (tmp.join("static.parquet"), tmp.join("static-nomepi.parquet"), tmp.join("dj.parquet"), tmp.join("dj-nothigh.parquet"));
    markers(&d.join("FAILT01_static02.c3d"), &stat, &[]);
    markers(&d.join("FAILT01_static02.c3d"), &stat_no_mepi, &["RMEPI"]);
    markers(&d.join("FAILT01_SLDJ01.c3d"), &dynamic, &[]);
    markers(&d.join("FAILT01_SLDJ01.c3d"), &dynamic_no_thigh, &["RTHLP", "RTHLD"]);
    assert!(run(&stat, &dynamic).0);
    let (ok, err) = run(&stat_no_mepi, &dynamic);
    assert!(!ok && err.contains("right_thigh") && err.contains("RMEPI") && err.contains("medial_epicondyle"), "{err}");
    let (ok, err) = run(&stat, &dynamic_no_thigh);
    assert!(!ok && err.contains("right_thigh") && err.contains("not tracked") && err.contains("RTHLP"), "{err}");
    // A trial of another subject, a foreign table as the model, no sex.
    let (ok, err) = kin(&[
        "run".as_ref(),
        dynamic.as_os_str(),
        "--subject-model".as_ref(),
        dynamic.as_os_str(),
        "--segments".as_ref(),
        segments.as_os_str(),
        "--out-poses".as_ref(),
        tmp.join("p.parquet").as_os_str(),
        "--out-angles".as_ref(),
        tmp.join("a.parquet").as_os_str(),
    ]);
    assert!(!ok && err.contains("a `markers` table, expected `subject_model`"), "{err}");
    let (ok, err) = kin(&[
        "calibrate".as_ref(),
        stat.as_os_str(),
        "--marker-set".as_ref(),
        set.as_os_str(),
        "--out-model".as_ref(),
        model.as_os_str(),
        "--out-segments".as_ref(),
        segments.as_os_str(),
    ]);
    assert!(!ok && err.contains("--sex F or M"), "{err}");
    // A foot length in centimetres is refused before anything is written; a
    // misspelt measurement is warned about.
    let calibrate_with = |measurement: &str, out: &Path| {
        kin(&[
            "calibrate".as_ref(),
            stat.as_os_str(),
            "--marker-set".as_ref(),
            set.as_os_str(),
            "--sex".as_ref(),
            "M".as_ref(),
            "--measurement".as_ref(),
            measurement.as_ref(),
            "--out-model".as_ref(),
            out.join("m.parquet").as_os_str(),
            "--out-segments".as_ref(),
            out.join("s.parquet").as_os_str(),
        ])
    };
    let fresh = tmp.join("fresh");
    std::fs::create_dir_all(&fresh).unwrap();
    let (ok, err) = calibrate_with("foot_length=0.026", &fresh);
    assert!(!ok && err.contains("static.parquet") && err.contains("foot_length = 0.026 m") && err.contains("80–150 %"), "{err}");
    assert_eq!(std::fs::read_dir(&fresh).unwrap().count(), 0, "nothing written");
    let (ok, err) = calibrate_with("foot_lenght=0.26", &fresh);
    assert!(ok && err.contains("warning: --measurement foot_lenght") && err.contains("ignored"), "{err}");
    std::fs::remove_dir_all(&tmp).unwrap();
}
