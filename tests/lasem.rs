//! The LASEM pipeline (tests/pipelines/lasem) on the real drop jumps in
//! ../shared/data: import, filtering, joint angles, inverse dynamics, landing
//! metrics and the ACL stage for both exports.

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
            std::process::Command::new(stance_bin()).arg("-p").arg(&pipeline).arg("--out-dir").arg(&out).arg("run").output().unwrap(),
        )
    };
    let r = run();
    // 8 recordings imported and their markers filtered; a subject model
    // from each of the two static trials; for the 6 dynamic trials poses
    // and angles, filtered forces, inverse dynamics and the ACL in both
    // scalings; the normality and correlations, the correlations' SPSS
    // export and the report.
    assert_eq!(r.counts(), (52, 0, 0), "{r:?}");
    assert_eq!(run().counts(), (0, 52, 0));
    // The report of the real trials: one quality-control plot per landing,
    // the import warnings listed, trial-level scatter plots.
    let html = std::fs::read_to_string(out.join("reports/index.html")).unwrap();
    assert_eq!(html.matches("<figure id=\"qc_").count(), 6);
    // Marker QC per landing; the recordings' gaps the filter filled are
    // listed (printed for the notes).
    assert_eq!(html.matches("<figure id=\"qcm_").count(), 6);
    for cap in html.split("gap-filled stretches shaded: ").skip(1) {
        eprintln!("marker QC, gap-filled: {}", &cap[..cap.find('<').unwrap_or(cap.len()).min(300)]);
    }
    assert!(html.contains("<h2>Import warnings</h2>") && html.contains("one point per trial"));
    let corr = stance_table::read_table(&out.join("stats/correlations.parquet")).unwrap();
    let (var, pred, n, rr) =
        (corr.str("variable").unwrap(), corr.str("predictor").unwrap(), corr.i64("n").unwrap(), corr.f64("r").unwrap());
    let row = (0..corr.num_rows()).find(|&i| var.value(i) == "ted_j_kg" && pred.value(i) == "arom_deg").unwrap();
    assert_eq!(n.value(row), 6);
    eprintln!("TED vs AROM over the six drop jumps: r = {:.3}, P = {:.3}", rr.value(row), corr.f64("p").unwrap().value(row));
    let sav = std::fs::read(out.join("export/correlations.sav")).unwrap();
    assert!(sav.starts_with(b"$FL2"));
    for trial in ["SLDJ01", "SLDJ02", "SLDJ03", "SLDJ04", "SLDJ02b", "SLDJ06b"] {
        let t = stance_table::read_table(&out.join(format!("kinematics/FAILT01_{trial}_angles.parquet"))).unwrap();
        let side = t.str("side").unwrap();
        let knee = t.f64("knee_flexion_deg").unwrap();
        let peak = (0..t.num_rows()).filter(|&i| side.value(i) == "R").map(|i| knee.value(i)).fold(f64::MIN, f64::max);
        // A landing flexes the knee well past 60°, and never past 160°.
        assert!((60.0..160.0).contains(&peak), "{trial}: peak right knee flexion {peak}");
        // The landing metrics, with the mass estimated from the landing (the
        // data set publishes none): physiological ranges for a drop landing
        // (Zhang et al. 2000; Xu et al. 2024 reports PVGRF 36.6 ± 5.1 N/kg and TED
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
            v("body_mass_kg"),
            v("aica_deg"),
            v("arom_deg"),
            v("pvgrf_n_kg"),
            v("ted_j_kg"),
            v("ankle_energy_j_kg"),
            v("knee_energy_j_kg"),
            v("hip_energy_j_kg"),
            v("energy_balance_ratio")
        );
        // The ACL, scaled (F_max at 15 % strain) and absolute: the same
        // strains, forces in the ratio of the scalings; the ACL stage's own
        // row, keyed as the landing metrics' for the join, none of their
        // columns.
        let scaled = stance_table::read_table(&out.join(format!("acl/FAILT01_{trial}_acl_metrics.parquet"))).unwrap();
        let absolute = stance_table::read_table(&out.join(format!("acl_absolute/FAILT01_{trial}_acl_metrics.parquet"))).unwrap();
        let s = |c: &str| scaled.f64(c).unwrap().value(0);
        let a = |c: &str| absolute.f64(c).unwrap().value(0);
        for key in ["subject", "trial", "side"] {
            assert_eq!(scaled.str(key).unwrap().value(0), m.str(key).unwrap().value(0));
        }
        assert!(scaled.batch.column_by_name("ted_j_kg").is_none() && m.batch.column_by_name("paf_n").is_none(), "one writer per column");
        assert_eq!(s("peak_am_strain"), a("peak_am_strain"));
        // Skin-marker knee rotations about the condyles' centre strain the
        // bundles by a few per cent at most (the posterolateral slackens
        // with flexion); shear and valgus well under McLean et al. 2008's thresholds.
        assert!(
            (-0.05..0.08).contains(&s("peak_am_strain")) && (-0.15..0.08).contains(&s("peak_pl_strain")),
            "{trial}: strains {} {}",
            s("peak_am_strain"),
            s("peak_pl_strain")
        );
        assert!(s("paf_n") >= 0.0 && a("paf_n") >= 0.0 && a("paf_n") <= s("paf_n"));
        assert!(s("peak_anterior_shear_n").abs() < 2000.0 && s("peak_valgus_moment_nm").abs() < 125.0);
        assert!(!scaled.bool("acl_injury_anterior_shear").unwrap().value(0) && !scaled.bool("acl_injury_valgus").unwrap().value(0));
        eprintln!(
            "{trial}: ACL peak strain AM {:.4}, PL {:.4}; PAF {:.3} N scaled ({:.4} N/kg), {:.2e} N absolute; peak anterior shear {:.0} N, valgus {:.1} N m in the first 100 ms",
            s("peak_am_strain"),
            s("peak_pl_strain"),
            s("paf_n"),
            s("paf_n_kg"),
            a("paf_n"),
            s("peak_anterior_shear_n"),
            s("peak_valgus_moment_nm")
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// The drop-landing model calibrated to FAILT01's three left-leg jumps,
/// mirrored to the right leg (tests/pipelines/lasem/calibration.toml, a
/// short budget here): the chain runs to the fit table, the report and the
/// export; the default 20 mm inverse-kinematics gate refuses these trials
/// (the model's hinge knee does not follow the markers through the
/// landing's deep flexion), which is why the pipeline raises it.
#[test]
fn the_drop_landing_model_calibrates_to_the_real_mirrored_jumps() {
    let Some(data) = stance_table::testdata::shared_data("c3d/psbiomech_lasem") else { return };
    let root = repo_root();
    let dir = root.join("tests/pipelines/lasem");
    let out = std::env::temp_dir().join(format!("stance-lasem-calibration-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let text = std::fs::read_to_string(dir.join("calibration.toml")).unwrap();
    let budget = "evaluations = 20000";
    assert!(text.contains(budget), "the pipeline's budget changed: update this test");
    let abs = |p: std::path::PathBuf| p.display().to_string();
    let text = text
        .replace(budget, "evaluations = 120")
        .replace("../../../../shared/data/c3d/psbiomech_lasem/", &format!("{}/", abs(data)))
        .replace("../../../data/markersets/", &format!("{}/", abs(root.join("data/markersets"))))
        .replace("\"calibration_cohort.csv\"", &format!("\"{}\"", abs(dir.join("calibration_cohort.csv"))));
    std::fs::write(out.join("calibration.toml"), text).unwrap();
    let r = Run::from_output(
        std::process::Command::new(stance_bin())
            .arg("-p")
            .arg(out.join("calibration.toml"))
            .arg("--out-dir")
            .arg(out.join("out"))
            .arg("run")
            .output()
            .unwrap(),
    );
    assert_eq!(r.counts().2, 0, "{r:?}");
    let o = |rel: &str| out.join("out").join(rel);
    // Mirrored on import: the left foot's events are the right's now.
    let trial = stance_table::read_table(&o("import/FAILT01_SLDJ03/trial.parquet")).unwrap();
    assert!(trial.str("warnings").unwrap().value(0).contains("mirrored"));
    // The fit to the mean and each of the three trials' predictions.
    let fit = stance_table::read_table(&o("calibrate/FAILT01_fit.parquet")).unwrap();
    assert_eq!(fit.num_rows(), 12 * 4);
    assert!(o("reports/index.html").exists() && o("export/calibration_fit.sav").exists());
    // The default gate refuses the real jumps, naming the trial.
    let tables = |kind: &str| -> Vec<String> {
        ["SLDJ03", "SLDJ04", "SLDJ06b"]
            .iter()
            .map(|t| match kind {
                "coordinates" => abs(o(&format!("kinematics/FAILT01_{t}_coordinates.parquet"))),
                k => abs(o(&format!("import/FAILT01_{t}/{k}.parquet"))),
            })
            .collect()
    };
    let refused = std::process::Command::new(stance_e2e::bin_dir().join("stance-calibrate"))
        .arg("targets")
        .args(tables("coordinates"))
        .arg("--forces")
        .args(tables("forces"))
        .arg("--events")
        .args(tables("events"))
        .args(["--plate", "2", "--scenario", "drop-landing", "--subject", "M,50.8,1.69"])
        .arg("--out")
        .arg(out.join("t.parquet"))
        .arg("--out-initial")
        .arg(out.join("t.toml"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success() && stderr.contains("FAILT01 SLDJ0") && stderr.contains("mm RMS from the markers"), "{stderr}");
    let _ = std::fs::remove_dir_all(&out);
}

/// stance-diagnose's front door on FAILT01's five distinct drop jumps
/// (tests/pipelines/lasem/diagnosis_cohort.csv: two right-leg jumps as
/// recorded, three left-leg ones mirrored, the static trial imported both
/// ways, each trial's landing plate found): the chain runs from the C3D
/// files, and the diagnosis states what five trials can find — no window
/// at α = 0.05 (the smallest attainable P is 1/16), no candidate (1/32
/// each, 2/32 after Holm over two). Small budgets: the verdict is the
/// trials' number's, not the fit's.
#[test]
fn the_front_door_diagnoses_the_five_real_jumps_and_says_what_five_trials_can_find() {
    if stance_table::testdata::shared_data("c3d/psbiomech_lasem").is_none() {
        return;
    }
    let root = repo_root();
    let out = std::env::temp_dir().join(format!("stance-lasem-diagnosis-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = std::process::Command::new(stance_e2e::bin_dir().join("stance-diagnose"))
        .arg("--manifest")
        .arg(root.join("tests/pipelines/lasem/diagnosis_cohort.csv"))
        .args(["--subject", "FAILT01", "--marker-set"])
        .arg(root.join("data/markersets/lasem.toml"))
        .args(["--scenario", "drop-landing", "--max-marker-error-m", "0.045", "--folds", "5", "--evaluations", "40"])
        .args(["--candidates", "foot_friction,sync_offset", "--candidate-evaluations", "8", "--refit-evaluations", "0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let d: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("diagnosis.json")).unwrap()).unwrap();
    let trials: Vec<&str> = d["trials"].as_array().unwrap().iter().map(|t| t.as_str().unwrap()).collect();
    assert_eq!(trials, ["SLDJ01", "SLDJ02", "SLDJ03", "SLDJ04", "SLDJ06b"]);
    // The left-leg jumps were mirrored, the right-leg ones not; the static trial both ways.
    let chain = out.join("chain/out");
    let warnings = |t: &str| {
        stance_table::read_table(&chain.join(format!("import/FAILT01_{t}/trial.parquet")))
            .unwrap()
            .str("warnings")
            .unwrap()
            .value(0)
            .to_string()
    };
    assert!(warnings("SLDJ03").contains("mirrored") && !warnings("SLDJ01").contains("mirrored"));
    assert!(
        chain.join("subjects/FAILT01_static02_left_model.parquet").exists()
            && chain.join("subjects/FAILT01_static02_model.parquet").exists()
    );
    // What five trials can find.
    let power = &d["power"];
    assert_eq!(power["trials"], 5);
    assert_eq!((power["locate_p_min"].as_f64(), power["locatable"].as_bool()), (Some(1.0 / 16.0), Some(false)));
    assert_eq!((power["accept_p_min"].as_f64(), power["accept_p_min_holm"].as_f64()), (Some(1.0 / 32.0), Some(2.0 / 32.0)));
    assert_eq!((power["acceptable"].as_bool(), power["detectable_sd"].is_null()), (Some(false), true));
    assert!(d["located"].as_array().unwrap().is_empty() && d["left_out"].as_array().unwrap().is_empty());
    assert!(stderr.contains("no mismatch of any size can be located"), "{stderr}");
    let _ = std::fs::remove_dir_all(&out);
}
