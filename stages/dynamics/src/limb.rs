//! One leg, frame by frame: segment states from the kinematics, the ground
//! reaction on the foot, and the Newton–Euler recursion up to the hip.
//!
//! Segment centres of mass lie on the line between the segment's endpoints
//! (thigh HJC→KJC, shank KJC→AJC, foot HEEL→TOE) at de Leva's fractions;
//! lengths, masses and inertias are the subject model's (the static
//! calibration's lengths, as Visual3D takes a model's segment properties
//! from its standing trial), so every trial of a subject has the same
//! segments. Joint loads are the
//! internal loads the proximal segment applies on the distal one, about the
//! joint centre; they are also given resolved in the distal segment's axes.

use nalgebra::{Matrix3, Vector3};
use stance_kinematics::model::LimbFrames;

use crate::derivatives::{acceleration, angular_velocity, central_difference};
use crate::newton_euler::{GRAVITY, Load, SegmentState, proximal_load, reversed};
use stance_kinematics::inertia::{Segment, scaled};
use stance_kinematics::subject::LegSegments;

/// The ground reaction on the foot in one frame (lab, SI), or none in swing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundLoad {
    pub force: Vector3<f64>,
    pub cop: Vector3<f64>,
    /// Free moment about lab Z.
    pub free_moment_z: f64,
}

/// A joint's load and power in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointKinetics {
    /// Internal load (proximal on distal), lab frame, about the joint centre.
    pub load: Load,
    /// The moment's components in the distal segment's axes (X, Y, Z).
    pub moment_distal: Vector3<f64>,
    /// The force's components in the distal segment's axes.
    pub force_distal: Vector3<f64>,
    /// Joint power M·(ω_distal − ω_proximal), W.
    pub power: f64,
    /// The part about the distal Z (flexion) axis, W.
    pub sagittal_power: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegKinetics {
    pub ankle: JointKinetics,
    pub knee: JointKinetics,
    pub hip: JointKinetics,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentGeometry {
    pub length_m: f64,
    pub mass_kg: f64,
    pub inertia_local: Matrix3<f64>,
    pub com_fraction: f64,
}

/// Centre-of-mass acceleration, angular velocity and angular acceleration.
type Motion = (Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// Segment masses, inertias and lengths of a leg from the subject model's
/// segment parameters and the body mass.
pub fn geometry(segments: &LegSegments, body_mass_kg: f64) -> [SegmentGeometry; 3] {
    let mut out = [SegmentGeometry { length_m: 0.0, mass_kg: 0.0, inertia_local: Matrix3::zeros(), com_fraction: 0.0 }; 3];
    for (k, segment) in [Segment::Thigh, Segment::Shank, Segment::Foot].into_iter().enumerate() {
        let p = segments.parameters[k];
        let (m, i) = scaled(p, segment, body_mass_kg, segments.lengths_m[k]);
        out[k] = SegmentGeometry { length_m: segments.lengths_m[k], mass_kg: m, inertia_local: i, com_fraction: p.com_fraction };
    }
    out
}

/// Inverse dynamics of one leg for every frame that has kinematics on both
/// sides of it (central differences) and, in stance, a ground reaction.
pub fn leg_kinetics(
    frames: &[Option<LimbFrames>],
    ground: &[Option<GroundLoad>],
    rate_hz: f64,
    body_mass_kg: f64,
    segments: &LegSegments,
) -> Vec<Option<LegKinetics>> {
    let h = 1.0 / rate_hz;
    let geo = geometry(segments, body_mass_kg);
    // Centres of mass and axes per segment (thigh, shank, foot), plus pelvis axes.
    let com = |k: usize, l: &LimbFrames| match k {
        0 => l.hip_centre + geo[0].com_fraction * (l.knee_centre - l.hip_centre),
        1 => l.knee_centre + geo[1].com_fraction * (l.ankle_centre - l.knee_centre),
        // de Leva's foot runs from the heel to the tip of the longest toe:
        // the centre of mass at its fraction of the foot's length (the
        // markers' heel → toe distance, or the measured foot length) along
        // the heel → toe marker direction.
        _ => l.heel + geo[2].com_fraction * geo[2].length_m * (l.toe - l.heel).normalize(),
    };
    let axes = |k: usize, l: &LimbFrames| match k {
        0 => l.thigh.axes,
        1 => l.shank.axes,
        2 => l.foot.axes,
        _ => l.pelvis.axes,
    };
    let mut states: Vec<Vec<Option<Motion>>> = Vec::new();
    for k in 0..3 {
        let c: Vec<Option<Vector3<f64>>> = frames.iter().map(|f| f.as_ref().map(|l| com(k, l))).collect();
        let r: Vec<Option<Matrix3<f64>>> = frames.iter().map(|f| f.as_ref().map(|l| axes(k, l))).collect();
        let a = acceleration(&c, h);
        let w = angular_velocity(&r, h);
        let al = central_difference(&w, h);
        states.push((0..frames.len()).map(|t| Some((a[t]?, w[t]?, al[t]?))).collect());
    }
    let pelvis_r: Vec<Option<Matrix3<f64>>> = frames.iter().map(|f| f.as_ref().map(|l| axes(3, l))).collect();
    let pelvis_w = angular_velocity(&pelvis_r, h);
    (0..frames.len())
        .map(|t| {
            let l = frames[t].as_ref()?;
            let seg = |k: usize| -> Option<SegmentState> {
                let (a, w, al) = states[k][t]?;
                Some(SegmentState {
                    mass: geo[k].mass_kg,
                    inertia_local: geo[k].inertia_local,
                    axes: axes(k, l),
                    com: com(k, l),
                    com_acceleration: a,
                    omega: w,
                    alpha: al,
                })
            };
            let (thigh, shank, foot) = (seg(0)?, seg(1)?, seg(2)?);
            let grf = match ground.get(t).copied().flatten() {
                Some(g) => Load { force: g.force, moment: Vector3::new(0.0, 0.0, g.free_moment_z), point: g.cop },
                None => Load { force: Vector3::zeros(), moment: Vector3::zeros(), point: l.heel },
            };
            let ankle = proximal_load(&foot, &grf, l.ankle_centre, GRAVITY);
            let knee = proximal_load(&shank, &reversed(&ankle), l.knee_centre, GRAVITY);
            let hip = proximal_load(&thigh, &reversed(&knee), l.hip_centre, GRAVITY);
            let joint = |load: Load, distal: &SegmentState, proximal_omega: Vector3<f64>| {
                let rt = distal.axes.transpose();
                let relative = distal.omega - proximal_omega;
                let z = distal.axes.column(2).into_owned();
                JointKinetics {
                    load,
                    moment_distal: rt * load.moment,
                    force_distal: rt * load.force,
                    power: load.moment.dot(&relative),
                    sagittal_power: load.moment.dot(&z) * relative.dot(&z),
                }
            };
            Some(LegKinetics {
                ankle: joint(ankle, &foot, shank.omega),
                knee: joint(knee, &shank, thigh.omega),
                hip: joint(hip, &thigh, pelvis_w[t]?),
            })
        })
        .collect()
}
