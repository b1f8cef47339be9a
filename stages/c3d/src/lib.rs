//! `stance-c3d`: a C3D reader and writer, and force-platform processing,
//! written from the format specification (C3D.org, "The C3D File Format —
//! User Guide").
//!
//! Why our own: measured on the public corpus, c3dio 0.8 loses
//! FORCE_PLATFORM:CAL_MATRIX, returns raw channels from `force()`, rejects
//! files that lack optional parameters, reads unsigned 16-bit analog as
//! signed and writes files ezc3d cannot read; c3d-rs panics on DEC and MIPS
//! files and scales analog data wrongly. A reader is the front door of every
//! study, so it must be right on every file.
//!
//! Policy: **lenient where real files are inconsistent** (header vs
//! parameters, missing optional parameters, trailing bytes): read what is
//! sound and record a warning. **Strict where reading on would give wrong
//! numbers** (no processor type, a data section that is not there, an
//! unknown parameter type): a typed error naming the field. Never panics on
//! any input, and never allocates more than the file's declared sizes after
//! checking them against its length.
//!
//! A file is a 512-byte header, the parameter section ([`parameters`]), and
//! the data section: per frame, every point as (x, y, z, residual word), then
//! every analog sample of that frame, all int16 (× POINT:SCALE) or all float
//! (POINT:SCALE negative), in the processor's byte order ([`bytes`]).

pub mod build;
pub mod bytes;
pub mod forceplate;
pub mod parameters;
pub mod writer;

use std::path::{Path, PathBuf};

pub use bytes::Processor;
pub use forceplate::{ForcePlatform, Wrench};
pub use parameters::{Group, ParamData, Parameter, Parameters};

#[derive(Debug, thiserror::Error)]
pub enum C3dError {
    #[error("{field}: the file ends at byte {len}, but {needed} bytes are needed from byte {offset}")]
    Truncated { field: String, offset: usize, needed: usize, len: usize },
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {source}")]
    File {
        path: PathBuf,
        #[source]
        source: Box<C3dError>,
    },
}

fn invalid(field: &str, message: impl Into<String>) -> C3dError {
    C3dError::Invalid { field: field.to_string(), message: message.into() }
}

/// Inconsistencies that were read around, in the order found.
pub type Warnings = Vec<String>;

/// The 512-byte header, as stored (1-based frame numbers).
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    pub parameter_block: u8,
    pub key: u8,
    pub points: u16,
    /// Analog values per 3D frame (channels × samples per frame).
    pub analog_values_per_frame: u16,
    pub first_frame: u16,
    pub last_frame: u16,
    pub max_interpolation_gap: u16,
    pub scale: f32,
    pub data_start_block: u16,
    pub analog_samples_per_frame: u16,
    pub frame_rate: f32,
    pub events: Vec<Event>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    pub label: String,
    pub context: String,
    pub description: String,
    pub time_s: f64,
    /// `header` or `EVENT`.
    pub source: &'static str,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Points {
    pub labels: Vec<String>,
    pub descriptions: Vec<String>,
    /// POINT:UNITS (length unit of coordinates and residuals), e.g. `mm`.
    pub units: String,
    pub rate_hz: f64,
    pub frames: usize,
    pub count: usize,
    /// Coordinates in `units`, `[frame * count + point]`.
    pub xyz: Vec<[f32; 3]>,
    /// Residual in `units`; negative where the point is invalid in that frame.
    pub residual: Vec<f32>,
    /// Bit k set: camera k+1 saw the point.
    pub cameras: Vec<u8>,
}

