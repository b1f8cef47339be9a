//! Reading and writing stance tables as Parquet.
//!
//! A table is written whole: serialised to memory, then atomically placed
//! (see [`crate::atomic`]). Stance tables are per trial or per analysis and
//! fit in memory many times over; in exchange no reader ever sees a partial
//! file and a failed stage leaves nothing behind. A table too large to hold
//! (a Monte Carlo's simulations) is streamed ([`TableStream`]) to a
//! temporary file that is renamed into place when it is complete.

use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{Array, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use crate::provenance::{COLUMNS_KEY, PROVENANCE_KEY, TABLE_KEY};
use crate::schema::{ColumnType, TableSchema, lookup};
use crate::{Provenance, TableError, atomic};

/// A table read from disk.
#[derive(Debug, Clone)]
pub struct Table {
    pub path: PathBuf,
    pub batch: RecordBatch,
    /// Schema name from the `stance.table` metadata, if the file has one.
    pub table_name: Option<String>,
    pub provenance: Option<Provenance>,
}

/// Read a whole Parquet file into one batch, with its stance metadata.
pub fn read_table(path: &Path) -> Result<Table, TableError> {
    let file = File::open(path).map_err(|e| TableError::io(path, e))?;
    let pq = |source| TableError::Parquet { path: path.to_path_buf(), source };
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(pq)?;
    let kv: HashMap<String, String> = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kvs| kvs.iter().filter_map(|kv| kv.value.clone().map(|v| (kv.key.clone(), v))).collect())
        .unwrap_or_default();
    let schema = builder.schema().clone();
    let reader = builder.build().map_err(pq)?;
    let mut batches = Vec::new();
    for batch in reader {
        batches.push(batch.map_err(|source| TableError::Arrow { path: path.to_path_buf(), source })?);
    }
    let batch =
        arrow_select::concat::concat_batches(&schema, &batches).map_err(|source| TableError::Arrow { path: path.to_path_buf(), source })?;
    let provenance = match kv.get(PROVENANCE_KEY) {
        Some(json) => Some(serde_json::from_str(json).map_err(|e| TableError::Metadata {
            path: path.to_path_buf(),
            key: PROVENANCE_KEY.into(),
            message: format!("not valid provenance JSON: {e}"),
        })?),
        None => None,
    };
    let table = Table { path: path.to_path_buf(), batch, table_name: kv.get(TABLE_KEY).cloned(), provenance };
    if let Some(schema) = table.schema() {
        check(schema, &table.batch, path)?;
    }
    Ok(table)
}

/// Write `batch` as a table of `schema` to `path`, atomically, with
/// provenance. The batch is checked against the schema first; columns are
/// stamped with the schema's unit/role/description metadata (extra columns of
/// an open schema keep the metadata they arrive with).
pub fn write_table(path: &Path, schema: &TableSchema, batch: &RecordBatch, provenance: &Provenance) -> Result<(), TableError> {
    check(schema, batch, path)?;
    write_inner(path, schema.name, Some(schema), batch, provenance, &[])
}

/// [`write_table`] with further key-value metadata (e.g. per-channel units
/// of a long table), appended after stance's own keys.
pub fn write_table_with_metadata(
    path: &Path,
    schema: &TableSchema,
    batch: &RecordBatch,
    provenance: &Provenance,
    extra: &[(String, String)],
) -> Result<(), TableError> {
    check(schema, batch, path)?;
    write_inner(path, schema.name, Some(schema), batch, provenance, extra)
}

/// Write a batch under a table name: checked against the registered schema
/// of that name when there is one; otherwise (a user's own table, passing
/// through a stage that works on any table) written with the field metadata
/// it carries.
pub fn write_named(path: &Path, name: &str, batch: &RecordBatch, provenance: &Provenance) -> Result<(), TableError> {
    match lookup(name) {
        Some(schema) => write_table(path, schema, batch, provenance),
        None => write_inner(path, name, None, batch, provenance, &[]),
    }
}

