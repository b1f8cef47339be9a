//! The calibration's part of the report, after McLean et al. 2008: Table 1
//! (RMS fit and prediction errors in between-trial SDs, mean (SD) over
//! subjects by sex) beside the study's, each subject's acceptance against
//! the study's criteria, Table 2 (peak stance knee loads of the calibrated
//! models by sex with `stance-stats compare`'s one-way ANOVA, Bonferroni
//! alpha and effect size r) beside the study's, Fig. 2 (the calibrated
//! activations of the hamstrings, rectus femoris and vasti by sex) and each
//! subject's overlay of the calibrated simulation on the measured mean ± SD.
//!
//! The report computes no statistic of its own here beyond means and SDs
//! over subjects; the test is `stance-stats compare`'s (checked against
//! pingouin). The study's numbers are `data/published/`'s transcriptions.

use std::collections::BTreeMap;

use anyhow::{Context, Result};
use plotters::prelude::*;

use super::{Figure, Gathered, PALETTE, Row, Section, bounds, fmt, fmt_p, mean_band, mean_sd, plot, read_all};

/// McLean et al. 2008's Table 1 (see the file's header).
const STUDY_TABLE1: &str = include_str!("../../../data/published/mclean2008_table1.csv");
/// McLean et al. 2008's Table 2 (see the file's header).
const STUDY_TABLE2: &str = include_str!("../../../data/published/mclean2008_table2.csv");

/// McLean et al. 2008's acceptance: kinematics within 1 SD, forces within
/// 2 SD (fit), predictions within 2 SD.
const ANGLE_FIT_SD: f64 = 1.0;
const FORCE_FIT_SD: f64 = 2.0;
const PREDICTION_SD: f64 = 2.0;

/// Fig. 2's muscle groups: the model's group name and the panel's title.
const FIG2_GROUPS: [(&str, &str); 3] = [("hamstrings", "A: hamstrings"), ("rectus_femoris", "B: rectus femoris"), ("vasti", "C: vasti")];

/// A published table's rows: column name → text, in file order.
pub(crate) fn published(text: &str) -> Vec<BTreeMap<String, String>> {
    let mut reader = csv::ReaderBuilder::new().comment(Some(b'#')).from_reader(text.as_bytes());
    let header = reader.headers().expect("the bundled table has a header").clone();
    reader
        .records()
        .map(|r| {
            let r = r.expect("the bundled table parses");
            header.iter().zip(r.iter()).map(|(h, v)| (h.to_string(), v.to_string())).collect()
        })
        .collect()
}

/// "mean (SD)" of values, or "—".
pub(crate) fn mean_sd_text(v: &[f64]) -> String {
    match v.len() {
        0 => "—".into(),
        1 => fmt(v[0]),
        _ => {
            let (m, s) = mean_sd(v);
            format!("{} ({})", fmt(m), fmt(s))
        }
    }
}

/// The study's "mean (SD)" from two columns of a published row.
pub(crate) fn study_text(row: &BTreeMap<String, String>, prefix: &str) -> String {
    match (row.get(&format!("{prefix}_mean")), row.get(&format!("{prefix}_sd"))) {
        (Some(m), Some(s)) => format!("{m} ({s})"),
        _ => "—".into(),
    }
}

/// The variables in the study's order (its rows first), then any others.
fn ordered(variables: impl IntoIterator<Item = String>, study: &[BTreeMap<String, String>]) -> Vec<String> {
    let mut all: Vec<String> = variables.into_iter().collect();
    all.sort();
    all.dedup();
    let mut out: Vec<String> = study.iter().filter_map(|r| r.get("variable")).filter(|v| all.contains(v)).cloned().collect();
    let rest: Vec<String> = all.into_iter().filter(|v| !out.contains(v)).collect();
    out.extend(rest);
    out
}

fn label(variable: &str, study: &[BTreeMap<String, String>]) -> String {
    study
        .iter()
        .find(|r| r.get("variable").map(String::as_str) == Some(variable))
        .and_then(|r| r.get("study_label"))
        .map_or_else(|| variable.to_string(), |l| format!("{l} — {variable}"))
}

/// Per subject and variable: the fit's RMS/SD and the mean over the
/// subject's trials of the predictions' RMS/SD; and every prediction.
struct Fits {
    fit: BTreeMap<(String, String), f64>,
    prediction: BTreeMap<(String, String), Vec<f64>>,
    /// Per subject, the trials whose prediction diverged (no finite error:
    /// left out of Table 1's means, counted as misses).
    diverged: BTreeMap<String, std::collections::BTreeSet<String>>,
    units: BTreeMap<String, String>,
}

