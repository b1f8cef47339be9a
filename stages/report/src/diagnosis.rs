//! The diagnosis's part of the report: per subject, the located windows
//! (`diagnosis_windows`: channel, window, direction, peak in SD units and
//! in the channel's unit, family-wise P, lag) and a figure of the located
//! channels — the held-out predictions' mean against the recordings' mean
//! ± between-trial SD (`diagnosis_curves`), in physical units, the windows
//! shaded; then the candidate physics (`diagnosis_candidates`): each
//! candidate's estimate with its 95 % interval, its held-out error on the
//! windows against the base's (before → after), the improvement, P after
//! Holm and the verdict. Nothing is computed here: the tests are
//! `stance-diagnose`'s.

use std::collections::BTreeMap;

use anyhow::Result;

use super::calibration::{Panel, Series, panels_svg};
use super::{Figure, Gathered, PALETTE, Row, Section, fmt, fmt_p, read_all};

/// Panels per subject's figure: the strongest windows' channels.
const MAX_PANELS: usize = 6;

pub(crate) fn parts(g: &Gathered) -> Result<(Vec<Section>, Vec<Figure>)> {
    let (mut sections, mut figures) = (Vec::new(), Vec::new());
    if g.inputs.diagnosis_windows.is_empty() && g.inputs.diagnosis_curves.is_empty() && g.inputs.diagnosis_candidates.is_empty() {
        return Ok((sections, figures));
    }
    let windows = read_all(&g.inputs.diagnosis_windows)?;
    let curves = read_all(&g.inputs.diagnosis_curves)?;
    // subject → windows in rank order
    let mut by_subject: BTreeMap<String, Vec<&Row>> = BTreeMap::new();
    for w in &windows {
        if let Some(s) = w.keys.get("subject") {
            by_subject.entry(s.clone()).or_default().push(w);
        }
    }
    for list in by_subject.values_mut() {
        list.sort_by(|a, b| a.values.get("window").unwrap_or(&0.0).total_cmp(b.values.get("window").unwrap_or(&0.0)));
    }
    let mut subjects: Vec<String> = curves.iter().chain(&windows).filter_map(|r| r.keys.get("subject").cloned()).collect();
    subjects.sort();
    subjects.dedup();
    let ms = |r: &Row, k: &str| r.values.get(k).map_or_else(|| "—".into(), |v| format!("{:.0}", v * 1e3));
    let mut rows = Vec::new();
    for s in &subjects {
        let list = by_subject.get(s).cloned().unwrap_or_default();
        if list.is_empty() {
            rows.push(vec![s.clone(), "—".into(), "nothing located".into(), "—".into(), "—".into(), "—".into(), "—".into(), "—".into()]);
        }
        for w in &list {
            let unit = w.keys.get("unit").cloned().unwrap_or_default();
            let peak = w.values.get("peak_physical").copied();
            rows.push(vec![
                s.clone(),
                w.keys.get("channel").cloned().unwrap_or_default(),
                format!("{}–{} ms", ms(w, "t_start_s"), ms(w, "t_end_s")),
                if peak.is_some_and(|p| p > 0.0) { "simulation above".into() } else { "simulation below".into() },
                w.values.get("peak_sd").map_or_else(|| "—".into(), |v| fmt(*v)),
                peak.map_or_else(|| "—".into(), |v| format!("{} {unit} at {} ms", fmt(v), ms(w, "peak_time_s"))),
                w.values.get("p").map_or_else(|| "—".into(), |v| fmt_p(*v)),
                w.values.get("lag_s").map_or_else(|| "—".into(), |v| format!("{:.0} ms", v * 1e3)),
            ]);
        }
        if let Some(f) = figure(s, &list, &curves)? {
            figures.push(f);
        }
    }
    sections.push(Section {
        title: "Diagnosis: where the model and the recordings differ".into(),
        note: "Windows where each subject's held-out predictions (the base model recalibrated without the trial, predicted from \
               the trial's own initial conditions) differ from the recordings beyond trial-to-trial variation: stance-diagnose's \
               sign-flip permutation test with the family-wise error over every channel and sample. Peak: the mean residual \
               (simulated − recorded) in floored between-trial SDs and in the channel's unit; lag: the simulated mean's delay \
               behind the recorded one that best aligns them."
            .into(),
        header: ["subject", "channel", "window", "direction", "peak (SD)", "peak", "P (family-wise)", "lag"].map(String::from).to_vec(),
        rows,
    });
    if !g.inputs.diagnosis_candidates.is_empty() {
        sections.push(candidates_section(&read_all(&g.inputs.diagnosis_candidates)?));
    }
    Ok((sections, figures))
}

