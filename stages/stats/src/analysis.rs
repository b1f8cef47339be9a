//! The statistics subcommands on stance tables: gathering the inputs into
//! one dataset (rows of many per-trial tables, optionally joined with the
//! cohort manifest and averaged per subject), listwise deletion per
//! analysis, and the result tables.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::sync::Arc;

use arrow_array::{Array, ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::DataType;
use stance_table::schema::{CORRELATIONS, FRIEDMAN, GROUP_COMPARISON, NORMALITY, PAIRWISE, RISK};
use stance_table::{Role, Table};

use crate::inference::{WilcoxonMethod, anova, friedman, holm, normality, pearson, sd, skewness_kurtosis, wilcoxon};
use crate::risk;

#[derive(Debug, thiserror::Error)]
pub enum StatsError {
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Table(#[from] stance_table::TableError),
    #[error(transparent)]
    Arrow(#[from] arrow_schema::ArrowError),
}

fn input(msg: impl Into<String>) -> StatsError {
    StatsError::Input(msg.into())
}

/// Rows gathered from one or more tables.
#[derive(Debug, Clone, Default)]
pub struct Dataset {
    pub rows: usize,
    /// String (and boolean) columns.
    pub keys: BTreeMap<String, Vec<Option<String>>>,
    /// Numeric value columns: unit and values, in column order.
    pub values: Vec<(String, String, Vec<Option<f64>>)>,
    /// Where the rows came from, for messages.
    pub source: String,
}

impl Dataset {
    /// Rows of the input tables ([`stance_table::gather`]): tables of one
    /// kind appended (one `landing_metrics` file per trial), kinds joined on
    /// their shared keys (`landing_metrics` with `acl_metrics` on subject,
    /// trial and side).
    pub fn from_tables(tables: Vec<Table>) -> Result<Dataset, StatsError> {
        let joined = stance_table::gather(tables)?;
        Dataset::from_table(&joined)
    }

    /// The text, boolean and numeric value columns of one table.
    pub fn from_table(table: &Table) -> Result<Dataset, StatsError> {
        let mut ds = Dataset { source: table.path.display().to_string(), rows: table.num_rows(), ..Default::default() };
        let schema = table.batch.schema();
        for (field, a) in schema.fields().iter().zip(table.batch.columns()) {
            let name = field.name();
            let present = |r: usize| !a.is_null(r);
            match field.data_type() {
                DataType::Utf8 | DataType::Boolean => {
                    let col = (0..a.len())
                        .map(|r| {
                            present(r).then(|| match a.as_any().downcast_ref::<StringArray>() {
                                Some(s) => s.value(r).to_string(),
                                None => a.as_any().downcast_ref::<BooleanArray>().expect("bool").value(r).to_string(),
                            })
                        })
                        .collect();
                    ds.keys.insert(name.clone(), col);
                }
                DataType::Float64 | DataType::Int64 if table.role(name) == Some(Role::Value) => {
                    let col = (0..a.len())
                        .map(|r| {
                            present(r).then(|| match a.as_any().downcast_ref::<Float64Array>() {
                                Some(f) => f.value(r),
                                None => a.as_any().downcast_ref::<Int64Array>().expect("int").value(r) as f64,
                            })
                        })
                        .map(|v| v.filter(|v| v.is_finite()))
                        .collect();
                    ds.values.push((name.clone(), table.unit(name), col));
                }
                _ => {}
            }
        }
        Ok(ds)
    }

    /// Add the manifest's columns (as text) to each row by `subject`, and by
    /// `trial` too where both have one.
    pub fn join_manifest(&mut self, path: &Path) -> Result<(), StatsError> {
        let text = std::fs::read_to_string(path).map_err(|e| input(format!("{}: {e}", path.display())))?;
        let mut rdr = csv::ReaderBuilder::new().comment(Some(b'#')).from_reader(text.as_bytes());
        let header: Vec<String> =
            rdr.headers().map_err(|e| input(format!("{}: {e}", path.display())))?.iter().map(str::to_string).collect();
        let col = |n: &str| header.iter().position(|h| h == n);
        let si = col("subject").ok_or_else(|| input(format!("{}: the manifest has no `subject` column", path.display())))?;
        let ti = col("trial");
        let records: Vec<csv::StringRecord> =
            rdr.records().collect::<Result<_, _>>().map_err(|e| input(format!("{}: {e}", path.display())))?;
        let subjects = self
            .keys
            .get("subject")
            .cloned()
            .ok_or_else(|| input(format!("{}: no `subject` column to join the manifest on", self.source)))?;
        let trials = self.keys.get("trial").cloned();
        // The manifest rows each data row matches: by subject, and by trial
        // where both have one.
        let matches: Vec<Vec<usize>> = (0..self.rows)
            .map(|r| {
                let s = subjects[r].as_deref();
                let t = trials.as_ref().and_then(|t| t[r].as_deref());
                (0..records.len())
                    .filter(|&k| Some(&records[k][si]) == s && (t.is_none() || ti.is_none() || Some(&records[k][ti.unwrap()]) == t))
                    .collect()
            })
            .collect();
        for (ci, name) in header.iter().enumerate() {
            if name == "subject" || name == "trial" || self.keys.contains_key(name) || self.values.iter().any(|v| &v.0 == name) {
                continue;
            }
            let mut out = Vec::with_capacity(self.rows);
            for rows in &matches {
                let matching: BTreeSet<&str> = rows.iter().map(|&k| &records[k][ci]).collect();
                // A subject-level join keeps values constant over the subject.
                out.push(if matching.len() == 1 {
                    matching.into_iter().next().map(str::to_string).filter(|v| !v.is_empty())
                } else {
                    None
                });
            }
            self.keys.insert(name.clone(), out);
        }
        Ok(())
    }

    /// Means of the value columns per group of `by` (e.g. `subject`, as Xu et
    /// al. 2024 average each subject's five trials); key columns constant within a group
    /// are kept.
    pub fn mean_by(&self, by: &[String]) -> Result<Dataset, StatsError> {
        for b in by {
            if !self.keys.contains_key(b) {
                return Err(input(format!(
                    "{}: --mean-by `{b}` is not a text column (have {:?})",
                    self.source,
                    self.keys.keys().collect::<Vec<_>>()
                )));
            }
        }
        let mut groups: BTreeMap<Vec<Option<String>>, Vec<usize>> = BTreeMap::new();
        for r in 0..self.rows {
            groups.entry(by.iter().map(|b| self.keys[b][r].clone()).collect()).or_default().push(r);
        }
        let mut out = Dataset { rows: groups.len(), source: format!("{} (means by {})", self.source, by.join(", ")), ..Default::default() };
        for (name, col) in &self.keys {
            let vals: Vec<Option<String>> = groups
                .values()
                .map(|rows| {
                    let distinct: BTreeSet<&Option<String>> = rows.iter().map(|&r| &col[r]).collect();
                    if distinct.len() == 1 { distinct.into_iter().next().cloned().flatten() } else { None }
                })
                .collect();
            if by.contains(name) || vals.iter().any(Option::is_some) {
                out.keys.insert(name.clone(), vals);
            }
        }
        for (name, unit, col) in &self.values {
            let means = groups
                .values()
                .map(|rows| {
                    let v: Vec<f64> = rows.iter().filter_map(|&r| col[r]).collect();
                    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
                })
                .collect();
            out.values.push((name.clone(), unit.clone(), means));
        }
        Ok(out)
    }

    pub fn value(&self, name: &str) -> Result<(&str, &[Option<f64>]), StatsError> {
        self.values.iter().find(|v| v.0 == name).map(|v| (v.1.as_str(), v.2.as_slice())).ok_or_else(|| {
            input(format!(
                "{}: no numeric column `{name}` (numeric columns: {})",
                self.source,
                self.values.iter().map(|v| v.0.as_str()).collect::<Vec<_>>().join(", ")
            ))
        })
    }

    pub fn key(&self, name: &str) -> Result<&[Option<String>], StatsError> {
        self.keys.get(name).map(Vec::as_slice).ok_or_else(|| {
            input(format!(
                "{}: no text column `{name}` (have {:?}; add manifest columns with --manifest)",
                self.source,
                self.keys.keys().collect::<Vec<_>>()
            ))
        })
    }

    /// The numeric variables to analyse: `only` if given (each checked), all
    /// value columns otherwise, minus `exclude`.
    pub fn variables(&self, only: &[String], exclude: &[String]) -> Result<Vec<String>, StatsError> {
        let all: Vec<String> = if only.is_empty() { self.values.iter().map(|v| v.0.clone()).collect() } else { only.to_vec() };
        for v in all.iter().chain(exclude) {
            self.value(v)?;
        }
        Ok(all.into_iter().filter(|v| !exclude.contains(v)).collect())
    }
}

fn f64s(v: Vec<Option<f64>>) -> ArrayRef {
    Arc::new(Float64Array::from(v.into_iter().map(|x| x.filter(|v| v.is_finite())).collect::<Vec<_>>()))
}
fn strs(v: Vec<String>) -> ArrayRef {
    Arc::new(StringArray::from(v))
}
fn ints(v: Vec<i64>) -> ArrayRef {
    Arc::new(Int64Array::from(v))
}
fn bools(v: Vec<Option<bool>>) -> ArrayRef {
    Arc::new(BooleanArray::from(v))
}

/// Normality of each variable.
pub fn normality_table(ds: &Dataset, variables: &[String]) -> Result<RecordBatch, StatsError> {
    let (mut name, mut unit, mut n) = (vec![], vec![], vec![]);
    let mut cols: [Vec<Option<f64>>; 8] = Default::default();
    let mut bound = vec![];
    for v in variables {
        let (u, col) = ds.value(v)?;
        let x: Vec<f64> = col.iter().flatten().copied().collect();
        let res = normality(&x);
        let (sk, ku) = if x.len() >= 3 { skewness_kurtosis(&x) } else { (None, None) };
        name.push(v.clone());
        unit.push(u.to_string());
        n.push(x.len() as i64);
        let m = (!x.is_empty()).then(|| x.iter().sum::<f64>() / x.len() as f64);
        let vals = [
            m,
            (x.len() > 1).then(|| sd(&x)),
            sk,
            ku,
            res.map(|r| r.shapiro_w),
            res.map(|r| r.shapiro_p),
            res.map(|r| r.ks_d),
            res.map(|r| r.lilliefors_p),
        ];
        for (c, val) in cols.iter_mut().zip(vals) {
            c.push(val);
        }
        bound.push(res.map(|r| r.lilliefors_p_is_lower_bound));
    }
    let mut arrays = vec![strs(name), strs(unit), ints(n)];
    arrays.extend(cols.into_iter().map(f64s));
    arrays.push(bools(bound));
    Ok(RecordBatch::try_new(Arc::new(NORMALITY.arrow_schema()), arrays)?)
}

/// Complete pairs of two columns.
fn pairs(a: &[Option<f64>], b: &[Option<f64>]) -> (Vec<f64>, Vec<f64>) {
    a.iter().zip(b).filter_map(|(x, y)| Some(((*x)?, (*y)?))).unzip()
}

/// Pearson correlation of every variable with each predictor.
pub fn correlation_table(ds: &Dataset, predictors: &[String], variables: &[String]) -> Result<RecordBatch, StatsError> {
    let mut keys: [Vec<String>; 4] = Default::default();
    let mut n = vec![];
    let mut cols: [Vec<Option<f64>>; 11] = Default::default();
    for p in predictors {
        let (pu, px) = ds.value(p)?;
        for v in variables.iter().filter(|v| *v != p) {
            let (vu, vy) = ds.value(v)?;
            let (x, y) = pairs(px, vy);
            let res = pearson(&x, &y);
            for (k, val) in keys.iter_mut().zip([v.as_str(), vu, p.as_str(), pu]) {
                k.push(val.to_string());
            }
            n.push(x.len() as i64);
            let vals = match res {
                Some(r) => [r.r, r.r2, r.p, r.ci_low, r.ci_high, r.slope, r.intercept, r.mean_y, r.sd_y, r.mean_x, r.sd_x].map(Some),
                None => [None; 11],
            };
            for (c, val) in cols.iter_mut().zip(vals) {
                c.push(val);
            }
        }
    }
    let mut arrays: Vec<ArrayRef> = keys.into_iter().map(strs).collect();
    arrays.insert(4, ints(n));
    arrays.extend(cols.into_iter().map(f64s));
    Ok(RecordBatch::try_new(Arc::new(CORRELATIONS.arrow_schema()), arrays)?)
}

/// One-way ANOVA of each variable across the groups of `group`.
pub fn comparison_table(ds: &Dataset, group: &str, variables: &[String]) -> Result<RecordBatch, StatsError> {
    let g = ds.key(group)?;
    let levels: BTreeSet<&str> = g.iter().flatten().map(String::as_str).collect();
    if levels.is_empty() {
        return Err(input(format!("{}: `{group}` has no values to group by", ds.source)));
    }
    if levels.len() < 2 {
        // As SPSS's ONEWAY: the group's descriptives, no test.
        eprintln!("warning: {}: `{group}` has one group ({:?}): descriptives only, no test", ds.source, levels);
    }
    let levels: Vec<&str> = levels.into_iter().collect();
    let results: Vec<_> = variables
        .iter()
        .map(|v| -> Result<_, StatsError> {
            let (u, col) = ds.value(v)?;
            let groups: Vec<Vec<f64>> = levels
                .iter()
                .map(|l| g.iter().zip(col).filter(|(gv, _)| gv.as_deref() == Some(*l)).filter_map(|(_, x)| *x).collect())
                .collect();
            Ok((v, u, anova(&groups), groups))
        })
        .collect::<Result<_, _>>()?;
    let tested = results.iter().filter(|r| r.2.as_ref().is_some_and(|a| a.p.is_finite())).count().max(1);
    let alpha = 0.05 / tested as f64;
    let mut keys: [Vec<String>; 3] = Default::default();
    let mut n = vec![];
    let mut cols: [Vec<Option<f64>>; 7] = Default::default();
    let mut effects: [Vec<Option<f64>>; 4] = Default::default();
    let mut significant = vec![];
    for (v, u, res, groups) in &results {
        for (li, level) in levels.iter().enumerate() {
            for (k, val) in keys.iter_mut().zip([v.as_str(), *u, *level]) {
                k.push(val.to_string());
            }
            let x = &groups[li];
            n.push(x.len() as i64);
            let m = (!x.is_empty()).then(|| x.iter().sum::<f64>() / x.len() as f64);
            let vals = [
                m,
                (x.len() > 1).then(|| sd(x)),
                res.as_ref().map(|r| r.f),
                res.as_ref().map(|r| r.df_between),
                res.as_ref().map(|r| r.df_within),
                res.as_ref().map(|r| r.p),
                Some(alpha),
            ];
            for (c, val) in cols.iter_mut().zip(vals) {
                c.push(val);
            }
            significant.push(res.as_ref().filter(|r| r.p.is_finite()).map(|r| r.p < alpha));
            let e = [
                res.as_ref().map(|r| r.eta2),
                res.as_ref().and_then(|r| r.cohen_d),
                res.as_ref().and_then(|r| r.hedges_g),
                res.as_ref().and_then(|r| r.effect_r),
            ];
            for (c, val) in effects.iter_mut().zip(e) {
                c.push(val);
            }
        }
    }
    let mut arrays: Vec<ArrayRef> = keys.into_iter().map(strs).collect();
    arrays.push(ints(n));
    arrays.extend(cols.into_iter().map(f64s));
    arrays.push(bools(significant));
    arrays.extend(effects.into_iter().map(f64s));
    Ok(RecordBatch::try_new(Arc::new(GROUP_COMPARISON.arrow_schema()), arrays)?)
}

/// Friedman across `condition` within `block` of `value`, and the pairwise
/// Wilcoxon follow-up with Holm's correction.
pub fn friedman_tables(ds: &Dataset, block: &str, condition: &str, value: &str) -> Result<(RecordBatch, RecordBatch), StatsError> {
    let (b, c) = (ds.key(block)?, ds.key(condition)?);
    let (_, v) = ds.value(value)?;
    let mut cells: BTreeMap<&str, BTreeMap<&str, Vec<f64>>> = BTreeMap::new();
    let mut conditions: BTreeSet<&str> = BTreeSet::new();
    for r in 0..ds.rows {
        if let (Some(bv), Some(cv)) = (b[r].as_deref(), c[r].as_deref()) {
            conditions.insert(cv);
            if let Some(x) = v[r] {
                cells.entry(bv).or_default().entry(cv).or_default().push(x);
            }
        }
    }
    let conditions: Vec<&str> = conditions.into_iter().collect();
    for (bv, row) in &cells {
        if let Some((cv, xs)) = row.iter().find(|(_, xs)| xs.len() > 1) {
            return Err(input(format!(
                "{}: block `{bv}` has {} values of `{value}` for condition `{cv}`; average them first (e.g. --mean-by {block},{condition})",
                ds.source,
                xs.len()
            )));
        }
    }
    let complete: Vec<Vec<f64>> =
        cells.values().filter(|row| row.len() == conditions.len()).map(|row| conditions.iter().map(|c| row[c][0]).collect()).collect();
    if complete.len() >= 2 && conditions.len() >= 2 && complete.iter().all(|b| b.iter().all(|v| *v == b[0])) {
        return Err(input(format!(
            "{}: `{value}` is tied across the conditions within every block: Friedman's statistic is undefined",
            ds.source
        )));
    }
    let res = friedman(&complete).ok_or_else(|| {
        input(format!(
            "{}: Friedman needs at least 2 complete blocks and 2 conditions (have {} complete blocks of {} conditions)",
            ds.source,
            complete.len(),
            conditions.len()
        ))
    })?;
    let k = conditions.len();
    let rep = |x: f64| f64s(vec![Some(x); k]);
    let main = RecordBatch::try_new(
        Arc::new(FRIEDMAN.arrow_schema()),
        vec![
            strs(conditions.iter().map(|s| s.to_string()).collect()),
            f64s(res.mean_ranks.iter().map(|r| Some(*r)).collect()),
            ints(vec![res.n_blocks as i64; k]),
            rep(res.chi2),
            rep(res.df),
            rep(res.p),
            rep(res.kendall_w),
        ],
    )?;
    let mut pair_rows = vec![];
    for i in 0..k {
        for j in i + 1..k {
            let (x, y): (Vec<f64>, Vec<f64>) = complete.iter().map(|row| (row[i], row[j])).unzip();
            pair_rows.push((conditions[i], conditions[j], wilcoxon(&x, &y)));
        }
    }
    // Holm over the testable pairs only (a pair whose differences are all
    // zero has no test), as pingouin does.
    let testable: Vec<usize> = (0..pair_rows.len()).filter(|&i| pair_rows[i].2.is_some()).collect();
    let held = holm(&testable.iter().map(|&i| pair_rows[i].2.expect("testable").p).collect::<Vec<_>>());
    let mut adjusted = vec![f64::NAN; pair_rows.len()];
    for (k, &i) in testable.iter().enumerate() {
        adjusted[i] = held[k];
    }
    let pairwise = RecordBatch::try_new(
        Arc::new(PAIRWISE.arrow_schema()),
        vec![
            strs(pair_rows.iter().map(|r| r.0.to_string()).collect()),
            strs(pair_rows.iter().map(|r| r.1.to_string()).collect()),
            ints(pair_rows.iter().map(|r| r.2.map_or(0, |w| w.n as i64)).collect()),
            f64s(pair_rows.iter().map(|r| r.2.map(|w| w.statistic)).collect()),
            f64s(pair_rows.iter().map(|r| r.2.map(|w| w.p)).collect()),
            f64s(pair_rows.iter().zip(&adjusted).map(|(r, a)| r.2.map(|_| *a)).collect()),
            strs(
                pair_rows
                    .iter()
                    .map(|r| {
                        match r.2.map(|w| w.method) {
                            Some(WilcoxonMethod::Exact) => "exact",
                            Some(WilcoxonMethod::Normal) => "normal",
                            None => "none (all differences zero)",
                        }
                        .to_string()
                    })
                    .collect(),
            ),
        ],
    )?;
    Ok((main, pairwise))
}

/// Xu et al. 2024's normalised risks against `against`, and their balance, with
/// the warnings of what could not be computed. A risk that cannot be fitted
/// (fewer than 3 complete cases, or constant) and a balance that does not
/// exist (parallel fits, or a crossing outside the data) leave their columns
/// null and say why, rather than failing a cohort's pipeline over one
/// table.
pub fn risk_table(ds: &Dataset, risks: &[String], against: &str, tolerance: f64) -> Result<(RecordBatch, Vec<String>), StatsError> {
    if risks.len() < 2 {
        return Err(input("risk needs at least two --risk variables (their crossing is the balanced value)"));
    }
    let (xu, x) = ds.value(against)?;
    // Complete cases over the predictor and every risk.
    let cols: Vec<(&str, &[Option<f64>])> = risks.iter().map(|r| ds.value(r)).collect::<Result<_, _>>()?;
    let rows: Vec<usize> = (0..ds.rows).filter(|&r| x[r].is_some() && cols.iter().all(|(_, c)| c[r].is_some())).collect();
    let xs: Vec<f64> = rows.iter().map(|&r| x[r].unwrap()).collect();
    let mut warnings = Vec::new();
    let mut fits = vec![];
    for (name, (_, c)) in risks.iter().zip(&cols) {
        let v: Vec<f64> = rows.iter().map(|&r| c[r].unwrap()).collect();
        match risk::fit(name, &v, &xs) {
            Ok(f) => fits.push(Some(f)),
            Err(e) => {
                warnings.push(format!("{}: `{name}` against `{against}` ({} complete cases): {e}", ds.source, rows.len()));
                fits.push(None);
            }
        }
    }
    let range = xs.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let bal = match (&fits[0], &fits[1]) {
        (Some(a), Some(b)) => match risk::balance((&risks[0], a), (&risks[1], b), range, tolerance) {
            Ok(b) => Some(b),
            Err(e) => {
                warnings.push(format!("{}: no balanced value against `{against}`: {e}", ds.source));
                None
            }
        },
        _ => None,
    };
    let m = risks.len();
    let rep = |v: Option<f64>| f64s(vec![v; m]);
    let per = |g: &dyn Fn(&risk::RiskFit) -> f64| f64s(fits.iter().map(|f| f.as_ref().map(g)).collect());
    let batch = RecordBatch::try_new(
        Arc::new(RISK.arrow_schema()),
        vec![
            strs(risks.to_vec()),
            strs(cols.iter().map(|(u, _)| u.to_string()).collect()),
            strs(vec![against.to_string(); m]),
            strs(vec![xu.to_string(); m]),
            ints(vec![rows.len() as i64; m]),
            per(&|f| f.min),
            per(&|f| f.max),
            per(&|f| f.fit.slope),
            per(&|f| f.fit.intercept),
            per(&|f| f.fit.r),
            per(&|f| f.fit.p),
            rep(bal.as_ref().map(|b| b.x)),
            rep(bal.as_ref().map(|b| b.risk)),
            rep(bal.as_ref().map(|b| b.low)),
            rep(bal.as_ref().map(|b| b.high)),
            rep(Some(tolerance)),
        ],
    )?;
    Ok((batch, warnings))
}
