//! `stance-id` on a real single-leg drop jump (LASEM SLDJ01), and its bad input.
//!
//! The data set does not publish the subject's mass: 75 kg is **assumed**
//! here, so per-kg values are indicative only; energies scale with 1/mass.

use std::path::Path;
use std::process::Command;

use stance_table::read_table;

mod common;
use common::{model_and_poses, prepare};
use stance_kinematics::inertia::Sex;

#[test]
fn real_drop_jump_metrics_and_bad_input() {
    let Some(base) = stance_table::testdata::shared_data("c3d/psbiomech_lasem/Baseline") else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("stance-id-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (sm, sf) = prepare(&dir, "FAILT01", "static02", &base.join("FAILT01_static02.c3d"));
    let (dm, df) = prepare(&dir, "FAILT01", "SLDJ01", &base.join("FAILT01_SLDJ01.c3d"));
    let set = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/markersets/lasem.toml");
    let (model, segments, poses) = model_and_poses(&dir, &sm, &dm, &set, Sex::Male, &[]);
    let id_with = |forces: &Path, mass: &str, extra: &[&str]| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_stance-id"));
        c.args(extra);
        c.arg("--poses").arg(&poses).arg("--subject-model").arg(&model).arg("--segments").arg(&segments).arg("--forces").arg(forces);
        if !mass.is_empty() {
            c.args(["--mass-kg", mass]);
        }
        c.arg("--out")
            .arg(dir.join("kin.parquet"))
            .arg("--out-metrics")
            .arg(dir.join("metrics.parquet"))
            .arg("--out-curves")
            .arg(dir.join("curves.parquet"));
        let o = c.output().unwrap();
        (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let id = |forces: &Path, mass: &str| id_with(forces, mass, &[]);
    let (ok, err) = id(&df, "75");
    assert!(ok, "{err}");
    let m = read_table(&dir.join("metrics.parquet")).unwrap();
    let v = |c: &str| m.f64(c).unwrap().value(0);
    assert_eq!(m.str("side").unwrap().value(0), "R", "the right foot lands on plate 1");
    // Physiological ranges for a drop landing (Zhang et al. 2000 at 0.32 m:
    // eccentric work ankle 0.52, knee 1.21, hip 0.94 J/kg; Xu et al. 2024: TED
    // 6.0 ± 0.8 J/kg over its own phase definition).
    for (c, lo, hi) in [
        ("aica_deg", 5.0, 45.0),
        ("arom_deg", 20.0, 80.0),
        ("peak_knee_flexion_deg", 40.0, 120.0),
        ("ankle_energy_j_kg", 0.1, 2.0),
        ("knee_energy_j_kg", 0.2, 3.0),
        ("hip_energy_j_kg", 0.1, 3.0),
        ("peak_knee_sagittal_moment_nm_kg", 0.5, 4.0),
    ] {
        assert!((lo..hi).contains(&v(c)), "{c} = {} outside {lo}..{hi}", v(c));
    }
    // The leg's joints absorb part of what the body loses: reported, not hidden.
    let ratio = v("energy_balance_ratio");
    eprintln!("energy balance: body loses {:.2} J/kg, TED {:.2} J/kg, ratio {ratio:.2}", v("com_energy_loss_j_kg"), v("ted_j_kg"));
    assert!(v("com_energy_loss_j_kg") > 1.0 && (0.1..1.5).contains(&ratio), "{ratio}");
    let ic = v("ic_time_s");
    assert!((4.0..4.3).contains(&ic) && v("landing_end_time_s") > ic, "{ic}");
    let k = read_table(&dir.join("kin.parquet")).unwrap();
    assert_eq!(k.num_rows(), 693);
    let c = read_table(&dir.join("curves.parquet")).unwrap();
    assert_eq!(c.num_rows(), 101);
    // 100 % is the maximum knee flexion of the phase.
    assert!((c.f64("knee_flexion_deg").unwrap().value(100) - v("peak_knee_flexion_deg")).abs() < 1e-9);
    // Bad input: unknown mass; a trial without plate contact (the static).
    let (ok, err) = id(&df, "");
    assert!(!ok && err.contains("body mass is not known"), "{err}");
    let (ok, err) = id(&sf, "75");
    assert!(!ok && err.contains("no force plate is loaded"), "{err}");
    // Overrides: plate 2 carries nothing in this trial; plate 9 does not exist.
    let (ok, err) = id_with(&df, "75", &["--plate", "2"]);
    assert!(!ok && err.contains("plate 2 is never loaded"), "{err}");
    let (ok, err) = id_with(&df, "75", &["--plate", "9"]);
    assert!(!ok && err.contains("--plate 9"), "{err}");
    let (ok, err) = id_with(&df, "75", &["--plate", "1", "--side", "R"]);
    assert!(ok, "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
