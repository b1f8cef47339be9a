//! Building a registered table by column name, beside the name-keyed
//! readers of [`crate::Table`]: a stage sets each column by the name the
//! schema gives it, in any order, and [`TableBuilder::finish`] lays them out
//! in the schema's order — so no stage builds a table by position, and a
//! column renamed or added in the schema is an error where it is built
//! rather than a silently shifted table.
//!
//! Non-finite floats become nulls (a table never holds NaN or ±∞). The
//! errors are the programmer's (a name the schema does not have, a column
//! of the wrong length, one left unset), and name the table and column.

use std::collections::HashMap;
use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};

use crate::schema::{ColumnType, TableSchema};

#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error("table `{table}`: no column `{column}` in its schema")]
    Unknown { table: &'static str, column: String },
    #[error("table `{table}`: column `{column}` is {found}, the schema says {expected}")]
    Type { table: &'static str, column: String, found: &'static str, expected: &'static str },
    #[error("table `{table}`: column `{column}` has {found} rows, expected {expected}")]
    Length { table: &'static str, column: String, found: usize, expected: usize },
    #[error("table `{table}`: column `{column}` was not set")]
    Unset { table: &'static str, column: &'static str },
    #[error("table `{table}`: {source}")]
    Arrow { table: &'static str, source: arrow_schema::ArrowError },
}

/// Columns of one registered table, set by name.
#[derive(Debug)]
pub struct TableBuilder {
    schema: &'static TableSchema,
    rows: usize,
    columns: HashMap<&'static str, ArrayRef>,
}

impl TableBuilder {
    /// A table of `rows` rows.
    pub fn new(schema: &'static TableSchema, rows: usize) -> TableBuilder {
        TableBuilder { schema, rows, columns: HashMap::new() }
    }

    fn put(&mut self, name: &str, ty: ColumnType, array: ArrayRef) -> Result<&mut Self, BuildError> {
        let table = self.schema.name;
        let column = self.schema.column(name).ok_or_else(|| BuildError::Unknown { table, column: name.into() })?;
        if column.ty != ty {
            return Err(BuildError::Type { table, column: name.into(), found: type_name(ty), expected: type_name(column.ty) });
        }
        if array.len() != self.rows {
            return Err(BuildError::Length { table, column: name.into(), found: array.len(), expected: self.rows });
        }
        self.columns.insert(column.name, array);
        Ok(self)
    }

    /// A text column with the same value in every row (a key: subject, trial, side).
    pub fn text(&mut self, name: &str, value: &str) -> Result<&mut Self, BuildError> {
        let rows = self.rows;
        self.put(name, ColumnType::Utf8, Arc::new(StringArray::from(vec![value; rows])))
    }

    /// A text column, row by row.
    pub fn texts<S: AsRef<str>>(&mut self, name: &str, values: &[S]) -> Result<&mut Self, BuildError> {
        self.put(name, ColumnType::Utf8, Arc::new(StringArray::from_iter_values(values.iter().map(|s| s.as_ref()))))
    }

    /// A float column; missing and non-finite values are null.
    pub fn floats(&mut self, name: &str, values: impl IntoIterator<Item = Option<f64>>) -> Result<&mut Self, BuildError> {
        let array = Float64Array::from(values.into_iter().map(|v| v.filter(|x| x.is_finite())).collect::<Vec<_>>());
        self.put(name, ColumnType::Float64, Arc::new(array))
    }

    /// A one-value float column of a one-row table (a summary row).
    pub fn float(&mut self, name: &str, value: f64) -> Result<&mut Self, BuildError> {
        self.floats(name, std::iter::repeat_n(Some(value), self.rows))
    }

    /// An integer column (frames, counts).
    pub fn ints(&mut self, name: &str, values: impl IntoIterator<Item = i64>) -> Result<&mut Self, BuildError> {
        self.put(name, ColumnType::Int64, Arc::new(Int64Array::from_iter_values(values)))
    }

    /// A boolean column.
    pub fn flags(&mut self, name: &str, values: impl IntoIterator<Item = Option<bool>>) -> Result<&mut Self, BuildError> {
        self.put(name, ColumnType::Bool, Arc::new(BooleanArray::from(values.into_iter().collect::<Vec<_>>())))
    }

    /// The batch, columns in the schema's order.
    pub fn finish(mut self) -> Result<RecordBatch, BuildError> {
        let table = self.schema.name;
        let columns = self
            .schema
            .columns
            .iter()
            .map(|c| self.columns.remove(c.name).ok_or(BuildError::Unset { table, column: c.name }))
            .collect::<Result<Vec<_>, _>>()?;
        RecordBatch::try_new(Arc::new(self.schema.arrow_schema()), columns).map_err(|source| BuildError::Arrow { table, source })
    }
}

fn type_name(t: ColumnType) -> &'static str {
    match t {
        ColumnType::Utf8 => "text",
        ColumnType::Int64 => "int64",
        ColumnType::Float64 => "float64",
        ColumnType::Bool => "boolean",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schema::ACL_METRICS;

    #[test]
    fn columns_by_name_in_any_order_come_out_in_the_schemas() {
        let mut b = TableBuilder::new(&ACL_METRICS, 1);
        b.flags("acl_injury_valgus", [Some(true)]).unwrap().flags("acl_injury_anterior_shear", [Some(false)]).unwrap();
        for c in ["paf_n", "paf_n_kg", "peak_acl_strain", "peak_am_strain", "peak_pl_strain", "peak_anterior_shear_n"] {
            b.float(c, 1.0).unwrap();
        }
        b.float("peak_valgus_moment_nm", f64::NAN).unwrap();
        b.text("side", "R").unwrap().text("trial", "T01").unwrap().text("subject", "S01").unwrap();
        let batch = b.finish().unwrap();
        let names: Vec<String> = batch.schema().fields().iter().map(|f| f.name().clone()).collect();
        assert_eq!(names, ACL_METRICS.columns.iter().map(|c| c.name.to_string()).collect::<Vec<_>>());
        assert_eq!(batch.column_by_name("peak_valgus_moment_nm").unwrap().null_count(), 1, "NaN becomes null");
    }

    #[test]
    fn mistakes_are_named() {
        let mut b = TableBuilder::new(&ACL_METRICS, 2);
        assert!(b.float("paf_newtons", 1.0).unwrap_err().to_string().contains("no column `paf_newtons`"));
        assert!(b.text("paf_n", "x").unwrap_err().to_string().contains("`paf_n` is text, the schema says float64"));
        assert!(b.floats("paf_n", [Some(1.0)]).unwrap_err().to_string().contains("1 rows, expected 2"));
        b.text("subject", "S01").unwrap();
        assert!(b.finish().unwrap_err().to_string().contains("column `trial` was not set"));
    }
}
