//! `stance-filter`: zero-lag Butterworth filtering of any stance table.
//!
//! Every float value column (keys, index and time excluded, or the columns
//! named) is filtered separately within each series — each combination of
//! key values, so each marker, channel or plate of each trial. The sample
//! rate comes from the series' `time_s` (which must be uniform) unless given.
//! Missing samples (null or NaN, as an unseen marker leaves): interior gaps
//! up to `--fill-gaps N` samples are filled by cubic spline first
//! ([`gaps`]); what is left missing splits a series into runs that are
//! filtered separately, and stays missing — a gap never smears over its
//! neighbours. Every filled gap is listed in the output's provenance.
//!
//! The default pipeline follows Xu et al. 2024: the "fourth-order zero-lag"
//! Butterworth — a second-order design run forward and backward — at 10 Hz
//! for marker kinematics and 20 Hz for kinetics.

pub mod butterworth;
pub mod events;
pub mod gaps;
pub mod normalise;
pub mod residual;

use std::path::PathBuf;
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use stance_table::{Role, Table};

pub use butterworth::{Band, Sos, corrected_cutoff, design};

#[derive(Debug, Clone, PartialEq)]
pub struct FilterSpec {
    pub band: Band,
    /// Order of the design; the zero-lag result has twice this order.
    pub order: usize,
    /// Winter's cutoff correction for the two passes.
    pub correct_passes: bool,
    /// Only these columns (default: every float value column).
    pub columns: Option<Vec<String>>,
    /// Sample rate, if not to be taken from `time_s`.
    pub sample_rate_hz: Option<f64>,
    /// Fill interior gaps of at most this many samples (cubic spline) before
    /// filtering; 0 fills nothing.
    pub max_gap: usize,
    /// Low-pass each series and column at the cutoff Winter's residual
    /// analysis chooses for it (`band` must be a low-pass; its cutoff is
    /// ignored).
    pub auto_cutoff: bool,
    /// Run the residual analysis (also without `auto_cutoff`), for the report.
    pub residual_report: bool,
    /// What to do with a run of samples too short to filter.
    pub short_runs: ShortRuns,
}

/// A run between gaps shorter than the filter's padding cannot be filtered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShortRuns {
    /// Stop with an error naming the series, column and samples (default).
    #[default]
    Error,
    /// Make those samples missing (listed in the provenance).
    Drop,
    /// Keep them unfiltered (listed in the provenance).
    Keep,
}