impl Points {
    pub fn index(&self, frame: usize, point: usize) -> usize {
        frame * self.count + point
    }
    pub fn is_valid(&self, frame: usize, point: usize) -> bool {
        self.residual[self.index(frame, point)] >= 0.0
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Analogs {
    pub labels: Vec<String>,
    pub descriptions: Vec<String>,
    pub units: Vec<String>,
    pub rate_hz: f64,
    pub samples_per_frame: usize,
    pub channels: usize,
    /// Total samples per channel.
    pub samples: usize,
    /// Scaled values, `(raw − OFFSET)·SCALE·GEN_SCALE`, `[sample * channels + channel]`.
    pub values: Vec<f64>,
}

impl Analogs {
    pub fn value(&self, sample: usize, channel: usize) -> f64 {
        self.values[sample * self.channels + channel]
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct C3d {
    pub processor: Processor,
    pub header: Header,
    pub parameters: Parameters,
    /// True when data are stored as floats (POINT:SCALE < 0).
    pub float_storage: bool,
    /// |POINT:SCALE|.
    pub scale: f32,
    /// The 1-based number of the first frame (header word 4).
    pub first_frame: usize,
    pub points: Points,
    pub analogs: Analogs,
    pub events: Vec<Event>,
    pub warnings: Warnings,
}

/// Read a C3D file. Errors name the file.
pub fn read_file(path: &Path) -> Result<C3d, C3dError> {
    let data = std::fs::read(path).map_err(|source| C3dError::Io { path: path.to_path_buf(), source })?;
    C3d::from_bytes(&data).map_err(|e| C3dError::File { path: path.to_path_buf(), source: Box::new(e) })
}

fn header_events(b: &bytes::Bytes) -> Result<Vec<Event>, C3dError> {
    let count = b.i16(300, "header: number of events")?;
    if !(0..=18).contains(&count) {
        return Ok(Vec::new());
    }
    let mut out = Vec::new();
    for k in 0..count as usize {
        let time = b.f32(304 + 4 * k, "header: event time")?;
        let label = String::from_utf8_lossy(b.slice(396 + 4 * k, 4, "header: event label")?).trim_end_matches(['\0', ' ']).to_string();
        out.push(Event { label, context: String::new(), description: String::new(), time_s: time as f64, source: "header" });
    }
    Ok(out)
}

fn group_events(p: &Parameters, warnings: &mut Warnings) -> Vec<Event> {
    let Some(times) = p.numbers("EVENT", "TIMES") else {
        return Vec::new();
    };
    let used = p.number("EVENT", "USED").map(|u| u as usize).unwrap_or(times.len() / 2);
    let labels = p.strings("EVENT", "LABELS").unwrap_or_default();
    let contexts = p.strings("EVENT", "CONTEXTS").unwrap_or_default();
    let descriptions = p.strings("EVENT", "DESCRIPTIONS").unwrap_or_default();
    let n = used.min(times.len() / 2);
    if n < used {
        warnings.push(format!("EVENT:USED is {used} but EVENT:TIMES holds {n} events; read {n}"));
    }
    (0..n)
        .map(|k| Event {
            label: labels.get(k).cloned().unwrap_or_default(),
            context: contexts.get(k).cloned().unwrap_or_default(),
            description: descriptions.get(k).cloned().unwrap_or_default(),
            // TIMES is [minutes, seconds] per event.
            time_s: times[2 * k] * 60.0 + times[2 * k + 1],
            source: "EVENT",
        })
        .collect()
}

fn padded(mut v: Vec<String>, n: usize, prefix: &str) -> Vec<String> {
    for k in v.len()..n {
        v.push(format!("{prefix}{}", k + 1));
    }
    v.truncate(n);
    v
}

/// How the data section is laid out, from the header checked against the
/// parameters.
struct Layout {
    point_count: usize,
    float_storage: bool,
    /// |POINT:SCALE|: integer point data times it are the coordinates.
    scale: f32,
    /// Bytes per stored value (2 integer, 4 float).
    word: usize,
    /// Analog samples per frame.
    spf: usize,
    values_per_frame: usize,
    channels: usize,
    data_offset: usize,
    frame_bytes: usize,
    frames: usize,
}

/// The analog channels' scaling: (raw − offset)·scale·gen_scale, raw read
/// unsigned in UNSIGNED files.
struct AnalogScaling {
    unsigned: bool,
    gen_scale: f64,
    scales: Vec<f64>,
    offsets: Vec<f64>,
}

/// The data section read: points (xyz, residual, camera mask per sample)
/// and analog values.
struct Samples {
    xyz: Vec<[f32; 3]>,
    residual: Vec<f32>,
    cameras: Vec<u8>,
    values: Vec<f64>,
}

/// The processor, the header (its events included), the parameter section's
/// offset.
fn read_header<'a>(data: &'a [u8], warnings: &mut Warnings) -> Result<(bytes::Bytes<'a>, Header, usize), C3dError> {
    if data.len() < 512 {
        return Err(invalid("header", format!("the file has {} bytes; a C3D file starts with a 512-byte header", data.len())));
    }
    let parameter_block = data[0];
    let key = data[1];
    if parameter_block == 0 {
        return Err(invalid("header: parameter section block", "is 0; expected a 1-based block number"));
    }
    if key != 0x50 {
        warnings.push(format!("header: key byte is {key:#04x}, expected 0x50"));
    }
    let param_start = (parameter_block as usize - 1) * 512;
    let code = *data.get(param_start + 3).ok_or_else(|| C3dError::Truncated {
        field: "parameter section".into(),
        offset: param_start,
        needed: 4,
        len: data.len(),
    })?;
    let processor = Processor::from_code(code).ok_or_else(|| {
        invalid("parameter section: processor type", format!("is {code}; expected 84 (Intel), 85 (DEC) or 86 (SGI/MIPS)"))
    })?;
    let b = bytes::Bytes { data, processor };
    let mut header = Header {
        parameter_block,
        key,
        points: b.u16(2, "header: points")?,
        analog_values_per_frame: b.u16(4, "header: analog values per frame")?,
        first_frame: b.u16(6, "header: first frame")?,
        last_frame: b.u16(8, "header: last frame")?,
        max_interpolation_gap: b.u16(10, "header: max interpolation gap")?,
        scale: b.f32(12, "header: scale")?,
        data_start_block: b.u16(16, "header: data start")?,
        analog_samples_per_frame: b.u16(18, "header: analog samples per frame")?,
        frame_rate: b.f32(20, "header: frame rate")?,
        events: Vec::new(),
    };
    header.events = header_events(&b).unwrap_or_default();
    Ok((b, header, param_start))
}

/// The data section's layout: point count and storage from the header,
/// checked against POINT:USED and POINT:SCALE; analog channels, with The
/// MotionMonitor's channel count taken where the file size confirms it;
/// the data start; the frame count (16-bit header counts extended from the
/// parameters, clamped to what the file holds).
fn layout(data: &[u8], header: &Header, p: &Parameters, param_start: usize, warnings: &mut Warnings) -> Result<Layout, C3dError> {
    // Layout: the header describes how the data were written; the
    // parameters are checked against it.
    let point_count = header.points as usize;
    if let Some(used) = p.number("POINT", "USED")
        && used as u16 as usize != point_count
    {
        warnings.push(format!("POINT:USED is {used} but the header says {point_count} points; used the header"));
    }
    let param_scale = p.number("POINT", "SCALE").map(|s| s as f32);
    let scale_signed = match param_scale {
        Some(s) => {
            if (s < 0.0) != (header.scale < 0.0) {
                warnings
                    .push(format!("POINT:SCALE is {s} but the header scale is {}; the storage format follows POINT:SCALE", header.scale));
            }
            s
        }
        None => {
            warnings.push("POINT:SCALE is missing; used the header scale".into());
            header.scale
        }
    };
    let float_storage = scale_signed < 0.0;
    let scale = scale_signed.abs();
    let word = if float_storage { 4 } else { 2 };

    let mut spf = header.analog_samples_per_frame as usize;
    let values_per_frame = header.analog_values_per_frame as usize;
    if spf == 0 && values_per_frame > 0 {
        spf = 1;
        warnings.push("header: analog samples per frame is 0 though analog values are stored; assumed 1".into());
    }
    let mut values_per_frame = values_per_frame;
    if spf > 0 && !values_per_frame.is_multiple_of(spf) {
        // Some writers (The MotionMonitor) put the channel count here.
        // Accept that reading when the file's size bears it out.
        let word = if header.scale < 0.0 { 4 } else { 2 };
        let frames = (header.last_frame as usize + 1).saturating_sub(header.first_frame as usize);
        let start = (header.data_start_block.max(1) as usize - 1) * 512;
        let fits = |vpf: usize| start + frames * (header.points as usize * 4 + vpf) * word <= data.len();
        let channels_times_spf = values_per_frame * spf;
        if fits(channels_times_spf) {
            warnings.push(format!(
                "header: analog values per frame is {values_per_frame}, not a multiple of {spf} samples per frame; read it as the channel count ({channels_times_spf} values per frame), which the file size confirms"
            ));
            values_per_frame = channels_times_spf;
        } else {
            return Err(invalid(
                "header: analog values per frame",
                format!("{values_per_frame} is not a multiple of the {spf} samples per frame"),
            ));
        }
    }
    let channels = values_per_frame.checked_div(spf).unwrap_or(0);
    if let Some(used) = p.number("ANALOG", "USED")
        && used as u16 as usize != channels
    {
        warnings.push(format!("ANALOG:USED is {used} but the header implies {channels} channels; used the header"));
    }

    let data_start = match (header.data_start_block, p.number("POINT", "DATA_START")) {
        (h, Some(pd)) if h as usize != pd as u16 as usize => {
            warnings.push(format!("POINT:DATA_START is {pd} but the header says block {h}; used the header"));
            h as usize
        }
        (0, Some(pd)) => pd as u16 as usize,
        (h, _) => h as usize,
    };
    if data_start == 0 {
        return Err(invalid("header: data start", "is 0; expected the 1-based block of the data section"));
    }
    let data_offset = (data_start - 1) * 512;
    if data_offset <= param_start {
        warnings.push("the data section starts before the end of the parameter section".into());
    }
    let frame_bytes = (point_count * 4 + values_per_frame) * word;
    let available = data.len().saturating_sub(data_offset).checked_div(frame_bytes).unwrap_or(0);
    let header_frames = if header.last_frame >= header.first_frame { (header.last_frame - header.first_frame) as usize + 1 } else { 0 };
    let param_frames = p.number("POINT", "FRAMES").map(|f| {
        // Stored as int16 by most writers: read it as unsigned.
        if f < 0.0 { f as i16 as u16 as usize } else { f as usize }
    });
    let trial_frames = match (p.numbers("TRIAL", "ACTUAL_START_FIELD"), p.numbers("TRIAL", "ACTUAL_END_FIELD")) {
        (Some(s), Some(e)) if s.len() >= 2 && e.len() >= 2 => {
            let word32 = |v: &[f64]| (v[0] as i16 as u16 as usize) | ((v[1] as i16 as u16 as usize) << 16);
            let (s, e) = (word32(&s), word32(&e));
            (e >= s).then(|| e - s + 1)
        }
        _ => None,
    };
    let mut frames = header_frames;
    // The header counts frames in 16 bits; longer trials carry the count
    // in parameters.
    for candidate in [trial_frames, param_frames].into_iter().flatten() {
        if candidate > frames && candidate <= available && header_frames >= 65535usize.saturating_sub(header.first_frame as usize) {
            warnings.push(format!(
                "the header counts {header_frames} frames; the parameters count {candidate}, which the file holds; used {candidate}"
            ));
            frames = candidate;
        }
    }
    if let Some(pf) = param_frames
        && pf != frames
    {
        warnings.push(format!("POINT:FRAMES is {pf} but the header gives {frames} frames; used {frames}"));
    }
    if frame_bytes > 0 && frames > available {
        warnings.push(format!("the header declares {frames} frames but the file holds {available}; read {available}"));
        frames = available;
    }
    if frame_bytes == 0 {
        frames = header_frames;
    }
    let trailing = data.len().saturating_sub(data_offset + frames * frame_bytes);
    if frame_bytes > 0 && trailing >= 512 {
        warnings.push(format!("{trailing} bytes after the last frame were ignored"));
    }

    Ok(Layout { point_count, float_storage, scale, word, spf, values_per_frame, channels, data_offset, frame_bytes, frames })
}

/// The analog channels' GEN_SCALE, SCALE and OFFSET (defaults named in the
/// warnings where the file lacks them).
fn analog_scaling(p: &Parameters, channels: usize, warnings: &mut Warnings) -> AnalogScaling {
    // Analog scaling.
    let unsigned = p.string("ANALOG", "FORMAT").is_some_and(|f| f.trim().eq_ignore_ascii_case("UNSIGNED"));
    let gen_scale = p.number("ANALOG", "GEN_SCALE").unwrap_or_else(|| {
        if channels > 0 {
            warnings.push("ANALOG:GEN_SCALE is missing; used 1".into());
        }
        1.0
    });
    let per_channel = |name: &str, default: f64, warnings: &mut Warnings| -> Vec<f64> {
        let v = p.numbers("ANALOG", name).unwrap_or_default();
        if channels > 0 && v.len() < channels {
            warnings.push(format!("ANALOG:{name} has {} values for {channels} channels; used {default} for the rest", v.len()));
        }
        (0..channels).map(|c| v.get(c).copied().unwrap_or(default)).collect()
    };
    let scales = per_channel("SCALE", 1.0, warnings);
    let offsets: Vec<f64> = per_channel("OFFSET", 0.0, warnings)
        .into_iter()
        // In UNSIGNED files OFFSET is an unsigned 16-bit number stored in
        // an int16 (32768 reads as −32768), whatever the storage format.
        .map(|o| if unsigned && o < 0.0 { o as i16 as u16 as f64 } else { o })
        .collect();
    AnalogScaling { unsigned, gen_scale, scales, offsets }
}

/// Every frame's points and analog values.
fn read_samples(b: &bytes::Bytes, l: &Layout, a: &AnalogScaling, warnings: &mut Warnings) -> Result<Samples, C3dError> {
    let Layout { point_count, float_storage, scale, word, values_per_frame, channels, data_offset, frame_bytes, frames, .. } = *l;
    let AnalogScaling { unsigned, gen_scale, ref scales, ref offsets } = *a;
    let mut xyz = Vec::with_capacity(frames * point_count);
    let mut residual = Vec::with_capacity(frames * point_count);
    let mut cameras = Vec::with_capacity(frames * point_count);
    let mut values = Vec::with_capacity(frames * values_per_frame);
    let mut bad_words = 0usize;
    for f in 0..frames {
        let base = data_offset + f * frame_bytes;
        for k in 0..point_count {
            let at = base + k * 4 * word;
            if float_storage {
                let x = b.f32(at, "point data")?;
                let y = b.f32(at + 4, "point data")?;
                let z = b.f32(at + 8, "point data")?;
                let w = b.f32(at + 12, "point data")?;
                xyz.push([x, y, z]);
                // The float holds the integer file's 16-bit word: low
                // byte residual / |scale|, high byte camera mask, negative
                // (as int16, so 65535.0 too) when the point is invalid.
                // A value beyond the 16-bit range encodes no word: some
                // writers leave garbage there (1.7e38 in marche281); the
                // coordinates are then taken as valid, residual 0.
                if !(w.is_finite() && w <= 65535.0) {
                    bad_words += 1;
                    residual.push(0.0);
                    cameras.push(0);
                    continue;
                }
                let word = (w as i64 as u32 & 0xffff) as u16;
                if w < 0.0 || (word as i16) < 0 {
                    residual.push(-1.0);
                    cameras.push(0);
                } else {
                    residual.push((word & 0xff) as f32 * scale);
                    cameras.push((word >> 8) as u8);
                }
            } else {
                let x = b.i16(at, "point data")? as f32 * scale;
                let y = b.i16(at + 2, "point data")? as f32 * scale;
                let z = b.i16(at + 4, "point data")? as f32 * scale;
                let w = b.i16(at + 6, "point data")?;
                xyz.push([x, y, z]);
                if w < 0 {
                    residual.push(-1.0);
                    cameras.push(0);
                } else {
                    residual.push((w & 0xff) as f32 * scale);
                    cameras.push(((w as u16) >> 8) as u8);
                }
            }
        }
        let abase = base + point_count * 4 * word;
        for k in 0..values_per_frame {
            let c = k % channels.max(1);
            let at = abase + k * word;
            let raw = if float_storage {
                b.f32(at, "analog data")? as f64
            } else if unsigned {
                b.u16(at, "analog data")? as f64
            } else {
                b.i16(at, "analog data")? as f64
            };
            values.push((raw - offsets[c]) * scales[c] * gen_scale);
        }
    }

    if bad_words > 0 {
        warnings.push(format!("{bad_words} point samples have a residual word outside the 16-bit range; taken as valid with residual 0"));
    }
    Ok(Samples { xyz, residual, cameras, values })
}

impl C3d {
    pub fn from_bytes(data: &[u8]) -> Result<C3d, C3dError> {
        let mut warnings = Warnings::new();
        let (b, header, param_start) = read_header(data, &mut warnings)?;
        let data_start_hint =
            (header.data_start_block as usize > header.parameter_block as usize).then(|| (header.data_start_block as usize - 1) * 512);
        let p = parameters::parse(&b, param_start, data_start_hint, &mut warnings)?;
        let l = layout(data, &header, &p, param_start, &mut warnings)?;
        let scaling = analog_scaling(&p, l.channels, &mut warnings);
        let Samples { xyz, residual, cameras, values } = read_samples(&b, &l, &scaling, &mut warnings)?;
        let Layout { point_count, float_storage, scale, spf, channels, frames, .. } = l;
        let processor = b.processor;
        let point_rate = p.number("POINT", "RATE").filter(|r| *r > 0.0).unwrap_or(header.frame_rate as f64);
        if (point_rate - header.frame_rate as f64).abs() > 1e-3 * point_rate.abs().max(1.0) {
            warnings.push(format!("POINT:RATE is {point_rate} but the header frame rate is {}; used POINT:RATE", header.frame_rate));
        }
        let analog_rate = p.number("ANALOG", "RATE").filter(|r| *r > 0.0).unwrap_or(point_rate * spf as f64);
        if channels > 0 && (analog_rate - point_rate * spf as f64).abs() > 1e-3 * analog_rate.max(1.0) {
            warnings.push(format!(
                "ANALOG:RATE is {analog_rate} Hz but {spf} samples per {point_rate} Hz frame give {} Hz",
                point_rate * spf as f64
            ));
        }
        let units = p.string("POINT", "UNITS").unwrap_or_else(|| {
            if point_count > 0 {
                warnings.push("POINT:UNITS is missing; assumed mm".into());
            }
            "mm".into()
        });
        let points = Points {
            labels: padded(p.strings_extended("POINT", "LABELS"), point_count, "uname*"),
            descriptions: padded(p.strings_extended("POINT", "DESCRIPTIONS"), point_count, ""),
            units,
            rate_hz: point_rate,
            frames,
            count: point_count,
            xyz,
            residual,
            cameras,
        };
        let analogs = Analogs {
            labels: padded(p.strings_extended("ANALOG", "LABELS"), channels, "channel"),
            descriptions: padded(p.strings_extended("ANALOG", "DESCRIPTIONS"), channels, ""),
            units: padded(p.strings_extended("ANALOG", "UNITS"), channels, ""),
            rate_hz: analog_rate,
            samples_per_frame: spf,
            channels,
            samples: frames * spf,
            values,
        };
        let mut events = group_events(&p, &mut warnings);
        if events.is_empty() {
            events = header.events.clone();
        }
        Ok(C3d {
            processor,
            first_frame: header.first_frame as usize,
            header,
            parameters: p,
            float_storage,
            scale,
            points,
            analogs,
            events,
            warnings,
        })
    }

    /// MANUFACTURER:COMPANY and SOFTWARE, joined.
    pub fn manufacturer(&self) -> String {
        let p = &self.parameters;
        [p.string("MANUFACTURER", "COMPANY"), p.string("MANUFACTURER", "SOFTWARE"), p.string("MANUFACTURER", "VERSION_LABEL")]
            .into_iter()
            .flatten()
            .filter(|s| !s.is_empty())
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// Metres per unit for a length unit string (`mm`, `cm`, `m`).
pub fn length_to_m(unit: &str) -> Option<f64> {
    match unit.trim().to_ascii_lowercase().as_str() {
        "mm" | "millimeters" | "millimetres" => Some(1e-3),
        "cm" => Some(1e-2),
        // Truncated spellings occur ("mete" in a 4-character UNITS).
        "m" | "meters" | "metres" | "meter" | "metre" | "mete" | "met" => Some(1.0),
        "in" | "inch" | "inches" => Some(0.0254),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parameters::serialise;

    fn p(name: &str, dims: Vec<usize>, data: ParamData) -> Parameter {
        Parameter { name: name.into(), description: String::new(), locked: false, dims, data }
    }

    /// A hand-built integer file with one UNSIGNED analog channel (no such
    /// file is in the corpus): raw counts read as u16, OFFSET 32768 stored as
    /// int16 −32768.
    #[test]
    fn unsigned_integer_analog() {
        let mut params = Parameters::default();
        params.set("POINT", p("USED", vec![], ParamData::Int(vec![0])));
        params.set("POINT", p("SCALE", vec![], ParamData::Float(vec![1.0])));
        params.set("POINT", p("RATE", vec![], ParamData::Float(vec![100.0])));
        params.set("POINT", p("DATA_START", vec![], ParamData::Int(vec![3])));
        params.set("ANALOG", p("USED", vec![], ParamData::Int(vec![1])));
        params.set("ANALOG", p("RATE", vec![], ParamData::Float(vec![100.0])));
        params.set("ANALOG", p("FORMAT", vec![8], ParamData::Char(b"UNSIGNED".to_vec())));
        params.set("ANALOG", p("OFFSET", vec![1], ParamData::Int(vec![-32768])));
        params.set("ANALOG", p("SCALE", vec![1], ParamData::Float(vec![0.5])));
        params.set("ANALOG", p("GEN_SCALE", vec![], ParamData::Float(vec![1.0])));
        let mut file = vec![0u8; 512];
        file[0] = 2;
        file[1] = 0x50;
        file[4..6].copy_from_slice(&1u16.to_le_bytes()); // analog values per frame
        file[6..8].copy_from_slice(&1u16.to_le_bytes()); // first frame
        file[8..10].copy_from_slice(&2u16.to_le_bytes()); // last frame
        file[12..16].copy_from_slice(&1.0f32.to_le_bytes());
        file[16..18].copy_from_slice(&3u16.to_le_bytes()); // data start block
        file[18..20].copy_from_slice(&1u16.to_le_bytes()); // samples per frame
        file[20..24].copy_from_slice(&100.0f32.to_le_bytes());
        let mut section = vec![1, 0x50, 1, Processor::Intel.code()];
        section.extend(serialise(&params, Processor::Intel));
        section.resize(512, 0);
        file.extend(section);
        file.extend(40000u16.to_le_bytes());
        file.extend(30000u16.to_le_bytes());
        file.resize(3 * 512, 0);
        let c = C3d::from_bytes(&file).unwrap();
        assert_eq!(c.analogs.samples, 2);
        assert_eq!(c.analogs.value(0, 0), (40000.0 - 32768.0) * 0.5);
        assert_eq!(c.analogs.value(1, 0), (30000.0 - 32768.0) * 0.5);
        assert!(c.warnings.iter().all(|w| !w.contains("ANALOG")), "{:?}", c.warnings);
    }
}
