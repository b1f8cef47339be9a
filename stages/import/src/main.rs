//! `stance-import`: thin command-line shell around [`stance_import`].

use std::path::PathBuf;

use anyhow::Result;
use clap::Parser;
use stance_c3d::forceplate::WrenchOptions;
use stance_import::{ContactOptions, ImportOptions, import};
use stance_table::schema::{ANALOGS, EVENTS, FORCES, MARKERS, TRIAL_INFO};
use stance_table::{Provenance, write_table, write_table_with_metadata};

#[derive(Parser)]
#[command(
    name = "stance-import",
    version,
    about = "Import a C3D recording as stance tables",
    long_about = "Reads FILE.c3d (Intel, DEC or SGI/MIPS; integer or float) and writes into DIR: \
trial.parquet (one row: rates, counts, units, processor, manufacturer, warnings), markers.parquet \
(metres, null where invalid), analogs.parquet (scaled, each channel in its own unit), forces.parquet \
(ground reaction per force platform in the lab frame; moments about the lab origin; COP null below \
--cop-threshold) and events.parquet (the file's events, then each plate's `Force On` / `Force Off` \
detected on the unfiltered vertical force: --contact-threshold, --contact-min-duration). A file that cannot be read gives a one-line error naming it \
and leaves nothing behind."
)]
struct Args {
    /// The recording.
    file: PathBuf,
    /// Folder to write the five tables into.
    #[arg(long)]
    out: PathBuf,
    /// Subject id (default: $STANCE_SUBJECT, else the file's folder name).
    #[arg(long)]
    subject: Option<String>,
    /// Trial id (default: $STANCE_TRIAL, else the file name without extension).
    #[arg(long)]
    trial: Option<String>,
    /// |Fz| in newtons below which the centre of pressure is null.
    #[arg(long, default_value_t = 10.0)]
    cop_threshold: f64,
    /// Do not subtract the FORCE_PLATFORM:ZERO baseline.
    #[arg(long)]
    no_zero_baseline: bool,
    /// Vertical force (N) above which a plate is in contact: each plate's
    /// `Force On` / `Force Off` events, detected on the unfiltered force.
    #[arg(long, default_value_t = 10.0)]
    contact_threshold: f64,
    /// Shortest run above (or below) the threshold that makes a contact
    /// (or ends one), in seconds: a noise spike is not a contact.
    #[arg(long, default_value_t = 0.01)]
    contact_min_duration: f64,
    /// Mirror the recording across the lab's XZ plane (y → −y; marker
    /// sides and event contexts Left/Right swapped; moments as
    /// pseudovectors), so that a left-leg movement is analysed with a
    /// right-leg model. Z-up labs only.
    #[arg(long, conflicts_with = "leg")]
    mirror: bool,
    /// The leg the trial is analysed on, for a manifest's per-trial column:
    /// `right` (or `R`, or empty) as recorded, `left` (or `L`) mirrored as
    /// --mirror does, since stance's leg models are right legs.
    #[arg(long, value_name = "right|left")]
    leg: Option<String>,
}

fn main() -> std::process::ExitCode {
    stance_table::cli::exit("stance-import", run(Args::parse()))
}

fn run(args: Args) -> Result<()> {
    let subject = args
        .subject
        .or_else(|| std::env::var("STANCE_SUBJECT").ok())
        .or_else(|| args.file.parent().and_then(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "subject".into());
    let trial = args
        .trial
        .or_else(|| std::env::var("STANCE_TRIAL").ok())
        .or_else(|| args.file.file_stem().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "trial".into());
    let options = ImportOptions {
        subject,
        trial,
        wrench: WrenchOptions { cop_threshold_n: args.cop_threshold, zero_baseline: !args.no_zero_baseline },
        contact: ContactOptions { threshold_n: args.contact_threshold, min_duration_s: args.contact_min_duration },
        mirror: args.mirror || stance_import::leg_is_left(args.leg.as_deref().unwrap_or("")).map_err(|e| anyhow::anyhow!("--leg {e}"))?,
    };
    let imported = import(&args.file, &options)?;
    let mut params = serde_json::json!({
        "subject": options.subject,
        "trial": options.trial,
        "cop_threshold_n": options.wrench.cop_threshold_n,
        "zero_baseline": options.wrench.zero_baseline,
        "contact_threshold_n": options.contact.threshold_n,
        "contact_min_duration_s": options.contact.min_duration_s,
    });
    if options.mirror {
        // Only when set, so that unmirrored tables keep their provenance.
        params["mirror"] = serde_json::json!(true);
    }
    let provenance =
        Provenance::new("stance-import", env!("CARGO_PKG_VERSION"), params).synthetic(imported.synthetic).with_input(&args.file)?;
    let units = serde_json::to_string(&imported.channel_units)?;
    write_table(&args.out.join("trial.parquet"), &TRIAL_INFO, &imported.trial, &provenance)?;
    write_table(&args.out.join("markers.parquet"), &MARKERS, &imported.markers, &provenance)?;
    write_table_with_metadata(
        &args.out.join("analogs.parquet"),
        &ANALOGS,
        &imported.analogs,
        &provenance,
        &[("stance.channel_units".to_string(), units)],
    )?;
    write_table(&args.out.join("forces.parquet"), &FORCES, &imported.forces, &provenance)?;
    write_table(&args.out.join("events.parquet"), &EVENTS, &imported.events, &provenance)?;
    for w in &imported.warnings {
        eprintln!("warning: {}: {w}", args.file.display());
    }
    Ok(())
}
