//! The Monte Carlo's part of the report, after McLean et al. 2008: the
//! baseline injury percentages by group beside the study's, Fig. 3 (each
//! series' mean FD_A and M_Val, mean ± SD over the models of each group,
//! with the injury thresholds) and Fig. 4 (each series' mean rank over the
//! models from `stance-stats friedman`, with its χ² and P).
//!
//! The report computes means and SDs over models only; the counts and
//! per-model means are `stance-mc`'s summaries, the test `stance-stats
//! friedman`'s. The study's percentages are `data/published/`'s
//! transcription.

use std::collections::BTreeMap;

use anyhow::Result;
use plotters::prelude::*;

use super::calibration::{group_order, mean_sd_text, published, study_text};
use super::{Figure, Gathered, PALETTE, Row, Section, bounds, fmt, mean_sd, plot, read_all};

/// McLean et al. 2008's baseline injury percentages (see the file's header).
const STUDY: &str = include_str!("../../../data/published/mclean2008_monte_carlo.csv");

/// The series in the study's order, with Fig. 3's and 4's labels.
const SERIES: [(&str, &str); 7] = [
    ("baseline", "baseline"),
    ("hip_knee_flexion_minus_5deg", "HK flex −5°"),
    ("hip_knee_flexion_plus_5deg", "HK flex +5°"),
    ("hip_internal_rotation_minus_5deg", "hip IR −5°"),
    ("hip_internal_rotation_plus_5deg", "hip IR +5°"),
    ("hip_internal_rotation_velocity_minus_100deg_s", "IR vel −100°/s"),
    ("hip_internal_rotation_velocity_plus_100deg_s", "IR vel +100°/s"),
];

/// The label of a series at its position on a chart's x axis (none between).
fn series_label(x: &f64) -> String {
    let k = x.round();
    if (x - k).abs() < 1e-6 && k >= 0.0 { SERIES.get(k as usize).map_or(String::new(), |s| s.1.to_string()) } else { String::new() }
}

/// The sections and figures of the Monte Carlo's tables.
pub(crate) fn parts(g: &Gathered) -> Result<(Vec<Section>, Vec<Figure>)> {
    let (mut sections, mut figures) = (Vec::new(), Vec::new());
    if !g.inputs.mc_summary.is_empty() {
        let rows = read_all(&g.inputs.mc_summary)?;
        sections.push(baseline(g, &rows));
        figures.push(fig3(g, &rows)?);
    }
    if let Some(p) = &g.inputs.mc_friedman {
        let rows = read_all(std::slice::from_ref(p))?;
        let (section, figure) = fig4(&rows)?;
        sections.push(section);
        figures.push(figure);
    }
    Ok((sections, figures))
}

/// group → subject → series → row.
fn by_group<'r>(g: &Gathered, rows: &'r [Row]) -> BTreeMap<String, BTreeMap<String, BTreeMap<String, &'r Row>>> {
    let mut out: BTreeMap<String, BTreeMap<String, BTreeMap<String, &Row>>> = BTreeMap::new();
    for r in rows {
        if let (Some(s), Some(series)) = (r.keys.get("subject"), r.keys.get("series")) {
            out.entry(g.group_of(s)).or_default().entry(s.clone()).or_default().insert(series.clone(), r);
        }
    }
    out
}

