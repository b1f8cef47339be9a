//! `stance-table`: the one place that knows what a stance table is.
//!
//! Every stage reads and writes Parquet through this crate, so every table in
//! a stance project has
//!
//! * a **schema** from [`schema::registry`] — column names, Arrow types, SI
//!   units (angles in degrees), roles (key / time / value) and the sign
//!   conventions, documented in one place (the schema reference in docs/schemas.md is
//!   generated from the same registry by `stance schemas`);
//! * **provenance** ([`Provenance`]) in the file's key-value metadata: the
//!   stage name and version, its parameters as parsed, and the content hashes
//!   (BLAKE3) of its inputs — never a timestamp, so the same inputs give
//!   byte-identical files;
//! * an **atomic write** ([`atomic`]): the bytes go to a temporary file in the
//!   same folder, are fsynced, then renamed over the target, so a reader (or a
//!   later `stance run`) never sees half a table.
//!
//! Why `arrow` + `parquet` and not polars: the stages need columnar arrays and
//! Parquet, not a DataFrame engine; polars roughly triples the build time.

pub mod atomic;
pub mod builder;
pub mod cli;
pub mod gather;
pub mod hash;
pub mod io;
pub mod progress;
pub mod provenance;
pub mod schema;
pub mod series;
pub mod testdata;

pub use builder::TableBuilder;
pub use gather::gather;
pub use hash::{hash_bytes, hash_file};
pub use io::{Table, TableStream, read_table, write_named, write_table, write_table_with_metadata};
pub use provenance::{InputHash, Provenance};
pub use schema::{Column, ColumnType, Layout, Role, TableSchema};
pub use series::Series;

use std::path::PathBuf;

/// Everything that can go wrong reading or writing a stance table. Each
/// variant names the file, and where it applies the column and what was
/// expected.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: not a readable Parquet file: {source}")]
    Parquet {
        path: PathBuf,
        #[source]
        source: parquet::errors::ParquetError,
    },
    #[error("{path}: {source}")]
    Arrow {
        path: PathBuf,
        #[source]
        source: arrow_schema::ArrowError,
    },
    #[error("{path}: column `{column}`: {expected}")]
    Column { path: PathBuf, column: String, expected: String },
    #[error("{path}: {message}")]
    Join { path: PathBuf, message: String },
    #[error("{path}: metadata `{key}`: {message}")]
    Metadata { path: PathBuf, key: String, message: String },
}

impl TableError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        TableError::Io { path: path.into(), source }
    }
}