/// The candidates table: one row per subject and candidate, its parameters
/// joined.
fn candidates_section(table: &[Row]) -> Section {
    // (subject, candidate) in the table's order → its parameter rows.
    let mut order: Vec<(String, String)> = Vec::new();
    let mut by: BTreeMap<(String, String), Vec<&Row>> = BTreeMap::new();
    for r in table {
        let key = (r.keys.get("subject").cloned().unwrap_or_default(), r.keys.get("candidate").cloned().unwrap_or_default());
        if !by.contains_key(&key) {
            order.push(key.clone());
        }
        by.entry(key).or_default().push(r);
    }
    let v = |r: &Row, k: &str| r.values.get(k).map_or_else(|| "—".into(), |x| fmt(*x));
    let rows = order
        .iter()
        .map(|key| {
            let list = &by[key];
            let first = list[0];
            let estimate = list
                .iter()
                .map(|r| {
                    format!(
                        "{} = {} [{}, {}] {}",
                        r.keys.get("parameter").cloned().unwrap_or_default(),
                        v(r, "value"),
                        v(r, "ci_low"),
                        v(r, "ci_high"),
                        r.keys.get("unit").cloned().unwrap_or_default()
                    )
                })
                .collect::<Vec<_>>()
                .join("; ");
            let accepted = first.keys.get("accepted").is_some_and(|a| a == "true");
            vec![
                key.0.clone(),
                key.1.clone(),
                first.keys.get("kind").cloned().unwrap_or_default(),
                estimate,
                format!("{} → {}", v(first, "heldout_rms_base"), v(first, "heldout_rms_model")),
                first.values.get("improvement").map_or_else(|| "—".into(), |x| format!("{:+.1} %", -100.0 * x)),
                first.values.get("p_holm").map_or_else(|| "—".into(), |x| fmt_p(*x)),
                if accepted { "accepted".into() } else { first.keys.get("why").cloned().unwrap_or_default() },
            ]
        })
        .collect();
    Section {
        title: "Diagnosis: candidate physics".into(),
        note: "Each candidate is the base with one piece of physics added (or a measurement corrected), exactly the base at its \
               null, fitted per fold to the training trials with the stimulation refitted (the base given the same refit). \
               Estimate: fitted on every trial, with the 95 % interval over the folds. Held-out error: the RMS residual on the \
               located windows in floored SDs, the base's → the candidate's, and its change; P: the paired sign-flip test over \
               the held-out trials after Holm's correction across the candidates. A candidate is accepted only when that P is \
               at most alpha, it removes at least a tenth of the error, no channel gets more than 5 % worse and it beats the \
               runner-up by the margin."
            .into(),
        header: ["subject", "candidate", "kind", "estimate [95 % interval]", "held-out error (SD)", "change", "P (Holm)", "verdict"]
            .map(String::from)
            .to_vec(),
        rows,
    }
}

/// The located channels of one subject, strongest window first.
fn figure(subject: &str, windows: &[&Row], curves: &[Row]) -> Result<Option<Figure>> {
    let mut channels: Vec<String> = Vec::new();
    for w in windows {
        if let Some(c) = w.keys.get("channel")
            && !channels.contains(c)
            && channels.len() < MAX_PANELS
        {
            channels.push(c.clone());
        }
    }
    if channels.is_empty() {
        return Ok(None);
    }
    let mut panels = Vec::new();
    for c in &channels {
        let mut pts: Vec<(f64, f64, f64, f64)> = curves
            .iter()
            .filter(|r| r.keys.get("subject").map(String::as_str) == Some(subject) && r.keys.get("channel") == Some(c))
            .filter_map(|r| {
                Some((
                    r.values.get("time_s")? * 1e3,
                    *r.values.get("recorded_mean")?,
                    *r.values.get("recorded_sd")?,
                    *r.values.get("simulated_mean")?,
                ))
            })
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let unit = curves.iter().find(|r| r.keys.get("channel") == Some(c)).and_then(|r| r.keys.get("unit")).cloned().unwrap_or_default();
        let shade = windows
            .iter()
            .filter(|w| w.keys.get("channel") == Some(c))
            .filter_map(|w| Some((w.values.get("t_start_s")? * 1e3 - 0.5, w.values.get("t_end_s")? * 1e3 + 0.5)))
            .collect();
        panels.push(Panel {
            title: format!("{c} ({unit})"),
            series: vec![
                Series {
                    name: "recorded mean ± SD".into(),
                    colour: PALETTE[1],
                    dashed: true,
                    line: pts.iter().map(|q| (q.0, q.1)).collect(),
                    band: pts.iter().map(|q| (q.0, q.1 + q.2)).chain(pts.iter().rev().map(|q| (q.0, q.1 - q.2))).collect(),
                },
                Series {
                    name: "held-out predictions' mean".into(),
                    colour: PALETTE[0],
                    dashed: false,
                    line: pts.iter().map(|q| (q.0, q.3)).collect(),
                    band: vec![],
                },
            ],
            shade,
        });
    }
    let svg = panels_svg(&format!("{subject}: located windows (shaded)"), &panels, 3, (360, 230))?;
    Ok(Some(Figure {
        id: format!("diagnosis_{subject}"),
        caption: format!(
            "{subject}: the channels with located windows (up to {MAX_PANELS}, strongest first): the held-out predictions' mean \
             (solid) against the recordings' mean ± between-trial SD (dashed, band), the located windows shaded."
        ),
        svg,
    }))
}
