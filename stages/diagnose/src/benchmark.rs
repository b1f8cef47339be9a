//! Scoring the benchmark on concealed effects (`stance-diagnose score`;
//! the cases and the script that runs them are in
//! `stages/diagnose/benchmark/`).
//!
//! A case is **correct** when:
//! - `effect`: the hidden effect is first in `left_out`;
//! - `control` and `numerical` (another step size): nothing is accepted;
//! - `unexplainable` (an effect outside the library, or the true candidate
//!   removed from it): nothing is accepted and a located window is marked
//!   unexplained.
//!
//! Per set (`dev`, on which thresholds are tuned, and `fresh`, reported)
//! and kind, the share correct with Wilson's 95 % interval; effect cases
//! also by their paired size S (bins 0.5: S < 0.75, 1: 0.75 ≤ S < 1.5, 2: S
//! ≥ 1.5); the confusion matrix (hidden effect × the first accepted
//! candidate); for accepted effects in bins 1 and 2 (S ≥ 0.75) the share of the base's
//! held-out error on the windows removed (target ≥ 50 %) and the hidden
//! parameter's recovery (target within ±20 %).

use std::collections::BTreeMap;

/// One case of `cases.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub id: String,
    pub set: String,
    pub kind: String,
    pub expected: String,
    /// The hidden effect's parameters (name, value): its physics, and its
    /// measurement error (the `measurement` column, where there is one).
    pub physics: Vec<(String, f64)>,
}

/// The cases of a `cases.csv` text (`#` comments; the header names the
/// columns used: case, set, kind, expected, physics and, optionally,
/// measurement).
pub fn read_cases(text: &str, source: &str) -> Result<Vec<Case>, String> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines.next().ok_or_else(|| format!("{source}: no header"))?;
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    let at = |name: &str| columns.iter().position(|c| *c == name).ok_or_else(|| format!("{source}: no column `{name}`"));
    let (ci, si, ki, ei, pi) = (at("case")?, at("set")?, at("kind")?, at("expected")?, at("physics")?);
    let mi = at("measurement").ok();
    let mut out = Vec::new();
    for (n, line) in lines {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |i: usize| f.get(i).copied().unwrap_or("");
        let kind = get(ki);
        if !["effect", "control", "numerical", "unexplainable"].contains(&kind) {
            return Err(format!("{source}: line {}: kind `{kind}`: expected effect, control, numerical or unexplainable", n + 1));
        }
        let mut physics = Vec::new();
        for (column, i) in [("physics", Some(pi)), ("measurement", mi)] {
            let Some(i) = i else { continue };
            for part in get(i).split(';').filter(|p| !p.trim().is_empty()) {
                let (name, value) =
                    part.split_once('=').ok_or_else(|| format!("{source}: line {}: {column} `{part}`: expected NAME = VALUE", n + 1))?;
                let value: f64 = value.trim().parse().map_err(|_| format!("{source}: line {}: {column} `{part}`: not a number", n + 1))?;
                physics.push((name.trim().to_string(), value));
            }
        }
        out.push(Case { id: get(ci).into(), set: get(si).into(), kind: kind.into(), expected: get(ei).into(), physics });
    }
    Ok(out)
}

/// A case's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub case: Case,
    /// The paired size S and whether the summary metrics conceal it (not
    /// for controls).
    pub s: Option<f64>,
    pub concealed: Option<bool>,
    pub left_out: Vec<String>,
    pub located: usize,
    pub unexplained: bool,
    pub correct: bool,
    /// For an accepted hidden effect: the share of the base's held-out error
    /// on the windows it removed, and each hidden parameter's (truth,
    /// estimate).
    pub removed: Option<f64>,
    pub recovered: Vec<(String, f64, f64)>,
}

/// Score one case from its `diagnosis.json` and (effects, numerical and
/// unexplainable cases) `size.json`.
pub fn score(case: &Case, diagnosis: &serde_json::Value, size: Option<&serde_json::Value>) -> Outcome {
    let left_out: Vec<String> =
        diagnosis["left_out"].as_array().map(|a| a.iter().filter_map(|x| x.as_str().map(String::from)).collect()).unwrap_or_default();
    let located = diagnosis["located"].as_array().map_or(0, Vec::len);
    let unexplained = diagnosis["unexplained"].as_bool().unwrap_or(false);
    let correct = match case.kind.as_str() {
        "effect" => left_out.first() == Some(&case.expected),
        "unexplainable" => left_out.is_empty() && located > 0 && unexplained,
        _ => left_out.is_empty(),
    };
    let (mut removed, mut recovered) = (None, Vec::new());
    if case.kind == "effect"
        && correct
        && let Some(c) = diagnosis["candidates"].as_array().and_then(|cs| cs.iter().find(|c| c["name"] == case.expected.as_str()))
    {
        removed = c["improvement"].as_f64();
        for (name, truth) in &case.physics {
            if let Some(v) = c["parameters"][name]["value"].as_f64() {
                recovered.push((name.clone(), *truth, v));
            }
        }
    }
    Outcome {
        case: case.clone(),
        s: size.and_then(|s| s["s"].as_f64()),
        concealed: size.and_then(|s| s["concealed"].as_bool()),
        left_out,
        located,
        unexplained,
        correct,
        removed,
        recovered,
    }
}