/// The Arrow schema (the columns stamped with the schema's metadata, the
/// table name and provenance on the schema) and the Parquet writer's
/// properties (stance's keys, then `extra`) of a table written as `name`.
fn stamped(
    name: &str,
    schema: Option<&TableSchema>,
    batch_schema: &Schema,
    provenance: &Provenance,
    extra: &[(String, String)],
) -> (Arc<Schema>, WriterProperties) {
    let fields: Vec<Field> = batch_schema
        .fields()
        .iter()
        .map(|f| match schema.and_then(|s| s.column(f.name())) {
            Some(c) => c.field().with_nullable(f.is_nullable() || c.nullable),
            None => f.as_ref().clone(),
        })
        .collect();
    let columns_doc: Vec<serde_json::Value> = fields
        .iter()
        .map(|f| {
            let md = f.metadata();
            serde_json::json!({
                "name": f.name(),
                "unit": md.get("unit").cloned().unwrap_or_default(),
                "role": md.get("role").cloned().unwrap_or_else(|| "value".into()),
                "description": md.get("description").cloned().unwrap_or_default(),
            })
        })
        .collect();
    let kv: Vec<KeyValue> = vec![
        KeyValue::new(TABLE_KEY.to_string(), name.to_string()),
        KeyValue::new(COLUMNS_KEY.to_string(), serde_json::Value::Array(columns_doc).to_string()),
        KeyValue::new(PROVENANCE_KEY.to_string(), provenance.to_json()),
    ]
    .into_iter()
    .chain(extra.iter().map(|(k, v)| KeyValue::new(k.clone(), v.clone())))
    .collect();
    let mut schema_md = HashMap::new();
    schema_md.insert(TABLE_KEY.to_string(), name.to_string());
    schema_md.insert(PROVENANCE_KEY.to_string(), provenance.to_json());
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_key_value_metadata(Some(kv))
        .set_created_by(format!("stance-table {}", env!("CARGO_PKG_VERSION")))
        .build();
    (Arc::new(Schema::new_with_metadata(fields, schema_md)), props)
}

fn write_inner(
    path: &Path,
    name: &str,
    schema: Option<&TableSchema>,
    batch: &RecordBatch,
    provenance: &Provenance,
    extra: &[(String, String)],
) -> Result<(), TableError> {
    let (arrow_schema, props) = stamped(name, schema, &batch.schema(), provenance, extra);
    let batch = RecordBatch::try_new(arrow_schema.clone(), batch.columns().to_vec())
        .map_err(|source| TableError::Arrow { path: path.to_path_buf(), source })?;
    let pq = |source| TableError::Parquet { path: path.to_path_buf(), source };
    let mut writer = ArrowWriter::try_new(Vec::new(), arrow_schema, Some(props)).map_err(pq)?;
    writer.write(&batch).map_err(pq)?;
    let bytes = writer.into_inner().map_err(pq)?;
    atomic::write_table_bytes(path, &bytes)
}

/// A registered table written batch by batch, for tables too large to hold
/// (a Monte Carlo's simulations): each batch is checked against the schema
/// and written as its own row group to a temporary file beside the target;
/// [`TableStream::finish`] closes it, syncs it and renames it over the
/// target, so a reader sees the old table or the whole new one. Dropped
/// unfinished (an error, a panic), the temporary file is removed.
pub struct TableStream {
    path: PathBuf,
    tmp: PathBuf,
    schema: &'static TableSchema,
    arrow_schema: Arc<Schema>,
    writer: Option<ArrowWriter<File>>,
    rows: usize,
}

impl TableStream {
    /// Start a table of `schema` at `path` (its folder created).
    pub fn create(path: &Path, schema: &'static TableSchema, provenance: &Provenance) -> Result<TableStream, TableError> {
        let (arrow_schema, props) = stamped(schema.name, Some(schema), &schema.arrow_schema(), provenance, &[]);
        let tmp = atomic::temp_for(path)?;
        let file = File::create(&tmp).map_err(|e| TableError::io(&tmp, e))?;
        let writer = ArrowWriter::try_new(file, arrow_schema.clone(), Some(props))
            .map_err(|source| TableError::Parquet { path: path.to_path_buf(), source })?;
        Ok(TableStream { path: path.to_path_buf(), tmp, schema, arrow_schema, writer: Some(writer), rows: 0 })
    }

    /// Append a batch (one row group).
    pub fn write(&mut self, batch: &RecordBatch) -> Result<(), TableError> {
        check(self.schema, batch, &self.path)?;
        let path = &self.path;
        let batch = RecordBatch::try_new(self.arrow_schema.clone(), batch.columns().to_vec())
            .map_err(|source| TableError::Arrow { path: path.clone(), source })?;
        let writer = self.writer.as_mut().expect("written only before finish");
        let pq = |source| TableError::Parquet { path: path.clone(), source };
        writer.write(&batch).map_err(pq)?;
        writer.flush().map_err(pq)?;
        self.rows += batch.num_rows();
        Ok(())
    }

