//! `stance-diagnose`: the command-line shell around [`stance_diagnose`].

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};
use clap::Parser;
use stance_calibrate::targets::{Reading, STEP_S, TrialCurves, TrialPaths};
use stance_diagnose::cluster::{Inference, Settings};
use stance_diagnose::folds::cross_validate;
use stance_diagnose::locate::{Located, channels, locate};
use stance_sim::scenario::{Kind, Params};
use stance_table::{Provenance, TableBuilder};

#[derive(Parser)]
#[command(
    name = "stance-diagnose",
    version,
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    about = "Where a subject's simulation and recordings differ beyond trial-to-trial variation: the base model cross-validated over the trials, held-out residuals per channel, located windows (a cluster permutation test, family-wise error over all channels)"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Cmd>,
    /// The front door: a cohort manifest (subject, trial, file, sex,
    /// mass_kg, height_m, age_y, kind = static|dynamic, static, optionally
    /// leg = right|left; files relative to it). The subject's recordings
    /// go through the measured chain (import, marker filter, subject
    /// model, the model's coordinates, initial conditions) into
    /// OUT/chain/, then the diagnosis; a rerun reuses what is up to date.
    #[arg(long, requires_all = ["subject", "marker_set", "scenario"], conflicts_with_all = ["coordinates", "forces", "events"])]
    manifest: Option<PathBuf>,
    /// The manifest's subject to diagnose.
    #[arg(long)]
    subject: Option<String>,
    /// The marker set (TOML) of the recordings (e.g. data/markersets/).
    #[arg(long)]
    marker_set: Option<PathBuf>,
    /// The markers' low-pass cut-off in the front door's chain (Hz; zero
    /// lag, as the study pipelines').
    #[arg(long, default_value_t = 20.0)]
    cutoff_hz: f64,
    /// `model_coordinates` tables of the subject's trials (stance-sim ik).
    #[arg(long, required_unless_present = "manifest", num_args = 1..)]
    coordinates: Vec<PathBuf>,
    /// `forces` tables of the same trials (stance-import's, unfiltered).
    #[arg(long, required_unless_present = "manifest", num_args = 1..)]
    forces: Vec<PathBuf>,
    /// `events` tables of the same trials (stance-import's).
    #[arg(long, required_unless_present = "manifest", num_args = 1..)]
    events: Vec<PathBuf>,
    /// Low-pass the rotations from heel strike on only (Hz), recordings and
    /// simulations alike, for --coordinates from unfiltered markers (as
    /// stance-calibrate targets' --stance-lowpass). The front door's chain
    /// solves the unfiltered markers and filters so at --cutoff-hz.
    #[arg(long, conflicts_with = "manifest")]
    stance_lowpass: Option<f64>,
    /// Each trial's initial values and rates at heel strike: `flight` (a
    /// least-squares quadratic through the 100 ms before it and at it),
    /// `flight:MS` or `centred` (a line through the five frames around it),
    /// as stance-calibrate targets'.
    #[arg(long, default_value = "flight", value_parser = stance_sim::initial::RateEstimate::parse)]
    rates: stance_sim::initial::RateEstimate,
    /// Where each trial's initial conditions are taken: `force-on` (heel
    /// strike, the default) or `onset` (the contact's onset before it, the
    /// plate's rise extrapolated back into the flight; docs/measured.md
    /// has what it changes), as stance-calibrate targets'.
    #[arg(long, default_value = "force-on", value_parser = stance_calibrate::targets::InitialAt::parse)]
    initial_at: stance_calibrate::targets::InitialAt,
    /// The model the user believes: `default` (the initial parameters as
    /// they are: the study model with its wobbling masses), `rigid` (the
    /// same without wobbling masses: the model inverse dynamics assumes),
    /// or a parameter file (e.g. a calibrated model: its subject, model
    /// options and stimulation; its initial conditions are replaced by
    /// each fold's).
    #[arg(long, default_value = "default")]
    base: String,
    /// The starting parameters (stance-calibrate targets' --out-initial);
    /// needed for `--base default` and `rigid` (the front door makes them).
    #[arg(long)]
    initial: Option<PathBuf>,
    /// sidestep or drop-landing (checked against the parameters).
    #[arg(long)]
    scenario: Option<String>,
    /// The landing plate: `auto` (each trial's: the plate with a Force On
    /// whose vertical force peaks highest) or its number (from 1).
    #[arg(long, default_value = "auto", value_parser = stance_calibrate::targets::parse_plate)]
    plate: i64,
    /// The largest RMS marker error of a trial's inverse kinematics (m;
    /// as stance-calibrate's).
    #[arg(long, default_value_t = stance_calibrate::targets::MAX_MARKER_ERROR_M)]
    max_marker_error_m: f64,
    /// Cross-validation folds over the trials.
    #[arg(long, default_value_t = 4)]
    folds: usize,
    /// Objective evaluations of each fold's recalibration (0: the base's
    /// stimulation as it is).
    #[arg(long, default_value_t = 3000)]
    evaluations: usize,
    /// Annealing chains per fold (run in parallel).
    #[arg(long, default_value_t = 2)]
    chains: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The family-wise error rate of the located windows.
    #[arg(long, default_value_t = 0.05)]
    alpha: f64,
    /// height (the largest |T| over all channels and samples: max-T) or
    /// mass (cluster mass at a cluster-forming threshold).
    #[arg(long, default_value = "height")]
    inference: String,
    /// `--inference mass`: the cluster-forming threshold on |T| (default:
    /// Student's t two-sided 5 % critical value with n − 1 df).
    #[arg(long)]
    threshold: Option<f64>,
    /// Random sign flips when there are more than 14 trials (every flip is
    /// enumerated up to 14; the candidates' paired test enumerates up to
    /// 16 trials).
    #[arg(long, default_value_t = 10_000)]
    permutations: usize,
    /// The candidate physics to fit: all, none, or names (comma-separated).
    #[arg(long, default_value = "all")]
    candidates: String,
    /// eq. 1 evaluations of each candidate's parameters in each fold (a
    /// scan and a Nelder–Mead search; the search after the refit has half).
    #[arg(long, default_value_t = 120)]
    candidate_evaluations: usize,
    /// Annealing evaluations of the stimulation refitted with each
    /// candidate (and with the base, which the candidates are scored
    /// against) in each fold; 0: the fold's calibrated stimulation held.
    #[arg(long, default_value_t = 600)]
    refit_evaluations: usize,
    /// How far (a share of the base's held-out error on the windows) the
    /// best candidate must beat the runner-up to be accepted.
    #[arg(long, default_value_t = 0.10)]
    margin: f64,
    /// The least improvement of the held-out error on the located windows
    /// (a share of the base's) a candidate must make to be accepted.
    #[arg(long, default_value_t = 0.10)]
    min_improvement: f64,
    /// The largest growth of any channel's held-out error an accepted
    /// candidate may cause (0.05: 5 %).
    #[arg(long, default_value_t = 0.05)]
    worse: f64,
    /// How a channel's growth is judged: `paired` (more than --worse and
    /// significantly so over the trials, Holm across the channels) or
    /// `point` (more than --worse, a point estimate).
    #[arg(long, default_value = "paired")]
    worse_rule: String,
    /// The output folder: diagnosis.json, model.toml, residuals.parquet,
    /// curves.parquet, windows.parquet, candidates.parquet, heldout.parquet.
    #[arg(long, required = true)]
    out: Option<PathBuf>,
}