fn baseline(g: &Gathered, rows: &[Row]) -> Section {
    let study = published(STUDY);
    let groups = by_group(g, rows);
    let names: Vec<String> = group_order(groups.keys()).into_iter().cloned().collect();
    let mut header = vec!["measure".to_string()];
    for gr in &names {
        header.push(format!("{gr}: mean (SD) over {} models", groups[gr].len()));
    }
    header.extend(["study male", "study female"].map(String::from));
    let mut table = Vec::new();
    for s in &study {
        let measure = s.get("measure").cloned().unwrap_or_default();
        let mut row = vec![s.get("study_label").cloned().unwrap_or_else(|| measure.clone())];
        for gr in &names {
            let v: Vec<f64> = groups[gr].values().filter_map(|m| m.get("baseline")?.values.get(&measure).copied()).collect();
            row.push(mean_sd_text(&v));
        }
        for prefix in ["male", "female"] {
            row.push(study_text(s, prefix));
        }
        table.push(row);
    }
    Section {
        title: "Monte Carlo: baseline injuries beside McLean et al. 2008".into(),
        note: "Share of each model's baseline simulations (the calibrated model, its initial conditions perturbed by the \
               subject's between-trial SDs and its knee extensors' and flexors' stimulation × N(1, 1)) whose peak over the \
               first 100 ms exceeds the injury threshold (stance-mc; valgus moment 125 N m, anterior drawer 2000 N by \
               default), mean (SD) over the models of each group; the study's columns are its reported percentages."
            .into(),
        header,
        rows: table,
    }
}

