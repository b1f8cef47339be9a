//! Initial conditions from a recording (`stance-sim initial`): a scenario's
//! posture and velocities at an event (initial contact), read from the
//! measured chain's joint angles and the recording's pelvis markers, written
//! as scenario parameters that `stance-sim run` and later calibration start
//! from (McLean et al. 2008 start each simulation from the segment positions
//! and velocities measured at heel strike).
//!
//! * **From the model's coordinates** ([`from_coordinates`], a
//!   `model_coordinates` table from `stance-sim ik`): the posture is the
//!   model's own six leg coordinates at the event, the pelvis's
//!   orientation (somersault, tilt, twist) and angular velocity (the
//!   table's), its linear velocity and the joint rates, each by the same
//!   [`RateEstimate`] (below). This is what McLean et
//!   al. 2008 start from: "body segment positions and velocities quantified
//!   experimentally at heel strike".
//! * **From joint angles** ([`from_angles`]): the joint coordinate system angles at the event time,
//!   interpolated linearly between frames — hip flexion, adduction and
//!   internal rotation, knee flexion, ankle dorsiflexion and inversion (as
//!   subtalar inversion). They are the marker set's ISB/JCS angles, not the
//!   model's coordinates: the hip and knee match them closely, while the
//!   model's oblique talocrural and subtalar axes make its ankle angles
//!   differ by a few degrees (see the test's figures).
//! * **Rates** ([`RateEstimate`]): by default (`Flight`) a least-squares
//!   quadratic through the frames of the 100 ms before the event and at it,
//!   its value and slope at the event — the state at contact from the
//!   flight before it, which the impact after it does not reach (values
//!   too are taken from the fit). `Centred` is the slope of a least-squares
//!   line through the five frames around the event (±2 frames), the value
//!   interpolated linearly: for an event within smooth motion.
//!
//!   Why not centred at a contact: the impact bends every curve at the
//!   event, and a centred slope averages the flight's rate with the
//!   landing's. On 8 synthetic sidesteps (the benchmark's generator, 200 Hz
//!   markers with 1 mm noise; `stages/synth/tests/ik.rs`, whose bounds
//!   these are) the centred slope on 20 Hz-filtered markers is more than
//!   50 °/s off the simulated state's mean rate on some coordinate
//!   (subtalar inversion +255 °/s in the last run), the flight fit within
//!   25 °/s on the same markers and within 10 °/s on the unfiltered
//!   markers' inverse kinematics (where no low-pass spreads the impact into
//!   the flight). The synthetic flight accelerates the joints uniformly, which
//!   a quadratic follows exactly: on recordings it is an approximation over
//!   the window.
//! * **Pelvis velocity**: the same slope of the mean of the pelvis markers
//!   in the lab, m/s. The lab's axes are taken as the scenario's (x
//!   forward, y left, z up), as in the synthetic recordings.
//!
//! Frame k is at k / rate s (the first frame at 0 s), as `stance-import`
//! and the events use.
//!
//! Rates at an impact need care: a zero-lag low-pass spreads the impact's
//! rotation back before contact. On the bundled S01_T01, whose leg falls
//! rigidly, the 10 Hz-filtered angles give the ankle 280 °/s at contact;
//! take rates from lightly filtered or unfiltered coordinates (the flight
//! fit on the inverse kinematics of the raw markers), or override them in
//! the TOML.

use std::fmt::Write as _;
use std::path::Path;

use arrow_array::Array;
use stance_table::io::Table;

use crate::scenario::{PelvisSpec, PostureSpec, VelocitySpec};

