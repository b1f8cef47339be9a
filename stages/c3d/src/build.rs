//! Building a [`C3d`] from data, for the synthetic recordings stance writes
//! itself (`stance-sim synth`): markers in metres, any
//! analog channels, an optional type-2 force platform, events; marked as
//! synthetic (MANUFACTURER:SOFTWARE and STANCE:SYNTHETIC = 1, which
//! `stance-import` carries into every table's provenance).
//!
//! A type-2 platform here has AMTI-style axes: x along lab X, y = −lab Y,
//! z = −lab Z (down), the transducer origin below the surface centre
//! (FORCE_PLATFORM:ORIGIN, plate axes, mm). Its six channels are the ground
//! reaction on the subject expressed in those axes and its moment about the
//! transducer (N, N·mm), which the reader turns back into the reaction.

use crate::writer::{param, strings};
use crate::{Analogs, C3d, Event, Header, ParamData, Parameters, Points, Processor};

/// A rectangular type-2 platform (lab mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateSpec {
    /// Surface centre in the lab (mm).
    pub centre_mm: [f64; 3],
    /// Half length along X and half width along Y (mm).
    pub half_mm: [f64; 2],
    /// FORCE_PLATFORM:ORIGIN: surface centre from the transducer, plate axes (mm).
    pub origin_mm: [f64; 3],
    /// FORCE_PLATFORM:ZERO: 1-based frames of the unloaded baseline.
    pub zero_frames: [i16; 2],
    /// A type-4 plate's calibration matrix, row-major: the calibrated
    /// channels (N, N·mm) are M·(raw channels). `None`: a type-2 plate,
    /// whose channels are the calibrated values themselves.
    pub cal_matrix: Option<[[f64; 6]; 6]>,
}

impl PlateSpec {
    /// The six channels for a ground reaction `force_n` (on the subject,
    /// lab axes) with moment `moment_nm` about the lab origin (N m).
    pub fn channels(&self, force_n: [f64; 3], moment_nm: [f64; 3]) -> [f64; 6] {
        let to_plate = |v: [f64; 3]| [v[0], -v[1], -v[2]];
        // The transducer in the lab (m): below the surface centre.
        let o = to_plate(self.origin_mm);
        let p = [(self.centre_mm[0] - o[0]) * 1e-3, (self.centre_mm[1] - o[1]) * 1e-3, (self.centre_mm[2] - o[2]) * 1e-3];
        let pxf = [p[1] * force_n[2] - p[2] * force_n[1], p[2] * force_n[0] - p[0] * force_n[2], p[0] * force_n[1] - p[1] * force_n[0]];
        let m = to_plate([(moment_nm[0] - pxf[0]) * 1e3, (moment_nm[1] - pxf[1]) * 1e3, (moment_nm[2] - pxf[2]) * 1e3]);
        let f = to_plate(force_n);
        [f[0], f[1], f[2], m[0], m[1], m[2]]
    }

    /// The channels as recorded: for a type-4 plate M⁻¹·`calibrated`
    /// (volts), for a type-2 plate `calibrated` as it is. `None` when M is
    /// singular.
    pub fn recorded(&self, calibrated: [f64; 6]) -> Option<[f64; 6]> {
        let Some(m) = &self.cal_matrix else { return Some(calibrated) };
        solve6(*m, calibrated)
    }
}

