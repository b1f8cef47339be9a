//! `stance-report`: one self-contained HTML file (inline SVG figures, inline
//! CSS, no scripts, no network) from a pipeline's tables, and each figure
//! also as its own SVG file for papers.
//!
//! Contents:
//! * cohort overview: subjects, trials by kind, whether the data are
//!   synthetic, every import warning with its file, and the manifest rows
//!   whose imported trial was not given to the report;
//! * per-trial quality control: raw and filtered vertical ground reaction
//!   with the trial's events; raw and filtered vertical coordinates of
//!   chosen markers (`--qc-marker`) with the events and the stretches the
//!   filter's gap filling interpolated shaded (the samples missing in the
//!   raw table and present in the filtered one);
//! * Xu et al. 2024-style scatter plots (its Figs. 5–8): each outcome against AICA
//!   and AROM, one point per subject (the mean of its trials, as the
//!   correlation table), the regression line, r and P — the line, r and P
//!   are the `correlations` table's, not recomputed;
//! * time-normalised curves (0–100 % of the landing phase) of hip, knee and
//!   ankle sagittal angles, moments and powers: mean ± SD band per group,
//!   trials faint;
//! * Xu et al. 2024's Fig. 9: the normalised ACL (PAF) and ankle-sprain (PAIA)
//!   risks against AICA and AROM with the risk table's fits, their crossing
//!   and the balanced range;
//! * EMG (its Fig. 3): each muscle's MVC-normalised excitation and the
//!   model's activation around initial contact, mean ± SD over trials, and
//!   for a synthetic cohort (`--truth`) the simulated muscle's own
//!   activation beside them;
//! * tables: landing metrics (mean ± SD per group), the correlation table
//!   beside Xu et al. 2024's published values, and the group comparison (F, P,
//!   Cohen's d);
//! * provenance: stance version, date, the parameters each stage ran with
//!   (from its tables' provenance), the inputs and their BLAKE3 hashes.
//!
//! Not in this version (reported, not pretended): PNG copies of the
//! figures (SVG only); the bundled cohort is written without truth tables,
//! so the default report shows no simulated activations. The figures folder is written by the stage but is
//! not a declared output of the pipeline (outputs are files), so deleting
//! a figure does not make the task stale.
//!
//! Plotting uses plotters' SVG backend, which writes text as SVG `<text>`
//! in a generic sans-serif family, so no font files are needed; HTML is
//! rendered by minijinja with auto-escaping.

mod calibration;
mod diagnosis;
mod montecarlo;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use arrow_array::Array;
use plotters::prelude::*;
use serde::Serialize;
use stance_table::io::{Table, read_table};

/// Xu et al. 2024's published table: variable, label, mean, SD, r and P with
/// AICA, r and P with AROM (P as printed).
pub const PAPER: [(&str, &str, f64, f64, f64, &str, f64, &str); 8] = [
    ("pvgrf_n_kg", "Peak VGRF (N/kg)", 36.61, 5.10, -0.591, "<0.001", -0.451, "<0.001"),
    ("ted_j_kg", "Total energy dissipation (J/kg)", 6.01, 0.77, 0.490, "<0.001", 0.687, "<0.001"),
    ("peak_ankle_sagittal_moment_nm_kg", "Ankle sagittal moment (N m/kg)", 1.61, 0.32, -0.542, "<0.001", -0.357, "<0.001"),
    ("peak_knee_sagittal_moment_nm_kg", "Knee sagittal moment (N m/kg)", 3.13, 0.56, -0.441, "<0.001", -0.284, "<0.001"),
    ("peak_hip_sagittal_moment_nm_kg", "Hip sagittal moment (N m/kg)", 1.58, 0.40, -0.253, "<0.001", -0.357, "<0.001"),
    ("paia_deg", "Ankle inversion angle (°)", 14.19, 2.74, 0.502, "<0.001", 0.600, "<0.001"),
    ("paim_nm_kg", "Ankle inversion moment (N m/kg)", 0.75, 0.23, -0.268, "<0.001", -0.138, "0.168"),
    ("paf_n_kg", "Peak ACL force (N/kg)", 14.72, 1.68, -0.554, "<0.001", -0.332, "<0.001"),
];

/// The curves plotted: column, title.
pub const CURVES: [(&str, &str); 9] = [
    ("hip_flexion_deg", "Hip flexion (°)"),
    ("knee_flexion_deg", "Knee flexion (°)"),
    ("ankle_dorsiflexion_deg", "Ankle dorsiflexion (°)"),
    ("hip_moment_z_nm_kg", "Hip moment, distal Z (N m/kg)"),
    ("knee_moment_z_nm_kg", "Knee moment, distal Z (N m/kg)"),
    ("ankle_moment_z_nm_kg", "Ankle moment, distal Z (N m/kg)"),
    ("hip_sagittal_power_w_kg", "Hip sagittal power (W/kg)"),
    ("knee_sagittal_power_w_kg", "Knee sagittal power (W/kg)"),
    ("ankle_sagittal_power_w_kg", "Ankle sagittal power (W/kg)"),
];

#[derive(Debug, Clone, Default)]
pub struct Inputs {
    pub manifest: Option<PathBuf>,
    pub metrics: Vec<PathBuf>,
    pub correlations: Option<PathBuf>,
    pub compare: Option<PathBuf>,
    /// The `normality` table (stance-stats normality): each metric's mean ±
    /// SD over all trials, for the metrics summary.
    pub normality: Option<PathBuf>,
    pub curves: Vec<PathBuf>,
    pub trials: Vec<PathBuf>,
    /// `risk` tables, one per predictor (Xu et al. 2024's Fig. 9).
    pub risk: Vec<PathBuf>,
    /// Per-trial quality control: raw (`stance-import`) and filtered force
    /// tables and the events, paired by subject and trial.
    pub forces_raw: Vec<PathBuf>,
    pub forces_filtered: Vec<PathBuf>,
    pub events: Vec<PathBuf>,
    /// `emg` tables (stance-emg): excitation and activation per muscle.
    pub emg: Vec<PathBuf>,
    /// Marker quality control: raw (`stance-import`) and filtered marker
    /// tables, paired by subject and trial, and the labels to plot (their
    /// vertical coordinate). Trials without forces (static, MVC) are left
    /// out when the force QC found any.
    pub markers_raw: Vec<PathBuf>,
    pub markers_filtered: Vec<PathBuf>,
    pub qc_markers: Vec<String>,
    /// `synth_truth` tables of a synthetic cohort (`stance-sim synth`): the
    /// simulated muscles' activations join the EMG figures.
    pub truth: Vec<PathBuf>,
    /// The manifest column that groups subjects (curves, metrics summary).
    pub group: String,
    /// `calibration_fit` tables (stance-calibrate run): Table 1 and each
    /// subject's acceptance.
    pub calibration_fit: Vec<PathBuf>,
    /// `calibration_curves` tables: each subject's overlay.
    pub calibration_curves: Vec<PathBuf>,
    /// The `group_comparison` of the calibrated models' `knee_load_peaks`
    /// (stance-stats compare): Table 2.
    pub calibration_loads: Option<PathBuf>,
    /// `sim_muscles` tables of the calibrated simulations: Fig. 2.
    pub calibration_muscles: Vec<PathBuf>,
    /// `mc_summary` tables (stance-mc): the baseline injuries by group and
    /// Fig. 3.
    pub mc_summary: Vec<PathBuf>,
    /// A `friedman` table of the Monte Carlo's series (stance-stats
    /// friedman on the summaries): Fig. 4.
    pub mc_friedman: Option<PathBuf>,
    /// `diagnosis_curves` and `diagnosis_windows` tables (stance-diagnose):
    /// the located windows per subject and their figures.
    pub diagnosis_curves: Vec<PathBuf>,
    pub diagnosis_windows: Vec<PathBuf>,
    /// `diagnosis_candidates` tables: the candidate physics per subject.
    pub diagnosis_candidates: Vec<PathBuf>,
}