#[derive(clap::Subcommand)]
enum Cmd {
    /// A cohort's diagnoses per channel: in how many subjects a window was
    /// located, how many windows, which way, when and how large.
    Summary {
        /// `diagnosis_curves` tables, one per subject diagnosed (the
        /// subjects and channels).
        #[arg(long, required = true, num_args = 1..)]
        curves: Vec<PathBuf>,
        /// `diagnosis_windows` tables.
        #[arg(long, num_args = 1..)]
        windows: Vec<PathBuf>,
        /// The summary (diagnosis_summary).
        #[arg(long)]
        out: PathBuf,
    },
    /// How large a hidden effect is (the benchmark on concealed effects):
    /// the same trial draws recorded with the effect (--manifest) and
    /// without it (--versus), each through the front door's chain; the
    /// paired size S (the largest shift of a channel's mean curve over the
    /// floored between-trial SD) and whether the summary metrics conceal
    /// it (each within 1 SD).
    Size {
        /// The manifest of the recordings with the effect.
        #[arg(long)]
        manifest: PathBuf,
        /// The manifest of the same draws without it.
        #[arg(long)]
        versus: PathBuf,
        #[arg(long)]
        subject: String,
        #[arg(long)]
        marker_set: PathBuf,
        #[arg(long)]
        scenario: String,
        #[arg(long, default_value = "auto", value_parser = stance_calibrate::targets::parse_plate)]
        plate: i64,
        #[arg(long, default_value_t = 20.0)]
        cutoff_hz: f64,
        #[arg(long, default_value_t = stance_calibrate::targets::MAX_MARKER_ERROR_M)]
        max_marker_error_m: f64,
        /// The body mass the force floor is taken of (kg; default the
        /// manifest's).
        #[arg(long)]
        mass_kg: Option<f64>,
        /// The output folder: size.json, and the two chains (on/, off/).
        #[arg(long)]
        out: PathBuf,
    },
    /// Score the benchmark on concealed effects: each case of --cases whose
    /// WORK/CASE/diagnosis/diagnosis.json exists (and size/size.json),
    /// the rates per set and kind with Wilson's 95 % intervals, the
    /// confusion matrix, the error removed and the parameters recovered.
    Score {
        /// The cases (stages/diagnose/benchmark/cases.csv).
        #[arg(long)]
        cases: PathBuf,
        /// The benchmark's work folder (one folder per case).
        #[arg(long)]
        work: PathBuf,
        /// The score (JSON).
        #[arg(long)]
        out: PathBuf,
    },
}

fn main() -> std::process::ExitCode {
    stance_table::cli::exit("stance-diagnose", real_main())
}

fn read_params(path: &Path) -> Result<Params> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(Params::parse(&text, &path.display().to_string())?)
}

/// The base model's parameters, and how the JSON names it.
fn base_params(cli: &Cli) -> Result<(Params, String)> {
    let mut p = match cli.base.as_str() {
        "default" | "rigid" => {
            let initial = cli
                .initial
                .as_ref()
                .with_context(|| format!("--base {} needs --initial (stance-calibrate targets' --out-initial)", cli.base))?;
            let mut p = read_params(initial)?;
            if cli.base == "rigid" {
                p.subject.as_mut().with_context(|| format!("{}: has no subject", initial.display()))?.wobbling_masses = Some(false);
            }
            p
        }
        file => read_params(Path::new(file)).with_context(|| format!("--base {file}: expected default, rigid or a parameter file"))?,
    };
    if p.control.is_some() {
        bail!(
            "--base {}: the parameters have a `control` section: the diagnosed model is muscle-driven (McLean et al. 2008); remove it",
            cli.base
        );
    }
    // A calibrated model stops at the ends of its joints' ranges.
    p.joint_limits = Some(true);
    if let Some(s) = &cli.scenario {
        let want = match s.as_str() {
            "sidestep" => Kind::Sidestep,
            "drop-landing" => Kind::DropLanding,
            other => bail!("--scenario `{other}`: expected sidestep or drop-landing"),
        };
        if p.scenario != want {
            bail!("--scenario {s}: the base parameters are of the other scenario");
        }
    }
    let scenario = match p.scenario {
        Kind::Sidestep => "sidestep",
        Kind::DropLanding => "drop-landing",
    };
    Ok((p, scenario.to_string()))
}

