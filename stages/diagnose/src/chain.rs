//! The front door: from a subject's C3D recordings to the tables a
//! diagnosis reads, by the measured chain the study pipelines run.
//!
//! [`run_chain`] writes a one-subject pipeline (`DIR/chain/pipeline.toml`)
//! and its manifest (`DIR/chain/cohort.csv`) and runs it through the
//! orchestrator's library, so the chain is the one a lab's own pipeline
//! runs, each stage's tables stay in `DIR/chain/out/` to inspect, and a
//! second diagnosis of the same recordings (other candidates, budgets or
//! base) reruns nothing of it. The stages:
//!
//! 1. `stance-import`: each recording; a trial whose manifest `leg` is
//!    `left` is mirrored onto the model's right leg; contacts (`Force On`)
//!    detected on the unfiltered vertical force, so recordings with no
//!    events in the C3D work;
//! 2. `stance-filter`: the static trial's markers low-passed at `cutoff_hz`
//!    (zero lag; gaps up to 10 samples filled; runs between gaps too short
//!    to filter dropped);
//! 3. `stance-kinematics calibrate`: the subject model from the static
//!    trial with the given marker set;
//! 4. `stance-sim ik`: the simulation model's own coordinates from each
//!    dynamic trial's *unfiltered* markers: a low-pass across heel strike
//!    would mix the flight with the impact (`stance_calibrate::targets`);
//!    the diagnosis low-passes the rotations at `cutoff_hz` from heel
//!    strike on instead, recordings and simulations alike;
//! 5. `stance-calibrate targets`: the initial conditions (the base's start)
//!    on each trial's landing plate, each from a quadratic through the
//!    100 ms of flight before heel strike (`--rates flight`).
//!
//! The manifest is a cohort manifest (`subject, trial, file, sex, mass_kg,
//! height_m, age_y`, with `kind` = `static` or `dynamic`, a dynamic trial's
//! `static`, and optionally `leg`); `file` is relative to the manifest's
//! folder. Rows of other kinds (MVC), and static trials no dynamic trial
//! names, are not used (nor checked): the diagnosis has no EMG channels
//! yet. The chain lives in the diagnosis's output folder, so a rerun into
//! the same folder reuses it; a diagnosis into another folder runs it
//! again (seconds).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::{Context, Result, bail};
use stance::cohort::Cohort;
use stance::exec::RunOptions;
use stance::pipeline::Pipeline;
use stance::state::{HashCache, Lock, StateDir};

/// How the chain treats the recordings.
#[derive(Debug, Clone)]
pub struct ChainOptions {
    /// The marker set (TOML) the static trial is calibrated with.
    pub marker_set: PathBuf,
    /// `drop-landing` or `sidestep`.
    pub scenario: String,
    /// The landing plate (`stance_calibrate::targets::AUTO_PLATE`: each
    /// trial's).
    pub plate: i64,
    /// The markers' low-pass cut-off (Hz).
    pub cutoff_hz: f64,
    /// The largest RMS marker error of a trial's inverse kinematics (m).
    pub max_marker_error_m: f64,
    /// Stage tasks run at once.
    pub jobs: usize,
    /// Where each trial's initial conditions are taken (`Force On` by default).
    pub initial_at: stance_calibrate::targets::InitialAt,
}

impl ChainOptions {
    /// The options, with as many stage tasks at once as there are cores.
    pub fn new(marker_set: PathBuf, scenario: String, plate: i64, cutoff_hz: f64, max_marker_error_m: f64) -> ChainOptions {
        let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
        ChainOptions { marker_set, scenario, plate, cutoff_hz, max_marker_error_m, jobs, initial_at: Default::default() }
    }
}

/// What the chain made: each dynamic trial's tables, in the manifest's
/// order, and the subject's initial conditions.
#[derive(Debug, Clone)]
pub struct ChainOutputs {
    pub trials: Vec<String>,
    pub coordinates: Vec<PathBuf>,
    pub forces: Vec<PathBuf>,
    pub events: Vec<PathBuf>,
    pub initial: PathBuf,
    pub pipeline: PathBuf,
}

/// A trial's leg from the manifest's `leg` column: `right` (empty too) or
/// `left`.
fn leg(value: Option<&str>, manifest: &Path, trial: &str) -> Result<&'static str> {
    match stance_import::leg_is_left(value.unwrap_or("")) {
        Ok(left) => Ok(if left { "left" } else { "right" }),
        Err(e) => bail!("{}: trial `{trial}`: column `leg`: {e}", manifest.display()),
    }
}

