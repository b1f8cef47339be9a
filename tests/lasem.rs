//! The LASEM pipeline (tests/pipelines/lasem) on the real drop jumps in
//! ../shared/data: import, filtering and joint angles for both exports.

use stance_e2e::{Run, repo_root, stance_bin};

#[test]
fn lasem_pipeline_runs_on_the_real_drop_jumps() {
    let shared = repo_root().join("../shared/data/c3d/psbiomech_lasem");
    if !shared.is_dir() {
        assert_ne!(std::env::var("CI").as_deref(), Ok("true"), "CI=true but {} is missing", shared.display());
        eprintln!("\n*** SKIPPED: {} is absent ***\n", shared.display());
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
    // 8 recordings imported and filtered, 6 dynamic trials with angles.
    assert_eq!(r.counts(), (22, 0, 0), "{r:?}");
    assert_eq!(run().counts(), (0, 22, 0));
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
    }
    std::fs::remove_dir_all(&out).unwrap();
}