/// A panel of per-series points (mean ± SD over models) for each group,
/// and a threshold line.
fn series_panel(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    title: &str,
    groups: &[(String, Vec<Option<(f64, f64)>>)],
    threshold: Option<f64>,
) -> Result<()> {
    let ys = groups.iter().flat_map(|(_, v)| v.iter().flatten().flat_map(|(m, s)| [m - s, m + s])).chain(threshold);
    let (y0, y1) = bounds(ys.filter(|v| v.is_finite()));
    // Headroom above the data for the legend.
    let y1 = y1 + 0.35 * (y1 - y0);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 13))
        .margin(8)
        .x_label_area_size(60)
        .y_label_area_size(50)
        .build_cartesian_2d(-0.5..(SERIES.len() as f64 - 0.5), y0..y1)
        .map_err(plot)?;
    chart.configure_mesh().x_labels(SERIES.len()).x_label_formatter(&series_label).light_line_style(WHITE.mix(0.0)).draw().map_err(plot)?;
    if let Some(t) = threshold {
        chart
            .draw_series(DashedLineSeries::new([(-0.5, t), (SERIES.len() as f64 - 0.5, t)], 6, 4, RED.stroke_width(1)))
            .map_err(plot)?
            .label(format!("injury threshold {t:.0}"))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], RED.stroke_width(1)));
    }
    for (k, (name, values)) in groups.iter().enumerate() {
        let c = PALETTE[k % PALETTE.len()];
        let dx = (k as f64 - (groups.len() as f64 - 1.0) / 2.0) * 0.15;
        let points: Vec<(f64, f64, f64)> = values.iter().enumerate().filter_map(|(i, v)| v.map(|(m, s)| (i as f64 + dx, m, s))).collect();
        chart.draw_series(points.iter().map(|&(x, m, s)| PathElement::new([(x, m - s), (x, m + s)], c.stroke_width(1)))).map_err(plot)?;
        chart
            .draw_series(points.iter().map(|&(x, m, _)| Circle::new((x, m), 4, c.filled())))
            .map_err(plot)?
            .label(name.clone())
            .legend(move |(x, y)| Circle::new((x + 8, y), 4, c.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(plot)?;
    Ok(())
}

/// Fig. 3: each series' mean FD_A and M_Val, mean ± SD over models by group.
fn fig3(g: &Gathered, rows: &[Row]) -> Result<Figure> {
    let groups = by_group(g, rows);
    let names: Vec<String> = group_order(groups.keys()).into_iter().cloned().collect();
    let threshold = |k: &str| rows.iter().find_map(|r| r.values.get(k).copied());
    let per = |measure: &str| -> Vec<(String, Vec<Option<(f64, f64)>>)> {
        names
            .iter()
            .map(|gr| {
                let values = SERIES
                    .iter()
                    .map(|(series, _)| {
                        let v: Vec<f64> = groups[gr].values().filter_map(|m| m.get(*series)?.values.get(measure).copied()).collect();
                        (!v.is_empty()).then(|| {
                            let (m, s) = mean_sd(&v);
                            (m, if v.len() > 1 { s } else { 0.0 })
                        })
                    })
                    .collect();
                (format!("{gr} (n = {})", groups[gr].len()), values)
            })
            .collect()
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1100, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(plot)?;
        let root = root.titled("Monte Carlo: mean peak loads per series (McLean et al. 2008 Fig. 3)", ("sans-serif", 16)).map_err(plot)?;
        let panels = root.split_evenly((1, 2));
        series_panel(&panels[0], "A: anterior drawer FD_A (N)", &per("anterior_drawer_mean_n"), threshold("anterior_drawer_threshold_n"))?;
        series_panel(&panels[1], "B: valgus moment M_Val (N m)", &per("valgus_mean_nm"), threshold("valgus_threshold_nm"))?;
        root.present().map_err(plot)?;
    }
    Ok(Figure {
        id: "mc_fig3_peak_loads".into(),
        caption: "Each series' mean peak anterior drawer (A) and valgus moment (B) over the first 100 ms of the perturbed \
                  simulations, mean ± SD over the models of each group, with the injury thresholds (dashed)."
            .into(),
        svg,
    })
}

/// Fig. 4 and its table: each series' mean rank from the Friedman test.
fn fig4(rows: &[Row]) -> Result<(Section, Figure)> {
    let rank = |series: &str| {
        rows.iter().find(|r| r.keys.get("condition").map(String::as_str) == Some(series)).and_then(|r| r.values.get("mean_rank").copied())
    };
    let first = rows.first();
    let stat = |k: &str| first.and_then(|r| r.values.get(k).copied());
    let p = stat("p").map_or_else(
        || "= —".into(),
        |p| {
            let t = super::fmt_p(p);
            if t.starts_with('<') { t } else { format!("= {t}") }
        },
    );
    let test = format!(
        "χ² = {}, df = {}, P {p}, Kendall's W = {}, {} models",
        stat("chi2").map_or_else(|| "—".into(), fmt),
        stat("df").map_or_else(|| "—".into(), |d| format!("{d:.0}")),
        stat("kendall_w").map_or_else(|| "—".into(), fmt),
        stat("n_blocks").map_or_else(|| "—".into(), |n| format!("{n:.0}"))
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (700, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(plot)?;
        let root = root.titled("Monte Carlo: mean ranks per series (McLean et al. 2008 Fig. 4)", ("sans-serif", 16)).map_err(plot)?;
        let k = SERIES.len() as f64;
        let mut chart = ChartBuilder::on(&root)
            .caption(&test, ("sans-serif", 12))
            .margin(8)
            .x_label_area_size(60)
            .y_label_area_size(40)
            .build_cartesian_2d(-0.5..(k - 0.5), 0.0..k)
            .map_err(plot)?;
        chart
            .configure_mesh()
            .x_labels(SERIES.len())
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 {
                    SERIES.get(i as usize).map_or(String::new(), |s| s.1.to_string())
                } else {
                    String::new()
                }
            })
            .y_desc("mean rank")
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(plot)?;
        chart
            .draw_series(SERIES.iter().enumerate().filter_map(|(i, (s, _))| {
                rank(s).map(|r| Rectangle::new([(i as f64 - 0.3, 0.0), (i as f64 + 0.3, r)], PALETTE[0].filled()))
            }))
            .map_err(plot)?;
        root.present().map_err(plot)?;
    }
    let section = Section {
        title: "Monte Carlo: the series compared (Friedman, models as blocks)".into(),
        note: format!(
            "Mean rank of each series over the models (stance-stats friedman on the models' Monte Carlo summaries: the value \
             the pipeline names, e.g. valgus injuries as the study, or the mean valgus moment); {test}."
        ),
        header: vec!["series".into(), "mean rank".into()],
        rows: SERIES.iter().map(|(s, label)| vec![format!("{label} ({s})"), rank(s).map_or_else(|| "—".into(), fmt)]).collect(),
    };
    Ok((section, Figure { id: "mc_fig4_mean_ranks".into(), caption: format!("Each series' mean rank over the models; {test}."), svg }))
}