/// A TOML basic string of `text` (JSON's escapes are TOML's).
fn quoted(text: &str) -> String {
    serde_json::to_string(text).expect("a string serialises")
}

/// The one-subject manifest: the subject's static and dynamic rows, files
/// made absolute, each row's `leg`; a static trial used by trials of both
/// legs appears twice, mirrored as `{trial}_left` for the left's.
fn subject_rows(cohort: &Cohort, manifest: &Path, subject: &str) -> Result<(String, Vec<String>)> {
    let rows = cohort.rows_of(subject);
    if rows.is_empty() {
        bail!("{}: no rows of subject `{subject}` (its subjects: {})", manifest.display(), cohort.subjects().join(", "));
    }
    let folder = manifest.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let folder = std::fs::canonicalize(folder).with_context(|| format!("{}: its folder", manifest.display()))?;
    let get = |r: &stance::cohort::Row, c: &str| r.get(c).unwrap_or("").trim().to_string();
    let dynamic: Vec<_> = rows.iter().filter(|r| get(r, "kind") == "dynamic").collect();
    if dynamic.is_empty() {
        bail!("{}: subject `{subject}` has no trial of kind `dynamic` (column `kind`: static or dynamic)", manifest.display());
    }
    // The legs each static trial serves.
    let mut legs: BTreeMap<String, Vec<&'static str>> = BTreeMap::new();
    for r in &dynamic {
        let s = get(r, "static");
        if !rows.iter().any(|x| x.trial() == s && get(x, "kind") == "static") {
            bail!(
                "{}: subject `{subject}` trial `{}`: column `static` is `{s}`, which is not a trial of kind `static` of the subject",
                manifest.display(),
                r.trial()
            );
        }
        let l = leg(r.get("leg"), manifest, r.trial())?;
        let e = legs.entry(s).or_default();
        if !e.contains(&l) {
            e.push(l);
        }
    }
    // The rows used: the dynamic trials and the static trials they name.
    let used: Vec<_> = rows.iter().filter(|r| get(r, "kind") == "dynamic" || legs.contains_key(r.trial())).collect();
    for c in ["sex", "mass_kg", "height_m"] {
        if let Some(r) = used.iter().find(|r| get(r, c).is_empty()) {
            bail!("{}: subject `{subject}` trial `{}`: column `{c}` is empty; the subject model needs it", manifest.display(), r.trial());
        }
    }
    for (s, l) in &legs {
        let mirrored = format!("{s}_left");
        if l.len() == 2 && rows.iter().any(|r| r.trial() == mirrored) {
            bail!(
                "{}: subject `{subject}`: static trial `{s}` serves both legs, and its mirrored import would be `{mirrored}`, which is already a trial: rename it",
                manifest.display()
            );
        }
    }
    let mut out = csv::Writer::from_writer(Vec::new());
    out.write_record(["subject", "trial", "file", "sex", "mass_kg", "height_m", "age_y", "kind", "static", "leg"])?;
    let mut trials = Vec::new();
    for r in &used {
        let file = folder.join(get(r, "file"));
        if !file.is_file() {
            bail!("{}: subject `{subject}` trial `{}`: column `file`: {} does not exist", manifest.display(), r.trial(), file.display());
        }
        let file = std::fs::canonicalize(&file).unwrap_or(file).display().to_string();
        let base = [subject.to_string(), String::new(), file, get(r, "sex"), get(r, "mass_kg"), get(r, "height_m"), get(r, "age_y")];
        let mut write = |trial: &str, kind: &str, stat: &str, l: &str| {
            let mut record = base.to_vec();
            record[1] = trial.to_string();
            record.extend([kind.to_string(), stat.to_string(), l.to_string()]);
            out.write_record(&record)
        };
        match get(r, "kind").as_str() {
            "static" => {
                for l in legs.get(r.trial()).map(Vec::as_slice).unwrap_or(&[]) {
                    let id = if *l == "left" && legs[r.trial()].contains(&"right") {
                        format!("{}_left", r.trial())
                    } else {
                        r.trial().to_string()
                    };
                    write(&id, "static", "", l)?;
                }
            }
            "dynamic" => {
                let (s, l) = (get(r, "static"), leg(r.get("leg"), manifest, r.trial())?);
                let s = if l == "left" && legs[&s].contains(&"right") { format!("{s}_left") } else { s };
                write(r.trial(), "dynamic", &s, l)?;
                trials.push(r.trial().to_string());
            }
            _ => {}
        }
    }
    let text = String::from_utf8(out.into_inner().context("the manifest")?).context("the manifest")?;
    Ok((text, trials))
}