fn fits(rows: &[Row]) -> Fits {
    let mut f = Fits { fit: BTreeMap::new(), prediction: BTreeMap::new(), diverged: BTreeMap::new(), units: BTreeMap::new() };
    for r in rows {
        if let (Some(s), Some(t), Some("prediction"), None) =
            (r.keys.get("subject"), r.keys.get("trial"), r.keys.get("kind").map(String::as_str), r.values.get("rms_sd"))
        {
            f.diverged.entry(s.clone()).or_default().insert(t.clone());
        }
        let (Some(s), Some(v), Some(kind), Some(x)) =
            (r.keys.get("subject"), r.keys.get("variable"), r.keys.get("kind"), r.values.get("rms_sd"))
        else {
            continue;
        };
        if let Some(u) = r.keys.get("unit") {
            f.units.insert(v.clone(), u.clone());
        }
        let key = (s.clone(), v.clone());
        match kind.as_str() {
            "fit" => {
                f.fit.insert(key, *x);
            }
            "prediction" => f.prediction.entry(key).or_default().push(*x),
            _ => {}
        }
    }
    f
}

/// Table 1, the per-subject acceptance, Table 2, Fig. 2 and the overlays —
/// each only where its tables were given.
pub(crate) fn parts(g: &Gathered) -> Result<(Vec<Section>, Vec<Figure>)> {
    let inputs = g.inputs;
    let mut sections = Vec::new();
    let mut figures = Vec::new();
    let study1 = published(STUDY_TABLE1);
    if !inputs.calibration_fit.is_empty() {
        let f = fits(&read_all(&inputs.calibration_fit)?);
        sections.push(table1(g, &f, &study1));
        sections.push(acceptance(g, &f));
    }
    if let Some(p) = &inputs.calibration_loads {
        let rows = rows_of(p)?;
        sections.push(table2(&rows));
    }
    if !inputs.calibration_muscles.is_empty() {
        figures.push(fig2(g)?);
    }
    if !inputs.calibration_curves.is_empty() {
        figures.extend(overlays(g, &study1)?);
    }
    Ok((sections, figures))
}

fn rows_of(p: &std::path::Path) -> Result<Vec<Row>> {
    Ok(super::rows(&stance_table::io::read_table(p).with_context(|| format!("reading {}", p.display()))?))
}

/// Group names in the study's order: men first, then women, then others
/// (sorted).
pub(crate) fn group_order<'a>(groups: impl Iterator<Item = &'a String>) -> Vec<&'a String> {
    let rank = |g: &str| match g.to_ascii_lowercase().as_str() {
        "m" | "male" | "men" => 0,
        "f" | "female" | "women" => 1,
        _ => 2,
    };
    let mut v: Vec<&String> = groups.collect();
    v.sort_by(|a, b| rank(a).cmp(&rank(b)).then(a.cmp(b)));
    v
}

/// The groups of the subjects present, sorted.
fn groups_of<'a>(g: &Gathered, subjects: impl Iterator<Item = &'a String>) -> BTreeMap<String, Vec<String>> {
    let mut out: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for s in subjects {
        let list = out.entry(g.group_of(s)).or_default();
        if !list.contains(s) {
            list.push(s.clone());
        }
    }
    out
}

