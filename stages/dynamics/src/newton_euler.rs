//! Inverse dynamics of the leg, Newton–Euler from the ground up (Winter
//! 2009, ch. 5, in 3-D): the foot with the ground reaction at the centre of
//! pressure, then the shank with the ankle load reversed, then the thigh.
//!
//! For each segment, with mass m, centre of mass c, inertia I (lab: R·I_local·Rᵀ),
//! angular velocity ω and acceleration α, and the load (F_d, M_d) applied at
//! its distal point r_d:
//!
//! * F_p = m·a_c − m·g − F_d
//! * M_p = I·α + ω × (I·ω) − (r_p − c) × F_p − M_d − (r_d − c) × F_d
//!
//! (F_p, M_p) is what the proximal segment exerts on this one at the joint
//! centre r_p: the **internal** joint force and the net joint (muscle)
//! moment. The next segment up receives (−F_p, −M_p) at its distal point.

use nalgebra::{Matrix3, Vector3};

/// What inverse dynamics needs of a segment in one frame (lab, SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentState {
    pub mass: f64,
    /// Inertia about the centre of mass in the segment's axes.
    pub inertia_local: Matrix3<f64>,
    /// Segment axes (columns) in the lab.
    pub axes: Matrix3<f64>,
    pub com: Vector3<f64>,
    pub com_acceleration: Vector3<f64>,
    pub omega: Vector3<f64>,
    pub alpha: Vector3<f64>,
}

/// A force and a free moment applied at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Load {
    pub force: Vector3<f64>,
    pub moment: Vector3<f64>,
    pub point: Vector3<f64>,
}

pub const GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

/// The load the proximal neighbour applies at `proximal_point`, given the
/// load at the distal end.
pub fn proximal_load(s: &SegmentState, distal: &Load, proximal_point: Vector3<f64>, gravity: Vector3<f64>) -> Load {
    let inertia = s.axes * s.inertia_local * s.axes.transpose();
    let force = s.mass * s.com_acceleration - s.mass * gravity - distal.force;
    let euler = inertia * s.alpha + s.omega.cross(&(inertia * s.omega));
    let moment = euler - (proximal_point - s.com).cross(&force) - distal.moment - (distal.point - s.com).cross(&distal.force);
    Load { force, moment, point: proximal_point }
}

/// The same load as seen by the other segment.
pub fn reversed(l: &Load) -> Load {
    Load { force: -l.force, moment: -l.moment, point: l.point }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn still(mass: f64, com: Vector3<f64>) -> SegmentState {
        SegmentState {
            mass,
            inertia_local: Matrix3::from_diagonal(&Vector3::new(0.01, 0.002, 0.01)),
            axes: Matrix3::identity(),
            com,
            com_acceleration: Vector3::zeros(),
            omega: Vector3::zeros(),
            alpha: Vector3::zeros(),
        }
    }

    /// A foot at rest, horizontal along X, ankle at the origin, its centre of
    /// mass 0.05 m forward, 600 N under the forefoot 0.12 m forward: the ankle
    /// holds the rest (statics by hand).
    #[test]
    fn static_foot_matches_hand_statics() {
        let foot = still(1.0, Vector3::new(0.05, 0.0, 0.0));
        let grf = Load { force: Vector3::new(0.0, 0.0, 600.0), moment: Vector3::zeros(), point: Vector3::new(0.12, 0.0, 0.0) };
        let ankle = proximal_load(&foot, &grf, Vector3::zeros(), GRAVITY);
        assert!((ankle.force - Vector3::new(0.0, 0.0, -(600.0 - 9.81))).norm() < 1e-9);
        // About the ankle: 600·0.12 (GRF, toes up: −Y) and 9.81·0.05 (weight,
        // toes down: +Y) must be balanced by the ankle moment.
        let expected_y = 600.0 * 0.12 - 9.81 * 0.05;
        assert!((ankle.moment - Vector3::new(0.0, expected_y, 0.0)).norm() < 1e-9, "{:?}", ankle.moment);
    }

    /// A segment spinning at constant rate about its long axis through the
    /// centre of mass needs no moment; one swinging about a fixed joint needs
    /// the centripetal force.
    #[test]
    fn dynamics_terms() {
        let mut s = still(2.0, Vector3::new(0.0, 0.0, -0.2));
        s.omega = Vector3::new(0.0, 3.0, 0.0);
        s.com_acceleration = Vector3::new(0.0, 0.0, 0.2 * 9.0); // towards the joint at the origin
        let none = Load { force: Vector3::zeros(), moment: Vector3::zeros(), point: Vector3::new(0.0, 0.0, -0.4) };
        let j = proximal_load(&s, &none, Vector3::zeros(), Vector3::zeros());
        assert!((j.force - Vector3::new(0.0, 0.0, 2.0 * 1.8)).norm() < 1e-12);
        assert!(j.moment.norm() < 1e-12, "{:?}", j.moment);
        // Angular acceleration about Z at the centre of mass: M = I·α − r × F.
        let mut t = still(2.0, Vector3::zeros());
        t.alpha = Vector3::new(0.0, 0.0, 5.0);
        let j = proximal_load(&t, &none, Vector3::zeros(), Vector3::zeros());
        assert!((j.moment - Vector3::new(0.0, 0.0, 0.05)).norm() < 1e-12);
    }
}