/// A built report: the page and its figures (file stem, SVG).
pub struct Report {
    pub html: String,
    pub figures: Vec<(String, String)>,
}

/// One row of a wide table: keys and values by column name.
#[derive(Debug, Clone, Default)]
struct Row {
    keys: BTreeMap<String, String>,
    values: BTreeMap<String, f64>,
}

fn rows(table: &Table) -> Vec<Row> {
    let schema = table.batch.schema();
    let mut out = vec![Row::default(); table.num_rows()];
    for (i, field) in schema.fields().iter().enumerate() {
        let col = table.batch.column(i);
        if let Some(s) = col.as_any().downcast_ref::<arrow_array::StringArray>() {
            for (r, row) in out.iter_mut().enumerate() {
                if s.is_valid(r) {
                    row.keys.insert(field.name().clone(), s.value(r).to_string());
                }
            }
        } else if let Some(f) = col.as_any().downcast_ref::<arrow_array::Float64Array>() {
            for (r, row) in out.iter_mut().enumerate() {
                if f.is_valid(r) && f.value(r).is_finite() {
                    row.values.insert(field.name().clone(), f.value(r));
                }
            }
        } else if let Some(f) = col.as_any().downcast_ref::<arrow_array::Int64Array>() {
            for (r, row) in out.iter_mut().enumerate() {
                if f.is_valid(r) {
                    row.values.insert(field.name().clone(), f.value(r) as f64);
                }
            }
        } else if let Some(b) = col.as_any().downcast_ref::<arrow_array::BooleanArray>() {
            for (r, row) in out.iter_mut().enumerate() {
                if b.is_valid(r) {
                    row.keys.insert(field.name().clone(), b.value(r).to_string());
                }
            }
        }
    }
    out
}

fn read_all(paths: &[PathBuf]) -> Result<Vec<Row>> {
    let mut out = Vec::new();
    for p in paths {
        out.extend(rows(&read_table(p).with_context(|| format!("reading {}", p.display()))?));
    }
    Ok(out)
}

/// The landing-metrics summary's header and rows: per variable, "mean ± SD
/// (n)" over all trials (the normality table's) and per group (the group
/// comparison's), in the tables' variable order.
struct Summary {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

fn metrics_summary(normality: &[Row], comparison: &[Row]) -> Summary {
    let cell = |r: &Row| {
        format!(
            "{} ± {} ({})",
            fmt(r.values.get("mean").copied().unwrap_or(f64::NAN)),
            fmt(r.values.get("sd").copied().unwrap_or(f64::NAN)),
            r.values.get("n").map_or("–".into(), |n| format!("{n:.0}"))
        )
    };
    let mut variables: Vec<String> = Vec::new();
    let mut groups: Vec<String> = Vec::new();
    for r in normality.iter().chain(comparison) {
        if let Some(v) = r.keys.get("variable").filter(|v| !variables.contains(v)) {
            variables.push(v.clone());
        }
    }
    for r in comparison {
        if let Some(g) = r.keys.get("group").filter(|g| !groups.contains(g)) {
            groups.push(g.clone());
        }
    }
    let mut header = vec!["metric (trials)".to_string()];
    if !normality.is_empty() {
        header.push("all".into());
    }
    header.extend(groups.iter().cloned());
    let rows = variables
        .iter()
        .map(|v| {
            let of = |r: &&Row| r.keys.get("variable") == Some(v);
            let mut row = vec![v.clone()];
            if !normality.is_empty() {
                row.push(normality.iter().find(of).map_or("–".into(), cell));
            }
            for g in &groups {
                row.push(comparison.iter().filter(of).find(|r| r.keys.get("group") == Some(g)).map_or("–".into(), cell));
            }
            row
        })
        .collect();
    Summary { header, rows }
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd = if v.len() > 1 { (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() } else { f64::NAN };
    (m, sd)
}

/// Significant figures for tables.
fn fmt(v: f64) -> String {
    if !v.is_finite() {
        return "–".into();
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) { format!("{v:.3e}") } else { format!("{v:.3}") }
}

fn fmt_p(p: f64) -> String {
    if !p.is_finite() {
        "–".into()
    } else if p < 0.001 {
        "<0.001".into()
    } else {
        format!("{p:.3}")
    }
}

/// A scatter plot with a regression line y = slope·x + intercept.
pub fn scatter_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[(f64, f64)],
    line: Option<(f64, f64)>,
    caption: &str,
) -> Result<String> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (420, 320)).into_drawing_area();
        root.fill(&WHITE).map_err(plot)?;
        let (x0, x1) = bounds(points.iter().map(|p| p.0));
        let (y0, y1) = bounds(points.iter().map(|p| p.1));
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 15))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(52)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(plot)?;
        chart.configure_mesh().x_desc(x_label).y_desc(y_label).light_line_style(WHITE.mix(0.0)).draw().map_err(plot)?;
        chart.draw_series(points.iter().map(|&(x, y)| Circle::new((x, y), 3, RGBColor(31, 119, 180).filled()))).map_err(plot)?;
        if let Some((slope, intercept)) = line {
            chart
                .draw_series(LineSeries::new(
                    [(x0, slope * x0 + intercept), (x1, slope * x1 + intercept)],
                    RGBColor(214, 39, 40).stroke_width(2),
                ))
                .map_err(plot)?;
        }
        root.draw(&Text::new(caption.to_string(), (62, 40), ("sans-serif", 13))).map_err(plot)?;
        root.present().map_err(plot)?;
    }
    Ok(s)
}

fn bounds(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-9 + lo.abs() * 0.05);
    (lo - pad, hi + pad)
}

/// Xu et al. 2024's Fig. 9: each risk's normalised points and fitted line, the
/// crossing and the balanced range shaded.
pub fn risk_svg(
    title: &str,
    x_label: &str,
    lines: &[(String, f64, f64, Vec<(f64, f64)>)],
    balanced: (Option<f64>, Option<f64>, Option<f64>),
) -> Result<String> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (420, 320)).into_drawing_area();
        root.fill(&WHITE).map_err(plot)?;
        let (x0, x1) = bounds(lines.iter().flat_map(|l| l.3.iter().map(|p| p.0)));
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 15))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(44)
            .build_cartesian_2d(x0..x1, -0.1..1.1)
            .map_err(plot)?;
        chart.configure_mesh().x_desc(x_label).y_desc("normalised risk").light_line_style(WHITE.mix(0.0)).draw().map_err(plot)?;
        if let (Some(_), Some(lo), Some(hi)) = balanced {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(lo.max(x0), -0.1), (hi.min(x1), 1.1)],
                    RGBColor(255, 200, 0).mix(0.2).filled(),
                )))
                .map_err(plot)?;
        }
        for (k, (name, slope, intercept, pts)) in lines.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            chart.draw_series(pts.iter().map(|&(x, y)| Circle::new((x, y), 3, colour.filled()))).map_err(plot)?;
            chart
                .draw_series(LineSeries::new([(x0, slope * x0 + intercept), (x1, slope * x1 + intercept)], colour.stroke_width(2)))
                .map_err(plot)?
                .label(name.clone())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], colour.stroke_width(2)));
        }
        if let (Some(b), _, _) = balanced {
            chart.draw_series(std::iter::once(PathElement::new([(b, -0.1), (b, 1.1)], BLACK.mix(0.6)))).map_err(plot)?;
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK.mix(0.3)).draw().map_err(plot)?;
        root.present().map_err(plot)?;
    }
    Ok(s)
}

