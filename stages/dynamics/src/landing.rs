//! Landing events and the outcome variables of Xu et al. 2024's Table.
//!
//! * Initial contact: the landing plate's first `Force On` event — the
//!   first analog sample where its **unfiltered** vertical force exceeds
//!   10 N for 10 ms, as `stance-import` detects it ([`force_on`]). Without
//!   an events table, [`initial_contact`] applies the same rule to the
//!   force it is given; on the 20 Hz-filtered force that lands several
//!   milliseconds early. Landing phase: from initial contact to the maximum
//!   knee flexion within the following second.
//! * Sagittal moments (internal, per kg), positive as the support moments:
//!   ankle plantarflexor = −M·Z_foot, knee extensor = +M·Z_shank, hip
//!   extensor = −M·Z_thigh (Z to the right on both sides).
//! * Ankle inversion moment (internal, per kg): +M·X_foot on the right,
//!   −M·X_foot on the left. Knee valgus moment: the external valgus moment,
//!   i.e. the internal adduction (varus) moment, +M·X_shank on the right and
//!   −M·X_shank on the left.
//! * Energy dissipation per joint: −∫ min(P_sagittal, 0) dt over the landing
//!   phase (trapezoidal), per kg and positive; TED = ankle + knee + hip;
//!   positive work likewise.

use arrow_array::Array;
use stance_kinematics::jcs::Side;

use crate::limb::{JointKinetics, LegKinetics};

/// The start of the first contact on `fz` that begins inside the recording:
/// the first sample of a run above `threshold_n` at least `min_samples`
/// long (`stance_filter::events`, the rule `stance-import` applies to the
/// unfiltered force).
pub fn initial_contact(fz: &[f64], time: &[f64], threshold_n: f64, min_samples: usize) -> Option<f64> {
    stance_filter::events::threshold_crossings(fz, threshold_n, min_samples).into_iter().find(|c| c.on > 0).map(|c| time[c.on])
}

/// The first `Force On` event of plate `plate` (1-based) in a trial's
/// `events` table: stance-import's contact on the unfiltered force (source
/// `force`, context `Plate N`). `None` when the plate has none.
pub fn force_on(events: &stance_table::Table, plate: i64) -> Result<Option<f64>, stance_table::TableError> {
    let (label, context, source, time) = (events.str("label")?, events.str("context")?, events.str("source")?, events.f64("time_s")?);
    let context_want = format!("Plate {plate}");
    Ok((0..events.num_rows())
        .filter(|&r| label.value(r) == "Force On" && source.value(r) == "force" && context.value(r) == context_want)
        .filter(|&r| time.is_valid(r))
        .map(|r| time.value(r))
        .min_by(f64::total_cmp))
}

/// Samples of the rise from `Force On` that [`contact_onset`] fits.
pub const ONSET_FIT_SAMPLES: usize = 3;
/// The longest time [`contact_onset`] puts the onset before `Force On` (s).
pub const ONSET_MAX_LEAD_S: f64 = 0.005;

