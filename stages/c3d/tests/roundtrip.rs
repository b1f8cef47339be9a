//! The writer: write then read gives the same data (for every corpus file we
//! read, and for a synthetic file with 300 points, so LABELS2 is used), and
//! ezc3d reads what we write (fixture from `tests/reference/c3d_written.py`).

mod common;
use common::*;

use std::path::{Path, PathBuf};

use stance_c3d::{Analogs, C3d, Event, Header, Parameters, Points, Processor};

fn assert_same_data(a: &C3d, b: &C3d, what: &str) {
    assert_eq!(a.points.count, b.points.count, "{what}: points");
    assert_eq!(a.points.frames, b.points.frames, "{what}: frames");
    assert_eq!(a.points.labels, b.points.labels, "{what}: point labels");
    assert_eq!(a.points.units, b.points.units, "{what}: units");
    assert_eq!(a.points.rate_hz as f32, b.points.rate_hz as f32, "{what}: rate");
    for i in 0..a.points.xyz.len() {
        let (ra, rb) = (a.points.residual[i], b.points.residual[i]);
        assert_eq!(ra < 0.0, rb < 0.0, "{what}: validity of point value {i}");
        if ra >= 0.0 {
            let same = |x: f32, y: f32| x == y || (x.is_nan() && y.is_nan());
            assert!((0..3).all(|d| same(a.points.xyz[i][d], b.points.xyz[i][d])), "{what}: point value {i}");
            // The residual is stored as a multiple of the scale.
            assert!((ra - rb).abs() <= b.scale * 0.5 + 1e-6, "{what}: residual {i}: {ra} vs {rb}");
        }
    }
    assert_eq!(a.analogs.channels, b.analogs.channels, "{what}: channels");
    assert_eq!(a.analogs.samples, b.analogs.samples, "{what}: samples");
    assert_eq!(a.analogs.labels, b.analogs.labels, "{what}: analog labels");
    assert_eq!(a.analogs.units, b.analogs.units, "{what}: analog units");
    for (i, (x, y)) in a.analogs.values.iter().zip(&b.analogs.values).enumerate() {
        assert!(*x as f32 == *y as f32 || (x.is_nan() && y.is_nan()), "{what}: analog value {i}: {x} vs {y}");
    }
    assert_eq!(a.events.len(), b.events.len(), "{what}: events");
    for (e, f) in a.events.iter().zip(&b.events) {
        assert_eq!((e.label.as_str(), e.context.as_str()), (f.label.as_str(), f.context.as_str()), "{what}: event");
        assert!((e.time_s - f.time_s).abs() < 1e-4, "{what}: event time {} vs {}", e.time_s, f.time_s);
    }
}

#[test]
fn every_readable_corpus_file_survives_write_and_read() {
    let Some(dir) = corpus() else { return };
    let mut n = 0;
    for f in c3d_files(&dir) {
        let Ok(c) = stance_c3d::read_file(&f) else { continue };
        let bytes = c.to_bytes();
        let back = C3d::from_bytes(&bytes).unwrap_or_else(|e| panic!("{}: cannot read what we wrote: {e}", f.display()));
        // Inconsistencies of the source may survive (a rate that does not
        // match its samples per frame); the writer adds none of its own.
        let new: Vec<_> = back.warnings.iter().filter(|w| !c.warnings.contains(w)).collect();
        assert!(new.is_empty(), "{}: our own file has new warnings: {new:?}", f.display());
        assert_same_data(&c, &back, &f.display().to_string());
        // Writing is deterministic and idempotent.
        assert_eq!(back.to_bytes(), bytes, "{}", f.display());
        n += 1;
    }
    eprintln!("{n} corpus files written and read back identically");
}