fn table1(g: &Gathered, f: &Fits, study: &[BTreeMap<String, String>]) -> Section {
    let by_group = groups_of(g, f.fit.keys().map(|k| &k.0));
    let groups = group_order(by_group.keys());
    let mut header = vec!["variable".to_string()];
    for what in ["fit/SD (200 ms)", "prediction/SD (100 ms)"] {
        for gr in &groups {
            header.push(format!("{what}, {gr} (n = {})", by_group[*gr].len()));
        }
    }
    for what in ["study fit/SD", "study prediction/SD"] {
        for sex in ["male", "female"] {
            header.push(format!("{what}, {sex}"));
        }
    }
    let mut rows = Vec::new();
    for v in ordered(f.fit.keys().map(|k| k.1.clone()), study) {
        let mut row = vec![label(&v, study)];
        for gr in &groups {
            let vals: Vec<f64> = by_group[*gr].iter().filter_map(|s| f.fit.get(&(s.clone(), v.clone())).copied()).collect();
            row.push(mean_sd_text(&vals));
        }
        for gr in &groups {
            let vals: Vec<f64> = by_group[*gr]
                .iter()
                .filter_map(|s| f.prediction.get(&(s.clone(), v.clone())))
                .map(|p| p.iter().sum::<f64>() / p.len() as f64)
                .collect();
            row.push(mean_sd_text(&vals));
        }
        let srow = study.iter().find(|r| r.get("variable") == Some(&v));
        for prefix in ["fit_male", "fit_female", "pred_male", "pred_female"] {
            row.push(srow.map_or_else(|| "—".into(), |r| study_text(r, prefix)));
        }
        rows.push(row);
    }
    Section {
        title: "Calibration: Table 1 — fit and prediction errors beside McLean et al. 2008".into(),
        note: "RMS fit error: the calibrated simulation against the subject's ensemble mean over the 200 ms after heel strike, in the \
               between-trial SD averaged over those 200 samples (eq. 1's SD_j). RMS prediction error: each trial simulated from its own \
               initial conditions with the calibrated stimulation against that trial over 100 ms, averaged over the subject's trials, \
               in SD_j. Mean (SD) over the subjects of each group; the study's columns are its Table 1 (10 men, 10 women)."
            .into(),
        header,
        rows,
    }
}

/// Each subject against McLean et al.'s criteria.
fn acceptance(g: &Gathered, f: &Fits) -> Section {
    let mut subjects: Vec<&String> = f.fit.keys().map(|k| &k.0).collect();
    subjects.dedup();
    let mut rows = Vec::new();
    for s in subjects {
        let mine: Vec<(&String, f64)> = f.fit.iter().filter(|(k, _)| &k.0 == s).map(|(k, v)| (&k.1, *v)).collect();
        let is_force = |v: &str| f.units.get(v).is_some_and(|u| u == "N");
        // The largest of a kind (the first of equals).
        let worst = |force: bool| mine.iter().copied().filter(|(v, _)| is_force(v) == force).reduce(|w, x| if w.1 >= x.1 { w } else { x });
        let (angle, force) = (worst(false), worst(true));
        let preds: Vec<f64> = f.prediction.iter().filter(|(k, _)| &k.0 == s).flat_map(|(_, p)| p.iter().copied()).collect();
        let diverged = f.diverged.get(s).map_or(0, |d| d.len());
        let variables = f.units.len().max(1);
        let over = preds.iter().filter(|x| **x > PREDICTION_SD).count() + diverged * variables;
        let total = preds.len() + diverged * variables;
        let diverged_text = match f.diverged.get(s) {
            Some(d) if !d.is_empty() => format!(" ({} diverged: {})", d.len(), d.iter().cloned().collect::<Vec<_>>().join(", ")),
            _ => String::new(),
        };
        let fit_ok = angle.is_none_or(|a| a.1 <= ANGLE_FIT_SD) && force.is_none_or(|a| a.1 <= FORCE_FIT_SD);
        let text = |w: Option<(&String, f64)>| w.map_or_else(|| "—".into(), |(v, x)| format!("{} ({v})", fmt(x)));
        rows.push(vec![
            s.clone(),
            g.group_of(s),
            text(angle),
            text(force),
            format!("{over} of {total}{diverged_text}"),
            if fit_ok { "yes".into() } else { "no".into() },
        ]);
    }
    Section {
        title: "Calibration per subject".into(),
        note: format!(
            "The worst fitted variable of each kind (RMS in SD_j over 200 ms) and the predictions (trial × variable, 100 ms) above \
             {PREDICTION_SD} SD; a trial whose prediction diverged counts as a miss for every variable (and is left out of Table 1's \
             means). McLean et al. 2008 accept a fit with kinematics within {ANGLE_FIT_SD} SD and forces within \
             {FORCE_FIT_SD} SD."
        ),
        header: [
            "subject",
            "group",
            "worst angle fit/SD",
            "worst force fit/SD",
            "predictions over 2 SD",
            "fit within the study's criteria",
        ]
        .map(String::from)
        .to_vec(),
        rows,
    }
}

