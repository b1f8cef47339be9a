//! `stance-calibrate`: the command-line shell around [`stance_calibrate`].

use std::path::{Path, PathBuf};

use arrow_array::Array as _;
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use arrow_array::{ArrayRef, Float64Array, Int64Array, RecordBatch, StringArray};
use clap::{Parser, Subcommand};
use stance_calibrate::objective::{Problem, parameters};
use stance_calibrate::targets::{Reading, SAMPLES, STEP_S, Targets, TrialPaths, VARIABLES, ensemble};
use stance_table::{Provenance, read_table};

#[derive(Parser)]
#[command(
    name = "stance-calibrate",
    version,
    about = "Calibrate a subject's forward-dynamics model to the subject's recordings (McLean et al. 2008, eq. 1)"
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// The calibration targets of one subject: the ensemble mean and
    /// between-trial SD of McLean et al. 2008's 12 variables (the model's
    /// nine rotations from `stance-sim ik`, the landing plate's three GRF
    /// components) at 1 ms over the 200 ms after heel strike (the landing
    /// plate's Force On), and the initial conditions at heel strike (or at
    /// the contact's onset, `--initial-at onset`) averaged over the trials,
    /// as parameters `stance-sim run` accepts.
    /// Tables are matched to trials by their subject and trial keys, not
    /// by their order.
    Targets {
        /// `model_coordinates` tables of the subject's trials (stance-sim ik).
        #[arg(required = true, num_args = 1..)]
        coordinates: Vec<PathBuf>,
        /// `forces` tables of the same trials: stance-import's, unfiltered, as
        /// the simulation's ground reaction is (a low-passed table would
        /// compare a smoothed impact with the simulated one).
        #[arg(long, required = true, num_args = 1..)]
        forces: Vec<PathBuf>,
        /// `events` tables of the same trials (stance-import's: Force On on the unfiltered force).
        #[arg(long, required = true, num_args = 1..)]
        events: Vec<PathBuf>,
        /// The landing plate: `auto` (each trial's: the plate with a Force
        /// On whose vertical force peaks highest) or its number (from 1).
        #[arg(long, default_value = "auto", value_parser = stance_calibrate::targets::parse_plate)]
        plate: i64,
        /// The largest RMS marker error (m) of a trial's inverse kinematics
        /// within the 200 ms: above it the trial is refused (a wrong
        /// solution, a mislabelled marker). Raise it only for a model known
        /// not to follow the markers (say why in the pipeline).
        #[arg(long, default_value_t = stance_calibrate::targets::MAX_MARKER_ERROR_M)]
        max_marker_error_m: f64,
        /// Low-pass the nine rotations from heel strike on only (Hz; zero
        /// lag, second order, the ends reflected), for coordinates from the
        /// unfiltered markers' inverse kinematics: a filter across heel
        /// strike mixes the flight with the impact. Recorded in the targets,
        /// so that `run` filters the simulation's the same way.
        #[arg(long)]
        stance_lowpass: Option<f64>,
        /// The initial conditions' values and rates at heel strike:
        /// `flight` (a least-squares quadratic through the 100 ms before it
        /// and at it, evaluated at it: the flight's state, which the impact
        /// does not reach), `flight:MS` (another window) or `centred` (a
        /// line through the five frames around it).
        #[arg(long, default_value = "flight", value_parser = stance_sim::initial::RateEstimate::parse)]
        rates: stance_sim::initial::RateEstimate,
        /// Where each trial's initial conditions are taken: `force-on` (heel
        /// strike, the default) or `onset` (the contact's onset before it,
        /// the plate's rise extrapolated back into the flight).
        #[arg(long, default_value = "force-on", value_parser = stance_calibrate::targets::InitialAt::parse)]
        initial_at: stance_calibrate::targets::InitialAt,
        /// sidestep or drop-landing.
        #[arg(long)]
        scenario: String,
        /// SEX,MASS_KG,HEIGHT_M of the subject (the manifest's).
        #[arg(long)]
        subject: String,
        /// The targets table (calibration_targets).
        #[arg(long)]
        out: PathBuf,
        /// The initial conditions as scenario parameters (TOML), muscle-driven.
        #[arg(long)]
        out_initial: PathBuf,
    },
    /// Calibrate: anneal the 60 stimulation parameters (12 groups × 5
    /// nodes at 0, 50, …, 200 ms) of the model at the initial conditions
    /// against the targets (eq. 1), in parallel seeded chains; write the
    /// calibrated parameters (`stance-sim run --params` runs them as they
    /// are) and the fit per variable.
    Run {
        /// calibration_targets table (stance-calibrate targets).
        #[arg(long)]
        targets: PathBuf,
        /// The starting parameters (stance-calibrate targets' --out-initial):
        /// subject, initial conditions, starting stimulation.
        #[arg(long)]
        initial: PathBuf,
        /// Objective evaluations in all (one is a 200 ms simulation).
        #[arg(long, default_value_t = 20000)]
        evaluations: usize,
        /// Independent annealing chains (run in parallel).
        #[arg(long, default_value_t = 2)]
        chains: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Goffe et al.'s NS: sweeps over the 60 parameters between step
        /// adjustments.
        #[arg(long, default_value_t = stance_calibrate::fit::CYCLES)]
        cycles: usize,
        /// Goffe et al.'s NT: step adjustments per temperature (a
        /// temperature is cycles × adjustments × 60 evaluations per chain).
        #[arg(long, default_value_t = stance_calibrate::fit::ADJUSTMENTS)]
        adjustments: usize,
        /// Keep each chain's progress in this file (rewritten at every
        /// temperature) and, if it exists, go on from it: a killed
        /// calibration rerun with the same inputs and options ends exactly
        /// where an uninterrupted one ends. Removed once the outputs are
        /// written; one of another calibration is refused.
        #[arg(long)]
        checkpoint: Option<PathBuf>,
        /// The calibrated parameters (TOML).
        #[arg(long)]
        out: PathBuf,
        /// The fit per variable (calibration_fit), and with the trials'
        /// tables each trial's prediction.
        #[arg(long)]
        out_fit: PathBuf,
        /// The calibrated simulation's 12 variables at 1 ms beside the
        /// targets' mean and SD (calibration_curves). Its knee loads:
        /// `stance-sim run --params OUT`.
        #[arg(long)]
        out_curves: Option<PathBuf>,
        /// The calibrated model's joint moments by source over 0–199 ms
        /// (calibration_moments): muscles, joint-range limits and reserve
        /// actuators, and the reserve's share of the net moment.
        #[arg(long)]
        out_moments: Option<PathBuf>,
        /// The targets' `model_coordinates` tables: each trial is then
        /// predicted from its own initial conditions with the calibrated
        /// stimulation over 0–100 ms (rows `prediction` of the fit table).
        #[arg(long, num_args = 1.., requires_all = ["forces", "events"])]
        coordinates: Vec<PathBuf>,
        /// The same trials' unfiltered `forces` tables.
        #[arg(long, num_args = 1..)]
        forces: Vec<PathBuf>,
        /// The same trials' `events` tables.
        #[arg(long, num_args = 1..)]
        events: Vec<PathBuf>,
        /// The landing plate: `auto` (each trial's: the plate with a Force
        /// On whose vertical force peaks highest) or its number (from 1).
        #[arg(long, default_value = "auto", value_parser = stance_calibrate::targets::parse_plate)]
        plate: i64,
        /// The targets' largest RMS marker error of a predicted trial's
        /// inverse kinematics (m; as `targets --max-marker-error-m`).
        #[arg(long, default_value_t = stance_calibrate::targets::MAX_MARKER_ERROR_M)]
        max_marker_error_m: f64,
        /// The initial conditions' values and rates at heel strike:
        /// `flight` (a least-squares quadratic through the 100 ms before it
        /// and at it, evaluated at it: the flight's state, which the impact
        /// does not reach), `flight:MS` (another window) or `centred` (a
        /// line through the five frames around it).
        #[arg(long, default_value = "flight", value_parser = stance_sim::initial::RateEstimate::parse)]
        rates: stance_sim::initial::RateEstimate,
    },
    /// eq. 1 of a parameter file's simulation (muscle-driven, 0–199 ms)
    /// against a targets table; prints JSON.
    Objective {
        /// calibration_targets table (stance-calibrate targets).
        #[arg(long)]
        targets: PathBuf,
        /// Scenario parameters (TOML): subject, initial conditions, stimulation.
        #[arg(long)]
        params: PathBuf,
    },
}

