//! SPSS system files (`.sav`), written by us: no well-kept Rust writer
//! exists. The format is IBM's documented one (as ReadStat and PSPP read
//! it): a header record, one variable record per 8-byte segment, value
//! labels (records 3 and 4), extension records 3 (machine integers), 4
//! (machine floats), 11 (measurement level, width, alignment), 13 (long
//! variable names) and 20 (UTF-8), the dictionary terminator, then the
//! cases uncompressed, little-endian. Missing numbers are the system-missing
//! value (−DBL_MAX). The creation date is fixed (01 Jan 70 00:00:00) so the
//! same table always gives the same bytes.

use std::collections::BTreeSet;

use crate::ExportError;
use crate::model::{Data, Dataset, Measure, Variable};

const SYSMIS: f64 = -f64::MAX;

struct Out(Vec<u8>);

impl Out {
    fn i32(&mut self, v: i32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn padded(&mut self, s: &[u8], len: usize, pad: u8) {
        let n = s.len().min(len);
        self.0.extend_from_slice(&s[..n]);
        self.0.extend(std::iter::repeat_n(pad, len - n));
    }
}

/// Truncate to at most `max` bytes on a character boundary.
fn truncate(s: &str, max: usize) -> &str {
    let mut end = s.len().min(max);
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    &s[..end]
}

/// SPSS 8-byte short names, unique ignoring case.
fn short_names(vars: &[Variable]) -> Vec<String> {
    let mut used = BTreeSet::new();
    vars.iter()
        .enumerate()
        .map(|(i, v)| {
            let base: String = v.name.chars().filter(|c| c.is_ascii_alphanumeric() || *c == '_').take(8).collect::<String>().to_uppercase();
            let base = if base.chars().next().is_some_and(|c| c.is_ascii_alphabetic()) { base } else { format!("V{}", truncate(&base, 7)) };
            let mut name = base.clone();
            let mut k = 0;
            while !used.insert(name.clone()) {
                k += 1;
                let suffix = format!("{k}");
                name = format!("{}{suffix}", truncate(&base, 8 - suffix.len()));
                let _ = i;
            }
            name
        })
        .collect()
}

fn string_width(v: &Variable) -> Result<Option<usize>, ExportError> {
    match &v.data {
        Data::Text(t) => {
            let w = t.iter().flatten().map(String::len).max().unwrap_or(1).max(1);
            if w > 255 {
                return Err(ExportError::Limit(format!(
                    "column `{}`: a text value is {w} bytes; .sav strings above 255 bytes (very long strings) are not written",
                    v.name
                )));
            }
            Ok(Some(w))
        }
        _ => Ok(None),
    }
}

fn validate_name(v: &Variable) -> Result<(), ExportError> {
    let ok = v.name.len() <= 64
        && v.name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && v.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.');
    if ok {
        Ok(())
    } else {
        Err(ExportError::Limit(format!(
            "column `{}` is not a valid SPSS variable name (a letter, then letters, digits, `_` or `.`, at most 64 bytes)",
            v.name
        )))
    }
}

/// The `.sav` bytes of a dataset.
pub fn write(ds: &Dataset, product: &str) -> Result<Vec<u8>, ExportError> {
    for v in &ds.variables {
        validate_name(v)?;
    }
    let widths: Vec<Option<usize>> = ds.variables.iter().map(string_width).collect::<Result<_, _>>()?;
    let segments: Vec<usize> = widths.iter().map(|w| w.map_or(1, |w| w.div_ceil(8))).collect();
    let case_size: usize = segments.iter().sum();
    let shorts = short_names(&ds.variables);
    let mut o = Out(Vec::new());
    // Header.
    o.0.extend_from_slice(b"$FL2");
    o.padded(format!("@(#) SPSS DATA FILE {product}").as_bytes(), 60, b' ');
    o.i32(2);
    o.i32(case_size as i32);
    o.i32(0); // uncompressed
    o.i32(0); // no weight
    o.i32(ds.rows as i32);
    o.f64(100.0);
    o.padded(b"01 Jan 70", 9, b' ');
    o.padded(b"00:00:00", 8, b' ');
    o.padded(truncate(&ds.label, 64).as_bytes(), 64, b' ');
    o.padded(b"", 3, 0);
    // Variable records; the dictionary index of each variable (1-based,
    // counting continuation records).
    let mut index = Vec::new();
    let mut next = 1;
    for ((v, w), short) in ds.variables.iter().zip(&widths).zip(&shorts) {
        index.push(next);
        let (ty, format) = match (w, &v.data) {
            (Some(w), _) => (*w as i32, (1 << 16) | ((*w as i32) << 8)),
            (None, Data::Integer(_)) => (0, (5 << 16) | (8 << 8)),
            (None, Data::Category { .. }) => (0, (5 << 16) | (4 << 8)),
            (None, _) => (0, (5 << 16) | (12 << 8) | 4),
        };
        o.i32(2);
        o.i32(ty);
        o.i32(1);
        o.i32(0);
        o.i32(format);
        o.i32(format);
        o.padded(short.as_bytes(), 8, b' ');
        let label = truncate(&v.label, 255);
        o.i32(label.len() as i32);
        o.padded(label.as_bytes(), label.len().div_ceil(4) * 4, b' ');
        next += 1;
        for _ in 1..w.map_or(1, |w| w.div_ceil(8)) {
            o.i32(2);
            o.i32(-1);
            o.i32(0);
            o.i32(0);
            o.i32(0);
            o.i32(0);
            o.padded(b"", 8, b' ');
            next += 1;
        }
    }
    // Value labels of the categories.
    for (v, idx) in ds.variables.iter().zip(&index) {
        if let Data::Category { labels, .. } = &v.data {
            o.i32(3);
            o.i32(labels.len() as i32);
            for (code, text) in labels {
                let text = truncate(text, 120);
                o.f64(*code as f64);
                o.0.push(text.len() as u8);
                o.padded(text.as_bytes(), (1 + text.len()).div_ceil(8) * 8 - 1, b' ');
            }
            o.i32(4);
            o.i32(1);
            o.i32(*idx);
        }
    }
    // Extension records.
    let ext = |o: &mut Out, subtype: i32, size: i32, count: i32| {
        o.i32(7);
        o.i32(subtype);
        o.i32(size);
        o.i32(count);
    };
    ext(&mut o, 3, 4, 8);
    for v in [20, 0, 0, -1, 1, 1, 2, 65001] {
        o.i32(v);
    }
    ext(&mut o, 4, 8, 3);
    o.f64(SYSMIS);
    o.f64(f64::MAX);
    o.f64(f64::from_bits(0xffef_ffff_ffff_fffe));
    ext(&mut o, 11, 4, 3 * ds.variables.len() as i32);
    for (v, w) in ds.variables.iter().zip(&widths) {
        o.i32(match v.measure {
            Measure::Nominal => 1,
            Measure::Ordinal => 2,
            Measure::Scale => 3,
        });
        o.i32(w.map_or(12, |w| w.clamp(8, 40)) as i32);
        o.i32(if w.is_some() { 0 } else { 1 });
    }
    let long: String = shorts.iter().zip(&ds.variables).map(|(s, v)| format!("{s}={}", v.name)).collect::<Vec<_>>().join("\t");
    ext(&mut o, 13, 1, long.len() as i32);
    o.0.extend_from_slice(long.as_bytes());
    ext(&mut o, 20, 1, 5);
    o.0.extend_from_slice(b"UTF-8");
    o.i32(999);
    o.i32(0);
    // Cases.
    for r in 0..ds.rows {
        for (v, w) in ds.variables.iter().zip(&widths) {
            match &v.data {
                Data::Number(x) => o.f64(x[r].unwrap_or(SYSMIS)),
                Data::Integer(x) => o.f64(x[r].map_or(SYSMIS, |i| i as f64)),
                Data::Category { codes, .. } => o.f64(codes[r].map_or(SYSMIS, f64::from)),
                Data::Text(t) => {
                    let w = w.expect("text has a width");
                    o.padded(t[r].as_deref().unwrap_or("").as_bytes(), w.div_ceil(8) * 8, b' ');
                }
            }
        }
    }
    Ok(o.0)
}
