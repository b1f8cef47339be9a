//! `stance-export`: stance tables for statistics programs — CSV with a data
//! dictionary, Parquet, Arrow IPC (Feather v2), SPSS `.sav` and Stata
//! `.dta` — with variable labels (description and unit), value labels for
//! categories, measurement levels and missing values, and a wide layout for
//! time-normalised curves. A library the `stance export` command calls; not
//! a stage (it reads one table and writes one file).
//!
//! Text key columns with at most [`model::MAX_CATEGORIES`] distinct values
//! (other than identifiers such as `subject` and `trial`) and booleans are
//! categories: SPSS gets numeric codes with value labels (text in sorted
//! order coded 1…k; booleans 0/1), the CSV dictionary lists the allowed
//! values, Arrow formats keep text and booleans.

pub mod model;
pub mod sav;
pub mod stata;

use std::path::Path;
use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use model::{Data, Dataset};
use stance_table::Table;

#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("column `{column}` has type {ty}, which the exports do not handle")]
    Unsupported { column: String, ty: String },
    #[error("wide layout: {0}")]
    Wide(String),
    #[error("{0}")]
    Limit(String),
    #[error("writing Stata: {0}")]
    Stata(String),
    #[error(transparent)]
    Arrow(#[from] arrow_schema::ArrowError),
    #[error(transparent)]
    Parquet(#[from] parquet::errors::ParquetError),
    #[error(transparent)]
    Table(#[from] stance_table::TableError),
    #[error("{0}")]
    Io(String),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Csv,
    Parquet,
    Feather,
    Sav,
    Dta,
}

impl Format {
    pub fn parse(s: &str) -> Option<Format> {
        Some(match s {
            "csv" => Format::Csv,
            "parquet" => Format::Parquet,
            "feather" | "arrow" | "ipc" => Format::Feather,
            "sav" | "spss" => Format::Sav,
            "dta" | "stata" => Format::Dta,
            _ => return None,
        })
    }
}

fn csv_err(e: impl std::fmt::Display) -> ExportError {
    ExportError::Io(e.to_string())
}

/// The CSV and its data dictionary (column, label, unit, type, measure,
/// allowed values).
pub fn csv(ds: &Dataset) -> Result<(Vec<u8>, Vec<u8>), ExportError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(ds.variables.iter().map(|v| v.name.as_str())).map_err(csv_err)?;
    for r in 0..ds.rows {
        let row: Vec<String> = ds
            .variables
            .iter()
            .map(|v| match &v.data {
                Data::Number(x) => x[r].map(|f| format!("{f:?}")).unwrap_or_default(),
                Data::Integer(x) => x[r].map(|i| i.to_string()).unwrap_or_default(),
                Data::Text(t) => t[r].clone().unwrap_or_default(),
                Data::Category { codes, labels } => {
                    codes[r].and_then(|c| labels.iter().find(|(k, _)| *k == c)).map(|(_, l)| l.clone()).unwrap_or_default()
                }
            })
            .collect();
        w.write_record(&row).map_err(csv_err)?;
    }
    let data = w.into_inner().map_err(csv_err)?;
    let mut d = csv::Writer::from_writer(Vec::new());
    d.write_record(["column", "label", "unit", "type", "measure", "allowed_values"]).map_err(csv_err)?;
    for v in &ds.variables {
        let allowed = match &v.data {
            Data::Category { labels, .. } => labels.iter().map(|(_, l)| l.as_str()).collect::<Vec<_>>().join("|"),
            _ => String::new(),
        };
        d.write_record([v.name.as_str(), v.label.as_str(), v.unit.as_str(), v.type_name(), v.measure.name(), allowed.as_str()])
            .map_err(csv_err)?;
    }
    Ok((data, d.into_inner().map_err(csv_err)?))
}

/// The dataset as an Arrow batch: categories back to text (booleans to
/// booleans), each field with `unit`, `label` and `measure` metadata.
pub fn to_batch(ds: &Dataset) -> Result<RecordBatch, ExportError> {
    let mut fields = Vec::new();
    let mut arrays: Vec<ArrayRef> = Vec::new();
    for v in &ds.variables {
        let (ty, array): (DataType, ArrayRef) = match &v.data {
            Data::Number(x) => (DataType::Float64, Arc::new(Float64Array::from(x.clone()))),
            Data::Integer(x) => (DataType::Int64, Arc::new(Int64Array::from(x.clone()))),
            Data::Text(t) => (DataType::Utf8, Arc::new(StringArray::from(t.clone()))),
            Data::Category { codes, labels } if labels == &[(0, "false".to_string()), (1, "true".to_string())] => {
                (DataType::Boolean, Arc::new(BooleanArray::from(codes.iter().map(|c| c.map(|c| c == 1)).collect::<Vec<_>>())))
            }
            Data::Category { codes, labels } => (
                DataType::Utf8,
                Arc::new(StringArray::from(
                    codes.iter().map(|c| c.and_then(|c| labels.iter().find(|(k, _)| *k == c)).map(|(_, l)| l.clone())).collect::<Vec<_>>(),
                )),
            ),
        };
        let meta: std::collections::HashMap<String, String> = [
            ("unit".to_string(), v.unit.clone()),
            ("label".to_string(), v.label.clone()),
            ("measure".to_string(), v.measure.name().to_string()),
        ]
        .into_iter()
        .collect();
        fields.push(Field::new(v.name.clone(), ty, true).with_metadata(meta));
        arrays.push(array);
    }
    let schema = Schema::new(fields).with_metadata(
        [("stance.table".to_string(), ds.name.clone()), ("stance.label".to_string(), ds.label.clone())]
            .into_iter()
            .collect::<std::collections::HashMap<String, String>>(),
    );
    Ok(RecordBatch::try_new(Arc::new(schema), arrays)?)
}

fn parquet_bytes(batch: &RecordBatch, provenance: Option<String>) -> Result<Vec<u8>, ExportError> {
    let mut props = parquet::file::properties::WriterProperties::builder()
        .set_compression(parquet::basic::Compression::SNAPPY)
        .set_created_by("stance-export".into());
    if let Some(p) = provenance {
        props = props.set_key_value_metadata(Some(vec![parquet::file::metadata::KeyValue::new("stance.provenance".into(), p)]));
    }
    let mut out = Vec::new();
    let mut w = parquet::arrow::ArrowWriter::try_new(&mut out, batch.schema(), Some(props.build()))?;
    w.write(batch)?;
    w.close()?;
    Ok(out)
}

fn feather_bytes(batch: &RecordBatch) -> Result<Vec<u8>, ExportError> {
    let mut out = Vec::new();
    let mut w = arrow_ipc::writer::FileWriter::try_new(&mut out, &batch.schema())?;
    w.write(batch)?;
    w.finish()?;
    drop(w);
    Ok(out)
}

/// What an export wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Written {
    pub files: Vec<String>,
    pub rows: usize,
    pub variables: usize,
}

