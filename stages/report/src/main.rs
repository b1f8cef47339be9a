//! `stance-report`: the thin shell around [`stance_report::build`].

use std::path::PathBuf;

use anyhow::Result;
use clap::Parser;

#[derive(Parser)]
#[command(
    name = "stance-report",
    version,
    about = "A self-contained HTML report (inline SVG figures, no network) of a pipeline's tables, with each figure also as an SVG file"
)]
struct Args {
    /// The cohort manifest (groups, trial kinds, SYNTHETIC marking).
    #[arg(long)]
    manifest: Option<PathBuf>,
    /// `landing_metrics` and `acl_metrics` tables (one of each per trial),
    /// joined on subject, trial and side.
    #[arg(long, num_args = 1..)]
    metrics: Vec<PathBuf>,
    /// The `correlations` table (stance-stats correlate).
    #[arg(long)]
    correlations: Option<PathBuf>,
    /// The `group_comparison` table (stance-stats compare): the metrics'
    /// group means and the comparison.
    #[arg(long)]
    compare: Option<PathBuf>,
    /// The `normality` table (stance-stats normality): the metrics' means
    /// over all trials.
    #[arg(long)]
    normality: Option<PathBuf>,
    /// `landing_curves` tables.
    #[arg(long, num_args = 1..)]
    curves: Vec<PathBuf>,
    /// `trial` tables (stance-import), for the overview and warnings.
    #[arg(long, num_args = 1..)]
    trials: Vec<PathBuf>,
    /// `risk` tables (stance-stats risk), one per predictor: Xu et al. 2024's Fig. 9.
    #[arg(long, num_args = 1..)]
    risk: Vec<PathBuf>,
    /// Raw force tables (stance-import), for per-trial quality control.
    #[arg(long, num_args = 1..)]
    forces_raw: Vec<PathBuf>,
    /// Filtered force tables (stance-filter), paired with --forces-raw by subject and trial.
    #[arg(long, num_args = 1..)]
    forces_filtered: Vec<PathBuf>,
    /// Event tables (stance-import).
    #[arg(long, num_args = 1..)]
    events: Vec<PathBuf>,
    /// `emg` tables (stance-emg).
    #[arg(long, num_args = 1..)]
    emg: Vec<PathBuf>,
    /// Raw marker tables (stance-import), for marker quality control.
    #[arg(long, num_args = 1..)]
    markers_raw: Vec<PathBuf>,
    /// Filtered marker tables (stance-filter).
    #[arg(long, num_args = 1..)]
    markers_filtered: Vec<PathBuf>,
    /// Marker labels whose vertical coordinate the quality control plots.
    #[arg(long = "qc-marker", num_args = 1..)]
    qc_markers: Vec<String>,
    /// `synth_truth` tables of a synthetic cohort: the simulated
    /// activations join the EMG figures.
    #[arg(long, num_args = 1..)]
    truth: Vec<PathBuf>,
    /// `calibration_fit` tables (stance-calibrate run): McLean et al. 2008's
    /// Table 1 and each subject's acceptance.
    #[arg(long, num_args = 1..)]
    calibration_fit: Vec<PathBuf>,
    /// `calibration_curves` tables: each subject's calibrated simulation
    /// against the measured mean ± SD.
    #[arg(long, num_args = 1..)]
    calibration_curves: Vec<PathBuf>,
    /// The `group_comparison` table of the calibrated models' peak knee
    /// loads (stance-stats compare of knee_load_peaks): Table 2.
    #[arg(long)]
    calibration_loads: Option<PathBuf>,
    /// `sim_muscles` tables of the calibrated simulations (stance-sim run
    /// --out-muscles): Fig. 2's activations.
    #[arg(long, num_args = 1..)]
    calibration_muscles: Vec<PathBuf>,
    /// `mc_summary` tables (stance-mc run): the baseline injury
    /// percentages by group beside McLean et al. 2008's, and Fig. 3.
    #[arg(long, num_args = 1..)]
    mc_summary: Vec<PathBuf>,
    /// The `friedman` table of the Monte Carlo's series (stance-stats
    /// friedman --block subject --condition series): Fig. 4.
    #[arg(long)]
    mc_friedman: Option<PathBuf>,
    /// `diagnosis_curves` tables (stance-diagnose's curves.parquet): each
    /// located channel's predictions against the recordings.
    #[arg(long, num_args = 1..)]
    diagnosis_curves: Vec<PathBuf>,
    /// `diagnosis_windows` tables (stance-diagnose's windows.parquet).
    #[arg(long, num_args = 1..)]
    diagnosis_windows: Vec<PathBuf>,
    /// `diagnosis_candidates` tables (stance-diagnose's candidates.parquet):
    /// each subject's candidate physics, their estimates and verdicts.
    #[arg(long, num_args = 1..)]
    diagnosis_candidates: Vec<PathBuf>,
    /// The manifest column that groups subjects.
    #[arg(long, default_value = "group")]
    group: String,
    /// The page.
    #[arg(long)]
    out: PathBuf,
    /// Folder for the figures as SVG files.
    #[arg(long)]
    figures: PathBuf,
}

fn main() -> std::process::ExitCode {
    stance_table::cli::exit("stance-report", real_main())
}

fn real_main() -> Result<()> {
    let a = Args::parse();
    let inputs = stance_report::Inputs {
        manifest: a.manifest,
        metrics: a.metrics,
        correlations: a.correlations,
        compare: a.compare,
        normality: a.normality,
        curves: a.curves,
        trials: a.trials,
        risk: a.risk,
        forces_raw: a.forces_raw,
        forces_filtered: a.forces_filtered,
        events: a.events,
        emg: a.emg,
        markers_raw: a.markers_raw,
        markers_filtered: a.markers_filtered,
        qc_markers: a.qc_markers,
        truth: a.truth,
        group: a.group,
        calibration_fit: a.calibration_fit,
        calibration_curves: a.calibration_curves,
        calibration_loads: a.calibration_loads,
        calibration_muscles: a.calibration_muscles,
        mc_summary: a.mc_summary,
        mc_friedman: a.mc_friedman,
        diagnosis_curves: a.diagnosis_curves,
        diagnosis_windows: a.diagnosis_windows,
        diagnosis_candidates: a.diagnosis_candidates,
    };
    let report = stance_report::build(&inputs)?;
    stance_report::write(&report, &a.out, &a.figures)?;
    eprintln!("stance-report: {} with {} figures", a.out.display(), report.figures.len());
    Ok(())
}
