//! `stance`: the command-line front of the orchestrator.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};

use stance::cohort::Cohort;
use stance::exec::{self, RunOptions};
use stance::graph::{self, Graph};
use stance::pipeline::Pipeline;
use stance::state::{HashCache, Lock, StateDir};

#[derive(Parser)]
#[command(
    name = "stance",
    version,
    about = "Run a biomechanics pipeline over a whole cohort, make-style",
    long_about = "stance reads pipeline.toml (stages: commands with inputs, outputs and params) and a \
cohort manifest (CSV: subject, trial, file, sex, mass_kg, height_m, age_y, ...), expands each stage \
per trial, per subject or once over the cohort, and runs only what is stale: a task reruns when an \
input's content, its params, its command or its executable changed, or an output is missing or \
altered. State and logs live in OUTPUT_DIR/.stance/.",
    after_help = "Examples:\n  stance run                 run everything that is stale\n  stance status              say what is stale and why\n  stance run --dry-run       show what would run\n  stance run filter_kinetics run one stage (and what it needs)\n  stance dag --stages | dot -Tsvg > dag.svg"
)]
struct Cli {
    /// The pipeline file.
    #[arg(short, long, global = true, default_value = "pipeline.toml")]
    pipeline: PathBuf,
    /// Put outputs and run state here instead of the pipeline's output_dir.
    #[arg(long, global = true)]
    out_dir: Option<PathBuf>,
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run every stale task (or only the named stages/tasks and what they need).
    Run {
        /// Stage names or task ids (`stage/S01/T01`); default: everything.
        targets: Vec<String>,
        /// Tasks to run at once (default: the number of cores).
        #[arg(short, long)]
        jobs: Option<usize>,
        /// Keep running independent tasks after a failure.
        #[arg(short, long)]
        keep_going: bool,
        /// Show what would run, and why, without running anything.
        #[arg(short = 'n', long)]
        dry_run: bool,
        /// Also list up-to-date tasks and the reason each task runs.
        #[arg(short, long)]
        verbose: bool,
    },
    /// List every task as up to date or stale, with the reason.
    Status {
        targets: Vec<String>,
        /// Only list stale tasks.
        #[arg(long)]
        stale: bool,
    },
    /// Print the task graph (or with --stages the stage graph) as Graphviz DOT.
    Dag {
        #[arg(long)]
        stages: bool,
    },
    /// Remove the outputs of the named stages (default: all) and their state.
    Clean { targets: Vec<String> },
    /// Export a table for SPSS (.sav), Stata (.dta), R/Python (Parquet,
    /// Feather) or anything (CSV with a data dictionary): variable labels
    /// with units, value labels for categories, missing values.
    Export {
        /// The tables (Parquet): tables of one kind are appended as rows, in
        /// the order given; different kinds are joined on the key columns
        /// they share, e.g. out/id/*_metrics.parquet with
        /// out/acl/*_acl_metrics.parquet on subject, trial and side.
        #[arg(required = true)]
        tables: Vec<PathBuf>,
        /// csv, parquet, feather, sav or dta.
        #[arg(long)]
        format: String,
        /// The file to write (CSV also writes <stem>.dictionary.csv).
        #[arg(long)]
        out: PathBuf,
        /// Wide layout: spread the value columns over the levels of this
        /// index column, e.g. `percent` for 101-point curves
        /// (knee_flexion_deg_000 … _100).
        #[arg(long)]
        wide: Option<String>,
    },
    /// Print the table schema reference (Markdown).
    Schemas {
        /// Write it to this file instead of stdout.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn load(pipeline_path: &Path, out_dir: &Option<PathBuf>) -> Result<(Pipeline, Graph)> {
    let mut pipeline = Pipeline::load(pipeline_path)?;
    if let Some(dir) = out_dir {
        pipeline.output_dir = dir.to_string_lossy().into_owned();
    }
    let manifest = pipeline.root.join(&pipeline.manifest);
    let cohort = Cohort::load(&manifest)?;
    let graph = graph::build(&pipeline, &cohort).with_context(|| format!("{}: invalid pipeline", pipeline_path.display()))?;
    Ok((pipeline, graph))
}

fn select(graph: &Graph, targets: &[String]) -> Result<Option<BTreeSet<usize>>> {
    if targets.is_empty() {
        return Ok(None);
    }
    let mut roots = Vec::new();
    for target in targets {
        let matched: Vec<usize> =
            (0..graph.tasks.len()).filter(|&i| graph.tasks[i].stage == *target || graph.tasks[i].id == *target).collect();
        if matched.is_empty() {
            bail!("`{target}` is neither a stage nor a task of this pipeline (see `stance status`)");
        }
        roots.extend(matched);
    }
    Ok(Some(exec::with_upstream(graph, roots)))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match real_main(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("{}", stance_table::cli::error_line("stance", &e));
            ExitCode::from(2)
        }
    }
}

