//! `stance-diagnose` on synthetic sidesteps drawn from a committed
//! calibrated model (data/calibrated/sidestep/S01), through the measured
//! chain of the study pipeline:
//!
//! * **an effect**: the recordings simulated without wobbling masses (a
//!   rigid body), diagnosed with the study's base, which has them. Rigid
//!   segments take the impact at once, soft tissue spreads it: the base's
//!   vertical force must be located below the recordings at the impact
//!   peak (5–25 ms) and above them just after (25–60 ms), by more than
//!   300 N each;
//! * **a control**: the same draws with wobbling masses, the same base:
//!   no vertical-force window of that size (what remains is the heel
//!   strike's sampling, ~130 N in the first milliseconds);
//! * the tables against the JSON and each other, the exact test's flips,
//!   and bit-identical outputs on one thread and on every core.

use std::process::Command;

use stance_e2e::{Project, bin_dir, repo_root};
use stance_table::io::read_table;

const TRIALS: usize = 8;

/// Draw the trials, run the study pipeline's chain to the model's
/// coordinates and return the arguments naming each trial's tables.
fn recordings(p: &Project, wobbling_masses: bool) -> Vec<String> {
    let root = repo_root();
    let generator = root.join("data/calibrated/sidestep/S01_calibrated.toml");
    let text = std::fs::read_to_string(&generator).unwrap();
    let params = stance_sim::scenario::Params::parse(&text, "S01_calibrated.toml").unwrap();
    let mut opts = stance_synth::SynthOptions::new(stance_sim::scenario::Kind::Sidestep, 1, TRIALS, 3);
    opts.truth = false;
    opts.wobbling_masses = wobbling_masses;
    opts.generators = vec![(generator.display().to_string(), params)];
    stance_synth::write_cohort(&p.path("studies/sidestep"), &opts).unwrap();
    std::fs::create_dir_all(p.path("data/markersets")).unwrap();
    std::fs::copy(root.join("data/markersets/lasem.toml"), p.path("data/markersets/lasem.toml")).unwrap();
    let pipeline = std::fs::read_to_string(root.join("pipelines/sidestep-study.toml")).unwrap();
    p.write("pipelines/sidestep-study.toml", &pipeline);
    let run = p.stance(&["--pipeline", "pipelines/sidestep-study.toml", "run", "model_coordinates", "import"]);
    assert_eq!(run.counts().2, 0, "{run:?}");
    let out = "studies/sidestep/out";
    let each =
        |pattern: &str| -> Vec<String> { (1..=TRIALS).map(|t| format!("{out}/{}", pattern.replace("{t}", &format!("T{t:02}")))).collect() };
    let mut args = vec!["--coordinates".to_string()];
    args.extend(each("kinematics/S01_{t}_coordinates.parquet"));
    args.push("--forces".into());
    args.extend(each("import/S01_{t}/forces.parquet"));
    args.push("--events".into());
    args.extend(each("import/S01_{t}/events.parquet"));
    args.extend(["--base".into(), generator.display().to_string(), "--scenario".into(), "sidestep".into()]);
    args.extend(["--folds", "4", "--evaluations", "300"].map(String::from));
    args
}

