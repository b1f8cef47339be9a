//! `stance-acl`: ACL bundle strain and force, knee loads in the tibial
//! frame, anterior shear and injury thresholds.
//!
//! * [`law`] — Xu et al. 2024's strain-rate-dependent ligament law (eq. 13) in
//!   closed form, and the two ways of turning stress into force;
//! * [`geometry`] — the Lenhart 2015 ACL fibres placed in the subject's
//!   thigh and shank, bundle lengths from the knee's relative pose;
//! * [`loads`] — external knee moments and anterior tibial shear from the
//!   inverse dynamics, with optional quadriceps and hamstring contributions,
//!   and McLean et al. 2008's injury thresholds;
//! * [`analyse`] — one trial: per-frame bundle strain, rate, stress, force
//!   and knee loads, and the peak values for the landing metrics.

pub mod geometry;
pub mod law;
pub mod loads;

use nalgebra::Vector3;
use serde::Serialize;
use stance_kinematics::jcs::Side;
use stance_kinematics::model::LimbFrames;

pub use geometry::Translation;
use geometry::{BundleId, Fibre, KneePose, bundle_lengths};
use law::{BundleParameters, Law, Scaling};
use loads::{InjuryCheck, KneeLoads, Thresholds, injury_check};

/// Where a bundle's rest length comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "rest_length", rename_all = "snake_case")]
pub enum RestLength {
    /// Its mean length over the static trial.
    Static,
    /// Given lengths (m), e.g. Xu et al. 2024's 30 and 23.36 mm.
    Given { am_m: f64, pl_m: f64 },
}

#[derive(Debug, Clone, Serialize)]
pub struct Options {
    pub law: Law,
    pub scaling: Scaling,
    pub translation: Translation,
    pub rest_length: RestLength,
    #[serde(skip)]
    pub bundles: [BundleParameters; 2],
}

impl Default for Options {
    fn default() -> Self {
        Options {
            law: Law::default(),
            scaling: Scaling::MaxIsometricAtReferenceStrain { reference_strain: 0.15, reference_strain_rate_per_s: 0.0 },
            translation: Translation::None,
            rest_length: RestLength::Static,
            bundles: [law::ANTEROMEDIAL, law::POSTEROLATERAL],
        }
    }
}

/// One bundle in one frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BundleState {
    pub length_m: f64,
    pub strain: f64,
    pub strain_rate_per_s: f64,
    pub stress_pa: f64,
    pub force_n: f64,
}

/// The knee's relative pose in each frame (see [`Translation`]).
pub fn knee_poses(frames: &[Option<LimbFrames>], translation: Translation) -> Vec<Option<KneePose>> {
    frames
        .iter()
        .map(|l| {
            let l = l.as_ref()?;
            let rt = l.thigh.axes;
            let rotation = rt.transpose() * l.shank.axes;
            let translation = match translation {
                Translation::None => Vector3::zeros(),
                Translation::Measured => rt.transpose() * (l.tibial_knee_centre - l.knee_centre),
            };
            Some(KneePose { rotation, translation })
        })
        .collect()
}

/// The subject's femur length over Lenhart's, from the static trial's
/// frames (mean hip-to-knee-centre distance).
pub fn femur_scale(static_frames: &[Option<LimbFrames>]) -> Option<f64> {
    let d: Vec<f64> = static_frames.iter().flatten().map(|l| (l.hip_centre - l.knee_centre).norm()).collect();
    (!d.is_empty()).then(|| d.iter().sum::<f64>() / d.len() as f64 / geometry::LENHART_FEMUR_LENGTH_M)
}

/// Mean bundle lengths over a set of poses (the static trial).
pub fn mean_lengths(fibres: &[Fibre], poses: &[Option<KneePose>], side: Side, scale: f64) -> Option<[f64; 2]> {
    let ls: Vec<[f64; 2]> = poses.iter().flatten().map(|p| bundle_lengths(fibres, p, side, scale)).collect();
    if ls.is_empty() {
        return None;
    }
    let n = ls.len() as f64;
    Some([ls.iter().map(|l| l[0]).sum::<f64>() / n, ls.iter().map(|l| l[1]).sum::<f64>() / n])
}

/// Per-frame states of both bundles: lengths from the poses, strain against
/// the rest lengths, strain rate by central differences of the strain (the
/// kinematics are already low-pass filtered), stress and force by the law.
pub fn bundle_states(
    fibres: &[Fibre],
    poses: &[Option<KneePose>],
    side: Side,
    scale: f64,
    rest_m: [f64; 2],
    rate_hz: f64,
    opts: &Options,
) -> Vec<Option<[BundleState; 2]>> {
    let lengths: Vec<Option<[f64; 2]>> = poses.iter().map(|p| p.map(|p| bundle_lengths(fibres, &p, side, scale))).collect();
    let strain = |k: usize, b: usize| lengths.get(k).copied().flatten().map(|l| (l[b] - rest_m[b]) / rest_m[b]);
    (0..lengths.len())
        .map(|k| {
            let l = lengths[k]?;
            if k == 0 {
                return None;
            }
            let mut out = [BundleState::default(); 2];
            for b in [BundleId::Anteromedial as usize, BundleId::Posterolateral as usize] {
                let e = strain(k, b)?;
                let rate = (strain(k + 1, b)? - strain(k - 1, b)?) * rate_hz / 2.0;
                let force = law::force(&opts.law, &opts.bundles[b], &opts.scaling, e, rate);
                out[b] = BundleState {
                    length_m: l[b],
                    strain: e,
                    strain_rate_per_s: rate,
                    stress_pa: force / opts.bundles[b].area_m2,
                    force_n: force,
                };
            }
            Some(out)
        })
        .collect()
}