fn real_main(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Cmd::Run { targets, jobs, keep_going, dry_run, verbose } => {
            let (pipeline, graph) = load(&cli.pipeline, &cli.out_dir)?;
            let selected = select(&graph, &targets)?;
            let state = StateDir::new(&pipeline);
            let _lock = if dry_run { None } else { Some(Lock::acquire(&state.dir)?) };
            let mut cache = HashCache::load(&state.dir);
            let interrupted = Arc::new(AtomicBool::new(false));
            {
                let flag = interrupted.clone();
                ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst)).context("cannot install the Ctrl-C handler")?;
            }
            let options = RunOptions {
                jobs: jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
                keep_going,
                dry_run,
                verbose,
                selected,
            };
            let summary = exec::run(&graph, &state, &mut cache, &options, interrupted)?;
            if !dry_run {
                cache.save(&state.dir)?;
            }
            if dry_run {
                return Ok(ExitCode::SUCCESS);
            }
            if summary.not_run > 0 {
                println!(
                    "{} not run ({})",
                    summary.not_run,
                    if summary.interrupted {
                        "interrupted"
                    } else {
                        "an upstream task failed or the run stopped at the first failure; --keep-going runs what it can"
                    }
                );
            }
            println!("{}", summary.line());
            Ok(if summary.interrupted {
                ExitCode::from(130)
            } else if summary.failed > 0 {
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            })
        }
        Cmd::Status { targets, stale } => {
            let (pipeline, graph) = load(&cli.pipeline, &cli.out_dir)?;
            let selected = select(&graph, &targets)?;
            let state = StateDir::new(&pipeline);
            let mut cache = HashCache::load(&state.dir);
            let plan = exec::plan(&graph, &state, &mut cache, &selected)?;
            let width = plan.iter().map(|(i, _)| graph.tasks[*i].id.len()).max().unwrap_or(0);
            let mut n_stale = 0;
            for (i, reasons) in &plan {
                let id = &graph.tasks[*i].id;
                if reasons.is_empty() {
                    if !stale {
                        println!("up to date  {id}");
                    }
                } else {
                    n_stale += 1;
                    let why: Vec<String> = reasons.iter().map(ToString::to_string).collect();
                    println!("stale       {id:<width$}  {}", why.join("; "));
                }
            }
            println!("{n_stale} stale, {} up to date", plan.len() - n_stale);
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Dag { stages } => {
            let (pipeline, graph) = load(&cli.pipeline, &cli.out_dir)?;
            print!("{}", if stages { stance::dot::stages(&pipeline, &graph) } else { stance::dot::tasks(&graph) });
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Clean { targets } => {
            let (pipeline, graph) = load(&cli.pipeline, &cli.out_dir)?;
            let state = StateDir::new(&pipeline);
            let _lock = Lock::acquire(&state.dir)?;
            let mut removed = 0;
            for task in &graph.tasks {
                if !targets.is_empty() && !targets.iter().any(|t| *t == task.stage || *t == task.id) {
                    continue;
                }
                for (_, p) in &task.outputs {
                    if stance::exec::remove_output(&graph.root.join(p)) {
                        removed += 1;
                    }
                }
                state.forget(&task.id)?;
                let _ = std::fs::remove_file(state.log_path(&task.id));
                let _ = std::fs::remove_file(state.params_path(&task.id));
            }
            if targets.is_empty() {
                drop(_lock);
                let _ = std::fs::remove_dir_all(&state.dir);
            }
            println!("removed {removed} output files");
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Export { tables, format, out, wide } => {
            let Some(fmt) = stance_export::Format::parse(&format) else {
                anyhow::bail!("--format `{format}`: expected csv, parquet, feather, sav or dta");
            };
            let read: Vec<stance_table::Table> = tables.iter().map(|p| stance_table::read_table(p)).collect::<Result<_, _>>()?;
            // One provenance for the export: the first table's (a gathered
            // table has none of its own).
            let provenance = read[0].provenance.clone();
            let mut t = stance_table::gather(read)?;
            t.provenance = t.provenance.or(provenance);
            let w = stance_export::export(&t, fmt, &out, wide.as_deref())?;
            println!("wrote {} ({} rows, {} variables)", w.files.join(", "), w.rows, w.variables);
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Schemas { out } => {
            let text = stance_table::schema::reference_markdown();
            match out {
                Some(p) => stance_table::atomic::write_atomic(&p, text.as_bytes())?,
                None => print!("{text}"),
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
