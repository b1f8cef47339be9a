//! Writing C3D files: Intel byte order, float storage (POINT:SCALE < 0).
//!
//! The file is written from a [`C3d`]: its parameters are kept (so groups a
//! reader does not know survive a round trip), and the parameters that
//! describe the layout are set from the data: POINT:USED, FRAMES, SCALE,
//! RATE, DATA_START, LABELS, UNITS; ANALOG:USED, RATE, LABELS, UNITS, and,
//! because analog values are written already scaled, SCALE = 1, OFFSET = 0,
//! GEN_SCALE = 1, FORMAT = SIGNED; EVENT:USED, LABELS, CONTEXTS, TIMES.

use crate::parameters::{ParamData, Parameter, serialise};
use crate::{C3d, Processor};

pub(crate) fn param(name: &str, dims: Vec<usize>, data: ParamData) -> Parameter {
    Parameter { name: name.to_string(), description: String::new(), locked: false, dims, data }
}

fn int(name: &str, v: i16) -> Parameter {
    param(name, vec![], ParamData::Int(vec![v]))
}

fn float(name: &str, v: f32) -> Parameter {
    param(name, vec![], ParamData::Float(vec![v]))
}

fn floats(name: &str, v: Vec<f32>) -> Parameter {
    param(name, vec![v.len()], ParamData::Float(v))
}

fn ints(name: &str, v: Vec<i16>) -> Parameter {
    param(name, vec![v.len()], ParamData::Int(v))
}

/// A char array of `strings`, padded to a common length (at least 1).
pub fn strings(name: &str, strings: &[String]) -> Parameter {
    let len = strings.iter().map(|s| s.len()).max().unwrap_or(0).clamp(1, 255);
    let mut bytes = Vec::with_capacity(len * strings.len());
    for s in strings {
        let mut b = s.as_bytes()[..s.len().min(len)].to_vec();
        b.resize(len, b' ');
        bytes.extend(b);
    }
    param(name, vec![len, strings.len()], ParamData::Char(bytes))
}

fn string(name: &str, s: &str) -> Parameter {
    let len = s.len().clamp(1, 255);
    let mut b = s.as_bytes()[..s.len().min(len)].to_vec();
    b.resize(len, b' ');
    param(name, vec![len], ParamData::Char(b))
}