/// One landing's ACL summary (the `acl_metrics` row): peak force and
/// strains over the landing phase, peak loads and the injury flags over
/// the injury window from initial contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AclPeaks {
    pub paf_n: f64,
    pub paf_n_kg: f64,
    pub peak_acl_strain: f64,
    pub peak_am_strain: f64,
    pub peak_pl_strain: f64,
    pub injury: InjuryCheck,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PeakError {
    #[error("no frame of the landing phase ({start_s:.3}–{end_s:.3} s) has the knee's pose")]
    NoPose { start_s: f64, end_s: f64 },
    #[error("no knee loads in the {window_ms} ms after initial contact")]
    NoLoads { window_ms: f64 },
}

/// The peaks of one landing from the per-frame bundle states and knee loads
/// (frames at `time`), its landing phase [initial contact, end] and the
/// body mass.
pub fn landing_peaks(
    time: &[f64],
    states: &[Option<[BundleState; 2]>],
    loads: &[Option<KneeLoads>],
    phase: (f64, f64),
    mass_kg: f64,
    thresholds: &Thresholds,
) -> Result<AclPeaks, PeakError> {
    let (ic, end) = phase;
    let in_landing: Vec<[BundleState; 2]> =
        time.iter().zip(states).filter(|(t, _)| **t >= ic - 1e-9 && **t <= end + 1e-9).filter_map(|(_, s)| *s).collect();
    if in_landing.is_empty() {
        return Err(PeakError::NoPose { start_s: ic, end_s: end });
    }
    let peak = |f: &dyn Fn(&[BundleState; 2]) -> f64| in_landing.iter().map(f).fold(f64::MIN, f64::max);
    let paf = peak(&|s| s[0].force_n + s[1].force_n);
    let (am, pl) = (peak(&|s| s[0].strain), peak(&|s| s[1].strain));
    let injury = injury_check(time, loads, ic, thresholds).ok_or(PeakError::NoLoads { window_ms: thresholds.window_s * 1e3 })?;
    Ok(AclPeaks { paf_n: paf, paf_n_kg: paf / mass_kg, peak_acl_strain: am.max(pl), peak_am_strain: am, peak_pl_strain: pl, injury })
}

#[cfg(test)]
mod peak_tests {
    use super::*;

    #[test]
    fn peaks_over_the_phase_and_the_window() {
        let time: Vec<f64> = (0..50).map(|k| k as f64 * 0.01).collect();
        let state = |force: f64, strain: f64| {
            [
                BundleState { force_n: force, strain, ..Default::default() },
                BundleState { force_n: 0.5 * force, strain: 0.5 * strain, ..Default::default() },
            ]
        };
        // Force peaks at 0.3 s (inside the phase 0.1–0.35 s) and higher at 0.45 s (outside it).
        let states: Vec<Option<[BundleState; 2]>> = time
            .iter()
            .map(|t| {
                Some(if (*t - 0.3).abs() < 1e-9 {
                    state(100.0, 0.04)
                } else if (*t - 0.45).abs() < 1e-9 {
                    state(900.0, 0.09)
                } else {
                    state(10.0, 0.01)
                })
            })
            .collect();
        let loads: Vec<Option<KneeLoads>> =
            time.iter().map(|t| Some(KneeLoads { anterior_shear_n: 100.0 * t, valgus_moment_nm: 130.0, ..Default::default() })).collect();
        let p = landing_peaks(&time, &states, &loads, (0.1, 0.35), 80.0, &Thresholds::default()).unwrap();
        assert_eq!((p.paf_n, p.paf_n_kg, p.peak_am_strain, p.peak_pl_strain, p.peak_acl_strain), (150.0, 150.0 / 80.0, 0.04, 0.02, 0.04));
        assert!(p.injury.valgus_injury && !p.injury.anterior_shear_injury);
        assert!((p.injury.peak_anterior_shear_n - 20.0).abs() < 1e-9, "window 0.1–0.2 s");
        assert_eq!(
            landing_peaks(&time, &vec![None; 50], &loads, (0.1, 0.35), 80.0, &Thresholds::default()),
            Err(PeakError::NoPose { start_s: 0.1, end_s: 0.35 })
        );
        assert_eq!(
            landing_peaks(&time, &states, &vec![None; 50], (0.1, 0.35), 80.0, &Thresholds::default()),
            Err(PeakError::NoLoads { window_ms: 100.0 })
        );
    }
}
