//! Subject-specific leg models from anthropometrics: the Gait2392 right leg
//! scaled to the subject, de Leva (1996)
//! segment masses and inertias, muscles scaled to their bones, contact
//! elements scaled to the foot, and McLean et al. 2008's wobbling masses.
//!
//! * **Lengths**: each segment is scaled by its own factor — the measured
//!   length (e.g. from a static trial: hip–knee, knee–ankle, heel–toe)
//!   over Gait2392's (0.3960 m, 0.4300 m, 0.2600 m), or, where no length is
//!   given, stature over Gait2392's 1.80 m. Joint origins, centres of mass
//!   and contact points of a segment scale with it (the pelvis with the
//!   thigh's factor).
//! * **Masses and inertias**: thigh, shank and foot masses are de Leva's
//!   fractions of body mass for the sex; inertias are m·(r·L)² with de
//!   Leva's radii of gyration and the scaled segment length, about the
//!   segment's long axis (Y for thigh and shank, X for the foot), the
//!   medio-lateral axis (Z) and the axis perpendicular to both
//!   ([`stance_kinematics::inertia::principal_moments`]).
//!   Thigh and shank centres of mass lie at de Leva's fraction of the
//!   hip → knee and knee → ankle lines (Gait2392's lie 1–2 % off them);
//!   the foot keeps Gait2392's, calcaneus and toes lumped.
//!   The talus keeps a nominal 0.1 kg scaled by mass (Gait2392's), taken off
//!   the foot. The pelvis body carries the rest of the body (head, arms,
//!   trunk and the other leg): body mass − the right leg.
//! * **Wobbling masses** (McLean et al. 2008): 90 % of that pelvis mass on the pelvis;
//!   on the thigh, by the same rule, 90 % of the thigh (McLean et al. 2008 give no
//!   share for the thigh: an assumption); 15 Hz, 30 s⁻¹.
//! * **Muscles**: optimal fibre and tendon slack lengths and the path
//!   polynomials (lengths and moment arms) scale with the bone closest to
//!   the muscle — the thigh's factor for muscles crossing only the hip, the
//!   mean of thigh and shank for those crossing the knee, the shank's for
//!   muscles crossing only the ankle.

use stance_kinematics::inertia::{Segment, Sex, de_leva, principal_moments};

use crate::leg::{LegSimulation, Posture, add_soft_tissue, joints, stance_from};
use stance_body::model::{Model, ModelError};
use stance_body::muscles::{Muscle, Stimulation, gait2392_muscles};
use stance_body::spatial::M3;
use stance_body::system::ContactPoint;
use stance_body::wobbling::Wobble;

/// Gait2392's segment lengths (hip–knee, knee–ankle, heel–toe) and stature.
pub const GAIT2392_THIGH_M: f64 = 0.3960;
pub const GAIT2392_SHANK_M: f64 = 0.4300;
pub const GAIT2392_FOOT_M: f64 = 0.2600;
pub const GAIT2392_STATURE_M: f64 = 1.80;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anthropometrics {
    pub sex: Sex,
    pub mass_kg: f64,
    pub height_m: f64,
    /// Measured segment lengths (m), where known.
    pub thigh_m: Option<f64>,
    pub shank_m: Option<f64>,
    pub foot_m: Option<f64>,
}

/// The scale factors applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scales {
    pub thigh: f64,
    pub shank: f64,
    pub foot: f64,
}

pub struct SubjectLeg {
    pub model: Model,
    pub contacts: Vec<ContactPoint>,
    pub wobbles: Vec<Wobble>,
    pub muscles: Vec<Muscle>,
    pub scales: Scales,
}

fn check(a: &Anthropometrics) -> Result<(), ModelError> {
    let bad = |m: String| Err(ModelError::Structure(m));
    if !(30.0..=250.0).contains(&a.mass_kg) {
        return bad(format!("body mass {} kg: expected 30–250 kg (pounds must be converted)", a.mass_kg));
    }
    if !(1.0..=2.5).contains(&a.height_m) {
        return bad(format!("height {} m: expected 1.0–2.5 m (centimetres must be converted)", a.height_m));
    }
    for (name, v, lo, hi) in [("thigh", a.thigh_m, 0.2, 0.7), ("shank", a.shank_m, 0.2, 0.7), ("foot", a.foot_m, 0.1, 0.4)] {
        if let Some(l) = v
            && !(lo..=hi).contains(&l)
        {
            return bad(format!("{name} length {l} m: expected {lo}–{hi} m"));
        }
    }
    Ok(())
}

/// Build the subject's leg, with McLean et al. 2008's wobbling masses.
pub fn subject_leg(a: &Anthropometrics) -> Result<SubjectLeg, ModelError> {
    subject_leg_with(a, true)
}

/// McLean et al. 2008's wobbling masses: their share of the pelvis's (and,
/// by the same rule, the thigh's) mass, natural frequency and damping rate.
pub const WOBBLE_SHARE: f64 = 0.9;
pub const WOBBLE_FREQUENCY_HZ: f64 = 15.0;
pub const WOBBLE_DAMPING_PER_S: f64 = 30.0;

