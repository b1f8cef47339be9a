//! `stance-stats`: statistics over stance tables.
//!
//! * `describe` (here) — n, missing, mean, sample SD, min, max and time of
//!   the maximum of every value column of every series of a set of tables
//!   (the per-trial summary a lab looks at first);
//! * [`inference`] — the studies' statistics on samples (Pearson, normality,
//!   ANOVA and effect sizes, Friedman, Wilcoxon, Holm), [`dist`] their
//!   P-values, [`risk`] Xu et al. 2024's normalised injury risk.

pub mod analysis;
pub mod dist;
pub mod inference;
pub mod risk;

use std::sync::Arc;

use arrow_array::{Array, ArrayRef, Float64Array, Int64Array, RecordBatch, StringArray};
use stance_table::{Role, Table, TableError, schema::DESCRIBE};

/// One row of the `describe` table.
#[derive(Debug, Clone, PartialEq)]
pub struct Description {
    pub subject: String,
    pub trial: String,
    pub table: String,
    pub series: Option<String>,
    pub variable: String,
    pub unit: String,
    pub n: i64,
    pub n_missing: i64,
    pub mean: Option<f64>,
    pub sd: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub time_of_max_s: Option<f64>,
}

/// Describe every value column of every series of a table.
pub fn describe(table: &Table) -> Result<Vec<Description>, TableError> {
    for key in ["subject", "trial"] {
        table.str(key)?;
    }
    let name = table.table_name.clone().unwrap_or_else(|| "unnamed".into());
    let time = table.columns_with_role(Role::Time).into_iter().next();
    let time = match &time {
        Some(c) => Some(table.f64(c)?),
        None => None,
    };
    let values: Vec<String> = table.columns_with_role(Role::Value).into_iter().filter(|c| table.f64(c).is_ok()).collect();
    let mut out = Vec::new();
    for s in table.series()? {
        let label = s.label();
        for v in &values {
            let col = table.f64(v)?;
            let samples: Vec<(usize, f64)> =
                s.rows.iter().filter(|&&r| col.is_valid(r)).map(|&r| (r, col.value(r))).filter(|(_, x)| x.is_finite()).collect();
            let n = samples.len();
            // Two-pass mean and variance: exact enough for any signal scale.
            let mean = (n > 0).then(|| samples.iter().map(|(_, x)| x).sum::<f64>() / n as f64);
            let sd = mean.filter(|_| n > 1).map(|m| (samples.iter().map(|(_, x)| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
            let argmax = samples.iter().copied().reduce(|a, b| if b.1 > a.1 { b } else { a });
            out.push(Description {
                subject: s.key("subject").unwrap_or_default().to_string(),
                trial: s.key("trial").unwrap_or_default().to_string(),
                table: name.clone(),
                series: (!label.is_empty()).then(|| label.clone()),
                variable: v.clone(),
                unit: table.unit(v),
                n: n as i64,
                n_missing: (s.rows.len() - n) as i64,
                mean,
                sd,
                min: samples.iter().map(|(_, x)| *x).reduce(f64::min),
                max: argmax.map(|(_, x)| x),
                time_of_max_s: argmax.and_then(|(r, _)| time.map(|t| t.value(r))),
            });
        }
    }
    Ok(out)
}

/// The rows as a `describe` table batch.
pub fn to_batch(rows: &[Description]) -> RecordBatch {
    let s = |f: &dyn Fn(&Description) -> String| -> ArrayRef { Arc::new(StringArray::from(rows.iter().map(f).collect::<Vec<_>>())) };
    let i = |f: &dyn Fn(&Description) -> i64| -> ArrayRef { Arc::new(Int64Array::from(rows.iter().map(f).collect::<Vec<_>>())) };
    let x = |f: &dyn Fn(&Description) -> Option<f64>| -> ArrayRef { Arc::new(Float64Array::from(rows.iter().map(f).collect::<Vec<_>>())) };
    RecordBatch::try_new(
        Arc::new(DESCRIBE.arrow_schema()),
        vec![
            s(&|d| d.subject.clone()),
            s(&|d| d.trial.clone()),
            s(&|d| d.table.clone()),
            Arc::new(StringArray::from(rows.iter().map(|d| d.series.clone()).collect::<Vec<_>>())),
            s(&|d| d.variable.clone()),
            s(&|d| d.unit.clone()),
            i(&|d| d.n),
            i(&|d| d.n_missing),
            x(&|d| d.mean),
            x(&|d| d.sd),
            x(&|d| d.min),
            x(&|d| d.max),
            x(&|d| d.time_of_max_s),
        ],
    )
    .expect("columns match the describe schema")
}
