//! `stance-mc`: the command-line shell around [`stance_mc`].

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};
use arrow_array::Array as _;
use clap::{Parser, Subcommand};
use stance_mc::experiment::{CHUNK, Experiment, Row, Thresholds, WINDOW_S, parse_shard, shard_range};
use stance_mc::series::Series;
use stance_sim::perturb::Multipliers;
use stance_table::{Provenance, TableStream, read_table};

#[derive(Parser)]
#[command(
    name = "stance-mc",
    version,
    about = "McLean et al. 2008's Monte Carlo on a calibrated model: seven series of perturbed simulations, their peak knee loads and ACL injury counts"
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Simulate a calibrated model's series: each sample the model with
    /// the series' change of initial contact, its initial conditions
    /// perturbed by the subject's between-trial SDs and its knee extensors'
    /// and flexors' stimulation multiplied by N(1, 1) (limited to [0, 1]).
    Run {
        /// The calibrated model (stance-calibrate run), with its `variability`.
        #[arg(long)]
        params: PathBuf,
        /// The subject's identifier (the cohort's): the tables' `subject`
        /// and the model's key in the random streams.
        #[arg(long)]
        id: String,
        /// Simulations per series.
        #[arg(long, default_value_t = 5000)]
        samples: u64,
        /// `all`, or series names separated by commas (baseline,
        /// hip_knee_flexion_minus_5deg, hip_knee_flexion_plus_5deg,
        /// hip_internal_rotation_minus_5deg, hip_internal_rotation_plus_5deg,
        /// hip_internal_rotation_velocity_minus_100deg_s,
        /// hip_internal_rotation_velocity_plus_100deg_s).
        #[arg(long, default_value = "all")]
        series: String,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// two (knee extensors, knee flexors) or three (rectus femoris,
        /// vasti, hamstrings) stimulation multipliers.
        #[arg(long, default_value = "two")]
        multipliers: String,
        /// The window after heel strike the peaks are taken over (s).
        #[arg(long, default_value_t = WINDOW_S)]
        window_s: f64,
        /// The integration step (s; must divide 1 ms), replacing the model's.
        /// The default is the step-size study's choice (docs/measured.md):
        /// ROS2 at 0.25 ms keeps the injury classification of 99.8 % of
        /// the samples and the peak loads within 2 % RMS of a 0.125 ms
        /// reference; the calibration's own integration is `--integrator
        /// euler --step-s 0.0005`.
        #[arg(long, default_value_t = STEP_S)]
        step_s: f64,
        /// The integrator, replacing the model's: `ros2` (second order,
        /// the default) or `euler` (linearly implicit, first order; the
        /// calibration's).
        #[arg(long, value_parser = parse_integrator, default_value = "ros2")]
        integrator: stance_body::system::Integrator,
        /// Adaptive steps (with `--integrator ros2`): each step's error
        /// estimate at most this (rad, m; relative for velocities), steps
        /// from 1 ms down to `--step-s`.
        #[arg(long)]
        tolerance: Option<f64>,
        /// Anterior-drawer injury threshold (N).
        #[arg(long, default_value_t = stance_sim::peaks::ACL_DRAWER_LIMIT_N)]
        drawer_threshold_n: f64,
        /// Valgus-moment injury threshold (N m).
        #[arg(long, default_value_t = stance_sim::peaks::ACL_VALGUS_LIMIT_NM)]
        valgus_threshold_nm: f64,
        /// Only shard I of N (contiguous samples of every series); `merge`
        /// joins the shards into the table an unsharded run writes.
        #[arg(long)]
        shard: Option<String>,
        /// The per-simulation table (mc_simulations), written as it goes.
        #[arg(long)]
        out: PathBuf,
        /// The per-series summary (mc_summary); not with --shard (merge writes it).
        #[arg(long, conflicts_with = "shard")]
        out_summary: Option<PathBuf>,
    },
    /// Join the shards of one run (every shard of it, any order) into its
    /// per-simulation table and its summary.
    Merge {
        #[arg(required = true, num_args = 1..)]
        shards: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
        #[arg(long)]
        out_summary: PathBuf,
    },
}

fn main() -> std::process::ExitCode {
    stance_table::cli::exit("stance-mc", real_main())
}