#[derive(Debug, thiserror::Error)]
pub enum InitialError {
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Table(#[from] stance_table::TableError),
    #[error(transparent)]
    C3d(#[from] stance_c3d::C3dError),
}

fn err(m: impl Into<String>) -> InitialError {
    InitialError::Input(m.into())
}

/// The posture and velocities at a time.
#[derive(Debug, Clone, PartialEq)]
pub struct InitialConditions {
    pub time_s: f64,
    pub posture: PostureSpec,
    pub velocity: VelocitySpec,
    pub pelvis: PelvisSpec,
}

/// Value and slope (per second) at `t` of a sampled series: linear
/// interpolation for the value, a least-squares line through the five
/// samples nearest to `t` for the slope. `None` without them.
fn value_and_slope(times: &[f64], values: &[f64], t: f64) -> Option<(f64, f64)> {
    let k = times.partition_point(|x| *x <= t);
    if k == 0 || k >= times.len() || !values[k - 1].is_finite() || !values[k].is_finite() {
        return None;
    }
    let w = (t - times[k - 1]) / (times[k] - times[k - 1]);
    let value = values[k - 1] + w * (values[k] - values[k - 1]);
    let centre = if w < 0.5 { k - 1 } else { k };
    let (lo, hi) = (centre.checked_sub(2)?, centre + 2);
    if hi >= times.len() {
        return None;
    }
    let pts: Vec<(f64, f64)> = (lo..=hi).map(|i| (times[i], values[i])).collect();
    if pts.iter().any(|p| !p.1.is_finite()) {
        return None;
    }
    let n = pts.len() as f64;
    let (mt, mv) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let (sxy, sxx) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + (p.0 - mt) * (p.1 - mv), b + (p.0 - mt).powi(2)));
    Some((value, sxy / sxx))
}

/// How a coordinate's value and rate at an event are estimated from its
/// sampled series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RateEstimate {
    /// A least-squares line through the five frames around the event (±2
    /// frames) for the rate, linear interpolation for the value.
    Centred,
    /// A least-squares polynomial of `degree` through the solved frames
    /// within `window_s` before the event and at it, evaluated at the event.
    Flight { window_s: f64, degree: usize },
}

impl Default for RateEstimate {
    fn default() -> Self {
        RateEstimate::Flight { window_s: FLIGHT_WINDOW_S, degree: 2 }
    }
}

/// The default flight window: 100 ms (a sidestep's running flight lasts
/// 120–150 ms, a 40 cm drop 286 ms).
pub const FLIGHT_WINDOW_S: f64 = 0.1;

impl RateEstimate {
    /// `centred`, `flight` (the default window) or `flight:MS` (a window of
    /// MS milliseconds), as the command lines take it.
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad = || format!("`{text}`: expected centred, flight or flight:MS (a window in ms, e.g. flight:100)");
        match text.trim() {
            "centred" | "centered" => Ok(RateEstimate::Centred),
            "flight" => Ok(RateEstimate::default()),
            other => {
                let ms: f64 = other.strip_prefix("flight:").ok_or_else(bad)?.trim().parse().map_err(|_| bad())?;
                if !(ms.is_finite() && (10.0..=1000.0).contains(&ms)) {
                    return Err(format!("`{text}`: the flight window must be 10–1000 ms"));
                }
                Ok(RateEstimate::Flight { window_s: ms / 1000.0, degree: 2 })
            }
        }
    }

    /// As [`RateEstimate::parse`] reads it back (for provenance).
    pub fn label(&self) -> String {
        match self {
            RateEstimate::Centred => "centred".into(),
            RateEstimate::Flight { window_s, .. } => format!("flight:{}", window_s * 1000.0),
        }
    }

    /// What it needs, for messages.
    fn needs(&self) -> String {
        match self {
            RateEstimate::Centred => "needs ±2 frames".into(),
            RateEstimate::Flight { window_s, degree } => {
                format!("needs {} solved frames over the {:.0} ms before it, the last within two frames", degree + 3, window_s * 1000.0)
            }
        }
    }

    /// The value and rate (per second) at `t`, `None` without the frames it
    /// needs.
    pub fn at(&self, times: &[f64], values: &[f64], t: f64) -> Option<(f64, f64)> {
        match *self {
            RateEstimate::Centred => value_and_slope(times, values, t),
            RateEstimate::Flight { window_s, degree } => flight_fit(times, values, t, window_s, degree),
        }
    }
}