/// Export a table (optionally widened on an index column) to `out`,
/// atomically; CSV also writes `<out stem>.dictionary.csv` beside it.
pub fn export(table: &Table, format: Format, out: &Path, wide_on: Option<&str>) -> Result<Written, ExportError> {
    let mut ds = Dataset::from_table(table)?;
    if let Some(on) = wide_on {
        ds = ds.widen(on)?;
    }
    let provenance = table.provenance.as_ref().and_then(serde_json_string);
    let mut files = vec![out.display().to_string()];
    let bytes = match format {
        Format::Csv => {
            let (data, dict) = csv(&ds)?;
            let dict_path = out.with_file_name(format!(
                "{}.dictionary.csv",
                out.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "export".into())
            ));
            stance_table::atomic::write_atomic(&dict_path, &dict)?;
            files.push(dict_path.display().to_string());
            data
        }
        Format::Parquet => parquet_bytes(&to_batch(&ds)?, provenance)?,
        Format::Feather => feather_bytes(&to_batch(&ds)?)?,
        Format::Sav => sav::write(&ds, concat!("stance ", env!("CARGO_PKG_VERSION")))?,
        Format::Dta => stata::write(&ds)?,
    };
    stance_table::atomic::write_atomic(out, &bytes)?;
    Ok(Written { files, rows: ds.rows, variables: ds.variables.len() })
}

fn serde_json_string(p: &stance_table::Provenance) -> Option<String> {
    Some(p.to_json())
}
