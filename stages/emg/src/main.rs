//! `stance-emg`: thin command-line shell around [`stance_emg`].

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Parser, ValueEnum};
use stance_emg::{EmgParams, MvcMethod, process};
use stance_table::schema::{EMG, EMG_PHASE};
use stance_table::{Provenance, Table, TableBuilder, read_table, write_table};

#[derive(Clone, Copy, ValueEnum)]
enum Mvc {
    /// Peak of the MVC trial's linear envelope.
    EnvelopePeak,
    /// Peak of a moving RMS of the MVC trial's band-passed signal.
    RmsPeak,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum Fallback {
    /// A muscle without an MVC trial is an error.
    Error,
    /// Normalise by the peak envelope of the trial itself (then 1 = the trial's maximum, not MVC).
    TrialPeak,
}

#[derive(Parser)]
#[command(
    name = "stance-emg",
    version,
    about = "EMG to muscle activation (Xu et al. 2024 eqs. 1-2)",
    long_about = "Reads an `analogs` table and, for each --muscle NAME=CHANNEL, removes the offset, \
band-passes 10-400 Hz (2nd-order design, 4 poles, zero lag), rectifies, low-passes at 6 Hz, normalises \
by the muscle's MVC reference (from --mvc analogs tables of MVC trials), and computes the neural \
activation u (second-order recursion, 10 ms delay) and the activation a (shape factor A). Writes an \
`emg` table; with --events, --from and --to also an `emg_phase` table of 101 points between the events."
)]
struct Args {
    /// The trial's analogs table.
    input: PathBuf,
    #[arg(long)]
    out: PathBuf,
    /// NAME=CHANNEL pairs, e.g. vastus_lateralis=EMG3.
    #[arg(long = "muscle", num_args = 1.., required = true)]
    muscles: Vec<String>,
    /// Analogs tables of MVC trials (a muscle's reference is its largest over them).
    #[arg(long, num_args = 1..)]
    mvc: Vec<PathBuf>,
    #[arg(long, value_enum, default_value = "envelope-peak")]
    mvc_method: Mvc,
    /// Window of the moving RMS (s), for --mvc-method rms-peak.
    #[arg(long, default_value_t = 0.1)]
    rms_window: f64,
    /// What to do for a muscle with no MVC recording.
    #[arg(long, value_enum, default_value = "error")]
    mvc_fallback: Fallback,
    /// Band-pass edges (Hz); the upper must be below half the sample rate.
    #[arg(long, num_args = 2, value_names = ["F1", "F2"], default_values_t = [10.0, 400.0])]
    bandpass: Vec<f64>,
    /// Electromechanical delay (s).
    #[arg(long, default_value_t = 0.010)]
    delay: f64,
    /// Recursion coefficients C1 and C2 (|C| < 1).
    #[arg(long, default_value_t = -0.9, allow_hyphen_values = true)]
    c1: f64,
    #[arg(long, default_value_t = -0.9, allow_hyphen_values = true)]
    c2: f64,
    /// Nonlinear shape factor A of the activation.
    #[arg(long, default_value_t = 1.5, allow_hyphen_values = true)]
    shape: f64,
    /// Events table for time normalisation.
    #[arg(long, requires_all = ["from", "to", "out_phase"])]
    events: Option<PathBuf>,
    /// Event starting the phase: LABEL or LABEL:CONTEXT (first occurrence).
    #[arg(long)]
    from: Option<String>,
    /// Event ending the phase: LABEL or LABEL:CONTEXT (first occurrence after --from).
    #[arg(long)]
    to: Option<String>,
    /// Where to write the 101-point `emg_phase` table.
    #[arg(long)]
    out_phase: Option<PathBuf>,
}

/// One analog channel, in sample order.
struct Channel {
    unit: String,
    time: Vec<f64>,
    values: Vec<f64>,
}

/// Rows of the `emg` table other than the signals.
#[derive(Default)]
struct Rows {
    muscle: Vec<String>,
    channel: Vec<String>,
    unit: Vec<String>,
    sample: Vec<i64>,
    time: Vec<f64>,
}

