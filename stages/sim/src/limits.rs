//! Joint-range limits: passive moments that stop each of the leg's six
//! coordinates at the end of its normal range of motion, as OpenSim's
//! `CoordinateLimitForce` does, so that a muscle-driven model cannot fold
//! through its joints (without them a muscle-only drop landing tips the
//! pelvis over the hip, to 87° of adduction within 100 ms, and diverges).
//!
//! **Ranges** ([`RANGES_DEG`]): the American Academy of Orthopaedic
//! Surgeons' normal ranges (Joint Motion: Method of Measuring and
//! Recording, 1965) in the model's coordinates and clinical signs — hip
//! flexion 120°, extension 30°, adduction 30°, abduction 45°, internal and
//! external rotation 45°; knee flexion 135°, extension 0°; ankle
//! dorsiflexion 20°, plantarflexion 50°; inversion 35°, eversion 15° (the
//! subtalar joint carries the foot's inversion in this model).
//!
//! **Moment** beyond a limit, for an excess e (deg) past it: a stiffness
//! that ramps up linearly over the first T = 2° to K = 10 N m/deg, so the
//! moment −K·e²/(2T) there and −K·(e − T/2) beyond is continuous with a
//! continuous slope, plus a damping −D·min(e/T, 1)·rate, D = 0.2 N m s/deg;
//! zero inside the range. These constants are ours (fixed, the same for
//! every subject, never fitted: not a reserve actuator). The stiffness and
//! damping are handed to the linearly implicit step as joint impedance, so
//! a stiff limit on the light foot stays stable at the scenarios' steps.

use stance_body::model::Model;

use crate::leg::joints;

/// Normal ranges (deg, clinical signs): hip flexion, adduction, internal
/// rotation; knee flexion; ankle dorsiflexion; subtalar inversion.
pub const RANGES_DEG: [(&str, f64, f64); 6] = [
    ("hip_flexion", -30.0, 120.0),
    ("hip_adduction", -45.0, 30.0),
    ("hip_rotation", -45.0, 45.0),
    ("knee_flexion", 0.0, 135.0),
    ("ankle_dorsiflexion", -50.0, 20.0),
    ("subtalar_inversion", -15.0, 35.0),
];
/// Stiffness beyond the transition (N m/deg).
pub const STIFFNESS_NM_PER_DEG: f64 = 10.0;
/// Damping beyond the transition (N m s/deg).
pub const DAMPING_NMS_PER_DEG: f64 = 0.2;
/// The transition over which stiffness and damping ramp up (deg).
pub const TRANSITION_DEG: f64 = 2.0;

/// The six limits on a model, and the last evaluation's moments and
/// impedance.
#[derive(Debug, Clone)]
pub struct JointLimits {
    q_index: [usize; 6],
    v_index: [usize; 6],
    /// Limits on the model's coordinate itself (rad): the knee's is minus
    /// flexion.
    lower: [f64; 6],
    upper: [f64; 6],
    /// Stiffness beyond the transition (N m/deg; [`STIFFNESS_NM_PER_DEG`]
    /// unless a parameter file's `physics` says otherwise).
    pub stiffness_nm_per_deg: f64,
    /// Moments of the last evaluation (N m, on the coordinate).
    pub torques: [f64; 6],
    /// (velocity index, ∂τ/∂q, ∂τ/∂q̇) of the last evaluation.
    pub impedance: Vec<(usize, f64, f64)>,
}

impl JointLimits {
    pub fn new(model: &Model) -> JointLimits {
        let j = joints(model);
        let ids = [j.hip[0], j.hip[1], j.hip[2], j.knee, j.ankle, j.subtalar];
        let (mut lower, mut upper) = ([0.0; 6], [0.0; 6]);
        for (k, (_, lo, hi)) in RANGES_DEG.iter().enumerate() {
            // Gait2392's knee angle is minus flexion.
            let (lo, hi) = if k == 3 { (-hi, -lo) } else { (*lo, *hi) };
            lower[k] = lo.to_radians();
            upper[k] = hi.to_radians();
        }
        let v_index = ids.map(|i| model.joints[i].idx_v);
        JointLimits {
            q_index: ids.map(|i| model.joints[i].idx_q),
            v_index,
            lower,
            upper,
            stiffness_nm_per_deg: STIFFNESS_NM_PER_DEG,
            torques: [0.0; 6],
            impedance: v_index.iter().map(|&i| (i, 0.0, 0.0)).collect(),
        }
    }

    /// Add the limits' moments at (q, v) to `tau` and refresh the impedance.
    pub fn apply(&mut self, q: &[f64], v: &[f64], tau: &mut [f64]) {
        let k = self.stiffness_nm_per_deg.to_degrees();
        let d = DAMPING_NMS_PER_DEG.to_degrees();
        let t = TRANSITION_DEG.to_radians();
        for c in 0..6 {
            let (x, rate) = (q[self.q_index[c]], v[self.v_index[c]]);
            // Excess past the limit (rad) and the direction back into range.
            let (e, back) = if x > self.upper[c] {
                (x - self.upper[c], -1.0)
            } else if x < self.lower[c] {
                (self.lower[c] - x, 1.0)
            } else {
                (0.0, 0.0)
            };
            let ramp = (e / t).min(1.0);
            let spring = if e < t { k * e * e / (2.0 * t) } else { k * (e - t / 2.0) };
            let torque = back * spring - d * ramp * rate;
            self.torques[c] = torque;
            tau[self.v_index[c]] += torque;
            self.impedance[c] = (self.v_index[c], -k * ramp, -d * ramp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_inside_the_range_continuous_at_the_transition_and_restoring_beyond() {
        let model = crate::leg::rigid_model();
        let mut lim = JointLimits::new(&model);
        let j = joints(&model);
        let (qk, vk) = (model.joints[j.knee].idx_q, model.joints[j.knee].idx_v);
        let moment = |lim: &mut JointLimits, flexion_deg: f64, rate: f64| {
            let mut q = vec![0.0; model.nq];
            q[6] = 1.0; // the free joint's quaternion w
            q[qk] = -flexion_deg.to_radians();
            let mut v = vec![0.0; model.nv];
            v[vk] = rate;
            let mut tau = vec![0.0; model.nv];
            lim.apply(&q, &v, &mut tau);
            tau[vk]
        };
        assert_eq!(moment(&mut lim, 60.0, 3.0), 0.0);
        // Past 135° of flexion (knee coordinate below −135°) the moment
        // extends the knee: it pushes the coordinate up.
        assert!(moment(&mut lim, 140.0, 0.0) > 0.0);
        // 4° past: K·(4 − 1)°.
        let m4 = moment(&mut lim, 139.0, 0.0);
        assert!((m4 - STIFFNESS_NM_PER_DEG * 3.0).abs() < 1e-9, "{m4}");
        // Continuous at the transition's end (2° past).
        let (a, b) = (moment(&mut lim, 137.0 - 1e-9, 0.0), moment(&mut lim, 137.0 + 1e-9, 0.0));
        assert!((a - b).abs() < 1e-6 && (a - STIFFNESS_NM_PER_DEG).abs() < 1e-6, "{a} {b}");
        // Hyperextension is pushed back into flexion (the coordinate down).
        assert!(moment(&mut lim, -5.0, 0.0) < 0.0);
        // Damping opposes the motion beyond the limit.
        assert!(moment(&mut lim, 140.0, -1.0) > moment(&mut lim, 140.0, 0.0));
        assert!(lim.impedance.iter().any(|&(i, k, d)| i == vk && k < 0.0 && d < 0.0));
    }
}