impl C3d {
    /// Serialise as an Intel, float-storage C3D file.
    pub fn to_bytes(&self) -> Vec<u8> {
        let pts = &self.points;
        let an = &self.analogs;
        let frames = pts.frames;
        let spf = if an.channels > 0 { an.samples_per_frame.max(1) } else { an.samples_per_frame };
        // A scale that maps the largest coordinate onto the int16 range, as
        // integer readers of the residual word expect.
        let max = pts.xyz.iter().flatten().fold(0f32, |m, v| if v.is_finite() { m.max(v.abs()) } else { m });
        let scale = if self.scale > 0.0 {
            self.scale
        } else if max > 0.0 {
            max / 32000.0
        } else {
            0.1
        };

        let mut p = self.parameters.clone();
        p.set("POINT", int("USED", pts.count as i16));
        p.set("POINT", param("FRAMES", vec![], ParamData::Int(vec![frames.min(65535) as u16 as i16])));
        p.set("POINT", float("SCALE", -scale));
        p.set("POINT", float("RATE", pts.rate_hz as f32));
        p.set("POINT", strings("LABELS", &pts.labels[..pts.labels.len().min(255)]));
        p.set("POINT", strings("DESCRIPTIONS", &pts.descriptions[..pts.descriptions.len().min(255)]));
        p.set("POINT", string("UNITS", &pts.units));
        p.set("ANALOG", int("USED", an.channels as i16));
        p.set("ANALOG", float("RATE", an.rate_hz as f32));
        p.set("ANALOG", strings("LABELS", &an.labels[..an.labels.len().min(255)]));
        p.set("ANALOG", strings("DESCRIPTIONS", &an.descriptions[..an.descriptions.len().min(255)]));
        p.set("ANALOG", strings("UNITS", &an.units[..an.units.len().min(255)]));
        p.set("ANALOG", floats("SCALE", vec![1.0; an.channels]));
        p.set("ANALOG", ints("OFFSET", vec![0; an.channels]));
        p.set("ANALOG", float("GEN_SCALE", 1.0));
        p.set("ANALOG", string("FORMAT", "SIGNED"));
        // Labels beyond 255 go to LABELS2, LABELS3, ...; drop stale ones.
        for group in ["POINT", "ANALOG"] {
            if let Some(g) = p.group_mut(group) {
                g.parameters.retain(|q| {
                    let n = q.name.to_ascii_uppercase();
                    !(n.starts_with("LABELS") || n.starts_with("DESCRIPTIONS")) || !n.ends_with(|c: char| c.is_ascii_digit())
                });
            }
        }
        for (group, labels) in [("POINT", &pts.labels), ("ANALOG", &an.labels)] {
            for (k, chunk) in labels.chunks(255).enumerate().skip(1) {
                p.set(group, strings(&format!("LABELS{}", k + 1), chunk));
            }
        }
        if !self.events.is_empty() {
            let times: Vec<f32> = self
                .events
                .iter()
                .flat_map(|e| {
                    let minutes = (e.time_s / 60.0).floor();
                    [minutes as f32, (e.time_s - minutes * 60.0) as f32]
                })
                .collect();
            let n = self.events.len();
            p.set("EVENT", int("USED", n as i16));
            p.set("EVENT", param("TIMES", vec![2, n], ParamData::Float(times)));
            p.set("EVENT", strings("LABELS", &self.events.iter().map(|e| e.label.clone()).collect::<Vec<_>>()));
            p.set("EVENT", strings("CONTEXTS", &self.events.iter().map(|e| e.context.clone()).collect::<Vec<_>>()));
            p.set("EVENT", strings("DESCRIPTIONS", &self.events.iter().map(|e| e.description.clone()).collect::<Vec<_>>()));
        }
        // DATA_START is fixed-size, so the section length does not depend on it.
        p.set("POINT", int("DATA_START", 0));
        let param_len = 4 + serialise(&p, Processor::Intel).len();
        let param_blocks = param_len.div_ceil(512);
        let data_start = 2 + param_blocks;
        p.set("POINT", int("DATA_START", data_start as i16));
        let body = serialise(&p, Processor::Intel);

        let mut out = vec![0u8; 512];
        let w16 = |out: &mut Vec<u8>, word: usize, v: u16| out[2 * (word - 1)..2 * word].copy_from_slice(&v.to_le_bytes());
        let wf = |out: &mut Vec<u8>, word: usize, v: f32| out[2 * (word - 1)..2 * word + 2].copy_from_slice(&v.to_le_bytes());
        out[0] = 2;
        out[1] = 0x50;
        w16(&mut out, 2, pts.count as u16);
        w16(&mut out, 3, (an.channels * spf) as u16);
        let first = self.first_frame.max(1);
        w16(&mut out, 4, first as u16);
        w16(&mut out, 5, (first + frames).saturating_sub(1).min(65535) as u16);
        w16(&mut out, 6, self.header.max_interpolation_gap);
        wf(&mut out, 7, -scale);
        w16(&mut out, 9, data_start as u16);
        w16(&mut out, 10, spf as u16);
        wf(&mut out, 11, pts.rate_hz as f32);
        w16(&mut out, 150, 12345);
        let header_events: Vec<_> = self.events.iter().take(18).collect();
        w16(&mut out, 151, header_events.len() as u16);
        for (k, e) in header_events.iter().enumerate() {
            out[304 + 4 * k..308 + 4 * k].copy_from_slice(&(e.time_s as f32).to_le_bytes());
            let mut label = e.label.as_bytes()[..e.label.len().min(4)].to_vec();
            label.resize(4, b' ');
            out[396 + 4 * k..400 + 4 * k].copy_from_slice(&label);
        }

        let mut section = vec![0u8; param_blocks * 512];
        section[0] = 1;
        section[1] = 0x50;
        section[2] = param_blocks as u8;
        section[3] = Processor::Intel.code();
        section[4..4 + body.len()].copy_from_slice(&body);
        out.extend(section);

        for f in 0..frames {
            for k in 0..pts.count {
                let i = pts.index(f, k);
                let [x, y, z] = pts.xyz[i];
                let r = pts.residual[i];
                let word = if r < 0.0 {
                    -1.0f32
                } else {
                    let res = (r / scale).round().clamp(0.0, 255.0) as u32;
                    ((pts.cameras[i] as u32) << 8 | res) as f32
                };
                for v in [x, y, z, word] {
                    out.extend(v.to_le_bytes());
                }
            }
            for s in 0..spf {
                let sample = f * spf + s;
                for c in 0..an.channels {
                    let v = an.values.get(sample * an.channels + c).copied().unwrap_or(0.0);
                    out.extend((v as f32).to_le_bytes());
                }
            }
        }
        let pad = out.len().div_ceil(512) * 512 - out.len();
        out.extend(std::iter::repeat_n(0u8, pad));
        out
    }
}