/// One row of the residual-analysis table.
#[derive(Debug, Clone, PartialEq)]
pub struct ResidualRow {
    pub subject: String,
    pub trial: String,
    pub series: Option<String>,
    pub column: String,
    pub unit: String,
    pub chosen_cutoff_hz: Option<f64>,
    pub noise_rms: f64,
    pub noise_slope: f64,
    pub sample_rate_hz: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum FilterError {
    #[error(transparent)]
    Table(#[from] stance_table::TableError),
    #[error("{path}: series {series}: {message}")]
    Series { path: PathBuf, series: String, message: String },
    #[error("{path}: column `{column}`: {message}")]
    Column { path: PathBuf, column: String, message: String },
}

fn describe_series(s: &stance_table::Series) -> String {
    s.keys.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(", ")
}

/// Sample rate of a series from its time column; errors unless uniform.
fn sample_rate(table: &Table, time: &Float64Array, rows: &[usize], series: &str) -> Result<f64, FilterError> {
    let err = |message: String| FilterError::Series { path: table.path.clone(), series: series.to_string(), message };
    if rows.len() < 2 {
        return Err(err("fewer than two samples; no sample rate".into()));
    }
    let t: Vec<f64> = rows.iter().map(|&r| time.value(r)).collect();
    let span = t[t.len() - 1] - t[0];
    let dt = span / (t.len() - 1) as f64;
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(err(format!("time_s does not increase (from {} to {} s)", t[0], t[t.len() - 1])));
    }
    for (i, w) in t.windows(2).enumerate() {
        let step = w[1] - w[0];
        if (step - dt).abs() > 1e-6 * dt + 1e-12 {
            return Err(err(format!(
                "time_s is not uniform: step {step} s between samples {i} and {} where the mean step is {dt} s; resample first or pass --sample-rate",
                i + 1
            )));
        }
    }
    Ok(1.0 / dt)
}

/// Filter a table; returns the batch with the same schema and the effective
/// design parameters (for provenance).
pub fn filter_table(table: &Table, spec: &FilterSpec) -> Result<(RecordBatch, serde_json::Value, Vec<ResidualRow>), FilterError> {
    if spec.auto_cutoff && !matches!(spec.band, Band::Lowpass(_)) {
        return Err(FilterError::Column {
            path: table.path.clone(),
            column: "*".into(),
            message: "an automatic cutoff applies to low-pass filtering only".into(),
        });
    }
    let mut residual_rows = Vec::new();
    let targets = target_columns(table, spec)?;
    let time_col = table.columns_with_role(Role::Time).into_iter().next();
    if spec.sample_rate_hz.is_none() && time_col.is_none() {
        return Err(FilterError::Column {
            path: table.path.clone(),
            column: "time_s".into(),
            message: "missing, and no --sample-rate given".into(),
        });
    }
    let series = table.series()?;
    let mut out: Vec<Vec<Option<f64>>> = targets.iter().map(|c| table.f64(c).map(|a| a.iter().collect())).collect::<Result<_, _>>()?;
    let mut rates: Vec<f64> = Vec::new();
    let mut design_band = spec.band;
    let mut filled_report: Vec<serde_json::Value> = Vec::new();
    let mut short_report: Vec<serde_json::Value> = Vec::new();
    for s in &series {
        let label = describe_series(s);
        let fs = match spec.sample_rate_hz {
            Some(fs) => fs,
            None => sample_rate(table, table.f64(time_col.as_ref().unwrap())?, &s.rows, &label)?,
        };
        if !rates.iter().any(|r| (r - fs).abs() < 1e-9 * fs) {
            rates.push(fs);
        }
        design_band = if spec.correct_passes { spec.band.map(|f| corrected_cutoff(f, fs, spec.order, 2)) } else { spec.band };
        // With an automatic cutoff each column gets its own design below.
        let sos = if spec.auto_cutoff {
            None
        } else {
            Some(design(spec.order, design_band, fs).map_err(|e| FilterError::Series {
                path: table.path.clone(),
                series: label.clone(),
                message: e.to_string(),
            })?)
        };
        let times: Vec<f64> = match &time_col {
            Some(c) => {
                let t = table.f64(c)?;
                s.rows.iter().map(|&r| t.value(r)).collect()
            }
            None => (0..s.rows.len()).map(|k| k as f64 / fs).collect(),
        };
        for (ci, column) in targets.iter().enumerate() {
            let col = &mut out[ci];
            let mut sos = sos.clone();
            if spec.max_gap > 0 {
                let mut series: Vec<Option<f64>> = s.rows.iter().map(|&r| col[r]).collect();
                for g in gaps::fill_gaps(&mut series, &times, spec.max_gap) {
                    filled_report.push(serde_json::json!({"series": label, "column": column, "start": g.start, "samples": g.len}));
                }
                for (k, &r) in s.rows.iter().enumerate() {
                    col[r] = series[k];
                }
            }
            if spec.auto_cutoff || spec.residual_report {
                // The analysis runs on the longest run without gaps.
                let finite: Vec<bool> = s.rows.iter().map(|&r| col[r].is_some_and(f64::is_finite)).collect();
                let best = longest_run(&finite);
                let x: Vec<f64> = s.rows[best.0..best.1].iter().map(|&r| col[r].unwrap()).collect();
                let analysis = residual::residual_analysis(&x, fs, spec.order).map_err(|e| FilterError::Series {
                    path: table.path.clone(),
                    series: label.clone(),
                    message: format!("column `{column}`: residual analysis on its longest run without gaps: {e}"),
                })?;
                residual_rows.push(ResidualRow {
                    subject: s.key("subject").unwrap_or_default().to_string(),
                    trial: s.key("trial").unwrap_or_default().to_string(),
                    series: (!s.label().is_empty()).then(|| s.label()),
                    column: column.clone(),
                    unit: table.unit(column),
                    chosen_cutoff_hz: analysis.chosen_hz,
                    noise_rms: analysis.noise_rms,
                    noise_slope: analysis.noise_slope,
                    sample_rate_hz: fs,
                });
                if spec.auto_cutoff {
                    let chosen = analysis.chosen_hz.ok_or_else(|| FilterError::Series {
                        path: table.path.clone(),
                        series: label.clone(),
                        message: format!("column `{column}`: the residual never falls to the noise level; give --lowpass F"),
                    })?;
                    sos = Some(design(spec.order, Band::Lowpass(chosen), fs).map_err(|e| FilterError::Series {
                        path: table.path.clone(),
                        series: label.clone(),
                        message: e.to_string(),
                    })?);
                }
            }
            // Runs of finite samples, filtered separately.
            let sos = sos.as_ref().expect("designed above");
            for (start, end) in filter_runs(col, &s.rows, sos, spec.short_runs).map_err(|(start, end, e)| FilterError::Series {
                path: table.path.clone(),
                series: label.clone(),
                message: format!(
                    "column `{column}`: the run of samples {start}–{} between gaps: {e}; fill the gap, lower the order or pass --short-runs drop|keep",
                    end - 1
                ),
            })? {
                short_report.push(serde_json::json!({"series": label, "column": column, "start": start, "samples": end - start}));
            }
        }
    }
    let schema = table.batch.schema();
    let columns: Vec<ArrayRef> = schema
        .fields()
        .iter()
        .enumerate()
        .map(|(i, f)| match targets.iter().position(|t| t == f.name()) {
            Some(k) => Arc::new(Float64Array::from(std::mem::take(&mut out[k]))) as ArrayRef,
            None => table.batch.column(i).clone(),
        })
        .collect();
    let batch = RecordBatch::try_new(schema, columns).map_err(|e| FilterError::Column {
        path: table.path.clone(),
        column: "*".into(),
        message: e.to_string(),
    })?;
    let report = report(spec, design_band, &targets, &rates, filled_report, short_report, &residual_rows);
    Ok((batch, report, residual_rows))
}

/// The columns to filter: `--columns` (each checked to be a value column),
/// or every float value column.
fn target_columns(table: &Table, spec: &FilterSpec) -> Result<Vec<String>, FilterError> {
    let values = table.columns_with_role(Role::Value);
    let targets: Vec<String> = match &spec.columns {
        Some(cols) => {
            for c in cols {
                if !values.contains(c) {
                    return Err(FilterError::Column {
                        path: table.path.clone(),
                        column: c.clone(),
                        message: format!("not a value column of this table (value columns: {})", values.join(", ")),
                    });
                }
            }
            cols.clone()
        }
        None => values.into_iter().filter(|c| table.f64(c).is_ok()).collect(),
    };
    for c in &targets {
        table.f64(c)?;
    }
    Ok(targets)
}

/// The longest run of `true` (first of equals): [start, end).
fn longest_run(finite: &[bool]) -> (usize, usize) {
    let (mut best, mut at, mut k) = ((0, 0), 0, 0);
    while k <= finite.len() {
        if k == finite.len() || !finite[k] {
            if k - at > best.1 - best.0 {
                best = (at, k);
            }
            at = k + 1;
        }
        k += 1;
    }
    best
}

/// Filter each run of finite samples of a series (`rows` of `col`) on its
/// own; non-finite samples become missing. A run too short to filter is
/// an error (its [start, end) and why) under `ShortRuns::Error`; otherwise
/// it is dropped (`Drop`) or kept unfiltered (`Keep`) and returned.
fn filter_runs(
    col: &mut [Option<f64>],
    rows: &[usize],
    sos: &Sos,
    short_runs: ShortRuns,
) -> Result<Vec<(usize, usize)>, (usize, usize, String)> {
    let mut short = Vec::new();
    let mut start = 0;
    while start < rows.len() {
        let finite = |col: &[Option<f64>], k: usize| col[rows[k]].is_some_and(f64::is_finite);
        if !finite(col, start) {
            col[rows[start]] = None;
            start += 1;
            continue;
        }
        let mut end = start;
        while end < rows.len() && finite(col, end) {
            end += 1;
        }
        let x: Vec<f64> = rows[start..end].iter().map(|&r| col[r].unwrap()).collect();
        match sos.filtfilt(&x) {
            Ok(y) => {
                for (k, &r) in rows[start..end].iter().enumerate() {
                    col[r] = Some(y[k]);
                }
            }
            Err(e) if short_runs == ShortRuns::Error => return Err((start, end, e.to_string())),
            Err(_) => {
                short.push((start, end));
                if short_runs == ShortRuns::Drop {
                    for &r in &rows[start..end] {
                        col[r] = None;
                    }
                }
            }
        }
        start = end;
    }
    Ok(short)
}

/// The filtering's provenance: the design, the rates, the gaps filled and
/// the runs left unfiltered, the automatic cutoffs.
fn report(
    spec: &FilterSpec,
    design_band: Band,
    targets: &[String],
    rates: &[f64],
    filled_report: Vec<serde_json::Value>,
    short_report: Vec<serde_json::Value>,
    residual_rows: &[ResidualRow],
) -> serde_json::Value {
    serde_json::json!({
        "band": spec.band.name(),
        "cutoff_hz": spec.band.edges(),
        "design_cutoff_hz": design_band.edges(),
        "order": spec.order,
        "passes": 2,
        "zero_lag": true,
        "padding": "odd extension, scipy sosfiltfilt default padlen",
        "winter_correction": spec.correct_passes,
        "columns": targets,
        "sample_rates_hz": rates,
        "max_gap_samples": spec.max_gap,
        "gap_fill": "natural cubic spline through the valid samples of the segment",
        "gaps_filled": filled_report,
        "short_runs": match spec.short_runs { ShortRuns::Error => "error", ShortRuns::Drop => "drop", ShortRuns::Keep => "keep" },
        "short_runs_unfiltered": short_report,
        "automatic_cutoff": spec.auto_cutoff,
        "chosen_cutoffs_hz": residual_rows.iter().filter(|_| spec.auto_cutoff).map(|r| serde_json::json!({"series": r.series, "column": r.column, "cutoff_hz": r.chosen_cutoff_hz})).collect::<Vec<_>>(),
    })
}

/// The residual rows as a `residual_analysis` table.
pub fn residual_batch(table_name: &str, order: usize, rows: &[ResidualRow]) -> RecordBatch {
    use arrow_array::{Int64Array, StringArray};
    let s = |f: &dyn Fn(&ResidualRow) -> String| -> ArrayRef { Arc::new(StringArray::from(rows.iter().map(f).collect::<Vec<_>>())) };
    let x = |f: &dyn Fn(&ResidualRow) -> Option<f64>| -> ArrayRef { Arc::new(Float64Array::from(rows.iter().map(f).collect::<Vec<_>>())) };
    RecordBatch::try_new(
        Arc::new(stance_table::schema::RESIDUALS.arrow_schema()),
        vec![
            s(&|r| r.subject.clone()),
            s(&|r| r.trial.clone()),
            s(&|_| table_name.to_string()),
            Arc::new(StringArray::from(rows.iter().map(|r| r.series.clone()).collect::<Vec<_>>())),
            s(&|r| r.column.clone()),
            s(&|r| r.unit.clone()),
            x(&|r| r.chosen_cutoff_hz),
            x(&|r| Some(r.noise_rms)),
            x(&|r| Some(r.noise_slope)),
            x(&|r| Some(r.sample_rate_hz)),
            Arc::new(Int64Array::from(vec![order as i64; rows.len()])),
        ],
    )
    .expect("residual schema")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The −6 dB point of the two-pass filter sits at the cutoff, and with
    /// Winter's correction the −3 dB point does: checked on the response to
    /// sinusoids, away from the ends.
    #[test]
    fn two_pass_response_at_cutoff() {
        let fs = 1000.0;
        let fc = 20.0;
        let n = 4000;
        let x: Vec<f64> = (0..n).map(|i| (2.0 * std::f64::consts::PI * fc * i as f64 / fs).sin()).collect();
        let amp = |y: &[f64]| y[1000..3000].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let plain = design(2, Band::Lowpass(fc), fs).unwrap().filtfilt(&x).unwrap();
        assert!((amp(&plain) - 0.5).abs() < 2e-3, "{}", amp(&plain));
        let corrected = design(2, Band::Lowpass(corrected_cutoff(fc, fs, 2, 2)), fs).unwrap().filtfilt(&x).unwrap();
        assert!((amp(&corrected) - std::f64::consts::FRAC_1_SQRT_2).abs() < 2e-3, "{}", amp(&corrected));
    }

    #[test]
    fn bad_designs_and_short_signals_are_errors() {
        assert!(design(0, Band::Lowpass(10.0), 100.0).is_err());
        assert!(design(2, Band::Lowpass(60.0), 100.0).is_err());
        assert!(design(2, Band::Bandpass(20.0, 10.0), 100.0).is_err());
        let sos = design(2, Band::Lowpass(10.0), 100.0).unwrap();
        assert_eq!(sos.padlen(), 9);
        assert_eq!(sos.filtfilt(&[1.0; 9]), Err(butterworth::TooShort { len: 9, padlen: 9 }));
        assert!(sos.filtfilt(&[1.0; 10]).is_ok());
    }
}