/// Table 2 from the `group_comparison` of the calibrated models' peaks.
fn table2(comparison: &[Row]) -> Section {
    let study = published(STUDY_TABLE2);
    let mut by_var: BTreeMap<String, Vec<&Row>> = BTreeMap::new();
    for r in comparison {
        if let Some(v) = r.keys.get("variable") {
            by_var.entry(v.clone()).or_default().push(r);
        }
    }
    let mut names: Vec<String> = comparison.iter().filter_map(|r| r.keys.get("group").cloned()).collect();
    names.sort();
    names.dedup();
    let groups = group_order(names.iter());
    let alpha = comparison.iter().find_map(|r| r.values.get("alpha_bonferroni").copied());
    let mut header = vec!["measure".to_string()];
    for gr in &groups {
        header.push(format!("{gr}: mean (SD)"));
    }
    header.extend(
        ["F", "P", &format!("significant (α = {})", alpha.map_or_else(|| "—".into(), |a| format!("{a:.4}"))), "effect size r"]
            .map(String::from),
    );
    header.extend(["study male", "study female", "study r"].map(String::from));
    let mut rows = Vec::new();
    for v in ordered(by_var.keys().cloned(), &study) {
        let rs = &by_var[&v];
        let srow = study.iter().find(|r| r.get("variable") == Some(&v));
        let unit = rs.iter().find_map(|r| r.keys.get("unit")).cloned().unwrap_or_default();
        let name = srow.and_then(|r| r.get("study_label")).map_or_else(|| v.clone(), |l| format!("{l} ({unit})"));
        let mut row = vec![name];
        for gr in &groups {
            let r = rs.iter().find(|r| r.keys.get("group") == Some(gr));
            row.push(r.map_or_else(
                || "—".into(),
                |r| match (r.values.get("mean"), r.values.get("sd")) {
                    (Some(m), Some(s)) => format!("{} ({})", fmt(*m), fmt(*s)),
                    (Some(m), None) => fmt(*m),
                    _ => "—".into(),
                },
            ));
        }
        let test = rs.first().map(|r| &r.values);
        let val = |k: &str| test.and_then(|t| t.get(k)).copied();
        row.push(val("f").map_or_else(|| "—".into(), fmt));
        row.push(val("p").map_or_else(|| "—".into(), fmt_p));
        row.push(match rs.first().and_then(|r| r.keys.get("significant")) {
            Some(s) if s == "true" => "yes".into(),
            Some(_) => "no".into(),
            None => "—".into(),
        });
        row.push(val("effect_r").map_or_else(|| "—".into(), fmt));
        for prefix in ["male", "female"] {
            row.push(srow.map_or_else(|| "—".into(), |r| study_text(r, prefix)));
        }
        row.push(srow.and_then(|r| r.get("effect_r")).cloned().unwrap_or_else(|| "—".into()));
        rows.push(row);
    }
    Section {
        title: "Calibration: Table 2 — peak stance knee loads of the calibrated models beside McLean et al. 2008".into(),
        note: "Peak external knee loads over 0–200 ms after heel strike of each subject's calibrated simulation (the knee_load_peaks \
               table: anterior drawer FD_A including the quadriceps' and hamstrings' pull; opposing peaks of the flexion–extension, \
               varus–valgus and rotation moments), one-way ANOVA for the effect of the group with the Bonferroni alpha over the \
               measures and the effect size r (stance-stats compare; signed, positive when the first group in sorted order has \
               the larger mean, where the study prints |r|); the study's columns are its Table 2."
            .into(),
        header,
        rows,
    }
}

/// One curve (and an optional band as its upper then reversed lower edge).
pub(crate) struct Series {
    pub(crate) name: String,
    pub(crate) colour: RGBColor,
    pub(crate) dashed: bool,
    pub(crate) line: Vec<(f64, f64)>,
    pub(crate) band: Vec<(f64, f64)>,
}

pub(crate) struct Panel {
    pub(crate) title: String,
    pub(crate) series: Vec<Series>,
    /// Windows (ms) shaded behind the curves.
    pub(crate) shade: Vec<(f64, f64)>,
}