fn real_main() -> Result<()> {
    match Cli::parse().command {
        Cmd::Run {
            params,
            id,
            samples,
            series,
            seed,
            multipliers,
            window_s,
            step_s,
            integrator,
            tolerance,
            drawer_threshold_n,
            valgus_threshold_nm,
            shard,
            out,
            out_summary,
        } => {
            let scheme = Multipliers::parse(&multipliers).map_err(|e| anyhow::anyhow!("--multipliers {e}"))?;
            let series = stance_mc::series::parse(&series).map_err(|e| anyhow::anyhow!("--series {e}"))?;
            let shard = shard.as_deref().map(parse_shard).transpose().map_err(anyhow::Error::msg)?;
            if samples == 0 {
                bail!("--samples 0: give at least one simulation per series");
            }
            let text = std::fs::read_to_string(&params).with_context(|| format!("reading {}", params.display()))?;
            let mut base = stance_sim::scenario::Params::parse(&text, &params.display().to_string())?;
            base.step_s = Some(step_s);
            base.integrator = Some(integrator);
            if let Some(t) = tolerance {
                base.tolerance = Some(t);
            }
            let thresholds = Thresholds { anterior_drawer_n: drawer_threshold_n, valgus_nm: valgus_threshold_nm };
            let e =
                Experiment::new(&id, base, scheme, seed, window_s, thresholds).map_err(|e| anyhow::anyhow!("{}: {e}", params.display()))?;
            let mut json = serde_json::json!({
                "samples": samples,
                "series": series.iter().map(|s| s.name).collect::<Vec<_>>(),
                "seed": seed,
                "multipliers": scheme.name(),
                "window_s": window_s,
                "drawer_threshold_n": drawer_threshold_n,
                "valgus_threshold_nm": valgus_threshold_nm,
                "model_key": stance_mc::experiment::model_key(&id).to_string(),
            });
            json["step_s"] = serde_json::json!(step_s);
            json["integrator"] = serde_json::json!(integrator.name());
            if let Some(t) = tolerance {
                json["tolerance"] = serde_json::json!(t);
            }
            if let Some((i, n)) = shard {
                json["shard"] = serde_json::json!(format!("{i}/{n}"));
            }
            let prov = Provenance::new("stance-mc run", env!("CARGO_PKG_VERSION"), json).with_input(&params)?;
            run(&e, &series, samples, shard, &prov, &out, out_summary.as_deref())
        }
        Cmd::Merge { shards, out, out_summary } => merge(&shards, &out, &out_summary),
    }
}

/// Write the rows of every series as they come, and (unsharded) the summary.
fn run(
    e: &Experiment,
    series: &[Series],
    samples: u64,
    shard: Option<(u64, u64)>,
    prov: &Provenance,
    out: &Path,
    out_summary: Option<&Path>,
) -> Result<()> {
    // Every series' model checked before anything is written.
    let models: Vec<stance_mc::experiment::SeriesModel> =
        series.iter().map(|s| e.series_model(s)).collect::<Result<_, _>>().map_err(anyhow::Error::msg)?;
    let range = shard.map_or(0..samples, |(i, n)| shard_range(samples, i, n));
    let total = range.end.saturating_sub(range.start) as usize * series.len();
    eprintln!(
        "stance-mc run: {}: {} series × {} samples{} …",
        e.subject,
        series.len(),
        range.end - range.start,
        shard.map_or(String::new(), |(i, n)| format!(" (shard {i}/{n} of {samples})"))
    );
    let began = std::time::Instant::now();
    let mut stream = TableStream::create(out, &stance_table::schema::MC_SIMULATIONS, prov)?;
    let (done, finished) = (AtomicUsize::new(0), AtomicBool::new(false));
    let mut summaries = Vec::new();
    let result = std::thread::scope(|scope| {
        scope.spawn(|| stance_table::progress::watch("stance-mc run", "simulations", &done, &finished, total));
        let r = (|| -> Result<()> {
            for (s, model) in series.iter().zip(&models) {
                let mut peaks = Vec::new();
                e.run_series(s, model, range.clone(), |rows: Vec<Row>| {
                    let batch = stance_mc::table::batch(&e.subject, &rows, &e.thresholds).map_err(|x| x.to_string())?;
                    stream.write(&batch).map_err(|x| x.to_string())?;
                    done.fetch_add(rows.len(), Ordering::Relaxed);
                    peaks.extend(rows.into_iter().map(|r| r.peaks));
                    Ok(())
                })
                .map_err(anyhow::Error::msg)?;
                summaries.push(stance_mc::summary::summarise(s.name, &peaks, &e.thresholds));
            }
            Ok(())
        })();
        finished.store(true, Ordering::Relaxed);
        r
    });
    result.with_context(|| format!("{}: simulating", e.subject))?;
    let rows = stream.finish()?;
    if let Some(path) = out_summary {
        let batch = stance_mc::table::summary_batch(&e.subject, &summaries, &e.thresholds, e.window_s)?;
        stance_table::write_table(path, &stance_table::schema::MC_SUMMARY, &batch, prov)?;
    }
    let seconds = began.elapsed().as_secs_f64();
    eprintln!(
        "stance-mc run: {}: {rows} simulations in {seconds:.1} s ({:.1} per second) → {}",
        e.subject,
        rows as f64 / seconds.max(1e-9),
        out.display()
    );
    for s in &summaries {
        eprintln!(
            "  {}: valgus injuries {} ({:.1} %), anterior-drawer injuries {}, diverged {}",
            s.series,
            s.injuries_valgus,
            s.injury_valgus_percent.unwrap_or(f64::NAN),
            s.injuries_anterior_drawer,
            s.diverged
        );
    }
    Ok(())
}

/// The run's parameters without its shard: the same for every shard of one run.
fn unsharded(p: &Provenance) -> Provenance {
    let mut p = p.clone();
    if let Some(o) = p.params.as_object_mut() {
        o.remove("shard");
    }
    p
}