type TimeChart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// A quality-control chart against time (s): caption, axes and mesh.
fn time_chart<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    title: &str,
    x: (f64, f64),
    y: (f64, f64),
    y_label: &str,
) -> Result<TimeChart<'a, 'b>> {
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 13))
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(48)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(plot)?;
    chart.configure_mesh().x_desc("time (s)").y_desc(y_label).light_line_style(WHITE.mix(0.0)).draw().map_err(plot)?;
    Ok(chart)
}

/// A trial's raw and filtered vertical force with its events.
pub fn qc_svg(title: &str, raw: &[(f64, f64)], filtered: &[(f64, f64)], events: &[(String, f64)]) -> Result<String> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (420, 220)).into_drawing_area();
        root.fill(&WHITE).map_err(plot)?;
        let (y0, y1) = bounds(raw.iter().chain(filtered).map(|p| p.1));
        let mut chart = time_chart(&root, title, bounds(raw.iter().map(|p| p.0)), (y0, y1), "F_z (N)")?;
        chart.draw_series(LineSeries::new(raw.iter().copied(), BLACK.mix(0.35))).map_err(plot)?;
        chart.draw_series(LineSeries::new(filtered.iter().copied(), PALETTE[0].stroke_width(2))).map_err(plot)?;
        for (_, t) in events {
            chart.draw_series(std::iter::once(PathElement::new([(*t, y0), (*t, y1)], PALETTE[1].stroke_width(1)))).map_err(plot)?;
        }
        root.present().map_err(plot)?;
    }
    Ok(s)
}

/// One marker's vertical coordinate in a trial: raw samples (None where
/// the recording has a gap) and filtered ones, by time.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MarkerTrace {
    pub label: String,
    pub raw: Vec<(f64, Option<f64>)>,
    pub filtered: Vec<(f64, Option<f64>)>,
}

/// The gap-filled stretches of a trace: runs of samples missing in the raw
/// recording but present after filtering (what `stance-filter --fill-gaps`
/// interpolated), as (first time, last time).
pub fn filled_regions(t: &MarkerTrace) -> Vec<(f64, f64)> {
    let present: BTreeMap<i64, bool> = t.filtered.iter().map(|(time, v)| ((time * 1e6).round() as i64, v.is_some())).collect();
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut open: Option<(f64, f64)> = None;
    for (time, v) in &t.raw {
        let filled = v.is_none() && present.get(&((time * 1e6).round() as i64)).copied().unwrap_or(false);
        match (filled, open.as_mut()) {
            (true, Some(run)) => run.1 = *time,
            (true, None) => open = Some((*time, *time)),
            (false, Some(_)) => out.extend(open.take()),
            (false, None) => {}
        }
    }
    out.extend(open);
    out
}

/// Raw (grey) and filtered (coloured) vertical marker coordinates of a
/// trial, gap-filled stretches shaded, events as vertical lines.
pub fn marker_qc_svg(title: &str, traces: &[MarkerTrace], events: &[(String, f64)]) -> Result<String> {
    let y_label = "z (m)";
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (420, 220)).into_drawing_area();
        root.fill(&WHITE).map_err(plot)?;
        let all = || traces.iter().flat_map(|t| t.raw.iter().chain(&t.filtered));
        let (y0, y1) = bounds(all().filter_map(|p| p.1));
        let mut chart = time_chart(&root, title, bounds(all().map(|p| p.0)), (y0, y1), y_label)?;
        for t in traces {
            for (a, b) in filled_regions(t) {
                // Half a sample either side, so a one-sample gap shows.
                let h = 0.5 * t.raw.windows(2).map(|w| w[1].0 - w[0].0).next().unwrap_or(0.0);
                chart
                    .draw_series(std::iter::once(Rectangle::new([(a - h, y0), (b + h, y1)], PALETTE[1].mix(0.25).filled())))
                    .map_err(plot)?;
            }
        }
        for (k, t) in traces.iter().enumerate() {
            // Lines break at missing samples.
            for run in t.raw.split(|p| p.1.is_none()) {
                chart.draw_series(LineSeries::new(run.iter().map(|p| (p.0, p.1.unwrap_or(0.0))), BLACK.mix(0.35))).map_err(plot)?;
            }
            let colour = PALETTE[(2 + k) % PALETTE.len()];
            let mut first = true;
            for run in t.filtered.split(|p| p.1.is_none()) {
                let series = chart
                    .draw_series(LineSeries::new(run.iter().map(|p| (p.0, p.1.unwrap_or(0.0))), colour.stroke_width(2)))
                    .map_err(plot)?;
                if first && !run.is_empty() {
                    series.label(t.label.clone()).legend(move |(x, y)| PathElement::new([(x, y), (x + 14, y)], colour.stroke_width(2)));
                    first = false;
                }
            }
        }
        for (_, t) in events {
            chart.draw_series(std::iter::once(PathElement::new([(*t, y0), (*t, y1)], PALETTE[1].stroke_width(1)))).map_err(plot)?;
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK.mix(0.3)).draw().map_err(plot)?;
        root.present().map_err(plot)?;
    }
    Ok(s)
}

/// (subject, trial) → label → (time, z) for the wanted markers, nulls kept.
fn marker_series(paths: &[PathBuf], labels: &[String]) -> Result<BTreeMap<(String, String), BTreeMap<String, Vec<(f64, Option<f64>)>>>> {
    let mut out: BTreeMap<(String, String), BTreeMap<String, Vec<(f64, Option<f64>)>>> = BTreeMap::new();
    for p in paths {
        let t = read_table(p).with_context(|| format!("reading {}", p.display()))?;
        let (subject, trial, marker) = (t.str("subject")?, t.str("trial")?, t.str("marker")?);
        let (time, z) = (t.f64("time_s")?, t.f64("z_m")?);
        for r in 0..t.num_rows() {
            let label = marker.value(r);
            if !labels.iter().any(|l| l == label) || !time.is_valid(r) {
                continue;
            }
            let v = z.is_valid(r).then(|| z.value(r)).filter(|v| v.is_finite());
            out.entry((subject.value(r).to_string(), trial.value(r).to_string()))
                .or_default()
                .entry(label.to_string())
                .or_default()
                .push((time.value(r), v));
        }
    }
    Ok(out)
}

/// Mean ± SD of two sets of series over −100…400 ms (1 ms bins).
pub fn emg_svg(title: &str, excitation: &[Vec<f64>], activation: &[Vec<f64>], simulated: &[Vec<f64>]) -> Result<String> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (420, 260)).into_drawing_area();
        root.fill(&WHITE).map_err(plot)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 14))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(40)
            .build_cartesian_2d(-100.0..400.0, 0.0..1.05)
            .map_err(plot)?;
        chart
            .configure_mesh()
            .x_desc("time from initial contact (ms)")
            .y_desc("fraction of MVC")
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(plot)?;
        for (series, colour, name) in [
            (excitation, BLACK.mix(0.5), "excitation"),
            (activation, PALETTE[0].mix(1.0), "activation"),
            (simulated, PALETTE[2].mix(1.0), "simulated"),
        ] {
            if series.is_empty() {
                continue;
            }
            let (mean, band) = mean_band(series, 501, -100.0);
            chart.draw_series(std::iter::once(Polygon::new(band, colour.mix(0.2)))).map_err(plot)?;
            chart
                .draw_series(LineSeries::new(mean, colour.stroke_width(2)))
                .map_err(plot)?
                .label(name)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], colour.stroke_width(2)));
        }
        chart.draw_series(std::iter::once(PathElement::new([(0.0, 0.0), (0.0, 1.05)], PALETTE[1].stroke_width(1)))).map_err(plot)?;
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK.mix(0.3)).draw().map_err(plot)?;
        root.present().map_err(plot)?;
    }
    Ok(s)
}