fn diagnose(p: &Project, args: &[String], out: &str, threads: &str) -> serde_json::Value {
    let o = Command::new(bin_dir().join("stance-diagnose"))
        .args(args)
        .args(["--out", out])
        .env("RAYON_NUM_THREADS", threads)
        .current_dir(&p.dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    serde_json::from_str(&p.read(&format!("{out}/diagnosis.json"))).unwrap()
}

/// The vertical force's located windows: (direction, peak time s, peak N).
fn vertical_windows(d: &serde_json::Value) -> Vec<(String, f64, f64)> {
    d["located"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|w| w["channel"] == "grf_z_n")
        .map(|w| {
            (
                w["signature"]["direction"].as_str().unwrap().to_string(),
                w["peak_time_s"].as_f64().unwrap(),
                w["peak_physical"].as_f64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn a_rigid_body_under_a_wobbling_mass_base_is_located_at_the_impact() {
    let p = Project::new("diagnose-rigid");
    let args = recordings(&p, false);
    let d = diagnose(&p, &args, "diagnosis", "2");
    let z = vertical_windows(&d);
    assert!(
        z.iter().any(|(dir, t, f)| dir == "below" && (0.005..=0.025).contains(t) && *f < -300.0),
        "the impact peak under the rigid recordings: {z:?}"
    );
    assert!(z.iter().any(|(dir, t, f)| dir == "above" && (0.025..=0.06).contains(t) && *f > 300.0), "the base's later peak: {z:?}");
    // The JSON's keys and the test's exactness: 8 trials, 2^7 flips.
    assert_eq!(d["subject"], "S01");
    assert_eq!(d["test"]["permutations"], 128);
    assert_eq!(d["test"]["exact"], true);
    let p_min = d["test"]["p_min"].as_f64().unwrap();
    assert_eq!(p_min, 1.0 / 128.0);
    assert_eq!(d["left_out"], serde_json::json!([]));
    assert_eq!(d["unexplained"], true, "no candidate library yet: a located window is unexplained");
    assert_eq!(d["folds"].as_array().unwrap().len(), 4);
    for f in d["folds"].as_array().unwrap() {
        assert!(f["objective"].as_f64().unwrap() <= f["start_objective"].as_f64().unwrap(), "{f}");
        assert_eq!(f["training"].as_array().unwrap().len() + f["heldout"].as_array().unwrap().len(), TRIALS);
    }
    // The windows table is the JSON's list, in its order.
    let w = read_table(&p.path("diagnosis/windows.parquet")).unwrap();
    let located = d["located"].as_array().unwrap();
    assert_eq!((w.table_name.as_deref(), w.num_rows()), (Some("diagnosis_windows"), located.len()));
    let (channel, pv, peak) = (w.str("channel").unwrap(), w.f64("p").unwrap(), w.f64("peak_physical").unwrap());
    for (r, j) in located.iter().enumerate() {
        assert_eq!(channel.value(r), j["channel"].as_str().unwrap());
        assert_eq!(pv.value(r), j["p"].as_f64().unwrap());
        assert_eq!(peak.value(r), j["peak_physical"].as_f64().unwrap());
        assert!(pv.value(r) >= p_min && pv.value(r) <= 0.05);
        assert!(r == 0 || pv.value(r) >= pv.value(r - 1), "strongest first");
    }
    // Residuals: 12 channels × 8 trials × 200 samples, simulated − recorded.
    let res = read_table(&p.path("diagnosis/residuals.parquet")).unwrap();
    assert_eq!((res.table_name.as_deref(), res.num_rows()), (Some("diagnosis_residuals"), 12 * TRIALS * 200));
    let (rec, sim, r) = (res.f64("recorded").unwrap(), res.f64("simulated").unwrap(), res.f64("residual").unwrap());
    for row in (0..res.num_rows()).step_by(97) {
        assert!(((sim.value(row) - rec.value(row)) - r.value(row)).abs() <= 1e-9 * rec.value(row).abs().max(1.0), "row {row}");
    }
    // The curves' mean residual at each window's peak is the window's.
    let curves = read_table(&p.path("diagnosis/curves.parquet")).unwrap();
    assert_eq!((curves.table_name.as_deref(), curves.num_rows()), (Some("diagnosis_curves"), 12 * 200));
    let (cc, cs, cm) = (curves.str("channel").unwrap(), curves.i64("sample").unwrap(), curves.f64("residual_mean").unwrap());
    for j in located {
        let sample = (j["peak_time_s"].as_f64().unwrap() * 1e3).round() as i64;
        let row = (0..curves.num_rows()).find(|&r| cc.value(r) == j["channel"].as_str().unwrap() && cs.value(r) == sample).unwrap();
        assert_eq!(cm.value(row), j["peak_physical"].as_f64().unwrap());
    }
    // The report's diagnosis part: the windows listed, the located channels drawn with the windows shaded.
    let report = stance_report::build(&stance_report::Inputs {
        diagnosis_curves: vec![p.path("diagnosis/curves.parquet")],
        diagnosis_windows: vec![p.path("diagnosis/windows.parquet")],
        group: "group".into(),
        ..Default::default()
    })
    .unwrap();
    assert!(report.html.contains("Diagnosis: where the model and the recordings differ"));
    assert_eq!(report.html.matches("simulation below").count() + report.html.matches("simulation above").count(), located.len());
    let (_, svg) = report.figures.iter().find(|(id, _)| id == "diagnosis_S01").expect("the subject's figure");
    assert!(svg.contains("grf_z_n (N)"), "the vertical force's panel");
    // The cohort summary of this one subject: the vertical force's windows counted.
    let o = Command::new(bin_dir().join("stance-diagnose"))
        .args(["summary", "--curves", "diagnosis/curves.parquet", "--windows", "diagnosis/windows.parquet", "--out", "summary.parquet"])
        .current_dir(&p.dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read_table(&p.path("summary.parquet")).unwrap();
    assert_eq!((s.table_name.as_deref(), s.num_rows()), (Some("diagnosis_summary"), 12));
    let (ch, n, located_subjects) = (s.str("channel").unwrap(), s.i64("windows").unwrap(), s.i64("located_subjects").unwrap());
    let r = (0..12).find(|&r| ch.value(r) == "grf_z_n").unwrap();
    assert_eq!((n.value(r), located_subjects.value(r)), (z.len() as i64, 1));
    // One thread gives the same bytes.
    let one = diagnose(&p, &args, "diagnosis-1", "1");
    assert_eq!(one, d);
    for table in ["residuals", "curves", "windows"] {
        let a = std::fs::read(p.path(&format!("diagnosis/{table}.parquet"))).unwrap();
        let b = std::fs::read(p.path(&format!("diagnosis-1/{table}.parquet"))).unwrap();
        assert!(a == b, "{table}.parquet differs between 1 and 2 threads");
    }
}

#[test]
fn the_same_draws_with_the_bases_own_physics_show_no_impact_mismatch_of_that_size() {
    let p = Project::new("diagnose-control");
    let args = recordings(&p, true);
    let d = diagnose(&p, &args, "diagnosis", "2");
    let z = vertical_windows(&d);
    assert!(z.iter().all(|(_, _, f)| f.abs() < 300.0), "the control's vertical force: {z:?}");
}

#[test]
fn bad_input_is_one_clear_line() {
    let p = Project::new("diagnose-errors");
    let run = |args: &[&str]| {
        let o = Command::new(bin_dir().join("stance-diagnose")).args(args).current_dir(&p.dir).output().unwrap();
        assert_eq!(o.status.code(), Some(1));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let tables = ["--coordinates", "c.parquet", "--forces", "f.parquet", "--events", "e.parquet", "--out", "d"];
    let e = run(&tables);
    assert!(e.contains("--base default needs --initial"), "{e}");
    let base = repo_root().join("data/calibrated/sidestep/S01_calibrated.toml");
    let base = base.display().to_string();
    let e = run(&[&tables[..], &["--base", &base, "--scenario", "drop-landing"]].concat());
    assert!(e.contains("--scenario drop-landing: the base parameters are of the other scenario"), "{e}");
    let e = run(&[&tables[..], &["--base", &base, "--inference", "peaks"]].concat());
    assert!(e.contains("--inference `peaks`: expected height or mass"), "{e}");
    let e = run(&[&tables[..], &["--base", &base]].concat());
    assert!(e.contains("c.parquet") && e.lines().count() == 1, "{e}");
}
