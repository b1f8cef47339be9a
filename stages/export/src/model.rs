//! A table as statistics programs see it: variables with labels, units,
//! measurement levels and value labels, missing values as missing.

use std::collections::BTreeSet;

use arrow_array::{Array, BooleanArray, Float64Array, Int64Array, StringArray};
use arrow_schema::DataType;
use stance_table::{Role, Table};

use crate::ExportError;

/// SPSS's measurement level (Stata and the dictionary carry it as text).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    Nominal,
    Ordinal,
    Scale,
}

impl Measure {
    pub fn name(self) -> &'static str {
        match self {
            Measure::Nominal => "nominal",
            Measure::Ordinal => "ordinal",
            Measure::Scale => "scale",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Data {
    Number(Vec<Option<f64>>),
    Integer(Vec<Option<i64>>),
    Text(Vec<Option<String>>),
    /// Codes 1…k with their labels (text categories in sorted order;
    /// booleans as 0 = false, 1 = true).
    Category {
        codes: Vec<Option<i32>>,
        labels: Vec<(i32, String)>,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    /// The description with the unit, e.g. "Peak vertical GRF, per kg (N/kg)".
    pub label: String,
    pub unit: String,
    pub measure: Measure,
    pub data: Data,
}

impl Variable {
    pub fn type_name(&self) -> &'static str {
        match self.data {
            Data::Number(_) => "float64",
            Data::Integer(_) => "int64",
            Data::Text(_) => "string",
            Data::Category { .. } => "category",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    pub name: String,
    pub label: String,
    pub rows: usize,
    pub variables: Vec<Variable>,
}

/// Text columns treated as identifiers rather than categories.
const IDENTIFIERS: [&str; 5] = ["subject", "trial", "file", "file_blake3", "warnings"];
/// At most this many distinct values make a text column a category.
pub const MAX_CATEGORIES: usize = 12;

fn label_of(description: &str, unit: &str) -> String {
    match unit {
        "" | "1" => description.to_string(),
        u => format!("{description} ({u})"),
    }
}

impl Dataset {
    /// From a stance table: labels from its registered schema (or field
    /// metadata), categories from short text key columns and booleans.
    pub fn from_table(table: &Table) -> Result<Dataset, ExportError> {
        let schema = table.schema();
        let name = table.table_name.clone().unwrap_or_else(|| "table".into());
        // A gathered table of several kinds is named `a+b` (stance_table::gather).
        let label = match schema {
            Some(s) => s.description.to_string(),
            None if name.contains('+') => format!("{}, joined on their keys", name.split('+').collect::<Vec<_>>().join(" and ")),
            None => name.clone(),
        };
        let mut variables = Vec::new();
        for field in table.batch.schema().fields() {
            let col_name = field.name().as_str();
            let array = table.batch.column_by_name(col_name).expect("field exists");
            let declared = schema.and_then(|s| s.columns.iter().find(|c| c.name == col_name));
            let description = declared
                .map(|c| c.description.to_string())
                .or_else(|| field.metadata().get("description").cloned())
                .unwrap_or_else(|| col_name.to_string());
            let unit = table.unit(col_name);
            let role = table.role(col_name);
            let data = match array.data_type() {
                DataType::Float64 => Data::Number(
                    array.as_any().downcast_ref::<Float64Array>().expect("f64").iter().map(|v| v.filter(|x| x.is_finite())).collect(),
                ),
                DataType::Int64 => Data::Integer(array.as_any().downcast_ref::<Int64Array>().expect("i64").iter().collect()),
                DataType::Boolean => Data::Category {
                    codes: array.as_any().downcast_ref::<BooleanArray>().expect("bool").iter().map(|v| v.map(i32::from)).collect(),
                    labels: vec![(0, "false".into()), (1, "true".into())],
                },
                DataType::Utf8 => {
                    let values: Vec<Option<String>> =
                        array.as_any().downcast_ref::<StringArray>().expect("utf8").iter().map(|v| v.map(str::to_string)).collect();
                    let distinct: BTreeSet<&str> = values.iter().flatten().map(String::as_str).collect();
                    if !IDENTIFIERS.contains(&col_name)
                        && !distinct.is_empty()
                        && distinct.len() <= MAX_CATEGORIES
                        && distinct.iter().all(|v| !v.contains('\n'))
                    {
                        let labels: Vec<(i32, String)> = distinct.iter().enumerate().map(|(i, v)| (i as i32 + 1, v.to_string())).collect();
                        let codes =
                            values.iter().map(|v| v.as_ref().map(|v| labels.iter().find(|(_, l)| l == v).expect("listed").0)).collect();
                        Data::Category { codes, labels }
                    } else {
                        Data::Text(values)
                    }
                }
                other => return Err(ExportError::Unsupported { column: col_name.into(), ty: format!("{other:?}") }),
            };
            let measure = match (&data, role) {
                (Data::Text(_) | Data::Category { .. }, _) => Measure::Nominal,
                (Data::Integer(_), Some(Role::Index)) => Measure::Ordinal,
                _ => Measure::Scale,
            };
            variables.push(Variable { name: col_name.to_string(), label: label_of(&description, &unit), unit, measure, data });
        }
        Ok(Dataset { name, label, rows: table.num_rows(), variables })
    }

    /// Wide layout: one row per combination of the other key columns, one
    /// variable per value column and level of the index column `on` (e.g.
    /// `percent` → `knee_flexion_deg_000` … `_100`), as SPSS users lay out
    /// time-normalised curves.
    pub fn widen(&self, on: &str) -> Result<Dataset, ExportError> {
        let index = self.variables.iter().find(|v| v.name == on).ok_or_else(|| {
            ExportError::Wide(format!(
                "no column `{on}` to spread (columns: {})",
                self.variables.iter().map(|v| v.name.as_str()).collect::<Vec<_>>().join(", ")
            ))
        })?;
        let Data::Integer(levels_col) = &index.data else {
            return Err(ExportError::Wide(format!("`{on}` is not an integer index column")));
        };
        let levels: BTreeSet<i64> = levels_col.iter().flatten().copied().collect();
        let width = levels.iter().map(|l| l.to_string().len()).max().unwrap_or(1).max(3);
        let keys: Vec<&Variable> =
            self.variables.iter().filter(|v| v.name != on && matches!(v.data, Data::Text(_) | Data::Category { .. })).collect();
        let values: Vec<&Variable> = self
            .variables
            .iter()
            .filter(|v| v.name != on && matches!(v.data, Data::Number(_) | Data::Integer(_)) && v.name != "time_s")
            .collect();
        let key_of = |r: usize| -> Vec<String> {
            keys.iter()
                .map(|k| match &k.data {
                    Data::Text(t) => t[r].clone().unwrap_or_default(),
                    Data::Category { codes, .. } => codes[r].map(|c| c.to_string()).unwrap_or_default(),
                    _ => unreachable!(),
                })
                .collect()
        };
        // Groups in order of first appearance, each with its rows by level
        // (and how many rows share that level, to catch ambiguous keys).
        let mut index: std::collections::HashMap<Vec<String>, usize> = std::collections::HashMap::new();
        let mut groups: Vec<(Vec<usize>, std::collections::BTreeMap<i64, (usize, usize)>)> = Vec::new();
        for r in 0..self.rows {
            let g = *index.entry(key_of(r)).or_insert_with(|| {
                groups.push((Vec::new(), Default::default()));
                groups.len() - 1
            });
            groups[g].0.push(r);
            if let Some(level) = levels_col[r] {
                groups[g].1.entry(level).and_modify(|e| e.1 += 1).or_insert((r, 1));
            }
        }
        let mut out = Dataset {
            name: format!("{}_wide", self.name),
            label: format!("{} (wide by {on})", self.label),
            rows: groups.len(),
            variables: Vec::new(),
        };
        for k in &keys {
            let first: Vec<usize> = groups.iter().map(|(rows, _)| rows[0]).collect();
            let data = match &k.data {
                Data::Text(t) => Data::Text(first.iter().map(|&r| t[r].clone()).collect()),
                Data::Category { codes, labels } => {
                    Data::Category { codes: first.iter().map(|&r| codes[r]).collect(), labels: labels.clone() }
                }
                _ => unreachable!(),
            };
            out.variables.push(Variable { data, ..(*k).clone() });
        }
        for v in &values {
            for level in &levels {
                let cell = |by_level: &std::collections::BTreeMap<i64, (usize, usize)>| -> Result<Option<f64>, ExportError> {
                    match by_level.get(level) {
                        Some(&(_, n)) if n > 1 => Err(ExportError::Wide(format!(
                            "{n} rows share the keys and `{on}` = {level}: the other key columns do not identify a row"
                        ))),
                        Some(&(r, _)) => Ok(match &v.data {
                            Data::Number(x) => x[r],
                            Data::Integer(x) => x[r].map(|i| i as f64),
                            _ => None,
                        }),
                        None => Ok(None),
                    }
                };
                let data = Data::Number(groups.iter().map(|(_, by_level)| cell(by_level)).collect::<Result<_, _>>()?);
                out.variables.push(Variable {
                    name: format!("{}_{:0width$}", v.name, level),
                    label: format!("{} at {on} {level}", v.label),
                    unit: v.unit.clone(),
                    measure: Measure::Scale,
                    data,
                });
            }
        }
        Ok(out)
    }
}
