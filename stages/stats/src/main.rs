//! `stance-stats`: thin command-line shell around [`stance_stats`].

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::{Parser, Subcommand};
use stance_table::{Provenance, read_table, schema::DESCRIBE, write_table};

#[derive(Parser)]
#[command(name = "stance-stats", version, about = "Statistics over stance tables")]
struct Args {
    #[command(subcommand)]
    command: Cmd,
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
}

fn main() -> Result<()> {
    let Cmd::Describe { inputs, out } = Args::parse().command;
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
    Ok(())
}
