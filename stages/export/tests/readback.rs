//! Exports read back by the programs users open them with: pyreadstat
//! 1.2.8 (`.sav`, `.dta`), pyarrow 18.1.0 (`.parquet`, `.feather`) and
//! Python's csv module (tests/reference/export_readback.py reads the
//! committed files in tests/reference/fixtures/export/ and writes what it
//! saw to readback.json).
//!
//! The test (1) rebuilds the sample tables and exports them, checking the
//! bytes equal the committed files (set STANCE_WRITE_EXPORT_FIXTURES=1 to
//! rewrite them, then rerun the Python script), and (2) checks readback.json
//! against the sample: values, missing values, variable labels, value
//! labels and measurement levels.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
use serde_json::Value;
use stance_export::model::{Data, Dataset};
use stance_export::{Format, export};
use stance_table::schema::{ACL_METRICS, ColumnType, LANDING_CURVES, LANDING_METRICS, TableSchema};
use stance_table::{Provenance, Table, read_table, write_table};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/reference/fixtures/export")
}

/// A deterministic table of `schema`: keys from `key`, numbers from the row
/// and column, a few nulls.
fn sample(schema: &'static TableSchema, rows: usize, key: &dyn Fn(&str, usize) -> String, index: &dyn Fn(usize) -> i64) -> Table {
    let cols: Vec<ArrayRef> = schema
        .columns
        .iter()
        .enumerate()
        .map(|(c, col)| -> ArrayRef {
            match col.ty {
                ColumnType::Utf8 => Arc::new(StringArray::from((0..rows).map(|r| key(col.name, r)).collect::<Vec<_>>())),
                ColumnType::Int64 => Arc::new(Int64Array::from((0..rows).map(index).collect::<Vec<_>>())),
                ColumnType::Bool => Arc::new(BooleanArray::from((0..rows).map(|r| (r != 2).then_some(r % 2 == 1)).collect::<Vec<_>>())),
                ColumnType::Float64 => Arc::new(Float64Array::from(
                    (0..rows)
                        .map(|r| {
                            (!(col.nullable && (r + c) % 7 == 3))
                                .then_some((r as f64 + 1.0) * (c as f64 + 0.5) * 1.125 - 3.0 + 1e-3 * c as f64)
                        })
                        .collect::<Vec<_>>(),
                )),
            }
        })
        .collect();
    let batch = RecordBatch::try_new(Arc::new(schema.arrow_schema()), cols).unwrap();
    let dir = std::env::temp_dir().join(format!("stance-export-sample-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{}.parquet", schema.name));
    write_table(&path, schema, &batch, &Provenance::new("test", "0", serde_json::json!({"sample": true}))).unwrap();
    read_table(&path).unwrap()
}

/// The landing metrics as a pipeline exports them: `landing_metrics` and
/// `acl_metrics` joined on subject, trial and side.
fn metrics() -> Table {
    let key = |name: &str, r: usize| match name {
        "subject" => format!("S{:02}", r / 2 + 1),
        "trial" => format!("T{:02}", r % 2 + 1),
        _ => {
            if r == 1 {
                "L".into()
            } else {
                "R".into()
            }
        }
    };
    stance_table::gather(vec![sample(&LANDING_METRICS, 4, &key, &|r| r as i64), sample(&ACL_METRICS, 4, &key, &|r| r as i64)]).unwrap()
}

fn curves() -> Table {
    // Two trials × percent 0, 1, 2.
    sample(
        &LANDING_CURVES,
        6,
        &|name, r| match name {
            "subject" => "S01".into(),
            "trial" => format!("T{:02}", r / 3 + 1),
            _ => "R".into(),
        },
        &|r| (r % 3) as i64,
    )
}

const EXPORTS: [(&str, Format, Option<&str>); 6] = [
    ("metrics.sav", Format::Sav, None),
    ("metrics.dta", Format::Dta, None),
    ("metrics.csv", Format::Csv, None),
    ("metrics.parquet", Format::Parquet, None),
    ("metrics.feather", Format::Feather, None),
    ("curves_wide.sav", Format::Sav, Some("percent")),
];

