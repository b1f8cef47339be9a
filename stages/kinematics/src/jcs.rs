//! Joint angles by the joint coordinate system (Grood & Suntay 1983, J.
//! Biomech. Eng. 105:136–144) with ISB segment axes (Wu et al. 2002,
//! J. Biomech. 35:543–548: X anterior, Y superior/proximal, Z to the right).
//!
//! e1 is the proximal segment's Z (flexion–extension axis), e3 the distal
//! segment's Y (long axis), e2 = e3 × e1 the floating axis. The three
//! rotations — α about e1, β about e2, γ about e3 — are those of the Cardan
//! sequence Z–X–Y of the distal frame relative to the proximal (Cole et al.
//! 1993), which is how they are computed here; the unit tests check them
//! against the geometric definition with the floating axis.
//!
//! Clinical names and signs (right side; the left mirrors β and γ so that
//! adduction, inversion and internal rotation are positive on both sides):
//!
//! | joint | α (about e1) | β (about e2) | γ (about e3) |
//! |---|---|---|---|
//! | hip | flexion + | adduction + | internal rotation + |
//! | knee | flexion + (= −α of the right-hand rule) | adduction (varus) + | internal rotation + |
//! | ankle | dorsiflexion + | inversion + | internal rotation (adduction) + |

use nalgebra::Matrix3;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Right,
    Left,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Joint {
    Hip,
    Knee,
    Ankle,
}

/// Cardan Z–X–Y angles (radians) of `distal` relative to `proximal`; both
/// matrices have the segment's axes as columns, in the lab.
pub fn cardan_zxy(proximal: &Matrix3<f64>, distal: &Matrix3<f64>) -> [f64; 3] {
    let r = proximal.transpose() * distal;
    let beta = r[(2, 1)].clamp(-1.0, 1.0).asin();
    let alpha = (-r[(0, 1)]).atan2(r[(1, 1)]);
    let gamma = (-r[(2, 0)]).atan2(r[(2, 2)]);
    [alpha, beta, gamma]
}

/// Clinical joint angles in degrees: [sagittal, frontal, transverse] with
/// the signs of the table above.
pub fn joint_angles_deg(joint: Joint, side: Side, proximal: &Matrix3<f64>, distal: &Matrix3<f64>) -> [f64; 3] {
    let [a, b, g] = cardan_zxy(proximal, distal).map(f64::to_degrees);
    let mirror = if side == Side::Left { -1.0 } else { 1.0 };
    let sagittal = if joint == Joint::Knee { -a } else { a };
    [sagittal, mirror * b, mirror * g]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit, Vector3};

    /// The JCS by its geometric definition, with the floating axis.
    fn geometric(p: &Matrix3<f64>, d: &Matrix3<f64>) -> [f64; 3] {
        let (xp, zp) = (p.column(0).into_owned(), p.column(2).into_owned());
        let (xd, yd) = (d.column(0).into_owned(), d.column(1).into_owned());
        let e1 = zp;
        let e3 = yd;
        let e2 = e3.cross(&e1).normalize();
        let alpha = (xp.cross(&e2).dot(&e1)).atan2(xp.dot(&e2));
        let beta = e1.dot(&e3).clamp(-1.0, 1.0).asin();
        let gamma = (e2.cross(&xd).dot(&e3)).atan2(e2.dot(&xd));
        [alpha, beta, gamma]
    }

    #[test]
    fn cardan_zxy_is_the_joint_coordinate_system() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..200 {
            let p = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(rnd(), rnd(), rnd())), 3.0 * rnd()).into_inner();
            // Distal frame: proximal rotated by a moderate relative rotation
            // (|β| < 90°, where the JCS is defined).
            let rel = Rotation3::from_euler_angles(0.0, 0.0, 1.5 * rnd()).into_inner()
                * Rotation3::from_axis_angle(&Vector3::x_axis(), 1.2 * rnd()).into_inner()
                * Rotation3::from_axis_angle(&Vector3::y_axis(), 1.5 * rnd()).into_inner();
            let d = p * rel;
            let (c, g) = (cardan_zxy(&p, &d), geometric(&p, &d));
            for k in 0..3 {
                assert!((c[k] - g[k]).abs() < 1e-12, "{c:?} vs {g:?}");
            }
        }
    }

    #[test]
    fn clinical_signs() {
        let i = Matrix3::identity();
        // Right knee: the tibia rotated −30° about Z (posteriorly) is 30° flexion.
        let flexed = Rotation3::from_axis_angle(&Vector3::z_axis(), -30f64.to_radians()).into_inner();
        let [f, _, _] = joint_angles_deg(Joint::Knee, Side::Right, &i, &flexed);
        assert!((f - 30.0).abs() < 1e-12);
        // Hip flexion is +α; left-side adduction mirrors.
        let abducted = Rotation3::from_axis_angle(&Vector3::x_axis(), 10f64.to_radians()).into_inner();
        assert!((joint_angles_deg(Joint::Hip, Side::Right, &i, &abducted)[1] - 10.0).abs() < 1e-12);
        assert!((joint_angles_deg(Joint::Hip, Side::Left, &i, &abducted)[1] + 10.0).abs() < 1e-12);
    }
}
