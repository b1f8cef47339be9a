//! McLean et al. 2008's study pipeline (`pipelines/sidestep-study.toml`)
//! end to end on a small synthetic sidestep cohort: the measured chain,
//! the model's coordinates, per-subject targets, calibration (a short
//! budget here), the fit and curves tables, the calibrated model's knee
//! loads and their peaks, the diagnosis of the calibrated model, the Monte
//! Carlo and its Friedman test, Table 2's test, the report and the SPSS
//! export; a rerun does nothing.

use arrow_array::Array as _;
use stance_e2e::{Project, repo_root};
use stance_table::io::read_table;

#[test]
fn the_sidestep_study_pipeline_runs_from_recordings_to_calibrated_models() {
    let p = Project::new("study");
    // Five trials: the second subject's fifth (seed 1) starts in flight with
    // hip and knee flexed so far that inverse kinematics from the straight
    // standing leg alone fell into the mirror minimum (thigh turned 180°,
    // markers 63 mm off).
    let mut opts = stance_synth::SynthOptions::new(stance_sim::scenario::Kind::Sidestep, 2, 5, 1);
    opts.truth = false;
    stance_synth::write_cohort(&p.path("studies/sidestep"), &opts).unwrap();
    let root = repo_root();
    std::fs::create_dir_all(p.path("data/markersets")).unwrap();
    std::fs::copy(root.join("data/markersets/lasem.toml"), p.path("data/markersets/lasem.toml")).unwrap();
    let text = std::fs::read_to_string(root.join("pipelines/sidestep-study.toml")).unwrap();
    let budget = "evaluations = 20000";
    assert!(text.contains(budget), "the study pipeline's budget changed: update this test");
    let diagnosis = "fold_evaluations = 3000, candidate_evaluations = 120, refit_evaluations = 600";
    let samples = "samples = 5000";
    assert!(text.contains(samples), "the study pipeline's Monte Carlo size changed: update this test");
    assert!(text.contains(diagnosis), "the study pipeline's diagnosis budget changed: update this test");
    p.write(
        "pipelines/sidestep-study.toml",
        &text
            .replace(budget, "evaluations = 120")
            .replace(diagnosis, "fold_evaluations = 40, candidate_evaluations = 12, refit_evaluations = 40")
            .replace(samples, "samples = 20"),
    );
    let args = ["--pipeline", "pipelines/sidestep-study.toml", "run"];
    let run = p.stance(&args);
    assert_eq!(run.counts().2, 0, "{run:?}");
    let out = |rel: &str| p.path(&format!("studies/sidestep/out/{rel}"));
    for s in ["S01", "S02"] {
        let fit = read_table(&out(&format!("calibrate/{s}_fit.parquet"))).unwrap();
        assert_eq!(fit.table_name.as_deref(), Some("calibration_fit"));
        // The fit to the mean, and each of the five trials' predictions.
        assert_eq!(fit.num_rows(), 12 * 6, "{s}");
        // Every frame of every trial solved close to its markers.
        for t in 1..=5 {
            let c = read_table(&out(&format!("kinematics/{s}_T{t:02}_coordinates.parquet"))).unwrap();
            let rms = c.f64("rms_marker_error_m").unwrap();
            let worst = (0..rms.len()).filter(|&r| rms.is_valid(r)).map(|r| rms.value(r)).fold(0.0, f64::max);
            assert!(worst < 0.005, "{s} T{t:02}: a frame's RMS marker error is {:.1} mm", worst * 1e3);
            // Each rotation as the angle it is, not that angle ± 360° (S02
            // T05's fresh start once converged to a hip flexion of −314°
            // for +46°: the same pose, but its mean and SD corrupted).
            for column in ["hip_flexion_deg", "hip_adduction_deg", "hip_rotation_deg", "knee_flexion_deg", "pelvis_twist_deg"] {
                let v = c.f64(column).unwrap();
                let out = (0..v.len()).filter(|&r| v.is_valid(r)).map(|r| v.value(r)).find(|a| a.abs() > 180.0);
                assert!(out.is_none(), "{s} T{t:02}: {column} = {out:?} deg");
            }
        }
        let curves = read_table(&out(&format!("calibrate/{s}_curves.parquet"))).unwrap();
        assert_eq!((curves.table_name.as_deref(), curves.num_rows()), (Some("calibration_curves"), 12 * 200), "{s}");
        let moments = read_table(&out(&format!("calibrate/{s}_moments.parquet"))).unwrap();
        assert_eq!((moments.table_name.as_deref(), moments.num_rows()), (Some("calibration_moments"), 6), "{s}");
        let loads = read_table(&out(&format!("calibrate/{s}_calibrated_stance.parquet"))).unwrap();
        assert_eq!(loads.table_name.as_deref(), Some("sim_stance"));
        assert!(loads.num_rows() >= 200, "{s}: {} samples", loads.num_rows());
        assert_eq!(loads.str("subject").unwrap().value(0), s, "the cohort's subject identifier");
        // The peaks: each the extreme of its signed load over 0-199 ms of
        // the simulation's own table.
        let peaks = read_table(&out(&format!("calibrate/{s}_peaks.parquet"))).unwrap();
        assert_eq!((peaks.table_name.as_deref(), peaks.num_rows()), (Some("knee_load_peaks"), 1), "{s}");
        let time = loads.f64("time_s").unwrap();
        let extreme = |column: &str, sign: f64| {
            let c = loads.f64(column).unwrap();
            (0..c.len()).filter(|&r| time.value(r) < 0.2 - 1e-9).map(|r| sign * c.value(r)).fold(f64::NEG_INFINITY, f64::max)
        };
        for (peak, column, sign) in [
            ("peak_anterior_drawer_n", "anterior_drawer_total_n", 1.0),
            ("peak_extension_moment_nm", "knee_extension_moment_nm", 1.0),
            ("peak_flexion_moment_nm", "knee_extension_moment_nm", -1.0),
            ("peak_valgus_moment_nm", "knee_valgus_moment_nm", 1.0),
            ("peak_varus_moment_nm", "knee_valgus_moment_nm", -1.0),
            ("peak_external_rotation_moment_nm", "knee_external_rotation_moment_nm", 1.0),
            ("peak_internal_rotation_moment_nm", "knee_external_rotation_moment_nm", -1.0),
        ] {
            assert_eq!(peaks.f64(peak).unwrap().value(0), extreme(column, sign), "{s} {peak}");
        }
        let muscles = read_table(&out(&format!("calibrate/{s}_calibrated_muscles.parquet"))).unwrap();
        assert_eq!(muscles.table_name.as_deref(), Some("sim_muscles"));
        let calibrated = std::fs::read_to_string(out(&format!("calibrate/{s}_calibrated.toml"))).unwrap();
        let params = stance_sim::scenario::Params::parse(&calibrated, s).unwrap();
        assert!(params.control.is_none() && params.joint_limits == Some(true), "{s}: not a muscle-driven calibrated model");
        assert!(!out(&format!("calibrate/{s}.checkpoint.json")).exists(), "{s}: the checkpoint outlived the calibration");
        // The diagnosis of the calibrated model: its five trials held out in four folds.
        let diagnosis: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out(&format!("diagnose/{s}/diagnosis.json"))).unwrap()).unwrap();
        assert_eq!((diagnosis["subject"].as_str(), diagnosis["folds"].as_array().map(Vec::len)), (Some(s), Some(4)), "{s}");
        let tested = diagnosis["trials"].as_array().unwrap().len();
        let residuals = read_table(&out(&format!("diagnose/{s}/residuals.parquet"))).unwrap();
        assert_eq!(residuals.num_rows(), 12 * tested * 200, "{s}");
        // Its candidates fitted and judged; nothing is accepted where nothing was located.
        assert!(diagnosis["candidates"].as_array().unwrap().iter().any(|c| c["name"] == "wobbling_masses" && c["testable"] == true), "{s}");
        // Five trials: the smallest attainable P is 1/2^4, above alpha.
        assert_eq!((diagnosis["test"]["p_min"].as_f64(), diagnosis["located"].as_array().map(Vec::len)), (Some(0.0625), Some(0)), "{s}");
        assert_eq!(diagnosis["left_out"], serde_json::json!([]), "{s}");
        let model = std::fs::read_to_string(out(&format!("diagnose/{s}/model.toml"))).unwrap();
        stance_sim::scenario::Params::parse(&model, "model.toml").unwrap_or_else(|e| panic!("{s}: {e}"));
    }
    assert!(out("export/calibration_fit.sav").exists());
    // The cohort's diagnoses per channel.
    let summary = read_table(&out("stats/diagnosis_summary.parquet")).unwrap();
    assert_eq!((summary.table_name.as_deref(), summary.num_rows()), (Some("diagnosis_summary"), 12));
    assert_eq!(summary.i64("subjects").unwrap().value(0), 2);
    // The Monte Carlo: 7 series × 20 samples per model, and the series compared.
    for s in ["S01", "S02"] {
        let sims = read_table(&out(&format!("mc/{s}_simulations.parquet"))).unwrap();
        assert_eq!((sims.table_name.as_deref(), sims.num_rows()), (Some("mc_simulations"), 7 * 20), "{s}");
    }
    let friedman = read_table(&out("stats/mc_friedman_valgus.parquet")).unwrap();
    assert_eq!((friedman.table_name.as_deref(), friedman.num_rows()), (Some("friedman"), 7));
    // Table 2's test: 7 measures × 2 sexes.
    let by_sex = read_table(&out("stats/knee_loads_by_sex.parquet")).unwrap();
    assert_eq!((by_sex.table_name.as_deref(), by_sex.num_rows()), (Some("group_comparison"), 14));
    // The report: Tables 1 and 2, each subject's acceptance, Fig. 2 and an
    // overlay per subject.
    let html = std::fs::read_to_string(out("reports/index.html")).unwrap();
    for heading in [
        "Calibration: Table 1",
        "Calibration per subject",
        "Calibration: Table 2",
        "Monte Carlo: baseline injuries beside McLean et al. 2008",
        "Diagnosis: where the model and the recordings differ",
        "Monte Carlo: the series compared",
    ] {
        assert!(html.contains(heading), "the report has no `{heading}` section");
    }
    assert!(html.contains("Medio-lateral force (Fx)") && html.contains("M_Val"), "the study's columns are missing");
    assert!(html.contains("Valgus injuries (%)") && html.contains("27.1 (19.7)"), "the study's Monte Carlo percentages are missing");
    // One model per sex (S01 a man, S02 a woman): the row's cells are the
    // models' baseline percentages, men first, then the study's.
    let cells: Vec<String> = ["S01", "S02"]
        .iter()
        .map(|s| {
            let summary = read_table(&out(&format!("mc/{s}_summary.parquet"))).unwrap();
            let (series, percent) = (summary.str("series").unwrap(), summary.f64("injury_valgus_percent").unwrap());
            let r = (0..summary.num_rows()).find(|&r| series.value(r) == "baseline").unwrap();
            format!("<td>{:.3}</td>", percent.value(r))
        })
        .collect();
    let row = format!("<tr><td>Valgus injuries (%)</td>{}{}<td>27.1 (19.7)</td><td>34.5 (27.5)</td></tr>", cells[0], cells[1]);
    assert!(html.contains(&row), "the baseline injury row is not {row}");
    for figure in
        ["calibration_fig2_activations", "calibration_overlay_S01", "calibration_overlay_S02", "mc_fig3_peak_loads", "mc_fig4_mean_ranks"]
    {
        let svg = std::fs::read_to_string(out(&format!("reports/figures/{figure}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && html.contains(&format!("id=\"{figure}\"")), "{figure}");
    }
    let again = p.stance(&args);
    assert_eq!(again.counts().0, 0, "a rerun ran tasks: {again:?}");
}

