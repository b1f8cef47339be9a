//! Force plates and feet: the plates of a `forces` table, which foot is
//! over each loaded plate, and the ground reaction on the landing foot at
//! the video frames.
//!
//! A plate is assigned to a foot at the plate's peak vertical force: the
//! foot whose heel-to-toe midpoint is nearest (horizontally) the centre of
//! pressure — within 0.25 m, and not with both feet within 0.12 m (one
//! foot per plate). The landing plate is the loaded plate with the largest
//! peak. The ground reaction at a frame is the nearest analog sample's at
//! or after the frame's time (none where the plate carries less than the
//! contact threshold or has no centre of pressure).

use std::collections::BTreeMap;

use arrow_array::Array;
use nalgebra::Vector3;
use stance_kinematics::jcs::Side;
use stance_kinematics::model::LimbFrames;
use stance_table::Table;

use crate::limb::GroundLoad;

/// One plate's samples (lab frame).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plate {
    pub time: Vec<f64>,
    pub force: Vec<Vector3<f64>>,
    pub cop: Vec<Option<Vector3<f64>>>,
    pub tz: Vec<f64>,
}

/// The plates of a `forces` table, by plate number.
pub fn plates(t: &Table) -> Result<BTreeMap<i64, Plate>, stance_table::TableError> {
    let plate = t.i64("plate")?;
    let (time, fx, fy, fz) = (t.f64("time_s")?, t.f64("fx_n")?, t.f64("fy_n")?, t.f64("fz_n")?);
    let (cx, cy, cz, tz) = (t.f64("cop_x_m")?, t.f64("cop_y_m")?, t.f64("cop_z_m")?, t.f64("tz_nm")?);
    let mut out: BTreeMap<i64, Plate> = BTreeMap::new();
    for r in 0..t.num_rows() {
        let p = out.entry(plate.value(r)).or_default();
        p.time.push(time.value(r));
        p.force.push(Vector3::new(fx.value(r), fy.value(r), fz.value(r)));
        p.cop.push((cx.is_valid(r) && cy.is_valid(r) && cz.is_valid(r)).then(|| Vector3::new(cx.value(r), cy.value(r), cz.value(r))));
        p.tz.push(if tz.is_valid(r) { tz.value(r) } else { 0.0 });
    }
    Ok(out)
}

/// A loaded plate and the foot over it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assignment {
    pub plate: i64,
    pub side: Side,
    pub peak_n: f64,
    pub peak_time_s: f64,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum AssignError {
    #[error("plate {plate}: both feet are over its centre of pressure at {time_s:.3} s; a landing needs one foot per plate")]
    BothFeet { plate: i64, time_s: f64 },
    #[error("plate {plate} is loaded ({peak_n:.0} N at {time_s:.3} s) but neither foot is over it")]
    NoFoot { plate: i64, peak_n: f64, time_s: f64 },
    #[error("no force plate is loaded above {threshold_n} N: no contact to analyse")]
    Unloaded { threshold_n: f64 },
}

