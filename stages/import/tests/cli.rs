//! `stance-import` end to end: the five tables, bad input, real drop jumps.

use std::path::{Path, PathBuf};
use std::process::Command;

use arrow_array::Array;
use stance_table::read_table;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_stance-import")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stance-import-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn bundled() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/trials/S01_T01.c3d")
}

#[test]
fn writes_the_five_tables() {
    let out = tmp("five");
    let r = Command::new(bin()).arg(bundled()).args(["--out"]).arg(&out).args(["--subject", "S01", "--trial", "T01"]).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let trial = read_table(&out.join("trial.parquet")).unwrap();
    assert_eq!(trial.num_rows(), 1);
    assert_eq!(trial.str("processor").unwrap().value(0), "Intel");
    assert_eq!(trial.i64("force_plates").unwrap().value(0), 1);
    assert_eq!(trial.i64("n_warnings").unwrap().value(0), 0);
    assert!(trial.provenance.as_ref().unwrap().synthetic);
    let c = stance_c3d::read_file(&bundled()).unwrap();
    let (frames, samples) = (c.points.frames, c.analogs.samples);
    assert!(frames > 100 && c.points.count == 20 && c.analogs.channels == 10, "{frames} {}", c.analogs.channels);
    let markers = read_table(&out.join("markers.parquet")).unwrap();
    assert_eq!(markers.num_rows(), 20 * frames);
    // Metres: the pelvis marker stands about half a stature high.
    let z = markers.f64("z_m").unwrap();
    assert!((0.5..1.6).contains(&z.value(0)), "{}", z.value(0));
    let analogs = read_table(&out.join("analogs.parquet")).unwrap();
    assert_eq!(analogs.num_rows(), 10 * samples);
    // Long layout, channel by channel: the sixth channel is Mz1.
    assert_eq!(analogs.str("unit").unwrap().value(5 * samples), "Nmm");
    let forces = read_table(&out.join("forces.parquet")).unwrap();
    let fz = forces.f64("fz_n").unwrap();
    let peak = fz.iter().flatten().fold(f64::MIN, f64::max);
    assert!(peak > 1000.0, "{peak}");
    // COP null in flight, on the plate surface when loaded.
    let cz = forces.f64("cop_z_m").unwrap();
    assert!(cz.is_null(0));
    let loaded = (0..forces.num_rows()).find(|&i| fz.value(i) > 500.0).unwrap();
    assert!(cz.value(loaded).abs() < 1e-9);
    let events = read_table(&out.join("events.parquet")).unwrap();
    let (label, context, source) = (events.str("label").unwrap(), events.str("context").unwrap(), events.str("source").unwrap());
    assert_eq!(events.num_rows(), 2);
    assert_eq!((label.value(0), context.value(0), source.value(0)), ("Foot Strike", "Right", "EVENT"));
    // The plate's contact, detected on the unfiltered force: its first
    // sample above 10 N.
    assert_eq!((label.value(1), context.value(1), source.value(1)), ("Force On", "Plate 1", "force"));
    let plate_times = forces.f64("time_s").unwrap();
    let first = (0..forces.num_rows()).find(|&i| fz.value(i) > 10.0).unwrap();
    assert_eq!(events.f64("time_s").unwrap().value(1), plate_times.value(first));
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn contact_detection_options_are_checked_and_change_the_events() {
    let out = tmp("contact");
    let import = |extra: &[&str]| Command::new(bin()).arg(bundled()).arg("--out").arg(&out).args(extra).output().unwrap();
    let r = import(&["--contact-threshold", "NaN"]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success() && err.trim().lines().count() == 1, "{err}");
    assert!(err.contains("S01_T01.c3d") && err.contains("contact detection") && err.contains("threshold NaN N"), "{err}");
    assert!(!out.join("events.parquet").exists(), "nothing is written for bad options");
    // A threshold no sample reaches: no contact, so only the file's event.
    let r = import(&["--contact-threshold", "1e6"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(read_table(&out.join("events.parquet")).unwrap().num_rows(), 1);
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn an_unreadable_file_is_one_line_naming_it_and_leaves_nothing() {
    let dir = tmp("bad");
    let empty = dir.join("empty.c3d");
    std::fs::write(&empty, b"").unwrap();
    let out = dir.join("out");
    let r = Command::new(bin()).arg(&empty).arg("--out").arg(&out).output().unwrap();
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("empty.c3d") && err.contains("512-byte header"), "{err}");
    assert!(!out.exists(), "nothing is written for an unreadable file");
    // A missing file, and a file whose parameter section is garbage.
    let r = Command::new(bin()).arg(dir.join("nope.c3d")).arg("--out").arg(&out).output().unwrap();
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("nope.c3d"));
    let mut bytes = std::fs::read(bundled()).unwrap();
    bytes[512 + 3] = 99; // processor type
    std::fs::write(dir.join("garbled.c3d"), &bytes).unwrap();
    let r = Command::new(bin()).arg(dir.join("garbled.c3d")).arg("--out").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("garbled.c3d") && err.contains("processor type"), "{err}");
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_truncated_file_is_read_as_far_as_it_goes_with_a_warning() {
    let dir = tmp("trunc");
    let bytes = std::fs::read(bundled()).unwrap();
    let cut = dir.join("cut.c3d");
    std::fs::write(&cut, &bytes[..bytes.len() * 7 / 10]).unwrap();
    let r = Command::new(bin()).arg(&cut).arg("--out").arg(dir.join("out")).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(String::from_utf8_lossy(&r.stderr).contains("warning:"));
    let trial = read_table(&dir.join("out/trial.parquet")).unwrap();
    let frames = trial.i64("frames").unwrap().value(0) as usize;
    let full = stance_c3d::read_file(&bundled()).unwrap().points.frames;
    assert!(frames > full / 2 && frames < full, "{frames} of {full}");
    assert!(trial.str("warnings").unwrap().value(0).contains("the file holds"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn real_single_leg_drop_jump() {
    let Some(file) = stance_table::testdata::shared_data("c3d/psbiomech_lasem/Baseline/FAILT01_SLDJ01.c3d") else {
        return;
    };
    let out = tmp("sldj");
    let r = Command::new(bin()).arg(&file).arg("--out").arg(&out).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let forces = read_table(&out.join("forces.parquet")).unwrap();
    let (plate, fz) = (forces.i64("plate").unwrap(), forces.f64("fz_n").unwrap());
    let (cx, cy) = (forces.f64("cop_x_m").unwrap(), forces.f64("cop_y_m").unwrap());
    let mut peak = 0.0f64;
    for i in 0..forces.num_rows() {
        if plate.value(i) != 1 {
            continue;
        }
        peak = peak.max(fz.value(i));
        // Plate 1 spans x 0–0.4 m, y 0–0.6 m (FORCE_PLATFORM:CORNERS).
        if fz.value(i) > 100.0 {
            assert!((-0.01..0.41).contains(&cx.value(i)) && (-0.01..0.61).contains(&cy.value(i)), "COP off the plate at {i}");
        }
    }
    // A single-leg landing: well above body weight on the landing plate.
    assert!(peak > 1000.0, "{peak}");
    let events = read_table(&out.join("events.parquet")).unwrap();
    let labels: Vec<&str> = (0..events.num_rows()).map(|i| events.str("label").unwrap().value(i)).collect();
    assert!(labels.contains(&"Foot Strike"), "{labels:?}");
    std::fs::remove_dir_all(&out).unwrap();
}

/// Mirroring a real left-leg drop jump: every marker comes back as its
/// other side's label with y negated, the force's y and the moments' x and z
/// negated (a pseudovector under reflection), contexts Left/Right swapped.
#[test]
fn mirroring_swaps_sides_and_reflects_the_lab() {
    let Some(c3d) = stance_table::testdata::shared_data("c3d/psbiomech_lasem/Baseline/FAILT01_SLDJ03.c3d") else { return };
    let plain = stance_import::import(&c3d, &stance_import::ImportOptions::new("FAILT01", "SLDJ03")).unwrap();
    let mut options = stance_import::ImportOptions::new("FAILT01", "SLDJ03");
    options.mirror = true;
    let mirrored = stance_import::import(&c3d, &options).unwrap();
    let text = |b: &arrow_array::RecordBatch, c: &str| {
        let a = b.column_by_name(c).unwrap().as_any().downcast_ref::<arrow_array::StringArray>().unwrap().clone();
        (0..a.len()).map(|i| a.value(i).to_string()).collect::<Vec<_>>()
    };
    let float = |b: &arrow_array::RecordBatch, c: &str| {
        let a = b.column_by_name(c).unwrap().as_any().downcast_ref::<arrow_array::Float64Array>().unwrap().clone();
        (0..a.len()).map(|i| a.is_valid(i).then(|| a.value(i))).collect::<Vec<_>>()
    };
    // Markers: rows of label L in the mirror are the rows of its other side
    // in the recording (same frames), y negated.
    let (pl, ml) = (text(&plain.markers, "marker"), text(&mirrored.markers, "marker"));
    let (py, my) = (float(&plain.markers, "y_m"), float(&mirrored.markers, "y_m"));
    let (px, mx) = (float(&plain.markers, "x_m"), float(&mirrored.markers, "x_m"));
    let rows_of = |labels: &[String], l: &str| labels.iter().enumerate().filter(|(_, x)| *x == l).map(|(i, _)| i).collect::<Vec<_>>();
    for (a, b) in [("LASI", "RASI"), ("RHEEL", "LHEEL"), ("C7", "C7")] {
        let (mine, theirs) = (rows_of(&ml, a), rows_of(&pl, b));
        assert!(!mine.is_empty() && mine.len() == theirs.len(), "{a}");
        for (&i, &j) in mine.iter().zip(&theirs) {
            assert_eq!(my[i], py[j].map(|v| -v), "{a} y");
            assert_eq!(mx[i], px[j], "{a} x");
        }
    }
    // Forces: same rows.
    for (c, sign) in
        [("fx_n", 1.0), ("fy_n", -1.0), ("fz_n", 1.0), ("mx_nm", -1.0), ("my_nm", 1.0), ("mz_nm", -1.0), ("cop_y_m", -1.0), ("tz_nm", -1.0)]
    {
        let (p, m) = (float(&plain.forces, c), float(&mirrored.forces, c));
        assert!(p.iter().zip(&m).all(|(p, m)| *m == p.map(|v| sign * v)), "{c}");
    }
    let (pc, mc) = (text(&plain.events, "context"), text(&mirrored.events, "context"));
    assert!(pc.iter().any(|c| c == "Left"));
    for (p, m) in pc.iter().zip(&mc) {
        let want = match p.as_str() {
            "Left" => "Right",
            "Right" => "Left",
            other => other,
        };
        assert_eq!(m, want);
    }
    let warnings = text(&mirrored.trial, "warnings");
    assert!(warnings[0].contains("mirrored"), "{warnings:?}");
}