    /// Close the file and put it in place; the rows written.
    pub fn finish(mut self) -> Result<usize, TableError> {
        let writer = self.writer.take().expect("finished once");
        let file = writer.into_inner().map_err(|source| TableError::Parquet { path: self.path.clone(), source })?;
        atomic::commit(file, &self.tmp, &self.path)?;
        Ok(self.rows)
    }
}

impl Drop for TableStream {
    fn drop(&mut self) {
        if self.writer.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Check a batch against a schema: every declared column present with its
/// type, no nulls in non-nullable columns, extra columns only where the
/// schema is open and only as float64 values with a unit.
pub fn check(schema: &TableSchema, batch: &RecordBatch, path: &Path) -> Result<(), TableError> {
    let err = |column: &str, expected: String| TableError::Column { path: path.to_path_buf(), column: column.to_string(), expected };
    let arrow = batch.schema();
    for c in schema.columns {
        let Some((i, f)) = arrow.column_with_name(c.name) else {
            return Err(err(c.name, format!("missing; table `{}` requires it ({})", schema.name, c.description)));
        };
        if f.data_type() != &c.ty.data_type() {
            return Err(err(c.name, format!("expected type {:?}, found {:?}", c.ty.data_type(), f.data_type())));
        }
        if !c.nullable && batch.column(i).null_count() > 0 {
            return Err(err(c.name, format!("{} null values; this column may not be null", batch.column(i).null_count())));
        }
    }
    for f in arrow.fields() {
        if schema.column(f.name()).is_some() {
            continue;
        }
        if !schema.open {
            return Err(err(f.name(), format!("not a column of table `{}` (its schema is closed)", schema.name)));
        }
        if f.data_type() != &DataType::Float64 {
            return Err(err(f.name(), "extra columns must be float64 values".into()));
        }
    }
    Ok(())
}

impl Table {
    /// The registered schema this table claims, if any.
    pub fn schema(&self) -> Option<&'static TableSchema> {
        self.table_name.as_deref().and_then(lookup)
    }

    pub fn num_rows(&self) -> usize {
        self.batch.num_rows()
    }

    fn column_of(&self, name: &str, ty: ColumnType) -> Result<&dyn Array, TableError> {
        let col = self.batch.column_by_name(name).ok_or_else(|| TableError::Column {
            path: self.path.clone(),
            column: name.into(),
            expected: "missing".into(),
        })?;
        if col.data_type() != &ty.data_type() {
            return Err(TableError::Column {
                path: self.path.clone(),
                column: name.into(),
                expected: format!("expected {:?}, found {:?}", ty.data_type(), col.data_type()),
            });
        }
        Ok(col.as_ref())
    }

    pub fn f64(&self, name: &str) -> Result<&Float64Array, TableError> {
        Ok(self.column_of(name, ColumnType::Float64)?.as_any().downcast_ref().expect("type checked"))
    }

    pub fn i64(&self, name: &str) -> Result<&Int64Array, TableError> {
        Ok(self.column_of(name, ColumnType::Int64)?.as_any().downcast_ref().expect("type checked"))
    }

    pub fn str(&self, name: &str) -> Result<&StringArray, TableError> {
        Ok(self.column_of(name, ColumnType::Utf8)?.as_any().downcast_ref().expect("type checked"))
    }

    pub fn bool(&self, name: &str) -> Result<&BooleanArray, TableError> {
        Ok(self.column_of(name, ColumnType::Bool)?.as_any().downcast_ref().expect("type checked"))
    }

    /// Unit of a column from its field metadata (empty if none).
    pub fn unit(&self, name: &str) -> String {
        self.batch.schema().field_with_name(name).ok().and_then(|f| f.metadata().get("unit").cloned()).unwrap_or_default()
    }

    /// Role of a column from its field metadata; columns without it are
    /// classified by type and name (strings are keys, `frame`/`sample` the
    /// index, `time_s` time, floats values).
    pub fn role(&self, name: &str) -> Option<crate::Role> {
        use crate::Role;
        let schema = self.batch.schema();
        let f = schema.field_with_name(name).ok()?;
        Some(match f.metadata().get("role").map(String::as_str) {
            Some("key") => Role::Key,
            Some("index") => Role::Index,
            Some("time") => Role::Time,
            Some("value") => Role::Value,
            _ => match (name, f.data_type()) {
                ("time_s", _) => Role::Time,
                ("frame" | "sample", _) => Role::Index,
                (_, DataType::Utf8 | DataType::Boolean) => Role::Key,
                (_, DataType::Int64) => Role::Key,
                _ => Role::Value,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schema::{FORCES, MARKERS};

    fn grf_batch(n: usize, fz: impl Fn(usize) -> Option<f64>) -> RecordBatch {
        let s = |v: &str| Arc::new(StringArray::from(vec![v; n])) as Arc<dyn Array>;
        let plate = Arc::new(Int64Array::from(vec![1; n])) as Arc<dyn Array>;
        let f = |g: &dyn Fn(usize) -> Option<f64>| Arc::new(Float64Array::from((0..n).map(g).collect::<Vec<_>>())) as Arc<dyn Array>;
        RecordBatch::try_new(
            Arc::new(FORCES.arrow_schema()),
            vec![
                s("S01"),
                s("T01"),
                plate,
                Arc::new(Int64Array::from((0..n as i64).collect::<Vec<_>>())),
                f(&|i| Some(i as f64 / 1000.0)),
                f(&|_| Some(1.0)),
                f(&|_| Some(-2.0)),
                f(&fz),
                f(&|_| Some(0.5)),
                f(&|_| Some(0.25)),
                f(&|_| Some(0.0)),
                f(&|_| None),
                f(&|_| None),
                f(&|_| None),
                f(&|_| Some(0.0)),
            ],
        )
        .unwrap()
    }

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("stance-io-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn round_trip_keeps_values_units_and_provenance_and_is_deterministic() {
        let dir = tmp("rt");
        let batch = grf_batch(500, |i| Some((i as f64 * 0.01).sin() * 800.0));
        let prov = Provenance::new("test", "0.0.0", serde_json::json!({"b": 2, "a": 1}));
        let p1 = dir.join("a.parquet");
        let p2 = dir.join("b.parquet");
        write_table(&p1, &FORCES, &batch, &prov).unwrap();
        write_table(&p2, &FORCES, &batch, &prov).unwrap();
        assert_eq!(std::fs::read(&p1).unwrap(), std::fs::read(&p2).unwrap());
        let t = read_table(&p1).unwrap();
        assert_eq!(t.table_name.as_deref(), Some("forces"));
        assert_eq!(t.provenance.as_ref().unwrap(), &prov);
        assert_eq!(t.unit("fz_n"), "N");
        assert_eq!(t.unit("tz_nm"), "N m");
        assert_eq!(t.f64("fz_n").unwrap().value(100), (1.0f64).sin() * 800.0);
        assert_eq!(t.f64("cop_x_m").unwrap().null_count(), 500);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn rejects_missing_columns_wrong_types_and_extras_naming_the_column() {
        let dir = tmp("bad");
        let prov = Provenance::new("test", "0", serde_json::json!({}));
        let batch = grf_batch(3, |_| Some(1.0));
        // Writing a grf batch as a markers table: `marker` is missing.
        let e = write_table(&dir.join("x.parquet"), &MARKERS, &batch, &prov).unwrap_err();
        assert!(e.to_string().contains("column `marker`"), "{e}");
        assert!(!dir.join("x.parquet").exists());
        // Extra column in a closed schema.
        let extra = Field::new("bogus_n", DataType::Float64, true);
        let mut fields: Vec<Field> = batch.schema().fields().iter().map(|f| f.as_ref().clone()).collect();
        fields.push(extra);
        let mut cols = batch.columns().to_vec();
        cols.push(Arc::new(Float64Array::from(vec![1.0, 2.0, 3.0])));
        let b2 = RecordBatch::try_new(Arc::new(Schema::new(fields)), cols).unwrap();
        let e = write_table(&dir.join("y.parquet"), &FORCES, &b2, &prov).unwrap_err();
        assert!(e.to_string().contains("`bogus_n`"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn truncated_file_is_a_clear_error_naming_it() {
        let dir = tmp("trunc");
        let p = dir.join("t.parquet");
        let prov = Provenance::new("test", "0", serde_json::json!({}));
        write_table(&p, &FORCES, &grf_batch(100, |_| Some(3.0)), &prov).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
        let e = read_table(&p).unwrap_err();
        assert!(e.to_string().contains("t.parquet"), "{e}");
        assert!(e.to_string().contains("Parquet"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
