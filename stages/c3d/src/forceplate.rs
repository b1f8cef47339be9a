//! Force platforms: from analog channels to the ground-reaction wrench in
//! the lab frame (C3D user guide, "The FORCE_PLATFORM group").
//!
//! Per platform: TYPE, CHANNEL (1-based analog channels), CORNERS (lab
//! coordinates of the four corners, in POINT:UNITS), ORIGIN and, for type 4,
//! CAL_MATRIX. The plate frame follows from the corners: corner 1 is in the
//! (+x, +y) quadrant, 2 in (−x, +y), 3 in (−x, −y), 4 in (+x, −y), so
//! x̂ ∥ (c1 − c2), ẑ ∥ x̂ × (c1 − c4) (pointing into the floor for the usual
//! corner order), ŷ = ẑ × x̂, and the centre of the working surface is the
//! mean of the corners.
//!
//! * Type 1: Fx, Fy, Fz, COPx, COPy, Tz in the plate frame.
//! * Type 2: Fx, Fy, Fz, Mx, My, Mz about the transducer origin. ORIGIN is
//!   the vector from the transducer origin to the centre of the working
//!   surface, in plate coordinates (its z is negative; stored positive it is
//!   read reversed, as Visual3D and ezc3d do). Moments are N × POINT:UNITS.
//! * Type 3 (Kistler, 8 channels fx12, fx34, fy14, fy23, fz1..fz4): ORIGIN is
//!   (a, b, az0), the sensor offsets and the (negative) depth of the sensor
//!   plane; Mx = b(fz1+fz2−fz3−fz4), My = a(−fz1+fz2+fz3−fz4),
//!   Mz = b(−fx12+fx34) + a(fy14−fy23) about the sensor-plane centre
//!   (a positive az0 is read as the same depth below the surface; a and b
//!   keep their sign — ezc3d reverses all three, mirroring the COP).
//! * Type 4: as type 2 after multiplying the six channels by CAL_MATRIX.
//!
//! Then, with c the vector from the moment reference to the surface centre:
//! the moment about the surface centre is M_c = M − c × F; the centre of
//! pressure on the surface (z = 0 relative to the centre) is
//! (−M_c,y/F_z, M_c,x/F_z, 0); the free moment is T_z = M_c,z − (x F_y − y F_x).
//! In the lab: F = R·F_p, COP = centre + R·r, and the moment about the lab
//! origin is centre × F + R·M_c (equal to COP × F + R·(0, 0, T_z)).
//!
//! Sign: the channels of a C3D force platform hold, by the convention every
//! reader follows (BTK, ezc3d, Visual3D), the ground **reaction** in plate
//! axes — on real Vicon drop landings in the corpus, R·F has F_z > 0 while
//! the subject stands on the plate — so no sign is flipped here.

use crate::{C3d, C3dError, length_to_m};

#[derive(Debug, Clone, PartialEq)]
pub struct ForcePlatform {
    /// 1-based, in FORCE_PLATFORM order.
    pub index: usize,
    pub kind: i64,
    /// 0-based analog channels.
    pub channels: Vec<usize>,
    /// Corners in the lab, metres.
    pub corners_m: [[f64; 3]; 4],
    /// ORIGIN converted to metres (type 3: a, b, az0).
    pub origin_m: [f64; 3],
    /// Row-major 6×6 calibration matrix (type 4).
    pub cal_matrix: Option<[[f64; 6]; 6]>,
    /// FORCE_PLATFORM:ZERO, 1-based frame range for baseline removal.
    pub zero: Option<(usize, usize)>,
    /// Columns are the plate axes in the lab.
    pub rotation: [[f64; 3]; 3],
    pub centre_m: [f64; 3],
    /// Metres per unit of the COP and moment arms in the channels
    /// (N·this for moments): POINT:UNITS, whatever ANALOG:UNITS says.
    pub length_to_m: f64,
    /// What was read around for this plate.
    pub warnings: Vec<String>,
}

/// The ground reaction on one platform at one analog sample, lab frame, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    pub force_n: [f64; 3],
    /// Moment about the lab origin.
    pub moment_nm: [f64; 3],
    /// Centre of pressure; `None` where |F_z| is below the threshold.
    pub cop_m: Option<[f64; 3]>,
    /// Free moment about the lab vertical through the COP; `None` with the COP.
    pub tz_nm: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchOptions {
    /// |F_z| below which the COP is null (N).
    pub cop_threshold_n: f64,
    /// Subtract the mean over FORCE_PLATFORM:ZERO frames from each channel.
    pub zero_baseline: bool,
}

