//! Landing events and the outcome variables of seed `001_…`'s Table.
//!
//! * Initial contact: the first analog sample where the landing plate's
//!   vertical force exceeds 10 N. Landing phase: from initial contact to the
//!   maximum knee flexion within the following second.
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

use stance_kinematics::jcs::Side;

use crate::limb::{JointKinetics, LegKinetics};

/// First time the force exceeds the threshold.
pub fn initial_contact(fz: &[f64], time: &[f64], threshold_n: f64) -> Option<f64> {
    fz.iter().position(|f| *f > threshold_n).map(|i| time[i])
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
    let (ea, ek, eh) = (energy(&|k| k.ankle.sagittal_power, true), energy(&|k| k.knee.sagittal_power, true), energy(&|k| k.hip.sagittal_power, true));
    let positive = energy(&|k| k.ankle.sagittal_power, false) + energy(&|k| k.knee.sagittal_power, false) + energy(&|k| k.hip.sagittal_power, false);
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
