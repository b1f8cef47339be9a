//! `stance-filter`: thin command-line shell around [`stance_filter`].

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Parser;
use stance_filter::{Band, FilterSpec, filter_table};
use stance_table::{Provenance, read_table, write_named};

#[derive(Parser)]
#[command(
    name = "stance-filter",
    version,
    about = "Zero-lag Butterworth filtering of any stance table",
    long_about = "Reads a stance Parquet table and writes it back with every float value column \
(or --columns) filtered forward and backward (scipy.signal.sosfiltfilt with butter(ORDER, F, \
output='sos', fs=...)), separately for each series (each combination of key values: marker, \
plate, trial). The sample rate comes from time_s, which must be uniform. Missing samples stay \
missing; each run between gaps is filtered on its own.\n\nThe biomechanics 'fourth-order \
zero-lag' filter is --order 2 (a second-order design run both ways)."
)]
struct Args {
    /// Input table (Parquet).
    input: PathBuf,
    /// Output table (Parquet), written atomically.
    #[arg(long)]
    out: PathBuf,
    /// Low-pass cutoff in Hz, or `auto` for Winter's residual analysis per series and column.
    #[arg(long, group = "band")]
    lowpass: Option<String>,
    /// High-pass cutoff in Hz.
    #[arg(long, group = "band")]
    highpass: Option<f64>,
    /// Band-pass edges in Hz.
    #[arg(long, num_args = 2, value_names = ["F1", "F2"], group = "band")]
    bandpass: Option<Vec<f64>>,
    /// Band-stop edges in Hz.
    #[arg(long, num_args = 2, value_names = ["F1", "F2"], group = "band")]
    bandstop: Option<Vec<f64>>,
    /// Order of the Butterworth design (the two passes double it).
    #[arg(long, default_value_t = 2)]
    order: usize,
    /// Move the design cutoff so the two-pass −3 dB point is at the cutoff (Winter 2009).
    #[arg(long)]
    winter_correction: bool,
    /// Only filter these columns.
    #[arg(long, num_args = 1.., value_delimiter = ',')]
    columns: Option<Vec<String>>,
    /// Sample rate in Hz, instead of reading it from time_s.
    #[arg(long)]
    sample_rate: Option<f64>,
    /// Fill interior gaps of at most N samples by cubic spline before filtering (0: none).
    #[arg(long, value_name = "N", default_value_t = 0)]
    fill_gaps: usize,
    /// A run between gaps too short to filter: `error` (default), `drop` (make it missing) or `keep` (unfiltered).
    #[arg(long, default_value = "error", value_parser = ["error", "drop", "keep"])]
    short_runs: String,
    /// Also write Winter's residual analysis of every series and column to this table.
    #[arg(long, value_name = "FILE")]
    residuals: Option<PathBuf>,
}

fn main() -> std::process::ExitCode {
    stance_table::cli::exit("stance-filter", real_main())
}

fn real_main() -> Result<()> {
    let args = Args::parse();
    let auto_cutoff = args.lowpass.as_deref() == Some("auto");
    let lowpass = match args.lowpass.as_deref() {
        None => None,
        Some("auto") => Some(f64::NAN),
        Some(f) => Some(f.parse::<f64>().map_err(|_| anyhow::anyhow!("--lowpass: `{f}` is neither a frequency in Hz nor `auto`"))?),
    };
    let band = match (lowpass, args.highpass, args.bandpass, args.bandstop) {
        (Some(f), None, None, None) => Band::Lowpass(f),
        (None, Some(f), None, None) => Band::Highpass(f),
        (None, None, Some(e), None) => Band::Bandpass(e[0], e[1]),
        (None, None, None, Some(e)) => Band::Bandstop(e[0], e[1]),
        _ => bail!("give one of --lowpass F, --highpass F, --bandpass F1 F2 or --bandstop F1 F2"),
    };
    let spec = FilterSpec {
        band,
        order: args.order,
        correct_passes: args.winter_correction,
        columns: args.columns,
        sample_rate_hz: args.sample_rate,
        max_gap: args.fill_gaps,
        auto_cutoff,
        residual_report: args.residuals.is_some(),
        short_runs: match args.short_runs.as_str() {
            "drop" => stance_filter::ShortRuns::Drop,
            "keep" => stance_filter::ShortRuns::Keep,
            _ => stance_filter::ShortRuns::Error,
        },
    };
    let table = read_table(&args.input)?;
    let name = table
        .table_name
        .clone()
        .with_context(|| format!("{}: metadata `stance.table` is missing; not a stance table", args.input.display()))?;
    let (batch, report, residual_rows) = filter_table(&table, &spec)?;
    let synthetic = table.provenance.as_ref().is_some_and(|p| p.synthetic);
    let provenance = Provenance::new("stance-filter", env!("CARGO_PKG_VERSION"), report).synthetic(synthetic).with_input(&args.input)?;
    if let Some(path) = &args.residuals {
        let rows = stance_filter::residual_batch(&name, spec.order, &residual_rows);
        stance_table::write_table(path, &stance_table::schema::RESIDUALS, &rows, &provenance)?;
    }
    write_named(&args.out, &name, &batch, &provenance)?;
    Ok(())
}
