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
//! * **a control**: the same draws with wobbling masses, the same base,
//!   through the front door (the C3D files, their manifest and the marker
//!   set): no vertical-force window of that size, and what 8 trials can
//!   find (the power statement);
//! * the candidates (small budgets here: the verdicts at full budgets are
//!   the proofs' and docs/measured.md's): every candidate at its null
//!   starts from the base's objective exactly, the missing wobbling masses
//!   improve the held-out error on the windows significantly, the verdict
//!   is consistent with the scores, `model.toml` is a model `stance-sim`
//!   runs; in the control, wobbling masses are not what is missing;
//! * the tables against the JSON and each other, the exact test's flips,
//!   and bit-identical outputs on one thread and on every core.

use std::process::Command;

use stance_e2e::{Project, bin_dir, repo_root};
use stance_table::io::read_table;

const TRIALS: usize = 8;

/// Draw the subject's trials (a C3D cohort with its manifest in
/// studies/sidestep) and the lab's marker set.
fn draw(p: &Project, wobbling_masses: bool) -> std::path::PathBuf {
    draw_into(p, wobbling_masses, "studies/sidestep")
}

fn draw_into(p: &Project, wobbling_masses: bool, folder: &str) -> std::path::PathBuf {
    let root = repo_root();
    let generator = root.join("data/calibrated/sidestep/S01_calibrated.toml");
    let text = std::fs::read_to_string(&generator).unwrap();
    let params = stance_sim::scenario::Params::parse(&text, "S01_calibrated.toml").unwrap();
    let mut opts = stance_synth::SynthOptions::new(stance_sim::scenario::Kind::Sidestep, 1, TRIALS, 3);
    opts.truth = false;
    opts.wobbling_masses = wobbling_masses;
    opts.generators = vec![(generator.display().to_string(), params)];
    stance_synth::write_cohort(&p.path(folder), &opts).unwrap();
    std::fs::create_dir_all(p.path("data/markersets")).unwrap();
    std::fs::copy(root.join("data/markersets/lasem.toml"), p.path("data/markersets/lasem.toml")).unwrap();
    generator
}

/// The budgets of these tests (small: the verdicts at full budgets are the
/// proofs' and docs/measured.md's).
const BUDGETS: [&str; 8] = ["--folds", "4", "--evaluations", "300", "--candidate-evaluations", "24", "--refit-evaluations", "100"];

/// Draw the trials, run the study pipeline's chain to the model's
/// coordinates and return the arguments naming each trial's tables.
fn recordings(p: &Project, wobbling_masses: bool) -> Vec<String> {
    let root = repo_root();
    let generator = draw(p, wobbling_masses);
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
    args.extend(BUDGETS.map(String::from));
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
    check_candidates(&p, &d);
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
        diagnosis_candidates: vec![p.path("diagnosis/candidates.parquet")],
        group: "group".into(),
        ..Default::default()
    })
    .unwrap();
    assert!(report.html.contains("Diagnosis: where the model and the recordings differ"));
    assert_eq!(report.html.matches("simulation below").count() + report.html.matches("simulation above").count(), located.len());
    let (_, svg) = report.figures.iter().find(|(id, _)| id == "diagnosis_S01").expect("the subject's figure");
    assert!(svg.contains("grf_z_n (N)"), "the vertical force's panel");
    assert!(report.html.contains("Diagnosis: candidate physics") && report.html.contains("wobble_share = "), "the candidates table");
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
    assert_eq!(p.read("diagnosis/model.toml"), p.read("diagnosis-1/model.toml"));
    for table in ["residuals", "curves", "windows", "candidates"] {
        let a = std::fs::read(p.path(&format!("diagnosis/{table}.parquet"))).unwrap();
        let b = std::fs::read(p.path(&format!("diagnosis-1/{table}.parquet"))).unwrap();
        assert!(a == b, "{table}.parquet differs between 1 and 2 threads");
    }
}