/// Wilson's score interval (95 %) of k successes in n.
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.959_963_984_540_054;
    let (nf, p) = (n as f64, k as f64 / n as f64);
    let centre = (p + z * z / (2.0 * nf)) / (1.0 + z * z / nf);
    let half = z / (1.0 + z * z / nf) * (p * (1.0 - p) / nf + z * z / (4.0 * nf * nf)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The S bin of an effect case: "0.5", "1" or "2".
pub fn size_bin(s: f64) -> &'static str {
    if s < 0.75 {
        "0.5"
    } else if s < 1.5 {
        "1"
    } else {
        "2"
    }
}

/// The figures over the outcomes: rates per group with their intervals,
/// the confusion matrix, the removal and recovery at S ≥ 1.
pub fn summarise(outcomes: &[Outcome]) -> serde_json::Value {
    let mut groups: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    let mut confusion: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
    let (mut removed, mut recovered) = (Vec::new(), Vec::new());
    for o in outcomes {
        let c = &o.case;
        let mut keys = vec![format!("{} {}", c.set, c.kind)];
        if c.kind == "effect"
            && let Some(s) = o.s
        {
            keys.push(format!("{} effect S≈{}", c.set, size_bin(s)));
            if s >= 0.75 {
                keys.push(format!("{} effect S≈1 or 2", c.set));
                removed.extend(o.removed);
                for (name, truth, estimate) in &o.recovered {
                    recovered.push(serde_json::json!({"case": c.id, "parameter": name, "truth": truth, "estimate": estimate,
                        "within_20_percent": ((estimate - truth) / truth).abs() <= 0.2}));
                }
            }
        }
        for k in keys {
            let e = groups.entry(k).or_insert((0, 0));
            e.0 += usize::from(o.correct);
            e.1 += 1;
        }
        let row = if c.kind == "effect" { c.expected.clone() } else { format!("({})", c.kind) };
        let col = o.left_out.first().cloned().unwrap_or_else(|| "none".into());
        *confusion.entry(row).or_default().entry(col).or_insert(0) += 1;
    }
    let rates: Vec<serde_json::Value> = groups
        .iter()
        .map(|(g, &(k, n))| {
            let (lo, hi) = wilson(k, n);
            serde_json::json!({"group": g, "correct": k, "cases": n, "rate": k as f64 / n as f64, "ci_low": lo, "ci_high": hi})
        })
        .collect();
    serde_json::json!({
        "cases": outcomes.len(),
        "rates": rates,
        "confusion": confusion,
        "removed_at_s_ge_1": removed,
        "recovered_at_s_ge_1": recovered,
        "concealed": outcomes.iter().filter(|o| o.concealed == Some(true)).count(),
        "not_concealed": outcomes.iter().filter(|o| o.concealed == Some(false)).map(|o| o.case.id.clone()).collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_read_and_verdicts_score() {
        let text =
            "# c\ncase,set,kind,expected,law,physics\na,dev,effect,foot_friction,candidate,foot_friction = 0.4\nb,dev,control,none,,\n";
        let cases = read_cases(text, "cases.csv").unwrap();
        assert_eq!(cases.len(), 2);
        assert_eq!(cases[0].physics, vec![("foot_friction".to_string(), 0.4)]);
        let d = serde_json::json!({"left_out": ["foot_friction"], "located": [{}], "unexplained": false,
            "candidates": [{"name": "foot_friction", "improvement": 0.6, "parameters": {"foot_friction": {"value": 0.45}}}]});
        let o = score(&cases[0], &d, Some(&serde_json::json!({"s": 1.2, "concealed": true})));
        assert!(o.correct && o.removed == Some(0.6) && o.recovered == vec![("foot_friction".into(), 0.4, 0.45)]);
        assert!(!score(&cases[1], &d, None).correct, "a control with something accepted is a false alarm");
        let summary = summarise(&[o]);
        assert_eq!(summary["confusion"]["foot_friction"]["foot_friction"], 1);
        assert_eq!(summary["recovered_at_s_ge_1"][0]["within_20_percent"], true);
        assert!(read_cases("case,set,kind,expected,physics\nx,dev,guess,none,\n", "c").unwrap_err().contains("kind `guess`"));
        // A measurement error's parameter is recovered like a physics one.
        let text = "case,set,kind,expected,physics,measurement\ns,dev,effect,sync_offset,,sync_offset_ms = 4\n";
        assert_eq!(read_cases(text, "c").unwrap()[0].physics, vec![("sync_offset_ms".to_string(), 4.0)]);
        let e = read_cases("case,set,kind,expected,physics,measurement\ns,dev,effect,sync_offset,,sync_offset_ms\n", "c").unwrap_err();
        assert!(e.contains("measurement `sync_offset_ms`: expected NAME = VALUE"), "{e}");
    }

    #[test]
    fn the_committed_cases_read() {
        let cases = read_cases(include_str!("../benchmark/cases.csv"), "cases.csv").unwrap();
        assert!(cases.len() >= 10, "{} cases", cases.len());
        let mut ids: Vec<&str> = cases.iter().map(|c| c.id.as_str()).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), cases.len(), "case names repeat");
        for c in &cases {
            // An effect case hides something the score can recover; the others hide no parameter.
            assert_eq!(c.kind == "effect", !c.physics.is_empty(), "{}: kind {} with {:?}", c.id, c.kind, c.physics);
        }
    }
}