/// Value and slope at `t` of a least-squares polynomial of `degree` through
/// the finite samples in [t − window_s, t]: at least degree + 3 of them,
/// covering at least half the window, the last within two sampling
/// intervals of `t` (the series' median interval). Times are scaled to the
/// window for the normal equations' conditioning.
fn flight_fit(times: &[f64], values: &[f64], t: f64, window_s: f64, degree: usize) -> Option<(f64, f64)> {
    if times.len() < 2 || !(window_s > 0.0) {
        return None;
    }
    let mut gaps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    gaps.sort_by(f64::total_cmp);
    let dt = gaps[gaps.len() / 2];
    let tol = 1e-9 * dt.max(1e-12);
    let pts: Vec<(f64, f64)> = times
        .iter()
        .zip(values)
        .filter(|(x, v)| **x >= t - window_s - tol && **x <= t + tol && v.is_finite())
        .map(|(x, v)| ((x - t) / window_s, *v))
        .collect();
    let m = degree + 1;
    let (first, last) = (pts.first()?.0, pts.last()?.0);
    if pts.len() < degree + 3 || last - first < 0.5 - 1e-9 || -last * window_s > 2.0 * dt + tol {
        return None;
    }
    // Normal equations A c = b for c_0 + c_1 u + … + c_d u^d.
    let mut a = nalgebra::DMatrix::<f64>::zeros(m, m);
    let mut b = nalgebra::DVector::<f64>::zeros(m);
    for &(u, v) in &pts {
        let powers: Vec<f64> = (0..2 * m).map(|k| u.powi(k as i32)).collect();
        for i in 0..m {
            b[i] += powers[i] * v;
            for j in 0..m {
                a[(i, j)] += powers[i + j];
            }
        }
    }
    let c = a.cholesky()?.solve(&b);
    // At u = 0: the value is c_0, the slope c_1 per window.
    Some((c[0], if m > 1 { c[1] / window_s } else { 0.0 }))
}

/// The posture and joint rates of the six leg coordinates' (value, rate)
/// pairs, in the order hip flexion, adduction, rotation, knee flexion, ankle
/// dorsiflexion, subtalar inversion.
fn leg_spec(c: [(f64, f64); 6], pelvis_m_s: Option<[f64; 3]>) -> (PostureSpec, VelocitySpec) {
    let [hf, ha, hr, kf, ad, si] = c;
    let posture = PostureSpec {
        hip_flexion_deg: Some(hf.0),
        hip_adduction_deg: Some(ha.0),
        hip_rotation_deg: Some(hr.0),
        knee_flexion_deg: Some(kf.0),
        ankle_dorsiflexion_deg: Some(ad.0),
        subtalar_inversion_deg: Some(si.0),
    };
    let velocity = VelocitySpec {
        pelvis_m_s,
        hip_flexion_deg_s: Some(hf.1),
        hip_adduction_deg_s: Some(ha.1),
        hip_rotation_deg_s: Some(hr.1),
        knee_flexion_deg_s: Some(kf.1),
        ankle_dorsiflexion_deg_s: Some(ad.1),
        subtalar_inversion_deg_s: Some(si.1),
    };
    (posture, velocity)
}

/// The joint angles' posture and rates at `t` from a `joint_angles` table
/// (rows of `side` where the table has a side column), by `estimate`.
pub fn from_angles(
    angles: &Table,
    source: &str,
    side: &str,
    t: f64,
    estimate: RateEstimate,
) -> Result<(PostureSpec, VelocitySpec), InitialError> {
    let time = angles.f64("time_s")?;
    let keep: Vec<usize> = match angles.str("side") {
        Ok(s) => (0..angles.num_rows()).filter(|&r| s.value(r) == side).collect(),
        Err(_) => (0..angles.num_rows()).collect(),
    };
    if keep.is_empty() {
        return Err(err(format!("{source}: no rows of side {side}")));
    }
    let times: Vec<f64> = keep.iter().map(|&r| time.value(r)).collect();
    let at = |column: &str| -> Result<(f64, f64), InitialError> {
        let c = angles.f64(column)?;
        let v: Vec<f64> = keep.iter().map(|&r| if c.is_valid(r) { c.value(r) } else { f64::NAN }).collect();
        estimate.at(&times, &v, t).ok_or_else(|| err(format!("{source}: {column} has no valid samples at {t:.3} s ({})", estimate.needs())))
    };
    let c = [
        at("hip_flexion_deg")?,
        at("hip_adduction_deg")?,
        at("hip_internal_rotation_deg")?,
        at("knee_flexion_deg")?,
        at("ankle_dorsiflexion_deg")?,
        at("ankle_inversion_deg")?,
    ];
    Ok(leg_spec(c, None))
}

