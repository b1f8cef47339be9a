//! Several tables as one dataset, as statistics programs want them: tables
//! of one kind (the same columns: one `landing_metrics` file per trial) are
//! appended as rows, in the order given; tables of different kinds (the
//! inverse dynamics' `landing_metrics` and the ACL stage's `acl_metrics`)
//! are joined on the key columns they share (`subject`, `trial`, `side`).
//!
//! A joined table is named after its kinds (`landing_metrics+acl_metrics`),
//! a name no schema registers, so readers take its columns' units, roles
//! and descriptions from their field metadata. The join is a full outer join: every row of the first kind, in its
//! order, with the matching row of the next kind (or nulls), then the next
//! kind's rows that match none, so a trial the ACL stage skipped keeps its
//! inverse-dynamics metrics and nothing is dropped silently. A key that
//! appears twice within one kind, a value column that two kinds both
//! define, and a kind that shares no key column are errors naming the
//! files.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use arrow_array::{Array, ArrayRef, RecordBatch, StringArray, UInt32Array};
use arrow_schema::{DataType, Field, Schema};

use crate::{Role, Table, TableError};

/// Append tables of one kind and join the kinds on their shared keys.
pub fn gather(tables: Vec<Table>) -> Result<Table, TableError> {
    let mut kinds: Vec<Vec<Table>> = Vec::new();
    for t in tables {
        let names = column_names(&t);
        match kinds.iter_mut().find(|k| column_names(&k[0]) == names) {
            Some(k) => k.push(t),
            None => kinds.push(vec![t]),
        }
    }
    let mut kinds = kinds.into_iter().map(append);
    let Some(first) = kinds.next() else {
        return Err(TableError::Join { path: PathBuf::from("(no tables)"), message: "at least one input table is needed".into() });
    };
    kinds.try_fold(first?, |left, right| join(left, right?))
}

fn column_names(t: &Table) -> Vec<String> {
    t.batch.schema().fields().iter().map(|f| f.name().clone()).collect()
}

/// Tables with the same columns, one after the other.
fn append(tables: Vec<Table>) -> Result<Table, TableError> {
    let first = &tables[0];
    let path = if tables.len() == 1 {
        first.path.clone()
    } else {
        PathBuf::from(format!("{} and {} more", first.path.display(), tables.len() - 1))
    };
    let schema = first.batch.schema();
    for t in &tables[1..] {
        for (f, g) in schema.fields().iter().zip(t.batch.schema().fields()) {
            if f.data_type() != g.data_type() {
                return Err(TableError::Column {
                    path: t.path.clone(),
                    column: f.name().clone(),
                    expected: format!("{:?} as in {}, found {:?}", f.data_type(), first.path.display(), g.data_type()),
                });
            }
        }
    }
    let batch = if tables.len() == 1 {
        first.batch.clone()
    } else {
        arrow_select::concat::concat_batches(&schema, tables.iter().map(|t| &t.batch))
            .map_err(|source| TableError::Arrow { path: path.clone(), source })?
    };
    Ok(Table { path, batch, table_name: first.table_name.clone(), provenance: None })
}

/// The key columns (text, role key) of a table, in its column order.
fn keys(t: &Table) -> Vec<String> {
    t.batch
        .schema()
        .fields()
        .iter()
        .filter(|f| f.data_type() == &DataType::Utf8 && t.role(f.name()) == Some(Role::Key))
        .map(|f| f.name().clone())
        .collect()
}

/// Each row's key tuple; a tuple seen twice is an error.
fn index(t: &Table, on: &[String]) -> Result<(Vec<Vec<Option<String>>>, HashMap<Vec<Option<String>>, usize>), TableError> {
    let cols: Vec<&StringArray> = on.iter().map(|k| t.str(k)).collect::<Result<_, _>>()?;
    let mut rows = Vec::with_capacity(t.num_rows());
    let mut map = HashMap::new();
    for r in 0..t.num_rows() {
        let key: Vec<Option<String>> = cols.iter().map(|c| c.is_valid(r).then(|| c.value(r).to_string())).collect();
        if map.insert(key.clone(), r).is_some() {
            let shown: Vec<String> = on.iter().zip(&key).map(|(k, v)| format!("{k} = {}", v.as_deref().unwrap_or("null"))).collect();
            return Err(TableError::Column {
                path: t.path.clone(),
                column: on.join(", "),
                expected: format!("one row per key to join on, found {} twice", shown.join(", ")),
            });
        }
        rows.push(key);
    }
    Ok((rows, map))
}

