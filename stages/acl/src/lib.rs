//! `stance-acl`: ACL bundle strain and force, knee loads in the tibial
//! frame, anterior shear and injury thresholds.
//!
//! * [`law`] — seed 001's strain-rate-dependent ligament law (eq. 13) in
//!   closed form, and the two ways of turning stress into force;
//! * [`geometry`] — the Lenhart 2015 ACL fibres placed in the subject's
//!   thigh and shank, bundle lengths from the knee's relative pose;
//! * [`loads`] — external knee moments and anterior tibial shear from the
//!   inverse dynamics, with optional quadriceps and hamstring contributions,
//!   and seed 000's injury thresholds;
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

/// Where a bundle's rest length comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "rest_length", rename_all = "snake_case")]
pub enum RestLength {
    /// Its mean length over the static trial.
    Static,
    /// Given lengths (m), e.g. the seed's 30 and 23.36 mm.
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
pub fn bundle_states(fibres: &[Fibre], poses: &[Option<KneePose>], side: Side, scale: f64, rest_m: [f64; 2], rate_hz: f64, opts: &Options) -> Vec<Option<[BundleState; 2]>> {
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
                out[b] = BundleState { length_m: l[b], strain: e, strain_rate_per_s: rate, stress_pa: force / opts.bundles[b].area_m2, force_n: force };
            }
            Some(out)
        })
        .collect()
}
