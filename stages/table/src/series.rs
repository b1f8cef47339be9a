//! Splitting a table into series: the rows that share every key value
//! (subject, trial, marker, plate, ...), ordered by their index or time.
//! Stages that work on "any stance table" (filtering, statistics) use this.

use arrow_array::{Array, BooleanArray, Int64Array, StringArray};
use arrow_schema::DataType;

use crate::{Role, Table, TableError};

#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// (key column, value) for every key column, in column order.
    pub keys: Vec<(String, String)>,
    /// Row numbers of the series, in index (or time) order.
    pub rows: Vec<usize>,
}

impl Series {
    pub fn key(&self, column: &str) -> Option<&str> {
        self.keys.iter().find(|(k, _)| k == column).map(|(_, v)| v.as_str())
    }

    /// The keys other than subject and trial, as `k=v;k=v` (empty if none).
    pub fn label(&self) -> String {
        self.keys.iter().filter(|(k, _)| k != "subject" && k != "trial").map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(";")
    }
}

fn key_string(array: &dyn Array, row: usize) -> String {
    if array.is_null(row) {
        return String::new();
    }
    match array.data_type() {
        DataType::Utf8 => array.as_any().downcast_ref::<StringArray>().unwrap().value(row).to_string(),
        DataType::Int64 => array.as_any().downcast_ref::<Int64Array>().unwrap().value(row).to_string(),
        DataType::Boolean => array.as_any().downcast_ref::<BooleanArray>().unwrap().value(row).to_string(),
        _ => String::new(),
    }
}

impl Table {
    /// Columns with the given role, in column order.
    pub fn columns_with_role(&self, role: Role) -> Vec<String> {
        self.batch.schema().fields().iter().map(|f| f.name().clone()).filter(|n| self.role(n) == Some(role)).collect()
    }

    /// The series of the table, in order of first appearance.
    pub fn series(&self) -> Result<Vec<Series>, TableError> {
        let keys = self.columns_with_role(Role::Key);
        let key_arrays: Vec<&dyn Array> = keys.iter().map(|k| self.batch.column_by_name(k).expect("listed").as_ref()).collect();
        let mut out: Vec<Series> = Vec::new();
        let mut index: std::collections::HashMap<Vec<String>, usize> = Default::default();
        for row in 0..self.num_rows() {
            let values: Vec<String> = key_arrays.iter().map(|a| key_string(*a, row)).collect();
            let slot = *index.entry(values.clone()).or_insert_with(|| {
                out.push(Series { keys: keys.iter().cloned().zip(values).collect(), rows: Vec::new() });
                out.len() - 1
            });
            out[slot].rows.push(row);
        }
        // Order each series by its index column, else by time.
        let order_by = self.columns_with_role(Role::Index).into_iter().next();
        let time = self.columns_with_role(Role::Time).into_iter().next();
        for s in &mut out {
            if let Some(col) = &order_by {
                let idx = self.i64(col)?;
                s.rows.sort_by_key(|&r| idx.value(r));
            } else if let Some(col) = &time {
                let t = self.f64(col)?;
                s.rows.sort_by(|&a, &b| t.value(a).total_cmp(&t.value(b)));
            }
        }
        Ok(out)
    }
}