/// The posture, velocities and pelvis at `t` from a `model_coordinates`
/// table (`stance-sim ik`), named `source` in messages, each coordinate's
/// value and rate by `estimate`.
pub fn from_coordinates(
    coordinates: &Table,
    source: &str,
    t: f64,
    estimate: RateEstimate,
) -> Result<(PostureSpec, VelocitySpec, PelvisSpec), InitialError> {
    if coordinates.table_name.as_deref() != Some(stance_table::schema::MODEL_COORDINATES.name) {
        return Err(err(format!(
            "{source}: is a `{}` table, expected `model_coordinates` (stance-sim ik)",
            coordinates.table_name.as_deref().unwrap_or("foreign")
        )));
    }
    let time = coordinates.f64("time_s")?;
    let times: Vec<f64> = (0..coordinates.num_rows()).map(|r| time.value(r)).collect();
    let series = |column: &str| -> Result<Vec<f64>, InitialError> {
        let c = coordinates.f64(column)?;
        Ok((0..c.len()).map(|r| if c.is_valid(r) { c.value(r) } else { f64::NAN }).collect())
    };
    let at = |column: &str| -> Result<(f64, f64), InitialError> {
        estimate
            .at(&times, &series(column)?, t)
            .ok_or_else(|| err(format!("{source}: {column} has no solved frames at {t:.3} s ({})", estimate.needs())))
    };
    let c = [
        at("hip_flexion_deg")?,
        at("hip_adduction_deg")?,
        at("hip_rotation_deg")?,
        at("knee_flexion_deg")?,
        at("ankle_dorsiflexion_deg")?,
        at("subtalar_inversion_deg")?,
    ];
    let (som, tilt, twist) = (at("pelvis_somersault_deg")?, at("pelvis_tilt_deg")?, at("pelvis_twist_deg")?);
    let (vx, vy, vz) = (at("pelvis_x_m")?, at("pelvis_y_m")?, at("pelvis_z_m")?);
    // The table's angular velocity is a central difference: a frame's
    // reaches one frame on, so in the flight fit the last frame before the
    // event (whose difference reaches past it) is left out.
    let omega = |column: &str| -> Result<(f64, f64), InitialError> {
        let mut v = series(column)?;
        if let RateEstimate::Flight { .. } = estimate {
            let dt = times.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
            for (x, t_k) in v.iter_mut().zip(&times) {
                if *t_k > t - dt * (1.0 - 1e-6) {
                    *x = f64::NAN;
                }
            }
        }
        estimate.at(&times, &v, t).ok_or_else(|| err(format!("{source}: {column} has no solved frames at {t:.3} s ({})", estimate.needs())))
    };
    let (wx, wy, wz) = (omega("pelvis_wx_deg_s")?, omega("pelvis_wy_deg_s")?, omega("pelvis_wz_deg_s")?);
    let (posture, velocity) = leg_spec(c, Some([vx.1, vy.1, vz.1]));
    let pelvis = PelvisSpec {
        somersault_deg: Some(som.0),
        tilt_deg: Some(tilt.0),
        twist_deg: Some(twist.0),
        angular_velocity_deg_s: Some([wx.0, wy.0, wz.0]),
        // The conditions are at heel strike: the contact starts at time 0.
        clearance_mm: Some(0.0),
    };
    Ok((posture, velocity, pelvis))
}

/// The velocity (m/s, lab axes) at `t` of the mean of `markers` in a C3D,
/// by `estimate`.
pub fn pelvis_velocity(c3d: &Path, markers: &[&str], t: f64, estimate: RateEstimate) -> Result<[f64; 3], InitialError> {
    let c = stance_c3d::read_file(c3d)?;
    let p = &c.points;
    let to_m = stance_c3d::length_to_m(&p.units)
        .ok_or_else(|| err(format!("{}: POINT:UNITS `{}`: not a length unit stance knows (mm, cm, m, in)", c3d.display(), p.units)))?;
    let idx: Vec<usize> = markers
        .iter()
        .map(|m| {
            p.labels
                .iter()
                .position(|l| l.trim() == *m)
                .ok_or_else(|| err(format!("{}: no marker `{m}` (POINT:LABELS has {})", c3d.display(), p.labels.join(", "))))
        })
        .collect::<Result<_, _>>()?;
    let times: Vec<f64> = (0..p.frames).map(|k| k as f64 / p.rate_hz).collect();
    let mut out = [0.0; 3];
    for (a, o) in out.iter_mut().enumerate() {
        let v: Vec<f64> = (0..p.frames)
            .map(|k| {
                let valid = idx.iter().all(|&i| p.residual[k * p.count + i] >= 0.0);
                if valid { idx.iter().map(|&i| p.xyz[k * p.count + i][a] as f64 * to_m).sum::<f64>() / idx.len() as f64 } else { f64::NAN }
            })
            .collect();
        *o = estimate
            .at(&times, &v, t)
            .ok_or_else(|| {
                err(format!(
                    "{}: the pelvis markers {} are not all visible at {t:.3} s ({})",
                    c3d.display(),
                    markers.join(", "),
                    estimate.needs()
                ))
            })?
            .1;
    }
    Ok(out)
}