/// plotters' errors (generic over the backend) as anyhow's.
fn plot<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow::anyhow!("plotting: {e}")
}

/// Mean and SD of aligned series at each index (NaN-free indices only),
/// x = index + `x0`; and the SD band's outline for a polygon.
fn mean_band(series: &[Vec<f64>], len: usize, x0: f64) -> (Vec<(f64, f64)>, Vec<(f64, f64)>) {
    let stats: Vec<(f64, f64, f64)> = (0..len)
        .filter_map(|i| {
            let v: Vec<f64> = series.iter().filter_map(|t| t.get(i).copied()).filter(|v| v.is_finite()).collect();
            if v.is_empty() {
                return None;
            }
            let (m, sd) = mean_sd(&v);
            Some((i as f64 + x0, m, if sd.is_finite() { sd } else { 0.0 }))
        })
        .collect();
    let band = stats.iter().map(|s| (s.0, s.1 + s.2)).chain(stats.iter().rev().map(|s| (s.0, s.1 - s.2))).collect();
    (stats.iter().map(|s| (s.0, s.1)).collect(), band)
}

const PALETTE: [RGBColor; 4] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(148, 103, 189)];

/// Curves over 0–100 %: every trial faint, mean ± SD band per group.
pub fn curves_svg(title: &str, groups: &[(String, Vec<Vec<f64>>)]) -> Result<String> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (420, 300)).into_drawing_area();
        root.fill(&WHITE).map_err(plot)?;
        let (y0, y1) = bounds(groups.iter().flat_map(|g| g.1.iter().flatten().copied()).filter(|v| v.is_finite()));
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 15))
            .margin(10)
            .x_label_area_size(32)
            .y_label_area_size(48)
            .build_cartesian_2d(0.0..100.0, y0..y1)
            .map_err(plot)?;
        chart.configure_mesh().x_desc("landing phase (%)").light_line_style(WHITE.mix(0.0)).draw().map_err(plot)?;
        for (k, (name, trials)) in groups.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            for t in trials {
                chart
                    .draw_series(LineSeries::new(
                        t.iter().enumerate().filter(|(_, v)| v.is_finite()).map(|(i, v)| (i as f64, *v)),
                        colour.mix(0.15),
                    ))
                    .map_err(plot)?;
            }
            let (mean, band) = mean_band(trials, 101, 0.0);
            chart.draw_series(std::iter::once(Polygon::new(band, colour.mix(0.25)))).map_err(plot)?;
            chart
                .draw_series(LineSeries::new(mean, colour.stroke_width(2)))
                .map_err(plot)?
                .label(format!("{name} (n = {})", trials.len()))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], colour.stroke_width(2)));
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK.mix(0.3)).draw().map_err(plot)?;
        root.present().map_err(plot)?;
    }
    Ok(s)
}

#[derive(Serialize)]
struct Figure {
    id: String,
    caption: String,
    svg: String,
}

#[derive(Serialize)]
struct Section {
    title: String,
    note: String,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

const TEMPLATE: &str = include_str!("index.html.j2");

/// Build the report from the inputs.
pub fn build(inputs: &Inputs) -> Result<Report> {
    let g = Gathered::read(inputs)?;
    let mut sections = overview(&g);
    let mut figures = Vec::new();
    let comparison = optional_rows(&inputs.compare)?;
    sections.extend(metrics_summary_section(&g, &comparison)?);
    if let Some((section, scatter)) = correlations(&g)? {
        sections.push(section);
        figures.extend(scatter);
    }
    figures.extend(risk_figures(&g)?);
    let (force_figures, force_trials) = force_qc(&g)?;
    figures.extend(force_figures);
    figures.extend(marker_qc(&g, &force_trials)?);
    figures.extend(emg_figures(&g)?);
    sections.extend(comparison_section(inputs, &comparison));
    figures.extend(curve_figures(&g)?);
    let (calibration_sections, calibration_figures) = calibration::parts(&g)?;
    sections.extend(calibration_sections);
    figures.extend(calibration_figures);
    let (diagnosis_sections, diagnosis_figures) = diagnosis::parts(&g)?;
    sections.extend(diagnosis_sections);
    figures.extend(diagnosis_figures);
    let (mc_sections, mc_figures) = montecarlo::parts(&g)?;
    sections.extend(mc_sections);
    figures.extend(mc_figures);
    let (provenance, date, parameters) = provenance(inputs)?;
    let mut env = minijinja::Environment::new();
    env.add_template("index.html", TEMPLATE).context("the report template")?;
    let html = env
        .get_template("index.html")?
        .render(minijinja::context! {
            version => env!("CARGO_PKG_VERSION"),
            date => date,
            sections => sections,
            figures => &figures,
            provenance => provenance,
            parameters => parameters,
            group => &inputs.group,
        })
        .context("rendering the report")?;
    Ok(Report { html, figures: figures.into_iter().map(|f| (f.id, f.svg)).collect() })
}

/// What the report's parts share: the manifest's groups and kinds, the
/// trial tables and their warnings, the gathered landing and ACL metrics,
/// each trial's events.
struct Gathered<'a> {
    inputs: &'a Inputs,
    groups: BTreeMap<String, String>,
    kinds: BTreeMap<String, usize>,
    synthetic_manifest: bool,
    /// (subject, trial, file) of every manifest row.
    listed: Vec<(String, String, String)>,
    trial_rows: Vec<Row>,
    warnings: Vec<Vec<String>>,
    synthetic_tables: bool,
    metrics: Vec<Row>,
    subjects: Vec<String>,
    events: BTreeMap<(String, String), Vec<(String, f64)>>,
}