fn channel(table: &Table, name: &str) -> Result<Option<Channel>> {
    let ch = table.str("channel")?;
    let sample = table.i64("sample")?;
    let time = table.f64("time_s")?;
    let value = table.f64("value")?;
    let unit = table.str("unit")?;
    let mut rows: Vec<usize> = (0..table.num_rows()).filter(|&r| ch.value(r) == name).collect();
    if rows.is_empty() {
        return Ok(None);
    }
    rows.sort_by_key(|&r| sample.value(r));
    let values: Vec<f64> = rows.iter().map(|&r| if arrow_array::Array::is_valid(value, r) { value.value(r) } else { f64::NAN }).collect();
    Ok(Some(Channel { unit: unit.value(rows[0]).to_string(), time: rows.iter().map(|&r| time.value(r)).collect(), values }))
}

fn rate(path: &Path, t: &[f64]) -> Result<f64> {
    if t.len() < 2 || t[t.len() - 1] <= t[0] {
        bail!("{}: too few samples to know the sample rate", path.display());
    }
    Ok((t.len() - 1) as f64 / (t[t.len() - 1] - t[0]))
}

fn event_time(events: &Table, spec: &str, after: f64) -> Result<f64> {
    let (label, context) = spec.split_once(':').map_or((spec, None), |(l, c)| (l, Some(c)));
    let (l, c, t) = (events.str("label")?, events.str("context")?, events.f64("time_s")?);
    let mut best: Option<f64> = None;
    for r in 0..events.num_rows() {
        if l.value(r) == label && context.is_none_or(|x| c.value(r) == x) && t.value(r) >= after {
            best = Some(best.map_or(t.value(r), |b: f64| b.min(t.value(r))));
        }
    }
    best.with_context(|| format!("{}: no event `{spec}` at or after {after} s", events.path.display()))
}

fn main() -> std::process::ExitCode {
    stance_table::cli::exit("stance-emg", real_main())
}