/// The scenario parameters (TOML) holding these initial conditions.
pub fn to_toml(ic: &InitialConditions, scenario: &str, subject: &crate::scenario::SubjectSpec, source: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Initial conditions at {:.4} s of {source} (stance-sim initial): posture and rates", ic.time_s);
    let _ = writeln!(
        s,
        "# from {}.",
        if ic.pelvis.somersault_deg.is_some() {
            "the model's coordinates (stance-sim ik)"
        } else {
            "the joint angles (JCS), the pelvis velocity from its markers"
        }
    );
    let _ = writeln!(s, "scenario = \"{scenario}\"");
    let _ = writeln!(s, "subject = {}", subject.to_toml());
    let p = &ic.posture;
    let f = |v: Option<f64>| v.map_or("nan".to_string(), |x| format!("{x:.4}"));
    let _ = writeln!(
        s,
        "posture = {{ hip_flexion_deg = {}, hip_adduction_deg = {}, hip_rotation_deg = {}, knee_flexion_deg = {}, ankle_dorsiflexion_deg = {}, subtalar_inversion_deg = {} }}",
        f(p.hip_flexion_deg),
        f(p.hip_adduction_deg),
        f(p.hip_rotation_deg),
        f(p.knee_flexion_deg),
        f(p.ankle_dorsiflexion_deg),
        f(p.subtalar_inversion_deg)
    );
    let v = &ic.velocity;
    let pelvis = v.pelvis_m_s.map_or(String::new(), |p| format!("pelvis_m_s = [{:.4}, {:.4}, {:.4}], ", p[0], p[1], p[2]));
    let _ = writeln!(
        s,
        "velocity = {{ {pelvis}hip_flexion_deg_s = {}, hip_adduction_deg_s = {}, hip_rotation_deg_s = {}, knee_flexion_deg_s = {}, ankle_dorsiflexion_deg_s = {}, subtalar_inversion_deg_s = {} }}",
        f(v.hip_flexion_deg_s),
        f(v.hip_adduction_deg_s),
        f(v.hip_rotation_deg_s),
        f(v.knee_flexion_deg_s),
        f(v.ankle_dorsiflexion_deg_s),
        f(v.subtalar_inversion_deg_s)
    );
    let pl = &ic.pelvis;
    if [pl.somersault_deg, pl.tilt_deg, pl.twist_deg, pl.clearance_mm].iter().any(Option::is_some) || pl.angular_velocity_deg_s.is_some() {
        let mut fields = Vec::new();
        for (name, v) in [("somersault_deg", pl.somersault_deg), ("tilt_deg", pl.tilt_deg), ("twist_deg", pl.twist_deg)] {
            if let Some(v) = v {
                fields.push(format!("{name} = {v:.4}"));
            }
        }
        if let Some(w) = pl.angular_velocity_deg_s {
            fields.push(format!("angular_velocity_deg_s = [{:.4}, {:.4}, {:.4}]", w[0], w[1], w[2]));
        }
        if let Some(c) = pl.clearance_mm {
            fields.push(format!("clearance_mm = {c}"));
        }
        let _ = writeln!(s, "pelvis = {{ {} }}", fields.join(", "));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_and_slope_of_a_line_and_at_the_edges() {
        let t: Vec<f64> = (0..10).map(|k| k as f64 * 0.005).collect();
        let v: Vec<f64> = t.iter().map(|x| 2.0 + 30.0 * x).collect();
        let (val, slope) = value_and_slope(&t, &v, 0.0212).unwrap();
        assert!((val - (2.0 + 30.0 * 0.0212)).abs() < 1e-12 && (slope - 30.0).abs() < 1e-9);
        assert!(value_and_slope(&t, &v, 0.004).is_none(), "needs two frames before");
        assert!(value_and_slope(&t, &v, 0.044).is_none(), "needs two frames after");
        let mut gap = v.clone();
        gap[4] = f64::NAN;
        assert!(value_and_slope(&t, &gap, 0.021).is_none());
    }
}