/// A synthetic recording with 300 points (so labels spill into LABELS2),
/// invalid samples, analog channels and events.
pub fn synthetic() -> C3d {
    let (count, frames, channels, spf) = (300usize, 5usize, 3usize, 4usize);
    let mut xyz = Vec::new();
    let mut residual = Vec::new();
    for f in 0..frames {
        for k in 0..count {
            xyz.push([k as f32 * 1.5 + f as f32 * 0.25, -(k as f32), 1000.0 + f as f32]);
            // Every seventh sample invalid.
            residual.push(if (f * count + k) % 7 == 3 { -1.0 } else { ((k % 5) as f32) * 0.5 });
        }
    }
    let values: Vec<f64> = (0..frames * spf * channels).map(|i| ((i as f64) * 0.37).sin() * 100.0).collect();
    let n = xyz.len();
    C3d {
        processor: Processor::Intel,
        header: Header {
            parameter_block: 2,
            key: 0x50,
            points: count as u16,
            analog_values_per_frame: (channels * spf) as u16,
            first_frame: 1,
            last_frame: frames as u16,
            max_interpolation_gap: 0,
            scale: -0.5,
            data_start_block: 0,
            analog_samples_per_frame: spf as u16,
            frame_rate: 200.0,
            events: Vec::new(),
        },
        parameters: Parameters::default(),
        float_storage: true,
        scale: 0.5,
        first_frame: 1,
        points: Points {
            labels: (0..count).map(|k| format!("M{k:03}")).collect(),
            descriptions: vec![String::new(); count],
            units: "mm".into(),
            rate_hz: 200.0,
            frames,
            count,
            xyz,
            residual,
            cameras: vec![5; n],
        },
        analogs: Analogs {
            labels: vec!["EMG1".into(), "EMG2".into(), "Fz".into()],
            descriptions: vec![String::new(); channels],
            units: vec!["V".into(), "V".into(), "N".into()],
            rate_hz: 800.0,
            samples_per_frame: spf,
            channels,
            samples: frames * spf,
            values,
        },
        events: vec![
            Event { label: "Foot Strike".into(), context: "Right".into(), description: "IC".into(), time_s: 0.005, source: "EVENT" },
            Event { label: "Foot Off".into(), context: "Left".into(), description: String::new(), time_s: 0.015, source: "EVENT" },
        ],
        warnings: Vec::new(),
    }
}

fn written_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/reference/fixtures/stance_written.c3d")
}

#[test]
fn synthetic_file_round_trips_and_is_the_committed_fixture() {
    let c = synthetic();
    let bytes = c.to_bytes();
    let back = C3d::from_bytes(&bytes).unwrap();
    assert!(back.warnings.is_empty(), "{:?}", back.warnings);
    assert_same_data(&c, &back, "synthetic");
    assert!(back.parameters.get("POINT", "LABELS2").is_some(), "300 labels need LABELS2");
    if std::env::var("STANCE_REGENERATE_FIXTURES").is_ok() {
        std::fs::write(written_path(), &bytes).unwrap();
    }
    let committed = std::fs::read(written_path()).expect("fixture present");
    assert!(
        committed == bytes,
        "the writer's output changed: regenerate with STANCE_REGENERATE_FIXTURES=1 cargo test -p stance-c3d --test roundtrip, then run tests/reference/c3d_written.py"
    );
}

#[test]
fn ezc3d_reads_what_we_write() {
    let c = synthetic();
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/reference/fixtures/stance_written_ezc3d.json");
    let fx: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).expect("fixture present")).unwrap();
    // The fixture describes the committed file, which the test above keeps
    // equal to the writer's current output.
    use sha2::Digest;
    let committed = std::fs::read(written_path()).unwrap();
    assert_eq!(fx["sha256"].as_str().unwrap(), format!("{:x}", sha2::Sha256::digest(&committed)));
    let labels: Vec<String> = fx["point_labels"].as_array().unwrap().iter().map(|v| v.as_str().unwrap().to_string()).collect();
    assert_eq!(labels, c.points.labels);
    let analog_labels: Vec<String> = fx["analog_labels"].as_array().unwrap().iter().map(|v| v.as_str().unwrap().to_string()).collect();
    assert_eq!(analog_labels, c.analogs.labels);
    assert_eq!(fx["n_frames"].as_u64(), Some(c.points.frames as u64));
    assert_eq!(fx["point_rate"].as_f64(), Some(c.points.rate_hz));
    assert_eq!(fx["analog_rate"].as_f64(), Some(c.analogs.rate_hz));
    // Every point value.
    let pts = fx["points"].as_array().unwrap(); // [frame][point] = [x, y, z] or null
    for (f, row) in pts.iter().enumerate() {
        for (k, v) in row.as_array().unwrap().iter().enumerate() {
            let i = c.points.index(f, k);
            if c.points.residual[i] < 0.0 {
                assert!(v.is_null(), "frame {f} point {k}: ezc3d reads a value for an invalid point");
            } else {
                let xyz: Vec<f64> = v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
                for (d, v) in xyz.iter().enumerate() {
                    assert_eq!(*v as f32, c.points.xyz[i][d], "frame {f} point {k}");
                }
            }
        }
    }
    let analogs = fx["analogs"].as_array().unwrap(); // [sample][channel]
    for (s, row) in analogs.iter().enumerate() {
        for (ch, v) in row.as_array().unwrap().iter().enumerate() {
            assert_eq!(v.as_f64().unwrap() as f32, c.analogs.value(s, ch) as f32, "sample {s} channel {ch}");
        }
    }
    let events = fx["events"].as_array().unwrap();
    assert_eq!(events.len(), 2);
    assert_eq!(events[0]["label"], "Foot Strike");
    assert_eq!(events[1]["context"], "Left");
    assert!((events[1]["time_s"].as_f64().unwrap() - 0.015).abs() < 1e-6);
}
