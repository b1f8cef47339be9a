//! `stance-filter` end to end on tables with gaps, automatic cutoffs, band
//! filters and bad input.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use arrow_array::{Array, ArrayRef, Float64Array, Int64Array, RecordBatch, StringArray};
use stance_table::{Provenance, read_table, schema::MARKERS, write_table};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stance-filter-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Two markers at 100 Hz; marker B has a 4-frame and a 30-frame gap.
fn markers(path: &Path, frames: usize, time: impl Fn(usize) -> f64) {
    let mut cols: [Vec<Option<f64>>; 4] = Default::default();
    let (mut marker, mut frame, mut t) = (Vec::new(), Vec::new(), Vec::new());
    for m in ["A", "B"] {
        for f in 0..frames {
            let s = f as f64 / 100.0;
            let gap = m == "B" && ((50..54).contains(&f) || (100..130).contains(&f));
            marker.push(m);
            frame.push(f as i64);
            t.push(Some(time(f)));
            let v = 0.3 * (2.0 * std::f64::consts::PI * 1.5 * s).sin() + 0.002 * ((f * 7919 % 101) as f64 / 50.0 - 1.0);
            cols[0].push((!gap).then_some(v));
            cols[1].push((!gap).then_some(0.5 * v));
            cols[2].push((!gap).then_some(1.0 + v));
            cols[3].push((!gap).then_some(0.0005));
        }
    }
    let n = marker.len();
    let f = |v: Vec<Option<f64>>| Arc::new(Float64Array::from(v)) as ArrayRef;
    let [x, y, z, r] = cols;
    let batch = RecordBatch::try_new(
        Arc::new(MARKERS.arrow_schema()),
        vec![
            Arc::new(StringArray::from(vec!["S1"; n])),
            Arc::new(StringArray::from(vec!["T1"; n])),
            Arc::new(StringArray::from(marker)),
            Arc::new(Int64Array::from(frame)),
            f(t),
            f(x),
            f(y),
            f(z),
            f(r),
        ],
    )
    .unwrap();
    write_table(path, &MARKERS, &batch, &Provenance::new("test", "0", serde_json::json!({}))).unwrap();
}

fn filter(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_stance-filter")).args(args).output().unwrap()
}

#[test]
fn gaps_are_filled_or_kept_and_never_smeared() {
    let d = tmp("gaps");
    let (i, o) = (d.join("in.parquet"), d.join("out.parquet"));
    markers(&i, 200, |f| f as f64 / 100.0);
    let r = filter(&[i.to_str().unwrap(), "--out", o.to_str().unwrap(), "--lowpass", "6", "--fill-gaps", "10"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let t = read_table(&o).unwrap();
    let x = t.f64("x_m").unwrap();
    let b = |f: usize| 200 + f; // marker B's rows
    assert!((50..54).all(|f| x.is_valid(b(f))), "the 4-frame gap is filled");
    assert!((100..130).all(|f| x.is_null(b(f))), "the 30-frame gap stays missing");
    assert!((0..100).chain(130..200).all(|f| x.is_valid(b(f)) && x.value(b(f)).is_finite()), "no NaN spreads");
    let p = t.provenance.unwrap();
    assert_eq!(p.params["gaps_filled"].as_array().unwrap().len(), 4, "x, y, z and residual of marker B");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn automatic_cutoff_and_residual_table() {
    let d = tmp("auto");
    let (i, o, res) = (d.join("in.parquet"), d.join("out.parquet"), d.join("res.parquet"));
    markers(&i, 400, |f| f as f64 / 100.0);
    let r = filter(&[
        i.to_str().unwrap(),
        "--out",
        o.to_str().unwrap(),
        "--lowpass",
        "auto",
        "--columns",
        "x_m,z_m",
        "--residuals",
        res.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let t = read_table(&res).unwrap();
    assert_eq!(t.table_name.as_deref(), Some("residual_analysis"));
    assert_eq!(t.num_rows(), 4, "2 markers × 2 columns");
    let c = t.f64("chosen_cutoff_hz").unwrap();
    for k in 0..4 {
        assert!((1.5..20.0).contains(&c.value(k)), "cutoff {}", c.value(k));
    }
    let out = read_table(&o).unwrap();
    assert_eq!(out.provenance.unwrap().params["chosen_cutoffs_hz"].as_array().unwrap().len(), 4);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn band_filters_run_and_bad_input_is_a_clear_error_with_no_output() {
    let d = tmp("bad");
    let (i, o) = (d.join("in.parquet"), d.join("out.parquet"));
    markers(&i, 200, |f| f as f64 / 100.0);
    for band in [["--bandpass", "1", "20"], ["--bandstop", "5", "15"]] {
        let r = filter(&[i.to_str().unwrap(), "--out", o.to_str().unwrap(), band[0], band[1], band[2], "--order", "3"]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    std::fs::remove_file(&o).unwrap();
    // Non-uniform time.
    markers(&i, 200, |f| if f < 100 { f as f64 / 100.0 } else { f as f64 / 90.0 });
    let r = filter(&[i.to_str().unwrap(), "--out", o.to_str().unwrap(), "--lowpass", "6"]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success() && err.contains("in.parquet") && err.contains("not uniform"), "{err}");
    assert!(!o.exists());
    // Too short to filter.
    markers(&i, 6, |f| f as f64 / 100.0);
    let r = filter(&[i.to_str().unwrap(), "--out", o.to_str().unwrap(), "--lowpass", "6"]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success() && err.contains("marker=A") && err.contains("too few"), "{err}");
    assert!(!o.exists());
    // A cutoff above Nyquist.
    markers(&i, 200, |f| f as f64 / 100.0);
    let r = filter(&[i.to_str().unwrap(), "--out", o.to_str().unwrap(), "--lowpass", "60"]);
    assert!(String::from_utf8_lossy(&r.stderr).contains("Nyquist"));
    std::fs::remove_dir_all(&d).unwrap();
}