/// The one-subject pipeline: the measured chain to the initial conditions.
fn pipeline_text(options: &ChainOptions, marker_set: &Path) -> String {
    let template = include_str!("chain.toml");
    template
        .replace("@MARKER_SET@", &quoted(&marker_set.display().to_string()))
        .replace("@SCENARIO@", &quoted(&options.scenario))
        .replace("@PLATE@", &quoted(&stance_calibrate::targets::plate_arg(options.plate)))
        .replace("@CUTOFF_HZ@", &format!("{:?}", options.cutoff_hz))
        .replace("@MAX_MARKER_ERROR_M@", &format!("{:?}", options.max_marker_error_m))
        .replace("@INITIAL_AT@", &quoted(options.initial_at.label()))
}

/// Writes the subject's pipeline and manifest into `dir` and runs it (what
/// is up to date is not rerun).
pub fn run_chain(manifest: &Path, subject: &str, options: &ChainOptions, dir: &Path) -> Result<ChainOutputs> {
    let cohort = Cohort::load(manifest)?;
    if !(options.cutoff_hz > 0.0 && options.cutoff_hz.is_finite()) {
        bail!("--cutoff-hz {}: expected a positive frequency in Hz", options.cutoff_hz);
    }
    let marker_set =
        std::fs::canonicalize(&options.marker_set).with_context(|| format!("--marker-set {}", options.marker_set.display()))?;
    let (rows, trials) = subject_rows(&cohort, manifest, subject)?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let dir = std::fs::canonicalize(dir)?;
    let write = |name: &str, text: &str| -> Result<PathBuf> {
        let path = dir.join(name);
        if std::fs::read_to_string(&path).ok().as_deref() != Some(text) {
            stance_table::atomic::write_atomic(&path, text.as_bytes()).with_context(|| format!("writing {}", path.display()))?;
        }
        Ok(path)
    };
    let header = format!(
        "# The measured chain of stance-diagnose for subject {subject} of {}: written by it, rerun by it\n# (or by `stance -p {} run`).\n",
        manifest.display(),
        dir.join("pipeline.toml").display()
    );
    write("cohort.csv", &rows)?;
    let path = write("pipeline.toml", &(header + &pipeline_text(options, &marker_set)))?;
    let pipeline = Pipeline::load(&path)?;
    let cohort = Cohort::load(&dir.join("cohort.csv"))?;
    let graph = stance::graph::build(&pipeline, &cohort).with_context(|| format!("{}: invalid pipeline", path.display()))?;
    let state = StateDir::new(&pipeline);
    let _lock = Lock::acquire(&state.dir)?;
    let mut cache = HashCache::load(&state.dir);
    let run = RunOptions { jobs: options.jobs.max(1), keep_going: false, dry_run: false, verbose: false, selected: None };
    let summary = stance::exec::run(&graph, &state, &mut cache, &run, Arc::new(AtomicBool::new(false)))?;
    cache.save(&state.dir)?;
    if summary.failed > 0 || summary.not_run > 0 {
        bail!(
            "the measured chain of {subject} failed ({}; {} not run): its logs are in {}",
            summary.line(),
            summary.not_run,
            state.dir.join("logs").display()
        );
    }
    let out = dir.join("out");
    let each = |f: &dyn Fn(&str) -> PathBuf| trials.iter().map(|t| f(t)).collect::<Vec<_>>();
    Ok(ChainOutputs {
        coordinates: each(&|t| out.join(format!("kinematics/{subject}_{t}_coordinates.parquet"))),
        forces: each(&|t| out.join(format!("import/{subject}_{t}/forces.parquet"))),
        events: each(&|t| out.join(format!("import/{subject}_{t}/events.parquet"))),
        initial: out.join(format!("calibrate/{subject}_initial.toml")),
        trials,
        pipeline: path,
    })
}
