//! `stance-calibrate` on a simulated subject: the default pipeline's
//! measured chain on three synthetic drop landings, then the calibration
//! targets and initial conditions from its tables against the simulation's
//! truth, eq. 1 of a simulation against a sum written here over
//! `stance-sim run`'s own samples, and the bad inputs.

use std::process::Command;

use stance_e2e::{Project, bin_dir, repo_root};
use stance_table::io::read_table;

fn calibrate(p: &Project, args: &[&str]) -> (bool, String, String) {
    let o = Command::new(bin_dir().join("stance-calibrate")).args(args).current_dir(&p.dir).output().unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

fn column(t: &stance_table::Table, name: &str) -> Vec<f64> {
    use arrow_array::Array;
    let c = t.f64(name).unwrap();
    (0..c.len()).map(|r| if c.is_valid(r) { c.value(r) } else { f64::NAN }).collect()
}

#[test]
fn targets_and_objective_from_the_measured_chain() {
    let p = Project::new("calibrate");
    let mut opts = stance_synth::SynthOptions::new(stance_sim::scenario::Kind::DropLanding, 1, 3, 7);
    opts.truth = true;
    stance_synth::write_cohort(&p.path("data"), &opts).unwrap();
    let root = repo_root();
    std::fs::create_dir_all(p.path("data/markersets")).unwrap();
    std::fs::copy(root.join("data/markersets/lasem.toml"), p.path("data/markersets/lasem.toml")).unwrap();
    // The repository's pipeline with the markers low-passed at 20 Hz: Xu et
    // al. 2024's 10 Hz rounds off the ankle's rotation at impact (a
    // forefoot contact, then the heel), 3–4° at heel strike itself.
    let text = std::fs::read_to_string(root.join("pipeline.toml")).unwrap();
    let markers = "params = { cutoff_hz = 10.0, order = 2, fill_gaps = 10 }";
    assert!(text.contains(markers), "pipeline.toml's marker filter changed: update this test");
    p.write("pipeline.toml", &text.replace(markers, "params = { cutoff_hz = 20.0, order = 2, fill_gaps = 10 }"));
    let run = p.stance(&["run", "model_coordinates"]);
    assert_eq!(run.counts().2, 0, "{run:?}");
    let manifest = p.read("data/cohort.csv");
    let row: Vec<&str> = manifest.lines().find(|l| l.starts_with("S01,T01,")).unwrap().split(',').collect();
    let subject = format!("{},{},{}", row[3], row[4], row[5]);
    let trials = ["T01", "T02", "T03"];
    let files = |pattern: &str, n: usize| -> Vec<String> { trials[..n].iter().map(|t| pattern.replace("{t}", t)).collect() };
    let args = |n: usize, out: &str| -> Vec<String> {
        let mut a = vec!["targets".to_string()];
        a.extend(files("out/kinematics/S01_{t}_coordinates.parquet", n));
        a.push("--forces".into());
        a.extend(files("out/import/S01_{t}/forces.parquet", n));
        a.push("--events".into());
        a.extend(files("out/import/S01_{t}/events.parquet", n));
        a.extend(["--scenario", "drop-landing", "--subject", &subject, "--out", out, "--out-initial"].map(String::from));
        a.push(out.replace(".parquet", ".toml"));
        a
    };
    let call = |a: Vec<String>| calibrate(&p, &a.iter().map(String::as_str).collect::<Vec<_>>());
    let (ok, _, err) = call(args(3, "targets.parquet"));
    assert!(ok, "{err}");
    let targets = read_table(&p.path("targets.parquet")).unwrap();
    assert_eq!(targets.table_name.as_deref(), Some("calibration_targets"));
    assert_eq!(targets.num_rows(), 12 * 200);
    let heel_strikes = targets.provenance.as_ref().unwrap().params["heel_strike_s"].clone();
    // The truth's ensemble at the same instants: the simulated state (q_
    // columns) and the simulated ground reaction, 1 kHz on the recording's clock.
    let truth: Vec<stance_table::Table> =
        trials.iter().map(|t| read_table(&p.path(&format!("data/truth/S01_{t}.parquet"))).unwrap()).collect();
    let (variable, mean, sd_mean) = (targets.str("variable").unwrap(), column(&targets, "mean"), column(&targets, "sd_mean"));
    // The model's nine rotations (model_coordinates' columns after the
    // pelvis position) and the GRF.
    let rotations = stance_table::schema::MODEL_COORDINATES.columns[8..17].iter().map(|c| c.name);
    let variables: Vec<&str> = rotations.chain(["grf_x_n", "grf_y_n", "grf_z_n"]).collect();
    assert_eq!((variables[0], variables[8]), ("pelvis_somersault_deg", "subtalar_inversion_deg"));
    let mut line = String::new();
    let mut checks = Vec::new();
    for (j, name) in variables.iter().enumerate() {
        let truth_column = if j < 9 { format!("q_{name}") } else { name.to_string() };
        let per_trial: Vec<Vec<f64>> = trials
            .iter()
            .zip(&truth)
            .map(|(trial, t)| {
                let hs = heel_strikes[*trial].as_f64().unwrap();
                let time = column(t, "time_s");
                let v = column(t, &truth_column);
                let k0 = time.iter().position(|x| (x - hs).abs() < 1e-6).expect("heel strike on a truth sample");
                v[k0..k0 + 200].to_vec()
            })
            .collect();
        let want: Vec<f64> = (0..200).map(|i| per_trial.iter().map(|v| v[i]).sum::<f64>() / 3.0).collect();
        let want_sd: f64 = (0..200)
            .map(|i| {
                let m = want[i];
                (per_trial.iter().map(|v| (v[i] - m).powi(2)).sum::<f64>() / 2.0).sqrt()
            })
            .sum::<f64>()
            / 200.0;
        let rows: Vec<usize> = (0..targets.num_rows()).filter(|&r| variable.value(r) == *name).collect();
        assert_eq!(rows.len(), 200, "{name}");
        let rms = (rows.iter().enumerate().map(|(i, &r)| (mean[r] - want[i]).powi(2)).sum::<f64>() / 200.0).sqrt();
        let sd = sd_mean[rows[0]];
        let peak = want.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        line += &format!(" {name}: RMS {rms:.2} (SD_j {sd:.2}, truth's {want_sd:.2}, peak {peak:.1});");
        checks.push((name, j, rms, peak));
    }
    eprintln!("targets against the truth:{line}");
    for (name, j, rms, peak) in checks {
        if j < 9 {
            assert!(rms <= 0.5, "{name}: the targets' mean is {rms:.2}° RMS from the simulated coordinates'");
        } else {
            assert!(rms <= 5.0, "{name}: {rms:.1} N RMS from the simulated GRF (peak {peak:.0} N)");
        }
    }
    // The initial conditions: the mean of the trials' coordinates at heel strike.
    let text = p.read("targets.toml");
    let params = stance_sim::scenario::Params::parse(&text, "targets.toml").unwrap();
    assert!(params.control.is_none());
    // Each trial's simulated value at its heel strike.
    let values_at_hs = |column_name: &str| -> Vec<f64> {
        trials
            .iter()
            .zip(&truth)
            .map(|(trial, t)| {
                let hs = heel_strikes[*trial].as_f64().unwrap();
                let time = column(t, "time_s");
                column(t, column_name)[time.iter().position(|x| (x - hs).abs() < 1e-6).unwrap()]
            })
            .collect()
    };
    let at_hs = |column_name: &str| -> f64 { values_at_hs(column_name).iter().sum::<f64>() / 3.0 };
    for (name, got) in [
        ("q_hip_flexion_deg", params.posture.hip_flexion_deg),
        ("q_knee_flexion_deg", params.posture.knee_flexion_deg),
        ("q_ankle_dorsiflexion_deg", params.posture.ankle_dorsiflexion_deg),
        ("q_pelvis_somersault_deg", params.pelvis.somersault_deg),
    ] {
        let want = at_hs(name);
        eprintln!("initial {name}: {:.2}° (simulated {want:.2}°)", got.unwrap());
        // The ankle turns fastest at heel strike (≈ 1° off with 20 Hz markers).
        assert!((got.unwrap() - want).abs() < 1.5, "{name}: {:.2}° in the initial conditions, {want:.2}° simulated", got.unwrap());
    }
    // The between-trial SD at heel strike, for Monte Carlo and the
    // muscle-driven synthetic trials: the trials' sample SD.
    let v = params.variability.clone().expect("the initial conditions carry their between-trial SDs");
    assert_eq!(v.trials, Some(3));
    let sd_at_hs = |column_name: &str| -> f64 {
        let m = at_hs(column_name);
        (values_at_hs(column_name).iter().map(|x| (x - m).powi(2)).sum::<f64>() / 2.0).sqrt()
    };
    for (name, got) in [("q_hip_flexion_deg", v.posture_sd.hip_flexion_deg), ("q_knee_flexion_deg", v.posture_sd.knee_flexion_deg)] {
        let want = sd_at_hs(name);
        eprintln!("between-trial SD of {name} at heel strike: {:.2}° (simulated {want:.2}°)", got.unwrap());
        assert!((got.unwrap() - want).abs() < 1.0, "{name}: SD {:.2}° in the initial conditions, {want:.2}° simulated", got.unwrap());
    }
    // `--initial-at onset`: each trial's initial conditions at the contact's
    // onset, before Force On, against the simulation's own first contact.
    let mut a = args(3, "onset.parquet");
    a.extend(["--initial-at", "onset"].map(String::from));
    let (ok, _, err) = call(a);
    assert!(ok, "{err}");
    let onset = read_table(&p.path("onset.parquet")).unwrap();
    let prov = &onset.provenance.as_ref().unwrap().params;
    assert_eq!(prov["initial_at"], "onset");
    for (trial, t) in trials.iter().zip(&truth) {
        let (hs, at) = (heel_strikes[*trial].as_f64().unwrap(), prov["initial_s"][*trial].as_f64().unwrap());
        let (time, contact) = (column(t, "time_s"), t.bool("contact").unwrap());
        let first = (0..contact.len()).find(|&k| contact.value(k)).map(|k| time[k]).unwrap();
        eprintln!("{trial}: contact {first:.4} s, onset estimate {at:.4} s, Force On {hs:.4} s");
        assert!(at <= hs && at >= first - 1.5e-3 && at <= first + 0.5e-3, "{trial}: onset {at} for contact {first} (Force On {hs})");
    }
    assert!(read_table(&p.path("targets.parquet")).unwrap().provenance.unwrap().params.get("initial_at").is_none());
    // eq. 1 of the initial conditions' simulation, against the sum over
    // `stance-sim run`'s samples of the same parameters.
    let (ok, out, err) = calibrate(&p, &["objective", "--targets", "targets.parquet", "--params", "targets.toml"]);
    assert!(ok, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    // Sample 0 of the curves is the simulation's own Force On: its first
    // sample (within 8 ms) whose vertical force passes 10 N, the rule
    // `stance-import` applies to a plate (the calibration's documented
    // alignment).
    let force_on = |o: &stance_sim::scenario::Outcome| o.samples.iter().take(9).position(|s| s.grf[2] > 10.0).unwrap_or(0);
    let outcome = stance_sim::scenario::run(&params).unwrap();
    let on = force_on(&outcome);
    eprintln!("the initial conditions' simulation passes 10 N at {on} ms");
    assert!(outcome.samples.len() >= 200 + on, "{} samples", outcome.samples.len());
    let mut want = 0.0;
    for (k, name) in variables.iter().enumerate() {
        let rows: Vec<usize> = (0..targets.num_rows()).filter(|&r| variable.value(r) == *name).collect();
        let mut part = 0.0;
        for (i, &r) in rows.iter().enumerate() {
            let s = &outcome.samples[i + on];
            let sim = if k < 9 { s.angles_deg[k] } else { s.grf[k - 9] };
            part += ((mean[r] - sim) / sd_mean[r]).powi(2);
        }
        let got = j["per_variable"][name].as_f64().unwrap();
        assert!((got - part).abs() <= 1e-9 * part.max(1.0), "{name}: {got} vs {part}");
        want += part;
    }
    let total = j["objective"].as_f64().unwrap();
    assert!((total - want).abs() <= 1e-9 * want, "J = {total} vs {want}");
    eprintln!("J of the mean initial conditions with the default stimulation: {total:.4e}");
    // The calibration: a short anneal (two chains), bit-identical on one
    // and on two threads; its file runs as it is and reproduces its J,
    // below the start's.
    let mut trial_tables = vec!["--coordinates".to_string()];
    trial_tables.extend(files("out/kinematics/S01_{t}_coordinates.parquet", 3));
    trial_tables.push("--forces".into());
    trial_tables.extend(files("out/import/S01_{t}/forces.parquet", 3));
    trial_tables.push("--events".into());
    trial_tables.extend(files("out/import/S01_{t}/events.parquet", 3));
    let anneal = |threads: &str, out: &str| {
        let o = Command::new(bin_dir().join("stance-calibrate"))
            .args(["run", "--targets", "targets.parquet", "--initial", "targets.toml", "--evaluations", "600", "--chains", "2"])
            .args(["--seed", "3", "--out", out, "--out-fit", &out.replace(".toml", "_fit.parquet")])
            .args(["--out-curves", &out.replace(".toml", "_curves.parquet")])
            .args(["--out-moments", &out.replace(".toml", "_moments.parquet")])
            .args(&trial_tables)
            .env("RAYON_NUM_THREADS", threads)
            .current_dir(&p.dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        eprintln!("{}", String::from_utf8_lossy(&o.stderr).trim());
        p.read(out)
    };
    let (one, two) = (anneal("1", "calibrated_1.toml"), anneal("2", "calibrated_2.toml"));
    assert_eq!(one, two, "the calibrated file depends on the number of threads");
    let calibrated = stance_sim::scenario::Params::parse(&one, "calibrated_1.toml").unwrap();
    assert_eq!(calibrated.joint_limits, Some(true));
    assert_eq!(calibrated.variability, params.variability, "the calibrated file keeps the between-trial SDs");
    assert_eq!(calibrated.stimulation.len(), 12);
    let j_of = |params: &str| -> f64 {
        let (ok, out, err) = calibrate(&p, &["objective", "--targets", "targets.parquet", "--params", params]);
        assert!(ok, "{err}");
        serde_json::from_str::<serde_json::Value>(&out).unwrap()["objective"].as_f64().unwrap()
    };
    let (j_start, j_cal) = (j_of("targets.toml"), j_of("calibrated_1.toml"));
    let fit = read_table(&p.path("calibrated_1_fit.parquet")).unwrap();
    assert_eq!(fit.table_name.as_deref(), Some("calibration_fit"));
    // The fit (12 variables against the mean) and each trial's prediction.
    assert_eq!(fit.num_rows(), 12 * 4);
    let (trial_col, kind) = (fit.str("trial").unwrap(), fit.str("kind").unwrap());
    assert!((0..12).all(|r| trial_col.value(r) == "mean" && kind.value(r) == "fit"));
    assert!((12..48).all(|r| kind.value(r) == "prediction" && trials.contains(&trial_col.value(r))));
    let reported = fit.provenance.as_ref().unwrap().params["objective"].as_f64().unwrap();
    assert_eq!(j_cal, reported, "the calibrated file's J is not the calibration's");
    assert!(j_cal < j_start, "calibration did not lower J: {j_start} → {j_cal}");
    eprintln!("J {j_start:.4e} at the start, {j_cal:.4e} calibrated (600 evaluations)");
    let (names, sds) = (fit.str("variable").unwrap(), column(&fit, "rms_sd"));
    let line: Vec<String> = (0..12).map(|r| format!("{} {:.1}", names.value(r), sds[r])).collect();
    eprintln!("fit (RMS in SD_j) after 600 evaluations: {}", line.join(", "));
    let line: Vec<String> = (12..24).map(|r| format!("{} {:.1}", names.value(r), sds[r])).collect();
    eprintln!("prediction of {} over 0–100 ms (RMS in SD_j): {}", trial_col.value(12), line.join(", "));
    assert!(sds.iter().all(|x| x.is_finite() && *x > 0.0));
    // The curves: the calibrated file's own simulation (`stance-sim run`'s
    // samples, in process) beside the targets' mean and SD.
    let curves = read_table(&p.path("calibrated_1_curves.parquet")).unwrap();
    assert_eq!(curves.table_name.as_deref(), Some("calibration_curves"));
    assert_eq!(curves.num_rows(), 12 * 200);
    let (c_var, c_sim, c_mean, c_sd) =
        (curves.str("variable").unwrap(), column(&curves, "simulated"), column(&curves, "mean"), column(&curves, "sd"));
    let (t_sd, outcome) = (column(&targets, "sd"), stance_sim::scenario::run(&calibrated).unwrap());
    let on = force_on(&outcome);
    assert!(outcome.samples.len() >= 200 + on, "{} samples", outcome.samples.len());
    for (k, name) in variables.iter().enumerate() {
        let rows: Vec<usize> = (0..curves.num_rows()).filter(|&r| c_var.value(r) == *name).collect();
        let t_rows: Vec<usize> = (0..targets.num_rows()).filter(|&r| variable.value(r) == *name).collect();
        assert_eq!(rows.len(), 200, "{name}");
        for (i, (&r, &tr)) in rows.iter().zip(&t_rows).enumerate() {
            let s = &outcome.samples[i + on];
            let sim = if k < 9 { s.angles_deg[k] } else { s.grf[k - 9] };
            assert!((c_sim[r] - sim).abs() <= 1e-9 * sim.abs().max(1.0), "{name} at {i} ms: {} vs stance-sim run's {sim}", c_sim[r]);
            assert_eq!((c_mean[r], c_sd[r]), (mean[tr], t_sd[tr]), "{name} at {i} ms");
        }
    }
    // The joint moments by source: a muscle-driven model has no reserve.
    let moments = read_table(&p.path("calibrated_1_moments.parquet")).unwrap();
    assert_eq!((moments.table_name.as_deref(), moments.num_rows()), (Some("calibration_moments"), 6));
    let (coordinate, reserve, limits_share, net) = (
        moments.str("coordinate").unwrap(),
        column(&moments, "reserve_rms_nm"),
        column(&moments, "limits_share_rms"),
        column(&moments, "net_rms_nm"),
    );
    let within = moments.bool("reserve_within_limit").unwrap();
    let line: Vec<String> =
        (0..6).map(|r| format!("{} net {:.0} N m RMS, limits {:.0} %", coordinate.value(r), net[r], 100.0 * limits_share[r])).collect();
    eprintln!("calibrated joint moments: {}", line.join("; "));
    assert!((0..6).all(|r| reserve[r] == 0.0 && within.value(r) && net[r] > 0.0), "a reserve in a muscle-driven model");
    // Restart: a calibration killed after its first checkpoint and rerun
    // with the same inputs and options ends exactly where one that ran
    // through ends; a checkpoint of another calibration is refused.
    let short = ["--evaluations", "600", "--chains", "2", "--cycles", "1", "--adjustments", "1"];
    let base = |out: &str, seed: &str| -> Vec<String> {
        let mut a: Vec<String> = ["run", "--targets", "targets.parquet", "--initial", "targets.toml"].map(String::from).to_vec();
        a.extend(short.map(String::from));
        a.extend(["--seed", seed, "--out", out, "--out-fit", &out.replace(".toml", "_fit.parquet")].map(String::from));
        a
    };
    let through = |a: &[String]| {
        let o = Command::new(bin_dir().join("stance-calibrate")).args(a).current_dir(&p.dir).output().unwrap();
        (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let (ok, err) = through(&base("through.toml", "5"));
    assert!(ok, "{err}");
    let mut with_checkpoint = base("resumed.toml", "5");
    with_checkpoint.extend(["--checkpoint", "ck.json"].map(String::from));
    let mut child = Command::new(bin_dir().join("stance-calibrate"))
        .args(&with_checkpoint)
        .current_dir(&p.dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !p.path("ck.json").exists() {
        assert!(child.try_wait().unwrap().is_none(), "the calibration ended before its first checkpoint");
        assert!(t0.elapsed().as_secs() < 120, "no checkpoint after 120 s");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!p.path("resumed.toml").exists(), "the killed calibration wrote its output");
    let saved = p.read("ck.json");
    let mut other = base("other.toml", "6");
    other.extend(["--checkpoint", "ck.json"].map(String::from));
    let (ok, err) = through(&other);
    assert!(!ok && err.contains("ck.json") && err.contains("`fingerprint`"), "{err}");
    assert!(!p.path("other.toml").exists());
    assert_eq!(p.read("ck.json"), saved, "a refused checkpoint was changed");
    let (ok, err) = through(&with_checkpoint);
    assert!(ok && err.contains("going on from ck.json"), "{err}");
    assert_eq!(p.read("resumed.toml"), p.read("through.toml"), "the resumed calibration differs from the uninterrupted one");
    assert!(!p.path("ck.json").exists(), "the checkpoint outlived the finished calibration");
    let (ok, _, err) = calibrate(
        &p,
        &[
            "run",
            "--targets",
            "targets.parquet",
            "--initial",
            "targets.toml",
            "--evaluations",
            "1",
            "--chains",
            "2",
            "--out",
            "x.toml",
            "--out-fit",
            "x.parquet",
        ],
    );
    assert!(!ok && err.contains("at least one evaluation per chain"), "{err}");
    assert!(!p.path("x.toml").exists() && !p.path("x.parquet").exists());
    // Bad input: two trials; a trial's events of another trial; a foreign
    // table; a controlled model. Nothing is written.
    let (ok, _, err) = call(args(2, "two.parquet"));
    assert!(!ok && err.contains("2 trial(s)") && err.contains("at least 3"), "{err}");
    assert!(!p.path("two.parquet").exists() && !p.path("two.toml").exists());
    let mut a = args(3, "mixed.parquet");
    let k = a.iter().position(|x| x == "out/import/S01_T02/events.parquet").unwrap();
    a[k] = "out/import/S01_T01/events.parquet".into();
    let (ok, _, err) = call(a);
    assert!(!ok && err.contains("no events table of S01 T02"), "{err}");
    let mut a = args(3, "foreign.parquet");
    a[1] = "out/import/S01_T01/forces.parquet".into();
    let (ok, _, err) = call(a);
    assert!(!ok && err.contains("S01_T01/forces.parquet") && err.contains("expected `model_coordinates`"), "{err}");
    // The plate named is not under the foot: no heel strike on it.
    let mut a = args(3, "plate2.parquet");
    a.extend(["--plate", "2"].map(String::from));
    let (ok, _, err) = call(a);
    assert!(!ok && err.contains("S01 T01 has no heel strike") && err.contains("Plate 2"), "{err}");
    assert!(!p.path("plate2.parquet").exists() && !p.path("plate2.toml").exists());
    // A trial whose inverse kinematics is centimetres from its markers (a
    // wrong minimum, a mislabelled marker) is refused, naming it.
    let t2 = read_table(&p.path("out/kinematics/S01_T02_coordinates.parquet")).unwrap();
    let k = t2.batch.schema().index_of("rms_marker_error_m").unwrap();
    let mut cols = t2.batch.columns().to_vec();
    cols[k] = std::sync::Arc::new(arrow_array::Float64Array::from(vec![0.05; t2.num_rows()]));
    let bad = arrow_array::RecordBatch::try_new(t2.batch.schema(), cols).unwrap();
    stance_table::write_table(&p.path("far_T02.parquet"), &stance_table::schema::MODEL_COORDINATES, &bad, t2.provenance.as_ref().unwrap())
        .unwrap();
    let mut a = args(3, "far.parquet");
    let k = a.iter().position(|x| x == "out/kinematics/S01_T02_coordinates.parquet").unwrap();
    a[k] = "far_T02.parquet".into();
    let (ok, _, err) = call(a);
    assert!(!ok && err.contains("far_T02.parquet") && err.contains("S01 T02") && err.contains("50 mm RMS from the markers"), "{err}");
    // An unknown key in the parameters is named, not ignored.
    p.write("typo.toml", &format!("{text}stimulaton = {{ vasti = [0.5, 0.5, 0.5, 0.5, 0.5] }}\n"));
    let (ok, _, err) = calibrate(&p, &["objective", "--targets", "targets.parquet", "--params", "typo.toml"]);
    assert!(!ok && err.contains("typo.toml") && err.contains("stimulaton"), "{err}");
    p.write("controlled.toml", &format!("{text}control = {{ knee_flexion_deg = 60.0 }}\n"));
    let (ok, _, err) = calibrate(&p, &["objective", "--targets", "targets.parquet", "--params", "controlled.toml"]);
    assert!(!ok && err.contains("controlled.toml") && err.contains("muscle-driven"), "{err}");
    let (ok, _, err) = calibrate(&p, &["objective", "--targets", "out/import/S01_T01/forces.parquet", "--params", "targets.toml"]);
    assert!(!ok && err.contains("expected `calibration_targets`"), "{err}");
}
