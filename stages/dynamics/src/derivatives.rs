//! Velocities and accelerations from sampled (filtered) poses by central
//! differences: linear acceleration (x(t+h) − 2x(t) + x(t−h))/h², angular
//! velocity from Ṙ·Rᵀ (its skew-symmetric part, so rounding in R does not
//! leak in), angular acceleration as the central difference of ω. The first
//! and last frame, and frames next to an untracked one, have none.

use nalgebra::{Matrix3, Vector3};

pub fn acceleration(x: &[Option<Vector3<f64>>], h: f64) -> Vec<Option<Vector3<f64>>> {
    (0..x.len())
        .map(|t| {
            if t == 0 || t + 1 >= x.len() {
                return None;
            }
            Some((x[t + 1]? - 2.0 * x[t]? + x[t - 1]?) / (h * h))
        })
        .collect()
}

fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]) / 2.0
}

pub fn angular_velocity(r: &[Option<Matrix3<f64>>], h: f64) -> Vec<Option<Vector3<f64>>> {
    (0..r.len())
        .map(|t| {
            if t == 0 || t + 1 >= r.len() {
                return None;
            }
            let rdot = (r[t + 1]? - r[t - 1]?) / (2.0 * h);
            Some(vee(&(rdot * r[t]?.transpose())))
        })
        .collect()
}

pub fn central_difference(v: &[Option<Vector3<f64>>], h: f64) -> Vec<Option<Vector3<f64>>> {
    (0..v.len())
        .map(|t| {
            if t == 0 || t + 1 >= v.len() {
                return None;
            }
            Some((v[t + 1]? - v[t - 1]?) / (2.0 * h))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    #[test]
    fn constant_rotation_and_parabola() {
        let (h, w) = (0.01, 2.0);
        let axis = Unit::new_normalize(Vector3::new(0.2, 0.5, 1.0));
        let r: Vec<Option<Matrix3<f64>>> =
            (0..50).map(|k| Some(Rotation3::from_axis_angle(&axis, w * k as f64 * h).into_inner())).collect();
        let omega = angular_velocity(&r, h);
        assert!(omega[0].is_none() && omega[49].is_none());
        let o = omega[20].unwrap();
        // sin(ωh)/h per unit rate: 1 − (ωh)²/6 relative.
        assert!((o - axis.into_inner() * w).norm() < 1e-3 * w, "{o:?}");
        let x: Vec<Option<Vector3<f64>>> = (0..10).map(|k| Some(Vector3::new(0.0, 0.0, -4.905 * (k as f64 * h).powi(2)))).collect();
        let a = acceleration(&x, h);
        assert!((a[5].unwrap() - Vector3::new(0.0, 0.0, -9.81)).norm() < 1e-9);
        let mut gappy = x.clone();
        gappy[6] = None;
        assert!(acceleration(&gappy, h)[5].is_none());
    }
}
