//! Initial contact on the unfiltered force.
//!
//! The 10 N rule on the 20 Hz-filtered force fires before the foot lands:
//! the zero-lag filter spreads the impact backwards. `stance-import` finds
//! the contact on the unfiltered force (`Force On` events) and `stance-id`
//! takes initial contact from them. Checked on simulated landings, whose
//! C3D files carry the simulator's own contact instant as their
//! `Foot Strike` event (the truth), and on a real drop jump, whose lab
//! marked its own `Foot Off`.

use std::path::{Path, PathBuf};
use std::process::Command;

use arrow_array::Array;
use stance_dynamics::landing::{force_on, initial_contact};
use stance_kinematics::inertia::Sex;
use stance_table::{Table, read_table};

mod common;
use common::{model_and_poses, prepare};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The first `label` event of the table (any context).
fn event(events: &Table, label: &str) -> Option<f64> {
    let (l, t) = (events.str("label").unwrap(), events.f64("time_s").unwrap());
    (0..events.num_rows()).filter(|&r| l.value(r) == label && t.is_valid(r)).map(|r| t.value(r)).min_by(f64::total_cmp)
}

/// Initial contact by the 10 N rule on plate 1 of a forces table.
fn contact_on(forces: &Path) -> f64 {
    let t = read_table(forces).unwrap();
    let (plate, time, fz) = (t.i64("plate").unwrap(), t.f64("time_s").unwrap(), t.f64("fz_n").unwrap());
    let rows: Vec<usize> = (0..t.num_rows()).filter(|&r| plate.value(r) == 1).collect();
    let f: Vec<f64> = rows.iter().map(|&r| if fz.is_valid(r) { fz.value(r) } else { f64::NAN }).collect();
    let s: Vec<f64> = rows.iter().map(|&r| time.value(r)).collect();
    initial_contact(&f, &s, 10.0, 10).unwrap()
}

#[test]
fn contact_on_the_raw_force_is_the_simulated_contact() {
    let dir = std::env::temp_dir().join(format!("stance-events-synth-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut worst_raw = 0.0f64;
    let mut least_early = f64::INFINITY;
    for trial in ["S01_T01", "S02_T02", "S05_T03", "S12_T01"] {
        let c3d = repo().join(format!("data/trials/{trial}.c3d"));
        let (_, forces) = prepare(&dir, &trial[..3], trial, &c3d);
        let events = read_table(&dir.join(format!("{trial}_events.parquet"))).unwrap();
        let truth = event(&events, "Foot Strike").expect("the simulated contact");
        let raw = force_on(&events, 1).unwrap().expect("a Force On on plate 1");
        let filtered = contact_on(&forces);
        eprintln!(
            "{trial}: simulated contact {:.4} s; Force On (unfiltered) {:+.2} ms; 10 N on the 20 Hz force {:+.2} ms",
            truth,
            (raw - truth) * 1e3,
            (filtered - truth) * 1e3
        );
        worst_raw = worst_raw.max((raw - truth).abs());
        least_early = least_early.min(truth - filtered);
        // One contact on the plate, never left within the recording.
        assert_eq!(event(&events, "Force Off"), None, "{trial}");
    }
    // The simulated force rises from zero at contact: 10 N is reached 1–2
    // samples later.
    assert!(worst_raw <= 2.5e-3, "Force On {:.2} ms from the simulated contact", worst_raw * 1e3);
    assert!(least_early > 3e-3, "the filtered force's contact is only {:.2} ms early", least_early * 1e3);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn stance_id_takes_initial_contact_from_the_events() {
    let Some(base) = stance_table::testdata::shared_data("c3d/psbiomech_lasem/Baseline") else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("stance-events-lasem-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (sm, _) = prepare(&dir, "FAILT01", "static02", &base.join("FAILT01_static02.c3d"));
    let (dm, df) = prepare(&dir, "FAILT01", "SLDJ01", &base.join("FAILT01_SLDJ01.c3d"));
    let (_, other_events) = (prepare(&dir, "FAILT01", "SLDJ02", &base.join("FAILT01_SLDJ02.c3d")), dir.join("SLDJ02_events.parquet"));
    let events = dir.join("SLDJ01_events.parquet");
    let set = repo().join("data/markersets/lasem.toml");
    let (model, segments, poses) = model_and_poses(&dir, &sm, &dm, &set, Sex::Male, &[]);
    let id = |extra: &[&str], events: Option<&Path>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_stance-id"));
        c.args(extra);
        c.arg("--poses").arg(&poses).arg("--subject-model").arg(&model).arg("--segments").arg(&segments).arg("--forces").arg(&df);
        if let Some(e) = events {
            c.arg("--events").arg(e);
        }
        c.args(["--mass-kg", "75"]).arg("--out").arg(dir.join("kin.parquet")).arg("--out-metrics").arg(dir.join("metrics.parquet"));
        let o = c.output().unwrap();
        let ic = o.status.success().then(|| read_table(&dir.join("metrics.parquet")).unwrap().f64("ic_time_s").unwrap().value(0));
        (ic, String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let table = read_table(&events).unwrap();
    let raw = force_on(&table, 1).unwrap().expect("the landing's Force On");
    let (with, err) = id(&[], Some(&events));
    assert_eq!(with, Some(raw), "{err}");
    // Without the events, the 10 N rule runs on the forces given. This
    // data set's exported force is already smooth (the lab filtered it), so
    // here the 20 Hz filter moves the contact by at most a sample.
    let (without, err) = id(&[], None);
    let early = raw - without.unwrap_or_else(|| panic!("{err}"));
    assert_eq!(without, Some(contact_on(&df)));
    assert!(early.abs() <= 1.5e-3, "{early}");
    // The lab's own Foot Off of the landing foot (its EVENT group) is the
    // plate's Force Off.
    let (label, context, time) = (table.str("label").unwrap(), table.str("context").unwrap(), table.f64("time_s").unwrap());
    let lab_off = (0..table.num_rows()).find(|&r| label.value(r) == "Foot Off" && context.value(r) == "Right").map(|r| time.value(r));
    let off = event(&table, "Force Off").expect("the plate is left at the end");
    eprintln!(
        "FAILT01 SLDJ01: Force On {raw:.3} s (on the 20 Hz force {:+.1} ms); Force Off {off:.3} s, the lab's Foot Off {:.3} s",
        (without.unwrap() - raw) * 1e3,
        lab_off.unwrap()
    );
    assert!((off - lab_off.unwrap()).abs() <= 5e-3, "Force Off {off} s, the lab's Foot Off {lab_off:?} s");
    // Bad input: another trial's events; a plate with no Force On.
    let (ic, err) = id(&[], Some(&other_events));
    assert!(ic.is_none() && err.contains("SLDJ02_events.parquet") && err.contains("trial SLDJ02"), "{err}");
    let (ic, err) = id(&["--plate", "2"], Some(&events));
    assert!(ic.is_none() && err.contains("no `Force On` event of Plate 2"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