/// Which foot is over each loaded plate (peak vertical force above the
/// threshold), from the right and left legs' frames at `rate_hz`.
pub fn assign(
    plates: &BTreeMap<i64, Plate>,
    right: &[Option<LimbFrames>],
    left: &[Option<LimbFrames>],
    rate_hz: f64,
    threshold_n: f64,
) -> Result<Vec<Assignment>, AssignError> {
    let frames = right.len().max(left.len());
    let mut out = Vec::new();
    for (&n, p) in plates {
        let (k, peak) = p.force.iter().enumerate().map(|(k, f)| (k, f.z)).fold((0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
        if peak <= threshold_n {
            continue;
        }
        let Some(cop) = p.cop[k] else { continue };
        let frame = ((p.time[k] * rate_hz).round() as usize).min(frames.saturating_sub(1));
        let dist = |legs: &[Option<LimbFrames>]| {
            legs.get(frame).copied().flatten().map(|l| {
                let mid = (l.heel + l.toe) / 2.0;
                ((mid.x - cop.x).powi(2) + (mid.y - cop.y).powi(2)).sqrt()
            })
        };
        let (dr, dl) = (dist(right).unwrap_or(f64::INFINITY), dist(left).unwrap_or(f64::INFINITY));
        if dr < 0.12 && dl < 0.12 {
            return Err(AssignError::BothFeet { plate: n, time_s: p.time[k] });
        }
        if dr.min(dl) > 0.25 {
            return Err(AssignError::NoFoot { plate: n, peak_n: peak, time_s: p.time[k] });
        }
        out.push(Assignment { plate: n, side: if dr <= dl { Side::Right } else { Side::Left }, peak_n: peak, peak_time_s: p.time[k] });
    }
    Ok(out)
}

/// The landing: the assigned plate with the largest peak.
pub fn landing(assignments: &[Assignment], threshold_n: f64) -> Result<Assignment, AssignError> {
    assignments.iter().copied().max_by(|a, b| a.peak_n.total_cmp(&b.peak_n)).ok_or(AssignError::Unloaded { threshold_n })
}

/// The plate's sample nearest (at or after) a time.
fn nearest(p: &Plate, time: f64) -> usize {
    p.time.partition_point(|&s| s < time).min(p.time.len() - 1)
}

/// The ground reaction at each frame time: the nearest sample's, where the
/// plate carries more than the threshold and has a centre of pressure.
pub fn ground_loads(p: &Plate, frame_time: &[f64], threshold_n: f64) -> Vec<Option<GroundLoad>> {
    frame_time
        .iter()
        .map(|&ft| {
            let k = nearest(p, ft);
            let f = p.force[k];
            (f.z > threshold_n).then_some(())?;
            Some(GroundLoad { force: f, cop: p.cop[k]?, free_moment_z: p.tz[k] })
        })
        .collect()
}

/// The plate's vertical force at each frame time (nearest sample).
pub fn vertical_force(p: &Plate, frame_time: &[f64]) -> Vec<f64> {
    frame_time.iter().map(|&ft| p.force[nearest(p, ft)].z).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;
    use stance_kinematics::model::AnatomicalFrame;

    fn foot_at(x: f64, y: f64) -> Option<LimbFrames> {
        let f = AnatomicalFrame { origin: Vector3::zeros(), axes: Matrix3::identity() };
        let p = Vector3::new(x, y, 0.0);
        Some(LimbFrames {
            pelvis: f,
            thigh: f,
            shank: f,
            foot: f,
            hip_centre: p,
            knee_centre: p,
            tibial_knee_centre: p,
            ankle_centre: p,
            heel: p - Vector3::new(0.1, 0.0, 0.0),
            toe: p + Vector3::new(0.1, 0.0, 0.0),
        })
    }

    fn plate(peak: f64, cop: [f64; 2]) -> Plate {
        let time: Vec<f64> = (0..10).map(|k| k as f64 * 0.01).collect();
        let force = time.iter().map(|t| Vector3::new(0.0, 0.0, peak * (1.0 - (t - 0.05).abs() * 20.0).max(0.0))).collect();
        Plate { time, force, cop: vec![Some(Vector3::new(cop[0], cop[1], 0.0)); 10], tz: vec![0.0; 10] }
    }

    #[test]
    fn each_loaded_plate_goes_to_the_foot_over_it() {
        let plates = BTreeMap::from([(1, plate(800.0, [0.0, -0.1])), (2, plate(300.0, [0.0, 0.3])), (3, plate(5.0, [2.0, 2.0]))]);
        let (right, left) = (vec![foot_at(0.0, -0.1); 10], vec![foot_at(0.0, 0.3); 10]);
        let a = assign(&plates, &right, &left, 100.0, 10.0).unwrap();
        assert_eq!(
            a.iter().map(|a| (a.plate, a.side)).collect::<Vec<_>>(),
            vec![(1, Side::Right), (2, Side::Left)],
            "the unloaded plate 3 is skipped"
        );
        assert_eq!(landing(&a, 10.0).unwrap().plate, 1);
        // Both feet over one plate, and a plate no foot is over.
        let both = BTreeMap::from([(1, plate(800.0, [0.0, 0.0]))]);
        assert_eq!(
            assign(&both, &vec![foot_at(0.0, -0.05); 10], &vec![foot_at(0.0, 0.05); 10], 100.0, 10.0),
            Err(AssignError::BothFeet { plate: 1, time_s: 0.05 })
        );
        let far = BTreeMap::from([(1, plate(800.0, [1.0, 1.0]))]);
        assert!(matches!(assign(&far, &right, &left, 100.0, 10.0), Err(AssignError::NoFoot { plate: 1, .. })));
        assert_eq!(landing(&[], 10.0), Err(AssignError::Unloaded { threshold_n: 10.0 }));
    }

    #[test]
    fn ground_loads_only_above_the_threshold() {
        let p = plate(800.0, [0.0, 0.0]);
        let g = ground_loads(&p, &[0.0, 0.05, 0.095], 10.0);
        assert!(g[0].is_none() && g[1].is_some_and(|l| (l.force.z - 800.0).abs() < 1e-9));
        assert_eq!(vertical_force(&p, &[0.05])[0], p.force[5].z);
    }
}