/// Panels in a grid, x in ms after heel strike; a legend in the first.
pub(crate) fn panels_svg(title: &str, panels: &[Panel], columns: usize, size: (u32, u32)) -> Result<String> {
    let mut s = String::new();
    {
        let rows = panels.len().div_ceil(columns);
        let root = SVGBackend::with_string(&mut s, (size.0 * columns as u32, size.1 * rows as u32 + 30)).into_drawing_area();
        root.fill(&WHITE).map_err(plot)?;
        let root = root.titled(title, ("sans-serif", 16)).map_err(plot)?;
        for (k, (area, p)) in root.split_evenly((rows, columns)).iter().zip(panels).enumerate() {
            let x1 = p.series.iter().flat_map(|s| s.line.iter().map(|q| q.0)).fold(1.0_f64, f64::max);
            let (y0, y1) = bounds(p.series.iter().flat_map(|s| s.line.iter().chain(&s.band).map(|q| q.1)).filter(|v| v.is_finite()));
            let mut chart = ChartBuilder::on(area)
                .caption(&p.title, ("sans-serif", 13))
                .margin(6)
                .x_label_area_size(26)
                .y_label_area_size(44)
                .build_cartesian_2d(0.0..x1, y0..y1)
                .map_err(plot)?;
            chart.configure_mesh().x_desc("ms after heel strike").light_line_style(WHITE.mix(0.0)).draw().map_err(plot)?;
            chart
                .draw_series(p.shade.iter().map(|&(a, b)| Rectangle::new([(a, y0), (b, y1)], RGBColor(255, 200, 60).mix(0.35).filled())))
                .map_err(plot)?;
            for se in &p.series {
                if !se.band.is_empty() {
                    chart.draw_series(std::iter::once(Polygon::new(se.band.clone(), se.colour.mix(0.2)))).map_err(plot)?;
                }
                let style = se.colour.stroke_width(2);
                let drawn = if se.dashed {
                    chart.draw_series(DashedLineSeries::new(se.line.clone(), 5, 4, style)).map_err(plot)?
                } else {
                    chart.draw_series(LineSeries::new(se.line.clone(), style)).map_err(plot)?
                };
                if k == 0 {
                    let c = se.colour;
                    drawn.label(&se.name).legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], c.stroke_width(2)));
                }
            }
            if k == 0 {
                chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK.mix(0.3)).draw().map_err(plot)?;
            }
        }
        root.present().map_err(plot)?;
    }
    Ok(s)
}

/// Fig. 2: each subject's group activation (mean over the group's muscles)
/// at 1 ms, mean ± SD over the subjects of each group.
fn fig2(g: &Gathered) -> Result<Figure> {
    // (subject, muscle group) → time → activations of its muscles
    let mut acts: BTreeMap<(String, String), BTreeMap<i64, Vec<f64>>> = BTreeMap::new();
    for r in read_all(&g.inputs.calibration_muscles)? {
        let (Some(s), Some(gr), Some(t), Some(a)) =
            (r.keys.get("subject"), r.keys.get("group"), r.values.get("time_s"), r.values.get("activation"))
        else {
            continue;
        };
        if FIG2_GROUPS.iter().any(|(m, _)| m == gr) {
            acts.entry((s.clone(), gr.clone())).or_default().entry((t * 1000.0).round() as i64).or_default().push(*a);
        }
    }
    let by_group = groups_of(g, acts.keys().map(|k| &k.0));
    let mut panels = Vec::new();
    for (muscle, title) in FIG2_GROUPS {
        let mut series = Vec::new();
        for (k, gr) in group_order(by_group.keys()).into_iter().enumerate() {
            let subjects = &by_group[gr];
            // Each subject's group activation indexed by millisecond (NaN
            // where a millisecond is missing), for the report's `mean_band`.
            let curves: Vec<Vec<f64>> = subjects
                .iter()
                .filter_map(|s| acts.get(&(s.clone(), muscle.to_string())))
                .map(|c| {
                    let len = c.keys().next_back().map_or(0, |&t| t.max(0) as usize + 1);
                    let mut v = vec![f64::NAN; len];
                    for (t, a) in c.iter().filter(|(t, _)| **t >= 0) {
                        v[*t as usize] = a.iter().sum::<f64>() / a.len() as f64;
                    }
                    v
                })
                .collect();
            if curves.is_empty() {
                continue;
            }
            let len = curves.iter().map(Vec::len).max().unwrap_or(0);
            let (line, band) = mean_band(&curves, len, 0.0);
            series.push(Series {
                name: format!("{gr} (n = {})", curves.len()),
                colour: PALETTE[k % PALETTE.len()],
                dashed: false,
                line,
                band,
            });
        }
        panels.push(Panel { title: format!("{title} activation"), series, shade: vec![] });
    }
    let svg = panels_svg("Calibrated muscle activations by group (McLean et al. 2008 Fig. 2)", &panels, 3, (400, 280))?;
    Ok(Figure {
        id: "calibration_fig2_activations".into(),
        caption: "Mean (± SD over subjects) activation of the hamstrings (A), rectus femoris (B) and vasti (C) in the calibrated \
                  simulations over the 200 ms after heel strike, by group: the optimised stimulation through the muscles' activation \
                  dynamics."
            .into(),
        svg,
    })
}

