//! `stance-stats`: thin command-line shell around [`stance_stats`].

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::{Parser, Subcommand};
use stance_stats::analysis::{Dataset, comparison_table, correlation_table, friedman_tables, normality_table, risk_table};
use stance_table::schema::{CORRELATIONS, DESCRIBE, FRIEDMAN, GROUP_COMPARISON, NORMALITY, PAIRWISE, RISK};
use stance_table::{Provenance, read_table, write_table};

#[derive(Parser)]
#[command(
    name = "stance-stats",
    version,
    about = "Statistics over stance tables: descriptives, normality, correlations, group comparisons, Friedman, normalised injury risk"
)]
struct Args {
    #[command(subcommand)]
    command: Cmd,
}

/// The data an analysis runs on.
#[derive(clap::Args)]
struct Data {
    /// Input tables (Parquet): tables of one kind are appended (every
    /// trial's landing_metrics), different kinds joined on the key columns
    /// they share (landing_metrics with acl_metrics on subject, trial, side).
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Cohort manifest (CSV) whose columns join each row by subject (and
    /// trial), e.g. to group by `sex`.
    #[arg(long)]
    manifest: Option<PathBuf>,
    /// Average the rows per group of these text columns first, e.g.
    /// `subject` (Xu et al. 2024 takes the mean of each subject's trials).
    #[arg(long, value_delimiter = ',')]
    mean_by: Vec<String>,
    /// Only these numeric columns (default: every value column).
    #[arg(long, value_delimiter = ',')]
    variables: Vec<String>,
    /// Leave these numeric columns out.
    #[arg(long, value_delimiter = ',')]
    exclude: Vec<String>,
    /// Output table (Parquet).
    #[arg(long)]
    out: PathBuf,
}

impl Data {
    fn load(&self) -> Result<(Dataset, Provenance, bool)> {
        let mut tables = Vec::new();
        let mut synthetic = false;
        for p in &self.inputs {
            let t = read_table(p)?;
            synthetic |= t.provenance.as_ref().is_some_and(|p| p.synthetic);
            tables.push(t);
        }
        let mut ds = Dataset::from_tables(tables)?;
        if let Some(m) = &self.manifest {
            ds.join_manifest(m)?;
        }
        if !self.mean_by.is_empty() {
            ds = ds.mean_by(&self.mean_by)?;
        }
        let mut prov = Provenance::new("stance-stats", env!("CARGO_PKG_VERSION"), serde_json::json!({}));
        for p in self.inputs.iter().chain(&self.manifest) {
            prov = prov.with_input(p)?;
        }
        Ok((ds, prov, synthetic))
    }
}

#[derive(Subcommand)]
enum Cmd {
    /// n, missing, mean, SD, min, max and time of maximum of every value
    /// column of every series (trial, marker, plate) of the input tables.
    Describe {
        /// Input tables (Parquet), any stance table with subject and trial.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Output `describe` table (Parquet).
        #[arg(long)]
        out: PathBuf,
    },
    /// Shapiro–Wilk and Lilliefors-corrected Kolmogorov–Smirnov per variable.
    Normality {
        #[command(flatten)]
        data: Data,
    },
    /// Pearson r, r², P, Fisher-z 95 % CI and the line of every variable on
    /// each predictor (Xu et al. 2024's Table).
    Correlate {
        #[command(flatten)]
        data: Data,
        /// Predictor column (repeatable), e.g. aica_deg.
        #[arg(long = "predictor", required = true)]
        predictors: Vec<String>,
    },
    /// One-way ANOVA across the groups of a text column, Bonferroni alpha,
    /// Cohen's d, Hedges' g and r (McLean et al. 2008's Table 2).
    Compare {
        #[command(flatten)]
        data: Data,
        /// Grouping column (from the tables or --manifest), e.g. sex.
        #[arg(long)]
        group: String,
    },
    /// Friedman χ², Kendall's W and mean ranks across conditions within
    /// blocks; pairwise Wilcoxon signed-rank with Holm's correction.
    Friedman {
        #[command(flatten)]
        data: Data,
        #[arg(long)]
        block: String,
        #[arg(long)]
        condition: String,
        #[arg(long)]
        value: String,
        /// Also write the pairwise Wilcoxon table.
        #[arg(long)]
        out_pairwise: Option<PathBuf>,
    },
    /// Xu et al. 2024's normalised injury risk of each --risk variable against a
    /// predictor, and the balanced value where the first two cross.
    Risk {
        #[command(flatten)]
        data: Data,
        /// Risk variable (at least two), e.g. paf_n_kg and paia_deg.
        #[arg(long = "risk", required = true)]
        risks: Vec<String>,
        /// The predictor, e.g. aica_deg.
        #[arg(long)]
        against: String,
        /// Tolerance on the normalised scale for the balanced range.
        #[arg(long, default_value_t = 0.1)]
        tolerance: f64,
    },
}

fn with_params(p: Provenance, params: serde_json::Value, synthetic: bool) -> Provenance {
    Provenance { params, ..p }.synthetic(synthetic)
}

fn main() -> std::process::ExitCode {
    stance_table::cli::exit("stance-stats", real_main())
}

fn real_main() -> Result<()> {
    match Args::parse().command {
        Cmd::Describe { inputs, out } => {
            let mut rows = Vec::new();
            let mut provenance = Provenance::new("stance-stats describe", env!("CARGO_PKG_VERSION"), serde_json::json!({}));
            let mut synthetic = false;
            for input in &inputs {
                let table = read_table(input)?;
                synthetic |= table.provenance.as_ref().is_some_and(|p| p.synthetic);
                rows.extend(stance_stats::describe(&table)?);
                provenance = provenance.with_input(input)?;
            }
            if rows.is_empty() {
                bail!("the inputs have no value columns to describe");
            }
            write_table(&out, &DESCRIBE, &stance_stats::to_batch(&rows), &provenance.synthetic(synthetic))?;
        }
        Cmd::Normality { data } => {
            let (ds, prov, syn) = data.load()?;
            let vars = ds.variables(&data.variables, &data.exclude)?;
            let batch = normality_table(&ds, &vars)?;
            let params = serde_json::json!({"analysis": "normality", "mean_by": data.mean_by, "variables": vars});
            write_table(&data.out, &NORMALITY, &batch, &with_params(prov, params, syn))?;
        }
        Cmd::Correlate { data, predictors } => {
            let (ds, prov, syn) = data.load()?;
            let vars = ds.variables(&data.variables, &data.exclude)?;
            for p in &predictors {
                ds.value(p)?;
            }
            let batch = correlation_table(&ds, &predictors, &vars)?;
            let params = serde_json::json!({"analysis": "correlate", "predictors": predictors, "mean_by": data.mean_by, "variables": vars, "ci": "Fisher z, 95 %"});
            write_table(&data.out, &CORRELATIONS, &batch, &with_params(prov, params, syn))?;
        }
        Cmd::Compare { data, group } => {
            let (ds, prov, syn) = data.load()?;
            let vars = ds.variables(&data.variables, &data.exclude)?;
            let batch = comparison_table(&ds, &group, &vars)?;
            let params = serde_json::json!({"analysis": "compare", "group": group, "mean_by": data.mean_by, "variables": vars, "alpha": 0.05, "correction": "Bonferroni"});
            write_table(&data.out, &GROUP_COMPARISON, &batch, &with_params(prov, params, syn))?;
        }
        Cmd::Friedman { data, block, condition, value, out_pairwise } => {
            let (ds, prov, syn) = data.load()?;
            let (main, pairwise) = friedman_tables(&ds, &block, &condition, &value)?;
            let params = serde_json::json!({"analysis": "friedman", "block": block, "condition": condition, "value": value, "mean_by": data.mean_by, "pairwise": "Wilcoxon signed-rank, Holm"});
            let prov = with_params(prov, params, syn);
            write_table(&data.out, &FRIEDMAN, &main, &prov)?;
            if let Some(p) = out_pairwise {
                write_table(&p, &PAIRWISE, &pairwise, &prov)?;
            }
        }
        Cmd::Risk { data, risks, against, tolerance } => {
            if !(tolerance > 0.0 && tolerance < 1.0) {
                bail!("--tolerance = {tolerance}: expected a difference on the normalised 0–1 scale, e.g. 0.1");
            }
            let (ds, prov, syn) = data.load()?;
            let (batch, warnings) = risk_table(&ds, &risks, &against, tolerance)?;
            for w in &warnings {
                eprintln!("warning: {w}");
            }
            let params = serde_json::json!({"analysis": "risk", "risks": risks, "against": against, "tolerance": tolerance, "mean_by": data.mean_by, "fit": "linear", "warnings": warnings});
            write_table(&data.out, &RISK, &batch, &with_params(prov, params, syn))?;
        }
    }
    Ok(())
}
