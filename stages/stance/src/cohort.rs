//! The cohort manifest: a CSV with one row per trial.
//!
//! Required columns: `subject`, `trial`, `file`, `sex`, `mass_kg`,
//! `height_m`, `age_y`. Any further columns are kept and offered to stages as
//! placeholders (`{group}`) and in the `STANCE_ROW` environment variable.
//! Checked on load: required columns present, (subject, trial) unique, no
//! empty identifiers, `sex` one of F/M (or female/male), and the numbers
//! numeric and plausible for humans — a manifest in pounds or centimetres is
//! an error, not a silent factor of 2.2 or 100. `sex`, `mass_kg`, `height_m`
//! and `age_y` may be left empty where a data set does not publish them;
//! stages that need them say so.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result, bail};

pub const REQUIRED: [&str; 7] = ["subject", "trial", "file", "sex", "mass_kg", "height_m", "age_y"];

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Row {
    /// Column name → value, in manifest column order.
    pub values: Vec<(String, String)>,
}

impl Row {
    pub fn get(&self, column: &str) -> Option<&str> {
        self.values.iter().find(|(k, _)| k == column).map(|(_, v)| v.as_str())
    }
    pub fn subject(&self) -> &str {
        self.get("subject").expect("checked on load")
    }
    pub fn trial(&self) -> &str {
        self.get("trial").expect("checked on load")
    }
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::Value::Object(self.values.iter().map(|(k, v)| (k.clone(), serde_json::Value::String(v.clone()))).collect())
    }
}

#[derive(Debug, Clone)]
pub struct Cohort {
    pub columns: Vec<String>,
    pub rows: Vec<Row>,
}

impl Cohort {
    pub fn load(path: &Path) -> Result<Cohort> {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read cohort manifest {}", path.display()))?;
        Self::parse(&text, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<Cohort> {
        let file = path.display();
        let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).comment(Some(b'#')).from_reader(text.as_bytes());
        let columns: Vec<String> =
            reader.headers().with_context(|| format!("{file}: cannot read the header row"))?.iter().map(str::to_string).collect();
        for required in REQUIRED {
            if !columns.iter().any(|c| c == required) {
                bail!("{file}: column `{required}` is missing; a cohort manifest needs {}", REQUIRED.join(", "));
            }
        }
        let mut seen = BTreeMap::new();
        let mut rows = Vec::new();
        for (i, record) in reader.records().enumerate() {
            let line = i + 2;
            let record = record.with_context(|| format!("{file}: line {line}: malformed CSV"))?;
            let values: Vec<(String, String)> = columns.iter().cloned().zip(record.iter().map(str::to_string)).collect();
            let row = Row { values };
            for id in ["subject", "trial", "file"] {
                let v = row.get(id).unwrap_or("");
                if v.is_empty() {
                    bail!("{file}: line {line}: column `{id}` is empty");
                }
            }
            for id in ["subject", "trial"] {
                let v = row.get(id).unwrap();
                if v.contains(['/', '\\']) || v.starts_with('.') {
                    bail!("{file}: line {line}: column `{id}`: `{v}` cannot be used in file names (no `/`, `\\` or leading `.`)");
                }
            }
            let sex = row.get("sex").unwrap();
            if !sex.is_empty() && !["F", "M", "f", "m", "female", "male"].contains(&sex) {
                bail!("{file}: line {line}: column `sex`: expected F or M, found `{sex}`");
            }
            check_number(&row, "mass_kg", 10.0, 300.0, "kilograms", file.to_string(), line)?;
            check_number(&row, "height_m", 0.5, 2.5, "metres", file.to_string(), line)?;
            check_number(&row, "age_y", 1.0, 120.0, "years", file.to_string(), line)?;
            let key = (row.subject().to_string(), row.trial().to_string());
            if let Some(first) = seen.insert(key.clone(), line) {
                bail!("{file}: line {line}: subject `{}` trial `{}` already appears on line {first}", key.0, key.1);
            }
            rows.push(row);
        }
        if rows.is_empty() {
            bail!("{file}: the manifest has no trials");
        }
        Ok(Cohort { columns, rows })
    }

    /// Subjects in order of first appearance.
    pub fn subjects(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for r in &self.rows {
            if !out.contains(&r.subject()) {
                out.push(r.subject());
            }
        }
        out
    }

    pub fn rows_of(&self, subject: &str) -> Vec<&Row> {
        self.rows.iter().filter(|r| r.subject() == subject).collect()
    }
}

fn check_number(row: &Row, column: &str, lo: f64, hi: f64, unit: &str, file: String, line: usize) -> Result<()> {
    let v = row.get(column).unwrap();
    if v.is_empty() {
        return Ok(());
    }
    let x: f64 = v
        .parse()
        .ok()
        .filter(|x: &f64| x.is_finite())
        .with_context(|| format!("{file}: line {line}: column `{column}`: `{v}` is not a number"))?;
    if !(lo..=hi).contains(&x) {
        bail!("{file}: line {line}: column `{column}`: {x} is outside {lo}–{hi}; expected {unit} (wrong units?)");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = "subject,trial,file,sex,mass_kg,height_m,age_y,group\n";

    #[test]
    fn keeps_extra_columns_and_orders_subjects() {
        let c = Cohort::parse(
            &format!("{HEAD}S02,T1,a.c3d,F,60,1.7,22,ctl\nS01,T1,b.c3d,M,80,1.8,25,exp\nS02,T2,c.c3d,F,60,1.7,22,ctl\n"),
            Path::new("m.csv"),
        )
        .unwrap();
        assert_eq!(c.subjects(), vec!["S02", "S01"]);
        assert_eq!(c.rows[1].get("group"), Some("exp"));
        assert_eq!(c.rows_of("S02").len(), 2);
    }

    #[test]
    fn demographics_may_be_unknown() {
        let c = Cohort::parse(&format!("{HEAD}S1,T1,a,,,,,x\n"), Path::new("m.csv")).unwrap();
        assert_eq!(c.rows[0].get("mass_kg"), Some(""));
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let cases = [
            (format!("{HEAD}S1,T1,a,F,600,1.7,20,x\n"), "line 2: column `mass_kg`"),
            (format!("{HEAD}S1,T1,a,F,60,170,20,x\n"), "column `height_m`"),
            (format!("{HEAD}S1,T1,a,X,60,1.7,20,x\n"), "column `sex`"),
            (format!("{HEAD}S1,T1,a,F,sixty,1.7,20,x\n"), "is not a number"),
            (format!("{HEAD}S1,T1,a,F,60,1.7,20,x\nS1,T1,b,F,60,1.7,20,x\n"), "already appears on line 2"),
            ("subject,trial,file\nS1,T1,a\n".to_string(), "column `sex` is missing"),
            (format!("{HEAD}S1,,a,F,60,1.7,20,x\n"), "column `trial` is empty"),
            (format!("{HEAD}S1,../x,a,F,60,1.7,20,x\n"), "cannot be used in file names"),
        ];
        for (text, expected) in cases {
            let e = Cohort::parse(&text, Path::new("m.csv")).unwrap_err();
            let msg = format!("{e:#}");
            assert!(msg.contains("m.csv") && msg.contains(expected), "{msg}");
        }
    }
}