fn real_main() -> Result<()> {
    let args = Args::parse();
    let params = EmgParams {
        bandpass_hz: (args.bandpass[0], args.bandpass[1]),
        delay_s: args.delay,
        c1: args.c1,
        c2: args.c2,
        shape: args.shape,
        mvc: match args.mvc_method {
            Mvc::EnvelopePeak => MvcMethod::EnvelopePeak,
            Mvc::RmsPeak => MvcMethod::RmsPeak(args.rms_window),
        },
        ..EmgParams::default()
    };
    let table = read_table(&args.input)?;
    let mvcs: Vec<Table> = args.mvc.iter().map(|p| read_table(p)).collect::<Result<_, _>>()?;
    let subject = table.str("subject")?.value(0).to_string();
    let trial = table.str("trial")?.value(0).to_string();
    let mut muscles: BTreeMap<String, String> = BTreeMap::new();
    for m in &args.muscles {
        let (name, ch) = m.split_once('=').with_context(|| format!("--muscle `{m}`: expected NAME=CHANNEL"))?;
        muscles.insert(name.to_string(), ch.to_string());
    }
    let phase = match (&args.events, &args.from, &args.to) {
        (Some(e), Some(from), Some(to)) => {
            let events = read_table(e)?;
            let t0 = event_time(&events, from, f64::MIN)?;
            let t1 = event_time(&events, to, t0)?;
            Some((t0, t1, from.clone(), to.clone()))
        }
        _ => None,
    };
    let mut cols = Rows::default();
    let mut signals: [Vec<f64>; 4] = Default::default();
    let mut phase_rows: (Vec<String>, Vec<i64>, [Vec<Option<f64>>; 4]) = Default::default();
    let mut references = serde_json::Map::new();
    for (muscle, ch) in &muscles {
        let Channel { unit, time: t, values: raw } =
            channel(&table, ch)?.with_context(|| format!("{}: muscle `{muscle}`: no analog channel `{ch}`", args.input.display()))?;
        let fs = rate(&args.input, &t)?;
        // The MVC reference: the largest over the MVC tables that hold the channel.
        let mut reference: Option<(f64, String)> = None;
        for m in &mvcs {
            if let Some(mvc_channel) = channel(m, ch)? {
                let v = stance_emg::mvc_reference(&mvc_channel.values, rate(&m.path, &mvc_channel.time)?, &params)
                    .with_context(|| format!("{}: MVC of `{muscle}` (channel `{ch}`)", m.path.display()))?;
                if reference.as_ref().is_none_or(|(r, _)| v > *r) {
                    reference = Some((v, m.path.display().to_string()));
                }
            }
        }
        let (mvc, source) = match reference {
            Some(r) => r,
            None if args.mvc_fallback == Fallback::TrialPeak => {
                let env =
                    stance_emg::envelope(&raw, fs, &params).with_context(|| format!("{}: muscle `{muscle}`", args.input.display()))?;
                (env.into_iter().fold(f64::MIN, f64::max), "trial peak (no MVC trial)".to_string())
            }
            None => bail!(
                "{}: muscle `{muscle}` (channel `{ch}`): no MVC recording among --mvc; add one, or choose --mvc-fallback trial-peak",
                args.input.display()
            ),
        };
        references.insert(muscle.clone(), serde_json::json!({"channel": ch, "mvc_reference": mvc, "unit": unit, "source": source}));
        let a = process(&raw, fs, mvc, &params).with_context(|| format!("{}: muscle `{muscle}` (channel `{ch}`)", args.input.display()))?;
        for (k, ti) in t.iter().enumerate() {
            cols.muscle.push(muscle.clone());
            cols.channel.push(ch.clone());
            cols.unit.push(unit.clone());
            cols.sample.push(k as i64);
            cols.time.push(*ti);
        }
        if let Some((t0, t1, ..)) = &phase {
            for (slot, series) in [&a.envelope, &a.excitation, &a.neural, &a.activation].iter().enumerate() {
                let y: Vec<Option<f64>> = series.iter().map(|v| Some(*v)).collect();
                let r = stance_filter::normalise::normalise(&t, &y, *t0, *t1, 101)
                    .with_context(|| format!("{}: muscle `{muscle}`", args.input.display()))?;
                phase_rows.2[slot].extend(r);
            }
            phase_rows.0.extend(std::iter::repeat_n(muscle.clone(), 101));
            phase_rows.1.extend(0..=100);
        }
        signals[0].extend(a.envelope);
        signals[1].extend(a.excitation);
        signals[2].extend(a.neural);
        signals[3].extend(a.activation);
    }
    let n = cols.muscle.len();
    let [env, exc, neu, act] = signals;
    let mut emg = TableBuilder::new(&EMG, n);
    emg.text("subject", &subject)?
        .text("trial", &trial)?
        .texts("muscle", &cols.muscle)?
        .texts("channel", &cols.channel)?
        .texts("unit", &cols.unit)?;
    emg.ints("sample", cols.sample)?.floats("time_s", cols.time.into_iter().map(Some))?;
    for (name, v) in [("envelope", env), ("excitation", exc), ("neural_activation", neu), ("activation", act)] {
        emg.floats(name, v.into_iter().map(Some))?;
    }
    let batch = emg.finish()?;
    let settings = serde_json::json!({
        "bandpass_hz": [params.bandpass_hz.0, params.bandpass_hz.1],
        "bandpass_design_order": params.bandpass_order,
        "envelope_hz": params.envelope_hz,
        "delay_s": params.delay_s,
        "c1": params.c1,
        "c2": params.c2,
        "shape": params.shape,
        "mvc_method": match params.mvc { MvcMethod::EnvelopePeak => "envelope_peak".to_string(), MvcMethod::RmsPeak(w) => format!("rms_peak({w} s)") },
        "muscles": references,
    });
    let synthetic = table.provenance.as_ref().is_some_and(|p| p.synthetic);
    let mut provenance = Provenance::new("stance-emg", env!("CARGO_PKG_VERSION"), settings).synthetic(synthetic).with_input(&args.input)?;
    for m in &args.mvc {
        provenance = provenance.with_input(m)?;
    }
    if let Some(e) = &args.events {
        provenance = provenance.with_input(e)?;
    }
    if let (Some((_, _, from, to)), Some(path)) = (&phase, &args.out_phase) {
        let m = phase_rows.0.len();
        let [pe, px, pn, pa] = phase_rows.2;
        let mut phases = TableBuilder::new(&EMG_PHASE, m);
        phases
            .text("subject", &subject)?
            .text("trial", &trial)?
            .texts("muscle", &phase_rows.0)?
            .text("from_event", from)?
            .text("to_event", to)?
            .ints("percent", phase_rows.1)?;
        for (name, v) in [("envelope", pe), ("excitation", px), ("neural_activation", pn), ("activation", pa)] {
            phases.floats(name, v)?;
        }
        let pb = phases.finish()?;
        write_table(path, &EMG_PHASE, &pb, &provenance)?;
    }
    write_table(&args.out, &EMG, &batch, &provenance)?;
    Ok(())
}
