//! Segment pose from a marker cluster: the least-squares rigid transform of
//! Söderkvist & Wedin (1993), "Determining the movements of the skeleton
//! using well-configured markers", J. Biomech. 26(12):1473–1477.
//!
//! Given marker positions `a_i` in the segment's technical frame (from the
//! static trial) and `b_i` in the lab (this frame), find R, t minimising
//! Σ|R·a_i + t − b_i|²: with centroids ā, b̄ and C = Σ (b_i − b̄)(a_i − ā)ᵀ
//! = U Σ Vᵀ, R = U·diag(1, 1, det(U Vᵀ))·Vᵀ (the determinant keeps R a
//! rotation, never a reflection), t = b̄ − R·ā.

use nalgebra::{Matrix3, Vector3};

/// x_lab = rotation · x_local + translation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub rotation: Matrix3<f64>,
    pub translation: Vector3<f64>,
}

impl Pose {
    pub fn identity() -> Pose {
        Pose { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }

    pub fn apply(&self, local: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * local + self.translation
    }

    /// The point expressed in this frame.
    pub fn to_local(&self, lab: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.transpose() * (lab - self.translation)
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PoseError {
    #[error("{present} of the cluster's markers are visible; a pose needs at least 3")]
    TooFew { present: usize },
    #[error("the visible markers are (nearly) collinear; their pose is undetermined")]
    Collinear,
}

/// The fitted pose and the RMS distance between fitted and measured markers.
pub fn fit(local: &[Vector3<f64>], lab: &[Option<Vector3<f64>>]) -> Result<(Pose, f64), PoseError> {
    let pairs: Vec<(Vector3<f64>, Vector3<f64>)> =
        local.iter().zip(lab).filter_map(|(a, b)| b.filter(|b| b.iter().all(|v| v.is_finite())).map(|b| (*a, b))).collect();
    if pairs.len() < 3 {
        return Err(PoseError::TooFew { present: pairs.len() });
    }
    let n = pairs.len() as f64;
    let a_mean = pairs.iter().fold(Vector3::zeros(), |s, p| s + p.0) / n;
    let b_mean = pairs.iter().fold(Vector3::zeros(), |s, p| s + p.1) / n;
    let c = pairs.iter().fold(Matrix3::zeros(), |s, (a, b)| s + (b - b_mean) * (a - a_mean).transpose());
    let svd = c.svd(true, true);
    let (u, v_t) = (svd.u.expect("requested"), svd.v_t.expect("requested"));
    // The spread of the local cluster: two singular values must be
    // non-zero, relative to the largest, for the rotation to be defined.
    let mut s = svd.singular_values;
    s.as_mut_slice().sort_by(|x, y| y.total_cmp(x));
    if s[0] <= 0.0 || s[1] <= 1e-10 * s[0] {
        return Err(PoseError::Collinear);
    }
    let d = (u * v_t).determinant().signum();
    let rotation = u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * v_t;
    let translation = b_mean - rotation * a_mean;
    let pose = Pose { rotation, translation };
    let rms = (pairs.iter().map(|(a, b)| (pose.apply(a) - b).norm_squared()).sum::<f64>() / n).sqrt();
    Ok((pose, rms))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    fn cluster() -> Vec<Vector3<f64>> {
        vec![Vector3::new(0.05, 0.0, 0.0), Vector3::new(0.0, 0.07, 0.01), Vector3::new(-0.04, 0.0, 0.03), Vector3::new(0.01, -0.06, -0.02)]
    }

    #[test]
    fn recovers_a_known_motion_and_tolerates_a_missing_marker() {
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
        let r = Rotation3::from_axis_angle(&axis, 1.1).into_inner();
        let t = Vector3::new(0.4, 1.2, 0.9);
        let local = cluster();
        let mut lab: Vec<Option<Vector3<f64>>> = local.iter().map(|a| Some(r * a + t)).collect();
        let (pose, rms) = fit(&local, &lab).unwrap();
        assert!((pose.rotation - r).norm() < 1e-12 && (pose.translation - t).norm() < 1e-12 && rms < 1e-12);
        lab[1] = None;
        let (pose, _) = fit(&local, &lab).unwrap();
        assert!((pose.rotation - r).norm() < 1e-12);
        lab[2] = None;
        assert_eq!(fit(&local, &lab), Err(PoseError::TooFew { present: 2 }));
    }

    #[test]
    fn noise_gives_a_rotation_never_a_reflection() {
        let local = cluster();
        // The cluster mirrored: the best proper rotation, not the mirror.
        let lab: Vec<Option<Vector3<f64>>> = local.iter().map(|a| Some(Vector3::new(-a.x, a.y, a.z))).collect();
        let (pose, rms) = fit(&local, &lab).unwrap();
        assert!((pose.rotation.determinant() - 1.0).abs() < 1e-12);
        assert!(rms > 0.005);
        let line: Vec<Vector3<f64>> = (0..3).map(|k| Vector3::new(k as f64 * 0.1, 0.0, 0.0)).collect();
        let lab: Vec<Option<Vector3<f64>>> = line.iter().map(|a| Some(*a)).collect();
        assert_eq!(fit(&line, &lab), Err(PoseError::Collinear));
    }
}