fn merge(shards: &[PathBuf], out: &Path, out_summary: &Path) -> Result<()> {
    let tables: Vec<stance_table::Table> =
        shards.iter().map(|p| read_table(p).with_context(|| format!("reading {}", p.display()))).collect::<Result<_>>()?;
    let mut prov: Option<Provenance> = None;
    let mut parts = std::collections::BTreeSet::new();
    for t in &tables {
        if t.table_name.as_deref() != Some("mc_simulations") {
            bail!(
                "{}: is a `{}` table, expected `mc_simulations` (stance-mc run --shard)",
                t.path.display(),
                t.table_name.as_deref().unwrap_or("foreign")
            );
        }
        let p = t.provenance.as_ref().with_context(|| format!("{}: has no provenance", t.path.display()))?;
        let shard = p
            .params
            .get("shard")
            .and_then(|s| s.as_str())
            .with_context(|| format!("{}: is not a shard (no --shard in its provenance)", t.path.display()))?;
        let (i, n) = parse_shard(shard).map_err(anyhow::Error::msg)?;
        if !parts.insert((i, n)) {
            bail!("{}: shard {i}/{n} is given twice", t.path.display());
        }
        let common = unsharded(p);
        match &prov {
            None => prov = Some(common),
            Some(first) if *first != common => {
                bail!("{}: a shard of another run (its parameters or inputs differ from {}'s)", t.path.display(), tables[0].path.display())
            }
            Some(_) => {}
        }
    }
    let prov = prov.context("no shards")?;
    let n = parts.iter().next().map(|(_, n)| *n).unwrap_or(0);
    let missing: Vec<String> = (1..=n).filter(|i| !parts.contains(&(*i, n))).map(|i| format!("{i}/{n}")).collect();
    if !missing.is_empty() || parts.iter().any(|(_, m)| *m != n) {
        bail!("the shards are not one run's {n}: missing {}", missing.join(", "));
    }
    let param = |k: &str| prov.params.get(k).cloned().unwrap_or_default();
    let scheme = Multipliers::parse(param("multipliers").as_str().unwrap_or("")).map_err(anyhow::Error::msg)?;
    let window_s = param("window_s").as_f64().context("the shards' provenance has no window_s")?;
    let thresholds = Thresholds {
        anterior_drawer_n: param("drawer_threshold_n").as_f64().context("no drawer_threshold_n")?,
        valgus_nm: param("valgus_threshold_nm").as_f64().context("no valgus_threshold_nm")?,
    };
    let samples = param("samples").as_u64().context("no samples")?;
    let names: Vec<String> =
        param("series").as_array().map(|a| a.iter().filter_map(|x| x.as_str().map(String::from)).collect()).unwrap_or_default();
    let series = stance_mc::series::parse(&names.join(",")).map_err(anyhow::Error::msg)?;
    let subject =
        tables[0].str("subject").ok().filter(|c| !c.is_empty()).map(|c| c.value(0).to_string()).context("the first shard has no rows")?;
    let mut rows: Vec<Row> = Vec::new();
    for t in &tables {
        rows.extend(stance_mc::table::rows(t, scheme, window_s).map_err(anyhow::Error::msg)?);
    }
    let key = |name: &str| series.iter().find(|s| s.name == name).map(|s| s.key);
    rows.sort_by_key(|r| (key(r.series), r.sample));
    let mut stream = TableStream::create(out, &stance_table::schema::MC_SIMULATIONS, &prov)?;
    let mut summaries = Vec::new();
    // Sorted by series then sample, each series' rows are one run.
    let mut runs = rows.chunk_by(|a, b| a.series == b.series);
    for s in &series {
        let of = runs.next().filter(|r| r[0].series == s.name).unwrap_or(&[]);
        if of.len() as u64 != samples || of.iter().enumerate().any(|(k, r)| r.sample != k as u64) {
            bail!("series {}: the shards hold {} of its {samples} samples, not each once", s.name, of.len());
        }
        for chunk in of.chunks(CHUNK) {
            stream.write(&stance_mc::table::batch(&subject, chunk, &thresholds)?)?;
        }
        let peaks: Vec<_> = of.iter().map(|r| r.peaks).collect();
        summaries.push(stance_mc::summary::summarise(s.name, &peaks, &thresholds));
    }
    let written = stream.finish()?;
    let batch = stance_mc::table::summary_batch(&subject, &summaries, &thresholds, window_s)?;
    stance_table::write_table(out_summary, &stance_table::schema::MC_SUMMARY, &batch, &prov)?;
    eprintln!("stance-mc merge: {subject}: {} shards, {written} simulations → {}", tables.len(), out.display());
    Ok(())
}

/// The Monte Carlo's default step (s), with ROS2: the step-size study's
/// choice (`stages/mc/proofs/convergence.sh`).
const STEP_S: f64 = 2.5e-4;

/// `--integrator NAME`.
fn parse_integrator(name: &str) -> Result<stance_body::system::Integrator, String> {
    stance_body::system::Integrator::parse(name).ok_or_else(|| format!("{name:?}: expected euler or ros2"))
}