/// Per subject: the 12 calibrated variables against the measured mean ± SD.
fn overlays(g: &Gathered, study: &[BTreeMap<String, String>]) -> Result<Vec<Figure>> {
    // subject → variable → (ms, simulated, mean, sd); unit per variable
    let mut curves: BTreeMap<String, BTreeMap<String, Vec<(f64, f64, f64, f64)>>> = BTreeMap::new();
    let mut units: BTreeMap<String, String> = BTreeMap::new();
    for r in read_all(&g.inputs.calibration_curves)? {
        let (Some(s), Some(v), Some(t)) = (r.keys.get("subject"), r.keys.get("variable"), r.values.get("time_s")) else { continue };
        let val = |k: &str| r.values.get(k).copied().unwrap_or(f64::NAN);
        if let Some(u) = r.keys.get("unit") {
            units.insert(v.clone(), u.clone());
        }
        curves.entry(s.clone()).or_default().entry(v.clone()).or_default().push((t * 1000.0, val("simulated"), val("mean"), val("sd")));
    }
    let mut out = Vec::new();
    for (subject, vars) in &curves {
        let mut panels = Vec::new();
        for v in ordered(vars.keys().cloned(), study) {
            let mut c = vars[&v].clone();
            c.sort_by(|a, b| a.0.total_cmp(&b.0));
            // every second millisecond is plenty for a 200 ms panel
            let c: Vec<_> = c.into_iter().step_by(2).collect();
            let measured = Series {
                name: "measured mean ± SD".into(),
                colour: RGBColor(90, 90, 90),
                dashed: true,
                line: c.iter().map(|q| (q.0, q.2)).collect(),
                band: c.iter().map(|q| (q.0, q.2 + q.3)).chain(c.iter().rev().map(|q| (q.0, q.2 - q.3))).collect(),
            };
            let simulated = Series {
                name: "calibrated simulation".into(),
                colour: PALETTE[0],
                dashed: false,
                line: c.iter().map(|q| (q.0, q.1)).collect(),
                band: vec![],
            };
            let unit = units.get(&v).map_or("", String::as_str);
            let short = study
                .iter()
                .find(|r| r.get("variable") == Some(&v))
                .and_then(|r| r.get("study_label"))
                .map_or_else(|| v.clone(), |l| l.to_string());
            panels.push(Panel { title: format!("{short} ({unit})"), series: vec![measured, simulated], shade: vec![] });
        }
        let svg = panels_svg(&format!("{subject} ({}): calibrated simulation vs measured", g.group_of(subject)), &panels, 4, (300, 200))?;
        out.push(Figure {
            id: format!("calibration_overlay_{subject}"),
            caption: format!(
                "{subject}: the calibrated model's 12 variables (solid) over the 200 ms after heel strike against the measured \
                 ensemble mean ± between-trial SD of the subject's trials (dashed, shaded)."
            ),
            svg,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_published_tables_cover_the_calibration_variables() {
        let t1 = published(STUDY_TABLE1);
        assert_eq!(t1.len(), 12);
        let names = calibration_variables();
        assert_eq!(names.len(), 12);
        for name in names {
            assert!(t1.iter().any(|r| r["variable"] == name), "{name} not in the study's Table 1");
        }
        let t2 = published(STUDY_TABLE2);
        let cols: Vec<&str> =
            stance_table::schema::KNEE_LOAD_PEAKS.columns.iter().map(|c| c.name).filter(|n| n.starts_with("peak_")).collect();
        assert_eq!(t2.iter().map(|r| r["variable"].as_str()).collect::<Vec<_>>(), cols);
    }

    /// The 12 calibration variables: `sim_stance`'s GRF components and angles.
    fn calibration_variables() -> Vec<String> {
        stance_table::schema::SIM_STANCE
            .columns
            .iter()
            .map(|c| c.name)
            .filter(|n| n.ends_with("_deg") || (n.starts_with("grf_") && n.ends_with("_n")))
            .map(String::from)
            .collect()
    }
}