/// `--manifest`: the measured chain of the subject's recordings into
/// `OUT/chain/`, its tables and initial conditions then read as if named.
fn front_door(cli: &mut Cli, manifest: &Path, out_dir: &Path) -> Result<PathBuf> {
    let subject = cli.subject.clone().context("--manifest needs --subject")?;
    let mut options = stance_diagnose::chain::ChainOptions::new(
        cli.marker_set.clone().context("--manifest needs --marker-set")?,
        cli.scenario.clone().context("--manifest needs --scenario")?,
        cli.plate,
        cli.cutoff_hz,
        cli.max_marker_error_m,
    );
    options.initial_at = cli.initial_at;
    let chain = stance_diagnose::chain::run_chain(manifest, &subject, &options, &out_dir.join("chain"))?;
    eprintln!("stance-diagnose: {subject}: {} dynamic trials ({})", chain.trials.len(), chain.trials.join(", "));
    cli.coordinates = chain.coordinates;
    cli.stance_lowpass = Some(options.cutoff_hz);
    cli.forces = chain.forces;
    cli.events = chain.events;
    if cli.initial.is_none() {
        cli.initial = Some(chain.initial);
    }
    Ok(chain.pipeline)
}

fn real_main() -> Result<()> {
    let mut cli = Cli::parse();
    match &cli.command {
        Some(Cmd::Summary { curves, windows, out }) => return summary(curves, windows, out),
        Some(Cmd::Size { manifest, versus, subject, marker_set, scenario, plate, cutoff_hz, max_marker_error_m, mass_kg, out }) => {
            let options =
                stance_diagnose::chain::ChainOptions::new(marker_set.clone(), scenario.clone(), *plate, *cutoff_hz, *max_marker_error_m);
            return size(manifest, versus, subject, &options, *mass_kg, out);
        }
        Some(Cmd::Score { cases, work, out }) => return score(cases, work, out),
        None => {}
    }
    let out_dir = cli.out.clone().context("--out is required")?;
    if !(cli.alpha > 0.0 && cli.alpha < 1.0) {
        bail!("--alpha {}: expected a probability between 0 and 1", cli.alpha);
    }
    let inference = Inference::parse(&cli.inference).map_err(|e| anyhow::anyhow!("--inference {e}"))?;
    let candidates = stance_diagnose::candidates::select(&cli.candidates).map_err(anyhow::Error::msg)?;
    if !(cli.margin >= 0.0 && cli.margin < 1.0) || !(cli.worse >= 0.0 && cli.worse.is_finite()) {
        bail!("--margin {} and --worse {}: expected a margin in [0, 1) and a non-negative growth", cli.margin, cli.worse);
    }
    let worse_rule = stance_diagnose::accept::WorseRule::parse(&cli.worse_rule)
        .with_context(|| format!("--worse-rule `{}`: expected paired or point", cli.worse_rule))?;
    let accept_settings = stance_diagnose::accept::Settings {
        alpha: cli.alpha,
        worse: cli.worse,
        worse_rule,
        margin: cli.margin,
        min_improvement: cli.min_improvement,
        permutations: cli.permutations,
        seed: cli.seed,
    };
    // The front door's chain (seconds to minutes) once the options are known good.
    let chain = match cli.manifest.clone() {
        Some(manifest) => Some(front_door(&mut cli, &manifest, &out_dir)?),
        None => None,
    };
    let (base, scenario) = base_params(&cli)?;
    let mass = base.subject.as_ref().map(|s| s.mass_kg).context("the base parameters have no subject")?;
    let paths = TrialPaths { coordinates: &cli.coordinates, forces: &cli.forces, events: &cli.events };
    let reading = Reading {
        plate: cli.plate,
        max_marker_error_m: cli.max_marker_error_m,
        rates: cli.rates,
        lowpass_hz: cli.stance_lowpass,
        initial_at: cli.initial_at,
    };
    let (curves, synthetic) = stance_calibrate::targets::read_trials(&paths, &reading)?;
    let subject = curves.first().map(|c| c.subject.clone()).context("no trials")?;
    stance_diagnose::folds::check(curves.len(), cli.folds)?;
    let budget = stance_calibrate::fit::Budget::new(cli.evaluations, cli.chains.max(1), cli.seed);
    let with_full = !candidates.is_empty();
    let total = cli.evaluations / cli.chains.max(1) * cli.chains.max(1) * (cli.folds + usize::from(with_full)) + curves.len();
    eprintln!("stance-diagnose: {subject}: {} trials, {} folds, {} evaluations per fold …", curves.len(), cli.folds, cli.evaluations);
    let began = std::time::Instant::now();
    let (done, finished) = (AtomicUsize::new(0), AtomicBool::new(false));
    let cv = std::thread::scope(|scope| {
        scope.spawn(|| stance_table::progress::watch("stance-diagnose", "evaluations and predictions", &done, &finished, total));
        let cv = cross_validate(&curves, &base, cli.folds, &budget, with_full, &done);
        finished.store(true, Ordering::Relaxed);
        cv
    })
    .with_context(|| format!("{subject}: cross-validating the base model"))?;
    for h in &cv.heldout {
        if let Err(why) = &h.simulated {
            eprintln!(
                "stance-diagnose: {subject} {}: the held-out prediction diverged ({why}); the trial is left out of the test",
                h.trial
            );
        }
    }
    // The tested trials: those whose prediction ran.
    let by_name = |t: &str| curves.iter().find(|c| c.trial == t).expect("held-out trials are the subject's");
    let tested: Vec<(&TrialCurves, &[[f64; 12]])> =
        cv.heldout.iter().filter_map(|h| h.simulated.as_ref().ok().map(|s| (by_name(&h.trial), s.as_slice()))).collect();
    if tested.len() < 3 {
        bail!("{subject}: {} held-out prediction(s) ran: the test needs at least 3 (the others diverged)", tested.len());
    }
    let recorded: Vec<&[[f64; 12]]> = tested.iter().map(|(c, _)| c.values.as_slice()).collect();
    let simulated: Vec<&[[f64; 12]]> = tested.iter().map(|(_, s)| *s).collect();
    let settings = Settings {
        inference,
        alpha: cli.alpha,
        threshold: cli.threshold,
        permutations: cli.permutations,
        seed: cli.seed,
        ..Settings::default()
    };
    let located = locate(&recorded, &simulated, channels(mass), &settings).map_err(anyhow::Error::msg)?;
    // What this many trials can find (a cluster-mass test's critical value
    // is a mass, not a |T|: no detectable effect is stated for it).
    let critical = if located.test.p_min > cli.alpha || inference != Inference::Height { f64::INFINITY } else { located.test.threshold };
    let power =
        stance_diagnose::power::Power::new(tested.len(), cli.alpha, (located.test.p_min, critical), candidates.len(), cli.permutations);
    if !power.locatable() || (!candidates.is_empty() && !power.acceptable()) {
        eprintln!("stance-diagnose: {subject}: {}", power.statement());
    }
    let explained = if candidates.is_empty() {
        None
    } else {
        let tested_curves: Vec<&TrialCurves> = tested.iter().map(|(c, _)| *c).collect();
        let with_base: Vec<stance_diagnose::candidates::Candidate> =
            std::iter::once(stance_diagnose::extend::base_candidate()).chain(candidates.iter().cloned()).collect();
        let refit = cli.refit_evaluations / cli.chains.max(1) * cli.chains.max(1);
        let total = with_base.len() * (cli.folds + 1) * (cli.candidate_evaluations * 3 / 2 + refit) + with_base.len() * tested.len();
        let windows: Vec<(usize, usize, usize)> = located.windows.iter().map(|w| (w.channel, w.start, w.end)).collect();
        let budgets = stance_diagnose::extend::Budgets {
            weights: stance_diagnose::extend::window_weights(&windows).map(std::sync::Arc::new),
            search: cli.candidate_evaluations,
            refit: cli.refit_evaluations,
            chains: cli.chains,
            seed: cli.seed,
        };
        eprintln!("stance-diagnose: {subject}: fitting {} candidate(s) in {} folds and on every trial …", candidates.len(), cli.folds);
        let (done, finished) = (AtomicUsize::new(0), AtomicBool::new(false));
        let modelled = std::thread::scope(|scope| {
            scope.spawn(|| stance_table::progress::watch("stance-diagnose", "candidate evaluations", &done, &finished, total));
            let m = stance_diagnose::extend::model_candidates(&with_base, &cv, &tested_curves, &budgets, &done);
            finished.store(true, Ordering::Relaxed);
            m
        })
        .with_context(|| format!("{subject}: fitting the candidates"))?;
        let mut modelled = modelled;
        let base = modelled.remove(0);
        Some(stance_diagnose::explain::explain(base, modelled, &located, &recorded, &accept_settings))
    };
    let names: Vec<String> = tested.iter().map(|(c, _)| c.trial.clone()).collect();
    let folds_of: Vec<usize> = names.iter().map(|n| cv.heldout.iter().find(|h| &h.trial == n).map_or(0, |h| h.fold + 1)).collect();

    let params = serde_json::json!({
        "base": cli.base,
        "folds": cli.folds,
        "evaluations": cli.evaluations,
        "chains": cli.chains,
        "seed": cli.seed,
        "alpha": cli.alpha,
        "inference": inference.name(),
        "threshold": located.test.threshold,
        "permutations": located.test.permutations,
        "plate": stance_calibrate::targets::plate_json(cli.plate),
        "initial_rates": cli.rates.label(),
        "stance_lowpass_hz": cli.stance_lowpass,
        "candidates": candidates.iter().map(|c| c.name).collect::<Vec<_>>(),
        "candidate_evaluations": cli.candidate_evaluations,
        "refit_evaluations": cli.refit_evaluations,
        "margin": cli.margin,
        "min_improvement": cli.min_improvement,
        "worse": cli.worse,
        "worse_rule": worse_rule.name(),
    });
    let mut prov = Provenance::new("stance-diagnose", env!("CARGO_PKG_VERSION"), params).synthetic(synthetic);
    let paths = TrialPaths { coordinates: &cli.coordinates, forces: &cli.forces, events: &cli.events };
    for p in paths.all().chain(cli.initial.iter()) {
        prov = prov.with_input(p)?;
    }
    if !matches!(cli.base.as_str(), "default" | "rigid") {
        prov = prov.with_input(Path::new(&cli.base))?;
    }
    std::fs::create_dir_all(&out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let (model_toml, effects) = match (&cv.full, &explained) {
        (Some(full), Some(e)) => extended_model(&subject, &cli.base, full, e)?,
        _ => (None, serde_json::Value::Null),
    };
    let model_path = out_dir.join("model.toml");
    let mut json = stance_diagnose::diagnosis::to_json(&stance_diagnose::diagnosis::Context {
        subject: &subject,
        scenario: &scenario,
        base: &cli.base,
        cv: &cv,
        located: &located,
        tested: &names,
        explained: explained.as_ref(),
        effects,
        model: model_toml.as_ref().map(|_| "model.toml"),
        settings: &accept_settings,
    });
    json["power"] = power.to_json();
    if let Some(pipeline) = &chain {
        json["chain"] = serde_json::json!(pipeline.display().to_string());
    }
    let tables = [
        (
            "residuals.parquet",
            &stance_table::schema::DIAGNOSIS_RESIDUALS,
            residuals_batch(&subject, &names, &folds_of, &recorded, &located)?,
        ),
        ("curves.parquet", &stance_table::schema::DIAGNOSIS_CURVES, curves_batch(&subject, &located)?),
        ("windows.parquet", &stance_table::schema::DIAGNOSIS_WINDOWS, windows_batch(&subject, &located)?),
    ];
    for (name, schema, batch) in &tables {
        stance_table::write_table(&out_dir.join(name), schema, batch, &prov)?;
    }
    if let Some(e) = &explained {
        let batch = candidates_batch(&subject, e, &cv)?;
        stance_table::write_table(&out_dir.join("candidates.parquet"), &stance_table::schema::DIAGNOSIS_CANDIDATES, &batch, &prov)?;
        let batch = heldout_batch(&subject, e, &names, &folds_of, &located)?;
        stance_table::write_table(&out_dir.join("heldout.parquet"), &stance_table::schema::DIAGNOSIS_HELDOUT, &batch, &prov)?;
    }
    if let Some(text) = &model_toml {
        stance_table::atomic::write_atomic(&model_path, text.as_bytes())?;
    }
    stance_table::atomic::write_atomic(&out_dir.join("diagnosis.json"), format!("{}\n", serde_json::to_string_pretty(&json)?).as_bytes())?;
    eprintln!(
        "stance-diagnose: {subject}: {} window(s) located (P ≤ {}, smallest attainable P {:.4}) in {:.1} s → {}",
        located.windows.len(),
        cli.alpha,
        located.test.p_min,
        began.elapsed().as_secs_f64(),
        out_dir.display()
    );
    if let Some(e) = &explained {
        for (i, m) in e.modelled.iter().enumerate() {
            let s = &e.scores[i];
            eprintln!(
                "  candidate {}: held-out error on the windows {:.3} → {:.3} SD ({:+.1} %), overall {:+.1} %, P = {:.4} (Holm {:.4}): {}",
                m.candidate.name,
                s.rms_base,
                s.rms_model,
                -100.0 * s.improvement,
                -100.0 * s.improvement_overall,
                s.p,
                e.verdict.p_holm[i],
                e.verdict.why[i]
            );
            // The estimates (every trial; the folds' range) and the worst channel.
            let estimates: Vec<String> = m
                .candidate
                .parameters
                .iter()
                .enumerate()
                .map(|(j, q)| {
                    let folds = m.folds.iter().map(|f| f.values[j]);
                    let (lo, hi) = folds.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
                    let all = m.full.as_ref().map_or(f64::NAN, |f| f.values[j]);
                    format!("{} {all:.3} (folds {lo:.3}–{hi:.3}) {}", q.name, q.unit)
                })
                .collect();
            let (worst, ratio) = s.worst_channel();
            eprintln!("    {}; worst channel {} {:+.1} %", estimates.join(", "), located.channels[worst].name, 100.0 * (ratio - 1.0));
        }
    }
    for (wi, w) in located.windows.iter().enumerate() {
        let ch = &located.channels[w.channel];
        let by = explained.as_ref().and_then(|e| e.explained_by[wi].map(|a| e.modelled[a].candidate.name)).unwrap_or("unexplained");
        eprintln!(
            "  {} {:.0}–{:.0} ms: simulation {} by {:.2} SD ({:.3} {}) at {:.0} ms, P = {:.4}; {by}",
            ch.name,
            w.t_start_s() * 1e3,
            w.t_end_s() * 1e3,
            w.direction(),
            w.peak_sd.abs(),
            w.peak_physical,
            ch.unit,
            w.peak as f64 * STEP_S * 1e3,
            w.p
        );
    }
    Ok(())
}

fn residuals_batch(
    subject: &str,
    names: &[String],
    folds: &[usize],
    recorded: &[&[[f64; 12]]],
    l: &Located,
) -> Result<arrow_array::RecordBatch> {
    let samples = l.curves.first().map_or(0, |c| c.recorded_mean.len());
    let mut cols: (Vec<&str>, Vec<&str>, Vec<&str>, Vec<i64>, Vec<i64>, Vec<f64>) = Default::default();
    let mut vals: (Vec<Option<f64>>, Vec<Option<f64>>, Vec<Option<f64>>, Vec<Option<f64>>) = Default::default();
    for (c, ch) in l.channels.iter().enumerate() {
        for (k, name) in names.iter().enumerate() {
            for i in 0..samples {
                let rec = recorded[k][i][c];
                let r = l.residuals[c][k][i];
                cols.0.push(name);
                cols.1.push(ch.name);
                cols.2.push(ch.unit);
                cols.3.push(folds[k] as i64);
                cols.4.push(i as i64);
                cols.5.push(i as f64 * STEP_S);
                vals.0.push(Some(rec));
                vals.1.push(Some(rec + r));
                vals.2.push(Some(r));
                vals.3.push(Some(r / l.curves[c].recorded_sd[i].max(ch.floor)));
            }
        }
    }
    let mut b = TableBuilder::new(&stance_table::schema::DIAGNOSIS_RESIDUALS, cols.0.len());
    b.text("subject", subject)?.texts("trial", &cols.0)?.texts("channel", &cols.1)?.texts("unit", &cols.2)?;
    b.ints("fold", cols.3)?.ints("sample", cols.4)?.floats("time_s", cols.5.into_iter().map(Some))?;
    b.floats("recorded", vals.0)?.floats("simulated", vals.1)?.floats("residual", vals.2)?.floats("residual_sd", vals.3)?;
    Ok(b.finish()?)
}

fn curves_batch(subject: &str, l: &Located) -> Result<arrow_array::RecordBatch> {
    let samples = l.curves.first().map_or(0, |c| c.recorded_mean.len());
    let n = samples * l.channels.len();
    let (mut channel, mut unit, mut sample, mut time, mut floor) = (vec![], vec![], vec![], vec![], vec![]);
    let mut v: [Vec<Option<f64>>; 7] = Default::default();
    for (c, ch) in l.channels.iter().enumerate() {
        let cc = &l.curves[c];
        for i in 0..samples {
            channel.push(ch.name);
            unit.push(ch.unit);
            sample.push(i as i64);
            time.push(Some(i as f64 * STEP_S));
            floor.push(Some(ch.floor));
            for (slot, x) in v.iter_mut().zip([
                cc.recorded_mean[i],
                cc.recorded_sd[i],
                cc.simulated_mean[i],
                cc.simulated_sd[i],
                cc.residual_mean[i],
                cc.residual_mean_sd[i],
                l.test.statistic[c][i],
            ]) {
                slot.push(Some(x));
            }
        }
    }
    let mut b = TableBuilder::new(&stance_table::schema::DIAGNOSIS_CURVES, n);
    b.text("subject", subject)?.texts("channel", &channel)?.texts("unit", &unit)?.ints("sample", sample)?.floats("time_s", time)?;
    let [rm, rs, sm, ss, em, es, t] = v;
    b.floats("recorded_mean", rm)?.floats("recorded_sd", rs)?.floats("simulated_mean", sm)?.floats("simulated_sd", ss)?;
    b.floats("residual_mean", em)?.floats("residual_mean_sd", es)?.floats("statistic", t)?;
    b.floats("floor", floor)?.float("threshold", l.test.threshold)?;
    Ok(b.finish()?)
}

fn windows_batch(subject: &str, l: &Located) -> Result<arrow_array::RecordBatch> {
    let w = &l.windows;
    let ch = |f: &dyn Fn(&stance_diagnose::locate::Channel) -> &'static str| -> Vec<&'static str> {
        w.iter().map(|x| f(&l.channels[x.channel])).collect()
    };
    let f = |g: &dyn Fn(&stance_diagnose::locate::Window) -> Option<f64>| -> Vec<Option<f64>> { w.iter().map(g).collect() };
    let mut b = TableBuilder::new(&stance_table::schema::DIAGNOSIS_WINDOWS, w.len());
    b.text("subject", subject)?.ints("window", (1..=w.len() as i64).collect::<Vec<_>>())?;
    b.texts("channel", &ch(&|c| c.name))?.texts("unit", &ch(&|c| c.unit))?;
    b.floats("t_start_s", f(&|x| Some(x.t_start_s())))?.floats("t_end_s", f(&|x| Some(x.t_end_s())))?;
    b.floats("peak_time_s", f(&|x| Some(x.peak as f64 * STEP_S)))?.floats("peak_sd", f(&|x| Some(x.peak_sd)))?;
    b.floats("peak_physical", f(&|x| Some(x.peak_physical)))?.floats("mass", f(&|x| Some(x.mass)))?.floats("p", f(&|x| Some(x.p)))?;
    b.floats("lag_s", f(&|x| x.lag_s))?
        .floats("lag_correlation", f(&|x| x.lag_correlation))?
        .floats("dominant_hz", f(&|x| x.dominant_hz))?;
    Ok(b.finish()?)
}

/// The cohort summary from the subjects' curves and windows tables.
/// `size`: both chains, the paired size and the concealment.
fn size(
    on: &Path,
    off: &Path,
    subject: &str,
    options: &stance_diagnose::chain::ChainOptions,
    mass_kg: Option<f64>,
    out: &Path,
) -> Result<()> {
    let curves = |manifest: &Path, dir: &str| -> Result<(Vec<TrialCurves>, PathBuf)> {
        let chain = stance_diagnose::chain::run_chain(manifest, subject, options, &out.join(dir))?;
        let paths = TrialPaths { coordinates: &chain.coordinates, forces: &chain.forces, events: &chain.events };
        let reading = Reading {
            plate: options.plate,
            max_marker_error_m: options.max_marker_error_m,
            rates: Default::default(),
            lowpass_hz: Some(options.cutoff_hz),
            initial_at: options.initial_at,
        };
        let (curves, _) = stance_calibrate::targets::read_trials(&paths, &reading)?;
        Ok((curves, chain.initial))
    };
    let (with, initial) = curves(on, "on")?;
    let (without, _) = curves(off, "off")?;
    let mass = match mass_kg {
        Some(m) => m,
        None => read_params(&initial)?.subject.map(|s| s.mass_kg).context("the initial conditions have no subject")?,
    };
    let s = stance_diagnose::size::effect_size(&with, &without, mass).map_err(|e| anyhow::anyhow!("{subject}: {e}"))?;
    let mut json = s.to_json();
    json["subject"] = serde_json::json!(subject);
    json["with"] = serde_json::json!(on.display().to_string());
    json["without"] = serde_json::json!(off.display().to_string());
    stance_table::atomic::write_atomic(&out.join("size.json"), format!("{}\n", serde_json::to_string_pretty(&json)?).as_bytes())?;
    eprintln!(
        "stance-diagnose size: {subject}: S = {:.2} ({} at {} ms) over {} trials; concealed: {} ({})",
        s.s,
        s.channel,
        s.sample,
        s.trials,
        s.concealed(),
        s.metrics.iter().map(|m| format!("{} {:+.2} SD", m.name, m.difference_sd)).collect::<Vec<_>>().join(", ")
    );
    Ok(())
}

/// `score`: the benchmark's figures over the cases done.
fn score(cases: &Path, work: &Path, out: &Path) -> Result<()> {
    use stance_diagnose::benchmark::{read_cases, score, summarise};
    let text = std::fs::read_to_string(cases).with_context(|| format!("reading {}", cases.display()))?;
    let cases = read_cases(&text, &cases.display().to_string()).map_err(anyhow::Error::msg)?;
    let read = |p: PathBuf| -> Result<Option<serde_json::Value>> {
        match std::fs::read_to_string(&p) {
            Ok(t) => Ok(Some(serde_json::from_str(&t).with_context(|| format!("{}: not JSON", p.display()))?)),
            Err(_) => Ok(None),
        }
    };
    let mut outcomes = Vec::new();
    for c in &cases {
        let dir = work.join(&c.id);
        let Some(d) = read(dir.join("diagnosis/diagnosis.json"))? else { continue };
        let size = read(dir.join("size/size.json"))?;
        let o = score(c, &d, size.as_ref());
        println!(
            "{:<18} {:<5} {:<13} expected {:<16} S {:>5} concealed {:<5} left_out [{}] windows {} unexplained {}: {}",
            c.id,
            c.set,
            c.kind,
            c.expected,
            o.s.map_or("—".into(), |s| format!("{s:.2}")),
            o.concealed.map_or("—".into(), |b| b.to_string()),
            o.left_out.join(", "),
            o.located,
            o.unexplained,
            if o.correct { "correct" } else { "WRONG" }
        );
        outcomes.push(o);
    }
    let mut json = summarise(&outcomes);
    json["not_run"] =
        serde_json::json!(cases.iter().filter(|c| !outcomes.iter().any(|o| o.case.id == c.id)).map(|c| c.id.clone()).collect::<Vec<_>>());
    for r in json["rates"].as_array().into_iter().flatten() {
        println!(
            "{:<28} {}/{} correct ({:.0} %, 95 % CI {:.0}–{:.0} %)",
            r["group"].as_str().unwrap_or(""),
            r["correct"],
            r["cases"],
            100.0 * r["rate"].as_f64().unwrap_or(0.0),
            100.0 * r["ci_low"].as_f64().unwrap_or(0.0),
            100.0 * r["ci_high"].as_f64().unwrap_or(1.0)
        );
    }
    stance_table::atomic::write_atomic(out, format!("{}\n", serde_json::to_string_pretty(&json)?).as_bytes())?;
    Ok(())
}

fn summary(curves: &[PathBuf], windows: &[PathBuf], out: &Path) -> Result<()> {
    use arrow_array::Array as _;
    let read = |p: &PathBuf, name: &str| -> Result<stance_table::Table> {
        let t = stance_table::read_table(p).with_context(|| format!("reading {}", p.display()))?;
        if t.table_name.as_deref() != Some(name) {
            bail!("{}: is a `{}` table, expected `{name}` (stance-diagnose)", p.display(), t.table_name.as_deref().unwrap_or("foreign"));
        }
        Ok(t)
    };
    let mut subjects = std::collections::BTreeSet::new();
    let mut channels: Vec<(String, String)> = Vec::new();
    for p in curves {
        let t = read(p, "diagnosis_curves")?;
        let (s, c, u) = (t.str("subject")?, t.str("channel")?, t.str("unit")?);
        for r in 0..t.num_rows() {
            subjects.insert(s.value(r).to_string());
            let pair = (c.value(r).to_string(), u.value(r).to_string());
            if !channels.contains(&pair) {
                channels.push(pair);
            }
        }
    }
    let mut rows = Vec::new();
    for p in windows {
        let t = read(p, "diagnosis_windows")?;
        let (s, c) = (t.str("subject")?, t.str("channel")?);
        let f = |name: &str| t.f64(name);
        let (a, b, sd, ph) = (f("t_start_s")?, f("t_end_s")?, f("peak_sd")?, f("peak_physical")?);
        for r in 0..t.num_rows() {
            if !subjects.contains(s.value(r)) {
                bail!("{}: {}'s windows, but no curves table of {} among --curves", p.display(), s.value(r), s.value(r));
            }
            rows.push(stance_diagnose::summary::WindowRow {
                subject: s.value(r).to_string(),
                channel: c.value(r).to_string(),
                t_start_s: a.value(r),
                t_end_s: b.value(r),
                peak_sd: if sd.is_valid(r) { sd.value(r) } else { f64::NAN },
                peak_physical: if ph.is_valid(r) { ph.value(r) } else { f64::NAN },
            });
        }
    }
    let summary = stance_diagnose::summary::summarise(&channels, &subjects, &rows);
    let n = summary.len();
    let mut b = TableBuilder::new(&stance_table::schema::DIAGNOSIS_SUMMARY, n);
    b.texts("channel", &summary.iter().map(|c| c.channel.as_str()).collect::<Vec<_>>())?;
    b.texts("unit", &summary.iter().map(|c| c.unit.as_str()).collect::<Vec<_>>())?;
    b.ints("subjects", summary.iter().map(|c| c.subjects as i64))?
        .ints("located_subjects", summary.iter().map(|c| c.located_subjects as i64))?;
    b.ints("windows", summary.iter().map(|c| c.windows as i64))?.ints("above_windows", summary.iter().map(|c| c.above_windows as i64))?;
    b.floats("median_t_start_s", summary.iter().map(|c| c.median_t_start_s))?
        .floats("median_t_end_s", summary.iter().map(|c| c.median_t_end_s))?;
    b.floats("median_abs_peak_sd", summary.iter().map(|c| c.median_abs_peak_sd))?;
    b.floats("median_abs_peak_physical", summary.iter().map(|c| c.median_abs_peak_physical))?;
    let mut prov = Provenance::new("stance-diagnose summary", env!("CARGO_PKG_VERSION"), serde_json::json!({ "subjects": subjects.len() }));
    for p in curves.iter().chain(windows) {
        prov = prov.with_input(p)?;
    }
    stance_table::write_table(out, &stance_table::schema::DIAGNOSIS_SUMMARY, &b.finish()?, &prov)?;
    let located: Vec<String> =
        summary.iter().filter(|c| c.located_subjects > 0).map(|c| format!("{} {}/{}", c.channel, c.located_subjects, c.subjects)).collect();
    eprintln!(
        "stance-diagnose summary: {} subjects; located in: {} → {}",
        subjects.len(),
        if located.is_empty() { "none".to_string() } else { located.join(", ") },
        out.display()
    );
    Ok(())
}

/// `model.toml` — the base calibrated to every trial with the accepted
/// physics added at its every-trial estimate — and the effects of that
/// physics on the outcomes.
fn extended_model(
    subject: &str,
    base: &str,
    full: &stance_diagnose::folds::FoldFit,
    e: &stance_diagnose::explain::Explained,
) -> Result<(Option<String>, serde_json::Value)> {
    use stance_diagnose::candidates::Side;
    let accepted = e.verdict.accepted.map(|a| &e.modelled[a]);
    let values = |m: &stance_diagnose::extend::Modelled| -> Vec<f64> { m.full.as_ref().map_or_else(Vec::new, |f| f.values.clone()) };
    let describe = |m: &stance_diagnose::extend::Modelled| -> String {
        m.candidate.parameters.iter().zip(values(m)).map(|(q, v)| format!("{} = {v:.6} {}", q.name, q.unit)).collect::<Vec<_>>().join(", ")
    };
    let (params, header) = match accepted {
        Some(m) if m.candidate.side == Side::Physics => (
            m.candidate.apply(&full.params, &values(m)),
            format!(
                "{subject}: the base ({base}) calibrated to every trial, with {} added ({}), stance-diagnose",
                m.candidate.name,
                describe(m)
            ),
        ),
        Some(m) => (
            full.params.clone(),
            format!(
                "{subject}: the base ({base}) calibrated to every trial, stance-diagnose; no physics added: the recordings need a measurement correction, {} ({})",
                m.candidate.name,
                describe(m)
            ),
        ),
        None => {
            (full.params.clone(), format!("{subject}: the base ({base}) calibrated to every trial, stance-diagnose; no candidate accepted"))
        }
    };
    // The accepted candidate with the stimulation it was fitted with (its
    // refit on every trial); else the base as calibrated to every trial.
    let stimulation = accepted.and_then(|m| m.full.as_ref()).map_or(&full.stimulation, |f| &f.stimulation);
    let text = stance_calibrate::fit::calibrated_toml(&params, stimulation, &header)?;
    let Some(m) = accepted else {
        return Ok((Some(text), serde_json::Value::Null));
    };
    // Each model at its own fit: the base given the same refit, the
    // extended model with its stimulation.
    let o = |p: &Params, s: &[f64]| stance_diagnose::explain::outcomes(p, s).map_err(anyhow::Error::msg);
    let base_stimulation = e.base.full.as_ref().map_or(&full.stimulation, |f| &f.stimulation);
    let (b, x) = (o(&full.params, base_stimulation)?, o(&params, stimulation)?);
    let side = |v: &stance_diagnose::explain::Outcomes| {
        serde_json::json!({
            "peak_valgus_moment_nm": v.valgus_nm,
            "peak_anterior_drawer_n": v.anterior_drawer_n,
            "peak_vertical_grf_n": v.vertical_grf_n,
            "peak_knee_flexion_deg": v.knee_flexion_deg,
        })
    };
    let effects = serde_json::json!({
        "candidate": m.candidate.name,
        "simulated": "from the every-trial mean initial conditions, each model with its own every-trial stimulation (the base's refit, the extended model's joint fit): moments and drawer over 0-100 ms (McLean et al. 2008's), knee flexion over 0-199 ms",
        "base": side(&b),
        "model": side(&x),
        "change": {
            "peak_valgus_moment_nm": x.valgus_nm - b.valgus_nm,
            "peak_anterior_drawer_n": x.anterior_drawer_n - b.anterior_drawer_n,
            "peak_vertical_grf_n": x.vertical_grf_n - b.vertical_grf_n,
            "peak_knee_flexion_deg": x.knee_flexion_deg - b.knee_flexion_deg,
        },
        "not_computed": {
            "peak_acl_force_n": "not built yet: needs stance-acl's strain-rate law on the simulated knee",
            "ted_j_per_kg": "not built yet: needs the simulated joint powers",
        },
    });
    Ok((Some(text), effects))
}

/// `diagnosis_heldout`: one row per fitted candidate, tested trial and
/// channel.
fn heldout_batch(
    subject: &str,
    e: &stance_diagnose::explain::Explained,
    names: &[String],
    folds: &[usize],
    l: &Located,
) -> Result<arrow_array::RecordBatch> {
    let (mut candidate, mut trial, mut fold, mut channel, mut base, mut model) = (vec![], vec![], vec![], vec![], vec![], vec![]);
    for ((m, s), &diverged) in e.modelled.iter().zip(&e.scores).zip(&e.diverged) {
        for (c, ch) in l.channels.iter().enumerate() {
            for (k, name) in names.iter().enumerate() {
                candidate.push(m.candidate.name);
                trial.push(name.as_str());
                fold.push(folds[k] as i64);
                channel.push(ch.name);
                base.push(s.channel_trial_base.get(c).and_then(|t| t.get(k)).copied());
                model.push(if diverged { None } else { s.channel_trial_model.get(c).and_then(|t| t.get(k)).copied() });
            }
        }
    }
    let mut b = TableBuilder::new(&stance_table::schema::DIAGNOSIS_HELDOUT, candidate.len());
    b.text("subject", subject)?.texts("candidate", &candidate)?.texts("trial", &trial)?.ints("fold", fold)?;
    b.texts("channel", &channel)?.floats("rms_base", base)?.floats("rms_model", model)?;
    Ok(b.finish()?)
}

/// `diagnosis_candidates`: one row per fitted candidate and parameter.
fn candidates_batch(
    subject: &str,
    e: &stance_diagnose::explain::Explained,
    cv: &stance_diagnose::folds::CrossValidation,
) -> Result<arrow_array::RecordBatch> {
    let mut rows: Vec<(usize, usize)> = Vec::new();
    for (i, m) in e.modelled.iter().enumerate() {
        for j in 0..m.candidate.parameters.len() {
            rows.push((i, j));
        }
    }
    let n = rows.len();
    let m = |r: &(usize, usize)| &e.modelled[r.0];
    let q = |r: &(usize, usize)| m(r).candidate.parameters[r.1];
    let s = |r: &(usize, usize)| &e.scores[r.0];
    let fin = |x: f64| x.is_finite().then_some(x);
    let null_params = &cv.folds[0].params;
    let mut b = TableBuilder::new(&stance_table::schema::DIAGNOSIS_CANDIDATES, n);
    b.text("subject", subject)?;
    b.texts("candidate", &rows.iter().map(|r| m(r).candidate.name).collect::<Vec<_>>())?;
    b.texts("kind", &rows.iter().map(|r| m(r).candidate.side.name()).collect::<Vec<_>>())?;
    b.flags("accepted", rows.iter().map(|r| Some(e.verdict.accepted == Some(r.0))))?;
    b.texts("parameter", &rows.iter().map(|r| q(r).name).collect::<Vec<_>>())?;
    b.texts("unit", &rows.iter().map(|r| q(r).unit).collect::<Vec<_>>())?;
    b.floats("value", rows.iter().map(|r| m(r).full.as_ref().map(|f| f.values[r.1])))?;
    b.floats("null", rows.iter().map(|r| Some(m(r).candidate.null(null_params)[r.1])))?;
    b.floats("lower", rows.iter().map(|r| Some(q(r).lower)))?.floats("upper", rows.iter().map(|r| Some(q(r).upper)))?;
    b.floats("ci_low", rows.iter().map(|r| fin(m(r).interval[r.1].0)))?
        .floats("ci_high", rows.iter().map(|r| fin(m(r).interval[r.1].1)))?;
    b.floats("heldout_rms_base", rows.iter().map(|r| fin(s(r).rms_base)))?;
    b.floats("heldout_rms_model", rows.iter().map(|r| if e.diverged[r.0] { None } else { fin(s(r).rms_model) }))?;
    b.floats("improvement", rows.iter().map(|r| fin(s(r).improvement)))?;
    b.floats("improvement_overall", rows.iter().map(|r| fin(s(r).improvement_overall)))?;
    b.floats("p", rows.iter().map(|r| Some(s(r).p)))?.floats("p_holm", rows.iter().map(|r| Some(e.verdict.p_holm[r.0])))?;
    b.texts("why", &rows.iter().map(|r| e.verdict.why[r.0].as_str()).collect::<Vec<_>>())?;
    Ok(b.finish()?)
}