/// Solve a·x = b (6×6) by Gaussian elimination with partial pivoting (a
/// dozen lines here rather than a linear-algebra dependency for the reader
/// crate). `None` when a pivot vanishes.
fn solve6(mut a: [[f64; 6]; 6], mut b: [f64; 6]) -> Option<[f64; 6]> {
    for c in 0..6 {
        let p = (c..6).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c].abs() < 1e-300 {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..6 {
            let f = a[r][c] / a[c][c];
            for k in c..6 {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 6];
    for r in (0..6).rev() {
        x[r] = (b[r] - (r + 1..6).map(|k| a[r][k] * x[k]).sum::<f64>()) / a[r][r];
    }
    Some(x)
}

/// What a synthetic recording holds.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingSpec {
    /// SUBJECTS:NAMES.
    pub name: String,
    /// MANUFACTURER:SOFTWARE (say it is synthetic).
    pub software: String,
    pub video_hz: f64,
    pub labels: Vec<String>,
    /// Marker positions (m, lab), `[frame * markers + marker]`; NaN = gap.
    pub xyz_m: Vec<[f64; 3]>,
    pub analog_per_frame: usize,
    /// Channel labels and units; a plate, when given, owns channels 1–6.
    pub analog_labels: Vec<String>,
    pub analog_units: Vec<String>,
    /// `[sample * channels + channel]`, in the channels' units.
    pub analog_values: Vec<f64>,
    pub plate: Option<PlateSpec>,
    pub events: Vec<Event>,
}

/// Assemble the recording (Intel, float storage).
pub fn recording(spec: &RecordingSpec) -> C3d {
    let markers = spec.labels.len();
    let frames = spec.xyz_m.len().checked_div(markers).unwrap_or(0);
    let channels = spec.analog_labels.len();
    let mut p = Parameters::default();
    let text = |name: &str, value: &str| strings(name, &[value.to_string()]);
    p.set("MANUFACTURER", text("COMPANY", "stance"));
    p.set("MANUFACTURER", text("SOFTWARE", &spec.software));
    p.set("MANUFACTURER", text("VERSION_LABEL", env!("CARGO_PKG_VERSION")));
    p.set("SUBJECTS", text("NAMES", &spec.name));
    p.set("STANCE", param("SYNTHETIC", vec![], ParamData::Int(vec![1])));
    match &spec.plate {
        None => p.set("FORCE_PLATFORM", param("USED", vec![], ParamData::Int(vec![0]))),
        Some(plate) => {
            p.set("FORCE_PLATFORM", param("USED", vec![], ParamData::Int(vec![1])));
            p.set("FORCE_PLATFORM", param("TYPE", vec![1], ParamData::Int(vec![if plate.cal_matrix.is_some() { 4 } else { 2 }])));
            if let Some(m) = &plate.cal_matrix {
                // Stored first index fastest: element (row r, column k) at r + 6k.
                let values = (0..6).flat_map(|k| (0..6).map(move |r| m[r][k] as f32)).collect();
                p.set("FORCE_PLATFORM", param("CAL_MATRIX", vec![6, 6, 1], ParamData::Float(values)));
            }
            p.set("FORCE_PLATFORM", param("ZERO", vec![2], ParamData::Int(plate.zero_frames.to_vec())));
            p.set("FORCE_PLATFORM", param("CHANNEL", vec![6, 1], ParamData::Int(vec![1, 2, 3, 4, 5, 6])));
            let (c, h) = (plate.centre_mm, plate.half_mm);
            let corners = [[c[0] + h[0], c[1] - h[1]], [c[0] - h[0], c[1] - h[1]], [c[0] - h[0], c[1] + h[1]], [c[0] + h[0], c[1] + h[1]]];
            p.set(
                "FORCE_PLATFORM",
                param(
                    "CORNERS",
                    vec![3, 4, 1],
                    ParamData::Float(corners.iter().flat_map(|k| [k[0] as f32, k[1] as f32, c[2] as f32]).collect()),
                ),
            );
            p.set("FORCE_PLATFORM", param("ORIGIN", vec![3, 1], ParamData::Float(plate.origin_mm.map(|v| v as f32).to_vec())));
        }
    }
    let xyz: Vec<[f32; 3]> = spec.xyz_m.iter().map(|v| v.map(|x| (x * 1e3) as f32)).collect();
    // A gap: residual −1, no cameras.
    let residual = spec.xyz_m.iter().map(|v| if v.iter().all(|x| x.is_finite()) { 0.5 } else { -1.0 }).collect();
    let cameras = spec.xyz_m.iter().map(|v| if v.iter().all(|x| x.is_finite()) { 0b111 } else { 0 }).collect();
    let samples = spec.analog_values.len().checked_div(channels).unwrap_or(0);
    C3d {
        processor: Processor::Intel,
        header: Header {
            parameter_block: 2,
            key: 0x50,
            points: markers as u16,
            analog_values_per_frame: (channels * spec.analog_per_frame) as u16,
            first_frame: 1,
            last_frame: frames as u16,
            max_interpolation_gap: 0,
            scale: -0.1,
            data_start_block: 0,
            analog_samples_per_frame: spec.analog_per_frame as u16,
            frame_rate: spec.video_hz as f32,
            events: Vec::new(),
        },
        parameters: p,
        float_storage: true,
        scale: 0.1,
        first_frame: 1,
        points: Points {
            descriptions: vec![String::new(); markers],
            count: markers,
            labels: spec.labels.clone(),
            units: "mm".into(),
            rate_hz: spec.video_hz,
            frames,
            xyz,
            residual,
            cameras,
        },
        analogs: Analogs {
            labels: spec.analog_labels.clone(),
            descriptions: vec![String::new(); channels],
            units: spec.analog_units.clone(),
            rate_hz: spec.video_hz * spec.analog_per_frame as f64,
            samples_per_frame: spec.analog_per_frame,
            channels,
            samples,
            values: spec.analog_values.clone(),
        },
        events: spec.events.clone(),
        warnings: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_built_recording_reads_back_with_its_plate_wrench() {
        // Type 2, and type 4 with a calibration matrix (sensitivities and
        // cross-talk) whose raw channels are volts.
        let mut cal = [[0.0; 6]; 6];
        for (r, row) in cal.iter_mut().enumerate() {
            for (k, v) in row.iter_mut().enumerate() {
                *v = if r == k {
                    [500.0, 500.0, 1000.0, 3e5, 3e5, 1.5e5][r]
                } else {
                    0.01 * (1.0 + r as f64 - k as f64) * if r < 3 { 500.0 } else { 3e5 }
                };
            }
        }
        for cal_matrix in [None, Some(cal)] {
            built_plate_reads_back(cal_matrix);
        }
    }

    fn built_plate_reads_back(cal_matrix: Option<[[f64; 6]; 6]>) {
        let plate = PlateSpec {
            centre_mm: [300.0, 200.0, 0.0],
            half_mm: [300.0, 200.0],
            origin_mm: [0.0, 0.0, -40.0],
            zero_frames: [1, 2],
            cal_matrix,
        };
        // A 700 N upward reaction at (0.35, 0.15) m with a 2 N m free moment.
        let (f, cop, tz) = ([20.0, -10.0, 700.0], [0.35, 0.15, 0.0], 2.0);
        let m = [cop[1] * f[2] - cop[2] * f[1], cop[2] * f[0] - cop[0] * f[2], cop[0] * f[1] - cop[1] * f[0] + tz];
        let ch = plate.recorded(plate.channels(f, m)).unwrap();
        if cal_matrix.is_some() {
            assert!(ch[2].abs() < 1.0, "volts: {ch:?}");
        }
        let frames = 4;
        let mut values = Vec::new();
        for frame in 0..frames {
            for _ in 0..2 {
                if frame < 2 { values.extend([0.0; 6]) } else { values.extend(ch) }
            }
        }
        let spec = RecordingSpec {
            name: "test".into(),
            software: "stance test (SYNTHETIC)".into(),
            video_hz: 100.0,
            labels: vec!["A".into()],
            xyz_m: (0..frames).map(|k| [k as f64 * 0.01, 0.0, 0.1]).collect(),
            analog_per_frame: 2,
            analog_labels: ["Fx1", "Fy1", "Fz1", "Mx1", "My1", "Mz1"].map(String::from).to_vec(),
            analog_units: (if cal_matrix.is_some() { ["V"; 6] } else { ["N", "N", "N", "Nmm", "Nmm", "Nmm"] }).map(String::from).to_vec(),
            analog_values: values,
            plate: Some(plate),
            events: vec![],
        };
        let bytes = recording(&spec).to_bytes();
        let c = C3d::from_bytes(&bytes).unwrap();
        let plates = c.force_platforms().unwrap();
        assert_eq!(plates[0].kind, if cal_matrix.is_some() { 4 } else { 2 });
        assert!(plates[0].warnings.is_empty(), "{:?}", plates[0].warnings);
        let w = c.wrenches(&plates[0], &Default::default()).unwrap();
        let last = w.last().unwrap();
        for k in 0..3 {
            assert!((last.force_n[k] - f[k]).abs() < 1e-3, "{:?}", last.force_n);
        }
        let got = last.cop_m.unwrap();
        assert!((got[0] - cop[0]).abs() < 1e-5 && (got[1] - cop[1]).abs() < 1e-5, "{got:?}");
        assert!((last.tz_nm.unwrap() - tz).abs() < 1e-3, "{:?}", last.tz_nm);
    }
}