impl<'a> Gathered<'a> {
    fn read(inputs: &'a Inputs) -> Result<Gathered<'a>> {
        // The manifest: subjects' groups and trial kinds.
        let mut groups: BTreeMap<String, String> = BTreeMap::new();
        let mut kinds: BTreeMap<String, usize> = BTreeMap::new();
        let mut synthetic_manifest = false;
        // (subject, trial, file) of every manifest row.
        let mut listed: Vec<(String, String, String)> = Vec::new();
        if let Some(m) = &inputs.manifest {
            let text = std::fs::read_to_string(m).with_context(|| format!("reading {}", m.display()))?;
            synthetic_manifest = text.lines().next().is_some_and(|l| l.starts_with('#') && l.contains("SYNTHETIC"));
            let mut reader = csv::ReaderBuilder::new().comment(Some(b'#')).from_reader(text.as_bytes());
            let header = reader.headers().with_context(|| format!("{}: header", m.display()))?.clone();
            let col = |name: &str| header.iter().position(|h| h == name);
            let (subject, kind, group) = (col("subject"), col("kind"), col(&inputs.group));
            let (trial, file) = (col("trial"), col("file"));
            let Some(subject) = subject else { bail!("{}: no `subject` column", m.display()) };
            for r in reader.records() {
                let r = r.with_context(|| format!("reading {}", m.display()))?;
                if let (Some(t), Some(f)) = (trial, file) {
                    listed.push((r[subject].to_string(), r[t].to_string(), r[f].to_string()));
                }
                if let Some(k) = kind {
                    *kinds.entry(r[k].to_string()).or_default() += 1;
                }
                if let Some(g) = group {
                    groups.insert(r[subject].to_string(), r[g].to_string());
                }
            }
        }
        // Trials and their warnings.
        let trial_rows = read_all(&inputs.trials)?;
        let mut warnings = Vec::new();
        let mut synthetic_tables = false;
        for (p, r) in inputs.trials.iter().zip(&trial_rows) {
            if let Some(w) = r.keys.get("warnings").filter(|w| !w.is_empty()) {
                for line in w.lines() {
                    warnings.push(vec![r.keys.get("file").cloned().unwrap_or_else(|| p.display().to_string()), line.to_string()]);
                }
            }
            synthetic_tables |= r.keys.get("manufacturer").is_some_and(|m| m.contains("SYNTHETIC"));
        }
        let metrics = if inputs.metrics.is_empty() {
            Vec::new()
        } else {
            let tables: Vec<Table> =
                inputs.metrics.iter().map(|p| read_table(p).with_context(|| format!("reading {}", p.display()))).collect::<Result<_>>()?;
            rows(&stance_table::gather(tables)?)
        };
        let subjects: Vec<String> = {
            let mut v: Vec<String> = metrics.iter().filter_map(|r| r.keys.get("subject").cloned()).collect();
            v.sort();
            v.dedup();
            v
        };
        // Each trial's events (label, time), read once for QC and EMG.
        let mut events: BTreeMap<(String, String), Vec<(String, f64)>> = BTreeMap::new();
        for r in read_all(&inputs.events)? {
            if let (Some(l), Some(t)) = (r.keys.get("label"), r.values.get("time_s")) {
                events
                    .entry((r.keys.get("subject").cloned().unwrap_or_default(), r.keys.get("trial").cloned().unwrap_or_default()))
                    .or_default()
                    .push((l.clone(), *t));
            }
        }
        Ok(Gathered {
            inputs,
            groups,
            kinds,
            synthetic_manifest,
            listed,
            trial_rows,
            warnings,
            synthetic_tables,
            metrics,
            subjects,
            events,
        })
    }

    fn group_of(&self, s: &str) -> String {
        self.groups.get(s).cloned().unwrap_or_else(|| "all".into())
    }

    /// The mean of a subject's trials' values of a metric.
    fn subject_mean(&self, subject: &str, column: &str) -> Option<f64> {
        let v: Vec<f64> = self
            .metrics
            .iter()
            .filter(|r| r.keys.get("subject").map(String::as_str) == Some(subject))
            .filter_map(|r| r.values.get(column).copied())
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    }
}

/// The rows of an optional table (empty when not given).
fn optional_rows(path: &Option<PathBuf>) -> Result<Vec<Row>> {
    path.as_ref()
        .map(|p| read_table(p).with_context(|| format!("reading {}", p.display())).map(|t| rows(&t)))
        .transpose()
        .map(Option::unwrap_or_default)
}

/// The cohort, import warnings and manifest rows not imported.
fn overview(g: &Gathered) -> Vec<Section> {
    let (inputs, subjects, metrics) = (g.inputs, &g.subjects, &g.metrics);
    let (kinds, listed, trial_rows) = (&g.kinds, &g.listed, &g.trial_rows);
    let (synthetic_manifest, synthetic_tables) = (g.synthetic_manifest, g.synthetic_tables);
    let warnings = g.warnings.clone();
    let mut sections = Vec::new();
    // Overview.
    let overview = Section {
        title: "Cohort".into(),
        note: if synthetic_manifest || synthetic_tables {
            "SYNTHETIC data: every recording was generated by stance, not measured.".into()
        } else {
            String::new()
        },
        header: vec!["".into(), "count".into()],
        rows: {
            let mut r = vec![
                vec!["subjects with landing metrics".into(), subjects.len().to_string()],
                vec!["landing trials".into(), metrics.len().to_string()],
                vec!["imported recordings".into(), inputs.trials.len().to_string()],
                vec!["import warnings".into(), warnings.len().to_string()],
            ];
            r.extend(kinds.iter().map(|(k, n)| vec![format!("manifest rows of kind `{k}`"), n.to_string()]));
            r
        },
    };
    sections.push(overview);
    if !warnings.is_empty() {
        sections.push(Section {
            title: "Import warnings".into(),
            note: String::new(),
            header: vec!["file".into(), "warning".into()],
            rows: warnings,
        });
    }
    // Manifest rows with no imported trial table among this report's
    // inputs (a report run by hand on part of a cohort; in a pipeline run a
    // failed import stops the report, which depends on every import).
    if !inputs.trials.is_empty() {
        let imported: std::collections::BTreeSet<(String, String)> = trial_rows
            .iter()
            .map(|r| (r.keys.get("subject").cloned().unwrap_or_default(), r.keys.get("trial").cloned().unwrap_or_default()))
            .collect();
        let missing: Vec<Vec<String>> = listed
            .iter()
            .filter(|(s, t, _)| !imported.contains(&(s.clone(), t.clone())))
            .map(|(s, t, f)| vec![f.clone(), s.clone(), t.clone()])
            .collect();
        if !missing.is_empty() {
            sections.push(Section { title: "Not imported".into(), note: "Manifest rows whose imported trial table was not given to the report (in a pipeline run a failed import stops the report; see .stance/logs).".into(), header: ["file", "subject", "trial"].map(String::from).to_vec(), rows: missing });
        }
    }
    sections
}

/// The landing-metrics summary from the statistics tables.
fn metrics_summary_section(g: &Gathered, comparison: &[Row]) -> Result<Option<Section>> {
    let inputs = g.inputs;
    let normality = optional_rows(&inputs.normality)?;
    let summary = metrics_summary(&normality, comparison);
    Ok((!summary.rows.is_empty()).then(|| Section {
        title: "Landing metrics".into(),
        note: format!("Mean ± SD (n) over trials: all from the normality table, by `{}` from the group comparison.", inputs.group),
        header: summary.header,
        rows: summary.rows,
    }))
}

/// Xu et al. 2024's correlation table beside ours, and the scatter plots.
fn correlations(g: &Gathered) -> Result<Option<(Section, Vec<Figure>)>> {
    let (inputs, subjects, metrics) = (g.inputs, &g.subjects, &g.metrics);
    let subject_mean = |s: &str, c: &str| g.subject_mean(s, c);
    let mut figures = Vec::new();
    let Some(p) = &inputs.correlations else { return Ok(None) };
    {
        let table = read_table(p).with_context(|| format!("reading {}", p.display()))?;
        // The points are what the table correlated: subject means when it
        // averaged by subject (Xu et al. 2024), trials otherwise.
        let by_subject =
            table.provenance.as_ref().is_some_and(|pr| pr.params["mean_by"].as_array().is_some_and(|a| a.iter().any(|v| v == "subject")));
        let corr = rows(&table);
        let find = |v: &str, pred: &str| {
            corr.iter().find(|r| {
                r.keys.get("variable").map(String::as_str) == Some(v) && r.keys.get("predictor").map(String::as_str) == Some(pred)
            })
        };
        let mut table_rows = Vec::new();
        for (var, label, pm, psd, ra, pa, ro, po) in PAPER {
            let (a, o) = (find(var, "aica_deg"), find(var, "arom_deg"));
            let get = |r: Option<&Row>, k: &str| r.and_then(|r| r.values.get(k).copied()).unwrap_or(f64::NAN);
            table_rows.push(vec![
                label.to_string(),
                format!("{pm} ± {psd}"),
                format!("{} ± {}", fmt(get(a, "variable_mean")), fmt(get(a, "variable_sd"))),
                format!("{ra:+.3} ({pa})"),
                format!("{:+.3} ({})", get(a, "r"), fmt_p(get(a, "p"))),
                format!("{ro:+.3} ({po})"),
                format!("{:+.3} ({})", get(o, "r"), fmt_p(get(o, "p"))),
            ]);
            for (pred, row, pred_label) in [("aica_deg", a, "AICA (°)"), ("arom_deg", o, "AROM (°)")] {
                let Some(row) = row else { continue };
                let pts: Vec<(f64, f64)> = if by_subject {
                    subjects.iter().filter_map(|s| Some((subject_mean(s, pred)?, subject_mean(s, var)?))).collect()
                } else {
                    metrics.iter().filter_map(|r| Some((*r.values.get(pred)?, *r.values.get(var)?))).collect()
                };
                if pts.is_empty() {
                    continue;
                }
                let line = match (row.values.get("slope"), row.values.get("intercept")) {
                    (Some(s), Some(i)) => Some((*s, *i)),
                    _ => None,
                };
                let caption = format!("r = {:.3}, P = {}, n = {}", get(Some(row), "r"), fmt_p(get(Some(row), "p")), get(Some(row), "n"));
                let id = format!("scatter_{var}_vs_{pred}");
                let svg = scatter_svg(&format!("{label} vs {}", &pred_label[..4]), pred_label, label, &pts, line, &caption)?;
                let unit = if by_subject { "one point per subject (the mean of its trials)" } else { "one point per trial" };
                figures.push(Figure {
                    id,
                    caption: format!("{label} against {pred_label}, {unit}; {caption} (the correlation table's)."),
                    svg,
                });
            }
        }
        let section = Section {
            title: "Correlations with AICA and AROM (Xu et al. 2024's table)".into(),
            note: if by_subject {
                "Pearson r (P) of the subject means, beside the values Xu et al. 2024 published.".into()
            } else {
                "Pearson r (P) over trials, beside the values Xu et al. 2024 published (of subject means).".into()
            },
            header: ["variable", "paper mean ± SD", "ours mean ± SD", "AICA r paper", "AICA r ours", "AROM r paper", "AROM r ours"]
                .map(String::from)
                .to_vec(),
            rows: table_rows,
        };
        Ok(Some((section, figures)))
    }
}

/// Xu et al. 2024's Fig. 9: normalised risks against the predictor, where
/// they cross, and the balanced range.
fn risk_figures(g: &Gathered) -> Result<Vec<Figure>> {
    let (inputs, subjects) = (g.inputs, &g.subjects);
    let subject_mean = |s: &str, c: &str| g.subject_mean(s, c);
    let mut figures = Vec::new();
    // Xu et al. 2024's Fig. 9: normalised risks against the predictor, where
    // they cross, and the balanced range.
    for p in &inputs.risk {
        let risk = rows(&read_table(p).with_context(|| format!("reading {}", p.display()))?);
        let Some(pred) = risk.first().and_then(|r| r.keys.get("predictor").cloned()) else { continue };
        let lines: Vec<(String, f64, f64, Vec<(f64, f64)>)> = risk
            .iter()
            .filter_map(|r| {
                let var = r.keys.get("variable")?.clone();
                let (lo, hi) = (*r.values.get("min")?, *r.values.get("max")?);
                let pts =
                    subjects.iter().filter_map(|s| Some((subject_mean(s, &pred)?, (subject_mean(s, &var)? - lo) / (hi - lo)))).collect();
                Some((var, *r.values.get("slope")?, *r.values.get("intercept")?, pts))
            })
            .collect();
        let first = &risk[0];
        let g = |k: &str| first.values.get(k).copied();
        let balanced = (g("balanced_value"), g("balanced_low"), g("balanced_high"));
        let svg = risk_svg(&format!("Normalised risk vs {pred}"), &pred, &lines, balanced)?;
        let caption = match balanced {
            (Some(b), lo, hi) => format!(
                "Normalised injury risk against {pred} (subject means; lines are the risk table's fits): the risks cross at {} {pred}, balanced range {}–{}.",
                fmt(b),
                lo.map_or("–".into(), fmt),
                hi.map_or("–".into(), fmt)
            ),
            _ => format!("Normalised injury risk against {pred}: the fitted risks do not cross within the data."),
        };
        figures.push(Figure { id: format!("risk_vs_{pred}"), caption, svg });
    }
    Ok(figures)
}

/// Per-trial quality control of the forces; the trials that have forces.
fn force_qc(g: &Gathered) -> Result<(Vec<Figure>, std::collections::BTreeSet<(String, String)>)> {
    let (inputs, events) = (g.inputs, &g.events);
    let mut figures = Vec::new();
    // Per-trial quality control: raw vs filtered vertical GRF and the events.
    let mut force_trials = std::collections::BTreeSet::new();
    if !inputs.forces_raw.is_empty() {
        let key = |r: &Row| (r.keys.get("subject").cloned().unwrap_or_default(), r.keys.get("trial").cloned().unwrap_or_default());
        // The total over the plates at each sample time.
        let series = |rows: &[Row]| -> BTreeMap<(String, String), Vec<(f64, f64)>> {
            let mut m: BTreeMap<(String, String), BTreeMap<i64, f64>> = BTreeMap::new();
            for r in rows {
                if let (Some(t), Some(f)) = (r.values.get("time_s"), r.values.get("fz_n")) {
                    *m.entry(key(r)).or_default().entry((t * 1e6).round() as i64).or_default() += f;
                }
            }
            m.into_iter().map(|(k, v)| (k, v.into_iter().map(|(t, f)| (t as f64 * 1e-6, f)).collect())).collect()
        };
        let (raw, filtered) = (series(&read_all(&inputs.forces_raw)?), series(&read_all(&inputs.forces_filtered)?));
        force_trials.extend(filtered.keys().cloned());

        for ((subject, trial), raw_series) in &raw {
            let k = (subject.clone(), trial.clone());
            let ev = events.get(&k).cloned().unwrap_or_default();
            let svg =
                qc_svg(&format!("{subject} {trial}: vertical GRF"), raw_series, filtered.get(&k).map(Vec::as_slice).unwrap_or(&[]), &ev)?;
            let ev_text = if ev.is_empty() {
                "no events".to_string()
            } else {
                ev.iter().map(|(l, t)| format!("{l} at {t:.3} s")).collect::<Vec<_>>().join(", ")
            };
            figures.push(Figure {
                id: format!("qc_{subject}_{trial}"),
                caption: format!(
                    "{subject} {trial}: vertical ground reaction summed over the plates, raw (grey) and filtered (blue); {ev_text}."
                ),
                svg,
            });
        }
    }
    Ok((figures, force_trials))
}

/// Marker quality control of the trials with forces (all, when none has).
fn marker_qc(g: &Gathered, force_trials: &std::collections::BTreeSet<(String, String)>) -> Result<Vec<Figure>> {
    let (inputs, events) = (g.inputs, &g.events);
    let mut figures = Vec::new();
    // Marker quality control: the chosen markers' vertical coordinate, raw
    // and filtered, gap-filled stretches shaded.
    if !inputs.markers_raw.is_empty() && !inputs.qc_markers.is_empty() {
        let raw = marker_series(&inputs.markers_raw, &inputs.qc_markers)?;
        let filtered = marker_series(&inputs.markers_filtered, &inputs.qc_markers)?;
        let dynamic = (!force_trials.is_empty()).then_some(&force_trials);
        for ((subject, trial), by_label) in &raw {
            let k = (subject.clone(), trial.clone());
            if dynamic.as_ref().is_some_and(|d| !d.contains(&k)) {
                continue;
            }
            let traces: Vec<MarkerTrace> = inputs
                .qc_markers
                .iter()
                .filter_map(|l| {
                    Some(MarkerTrace {
                        label: l.clone(),
                        raw: by_label.get(l)?.clone(),
                        filtered: filtered.get(&k).and_then(|m| m.get(l)).cloned().unwrap_or_default(),
                    })
                })
                .collect();
            if traces.is_empty() {
                continue;
            }
            let ev = events.get(&k).cloned().unwrap_or_default();
            let svg = marker_qc_svg(&format!("{subject} {trial}: markers, vertical"), &traces, &ev)?;
            let gaps: Vec<String> = traces
                .iter()
                .flat_map(|t| filled_regions(t).into_iter().map(move |(a, b)| format!("{} {a:.3}–{b:.3} s", t.label)))
                .collect();
            let missing: Vec<&str> = inputs.qc_markers.iter().filter(|l| !by_label.contains_key(*l)).map(String::as_str).collect();
            let mut caption = format!(
                "{subject} {trial}: vertical coordinate of {}, raw (grey) and filtered (coloured); gap-filled stretches shaded: {}.",
                traces.iter().map(|t| t.label.as_str()).collect::<Vec<_>>().join(", "),
                if gaps.is_empty() { "none".to_string() } else { gaps.join("; ") }
            );
            if !missing.is_empty() {
                caption += &format!(" Not in this trial: {}.", missing.join(", "));
            }
            figures.push(Figure { id: format!("qcm_{subject}_{trial}"), caption, svg });
        }
    }
    Ok(figures)
}

/// EMG and activations around initial contact (Xu et al. 2024's Fig. 3).
fn emg_figures(g: &Gathered) -> Result<Vec<Figure>> {
    let (inputs, events) = (g.inputs, &g.events);
    let mut figures = Vec::new();
    // EMG: the MVC-normalised excitation and the model's activation per
    // muscle around initial contact (Xu et al. 2024's Fig. 3), mean ± SD over
    // trials, aligned on each trial's Foot Strike.
    if !inputs.emg.is_empty() {
        let strike: BTreeMap<(String, String), f64> =
            events.iter().filter_map(|(k, ev)| ev.iter().find(|(l, _)| l == "Foot Strike").map(|(_, t)| (k.clone(), *t))).collect();
        // muscle → series → trial → 1 ms bins from −100 to +400 ms.
        let bins = 501usize;
        let mut per: BTreeMap<String, [Vec<Vec<f64>>; 2]> = BTreeMap::new();
        let mut trials_seen: BTreeMap<String, Vec<(String, String)>> = BTreeMap::new();
        for r in read_all(&inputs.emg)? {
            let key = (r.keys.get("subject").cloned().unwrap_or_default(), r.keys.get("trial").cloned().unwrap_or_default());
            let (Some(muscle), Some(t0), Some(t)) = (r.keys.get("muscle"), strike.get(&key), r.values.get("time_s")) else { continue };
            let i = ((t - t0) * 1e3).round() as i64 + 100;
            if !(0..bins as i64).contains(&i) {
                continue;
            }
            let seen = trials_seen.entry(muscle.clone()).or_default();
            let k = match seen.iter().position(|x| *x == key) {
                Some(k) => k,
                None => {
                    seen.push(key.clone());
                    seen.len() - 1
                }
            };
            let slot = per.entry(muscle.clone()).or_insert_with(|| [Vec::new(), Vec::new()]);
            for (s, col) in ["excitation", "activation"].iter().enumerate() {
                while slot[s].len() <= k {
                    slot[s].push(vec![f64::NAN; bins]);
                }
                if let Some(v) = r.values.get(*col) {
                    slot[s][k][i as usize] = *v;
                }
            }
        }
        // The simulation's own activations, where truth tables are given:
        // muscle → trial → bins, aligned on the same Foot Strike.
        let mut simulated: BTreeMap<String, Vec<Vec<f64>>> = BTreeMap::new();
        for p in &inputs.truth {
            let t = read_table(p).with_context(|| format!("reading {}", p.display()))?;
            let (subject, trial, time) = (t.str("subject")?, t.str("trial")?, t.f64("time_s")?);
            if t.num_rows() == 0 {
                continue;
            }
            let key = (subject.value(0).to_string(), trial.value(0).to_string());
            let Some(t0) = strike.get(&key) else { continue };
            for muscle in per.keys() {
                let Ok(a) = t.f64(&format!("activation_{muscle}")) else { continue };
                let mut bins_of = vec![f64::NAN; bins];
                for r in 0..t.num_rows() {
                    let i = ((time.value(r) - t0) * 1e3).round() as i64 + 100;
                    if (0..bins as i64).contains(&i) && a.is_valid(r) {
                        bins_of[i as usize] = a.value(r);
                    }
                }
                simulated.entry(muscle.clone()).or_default().push(bins_of);
            }
        }
        for (muscle, [exc, act]) in per {
            let sim = simulated.get(&muscle).map(Vec::as_slice).unwrap_or(&[]);
            let svg = emg_svg(&format!("{muscle}: EMG and activation"), &exc, &act, sim)?;
            let also = if sim.is_empty() {
                String::new()
            } else {
                format!(", and the simulated muscle's own activation (the synthetic cohort's truth, green; {} trials)", sim.len())
            };
            figures.push(Figure { id: format!("emg_{muscle}"), caption: format!("{muscle}: MVC-normalised EMG excitation (envelope, grey) and the model's muscle activation (Xu et al. 2024 eqs. 1–2, blue){also} from 100 ms before to 400 ms after initial contact, mean ± SD over {} trials.", exc.len()), svg });
        }
    }
    Ok(figures)
}

/// The group comparison's tests (the group means are in the summary).
fn comparison_section(inputs: &Inputs, comparison: &[Row]) -> Option<Section> {
    inputs.compare.as_ref()?;
    let mut seen = Vec::new();
    let mut table_rows = Vec::new();
    for r in comparison {
        let Some(v) = r.keys.get("variable") else { continue };
        if seen.contains(v) {
            continue;
        }
        seen.push(v.clone());
        let g = |k: &str| r.values.get(k).copied().unwrap_or(f64::NAN);
        let significant = r.keys.get("significant").is_some_and(|s| s == "true");
        table_rows.push(vec![
            v.clone(),
            fmt(g("f")),
            fmt_p(g("p")),
            if significant { "yes".into() } else { "no".into() },
            fmt(g("cohen_d")),
        ]);
    }
    Some(Section {
        title: "Group comparison".into(),
        note: "One-way ANOVA over trials (group means in the landing metrics above), significance at the Bonferroni alpha, Cohen's d between the first two groups.".into(),
        header: ["variable", "F", "P", "significant", "Cohen's d"].map(String::from).to_vec(),
        rows: table_rows,
    })
}

/// Time-normalised curves by group.
fn curve_figures(g: &Gathered) -> Result<Vec<Figure>> {
    let inputs = g.inputs;
    let group_of = |s: &str| g.group_of(s);
    let mut figures = Vec::new();
    // Curves.
    if !inputs.curves.is_empty() {
        let mut per_trial: BTreeMap<(String, String), Vec<Row>> = BTreeMap::new();
        for r in read_all(&inputs.curves)? {
            per_trial
                .entry((r.keys.get("subject").cloned().unwrap_or_default(), r.keys.get("trial").cloned().unwrap_or_default()))
                .or_default()
                .push(r);
        }
        for (column, title) in CURVES {
            let mut by_group: BTreeMap<String, Vec<Vec<f64>>> = BTreeMap::new();
            for ((subject, _), rs) in &per_trial {
                let mut curve = vec![f64::NAN; 101];
                for r in rs {
                    if let (Some(p), Some(v)) = (r.values.get("percent"), r.values.get(column))
                        && (0.0..=100.0).contains(p)
                    {
                        curve[*p as usize] = *v;
                    }
                }
                by_group.entry(group_of(subject)).or_default().push(curve);
            }
            let groups: Vec<(String, Vec<Vec<f64>>)> = by_group.into_iter().collect();
            let svg = curves_svg(title, &groups)?;
            figures.push(Figure {
                id: format!("curve_{column}"),
                caption: format!(
                    "{title} over the landing phase (initial contact to peak knee flexion): mean ± SD by `{}`, trials faint.",
                    inputs.group
                ),
                svg,
            });
        }
    }
    Ok(figures)
}

/// Every input's hash, the date, and the parameters each stage ran with.
#[allow(clippy::type_complexity)]
fn provenance(inputs: &Inputs) -> Result<(Vec<Vec<String>>, String, Vec<Vec<String>>)> {
    // Provenance.
    let mut provenance = Vec::new();
    let all_inputs: Vec<&PathBuf> = inputs
        .manifest
        .iter()
        .chain(&inputs.metrics)
        .chain(&inputs.normality)
        .chain(&inputs.correlations)
        .chain(&inputs.compare)
        .chain(&inputs.curves)
        .chain(&inputs.trials)
        .chain(&inputs.risk)
        .chain(&inputs.forces_raw)
        .chain(&inputs.forces_filtered)
        .chain(&inputs.events)
        .chain(&inputs.emg)
        .chain(&inputs.markers_raw)
        .chain(&inputs.markers_filtered)
        .chain(&inputs.truth)
        .collect();
    for p in &all_inputs {
        provenance.push(vec![p.display().to_string(), stance_table::hash::hash_file(p).map_err(plot)?]);
    }
    // The date of the report: SOURCE_DATE_EPOCH when set (reproducible
    // builds' convention), else today (UTC).
    let secs = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
        .unwrap_or_else(|| std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs()));
    let date = civil_date(secs / 86_400);
    // The parameters each stage ran with, from its tables' provenance (the
    // first table of each kind; a stage's tasks share its parameters).
    let mut parameters = Vec::new();
    // The first table of each kind; the metrics are of two kinds
    // (landing_metrics, acl_metrics), the first of each.
    let first = |paths: &[PathBuf]| paths.first().cloned().into_iter().collect::<Vec<_>>();
    let mut metric_firsts: Vec<(String, PathBuf)> = Vec::new();
    for p in &inputs.metrics {
        let name = read_table(p).with_context(|| format!("reading {}", p.display()))?.table_name.unwrap_or_default();
        if !metric_firsts.iter().any(|(n, _)| *n == name) {
            metric_firsts.push((name, p.clone()));
        }
    }
    let kinds: Vec<(&str, Vec<PathBuf>)> = vec![
        ("filtered forces", first(&inputs.forces_filtered)),
        ("EMG", first(&inputs.emg)),
        ("curves (stance-id)", first(&inputs.curves)),
        ("landing and ACL metrics (stance-id, stance-acl)", metric_firsts.into_iter().map(|(_, p)| p).collect()),
        ("normality", first(inputs.normality.as_slice())),
        ("correlations", first(inputs.correlations.as_slice())),
        ("comparison", first(inputs.compare.as_slice())),
        ("risk", first(&inputs.risk)),
        ("trial (stance-import)", first(&inputs.trials)),
        ("raw forces (stance-import)", first(&inputs.forces_raw)),
    ];
    for (what, paths) in kinds {
        for p in &paths {
            let t = read_table(p).with_context(|| format!("reading {}", p.display()))?;
            if let Some(prov) = &t.provenance {
                parameters.push(vec![
                    what.to_string(),
                    format!("{} {}", prov.stage, prov.stage_version),
                    serde_json::to_string(&prov.params).unwrap_or_default(),
                ]);
            }
        }
    }
    Ok((provenance, date, parameters))
}