/// Full outer join of two kinds on their shared key columns.
fn join(left: Table, right: Table) -> Result<Table, TableError> {
    let right_keys = keys(&right);
    let on: Vec<String> = keys(&left).into_iter().filter(|k| right_keys.contains(k)).collect();
    if on.is_empty() {
        return Err(TableError::Join {
            path: right.path.clone(),
            message: format!(
                "shares no key column (subject, trial, side …) with {} to join on: is it a table of this analysis?",
                left.path.display()
            ),
        });
    }
    let left_names = column_names(&left);
    for name in column_names(&right) {
        if !on.contains(&name) && left_names.contains(&name) {
            return Err(TableError::Column {
                path: right.path.clone(),
                column: name,
                expected: format!("a column only one kind of table defines; {} has it too", left.path.display()),
            });
        }
    }
    let (left_rows, _) = index(&left, &on)?;
    let (right_rows, right_map) = index(&right, &on)?;
    // Output rows: (left row, right row), either absent.
    let mut pairs: Vec<(Option<u32>, Option<u32>)> =
        left_rows.iter().enumerate().map(|(l, key)| (Some(l as u32), right_map.get(key).map(|&r| r as u32))).collect();
    let matched: std::collections::HashSet<u32> = pairs.iter().filter_map(|p| p.1).collect();
    pairs.extend((0..right.num_rows() as u32).filter(|r| !matched.contains(r)).map(|r| (None, Some(r))));
    let arrow = |source| TableError::Arrow { path: right.path.clone(), source };
    let take = |t: &Table, name: &str, side: &dyn Fn(&(Option<u32>, Option<u32>)) -> Option<u32>| -> Result<ArrayRef, TableError> {
        let idx = UInt32Array::from(pairs.iter().map(side).collect::<Vec<_>>());
        arrow_select::take::take(t.batch.column_by_name(name).expect("own column"), &idx, None).map_err(arrow)
    };
    let mut fields: Vec<Field> = Vec::new();
    let mut columns: Vec<ArrayRef> = Vec::new();
    let left_schema = left.batch.schema();
    for f in left_schema.fields() {
        let col = if let Some(k) = on.iter().position(|k| k == f.name()) {
            // Keys from whichever side has the row.
            let values: Vec<Option<String>> = pairs
                .iter()
                .map(|(l, r)| match (l, r) {
                    (Some(l), _) => left_rows[*l as usize][k].clone(),
                    (None, Some(r)) => right_rows[*r as usize][k].clone(),
                    (None, None) => None,
                })
                .collect();
            Arc::new(StringArray::from(values)) as ArrayRef
        } else {
            take(&left, f.name(), &|p| p.0)?
        };
        fields.push(f.as_ref().clone().with_nullable(true));
        columns.push(col);
    }
    let right_schema = right.batch.schema();
    for f in right_schema.fields().iter().filter(|f| !on.contains(f.name())) {
        fields.push(f.as_ref().clone().with_nullable(true));
        columns.push(take(&right, f.name(), &|p| p.1)?);
    }
    let path = PathBuf::from(format!("{} joined with {}", left.path.display(), right.path.display()));
    let batch =
        RecordBatch::try_new(Arc::new(Schema::new(fields)), columns).map_err(|source| TableError::Arrow { path: path.clone(), source })?;
    let name = |t: &Table| t.table_name.clone().unwrap_or_else(|| "table".into());
    Ok(Table { path, batch, table_name: Some(format!("{}+{}", name(&left), name(&right))), provenance: None })
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_array::Float64Array;
    use std::collections::HashMap as Map;

    fn field(name: &str, ty: DataType, role: &str) -> Field {
        Field::new(name, ty, true).with_metadata(Map::from([("role".to_string(), role.to_string()), ("unit".to_string(), "N".to_string())]))
    }

    fn table(path: &str, value: &str, rows: &[(&str, &str, f64)]) -> Table {
        let schema = Schema::new(vec![
            field("subject", DataType::Utf8, "key"),
            field("trial", DataType::Utf8, "key"),
            field(value, DataType::Float64, "value"),
        ]);
        let cols: Vec<ArrayRef> = vec![
            Arc::new(StringArray::from(rows.iter().map(|r| r.0).collect::<Vec<_>>())),
            Arc::new(StringArray::from(rows.iter().map(|r| r.1).collect::<Vec<_>>())),
            Arc::new(Float64Array::from(rows.iter().map(|r| r.2).collect::<Vec<_>>())),
        ];
        Table {
            path: PathBuf::from(path),
            batch: RecordBatch::try_new(Arc::new(schema), cols).unwrap(),
            table_name: None,
            provenance: None,
        }
    }

    fn strings(t: &Table, c: &str) -> Vec<Option<String>> {
        let a = t.str(c).unwrap();
        (0..a.len()).map(|r| a.is_valid(r).then(|| a.value(r).to_string())).collect()
    }

    fn floats(t: &Table, c: &str) -> Vec<Option<f64>> {
        let a = t.f64(c).unwrap();
        (0..a.len()).map(|r| a.is_valid(r).then(|| a.value(r))).collect()
    }

    #[test]
    fn appends_one_kind_and_joins_kinds_on_shared_keys() {
        let t = gather(vec![
            table("a1", "pvgrf_n_kg", &[("S01", "T01", 1.0)]),
            table("b1", "paf_n", &[("S02", "T01", 20.0), ("S01", "T01", 10.0)]),
            table("a2", "pvgrf_n_kg", &[("S02", "T01", 2.0), ("S03", "T01", 3.0)]),
            table("b2", "paf_n", &[("S04", "T01", 40.0)]),
        ])
        .unwrap();
        assert_eq!(strings(&t, "subject"), ["S01", "S02", "S03", "S04"].map(|s| Some(s.to_string())));
        assert_eq!(floats(&t, "pvgrf_n_kg"), [Some(1.0), Some(2.0), Some(3.0), None]);
        assert_eq!(floats(&t, "paf_n"), [Some(10.0), Some(20.0), None, Some(40.0)]);
        assert_eq!(t.unit("paf_n"), "N");
        assert_eq!(t.role("paf_n"), Some(Role::Value));
    }

    #[test]
    fn ambiguous_and_foreign_tables_are_named() {
        let e = gather(vec![table("a", "x", &[("S01", "T01", 1.0)]), table("b", "y", &[("S01", "T01", 1.0), ("S01", "T01", 2.0)])])
            .unwrap_err()
            .to_string();
        assert!(e.contains("b") && e.contains("subject = S01, trial = T01 twice"), "{e}");
        let e = gather(vec![table("a", "x", &[("S01", "T01", 1.0)]), table("b", "x", &[("S01", "T01", 1.0)]).with_extra()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("`x`") && e.contains("a has it too"), "{e}");
        let lone = Table {
            path: PathBuf::from("c"),
            batch: RecordBatch::try_new(
                Arc::new(Schema::new(vec![field("v", DataType::Float64, "value")])),
                vec![Arc::new(Float64Array::from(vec![1.0]))],
            )
            .unwrap(),
            table_name: None,
            provenance: None,
        };
        let e = gather(vec![table("a", "x", &[("S01", "T01", 1.0)]), lone]).unwrap_err().to_string();
        assert!(e.starts_with("c: shares no key column") && e.contains("with a to join on"), "{e}");
    }

    impl Table {
        /// The same table with one more value column, so that it is another kind.
        fn with_extra(mut self) -> Table {
            let mut fields: Vec<Field> = self.batch.schema().fields().iter().map(|f| f.as_ref().clone()).collect();
            fields.push(field("extra", DataType::Float64, "value"));
            let mut cols = self.batch.columns().to_vec();
            cols.push(Arc::new(Float64Array::from(vec![0.0; self.num_rows()])));
            self.batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), cols).unwrap();
            self
        }
    }
}