/// The wobbling masses of a subject's leg: their share of the pelvis's and
/// thigh's mass (0: none, every segment rigid), natural frequency (Hz) and
/// damping rate (s⁻¹).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoftTissue {
    pub share: f64,
    pub natural_frequency_hz: f64,
    pub damping_rate: f64,
}

/// Build the subject's leg; `wobbling = false` leaves out the wobbling
/// masses, every segment rigid with its whole de Leva mass and inertia.
pub fn subject_leg_with(a: &Anthropometrics, wobbling: bool) -> Result<SubjectLeg, ModelError> {
    let share = if wobbling { WOBBLE_SHARE } else { 0.0 };
    subject_leg_soft(a, &SoftTissue { share, natural_frequency_hz: WOBBLE_FREQUENCY_HZ, damping_rate: WOBBLE_DAMPING_PER_S })
}

/// The leg's segment parameters moved within their anthropometric
/// uncertainty (a diagnosis's `segment_inertia`): the thigh's, shank's and
/// foot's masses and moments of inertia × `mass_scale` (the rest of the
/// body keeps the total), the thigh's and shank's centres of mass moved
/// `com_shift` of the joint-to-joint length distally. The default (1, 0)
/// is de Leva's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentAdjustment {
    pub mass_scale: f64,
    pub com_shift: f64,
}

impl Default for SegmentAdjustment {
    fn default() -> Self {
        SegmentAdjustment { mass_scale: 1.0, com_shift: 0.0 }
    }
}

/// Build the subject's leg with these wobbling masses (share 0: none).
pub fn subject_leg_soft(a: &Anthropometrics, tissue: &SoftTissue) -> Result<SubjectLeg, ModelError> {
    subject_leg_adjusted(a, tissue, &SegmentAdjustment::default())
}

/// Build the subject's leg with these wobbling masses and segment
/// parameters.
pub fn subject_leg_adjusted(a: &Anthropometrics, tissue: &SoftTissue, adjust: &SegmentAdjustment) -> Result<SubjectLeg, ModelError> {
    check(a)?;
    let by_height = a.height_m / GAIT2392_STATURE_M;
    let scales = Scales {
        thigh: a.thigh_m.map_or(by_height, |l| l / GAIT2392_THIGH_M),
        shank: a.shank_m.map_or(by_height, |l| l / GAIT2392_SHANK_M),
        foot: a.foot_m.map_or(by_height, |l| l / GAIT2392_FOOT_M),
    };
    // Rigid model, scaled.
    let mut rigid = crate::leg::rigid_model();
    let j = joints(&rigid);
    let seg_scale = |i: usize| -> f64 {
        if i == j.pelvis || i == j.hip[0] || i == j.hip[1] || i == j.hip[2] {
            scales.thigh
        } else if i == j.knee {
            scales.shank
        } else {
            scales.foot
        }
    };
    // A joint's origin lies in its parent's segment: scale by the parent's.
    for i in 0..rigid.joints.len() {
        let parent_scale = rigid.joints[i].parent.map_or(1.0, seg_scale);
        rigid.joints[i].placement.pos *= parent_scale;
        rigid.inertias[i].com *= seg_scale(i);
    }
    let lengths = [
        (j.hip[2], Segment::Thigh, GAIT2392_THIGH_M * scales.thigh),
        (j.knee, Segment::Shank, GAIT2392_SHANK_M * scales.shank),
        (j.subtalar, Segment::Foot, GAIT2392_FOOT_M * scales.foot),
    ];
    let mut leg_mass = 0.0;
    let talus_mass = 0.1 * a.mass_kg / 75.0;
    for (body, segment, length) in lengths {
        let p = de_leva(a.sex, segment);
        let mut m = p.mass_fraction * a.mass_kg * adjust.mass_scale;
        leg_mass += m;
        if segment == Segment::Foot {
            m -= talus_mass;
        }
        // Gait2392's body axes are the ISB segment axes (X anterior, Y up,
        // Z right): the thigh and shank are long along Y, the foot along X.
        rigid.inertias[body].mass = m;
        // The centre of mass at de Leva's fraction of the joint-to-joint
        // line, as inverse dynamics places it (thigh hip → knee, shank
        // knee → ankle); the foot keeps Gait2392's (calcaneus and toes).
        let distal = if body == j.hip[2] {
            Some(j.knee)
        } else if body == j.knee {
            Some(j.ankle)
        } else {
            None
        };
        if let Some(d) = distal {
            rigid.inertias[body].com = (p.com_fraction + adjust.com_shift) * rigid.joints[d].placement.pos;
        }
        rigid.inertias[body].rot_inertia = M3::from_diagonal(&principal_moments(p, segment, m, length));
    }
    rigid.inertias[j.ankle].mass = talus_mass;
    rigid.inertias[j.ankle].rot_inertia = M3::identity() * (0.001 * a.mass_kg / 75.0 * scales.foot.powi(2));
    let pelvis_mass = a.mass_kg - leg_mass;
    let gait_pelvis = rigid.inertias[j.pelvis];
    // The pelvis body stands for the rest of the body: Gait2392's pelvis
    // inertia scaled by mass and size.
    rigid.inertias[j.pelvis].mass = pelvis_mass;
    let wob = crate::leg::WobbleSpec {
        pelvis_mass_kg: tissue.share * rigid.inertias[j.pelvis].mass,
        thigh_mass_kg: tissue.share * rigid.inertias[j.hip[2]].mass,
        natural_frequency_hz: tissue.natural_frequency_hz,
        damping_rate: tissue.damping_rate,
    };
    rigid.inertias[j.pelvis].mass = pelvis_mass - wob.pelvis_mass_kg;
    rigid.inertias[j.pelvis].rot_inertia =
        gait_pelvis.rot_inertia * (rigid.inertias[j.pelvis].mass / gait_pelvis.mass * scales.thigh.powi(2));
    // The thigh's rigid part keeps its share of the de Leva inertia.
    let thigh = &mut rigid.inertias[j.hip[2]];
    let rigid_share = (thigh.mass - wob.thigh_mass_kg) / thigh.mass;
    thigh.mass -= wob.thigh_mass_kg;
    thigh.rot_inertia *= rigid_share;
    let (model, contacts, wobbles) = add_soft_tissue(rigid, &wob)?;
    let contacts = contacts.into_iter().map(|c| ContactPoint { point: c.point * scales.foot, ..c }).collect();
    let muscles = gait2392_muscles()
        .into_iter()
        .map(|m| {
            let crosses = |i: usize| m.path.coords.contains(&i);
            let s = if crosses(3) {
                0.5 * (scales.thigh + scales.shank)
            } else if crosses(4) || crosses(5) {
                scales.shank
            } else {
                scales.thigh
            };
            m.scaled(s)
        })
        .collect();
    Ok(SubjectLeg { model, contacts, wobbles, muscles, scales })
}