fn main() -> std::process::ExitCode {
    stance_table::cli::exit("stance-calibrate", real_main())
}

fn real_main() -> Result<()> {
    match Cli::parse().command {
        Cmd::Targets {
            coordinates,
            forces,
            events,
            plate,
            max_marker_error_m,
            stance_lowpass,
            rates,
            initial_at,
            scenario,
            subject,
            out,
            out_initial,
        } => {
            let paths = TrialPaths { coordinates: &coordinates, forces: &forces, events: &events };
            let reading = Reading { plate, max_marker_error_m, rates, lowpass_hz: stance_lowpass, initial_at };
            targets(&paths, &reading, &scenario, &subject, &out, &out_initial)
        }
        Cmd::Objective { targets, params } => objective(&targets, &params),
        Cmd::Run {
            targets,
            initial,
            evaluations,
            chains,
            seed,
            cycles,
            adjustments,
            checkpoint,
            out,
            out_fit,
            out_curves,
            out_moments,
            coordinates,
            forces,
            events,
            plate,
            max_marker_error_m,
            rates,
        } => {
            let paths = TrialPaths { coordinates: &coordinates, forces: &forces, events: &events };
            let predict = if coordinates.is_empty() {
                Vec::new()
            } else {
                // The trials read as the targets were (their stance low-pass,
                // where their initial conditions were taken).
                let (read, initial_at) = read_targets_and_initial_at(&targets)?;
                let lowpass_hz = read.lowpass_hz;
                stance_calibrate::targets::read_trials(&paths, &Reading { plate, max_marker_error_m, rates, lowpass_hz, initial_at })?.0
            };
            let inputs: Vec<PathBuf> = paths.all().cloned().collect();
            let budget = stance_calibrate::fit::Budget { evaluations, chains, seed, cycles, adjustments };
            let outputs = Outputs { params: &out, fit: &out_fit, curves: out_curves.as_deref(), moments: out_moments.as_deref() };
            run(&targets, &initial, &budget, checkpoint.as_deref(), &outputs, (&predict, &inputs))
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn targets(paths: &TrialPaths, reading: &Reading, scenario: &str, subject: &str, out: &Path, out_initial: &Path) -> Result<()> {
    if scenario != "sidestep" && scenario != "drop-landing" {
        bail!("--scenario `{scenario}`: expected sidestep or drop-landing");
    }
    let spec = stance_sim::scenario::SubjectSpec::from_cli(subject)?;
    let (sex, mass, height) = (spec.sex, spec.mass_kg, spec.height_m);
    let (curves, synthetic) = stance_calibrate::targets::read_trials(paths, reading)?;
    let Reading { plate, max_marker_error_m, rates, lowpass_hz, initial_at } = *reading;
    let t = ensemble(&curves)?;
    let mut params = serde_json::json!({
        "trials": t.trials,
        "heel_strike_s": curves.iter().map(|c| (c.trial.clone(), c.heel_strike_s)).collect::<std::collections::BTreeMap<_, _>>(),
        "plate": stance_calibrate::targets::plate_json(plate),
        "samples": SAMPLES,
        "step_s": STEP_S,
    });
    if max_marker_error_m != stance_calibrate::targets::MAX_MARKER_ERROR_M {
        // Only when raised, so that default targets keep their provenance.
        params["max_marker_error_m"] = serde_json::json!(max_marker_error_m);
    }
    params["initial_rates"] = serde_json::json!(rates.label());
    if let Some(f) = lowpass_hz {
        params["stance_lowpass_hz"] = serde_json::json!(f);
    }
    if initial_at != stance_calibrate::targets::InitialAt::ForceOn {
        // Only when not the default, so that default targets keep their provenance.
        params["initial_at"] = serde_json::json!(initial_at.label());
        params["initial_s"] =
            serde_json::json!(curves.iter().map(|c| (c.trial.clone(), c.initial.time_s)).collect::<std::collections::BTreeMap<_, _>>());
    }
    let mut prov = Provenance::new("stance-calibrate targets", env!("CARGO_PKG_VERSION"), params).synthetic(synthetic);
    for p in paths.all() {
        prov = prov.with_input(p)?;
    }
    // The initial conditions: what `stance-sim run` reads back, and accepts.
    let source = format!("the mean over {} ({})", t.trials.join(", "), t.subject);
    let mut text =
        stance_sim::initial::to_toml(&t.initial, scenario, &stance_sim::scenario::SubjectSpec::basic(&sex, mass, height), &source);
    // Long enough for the curves from the simulation's own Force On.
    text.push_str(&format!("duration_s = {:.3}\n", stance_calibrate::objective::duration_for(SAMPLES)));
    // A calibrated model stops at the ends of its joints' ranges.
    text.push_str("joint_limits = true\n");
    let ics: Vec<_> = curves.iter().map(|c| c.initial.clone()).collect();
    text.push_str(&stance_sim::perturb::to_toml(&stance_calibrate::targets::initial_variability(&ics)));
    let p = stance_sim::scenario::Params::parse(&text, &out_initial.display().to_string())?;
    stance_sim::scenario::prepare(&p)
        .with_context(|| format!("{}: the mean initial conditions are outside what stance-sim run accepts", t.subject))?;
    stance_table::write_table(out, &stance_table::schema::CALIBRATION_TARGETS, &targets_batch(&t)?, &prov)?;
    stance_table::atomic::write_atomic(out_initial, text.as_bytes())?;
    eprintln!("stance-calibrate targets: {} from {} trials → {} and {}", t.subject, t.trials.len(), out.display(), out_initial.display());
    Ok(())
}

fn targets_batch(t: &Targets) -> Result<RecordBatch> {
    let n = SAMPLES * VARIABLES.len();
    let (mut variable, mut unit, mut sample, mut time, mut mean, mut sd, mut sd_mean) =
        (vec![], vec![], vec![], vec![], vec![], vec![], vec![]);
    for (j, (name, u)) in VARIABLES.iter().enumerate() {
        for i in 0..SAMPLES {
            variable.push(*name);
            unit.push(*u);
            sample.push(i as i64);
            time.push(i as f64 * STEP_S);
            mean.push(t.mean[i][j]);
            sd.push(t.sd[i][j]);
            sd_mean.push(t.sd_mean[j]);
        }
    }
    let cols: Vec<ArrayRef> = vec![
        Arc::new(StringArray::from(vec![t.subject.as_str(); n])),
        Arc::new(StringArray::from(variable)),
        Arc::new(StringArray::from(unit)),
        Arc::new(Int64Array::from(sample)),
        Arc::new(Float64Array::from(time)),
        Arc::new(Float64Array::from(mean)),
        Arc::new(Float64Array::from(sd)),
        Arc::new(Float64Array::from(sd_mean)),
        Arc::new(Int64Array::from(vec![t.trials.len() as i64; n])),
    ];
    Ok(RecordBatch::try_new(Arc::new(stance_table::schema::CALIBRATION_TARGETS.arrow_schema()), cols)?)
}

/// A targets table read back.
fn read_targets(path: &Path) -> Result<Targets> {
    Ok(read_targets_and_initial_at(path)?.0)
}

/// A targets table read back, and where its initial conditions were taken
/// (its provenance's `initial_at`; `force-on` where it has none).
fn read_targets_and_initial_at(path: &Path) -> Result<(Targets, stance_calibrate::targets::InitialAt)> {
    use arrow_array::Array;
    let t = read_table(path).with_context(|| format!("reading {}", path.display()))?;
    if t.table_name.as_deref() != Some("calibration_targets") {
        bail!(
            "{}: is a `{}` table, expected `calibration_targets` (stance-calibrate targets)",
            path.display(),
            t.table_name.as_deref().unwrap_or("foreign")
        );
    }
    let (variable, sample, mean, sd, sd_mean) = (t.str("variable")?, t.i64("sample")?, t.f64("mean")?, t.f64("sd")?, t.f64("sd_mean")?);
    let mut out = Targets {
        subject: keys_subject(&t)?,
        trials: t
            .provenance
            .as_ref()
            .and_then(|p| p.params.get("trials"))
            .and_then(|v| v.as_array())
            .map(|a| a.iter().filter_map(|x| x.as_str().map(String::from)).collect())
            .unwrap_or_default(),
        mean: vec![[f64::NAN; 12]; SAMPLES],
        sd: vec![[f64::NAN; 12]; SAMPLES],
        sd_mean: [f64::NAN; 12],
        initial: stance_sim::initial::InitialConditions {
            time_s: 0.0,
            posture: Default::default(),
            velocity: Default::default(),
            pelvis: Default::default(),
        },
        lowpass_hz: t.provenance.as_ref().and_then(|p| p.params.get("stance_lowpass_hz")).and_then(|v| v.as_f64()),
    };
    for r in 0..t.num_rows() {
        let j = VARIABLES
            .iter()
            .position(|v| v.0 == variable.value(r))
            .with_context(|| format!("{}: row {r}: unknown variable `{}`", path.display(), variable.value(r)))?;
        let i = usize::try_from(sample.value(r)).ok().filter(|i| *i < SAMPLES);
        let i = i.with_context(|| format!("{}: row {r}: sample {} outside 0–{}", path.display(), sample.value(r), SAMPLES - 1))?;
        if !(mean.is_valid(r) && sd.is_valid(r) && sd_mean.is_valid(r)) {
            bail!("{}: {} at sample {i}: missing mean or SD", path.display(), variable.value(r));
        }
        out.mean[i][j] = mean.value(r);
        out.sd[i][j] = sd.value(r);
        out.sd_mean[j] = sd_mean.value(r);
    }
    for (j, (name, _)) in VARIABLES.iter().enumerate() {
        if let Some(i) = (0..SAMPLES).find(|&i| !out.mean[i][j].is_finite()) {
            bail!("{}: {name} has no finite target at sample {i}", path.display());
        }
        if !(out.sd_mean[j] > 0.0) {
            bail!("{}: {name}'s SD_j is {} (it must be positive)", path.display(), out.sd_mean[j]);
        }
    }
    let initial_at = match t.provenance.as_ref().and_then(|p| p.params.get("initial_at")).and_then(|v| v.as_str()) {
        None => Default::default(),
        Some(s) => stance_calibrate::targets::InitialAt::parse(s).map_err(|e| anyhow::anyhow!("{}: initial_at {e}", path.display()))?,
    };
    Ok((out, initial_at))
}

fn keys_subject(t: &stance_table::Table) -> Result<String> {
    let s = t.str("subject")?;
    if s.is_empty() {
        bail!("{}: has no rows", t.path.display());
    }
    Ok(s.value(0).to_string())
}

fn objective(targets: &Path, params: &Path) -> Result<()> {
    let t = read_targets(targets)?;
    let text = std::fs::read_to_string(params).with_context(|| format!("reading {}", params.display()))?;
    let p = stance_sim::scenario::Params::parse(&text, &params.display().to_string())?;
    let problem = Problem::new(t, &p).with_context(|| params.display().to_string())?;
    let stim = problem.prepared.sim.muscles.stimulation.clone();
    let mut data = problem.workspace();
    let curves = problem.curves(&stim, &mut data).with_context(|| format!("{}: simulating", params.display()))?;
    let j = stance_calibrate::objective::objective(&problem.targets, &curves);
    let per: serde_json::Map<String, serde_json::Value> =
        VARIABLES.iter().zip(j.per_variable).map(|((name, _), v)| (name.to_string(), serde_json::json!(v))).collect();
    let out = serde_json::json!({
        "subject": problem.targets.subject,
        "objective": j.total,
        "per_variable": per,
        "samples": SAMPLES,
        "parameters": parameters(&stim).len(),
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

/// Where `run` writes.
struct Outputs<'a> {
    params: &'a Path,
    fit: &'a Path,
    curves: Option<&'a Path>,
    moments: Option<&'a Path>,
}

fn run(
    targets: &Path,
    initial: &Path,
    budget: &stance_calibrate::fit::Budget,
    checkpoint: Option<&Path>,
    outputs: &Outputs,
    (predict, predict_inputs): (&[stance_calibrate::targets::TrialCurves], &[PathBuf]),
) -> Result<()> {
    let t = read_targets(targets)?;
    let text = std::fs::read_to_string(initial).with_context(|| format!("reading {}", initial.display()))?;
    let mut params = stance_sim::scenario::Params::parse(&text, &initial.display().to_string())?;
    // A calibrated model stops at the ends of its joints' ranges.
    params.joint_limits = Some(true);
    let mass = params.subject.as_ref().map(|s| s.mass_kg).context("the initial parameters have no subject")?;
    let subject = t.subject.clone();
    let trials = t.trials.clone();
    for trial in predict {
        if trial.subject != subject || !trials.contains(&trial.trial) {
            bail!(
                "--coordinates: {} {} is not one of the targets' trials ({subject} {}): predict the trials the targets were made of",
                trial.subject,
                trial.trial,
                trials.join(", ")
            );
        }
    }
    let problem = Problem::new(t, &params).with_context(|| initial.display().to_string())?;
    let start = parameters(&problem.prepared.sim.muscles.stimulation);
    let (evaluations, chains, seed) = (budget.evaluations, budget.chains, budget.seed);
    let read_bytes = |p: &Path| std::fs::read(p).with_context(|| format!("reading {}", p.display()));
    let fingerprint = stance_calibrate::checkpoint::fingerprint(&read_bytes(targets)?, text.as_bytes(), budget);
    let saved = match checkpoint {
        Some(path) => stance_calibrate::checkpoint::read(path, &fingerprint, chains)?.unwrap_or_default(),
        None => Vec::new(),
    };
    let began = std::time::Instant::now();
    if saved.is_empty() {
        eprintln!("stance-calibrate run: {subject}: {evaluations} evaluations over {chains} chains …");
    } else {
        eprintln!(
            "stance-calibrate run: {subject}: going on from {} …",
            checkpoint.expect("saved chains come from a checkpoint").display()
        );
    }
    let done = std::sync::atomic::AtomicUsize::new(0);
    let finished = std::sync::atomic::AtomicBool::new(false);
    let saves = std::sync::Mutex::new(if saved.is_empty() { vec![None; chains] } else { saved.clone() });
    let save = |chain: usize, s: &stance_calibrate::fit::ChainSave| {
        let Some(path) = checkpoint else { return };
        let mut all = saves.lock().expect("no chain panics while saving");
        all[chain] = Some(s.clone());
        if let Err(e) = stance_calibrate::checkpoint::write(path, &fingerprint, &all) {
            eprintln!("stance-calibrate run: warning: {e}");
        }
    };
    let c = std::thread::scope(|scope| {
        scope.spawn(|| stance_table::progress::watch("stance-calibrate run", "evaluations", &done, &finished, evaluations));
        let c = stance_calibrate::fit::calibrate(&problem, &start, budget, &saved, &done, &save);
        finished.store(true, std::sync::atomic::Ordering::Relaxed);
        c
    })
    .with_context(|| format!("{subject}: calibrating from {}", initial.display()))?;
    let seconds = began.elapsed().as_secs_f64();
    let mut data = problem.workspace();
    let curves = problem.curves(&stance_calibrate::objective::stimulation(&c.parameters), &mut data)?;
    let mut fit = stance_calibrate::fit::fit_table(&problem, &curves, mass);
    for trial in predict {
        let (rows, diverged) = stance_calibrate::fit::prediction(&problem, &params, &c.parameters, trial, mass)
            .with_context(|| format!("{subject} {}: predicting from its own initial conditions", trial.trial))?;
        if let Some(why) = diverged {
            eprintln!(
                "stance-calibrate run: {subject} {}: the prediction from its own initial conditions diverged ({why}); its errors are infinite",
                trial.trial
            );
        }
        fit.extend(rows);
    }
    let header = format!(
        "Calibrated by stance-calibrate run (McLean et al. 2008 eq. 1): subject {subject}, trials {}.\nTargets {}, start {}.\nJ = {:.6e} (start {:.6e}) after {} evaluations over {chains} chains (best: chain {}), seed {seed}.",
        trials.join(", "),
        targets.display(),
        initial.display(),
        c.objective.total,
        c.start_objective,
        c.evaluations,
        c.best_chain
    );
    let toml = stance_calibrate::fit::calibrated_toml(&params, &c.parameters, &header)?;
    // What `stance-sim run` reads back, and accepts.
    let (out, out_fit) = (outputs.params, outputs.fit);
    let back = stance_sim::scenario::Params::parse(&toml, &out.display().to_string())?;
    let calibrated = stance_sim::scenario::prepare(&back)?;
    let json = serde_json::json!({
        "targets": targets.display().to_string(),
        "initial": initial.display().to_string(),
        "evaluations": c.evaluations,
        "chains": chains,
        "seed": seed,
        "cycles": budget.cycles,
        "adjustments": budget.adjustments,
        "objective": c.objective.total,
        "start_objective": c.start_objective,
        "chain_objectives": c.chain_values,
    });
    let mut prov = Provenance::new("stance-calibrate run", env!("CARGO_PKG_VERSION"), json).with_input(targets)?.with_input(initial)?;
    for p in predict_inputs {
        prov = prov.with_input(p)?;
    }
    let n = fit.len();
    let cols: Vec<ArrayRef> = vec![
        Arc::new(StringArray::from(vec![subject.as_str(); n])),
        Arc::new(StringArray::from(fit.iter().map(|f| f.trial.as_str()).collect::<Vec<_>>())),
        Arc::new(StringArray::from(fit.iter().map(|f| f.kind).collect::<Vec<_>>())),
        Arc::new(StringArray::from(fit.iter().map(|f| f.variable).collect::<Vec<_>>())),
        Arc::new(StringArray::from(fit.iter().map(|f| f.unit).collect::<Vec<_>>())),
        Arc::new(Float64Array::from(fit.iter().map(|f| f.window_s).collect::<Vec<_>>())),
        Arc::new(Float64Array::from(fit.iter().map(|f| f.rms_sd).collect::<Vec<_>>())),
        Arc::new(Float64Array::from(fit.iter().map(|f| f.rms).collect::<Vec<_>>())),
        Arc::new(Float64Array::from(fit.iter().map(|f| f.rms_body_weights).collect::<Vec<_>>())),
    ];
    let batch = RecordBatch::try_new(Arc::new(stance_table::schema::CALIBRATION_FIT.arrow_schema()), cols)?;
    if let Some(path) = outputs.moments {
        let sources =
            stance_sim::moments::joint_moments(&calibrated).with_context(|| format!("{subject}: the calibrated model's joint moments"))?;
        let window = &sources[..SAMPLES.min(sources.len())];
        let shares = stance_sim::moments::shares(window);
        for s in shares.iter().filter(|s| s.reserve_share_rms > stance_sim::moments::RESERVE_LIMIT) {
            eprintln!(
                "stance-calibrate run: {subject}: not calibrated as a muscle-driven model: the reserve carries {:.0} % (RMS) of the {} moment",
                100.0 * s.reserve_share_rms,
                s.coordinate
            );
        }
        let window_s = (window.len().max(1) - 1) as f64 * STEP_S;
        stance_table::write_table(path, &stance_table::schema::CALIBRATION_MOMENTS, &moments_batch(&subject, window_s, &shares)?, &prov)?;
    }
    if let Some(path) = outputs.curves {
        stance_table::write_table(path, &stance_table::schema::CALIBRATION_CURVES, &curves_batch(&problem.targets, &curves)?, &prov)?;
    }
    stance_table::write_table(out_fit, &stance_table::schema::CALIBRATION_FIT, &batch, &prov)?;
    stance_table::atomic::write_atomic(out, toml.as_bytes())?;
    if let Some(path) = checkpoint {
        // The outputs hold everything it did.
        std::fs::remove_file(path)
            .or_else(|e| if e.kind() == std::io::ErrorKind::NotFound { Ok(()) } else { Err(e) })
            .with_context(|| format!("removing the checkpoint {}", path.display()))?;
    }
    let worst = fit.iter().filter(|f| f.kind == "fit").max_by(|a, b| a.rms_sd.total_cmp(&b.rms_sd)).expect("12 variables");
    eprintln!(
        "stance-calibrate run: {subject}: J {:.4e} → {:.4e} in {} evaluations ({seconds:.1} s); worst fit {} {:.2} SD → {}",
        c.start_objective,
        c.objective.total,
        c.evaluations,
        worst.variable,
        worst.rms_sd,
        out.display()
    );
    Ok(())
}

/// The joint moments' shares per coordinate.
fn moments_batch(subject: &str, window_s: f64, shares: &[stance_sim::moments::Share; 6]) -> Result<RecordBatch> {
    let f = |g: &dyn Fn(&stance_sim::moments::Share) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from(shares.iter().map(g).collect::<Vec<_>>()))
    };
    let cols: Vec<ArrayRef> = vec![
        Arc::new(StringArray::from(vec![subject; 6])),
        Arc::new(StringArray::from(shares.iter().map(|s| s.coordinate).collect::<Vec<_>>())),
        Arc::new(Float64Array::from(vec![window_s; 6])),
        f(&|s| s.net_rms_nm),
        f(&|s| s.net_peak_nm),
        f(&|s| s.muscles_rms_nm),
        f(&|s| s.limits_rms_nm),
        f(&|s| s.reserve_rms_nm),
        f(&|s| s.reserve_peak_nm),
        f(&|s| s.reserve_share_rms),
        f(&|s| s.reserve_share_peak),
        f(&|s| s.limits_share_rms),
        f(&|s| s.limits_share_peak),
        Arc::new(arrow_array::BooleanArray::from(
            shares.iter().map(|s| s.reserve_share_rms <= stance_sim::moments::RESERVE_LIMIT).collect::<Vec<_>>(),
        )),
    ];
    Ok(RecordBatch::try_new(Arc::new(stance_table::schema::CALIBRATION_MOMENTS.arrow_schema()), cols)?)
}

/// The calibrated simulation's curves beside the targets' mean and SD.
fn curves_batch(t: &Targets, simulated: &[[f64; 12]]) -> Result<RecordBatch> {
    let n = SAMPLES * VARIABLES.len();
    let mut b = (vec![], vec![], vec![], vec![], vec![], vec![], vec![]);
    for (j, (name, u)) in VARIABLES.iter().enumerate() {
        for i in 0..SAMPLES {
            b.0.push(*name);
            b.1.push(*u);
            b.2.push(i as i64);
            b.3.push(i as f64 * STEP_S);
            b.4.push(simulated.get(i).map(|r| r[j]));
            b.5.push(t.mean[i][j]);
            b.6.push(t.sd[i][j]);
        }
    }
    let cols: Vec<ArrayRef> = vec![
        Arc::new(StringArray::from(vec![t.subject.as_str(); n])),
        Arc::new(StringArray::from(b.0)),
        Arc::new(StringArray::from(b.1)),
        Arc::new(Int64Array::from(b.2)),
        Arc::new(Float64Array::from(b.3)),
        Arc::new(Float64Array::from(b.4)),
        Arc::new(Float64Array::from(b.5)),
        Arc::new(Float64Array::from(b.6)),
    ];
    Ok(RecordBatch::try_new(Arc::new(stance_table::schema::CALIBRATION_CURVES.arrow_schema()), cols)?)
}