impl Default for WrenchOptions {
    fn default() -> Self {
        WrenchOptions { cop_threshold_n: 10.0, zero_baseline: true }
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}
fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    [a[0] / n, a[1] / n, a[2] / n]
}
fn rotate(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    // r's columns are the plate axes: lab = x̂ v_x + ŷ v_y + ẑ v_z.
    [
        r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
        r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
        r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
    ]
}

/// Channel indices (within a plate's CHANNEL list) that hold moments or moment arms.
fn chans_moment(kind: i64) -> &'static [usize] {
    match kind {
        1 => &[5],
        2 | 4 => &[3, 4, 5],
        _ => &[],
    }
}

fn chans_opt(channels: &[f64], plate: usize, per_plate: usize, k: usize) -> Option<usize> {
    channels.get(plate * per_plate + k).filter(|c| **c >= 1.0).map(|c| *c as usize - 1)
}

/// Newtons per unit of a force channel.
pub fn force_to_n(unit: &str) -> Option<f64> {
    match unit.trim().to_ascii_lowercase().as_str() {
        "n" | "newtons" => Some(1.0),
        "kn" => Some(1e3),
        _ => None,
    }
}

impl C3d {
    /// The force platforms described by the FORCE_PLATFORM group.
    pub fn force_platforms(&self) -> Result<Vec<ForcePlatform>, C3dError> {
        let p = &self.parameters;
        let used = p.number("FORCE_PLATFORM", "USED").unwrap_or(0.0) as usize;
        if used == 0 {
            return Ok(Vec::new());
        }
        let field = |name: &str| format!("FORCE_PLATFORM:{name}");
        let invalid = |name: &str, message: String| C3dError::Invalid { field: field(name), message };
        let types = p.numbers("FORCE_PLATFORM", "TYPE").ok_or_else(|| invalid("TYPE", "missing though FORCE_PLATFORM:USED > 0".into()))?;
        let channel_param =
            p.get("FORCE_PLATFORM", "CHANNEL").ok_or_else(|| invalid("CHANNEL", "missing though FORCE_PLATFORM:USED > 0".into()))?;
        let channels = channel_param.numbers().unwrap_or_default();
        let per_plate = channel_param.dims.first().copied().unwrap_or(6).max(1);
        let corners =
            p.numbers("FORCE_PLATFORM", "CORNERS").ok_or_else(|| invalid("CORNERS", "missing though FORCE_PLATFORM:USED > 0".into()))?;
        let origins = p.numbers("FORCE_PLATFORM", "ORIGIN").unwrap_or_default();
        let cal = p.numbers("FORCE_PLATFORM", "CAL_MATRIX");
        let zero = p.numbers("FORCE_PLATFORM", "ZERO");
        let to_m = length_to_m(&self.points.units).ok_or_else(|| C3dError::Invalid {
            field: "POINT:UNITS".into(),
            message: format!("`{}` is not a length unit stance knows (mm, cm, m, in)", self.points.units),
        })?;
        let mut out = Vec::new();
        for i in 0..used {
            let kind = *types.get(i).ok_or_else(|| invalid("TYPE", format!("has {} values for {used} platforms", types.len())))? as i64;
            let needed = match kind {
                1 | 2 | 4 => 6,
                3 => 8,
                other => {
                    return Err(invalid("TYPE", format!("platform {}: type {other} is not supported (types 1–4 are)", i + 1)));
                }
            };
            let chans: Vec<usize> = channels
                .get(i * per_plate..i * per_plate + needed)
                .ok_or_else(|| invalid("CHANNEL", format!("platform {}: fewer than {needed} channels", i + 1)))?
                .iter()
                .map(|&c| c as i64)
                .map(|c| {
                    if c < 1 || c as usize > self.analogs.channels {
                        Err(invalid(
                            "CHANNEL",
                            format!("platform {}: channel {c} is not one of the {} analog channels", i + 1, self.analogs.channels),
                        ))
                    } else {
                        Ok(c as usize - 1)
                    }
                })
                .collect::<Result<_, _>>()?;
            let mut c = [[0.0; 3]; 4];
            for (k, corner) in c.iter_mut().enumerate() {
                for (d, v) in corner.iter_mut().enumerate() {
                    *v = *corners
                        .get(i * 12 + k * 3 + d)
                        .ok_or_else(|| invalid("CORNERS", format!("platform {}: fewer than 12 values", i + 1)))?
                        * to_m;
                }
            }
            let mut warnings = Vec::new();
            let mut origin_m = [0, 1, 2].map(|d| origins.get(i * 3 + d).copied().unwrap_or(0.0) * to_m);
            // The specification puts the transducer below the surface, so
            // ORIGIN z is negative; several systems (Vicon among them) store
            // the vector reversed. Like Visual3D and ezc3d, reverse it back.
            // For type 3, (a, b) are sensor offsets, positive by definition,
            // and only the depth's sign is reversed.
            if origin_m[2] > 0.0 {
                if kind == 3 {
                    warnings.push(format!(
                        "FORCE_PLATFORM:ORIGIN of platform {} (type 3) has az0 > 0; read the sensor plane as {} below the surface",
                        i + 1,
                        origin_m[2]
                    ));
                    origin_m[2] = -origin_m[2];
                } else {
                    warnings.push(format!(
                        "FORCE_PLATFORM:ORIGIN of platform {} has z > 0 (the transducer above the surface); read as the reversed vector, as Visual3D does",
                        i + 1
                    ));
                    origin_m = origin_m.map(|v| -v);
                }
            }
            // Moment channels: N·(POINT:UNITS), as the specification's
            // distances require. Labels saying otherwise are common and wrong
            // (moments labelled Nm in mm files put every COP metres off the plate).
            let moment_units: Vec<String> = chans_moment(kind)
                .iter()
                .filter_map(|&k| chans_opt(&channels, i, per_plate, k))
                .filter_map(|c| self.analogs.units.get(c).cloned())
                .collect();
            let expected = format!("N{}", self.points.units.trim());
            // A type-4 plate's channels are raw (volts): CAL_MATRIX makes
            // them N and N·(POINT:UNITS), whatever their labels say.
            if kind != 4
                && let Some(u) = moment_units.iter().find(|u| {
                    let u: String = u.chars().filter(|c| !matches!(c, '.' | '*' | ' ' | '·')).collect();
                    !u.is_empty() && !u.eq_ignore_ascii_case(&expected)
                })
            {
                warnings.push(format!(
                    "platform {}: moment channels are labelled `{u}`; read as {expected} (N × POINT:UNITS), which puts the centre of pressure on the plate",
                    i + 1
                ));
            }
            let cal_matrix = if kind == 4 {
                let m = cal
                    .as_ref()
                    .and_then(|m| m.get(i * 36..i * 36 + 36))
                    .ok_or_else(|| invalid("CAL_MATRIX", format!("platform {} is type 4 but has no 6×6 calibration matrix", i + 1)))?;
                // Stored first index fastest: element (row r, column k) at r + 6k.
                let mut rows = [[0.0; 6]; 6];
                for (r, row) in rows.iter_mut().enumerate() {
                    for (k, v) in row.iter_mut().enumerate() {
                        *v = m[r + 6 * k];
                    }
                }
                Some(rows)
            } else {
                None
            };
            // x̂ from corner 2 to 1, ẑ = x̂ × (c1 − c4), ŷ = ẑ × x̂ (as ezc3d;
            // the measured corners are rarely a perfect rectangle, and this
            // keeps x̂ on the edge the manufacturer calibrated along).
            let x = unit(sub(c[0], c[1]));
            let z = unit(cross(x, sub(c[0], c[3])));
            let y = cross(z, x);
            if !(norm(x).is_finite() && norm(z).is_finite()) || norm(sub(c[0], c[2])) == 0.0 {
                return Err(invalid("CORNERS", format!("platform {}: the corners do not span a plate", i + 1)));
            }
            let rotation = [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]];
            let centre_m = [0, 1, 2].map(|d| (c[0][d] + c[1][d] + c[2][d] + c[3][d]) / 4.0);
            let zero = zero.as_ref().filter(|z| z.len() >= 2 && z[0] >= 1.0 && z[1] >= z[0]).map(|z| (z[0] as usize, z[1] as usize));
            out.push(ForcePlatform {
                index: i + 1,
                kind,
                channels: chans,
                corners_m: c,
                origin_m,
                cal_matrix,
                zero,
                rotation,
                centre_m,
                length_to_m: to_m,
                warnings,
            });
        }
        Ok(out)
    }

    /// The wrench of a platform at every analog sample.
    pub fn wrenches(&self, plate: &ForcePlatform, options: &WrenchOptions) -> Result<Vec<Wrench>, C3dError> {
        let a = &self.analogs;
        let units = |k: usize| a.units.get(plate.channels[k]).cloned().unwrap_or_default();
        // Force channels: newtons unless labelled kN. Labels are unreliable
        // (`nt`, `V`, `ADC` on force channels in the corpus) and every reader
        // takes plate forces as newtons.
        let force_unit = |k: usize| -> Result<f64, C3dError> { Ok(force_to_n(&units(k)).unwrap_or(1.0)) };
        // Per-channel baseline from FORCE_PLATFORM:ZERO.
        let n = plate.channels.len();
        let mut baseline = vec![0.0; n];
        if options.zero_baseline
            && let Some((z0, z1)) = plate.zero
        {
            let spf = a.samples_per_frame.max(1);
            let s0 = (z0 - 1) * spf;
            let s1 = (z1 * spf).min(a.samples);
            if s1 > s0 {
                for (k, b) in baseline.iter_mut().enumerate() {
                    *b = (s0..s1).map(|s| a.value(s, plate.channels[k])).sum::<f64>() / (s1 - s0) as f64;
                }
            }
        }
        let raw = |s: usize, k: usize| a.value(s, plate.channels[k]) - baseline[k];
        let to_m = plate.length_to_m;
        let mut out = Vec::with_capacity(a.samples);
        match plate.kind {
            1 => {
                let (fu, lu, tu) = (force_unit(0)?, to_m, to_m);
                for s in 0..a.samples {
                    let f = [raw(s, 0) * fu, raw(s, 1) * fu, raw(s, 2) * fu];
                    // COP in the plate frame relative to the plate origin;
                    // ORIGIN locates the surface centre from it.
                    let r = sub([raw(s, 3) * lu, raw(s, 4) * lu, 0.0], [plate.origin_m[0], plate.origin_m[1], 0.0]);
                    let tz = raw(s, 5) * tu;
                    let m_c = add(cross(r, f), [0.0, 0.0, tz]);
                    out.push(finish(plate, f, m_c, options));
                }
            }
            2 | 4 => {
                let (fu, mu) = (force_unit(0)?, to_m);
                for s in 0..a.samples {
                    let mut ch = [0.0; 6];
                    for (k, v) in ch.iter_mut().enumerate() {
                        *v = raw(s, k);
                    }
                    if let Some(m) = &plate.cal_matrix {
                        let input = ch;
                        for (r, v) in ch.iter_mut().enumerate() {
                            *v = (0..6).map(|k| m[r][k] * input[k]).sum();
                        }
                    }
                    let f = [ch[0] * fu, ch[1] * fu, ch[2] * fu];
                    let m = [ch[3] * mu, ch[4] * mu, ch[5] * mu];
                    let m_c = sub(m, cross(plate.origin_m, f));
                    out.push(finish(plate, f, m_c, options));
                }
            }
            3 => {
                let fu = force_unit(0)?;
                let [pa, pb, az0] = plate.origin_m;
                for s in 0..a.samples {
                    let v: Vec<f64> = (0..8).map(|k| raw(s, k) * fu).collect();
                    let (fx12, fx34, fy14, fy23) = (v[0], v[1], v[2], v[3]);
                    let (fz1, fz2, fz3, fz4) = (v[4], v[5], v[6], v[7]);
                    let f = [fx12 + fx34, fy14 + fy23, fz1 + fz2 + fz3 + fz4];
                    let m = [pb * (fz1 + fz2 - fz3 - fz4), pa * (-fz1 + fz2 + fz3 - fz4), pb * (-fx12 + fx34) + pa * (fy14 - fy23)];
                    let m_c = sub(m, cross([0.0, 0.0, az0], f));
                    out.push(finish(plate, f, m_c, options));
                }
            }
            _ => unreachable!("types checked in force_platforms"),
        }
        Ok(out)
    }
}

/// Plate-frame force and moment about the surface centre → lab reaction.
fn finish(plate: &ForcePlatform, f: [f64; 3], m_c: [f64; 3], options: &WrenchOptions) -> Wrench {
    let r = &plate.rotation;
    let force = rotate(r, f);
    let moment_c = rotate(r, m_c);
    let moment_nm = add(cross(plate.centre_m, force), moment_c);
    let loaded = f[2].abs() >= options.cop_threshold_n;
    let (cop_m, tz_nm) = if loaded {
        let rx = -m_c[1] / f[2];
        let ry = m_c[0] / f[2];
        let tz_plate = m_c[2] - (rx * f[1] - ry * f[0]);
        let cop = add(plate.centre_m, rotate(r, [rx, ry, 0.0]));
        // Free moment as a lab vector; its vertical component.
        let t = rotate(r, [0.0, 0.0, tz_plate]);
        (Some(cop), Some(t[2]))
    } else {
        (None, None)
    };
    Wrench { force_n: force, moment_nm, cop_m, tz_nm }
}
