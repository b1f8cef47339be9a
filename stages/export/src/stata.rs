//! Stata `.dta` (release 118, little-endian) through the `dta` crate:
//! variable labels (description and unit, at most 80 characters), numbers
//! as doubles with Stata's system missing `.`, integers as longs where they
//! fit (else doubles), text as fixed strings (strL beyond 2045 bytes).
//!
//! Categories: the `dta` 0.6 API writes value-label tables but gives no
//! public way to build one, so text categories stay text (Stata's usual
//! `encode` turns them into labelled codes) and booleans are bytes 0/1 with
//! the coding in the variable label.

use std::io::Cursor;

use dta::stata::dta::byte_order::ByteOrder;
use dta::stata::dta::dta_writer::DtaWriter;
use dta::stata::dta::header::Header;
use dta::stata::dta::release::Release;
use dta::stata::dta::schema::Schema;
use dta::stata::dta::value::Value;
use dta::stata::dta::variable::Variable as DtaVariable;
use dta::stata::dta::variable_type::VariableType;
use dta::stata::missing_value::MissingValue;
use dta::stata::stata_byte::StataByte;
use dta::stata::stata_double::StataDouble;
use dta::stata::stata_long::StataLong;

use crate::ExportError;
use crate::model::{Data, Dataset};

fn err(e: impl std::fmt::Display) -> ExportError {
    ExportError::Stata(e.to_string())
}

fn truncate_chars(s: &str, max: usize) -> String {
    s.chars().take(max).collect()
}

enum Kind {
    Double,
    Long,
    Byte,
    Str,
    StrL,
}

/// The `.dta` bytes of a dataset.
pub fn write(ds: &Dataset) -> Result<Vec<u8>, ExportError> {
    let mut kinds = Vec::new();
    let mut schema = Schema::builder();
    for v in &ds.variables {
        if v.name.len() > 32
            || !v.name.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            || !v.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        {
            return Err(ExportError::Limit(format!(
                "column `{}` is not a valid Stata variable name (letters, digits, `_`, at most 32)",
                v.name
            )));
        }
        let (kind, ty, format, label) = match &v.data {
            Data::Number(_) => (Kind::Double, VariableType::Double, "%10.0g".to_string(), v.label.clone()),
            Data::Integer(x) if x.iter().flatten().all(|i| (-2_147_483_647..=2_147_483_620).contains(i)) => {
                (Kind::Long, VariableType::Long, "%12.0g".into(), v.label.clone())
            }
            Data::Integer(_) => (Kind::Double, VariableType::Double, "%20.0g".into(), v.label.clone()),
            Data::Category { labels, .. } if labels == &[(0, "false".to_string()), (1, "true".to_string())] => {
                (Kind::Byte, VariableType::Byte, "%8.0g".into(), format!("{} (0 = false, 1 = true)", v.label))
            }
            Data::Category { labels, .. } => {
                let w = labels.iter().map(|(_, l)| l.len()).max().unwrap_or(1).max(1) as u16;
                (Kind::Str, VariableType::FixedString(w), format!("%-{w}s"), v.label.clone())
            }
            Data::Text(t) => {
                let w = t.iter().flatten().map(String::len).max().unwrap_or(1).max(1);
                if w <= 2045 {
                    (Kind::Str, VariableType::FixedString(w as u16), format!("%-{}s", w.min(40)), v.label.clone())
                } else {
                    (Kind::StrL, VariableType::LongString, "%-40s".into(), v.label.clone())
                }
            }
        };
        kinds.push(kind);
        schema = schema.add_variable(DtaVariable::builder(ty, v.name.clone()).format(format).label(truncate_chars(&label, 80)));
    }
    let schema = schema.build().map_err(err)?;
    let header = Header::builder(Release::V118, ByteOrder::LittleEndian).dataset_label(truncate_chars(&ds.label, 80)).build();
    let mut records = DtaWriter::new()
        .from_writer(Cursor::new(Vec::new()))
        .write_header(header)
        .map_err(err)?
        .write_schema(schema)
        .map_err(err)?
        .into_record_writer()
        .map_err(err)?;
    if ds.variables.iter().zip(&kinds).any(|(_, k)| matches!(k, Kind::StrL)) {
        return Err(ExportError::Limit("text longer than 2045 bytes: strL export is not implemented".into()));
    }
    for r in 0..ds.rows {
        let mut row: Vec<Value<'_>> = Vec::with_capacity(ds.variables.len());
        for (v, k) in ds.variables.iter().zip(&kinds) {
            row.push(match (&v.data, k) {
                (Data::Number(x), _) => Value::Double(x[r].map_or(StataDouble::Missing(MissingValue::System), StataDouble::Present)),
                (Data::Integer(x), Kind::Long) => {
                    Value::Long(x[r].map_or(StataLong::Missing(MissingValue::System), |i| StataLong::Present(i as i32)))
                }
                (Data::Integer(x), _) => {
                    Value::Double(x[r].map_or(StataDouble::Missing(MissingValue::System), |i| StataDouble::Present(i as f64)))
                }
                (Data::Category { codes, .. }, Kind::Byte) => {
                    Value::Byte(codes[r].map_or(StataByte::Missing(MissingValue::System), |c| StataByte::Present(c as i8)))
                }
                (Data::Category { codes, labels }, _) => {
                    Value::string(codes[r].and_then(|c| labels.iter().find(|(k, _)| *k == c)).map_or("", |(_, l)| l.as_str()))
                }
                (Data::Text(t), _) => Value::string(t[r].as_deref().unwrap_or("")),
            });
        }
        records.write_record(&row).map_err(err)?;
    }
    let cursor = records.into_long_string_writer().map_err(err)?.into_value_label_writer().map_err(err)?.finish().map_err(err)?;
    Ok(cursor.into_inner())
}