/// When the foot touched the plate, before `Force On` (`force_on_s`, where
/// the force passed its threshold): the rise of a Hertzian contact,
/// F ∝ (t − t₀)^1.5, fitted through the first [`ONSET_FIT_SAMPLES`]
/// samples from `Force On` as a line in F^(2/3) and extrapolated to zero,
/// then one plate sample earlier, so that the estimate errs into the flight
/// (where a fit of the flight holds) rather than into the impact (where a
/// sidestep's joint rates change by hundreds of degrees per second within
/// two milliseconds; the fitted zero lies after the contact, as each
/// sample is the mean over its interval and the contact elements engage
/// one after another). `tests/calibrate.rs` holds it between 1.5 ms before
/// and 0.5 ms after the simulated contact of synthetic drop landings. At most
/// [`ONSET_MAX_LEAD_S`] before `Force On` and never after it; where the
/// rise cannot be fitted (too few samples, a force that does not grow),
/// `Force On` itself.
pub fn contact_onset(time: &[f64], fz: &[f64], force_on_s: f64) -> f64 {
    let n = time.len().min(fz.len());
    let Some(k0) = time[..n].iter().position(|&t| t >= force_on_s - 1e-9) else {
        return force_on_s;
    };
    if k0 == 0 || k0 + ONSET_FIT_SAMPLES > n {
        return force_on_s;
    }
    // A gap (NaN) in the rise or the clock is no rise to fit.
    if (k0 - 1..k0 + ONSET_FIT_SAMPLES).any(|k| !time[k].is_finite()) || (k0..k0 + ONSET_FIT_SAMPLES).any(|k| !fz[k].is_finite()) {
        return force_on_s;
    }
    let pts: Vec<(f64, f64)> = (k0..k0 + ONSET_FIT_SAMPLES).map(|k| (time[k] - force_on_s, fz[k].max(0.0).powf(2.0 / 3.0))).collect();
    let m = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / m, pts.iter().map(|p| p.1).sum::<f64>() / m);
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if !(sxx > 0.0 && sxy > 0.0) {
        return force_on_s;
    }
    let zero = force_on_s + mx - my * sxx / sxy;
    let sample = time[k0] - time[k0 - 1];
    (zero - sample).clamp(force_on_s - ONSET_MAX_LEAD_S, force_on_s)
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandingMetrics {
    pub ic_time_s: f64,
    pub landing_end_time_s: f64,
    pub aica_deg: f64,
    pub arom_deg: f64,
    pub pvgrf_n_kg: f64,
    pub ted_j_kg: f64,
    pub ankle_energy_j_kg: f64,
    pub knee_energy_j_kg: f64,
    pub hip_energy_j_kg: f64,
    pub positive_work_j_kg: f64,
    pub peak_ankle_sagittal_moment_nm_kg: f64,
    pub peak_knee_sagittal_moment_nm_kg: f64,
    pub peak_hip_sagittal_moment_nm_kg: f64,
    pub paia_deg: f64,
    pub paim_nm_kg: f64,
    pub peak_knee_valgus_moment_nm_kg: f64,
    pub peak_knee_flexion_deg: f64,
}

