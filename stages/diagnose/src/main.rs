//! `stance-diagnose`: the command-line shell around [`stance_diagnose`].

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};
use clap::Parser;
use stance_calibrate::targets::{STEP_S, TrialCurves};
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
    /// `model_coordinates` tables of the subject's trials (stance-sim ik).
    #[arg(long, required = true, num_args = 1..)]
    coordinates: Vec<PathBuf>,
    /// `forces` tables of the same trials (stance-import's, unfiltered).
    #[arg(long, required = true, num_args = 1..)]
    forces: Vec<PathBuf>,
    /// `events` tables of the same trials (stance-import's).
    #[arg(long, required = true, num_args = 1..)]
    events: Vec<PathBuf>,
    /// The model the user believes: `default` (the initial parameters as
    /// they are: the study model with its wobbling masses), `rigid` (the
    /// same without wobbling masses: the model inverse dynamics assumes),
    /// or a parameter file (e.g. a calibrated model: its subject, model
    /// options and stimulation; its initial conditions are replaced by
    /// each fold's).
    #[arg(long, default_value = "default")]
    base: String,
    /// The starting parameters (stance-calibrate targets' --out-initial);
    /// needed for `--base default` and `rigid`.
    #[arg(long)]
    initial: Option<PathBuf>,
    /// sidestep or drop-landing (checked against the parameters).
    #[arg(long)]
    scenario: Option<String>,
    /// The landing plate (numbered from 1).
    #[arg(long, default_value_t = 1)]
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
    /// enumerated up to 14).
    #[arg(long, default_value_t = 10_000)]
    permutations: usize,
    /// The output folder: diagnosis.json, residuals.parquet, curves.parquet,
    /// windows.parquet.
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

fn real_main() -> Result<()> {
    let cli = Cli::parse();
    if let Some(Cmd::Summary { curves, windows, out }) = &cli.command {
        return summary(curves, windows, out);
    }
    let out_dir = cli.out.clone().context("--out is required")?;
    if !(cli.alpha > 0.0 && cli.alpha < 1.0) {
        bail!("--alpha {}: expected a probability between 0 and 1", cli.alpha);
    }
    let inference = Inference::parse(&cli.inference).map_err(|e| anyhow::anyhow!("--inference {e}"))?;
    let (base, scenario) = base_params(&cli)?;
    let mass = base.subject.as_ref().map(|s| s.mass_kg).context("the base parameters have no subject")?;
    let (curves, synthetic) =
        stance_calibrate::targets::read_trials(&cli.coordinates, &cli.forces, &cli.events, (cli.plate, cli.max_marker_error_m))?;
    let subject = curves.first().map(|c| c.subject.clone()).context("no trials")?;
    stance_diagnose::folds::check(curves.len(), cli.folds)?;
    let budget = stance_calibrate::fit::Budget::new(cli.evaluations, cli.chains.max(1), cli.seed);
    let total = cli.evaluations / cli.chains.max(1) * cli.chains.max(1) * cli.folds + curves.len();
    eprintln!("stance-diagnose: {subject}: {} trials, {} folds, {} evaluations per fold …", curves.len(), cli.folds, cli.evaluations);
    let began = std::time::Instant::now();
    let (done, finished) = (AtomicUsize::new(0), AtomicBool::new(false));
    let cv = std::thread::scope(|scope| {
        scope.spawn(|| stance_table::progress::watch("stance-diagnose", "evaluations and predictions", &done, &finished, total));
        let cv = cross_validate(&curves, &base, cli.folds, &budget, &done);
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
    if located.test.p_min > cli.alpha {
        eprintln!(
            "stance-diagnose: {subject}: with {} trials the smallest attainable P is {:.4}, above alpha {}: no window can be located (more trials, or a larger --alpha)",
            tested.len(),
            located.test.p_min,
            cli.alpha
        );
    }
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
        "plate": cli.plate,
    });
    let mut prov = Provenance::new("stance-diagnose", env!("CARGO_PKG_VERSION"), params).synthetic(synthetic);
    for p in cli.coordinates.iter().chain(&cli.forces).chain(&cli.events).chain(cli.initial.iter()) {
        prov = prov.with_input(p)?;
    }
    if !matches!(cli.base.as_str(), "default" | "rigid") {
        prov = prov.with_input(Path::new(&cli.base))?;
    }
    std::fs::create_dir_all(&out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let json = stance_diagnose::diagnosis::to_json(&stance_diagnose::diagnosis::Context {
        subject: &subject,
        scenario: &scenario,
        base: &cli.base,
        cv: &cv,
        located: &located,
        tested: &names,
    });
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
    stance_table::atomic::write_atomic(&out_dir.join("diagnosis.json"), format!("{}\n", serde_json::to_string_pretty(&json)?).as_bytes())?;
    eprintln!(
        "stance-diagnose: {subject}: {} window(s) located (P ≤ {}, smallest attainable P {:.4}) in {:.1} s → {}",
        located.windows.len(),
        cli.alpha,
        located.test.p_min,
        began.elapsed().as_secs_f64(),
        out_dir.display()
    );
    for w in &located.windows {
        let ch = &located.channels[w.channel];
        eprintln!(
            "  {} {:.0}–{:.0} ms: simulation {} by {:.2} SD ({:.3} {}) at {:.0} ms, P = {:.4}",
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
