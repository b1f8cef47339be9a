//! `stance-sim`: the command-line shell around [`stance_sim`] (scenarios,
//! initial conditions, the sidestep tuner), [`stance_body`] (the engine's
//! dynamics on given states) and [`stance_synth`] (synthetic cohorts).

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use arrow_array::{Array, ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use clap::{Parser, Subcommand};
use stance_body::algorithms::{Data, aba, crba, rnea};
use stance_body::model::{JointKind, Model};
use stance_body::urdf::Root;
use stance_table::{Provenance, TableBuilder, read_table, write_named};

#[derive(Parser)]
#[command(
    name = "stance-sim",
    version,
    about = "Forward-dynamics engine: multibody dynamics (RNEA, ABA, CRBA) and scenarios on a subject's leg"
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Simulate a scenario on a subject's right leg (sidestep stance or
    /// single-leg drop landing; see the `scenario` module for parameters and
    /// defaults) and write it at 1 ms. A sidestep given only `--subject` is
    /// the typical sidestep of the subject's sex (`data/scenarios/sidestep_typical_{male,female}.toml`) at 5 m/s.
    Run {
        /// sidestep or drop-landing (must agree with the parameters' `scenario`).
        #[arg(long)]
        scenario: String,
        /// Parameters (TOML).
        #[arg(long)]
        params: Option<PathBuf>,
        /// SEX,MASS_KG,HEIGHT_M, e.g. M,81.9,1.84 (instead of [subject]).
        #[arg(long)]
        subject: Option<String>,
        /// The `sim_stance` table.
        #[arg(long)]
        out: PathBuf,
        /// Also the `sim_muscles` table.
        #[arg(long)]
        out_muscles: Option<PathBuf>,
        /// Also the `knee_load_peaks` table: McLean et al. 2008's seven peak
        /// knee loads over --peak-window-s from the start (heel strike).
        #[arg(long)]
        out_peaks: Option<PathBuf>,
        /// The peaks' window after heel strike, s.
        #[arg(long, default_value_t = stance_sim::peaks::STANCE_WINDOW_S)]
        peak_window_s: f64,
        /// The subject identifier the tables' `subject` column carries (the
        /// cohort's, e.g. S01); default SEX_MASSkg_HEIGHTm.
        #[arg(long)]
        id: Option<String>,
    },
    /// Write a synthetic cohort with a known truth: per subject a static and
    /// an MVC trial, per landing or sidestep a C3D (LASEM markers, a type-2
    /// or type-4 plate, four EMG channels) simulated on the subject's leg, a
    /// truth table per trial (`truth/*.parquet`) and the manifest
    /// `cohort.csv`. See the `synth` module for the cohort, strategies and
    /// signals.
    Synth {
        /// drop-landing (Xu et al. 2024's cohort) or sidestep (McLean et al. 2008's).
        #[arg(long)]
        scenario: String,
        /// Subjects of the controlled cohort (default 12).
        #[arg(long, conflicts_with = "generator")]
        subjects: Option<usize>,
        #[arg(long, default_value_t = 3)]
        trials: usize,
        /// The muscle-driven mode: calibrated parameter files (stance-calibrate
        /// run), one subject each (S01, S02, … in this order); each trial is
        /// its generator perturbed as McLean et al. 2008's Monte Carlo does
        /// (initial conditions by the file's `variability`, knee extensor
        /// and flexor stimulation × N(1, 1) limited to [0, 1]).
        #[arg(long, num_args = 1..)]
        generator: Vec<PathBuf>,
        /// The muscle-driven mode's stimulation multipliers: two (knee
        /// extensors, knee flexors) or three (rectus femoris, vasti, hamstrings).
        #[arg(long, default_value = "two", requires = "generator")]
        multipliers: String,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Marker noise per coordinate (mm).
        #[arg(long, default_value_t = 1.0)]
        marker_noise_mm: f64,
        /// Soft-tissue artefact on the thigh at 90° knee flexion (mm; the
        /// shank gets half). 0 = none.
        #[arg(long, default_value_t = 0.0)]
        soft_tissue_mm: f64,
        /// Do not write the truth tables.
        #[arg(long)]
        no_truth: bool,
        /// Leave out the wobbling masses (every segment rigid, as inverse
        /// dynamics models it).
        #[arg(long)]
        no_wobbling_masses: bool,
        /// Force platform type: 2 (calibrated channels) or 4 (volts and a
        /// 6×6 calibration matrix).
        #[arg(long, default_value_t = 2)]
        plate_type: u8,
        /// The plate's clock behind the markers' (ms, −50 to +50): its
        /// sample at t records the force at t − delay (a synchronisation
        /// error, the diagnosis's `sync_offset`).
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        plate_delay_ms: f64,
        /// Marker rate (Hz): a divisor of the 1 kHz analog rate (100, 125,
        /// 200, 250, 500, 1000).
        #[arg(long, default_value_t = 200.0)]
        marker_rate_hz: f64,
        /// Output folder (created).
        #[arg(long)]
        out: PathBuf,
    },
    /// Initial conditions from a recording: the posture, the joint rates
    /// and the pelvis at an event — from the model's own coordinates
    /// (`--coordinates`, stance-sim ik: posture, pelvis orientation and
    /// velocities) or the measured chain's joint angles (`--angles`, the
    /// pelvis velocity from its markers in `--c3d`) — written as scenario
    /// parameters (TOML) for `stance-sim run`. See the `initial` module.
    Initial {
        /// A `model_coordinates` table (stance-sim ik).
        #[arg(long, conflicts_with_all = ["angles", "c3d"], required_unless_present = "angles")]
        coordinates: Option<PathBuf>,
        /// A `joint_angles` table (stance-kinematics).
        #[arg(long)]
        angles: Option<PathBuf>,
        /// An `events` table (stance-import).
        #[arg(long)]
        events: PathBuf,
        /// The event's label.
        #[arg(long, default_value = "Foot Strike")]
        event: String,
        /// The leg (the angles table's side).
        #[arg(long, default_value = "R")]
        side: String,
        /// The recording, for the pelvis velocity (omit to leave it to the
        /// scenario).
        #[arg(long)]
        c3d: Option<PathBuf>,
        #[arg(long, value_delimiter = ',', default_value = "RASI,LASI,SACR")]
        pelvis_markers: Vec<String>,
        /// The values and rates at the event: `flight` (a least-squares
        /// quadratic through the 100 ms before it and at it, evaluated at
        /// it: for a contact, the flight's state, which the impact does not
        /// reach), `flight:MS` (another window) or `centred` (a line through
        /// the five frames around it: for an event within smooth motion).
        #[arg(long, default_value = "flight", value_parser = stance_sim::initial::RateEstimate::parse)]
        rates: stance_sim::initial::RateEstimate,
        /// sidestep or drop-landing.
        #[arg(long)]
        scenario: String,
        /// SEX,MASS_KG,HEIGHT_M.
        #[arg(long)]
        subject: String,
        /// The parameters (TOML), written atomically.
        #[arg(long)]
        out: PathBuf,
    },
    /// Inverse kinematics to the simulation model's own 12 coordinates: the
    /// subject's scaled leg fitted to each frame's markers (weighted least
    /// squares, warm-started), normalised to the standing trial. See the
    /// `ik` module.
    Ik {
        /// The trial's `markers` table (metres; usually filtered).
        markers: PathBuf,
        /// The standing (static) trial's `markers` table the subject model
        /// was calibrated on.
        #[arg(long)]
        static_markers: PathBuf,
        /// The `subject_model` table (stance-kinematics calibrate).
        #[arg(long)]
        subject_model: PathBuf,
        /// The `segment_parameters` table (stance-kinematics calibrate).
        #[arg(long)]
        segments: PathBuf,
        /// SEX,MASS_KG,HEIGHT_M.
        #[arg(long)]
        subject: String,
        /// The `model_coordinates` table.
        #[arg(long)]
        out: PathBuf,
        /// The `marker_errors` table (per marker and frame).
        #[arg(long)]
        out_errors: Option<PathBuf>,
    },
    /// Fit the typical sidestep strategy by simulated annealing (Corana et
    /// al. 1987 / Goffe et al. 1994) to the published ranges of the
    /// `sidestep` module, on a subject (default McLean et al. 2008's mean man), and
    /// write it as TOML — the files `data/scenarios/sidestep_typical_{male,female}.toml`
    /// are this command's output.
    TuneSidestep {
        /// SEX,MASS_KG,HEIGHT_M.
        #[arg(long, default_value = "M,81.9,1.847")]
        subject: String,
        /// Approach speed (m/s).
        #[arg(long, default_value_t = 5.0)]
        speed_m_s: f64,
        /// Start from this strategy (TOML; default the middle of the box).
        #[arg(long)]
        start: Option<PathBuf>,
        /// The budget: evaluations of the cost (5 simulations each).
        #[arg(long, default_value_t = 6000)]
        evaluations: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Starting temperature (cost units).
        #[arg(long, default_value_t = 20.0)]
        temperature: f64,
        /// The strategy (TOML), written atomically.
        #[arg(long)]
        out: PathBuf,
    },
    /// For each row of q, v, tau, a: forward dynamics (aba_a*), inverse
    /// dynamics (rnea_tau*) and the mass matrix (mass_i_j), in Pinocchio's
    /// joint order and conventions, gravity −9.81 m/s² along z.
    Dynamics {
        /// The model: .urdf or .toml.
        #[arg(long)]
        model: PathBuf,
        /// A URDF's root link on a free (6-DoF) joint, as Pinocchio's
        /// `root_joint=JointModelFreeFlyer()`.
        #[arg(long)]
        free_root: bool,
        /// Table with columns q0…, v0…, tau0…, a0….
        #[arg(long)]
        states: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
}

/// Units of each velocity coordinate's velocity, generalized force and
/// acceleration, by joint kind.
fn units(model: &Model) -> Vec<[&'static str; 3]> {
    let mut v = Vec::new();
    for j in &model.joints {
        match j.kind {
            JointKind::Revolute { .. } => v.push(["rad/s", "N m", "rad/s2"]),
            JointKind::Prismatic { .. } => v.push(["m/s", "N", "m/s2"]),
            JointKind::Free => {
                v.extend([["m/s", "N", "m/s2"]; 3]);
                v.extend([["rad/s", "N m", "rad/s2"]; 3]);
            }
        }
    }
    v
}

fn main() -> std::process::ExitCode {
    stance_table::cli::exit("stance-sim", real_main())
}

fn real_main() -> Result<()> {
    match Cli::parse().command {
        Cmd::Run { scenario, params, subject, out, out_muscles, out_peaks, peak_window_s, id } => run_scenario(
            &scenario,
            params,
            subject,
            &out,
            out_muscles.as_deref(),
            out_peaks.as_deref().map(|p| (p, peak_window_s)),
            id.as_deref(),
        ),
        Cmd::Dynamics { model, free_root, states, out } => dynamics(model, free_root, states, out),
        Cmd::TuneSidestep { subject, speed_m_s, start, evaluations, seed, temperature, out } => {
            tune_sidestep(&subject, speed_m_s, start.as_deref(), evaluations, seed, temperature, &out)
        }
        Cmd::Initial { coordinates, angles, events, event, side, c3d, pelvis_markers, rates, scenario, subject, out } => {
            let source = match (coordinates, angles) {
                (Some(c), _) => Source::Coordinates(c),
                (None, Some(a)) => Source::Angles { angles: a, c3d, pelvis_markers },
                (None, None) => bail!("give --coordinates (stance-sim ik) or --angles (stance-kinematics)"),
            };
            initial(&source, rates, &events, (&event, &side), &scenario, &subject, &out)
        }
        Cmd::Ik { markers, static_markers, subject_model, segments, subject, out, out_errors } => {
            ik(&markers, &static_markers, &subject_model, &segments, &subject, &out, out_errors.as_deref())
        }
        Cmd::Synth {
            scenario,
            subjects,
            trials,
            generator,
            multipliers,
            seed,
            marker_noise_mm,
            soft_tissue_mm,
            no_truth,
            no_wobbling_masses,
            plate_type,
            plate_delay_ms,
            marker_rate_hz,
            out,
        } => {
            let kind = match scenario.as_str() {
                "sidestep" => stance_sim::scenario::Kind::Sidestep,
                "drop-landing" => stance_sim::scenario::Kind::DropLanding,
                other => bail!("--scenario `{other}`: expected sidestep or drop-landing"),
            };
            let subjects = if generator.is_empty() { subjects.unwrap_or(12) } else { generator.len() };
            if subjects == 0 || subjects > 99 || trials == 0 || trials > 99 {
                bail!("--subjects {subjects} --trials {trials}: expected 1–99 of each");
            }
            if !(0.0..=20.0).contains(&marker_noise_mm) {
                bail!("--marker-noise-mm {marker_noise_mm}: expected 0–20 mm");
            }
            let mut opts = stance_synth::SynthOptions::new(kind, subjects, trials, seed);
            opts.multipliers = stance_sim::perturb::Multipliers::parse(&multipliers).map_err(|e| anyhow::anyhow!("--{e}"))?;
            for path in &generator {
                let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
                let params = stance_sim::scenario::Params::parse(&text, &path.display().to_string())?;
                opts.generators.push((path.display().to_string(), params));
            }
            opts.marker_noise_m = marker_noise_mm * 1e-3;
            opts.truth = !no_truth;
            opts.wobbling_masses = !no_wobbling_masses;
            if plate_type != 2 && plate_type != 4 {
                bail!("--plate-type {plate_type}: expected 2 or 4");
            }
            opts.plate_type = plate_type;
            if ![100.0, 125.0, 200.0, 250.0, 500.0, 1000.0].contains(&marker_rate_hz) {
                bail!("--marker-rate-hz {marker_rate_hz}: expected a divisor of the 1 kHz analog rate (100, 125, 200, 250, 500 or 1000)");
            }
            opts.marker_rate_hz = marker_rate_hz;
            if !(0.0..=50.0).contains(&soft_tissue_mm) {
                bail!("--soft-tissue-mm {soft_tissue_mm}: expected 0–50 mm");
            }
            opts.soft_tissue_m = soft_tissue_mm * 1e-3;
            if !(-50.0..=50.0).contains(&plate_delay_ms) {
                bail!("--plate-delay-ms {plate_delay_ms}: expected −50 to +50 ms");
            }
            opts.plate_delay_ms = plate_delay_ms;
            stance_synth::write_cohort(&out, &opts)?;
            eprintln!("stance-sim synth: {subjects} subjects × {trials} trials in {}", out.display());
            Ok(())
        }
    }
}

fn tune_sidestep(
    subject: &str,
    speed: f64,
    start: Option<&std::path::Path>,
    evaluations: usize,
    seed: u64,
    temperature: f64,
    out: &std::path::Path,
) -> Result<()> {
    use stance_sim::sidestep::{Strategy, targets, tune};
    let spec = parse_subject(subject)?;
    if !(4.0..=6.0).contains(&speed) {
        bail!("--speed-m-s {speed}: a sidestep approach of 4–6 m/s is expected");
    }
    if !(1..=1_000_000).contains(&evaluations) || !(temperature > 0.0 && temperature.is_finite()) {
        bail!("--evaluations {evaluations} (1–1000000), --temperature {temperature} (> 0)");
    }
    let start_flag = start.map_or(String::new(), |p| format!(" --start {}", p.display()));
    let start = match start {
        Some(p) => {
            Strategy::parse(&std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?, &p.display().to_string())?
        }
        None => Strategy::centre(),
    };
    let n = start.values.len();
    let settings = stance_sim::anneal::Settings {
        temperature,
        cooling: 0.7,
        cycles: 5,
        adjustments: 4,
        good_enough: 0.0,
        ..stance_sim::anneal::Settings::goffe(n, evaluations, seed)
    };
    let t0 = std::time::Instant::now();
    let tuned = tune(&spec, speed, &start, &settings)?;
    let f = &tuned.features;
    let mut header = format!(
        "The typical sidestep strategy (stance_sim::sidestep): written by\n  stance-sim tune-sidestep --subject {subject} --speed-m-s {speed} --evaluations {evaluations} --seed {seed} --temperature {temperature}{}\n\
         Simulated annealing: {} evaluations of the cost (5 simulations each), {} temperatures, cost {:.4} against the ranges narrowed by {} scales ({}).\nFeatures reached over 0-200 ms:\n",
        start_flag,
        tuned.outcome.evaluations,
        tuned.outcome.temperatures,
        tuned.outcome.value,
        stance_sim::sidestep::TUNING_MARGIN,
        if tuned.outcome.value == 0.0 {
            "every feature in its narrowed range, at the speed and under each trial variation"
        } else {
            "> 0: a feature outside its narrowed range at the speed, or outside its range under a trial variation"
        },
    );
    let targets = targets(&spec.sex);
    for (t, v) in targets.iter().zip(f.values()) {
        header += &format!("  {} = {v:.3}  (range {})\n", t.name, t.range());
    }
    stance_table::atomic::write_atomic(out, tuned.strategy.to_toml(&header).as_bytes())
        .with_context(|| format!("writing {}", out.display()))?;
    eprintln!(
        "stance-sim tune-sidestep: cost {:.4} after {} cost evaluations in {:.0} s -> {}{}",
        tuned.outcome.value,
        tuned.outcome.evaluations,
        t0.elapsed().as_secs_f64(),
        out.display(),
        if f.misses(&targets).is_empty() { String::new() } else { format!("; outside: {}", f.misses(&targets)) }
    );
    Ok(())
}

fn ik(
    markers: &std::path::Path,
    static_markers: &std::path::Path,
    subject_model: &std::path::Path,
    segments: &std::path::Path,
    subject: &str,
    out: &std::path::Path,
    out_errors: Option<&std::path::Path>,
) -> Result<()> {
    use stance_kinematics::model::{Trajectories, frame_times};
    let spec = parse_subject(subject)?;
    let model =
        stance_kinematics::subject::Subject::from_tables(&stance_table::read_table(subject_model)?, &stance_table::read_table(segments)?)?;
    let standing = stance_table::read_table(static_markers)?;
    let table = stance_table::read_table(markers)?;
    for (t, what) in [(&standing, "the standing trial"), (&table, "the trial")] {
        if t.table_name.as_deref() != Some("markers") {
            bail!("{}: is a `{}` table, expected `markers` ({what})", t.path.display(), t.table_name.as_deref().unwrap_or("foreign"));
        }
    }
    let (st_subject, st_trial) = (standing.str("subject")?.value(0).to_string(), standing.str("trial")?.value(0).to_string());
    if (st_subject.as_str(), st_trial.as_str()) != (model.subject.as_str(), model.static_trial.as_str()) {
        bail!(
            "{}: is {st_subject}'s `{st_trial}`, but {} was calibrated on {}'s `{}`",
            static_markers.display(),
            subject_model.display(),
            model.subject,
            model.static_trial
        );
    }
    let (subject_id, trial) = (table.str("subject")?.value(0).to_string(), table.str("trial")?.value(0).to_string());
    if subject_id != model.subject {
        bail!("{}: is {subject_id}'s trial, but {} is {}'s model", markers.display(), subject_model.display(), model.subject);
    }
    let st = Trajectories::from_table(&standing)?;
    let mm = stance_sim::ik::subject_marker_model(&model, spec.mass_kg, spec.height_m, &st, &static_markers.display().to_string())?;
    let t = Trajectories::from_table(&table)?;
    let times = frame_times(&table, &t)?;
    let solved = mm.solve(&t);
    let done = solved.iter().flatten().count();
    if done == 0 {
        bail!("{}: no frame has three pelvis markers and two on each leg segment of the model's markers", markers.display());
    }
    let params = serde_json::json!({
        "subject": {"sex": spec.sex, "mass_kg": spec.mass_kg, "height_m": spec.height_m},
        "markers": mm.markers.iter().map(|m| m.label.clone()).collect::<Vec<_>>(),
        "standing": "the model's zero joint coordinates (McLean et al. 2008's neutral standing pose)",
    });
    let synthetic = table.provenance.as_ref().is_some_and(|p| p.synthetic);
    let prov = Provenance::new("stance-sim ik", env!("CARGO_PKG_VERSION"), params)
        .synthetic(synthetic)
        .with_input(markers)?
        .with_input(static_markers)?
        .with_input(subject_model)?
        .with_input(segments)?;
    let batch = stance_sim::ik::coordinates_table(&subject_id, &trial, &times, &solved, &mm)?;
    if let Some(path) = out_errors {
        let errors = stance_sim::ik::errors_table(&subject_id, &trial, &times, &solved, &mm)?;
        stance_table::write_table(path, &stance_table::schema::MARKER_ERRORS, &errors, &prov)?;
    }
    stance_table::write_table(out, &stance_table::schema::MODEL_COORDINATES, &batch, &prov)?;
    eprintln!("stance-sim ik: {subject_id} {trial}: {done} of {} frames solved → {}", t.frames, out.display());
    Ok(())
}

/// Where `stance-sim initial` reads the posture.
enum Source {
    Coordinates(PathBuf),
    Angles { angles: PathBuf, c3d: Option<PathBuf>, pelvis_markers: Vec<String> },
}

fn initial(
    source: &Source,
    rates: stance_sim::initial::RateEstimate,
    events: &std::path::Path,
    (event, side): (&str, &str),
    scenario: &str,
    subject: &str,
    out: &std::path::Path,
) -> Result<()> {
    use stance_sim::initial::{InitialConditions, from_angles, from_coordinates, pelvis_velocity, to_toml};
    if scenario != "sidestep" && scenario != "drop-landing" {
        bail!("--scenario `{scenario}`: expected sidestep or drop-landing");
    }
    let spec = parse_subject(subject)?;
    let (sex, mass, height) = (spec.sex.as_str(), spec.mass_kg, spec.height_m);
    let ev = stance_table::read_table(events).with_context(|| format!("reading {}", events.display()))?;
    let (labels, times) = (ev.str("label")?, ev.f64("time_s")?);
    // The event of this leg (context Right/Left), else one without context.
    let context = match side {
        "R" => "Right",
        "L" => "Left",
        other => bail!("--side `{other}`: expected R or L"),
    };
    let contexts = ev.str("context").ok();
    let ctx = |r: usize| contexts.map_or("", |c| c.value(r));
    let rows: Vec<usize> = (0..ev.num_rows()).filter(|&r| labels.value(r) == event).collect();
    let row =
        rows.iter().copied().find(|&r| ctx(r).eq_ignore_ascii_case(context)).or_else(|| rows.iter().copied().find(|&r| ctx(r).is_empty()));
    let t = row.map(|r| times.value(r)).with_context(|| format!("{}: no `{event}` event of the {context} side", events.display()))?;
    let (ic, from) = match source {
        Source::Coordinates(path) => {
            if side != "R" {
                bail!("--side {side}: the model's coordinates are of the right leg (the simulation model's)");
            }
            let table = stance_table::read_table(path).with_context(|| format!("reading {}", path.display()))?;
            let (posture, velocity, pelvis) = from_coordinates(&table, &path.display().to_string(), t, rates)?;
            (InitialConditions { time_s: t, posture, velocity, pelvis }, path)
        }
        Source::Angles { angles, c3d, pelvis_markers } => {
            let table = stance_table::read_table(angles).with_context(|| format!("reading {}", angles.display()))?;
            let (posture, mut velocity) = from_angles(&table, &angles.display().to_string(), side, t, rates)?;
            if let Some(c) = c3d {
                let names: Vec<&str> = pelvis_markers.iter().map(String::as_str).collect();
                velocity.pelvis_m_s = Some(pelvis_velocity(c, &names, t, rates)?);
            }
            // At the event: the contact starts at time 0.
            let pelvis = stance_sim::scenario::PelvisSpec { clearance_mm: Some(0.0), ..Default::default() };
            (InitialConditions { time_s: t, posture, velocity, pelvis }, angles)
        }
    };
    let text = to_toml(&ic, scenario, &stance_sim::scenario::SubjectSpec::basic(sex, mass, height), &from.display().to_string());
    // What `run` would read back, and accept.
    let params = stance_sim::scenario::Params::parse(&text, &out.display().to_string())?;
    stance_sim::scenario::prepare(&params)
        .with_context(|| format!("the initial conditions at {t:.3} s are outside what stance-sim run accepts"))?;
    stance_table::atomic::write_atomic(out, text.as_bytes())?;
    eprintln!("stance-sim initial: {} at {t:.3} s → {}", event, out.display());
    Ok(())
}

/// `--subject SEX,MASS_KG,HEIGHT_M`.
fn parse_subject(s: &str) -> Result<stance_sim::scenario::SubjectSpec> {
    Ok(stance_sim::scenario::SubjectSpec::from_cli(s)?)
}

fn run_scenario(
    scenario: &str,
    params_path: Option<PathBuf>,
    subject: Option<String>,
    out: &std::path::Path,
    out_muscles: Option<&std::path::Path>,
    out_peaks: Option<(&std::path::Path, f64)>,
    id: Option<&str>,
) -> Result<()> {
    use stance_sim::scenario::{Kind, Params, run};
    if let Some((_, w)) = out_peaks
        && !(w.is_finite() && w > 0.0)
    {
        bail!("--peak-window-s {w}: expected a positive number of seconds");
    }
    let kind = match scenario {
        "sidestep" => Kind::Sidestep,
        "drop-landing" => Kind::DropLanding,
        other => bail!("--scenario `{other}`: expected sidestep or drop-landing"),
    };
    let mut params = match &params_path {
        Some(p) => {
            Params::parse(&std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?, &p.display().to_string())?
        }
        None => Params {
            scenario: kind,
            subject: None,
            trial: None,
            drop_height_m: None,
            speed_m_s: None,
            posture: Default::default(),
            velocity: Default::default(),
            pelvis: Default::default(),
            stimulation: Default::default(),
            default_stimulation: None,
            duration_s: None,
            step_s: None,
            integrator: None,
            tolerance: None,
            joint_limits: None,
            variability: None,
            physics: None,
            control: None,
        },
    };
    if params.scenario != kind {
        bail!("--scenario {scenario} but the parameters say {:?}", params.scenario);
    }
    if let Some(s) = subject {
        params.subject = Some(parse_subject(&s)?);
    }
    // A sidestep without parameters: the typical sidestep (5 m/s) on the subject.
    if params_path.is_none()
        && kind == Kind::Sidestep
        && let Some(spec) = params.subject.clone()
    {
        params = stance_sim::sidestep::Strategy::typical_for(&spec.sex).params(spec, 5.0);
    }
    let outcome = run(&params)?;
    let spec = params.subject.clone().expect("run checked it");
    let trial = params.trial.clone().unwrap_or_else(|| scenario.to_string());
    let subject_id = id.map_or_else(|| format!("{}_{}kg_{}m", spec.sex, spec.mass_kg, spec.height_m), str::to_string);
    let n = outcome.samples.len();
    let samples = &outcome.samples;
    let mut stance = TableBuilder::new(&stance_table::schema::SIM_STANCE, n);
    stance.text("subject", &subject_id)?.text("trial", &trial)?.floats("time_s", samples.iter().map(|s| Some(s.time_s)))?;
    let vectors: [(&str, &dyn Fn(&stance_sim::scenario::Sample) -> f64); 5] = [
        ("grf_x_n", &|s| s.grf.x),
        ("grf_y_n", &|s| s.grf.y),
        ("grf_z_n", &|s| s.grf.z),
        ("cop_x_m", &|s| s.cop.x),
        ("cop_y_m", &|s| s.cop.y),
    ];
    for (name, f) in vectors {
        stance.floats(name, samples.iter().map(|s| Some(f(s))))?;
    }
    const ANGLES: [&str; 9] = [
        "pelvis_somersault_deg",
        "pelvis_tilt_deg",
        "pelvis_twist_deg",
        "hip_flexion_deg",
        "hip_adduction_deg",
        "hip_rotation_deg",
        "knee_flexion_deg",
        "ankle_dorsiflexion_deg",
        "subtalar_inversion_deg",
    ];
    for (k, name) in ANGLES.iter().enumerate() {
        stance.floats(name, samples.iter().map(|s| Some(s.angles_deg[k])))?;
    }
    for (k, name) in
        ["anterior_drawer_n", "knee_extension_moment_nm", "knee_valgus_moment_nm", "knee_external_rotation_moment_nm"].iter().enumerate()
    {
        stance.floats(name, samples.iter().map(|s| Some(s.knee[k])))?;
    }
    stance.floats("anterior_drawer_quadriceps_n", samples.iter().map(|s| Some(s.knee_muscle_drawer[0])))?;
    stance.floats("anterior_drawer_hamstrings_n", samples.iter().map(|s| Some(s.knee_muscle_drawer[1])))?;
    stance.floats("anterior_drawer_total_n", samples.iter().map(|s| Some(stance_sim::peaks::total_drawer(s))))?;
    let batch = stance.finish()?;
    let prov_params = serde_json::json!({
        "scenario": scenario,
        "subject": {"sex": spec.sex, "mass_kg": spec.mass_kg, "height_m": spec.height_m, "thigh_m": spec.thigh_m, "shank_m": spec.shank_m, "foot_m": spec.foot_m, "wobbling_masses": spec.wobbling_masses.unwrap_or(true)},
        "velocity": format!("{:?}", params.velocity),
        "drop_height_m": params.drop_height_m, "speed_m_s": params.speed_m_s,
        "posture": format!("{:?}", params.posture), "stimulation": params.stimulation, "default_stimulation": params.default_stimulation,
        "duration_s": params.duration_s, "step_s": params.step_s,
        "integrator": match params.integrator.unwrap_or_default() {
            stance_body::system::Integrator::Euler => "linearly implicit Euler (stance_body::system::System::step_linearly_implicit)",
            stance_body::system::Integrator::Ros2 => "ROS2, second-order Rosenbrock (stance_body::system::System::step_rosenbrock2)",
        },
        "tolerance": params.tolerance,
        "model": if spec.wobbling_masses.unwrap_or(true) { "Gait2392 right leg scaled (stance_sim::subject), 31 muscles, 91 contacts, 2 wobbling masses" } else { "Gait2392 right leg scaled (stance_sim::subject), 31 muscles, 91 contacts, rigid segments (no wobbling masses)" },
    });
    let mut prov = Provenance::new("stance-sim run", env!("CARGO_PKG_VERSION"), prov_params).synthetic(true);
    if let Some(p) = &params_path {
        prov = prov.with_input(p)?;
    }
    stance_table::write_table(out, &stance_table::schema::SIM_STANCE, &batch, &prov)?;
    if let Some(path) = out_muscles {
        let nm = outcome.muscles.len();
        let rows = n * nm;
        let (mut muscle, mut group, mut time, mut force, mut act, mut exc) = (
            Vec::with_capacity(rows),
            Vec::with_capacity(rows),
            Vec::with_capacity(rows),
            Vec::with_capacity(rows),
            Vec::with_capacity(rows),
            Vec::with_capacity(rows),
        );
        for (k, (name, g)) in outcome.muscles.iter().enumerate() {
            for s in &outcome.samples {
                muscle.push(name.as_str());
                group.push(g.as_str());
                time.push(s.time_s);
                force.push(s.muscle_forces.get(k).copied());
                act.push(Some(s.activations[k]));
                exc.push(Some(s.excitations[k]));
            }
        }
        let mut table = TableBuilder::new(&stance_table::schema::SIM_MUSCLES, rows);
        table.text("subject", &subject_id)?.text("trial", &trial)?.texts("muscle", &muscle)?.texts("group", &group)?;
        table
            .floats("time_s", time.into_iter().map(Some))?
            .floats("force_n", force)?
            .floats("activation", act)?
            .floats("excitation", exc)?;
        let batch = table.finish()?;
        stance_table::write_table(path, &stance_table::schema::SIM_MUSCLES, &batch, &prov)?;
    }
    if let Some((path, window)) = out_peaks {
        let p = stance_sim::peaks::knee_peaks(samples, window).with_context(|| {
            format!(
                "--peak-window-s {window}: the simulation has no sample before it (it starts at {:.3} s)",
                samples.first().map_or(0.0, |s| s.time_s)
            )
        })?;
        let mut table = TableBuilder::new(&stance_table::schema::KNEE_LOAD_PEAKS, 1);
        let simulation = params
            .trial
            .clone()
            .or_else(|| params_path.as_ref().and_then(|p| p.file_stem()).map(|n| n.to_string_lossy().into_owned()))
            .unwrap_or_else(|| scenario.to_string());
        table.text("subject", &subject_id)?.text("simulation", &simulation)?;
        for (name, v) in [
            ("window_s", p.window_s),
            ("peak_anterior_drawer_n", p.anterior_drawer_n),
            ("peak_extension_moment_nm", p.extension_nm),
            ("peak_flexion_moment_nm", p.flexion_nm),
            ("peak_valgus_moment_nm", p.valgus_nm),
            ("peak_varus_moment_nm", p.varus_nm),
            ("peak_external_rotation_moment_nm", p.external_rotation_nm),
            ("peak_internal_rotation_moment_nm", p.internal_rotation_nm),
        ] {
            table.floats(name, [Some(v)])?;
        }
        let batch = table.finish()?;
        stance_table::write_table(path, &stance_table::schema::KNEE_LOAD_PEAKS, &batch, &prov)?;
    }
    Ok(())
}

fn dynamics(model_path: PathBuf, free_root: bool, states: PathBuf, out: PathBuf) -> Result<()> {
    let model = stance_body::toml_model::load(&model_path, if free_root { Root::Free } else { Root::Fixed })?;
    let table = read_table(&states)?;
    let name = states.display().to_string();
    let col = |prefix: &str, k: usize| -> Result<&Float64Array> {
        let c = format!("{prefix}{k}");
        table.f64(&c).with_context(|| {
            format!(
                "{name}: the model has nq = {}, nv = {}: expected columns q0…q{}, v0…, tau0…, a0…v{}",
                model.nq,
                model.nv,
                model.nq - 1,
                model.nv - 1
            )
        })
    };
    let (mut qc, mut vc, mut tc, mut ac) = (vec![], vec![], vec![], vec![]);
    for k in 0..model.nq {
        qc.push(col("q", k)?);
    }
    for k in 0..model.nv {
        vc.push(col("v", k)?);
        tc.push(col("tau", k)?);
        ac.push(col("a", k)?);
    }
    if table.batch.column_by_name(&format!("q{}", model.nq)).is_some() {
        bail!("{name}: has a column q{} but the model has nq = {}: is it the right model (or --free-root)?", model.nq, model.nq);
    }
    let rows = table.num_rows();
    let mut data = Data::new(&model);
    let nv = model.nv;
    let mut aba_out = vec![Vec::with_capacity(rows); nv];
    let mut rnea_out = vec![Vec::with_capacity(rows); nv];
    let mut mass_out = vec![Vec::with_capacity(rows); nv * nv];
    let get = |cols: &[&Float64Array], r: usize, what: &str| -> Result<Vec<f64>> {
        cols.iter()
            .enumerate()
            .map(|(k, c)| {
                if c.is_null(r) || !c.value(r).is_finite() {
                    bail!("{name}: row {r}: {what}{k} is missing or not finite")
                } else {
                    Ok(c.value(r))
                }
            })
            .collect()
    };
    for r in 0..rows {
        let (q, v, tau, a) = (get(&qc, r, "q")?, get(&vc, r, "v")?, get(&tc, r, "tau")?, get(&ac, r, "a")?);
        for j in &model.joints {
            if j.kind == JointKind::Free {
                let n: f64 = q[j.idx_q + 3..j.idx_q + 7].iter().map(|x| x * x).sum::<f64>().sqrt();
                if (n - 1.0).abs() > 1e-6 {
                    bail!(
                        "{name}: row {r}: the quaternion of joint `{}` (q{}–q{}) has norm {n}, expected 1",
                        j.name,
                        j.idx_q + 3,
                        j.idx_q + 6
                    );
                }
            }
        }
        aba(&model, &mut data, &q, &v, &tau, None);
        for k in 0..nv {
            aba_out[k].push(data.ddq[k]);
        }
        rnea(&model, &mut data, &q, &v, &a, None);
        for k in 0..nv {
            rnea_out[k].push(data.tau[k]);
        }
        crba(&model, &mut data, &q);
        for i in 0..nv {
            for j in 0..nv {
                mass_out[i * nv + j].push(data.mass[(i, j)]);
            }
        }
    }
    let vu = units(&model);
    let meta = |unit: &str, role: &str| -> HashMap<String, String> {
        [("unit".to_string(), unit.to_string()), ("role".to_string(), role.to_string())].into_iter().collect()
    };
    let mut fields: Vec<Field> = table.batch.schema().fields().iter().map(|f| f.as_ref().clone()).collect();
    let mut columns: Vec<ArrayRef> = table.batch.columns().to_vec();
    for k in 0..nv {
        fields.push(Field::new(format!("aba_a{k}"), DataType::Float64, false).with_metadata(meta(vu[k][2], "value")));
        columns.push(Arc::new(Float64Array::from(std::mem::take(&mut aba_out[k]))));
    }
    for k in 0..nv {
        fields.push(Field::new(format!("rnea_tau{k}"), DataType::Float64, false).with_metadata(meta(vu[k][1], "value")));
        columns.push(Arc::new(Float64Array::from(std::mem::take(&mut rnea_out[k]))));
    }
    for i in 0..nv {
        for j in 0..nv {
            fields.push(
                Field::new(format!("mass_{i}_{j}"), DataType::Float64, false)
                    .with_metadata(meta("SI (kg, kg m, kg m2 by joint kinds)", "value")),
            );
            columns.push(Arc::new(Float64Array::from(std::mem::take(&mut mass_out[i * nv + j]))));
        }
    }
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), columns)?;
    let params = serde_json::json!({"model": model_path.display().to_string(), "free_root": free_root, "nq": model.nq, "nv": model.nv, "joints": model.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>(), "gravity": [model.gravity.x, model.gravity.y, model.gravity.z]});
    let prov = Provenance::new("stance-sim dynamics", env!("CARGO_PKG_VERSION"), params).with_input(&states)?.with_input(&model_path)?;
    write_named(&out, "sim_dynamics", &batch, &prov)?;
    Ok(())
}