#[test]
fn exports_are_the_committed_fixtures() {
    let write = std::env::var("STANCE_WRITE_EXPORT_FIXTURES").is_ok_and(|v| v == "1");
    let tmp = std::env::temp_dir().join(format!("stance-export-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let (m, c) = (metrics(), curves());
    for (name, format, wide) in EXPORTS {
        let table = if name.starts_with("curves") { &c } else { &m };
        let dir = if write { fixtures() } else { tmp.clone() };
        std::fs::create_dir_all(&dir).unwrap();
        export(table, format, &dir.join(name), wide).unwrap();
        if !write {
            for f in [name.to_string(), name.replace(".csv", ".dictionary.csv")] {
                if !f.ends_with(".csv") && f.contains(".dictionary") {
                    continue;
                }
                let ours = std::fs::read(tmp.join(&f)).unwrap();
                let committed = std::fs::read(fixtures().join(&f)).unwrap_or_else(|_| {
                    panic!("{f} is not committed: run with STANCE_WRITE_EXPORT_FIXTURES=1, then tests/reference/export_readback.py")
                });
                assert!(
                    ours == committed,
                    "{f} differs from the committed fixture: if the change is intended, rewrite the fixtures (STANCE_WRITE_EXPORT_FIXTURES=1) and rerun tests/reference/export_readback.py"
                );
            }
        }
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}

fn expect_values(ds: &Dataset, got: &Value, what: &str, bool_as_text: bool) {
    for v in &ds.variables {
        let col = got["columns"][&v.name]["values"].as_array().unwrap_or_else(|| panic!("{what}: column {} missing", v.name));
        assert_eq!(col.len(), ds.rows, "{what} {}", v.name);
        for r in 0..ds.rows {
            let g = &col[r];
            match &v.data {
                Data::Number(x) => match x[r] {
                    Some(e) => assert!((g.as_f64().unwrap_or(f64::NAN) - e).abs() <= 1e-15 * e.abs(), "{what} {}[{r}]: {g} vs {e}", v.name),
                    None => assert!(g.is_null(), "{what} {}[{r}] should be missing, is {g}", v.name),
                },
                Data::Integer(x) => assert_eq!(g.as_f64(), x[r].map(|i| i as f64), "{what} {}[{r}]", v.name),
                Data::Text(t) => assert_eq!(g.as_str().unwrap_or(""), t[r].as_deref().unwrap_or(""), "{what} {}[{r}]", v.name),
                Data::Category { codes, labels } => {
                    let text = codes[r].and_then(|c| labels.iter().find(|(k, _)| *k == c)).map(|(_, l)| l.clone());
                    if bool_as_text || g.is_string() || g.is_null() {
                        // Text categories (and missing ones) come back as text or missing.
                        match (&text, g) {
                            (None, g) => assert!(g.is_null() || g.as_str() == Some(""), "{what} {}[{r}]: {g}", v.name),
                            (Some(t), g) if g.is_string() => assert_eq!(g.as_str().unwrap(), t, "{what} {}[{r}]", v.name),
                            (Some(t), g) => {
                                assert_eq!(g.as_bool().map(|b| b.to_string()).as_deref(), Some(t.as_str()), "{what} {}[{r}]", v.name)
                            }
                        }
                    } else {
                        assert_eq!(g.as_f64(), codes[r].map(f64::from), "{what} {}[{r}]", v.name);
                    }
                }
            }
        }
    }
}

#[test]
fn programs_read_back_what_we_wrote() {
    let path = fixtures().join("readback.json");
    let got: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let m = Dataset::from_table(&metrics()).unwrap();
    let wide = Dataset::from_table(&curves()).unwrap().widen("percent").unwrap();

    // SPSS: codes with value labels, labels, measurement levels.
    let sav = &got["metrics.sav"];
    expect_values(&m, sav, "sav", false);
    for v in &m.variables {
        let c = &sav["columns"][&v.name];
        assert_eq!(c["label"].as_str().unwrap(), v.label, "sav label of {}", v.name);
        assert_eq!(c["measure"].as_str().unwrap(), v.measure.name(), "sav measure of {}", v.name);
        if let Data::Category { labels, .. } = &v.data {
            let vl = c["value_labels"].as_object().unwrap_or_else(|| panic!("sav value labels of {}", v.name));
            for (code, text) in labels {
                assert_eq!(vl[&format!("{:?}", *code as f64)].as_str(), Some(text.as_str()), "{}", v.name);
            }
        }
    }
    assert_eq!(sav["file_label"].as_str(), Some(m.label.as_str()), "the joined table's label");
    assert!(m.label.starts_with("landing_metrics and acl_metrics"));
    expect_values(&wide, &got["curves_wide.sav"], "wide sav", false);
    assert!(got["curves_wide.sav"]["columns"].get("knee_flexion_deg_002").is_some());

    // Stata: labels (≤ 80 characters), booleans as 0/1 bytes, text as text.
    let dta = &got["metrics.dta"];
    expect_values(&m, dta, "dta", false);
    for v in &m.variables {
        let label = dta["columns"][&v.name]["label"].as_str().unwrap();
        assert!(
            v.label.starts_with(label.trim_end_matches(" (0 = false, 1 = true)")) || label.starts_with(&v.label),
            "dta label of {}: {label}",
            v.name
        );
    }

    // Arrow formats and CSV: the values, with units in the field metadata.
    for f in ["metrics.parquet", "metrics.feather"] {
        expect_values(&m, &got[f], f, true);
        assert_eq!(got[f]["columns"]["pvgrf_n_kg"]["unit"].as_str(), Some("N/kg"), "{f}");
    }
    expect_values(&m, &got["metrics.csv"], "csv", true);
    let dict = &got["metrics.dictionary.csv"];
    assert_eq!(dict["side"]["allowed_values"].as_str(), Some("L|R"));
    assert_eq!(dict["pvgrf_n_kg"]["unit"].as_str(), Some("N/kg"));
}