/// YYYY-MM-DD of a day count since 1970-01-01 (Hinnant's civil_from_days).
fn civil_date(days: u64) -> String {
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

/// Write `index.html` and `figures/*.svg` under `dir` (each atomically).
pub fn write(report: &Report, html: &Path, figures_dir: &Path) -> Result<()> {
    stance_table::atomic::write_atomic(html, report.html.as_bytes()).map_err(plot)?;
    for (id, svg) in &report.figures {
        stance_table::atomic::write_atomic(&figures_dir.join(format!("{id}.svg")), svg.as_bytes()).map_err(plot)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates() {
        assert_eq!(civil_date(0), "1970-01-01");
        assert_eq!(civil_date(20_434), "2025-12-12");
        assert_eq!(civil_date(11_016), "2000-02-29");
    }

    #[test]
    fn filled_regions_are_the_samples_the_filter_interpolated() {
        let t = |v: &[Option<f64>]| v.iter().enumerate().map(|(k, x)| (k as f64 * 0.005, *x)).collect::<Vec<_>>();
        let trace = MarkerTrace {
            label: "RHEEL".into(),
            // Gaps at samples 2–3 (filled), 6 (filled) and 8–9 (left missing).
            raw: t(&[Some(1.0), Some(1.0), None, None, Some(1.0), Some(1.0), None, Some(1.0), None, None]),
            filtered: t(&[Some(1.0), Some(1.0), Some(1.0), Some(1.0), Some(1.0), Some(1.0), Some(1.0), Some(1.0), None, None]),
        };
        assert_eq!(filled_regions(&trace), vec![(0.010, 0.015), (0.030, 0.030)]);
        let trace_filtered = trace.filtered.clone();
        let svg = marker_qc_svg("t", &[trace], &[("Foot Strike".into(), 0.02)]).unwrap();
        assert!(svg.contains("RHEEL"));
        // Two shaded stretches: two more rectangles than the same trace unbroken.
        let whole =
            MarkerTrace { raw: trace_filtered.clone(), ..MarkerTrace { label: "RHEEL".into(), raw: vec![], filtered: trace_filtered } };
        let plain = marker_qc_svg("t", &[whole], &[("Foot Strike".into(), 0.02)]).unwrap();
        assert_eq!(svg.matches("<rect").count(), plain.matches("<rect").count() + 2);
    }

    #[test]
    fn a_scatter_has_its_points_and_line() {
        let pts: Vec<(f64, f64)> = (0..12).map(|i| (i as f64, 2.0 * i as f64 + 1.0)).collect();
        let svg = scatter_svg("y vs x", "x", "y", &pts, Some((2.0, 1.0)), "r = 1.000").unwrap();
        assert!(svg.starts_with("<svg"));
        assert_eq!(svg.matches("<circle").count(), 12);
        assert!(svg.contains("<polyline") && svg.contains("r = 1.000"));
    }

    #[test]
    fn curves_have_a_band_and_a_mean_per_group() {
        let trials = |k: f64| (0..3).map(|t| (0..101).map(|i| k * i as f64 + t as f64).collect()).collect::<Vec<Vec<f64>>>();
        let svg = curves_svg("knee", &[("soft".into(), trials(1.0)), ("stiff".into(), trials(0.5))]).unwrap();
        assert_eq!(svg.matches("<polygon").count(), 2, "one SD band per group");
        assert!(svg.contains("soft (n = 3)") && svg.contains("stiff (n = 3)"));
    }
}