/// A stance simulation of a subject's leg ([`subject_leg`]) at a posture.
pub fn subject_stance(subject: SubjectLeg, posture: &Posture, stimulation: Stimulation) -> LegSimulation {
    stance_from(subject.model, subject.contacts, subject.wobbles, subject.muscles, posture, stimulation)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn man() -> Anthropometrics {
        Anthropometrics { sex: Sex::Male, mass_kg: 81.9, height_m: 1.847, thigh_m: None, shank_m: None, foot_m: None }
    }

    #[test]
    fn masses_add_up_and_lengths_scale() {
        let s = subject_leg(&man()).unwrap();
        assert!((s.model.total_mass() - 81.9).abs() < 1e-9, "{}", s.model.total_mass());
        let k = s.scales.thigh;
        assert!((k - 1.847 / 1.8).abs() < 1e-12);
        let j = joints(&s.model);
        let knee = s.model.joints[j.knee].placement.pos;
        assert!((knee.y + 0.396 * k).abs() < 1e-12);
        // de Leva's male thigh fraction of body mass, 90 % of it wobbling.
        let thigh_rigid = s.model.inertias[j.hip[2]].mass;
        assert!((thigh_rigid - 0.1 * de_leva(Sex::Male, Segment::Thigh).mass_fraction * 81.9).abs() < 1e-9);
        assert_eq!(s.contacts.len(), 91);
    }

    #[test]
    fn measured_lengths_override_stature_and_scale_muscles() {
        let a = Anthropometrics { shank_m: Some(0.473), ..man() };
        let s = subject_leg(&a).unwrap();
        assert!((s.scales.shank - 1.1).abs() < 1e-12);
        let base = gait2392_muscles();
        let (sol, sol0) =
            (s.muscles.iter().find(|m| m.params.name == "soleus_r").unwrap(), base.iter().find(|m| m.params.name == "soleus_r").unwrap());
        let q = [0.0, 0.0, 0.0, 0.0, 0.1, 0.0];
        let ((l, g), (l0, g0)) = (sol.path.eval(&q), sol0.path.eval(&q));
        assert!((l / l0 - 1.1).abs() < 1e-12 && (g[4] / g0[4] - 1.1).abs() < 1e-12);
        assert!((sol.params.tendon_slack_length_m / sol0.params.tendon_slack_length_m - 1.1).abs() < 1e-12);
    }

    #[test]
    fn implausible_anthropometrics_are_named() {
        let e = subject_leg(&Anthropometrics { mass_kg: 180.0 * 2.2, ..man() }).err().unwrap().to_string();
        assert!(e.contains("pounds"), "{e}");
        let e = subject_leg(&Anthropometrics { height_m: 184.7, ..man() }).err().unwrap().to_string();
        assert!(e.contains("centimetres"), "{e}");
    }
}
