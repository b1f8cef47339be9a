//! The LASEM pipeline (tests/pipelines/lasem) on the real drop jumps in
//! ../shared/data: import, filtering and joint angles for both exports.

use stance_e2e::{Run, repo_root, stance_bin};

#[test]
fn lasem_pipeline_runs_on_the_real_drop_jumps() {
    if stance_table::testdata::shared_data("c3d/psbiomech_lasem").is_none() {
        return;
    }
    let out = std::env::temp_dir().join(format!("stance-lasem-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let pipeline = repo_root().join("tests/pipelines/lasem/pipeline.toml");
    let run = || {
        Run::from_output(
            std::process::Command::new(stance_bin())
                .arg("-p")
                .arg(&pipeline)
                .arg("--out-dir")
                .arg(&out)
                .arg("run")
                .output()
                .unwrap(),
        )
    };
    let r = run();
    // 8 recordings imported and their markers filtered; for the 6 dynamic
    // trials angles, filtered forces and inverse dynamics.
    assert_eq!(r.counts(), (34, 0, 0), "{r:?}");
    assert_eq!(run().counts(), (0, 34, 0));
    for trial in ["SLDJ01", "SLDJ02", "SLDJ03", "SLDJ04", "SLDJ02b", "SLDJ06b"] {
        let t = stance_table::read_table(&out.join(format!("kinematics/FAILT01_{trial}_angles.parquet"))).unwrap();
        let side = t.str("side").unwrap();
        let knee = t.f64("knee_flexion_deg").unwrap();
        let peak = (0..t.num_rows())
            .filter(|&i| side.value(i) == "R")
            .map(|i| knee.value(i))
            .fold(f64::MIN, f64::max);
        // A landing flexes the knee well past 60°, and never past 160°.
        assert!((60.0..160.0).contains(&peak), "{trial}: peak right knee flexion {peak}");
        // The landing metrics, with the mass estimated from the landing (the
        // data set publishes none): physiological ranges for a drop landing
        // (Zhang et al. 2000; seed 001 reports PVGRF 36.6 ± 5.1 N/kg and TED
        // 6.0 ± 0.8 J/kg for its own protocol).
        let m = stance_table::read_table(&out.join(format!("id/FAILT01_{trial}_metrics.parquet"))).unwrap();
        let v = |c: &str| m.f64(c).unwrap().value(0);
        for (c, lo, hi) in [
            ("body_mass_kg", 40.0, 70.0),
            ("pvgrf_n_kg", 15.0, 45.0),
            ("ted_j_kg", 1.5, 8.0),
            ("aica_deg", 5.0, 40.0),
            ("arom_deg", 25.0, 70.0),
            ("knee_energy_j_kg", 0.5, 3.5),
            ("energy_balance_ratio", 0.5, 1.1),
        ] {
            assert!((lo..hi).contains(&v(c)), "{trial}: {c} = {} outside {lo}..{hi}", v(c));
        }
        eprintln!(
            "{trial}: mass {:.1} kg, AICA {:.1}°, AROM {:.1}°, PVGRF {:.1} N/kg, TED {:.2} J/kg (ankle {:.2}, knee {:.2}, hip {:.2}), energy balance {:.2}",
            v("body_mass_kg"), v("aica_deg"), v("arom_deg"), v("pvgrf_n_kg"), v("ted_j_kg"), v("ankle_energy_j_kg"), v("knee_energy_j_kg"), v("hip_energy_j_kg"), v("energy_balance_ratio")
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}