pub fn ankle_plantarflexor(j: &JointKinetics) -> f64 {
    -j.moment_distal.z
}
pub fn knee_extensor(j: &JointKinetics) -> f64 {
    j.moment_distal.z
}
pub fn hip_extensor(j: &JointKinetics) -> f64 {
    -j.moment_distal.z
}
fn mirror(side: Side) -> f64 {
    if side == Side::Right { 1.0 } else { -1.0 }
}
pub fn ankle_inversion_moment(j: &JointKinetics, side: Side) -> f64 {
    mirror(side) * j.moment_distal.x
}
pub fn knee_valgus_moment(j: &JointKinetics, side: Side) -> f64 {
    mirror(side) * j.moment_distal.x
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LandingError {
    #[error("initial contact at {0} s lies outside the tracked frames")]
    Outside(f64),
    #[error("the landing phase has no frame with both kinematics and kinetics")]
    Empty,
}

/// The metrics of one landing. `frame_time` are the video frame times;
/// `angles` are hip, knee, ankle × [sagittal, frontal, transverse] degrees;
/// `vgrf` is the landing plate's vertical force at the frame times.
#[allow(clippy::too_many_arguments)]
pub fn landing_metrics(
    side: Side,
    frame_time: &[f64],
    angles: &[Option<[[f64; 3]; 3]>],
    kinetics: &[Option<LegKinetics>],
    vgrf: &[f64],
    ic_time_s: f64,
    body_mass_kg: f64,
) -> Result<LandingMetrics, LandingError> {
    let ic = frame_time.iter().position(|t| *t >= ic_time_s).ok_or(LandingError::Outside(ic_time_s))?;
    let horizon = frame_time[ic] + 1.0;
    // Landing end: maximum knee flexion within a second of contact.
    let end = (ic..frame_time.len())
        .take_while(|&f| frame_time[f] <= horizon)
        .filter_map(|f| angles[f].map(|a| (f, a[1][0])))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(f, _)| f)
        .ok_or(LandingError::Empty)?;
    let phase = ic..=end;
    let ang = |f: usize, j: usize, k: usize| angles[f].map(|a| a[j][k]);
    let over = |g: &dyn Fn(usize) -> Option<f64>| -> Vec<f64> { phase.clone().filter_map(g).collect() };
    let max = |v: Vec<f64>| v.into_iter().fold(f64::NAN, f64::max);
    let min = |v: Vec<f64>| v.into_iter().fold(f64::NAN, f64::min);
    let ankle_sag = over(&|f| ang(f, 2, 0));
    let energy = |p: &dyn Fn(&LegKinetics) -> f64, negative: bool| -> f64 {
        let h: Vec<(f64, f64)> = phase
            .clone()
            .filter_map(|f| kinetics[f].map(|k| (frame_time[f], p(&k))))
            .map(|(t, v)| (t, if negative { v.min(0.0) } else { v.max(0.0) }))
            .collect();
        h.windows(2).map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0)).sum::<f64>().abs() / body_mass_kg
    };
    let kin = |g: &dyn Fn(&LegKinetics) -> f64| -> Vec<f64> { phase.clone().filter_map(|f| kinetics[f].map(|k| g(&k))).collect() };
    if kin(&|_| 0.0).is_empty() {
        return Err(LandingError::Empty);
    }
    let (ea, ek, eh) =
        (energy(&|k| k.ankle.sagittal_power, true), energy(&|k| k.knee.sagittal_power, true), energy(&|k| k.hip.sagittal_power, true));
    let positive =
        energy(&|k| k.ankle.sagittal_power, false) + energy(&|k| k.knee.sagittal_power, false) + energy(&|k| k.hip.sagittal_power, false);
    Ok(LandingMetrics {
        ic_time_s,
        landing_end_time_s: frame_time[end],
        aica_deg: -ang(ic, 2, 0).unwrap_or(f64::NAN),
        arom_deg: max(ankle_sag.clone()) - min(ankle_sag),
        pvgrf_n_kg: max(phase.clone().map(|f| vgrf[f]).collect()) / body_mass_kg,
        ted_j_kg: ea + ek + eh,
        ankle_energy_j_kg: ea,
        knee_energy_j_kg: ek,
        hip_energy_j_kg: eh,
        positive_work_j_kg: positive,
        peak_ankle_sagittal_moment_nm_kg: max(kin(&|k| ankle_plantarflexor(&k.ankle))) / body_mass_kg,
        peak_knee_sagittal_moment_nm_kg: max(kin(&|k| knee_extensor(&k.knee))) / body_mass_kg,
        peak_hip_sagittal_moment_nm_kg: max(kin(&|k| hip_extensor(&k.hip))) / body_mass_kg,
        paia_deg: max(over(&|f| ang(f, 2, 1))),
        paim_nm_kg: max(kin(&|k| ankle_inversion_moment(&k.ankle, side))) / body_mass_kg,
        peak_knee_valgus_moment_nm_kg: max(kin(&|k| knee_valgus_moment(&k.knee, side))) / body_mass_kg,
        peak_knee_flexion_deg: max(over(&|f| ang(f, 1, 0))),
    })
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MassError {
    #[error("initial contact after the last frame")]
    ContactAfterEnd,
    #[error("the pelvis is not tracked after contact")]
    Untracked,
    #[error("no pelvis velocity at {0}")]
    Velocity(&'static str),
    #[error("the landing gives no usable impulse (∫Fz dt = {impulse_n_s:.1} N·s, g·T + Δv = {denominator_m_s:.3} m/s)")]
    NoImpulse { impulse_n_s: f64, denominator_m_s: f64 },
}

/// Impulse–momentum body mass: from initial contact to the pelvis's lowest
/// point within 0.6 s, m = ∫ΣFz dt / (g·T + v_end − v_ic), the pelvis
/// centre's vertical velocity (central differences) standing in for the
/// centre of mass's; ΣFz over every plate's samples `(time, fz)` inside
/// that window (trapezoidal). An estimate (a few % on real data).
pub fn impulse_mass(pelvis_z: &[Option<f64>], frame_time: &[f64], plates: &[(&[f64], Vec<f64>)], ic: f64) -> Result<f64, MassError> {
    let z = pelvis_z;
    let f_ic = frame_time.iter().position(|t| *t >= ic).ok_or(MassError::ContactAfterEnd)?;
    let last = frame_time.iter().position(|t| *t > ic + 0.6).unwrap_or(frame_time.len() - 1);
    let f_end = (f_ic..=last)
        .filter_map(|f| z[f].map(|v| (f, v)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(f, _)| f)
        .ok_or(MassError::Untracked)?;
    let h = frame_time[1] - frame_time[0];
    let velocity =
        |f: usize| -> Option<f64> { Some((z.get(f + 1).copied().flatten()? - z.get(f.checked_sub(1)?).copied().flatten()?) / (2.0 * h)) };
    let (v_ic, v_end) =
        (velocity(f_ic).ok_or(MassError::Velocity("contact"))?, velocity(f_end).ok_or(MassError::Velocity("the lowest point"))?);
    let (t0, t1) = (frame_time[f_ic], frame_time[f_end]);
    let mut impulse = 0.0;
    for (time, fz) in plates {
        for k in 1..time.len() {
            if time[k - 1] >= t0 && time[k] <= t1 {
                impulse += 0.5 * (fz[k - 1] + fz[k]) * (time[k] - time[k - 1]);
            }
        }
    }
    let denominator = 9.81 * (t1 - t0) + v_end - v_ic;
    if denominator.is_nan() || impulse.is_nan() || denominator <= 0.0 || impulse <= 0.0 {
        return Err(MassError::NoImpulse { impulse_n_s: impulse, denominator_m_s: denominator });
    }
    Ok(impulse / denominator)
}

/// What the body loses over the landing phase, per kg: potential and
/// kinetic energy of the pelvis centre (mid-ASIS, standing in for the
/// centre of mass) between initial contact and the end of the landing,
/// g·(z₀ − z₁) + ½·v₀², v₀ by central differences at contact (the body is
/// at rest at peak knee flexion). NaN where the pelvis is not tracked.
pub fn com_energy_loss(pelvis: &[Option<nalgebra::Vector3<f64>>], frame_time: &[f64], rate_hz: f64, ic: f64, end: f64) -> f64 {
    let at = |time: f64| frame_time.iter().position(|t| *t >= time).unwrap_or(frame_time.len() - 1);
    let (f0, f1) = (at(ic), at(end));
    match (f0.checked_sub(1).and_then(|a| pelvis[a]), pelvis.get(f0 + 1).copied().flatten(), pelvis[f0], pelvis[f1]) {
        (Some(before), Some(after), Some(p0), Some(p1)) => {
            let v = (after - before) * rate_hz / 2.0;
            9.81 * (p0.z - p1.z) + 0.5 * v.norm_squared()
        }
        _ => f64::NAN,
    }
}

#[cfg(test)]
mod energy_tests {
    use super::*;
    use nalgebra::Vector3;

    /// A body falling at 2 m/s onto a plate and stopped uniformly in 0.2 s:
    /// the plate's impulse gives back its mass, and the energy it loses is
    /// its kinetic energy at contact plus the potential energy of the drop.
    #[test]
    fn impulse_mass_and_energy_of_a_uniform_stop() {
        let (m, v0, stop, rate) = (70.0, 2.0, 0.2, 200.0);
        let frame_time: Vec<f64> = (0..200).map(|f| f as f64 / rate).collect();
        let ic = 0.2;
        let a = v0 / stop;
        let z = |t: f64| {
            if t <= ic {
                1.0 + v0 * (ic - t)
            } else if t <= ic + stop {
                1.0 - v0 * (t - ic) + 0.5 * a * (t - ic).powi(2)
            } else {
                1.0 - 0.5 * v0 * stop
            }
        };
        let pelvis: Vec<Option<Vector3<f64>>> = frame_time.iter().map(|&t| Some(Vector3::new(0.0, 0.0, z(t)))).collect();
        let plate_time: Vec<f64> = (0..1000).map(|k| k as f64 / 1000.0).collect();
        let fz: Vec<f64> = plate_time
            .iter()
            .map(|&t| {
                if t >= ic && t <= ic + stop {
                    m * (9.81 + a)
                } else if t > ic + stop {
                    m * 9.81
                } else {
                    0.0
                }
            })
            .collect();
        let pz: Vec<Option<f64>> = pelvis.iter().map(|p| p.map(|p| p.z)).collect();
        let mass = impulse_mass(&pz, &frame_time, &[(&plate_time, fz)], ic).unwrap();
        assert!((mass - m).abs() < 0.02 * m, "{mass}");
        let loss = com_energy_loss(&pelvis, &frame_time, rate, ic, ic + stop);
        let expected = 9.81 * 0.5 * v0 * stop + 0.5 * v0 * v0;
        assert!((loss - expected).abs() < 0.01 * expected, "{loss} vs {expected}");
        assert!(matches!(impulse_mass(&pz, &frame_time, &[], ic), Err(MassError::NoImpulse { impulse_n_s, .. }) if impulse_n_s == 0.0));
    }
}

#[cfg(test)]
mod onset_tests {
    use super::*;

    #[test]
    fn the_contact_onset_is_found_before_force_on() {
        // A Hertzian rise from t0 = 0.1273 s, F = 1e6·(t − t0)^1.5 N,
        // sampled at 1 kHz, each sample the mean over the millisecond before
        // it (as a simulated plate records it); Force On where it passes 10 N.
        let t0 = 0.1273;
        let f = |t: f64| if t > t0 { 1e6 * (t - t0).powf(1.5) } else { 0.0 };
        let time: Vec<f64> = (0..300).map(|k| k as f64 * 1e-3).collect();
        let fz: Vec<f64> = time.iter().map(|&t| (0..100).map(|i| f(t - 1e-3 + (i as f64 + 0.5) * 1e-5)).sum::<f64>() / 100.0).collect();
        let on = time[fz.iter().position(|&x| x > 10.0).unwrap()];
        let onset = contact_onset(&time, &fz, on);
        assert!(on - t0 > 1e-3, "Force On {on} only {} ms after contact", (on - t0) * 1e3);
        assert!(onset <= t0 + 1e-4 && onset >= t0 - 1.2e-3, "onset {onset} for contact at {t0} (Force On {on})");
        // A force that does not rise, or no samples after Force On: Force On.
        assert_eq!(contact_onset(&time, &[20.0; 300], on), on);
        assert_eq!(contact_onset(&time, &fz, 0.299), 0.299);
        // Never more than 5 ms before it: a force of 1 kN growing slowly
        // extrapolates to zero about 15 ms back.
        let slow: Vec<f64> = time.iter().map(|&t| if t >= on { 1000.0 + 1e5 * (t - on) } else { 0.0 }).collect();
        assert_eq!(contact_onset(&time, &slow, on), on - ONSET_MAX_LEAD_S);
        // A gap in the rise: Force On.
        let mut gap = fz.clone();
        gap[(on * 1e3).round() as usize + 1] = f64::NAN;
        assert_eq!(contact_onset(&time, &gap, on), on);
    }
}
