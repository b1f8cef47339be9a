//! The parameter section: groups and typed, multi-dimensional parameters.
//!
//! Layout (C3D user guide, "The parameter section"): a 4-byte block header
//! (byte 3 = processor), then records. Each record: `i8` name length
//! (negative = locked; 0 ends the section), `i8` id (negative = a group with
//! that id, positive = a parameter of group `id`), the name, an `i16` offset
//! from itself to the next record (0 = last), then for a group its
//! description, for a parameter: `i8` type (−1 char, 1 byte, 2 int16,
//! 4 float), `u8` number of dimensions, the dimensions, the data (first
//! dimension varying fastest), and the description.

use crate::bytes::{Bytes, Processor};
use crate::{C3dError, Warnings};

#[derive(Debug, Clone, PartialEq)]
pub enum ParamData {
    /// Characters; `dims[0]` is the string length.
    Char(Vec<u8>),
    Byte(Vec<u8>),
    Int(Vec<i16>),
    Float(Vec<f32>),
}

impl ParamData {
    pub fn type_code(&self) -> i8 {
        match self {
            ParamData::Char(_) => -1,
            ParamData::Byte(_) => 1,
            ParamData::Int(_) => 2,
            ParamData::Float(_) => 4,
        }
    }
    pub fn len(&self) -> usize {
        match self {
            ParamData::Char(v) | ParamData::Byte(v) => v.len(),
            ParamData::Int(v) => v.len(),
            ParamData::Float(v) => v.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub description: String,
    pub locked: bool,
    /// Dimensions, first varying fastest; empty for a scalar.
    pub dims: Vec<usize>,
    pub data: ParamData,
}

impl Parameter {
    /// Numeric values as f64 (ints, bytes and floats; `None` for chars).
    pub fn numbers(&self) -> Option<Vec<f64>> {
        Some(match &self.data {
            ParamData::Char(_) => return None,
            ParamData::Byte(v) => v.iter().map(|&b| b as f64).collect(),
            ParamData::Int(v) => v.iter().map(|&i| i as f64).collect(),
            ParamData::Float(v) => v.iter().map(|&f| f as f64).collect(),
        })
    }

    /// Character data as strings: one per column of the first dimension,
    /// trailing spaces and NULs trimmed.
    pub fn strings(&self) -> Option<Vec<String>> {
        let ParamData::Char(bytes) = &self.data else {
            return None;
        };
        let len = self.dims.first().copied().unwrap_or(bytes.len()).max(1);
        if bytes.is_empty() {
            return Some(Vec::new());
        }
        Some(bytes.chunks(len).map(|c| String::from_utf8_lossy(c).trim_end_matches(['\0', ' ']).to_string()).collect())
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Positive group id.
    pub id: i8,
    pub name: String,
    pub description: String,
    pub locked: bool,
    pub parameters: Vec<Parameter>,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Parameters {
    pub groups: Vec<Group>,
}

impl Parameters {
    pub fn group(&self, name: &str) -> Option<&Group> {
        self.groups.iter().find(|g| g.name.eq_ignore_ascii_case(name))
    }

    pub fn group_mut(&mut self, name: &str) -> Option<&mut Group> {
        self.groups.iter_mut().find(|g| g.name.eq_ignore_ascii_case(name))
    }

    pub fn get(&self, group: &str, name: &str) -> Option<&Parameter> {
        self.group(group)?.parameters.iter().find(|p| p.name.eq_ignore_ascii_case(name))
    }

    pub fn numbers(&self, group: &str, name: &str) -> Option<Vec<f64>> {
        self.get(group, name)?.numbers()
    }

    pub fn number(&self, group: &str, name: &str) -> Option<f64> {
        self.numbers(group, name)?.first().copied()
    }

    pub fn strings(&self, group: &str, name: &str) -> Option<Vec<String>> {
        self.get(group, name)?.strings()
    }

    pub fn string(&self, group: &str, name: &str) -> Option<String> {
        self.strings(group, name)?.into_iter().next()
    }

    /// `NAME`, then `NAME2`, `NAME3`, ... concatenated (the extended groups
    /// that hold more than 255 labels).
    pub fn strings_extended(&self, group: &str, name: &str) -> Vec<String> {
        let mut out = self.strings(group, name).unwrap_or_default();
        for k in 2.. {
            match self.strings(group, &format!("{name}{k}")) {
                Some(more) => out.extend(more),
                None => break,
            }
        }
        out
    }

    /// Set (or add) a parameter, creating the group if needed.
    pub fn set(&mut self, group: &str, parameter: Parameter) {
        if self.group(group).is_none() {
            let id = self.groups.iter().map(|g| g.id).max().unwrap_or(0) + 1;
            self.groups.push(Group { id, name: group.to_string(), description: String::new(), locked: false, parameters: Vec::new() });
        }
        let g = self.group_mut(group).expect("just added");
        match g.parameters.iter_mut().find(|p| p.name.eq_ignore_ascii_case(&parameter.name)) {
            Some(p) => *p = parameter,
            None => g.parameters.push(parameter),
        }
    }
}

/// Parse the parameter section starting at byte `start` (the block header).
/// `data_start` is the byte offset of the data section when the header
/// gives one after the parameters: the section ends there at the latest.
pub fn parse(bytes: &Bytes, start: usize, data_start: Option<usize>, warnings: &mut Warnings) -> Result<Parameters, C3dError> {
    // Records never lie beyond the section (some writers leave a stale offset
    // in the last record). Its end is the data section; the declared block
    // count is only a fallback, as some writers understate it.
    let declared_blocks = bytes.u8(start + 2, "parameter section: number of blocks")? as usize;
    let section_end = match (data_start, declared_blocks) {
        (Some(d), _) if d > start => d.min(bytes.data.len()),
        (_, 0) => bytes.data.len(),
        (_, n) => (start + n * 512).min(bytes.data.len()),
    };
    let mut groups: Vec<Group> = Vec::new();
    let mut orphans: Vec<(i8, Parameter)> = Vec::new();
    let mut at = start + 4;
    loop {
        if at + 2 > section_end {
            warnings.push("parameter section: ends without a terminating record".into());
            break;
        }
        let nchar = bytes.i8(at, "parameter record: name length")?;
        if nchar == 0 {
            break;
        }
        let id = bytes.i8(at + 1, "parameter record: id")?;
        let name_len = nchar.unsigned_abs() as usize;
        let name_bytes = bytes.slice(at + 2, name_len, "parameter record: name")?;
        let name = String::from_utf8_lossy(name_bytes).trim_end().to_string();
        let offset_pos = at + 2 + name_len;
        let next = bytes.i16(offset_pos, &format!("parameter `{name}`: offset to next record"))?;
        let body = offset_pos + 2;
        let field = |what: &str| format!("parameter `{name}`: {what}");
        if id < 0 {
            let desc_len = bytes.u8(body, &field("description length")).unwrap_or(0) as usize;
            let description = bytes
                .slice(body + 1, desc_len, &field("description"))
                .map(|d| String::from_utf8_lossy(d).trim_end().to_string())
                .unwrap_or_default();
            let gid = -id;
            match groups.iter_mut().find(|g| g.id == gid) {
                Some(g) => {
                    warnings.push(format!("parameter section: group id {gid} defined twice ({} and {name})", g.name));
                }
                None => groups.push(Group { id: gid, name, description, locked: nchar < 0, parameters: Vec::new() }),
            }
        } else if id > 0 {
            let type_code = bytes.i8(body, &field("type"))?;
            let ndims = bytes.u8(body + 1, &field("number of dimensions"))? as usize;
            let dims: Vec<usize> = bytes.slice(body + 2, ndims, &field("dimensions"))?.iter().map(|&d| d as usize).collect();
            let count = dims.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d)).ok_or_else(|| C3dError::Invalid {
                field: field("dimensions"),
                message: format!("{dims:?} multiply beyond any file size"),
            })?;
            let elem = match type_code {
                -1 | 1 => 1,
                2 => 2,
                4 => 4,
                other => {
                    return Err(C3dError::Invalid {
                        field: field("type"),
                        message: format!("unknown type {other}; expected -1 (char), 1 (byte), 2 (int16) or 4 (float)"),
                    });
                }
            };
            let data_pos = body + 2 + ndims;
            let raw = bytes.slice(data_pos, count * elem, &field("data"))?;
            let data = match type_code {
                -1 => ParamData::Char(raw.to_vec()),
                1 => ParamData::Byte(raw.to_vec()),
                2 => ParamData::Int(raw.chunks_exact(2).map(|c| bytes.processor.i16([c[0], c[1]])).collect()),
                _ => ParamData::Float(raw.chunks_exact(4).map(|c| bytes.processor.f32([c[0], c[1], c[2], c[3]])).collect()),
            };
            let desc_pos = data_pos + count * elem;
            let desc_len = bytes.u8(desc_pos, &field("description length")).unwrap_or(0) as usize;
            let description = bytes
                .slice(desc_pos + 1, desc_len, &field("description"))
                .map(|d| String::from_utf8_lossy(d).trim_end().to_string())
                .unwrap_or_default();
            orphans.push((id, Parameter { name, description, locked: nchar < 0, dims, data }));
        } else {
            warnings.push(format!("parameter section: record `{name}` has id 0; skipped"));
        }
        if next == 0 {
            break;
        }
        let target = offset_pos as i64 + next as i64;
        if target <= at as i64 || target as usize >= section_end {
            warnings.push(format!(
                "parameter section: the record after `{}` would lie outside the section; taken as the last record",
                String::from_utf8_lossy(name_bytes)
            ));
            break;
        }
        at = target as usize;
    }
    for (gid, p) in orphans {
        match groups.iter_mut().find(|g| g.id == gid) {
            Some(g) => g.parameters.push(p),
            None => {
                warnings
                    .push(format!("parameter `{}` belongs to group id {gid}, which is not defined; kept in group UNNAMED{gid}", p.name));
                groups.push(Group {
                    id: gid,
                    name: format!("UNNAMED{gid}"),
                    description: String::new(),
                    locked: false,
                    parameters: vec![p],
                });
            }
        }
    }
    Ok(Parameters { groups })
}

/// Serialise parameters (for the writer), Intel or another processor.
pub fn serialise(params: &Parameters, processor: Processor) -> Vec<u8> {
    let i16b = |v: i16| match processor {
        Processor::Mips => v.to_be_bytes(),
        _ => v.to_le_bytes(),
    };
    let f32b = |v: f32| match processor {
        Processor::Intel => v.to_le_bytes(),
        Processor::Mips => v.to_be_bytes(),
        Processor::Dec => crate::bytes::f32_to_dec(v),
    };
    let mut records: Vec<Vec<u8>> = Vec::new();
    for g in &params.groups {
        let name = g.name.to_ascii_uppercase();
        let mut r = vec![name.len() as u8, (-g.id) as u8];
        r.extend(name.as_bytes());
        r.extend([0, 0]); // offset, filled below
        let desc = &g.description.as_bytes()[..g.description.len().min(255)];
        r.push(desc.len() as u8);
        r.extend(desc);
        records.push(r);
        for p in &g.parameters {
            let pname = p.name.to_ascii_uppercase();
            let mut r = vec![pname.len() as u8, g.id as u8];
            r.extend(pname.as_bytes());
            r.extend([0, 0]);
            r.push(p.data.type_code() as u8);
            r.push(p.dims.len() as u8);
            r.extend(p.dims.iter().map(|&d| d as u8));
            match &p.data {
                ParamData::Char(v) | ParamData::Byte(v) => r.extend(v),
                ParamData::Int(v) => v.iter().for_each(|&x| r.extend(i16b(x))),
                ParamData::Float(v) => v.iter().for_each(|&x| r.extend(f32b(x))),
            }
            let desc = &p.description.as_bytes()[..p.description.len().min(255)];
            r.push(desc.len() as u8);
            r.extend(desc);
            records.push(r);
        }
    }
    let n = records.len();
    let mut out = Vec::new();
    for (k, mut r) in records.into_iter().enumerate() {
        let name_len = r[0] as usize;
        let offset_pos = 2 + name_len;
        // Offset from the offset field to the next record; 0 on the last.
        let next = if k + 1 == n { 0 } else { (r.len() - offset_pos) as i16 };
        r[offset_pos..offset_pos + 2].copy_from_slice(&i16b(next));
        out.extend(r);
    }
    out
}