/// The study cohort's committed calibrated models (data/calibrated/sidestep):
/// each is a muscle-driven sidestep model with its trials' variability, and
/// one runs its 200 ms.
#[test]
fn the_committed_calibrated_models_are_muscle_driven_and_run() {
    let dir = repo_root().join("data/calibrated/sidestep");
    let mut n = 0;
    for s in (1..=20).map(|k| format!("S{k:02}")) {
        let path = dir.join(format!("{s}_calibrated.toml"));
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(text.starts_with(&format!("# Calibrated by stance-calibrate run (McLean et al. 2008 eq. 1): subject {s},")), "{s}");
        let params = stance_sim::scenario::Params::parse(&text, &path.display().to_string()).unwrap();
        assert_eq!(params.scenario, stance_sim::scenario::Kind::Sidestep);
        assert!(params.control.is_none() && params.joint_limits == Some(true), "{s}: not muscle-driven");
        assert!(params.variability.is_some(), "{s}: no between-trial variability for perturbations");
        assert_eq!(params.stimulation.len(), 12, "{s}: 12 muscle groups");
        n += 1;
        if s == "S01" {
            let outcome = stance_sim::scenario::run(&params).unwrap();
            let peaks = stance_sim::peaks::knee_peaks(&outcome.samples, stance_sim::peaks::STANCE_WINDOW_S).unwrap();
            assert!((peaks.window_s - 0.199).abs() < 1e-9 && peaks.flexion_nm.is_finite(), "{peaks:?}");
        }
    }
    assert_eq!(n, 20);
}