/// The control, through the front door: the C3D files, their manifest and
/// the marker set are all it is given.
#[test]
fn the_same_draws_with_the_bases_own_physics_show_no_impact_mismatch_of_that_size() {
    let p = Project::new("diagnose-control");
    let generator = draw(&p, true);
    let mut args: Vec<String> =
        ["--manifest", "studies/sidestep/cohort.csv", "--subject", "S01", "--marker-set", "data/markersets/lasem.toml"]
            .map(String::from)
            .to_vec();
    args.extend(["--scenario".into(), "sidestep".into(), "--base".into(), generator.display().to_string()]);
    args.extend(BUDGETS.map(String::from));
    let d = diagnose(&p, &args, "diagnosis", "2");
    let z = vertical_windows(&d);
    assert!(z.iter().all(|(_, _, f)| f.abs() < 300.0), "the control's vertical force: {z:?}");
    let left_out: Vec<&str> = d["left_out"].as_array().unwrap().iter().map(|x| x.as_str().unwrap()).collect();
    assert!(!left_out.contains(&"wobbling_masses"), "the base has the recordings' wobbling masses: {left_out:?}");
    // The chain ran from the C3D files into diagnosis/chain, every trial's.
    assert_eq!(d["trials"].as_array().unwrap().len(), TRIALS);
    assert!(d["chain"].as_str().unwrap().ends_with("diagnosis/chain/pipeline.toml"), "{}", d["chain"]);
    assert!(p.path("diagnosis/chain/out/kinematics/S01_T08_coordinates.parquet").exists());
    // What 8 trials can find: 2^7 flips locate at P = 1/128, and a finite
    // minimum detectable effect.
    let power = &d["power"];
    assert_eq!(
        (power["trials"].as_u64(), power["locate_p_min"].as_f64(), power["locatable"].as_bool()),
        (Some(8), Some(1.0 / 128.0), Some(true))
    );
    assert!(power["detectable_sd"].as_f64().is_some_and(|x| x > 0.5 && x < 10.0), "{power}");
    // The benchmark's scorer on this one control case: nothing accepted is correct.
    std::fs::create_dir_all(p.path("work/ctl/diagnosis")).unwrap();
    std::fs::copy(p.path("diagnosis/diagnosis.json"), p.path("work/ctl/diagnosis/diagnosis.json")).unwrap();
    p.write("cases.csv", "# one control\ncase,set,kind,expected,law,physics\nctl,dev,control,none,,\nlater,dev,control,none,,\n");
    let o = Command::new(bin_dir().join("stance-diagnose"))
        .args(["score", "--cases", "cases.csv", "--work", "work", "--out", "score.json"])
        .current_dir(&p.dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let score: serde_json::Value = serde_json::from_str(&p.read("score.json")).unwrap();
    let correct = if left_out.is_empty() { 1 } else { 0 };
    assert_eq!((score["cases"].as_u64(), score["rates"][0]["correct"].as_u64()), (Some(1), Some(correct)), "{score}");
    assert_eq!(score["not_run"], serde_json::json!(["later"]));
}

/// A hidden effect's size: the same draws with and without wobbling masses
/// (`stance-diagnose size`, both through the front door's chain).
#[test]
fn the_missing_wobbling_masses_have_a_paired_size() {
    let p = Project::new("diagnose-size");
    draw_into(&p, false, "rigid");
    draw_into(&p, true, "wobbling");
    let o = Command::new(bin_dir().join("stance-diagnose"))
        .args(["size", "--manifest", "rigid/cohort.csv", "--versus", "wobbling/cohort.csv", "--subject", "S01"])
        .args(["--marker-set", "data/markersets/lasem.toml", "--scenario", "sidestep", "--out", "size"])
        .current_dir(&p.dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let s: serde_json::Value = serde_json::from_str(&p.read("size/size.json")).unwrap();
    // The impact's vertical force: hundreds of newtons against a between-trial SD of tens.
    assert_eq!(s["trials"], TRIALS);
    assert!(s["s"].as_f64().unwrap() > 2.0 && s["channel"].as_str().unwrap().starts_with("grf_"), "{s}");
    let metrics: Vec<&str> = s["metrics"].as_array().unwrap().iter().map(|m| m["metric"].as_str().unwrap()).collect();
    assert_eq!(metrics, ["peak_vertical_force", "peak_knee_flexion", "average_loading_rate"]);
    let concealed = s["metrics"].as_array().unwrap().iter().all(|m| m["difference_sd"].as_f64().unwrap().abs() < 1.0);
    assert_eq!(s["concealed"], concealed);
    assert!(stderr.contains("stance-diagnose size: S01: S = "), "{stderr}");
}

/// The candidates of the rigid case: nesting, the hidden effect's
/// improvement, the verdict's consistency, the table and `model.toml`.
fn check_candidates(p: &Project, d: &serde_json::Value) {
    let candidates = d["candidates"].as_array().unwrap();
    let fitted: Vec<&serde_json::Value> = candidates.iter().filter(|c| c["testable"] == true).collect();
    let names: Vec<&str> = fitted.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "wobbling_masses",
            "foot_friction",
            "sole_compliance",
            "heel_pad",
            "joint_damping",
            "segment_inertia",
            "end_range_stiffness",
            "sync_offset"
        ]
    );
    assert!(
        candidates.iter().any(|c| c["name"] == "mtp_joint" && c["testable"] == false && c["why"].as_str().unwrap().contains("not built"))
    );
    // At its null every candidate is the base: the same objective, bit for bit, in every fit.
    let base = d["base_refit"]["training"].as_array().unwrap();
    assert_eq!(base.len(), 5, "4 folds and every trial");
    for c in &fitted {
        for (f, b) in c["training"].as_array().unwrap().iter().zip(base) {
            assert_eq!(f["base_objective"], b["start_objective"], "{}: fold {}", c["name"], f["fold"]);
            assert!(f["objective"].as_f64().unwrap() <= f["base_objective"].as_f64().unwrap(), "{}: {f}", c["name"]);
            // Never worse than the refitted base, which it contains at its null.
            assert!(f["objective"].as_f64().unwrap() <= b["objective"].as_f64().unwrap(), "{}: {f} vs the refitted base {b}", c["name"]);
        }
    }
    // The missing physics: the wobbling masses' share fitted below the base's 0.9, the windows' held-out error down.
    let wob = fitted[0];
    assert!(wob["improvement"].as_f64().unwrap() > 0.1 && wob["p"].as_f64().unwrap() <= 0.05, "{wob}");
    assert!(wob["parameters"]["wobble_share"]["value"].as_f64().unwrap() < 0.9, "{wob}");
    // The verdict agrees with the scores.
    let left_out: Vec<&str> = d["left_out"].as_array().unwrap().iter().map(|x| x.as_str().unwrap()).collect();
    let accepted: Vec<&str> = fitted.iter().filter(|c| c["accepted"] == true).map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(left_out, accepted);
    for c in fitted.iter().filter(|c| c["accepted"] == true) {
        assert!(c["p_holm"].as_f64().unwrap() <= 0.05 && c["improvement"].as_f64().unwrap() >= 0.1, "{c}");
        // No channel more than 5 % worse, or not significantly so (the paired rule).
        for ch in c["channels"].as_array().unwrap() {
            assert!(ch["change"].as_f64().unwrap() <= 0.05 || ch["worse_p_holm"].as_f64().unwrap() > 0.05, "{c}");
        }
    }
    let located = d["located"].as_array().unwrap();
    assert!(located.iter().all(|w| w["explained_by"].is_null() || left_out.contains(&w["explained_by"].as_str().unwrap())));
    assert_eq!(d["unexplained"], located.iter().any(|w| w["explained_by"].is_null()));
    // The candidates table is the JSON's, one row per parameter.
    let t = read_table(&p.path("diagnosis/candidates.parquet")).unwrap();
    let rows: usize = fitted.iter().map(|c| c["parameters"].as_object().unwrap().len()).sum();
    assert_eq!((t.table_name.as_deref(), t.num_rows()), (Some("diagnosis_candidates"), rows));
    let (cand, param, value, improvement) =
        (t.str("candidate").unwrap(), t.str("parameter").unwrap(), t.f64("value").unwrap(), t.f64("improvement").unwrap());
    for r in 0..t.num_rows() {
        let c = fitted.iter().find(|c| c["name"] == cand.value(r)).unwrap();
        // (serde_json reads decimals back within an ulp, not always to the bit.)
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b.abs().max(1e-300);
        assert!(near(value.value(r), c["parameters"][param.value(r)]["value"].as_f64().unwrap()), "row {r}");
        assert!(near(improvement.value(r), c["improvement"].as_f64().unwrap()), "row {r}");
    }
    // The held-out before and after: per candidate, tested trial and channel; each channel's change in the JSON is
    // the ratio of its RMS over the trials.
    let h = read_table(&p.path("diagnosis/heldout.parquet")).unwrap();
    let tested = d["trials"].as_array().map_or(0, Vec::len);
    assert_eq!((h.table_name.as_deref(), h.num_rows()), (Some("diagnosis_heldout"), fitted.len() * tested * 12), "{}", d["trials"]);
    let (cand, channel, base, model) =
        (h.str("candidate").unwrap(), h.str("channel").unwrap(), h.f64("rms_base").unwrap(), h.f64("rms_model").unwrap());
    for c in fitted.iter().filter(|c| c["diverged"] == false) {
        for ch in c["channels"].as_array().unwrap() {
            let rows: Vec<usize> = (0..h.num_rows()).filter(|&r| cand.value(r) == c["name"] && channel.value(r) == ch["channel"]).collect();
            assert_eq!(rows.len(), tested);
            let ss = |a: &arrow_array::Float64Array| rows.iter().map(|&r| a.value(r).powi(2)).sum::<f64>();
            let change = (ss(model) / ss(base)).sqrt() - 1.0;
            assert!((change - ch["change"].as_f64().unwrap()).abs() < 1e-9, "{} {}: {change} vs {ch}", c["name"], ch["channel"]);
        }
    }
    // model.toml: the base calibrated to every trial (with the accepted physics), a model stance-sim runs.
    assert_eq!(d["model"], "model.toml");
    let text = p.read("diagnosis/model.toml");
    let model = stance_sim::scenario::Params::parse(&text, "model.toml").unwrap_or_else(|e| panic!("{e}"));
    let run = stance_sim::scenario::run(&model).unwrap_or_else(|e| panic!("{e}\n{text}"));
    // 200 samples from its own Force On, and up to 8 ms before it.
    assert_eq!(run.samples.len(), 208);
    if let Some(a) = left_out.first().filter(|a| **a != "sync_offset") {
        assert!(text.contains(&format!("with {a} added")) && model.physics.is_some(), "{text}");
        assert!(d["effects"]["change"]["peak_valgus_moment_nm"].is_number(), "{}", d["effects"]);
    }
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
    // The front door: a subject the manifest does not have, a file it names that is not there.
    p.write(
        "m.csv",
        "subject,trial,file,sex,mass_kg,height_m,age_y,kind,static\nS01,static,s.c3d,F,60,1.7,,static,\nS01,T01,t.c3d,F,60,1.7,,dynamic,static\n",
    );
    let door = ["--manifest", "m.csv", "--marker-set", "x.toml", "--scenario", "sidestep", "--out", "d"];
    let marker_set = repo_root().join("data/markersets/lasem.toml").display().to_string();
    let e = run(&[&door[..], &["--subject", "S02"]].concat());
    assert!(e.contains("--marker-set x.toml") && e.lines().count() == 1, "{e}");
    let door = ["--manifest", "m.csv", "--marker-set", &marker_set, "--scenario", "sidestep", "--out", "d"];
    let e = run(&[&door[..], &["--subject", "S02"]].concat());
    assert!(e.contains("m.csv: no rows of subject `S02` (its subjects: S01)") && e.lines().count() == 1, "{e}");
    let e = run(&[&door[..], &["--subject", "S01"]].concat());
    assert!(e.contains("trial `static`: column `file`:") && e.contains("s.c3d does not exist") && e.lines().count() == 1, "{e}");
}
