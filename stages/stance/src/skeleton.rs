//! The demo cohort's right leg and pelvis: markers of the LASEM set
//! (`data/markersets/lasem.toml`) placed on a skeleton scaled to stature,
//! moved by prescribed joint angles. Kinematic only — the forces are shaped
//! separately (see [`crate::demo`]) — but joint-consistent, so the default
//! pipeline's kinematics and inverse dynamics run on it.
//!
//! Lab: X forward, Y left, Z up. Every segment's static axes are the lab's;
//! joints rotate about the right-pointing axis (−Y) for flexion, so hip
//! flexion is +, knee flexion −, ankle dorsiflexion + about it.

type V = [f64; 3];

fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn scale(a: V, k: f64) -> V {
    [a[0] * k, a[1] * k, a[2] * k]
}

/// Rotation by `angle` about −Y (the lab's right), as a 3×3 row-major matrix.
fn about_right(angle: f64) -> [[f64; 3]; 3] {
    let (c, s) = (angle.cos(), angle.sin());
    // Rotation about +Y by −angle: x' = c x + s z ... for a right-handed
    // rotation about −Y by `angle`, X turns towards Z.
    [[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]]
}

fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

fn apply(r: &[[f64; 3]; 3], v: V) -> V {
    [0, 1, 2].map(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
}

/// Static marker positions relative to the pelvis origin (mid-ASIS).
pub struct Skeleton {
    pub hip: V,
    pub knee: V,
    pub ankle: V,
    /// (label, segment 0 pelvis | 1 thigh | 2 shank | 3 foot, position)
    pub markers: Vec<(&'static str, usize, V)>,
}

impl Skeleton {
    pub fn new(height_m: f64) -> Skeleton {
        let h = height_m;
        let (pw, pd) = (0.145 * h, 0.095 * h);
        let (lt, ls, lf) = (0.245 * h, 0.246 * h, 0.152 * h);
        // Harrington et al. (2007) hip centre, pelvis axes (X fwd, Y up, Z
        // right), mm, with the leg length estimated as 0.52 of stature.
        let (pdm, pwm, llm) = (pd * 1e3, pw * 1e3, 0.52 * h * 1e3);
        let hx = (-0.24 * pdm - 9.9) * 1e-3;
        let hy = (-0.16 * pwm - 0.04 * llm - 7.1) * 1e-3;
        let hz = (0.28 * pdm + 0.16 * pwm + 7.9) * 1e-3;
        let hip = [hx, -hz, hy];
        let knee = add(hip, [0.0, 0.0, -lt]);
        let ankle = add(knee, [0.0, 0.0, -ls]);
        let heel = add(ankle, [-0.05, 0.0, -0.045]);
        let m = |label, segment, p| (label, segment, p);
        let markers = vec![
            m("RASI", 0, [0.0, -pw / 2.0, 0.0]),
            m("LASI", 0, [0.0, pw / 2.0, 0.0]),
            m("SACR", 0, [-pd, 0.0, 0.0]),
            m("RTHLP", 1, add(hip, [0.01, -0.09, -0.25 * lt])),
            m("RTHLD", 1, add(hip, [0.01, -0.085, -0.65 * lt])),
            m("RTHAP", 1, add(hip, [0.07, -0.03, -0.3 * lt])),
            m("RTHAD", 1, add(hip, [0.065, -0.03, -0.7 * lt])),
            m("RLEPI", 1, add(knee, [0.0, -0.05, 0.0])),
            m("RMEPI", 1, add(knee, [0.0, 0.05, 0.0])),
            m("RTIAP", 2, add(knee, [0.05, 0.0, -0.2 * ls])),
            m("RTIAD", 2, add(knee, [0.045, -0.01, -0.6 * ls])),
            m("RTILAT", 2, add(knee, [0.0, -0.055, -0.4 * ls])),
            m("RLMAL", 2, add(ankle, [0.0, -0.035, 0.0])),
            m("RMMAL", 2, add(ankle, [0.0, 0.035, 0.0])),
            m("RHEEL", 3, heel),
            m("RMFS", 3, add(heel, [0.35 * lf, 0.03, 0.02])),
            m("RMFL", 3, add(heel, [0.35 * lf, -0.03, 0.02])),
            m("RP5MT", 3, add(heel, [0.68 * lf, -0.035, -0.005])),
            m("RP1MT", 3, add(heel, [0.72 * lf, 0.035, -0.005])),
            m("RTOE", 3, add(heel, [lf, 0.0, -0.01])),
        ];
        Skeleton { hip, knee, ankle, markers }
    }

    /// Marker positions (relative to the pelvis origin) for hip flexion,
    /// knee flexion and ankle dorsiflexion (radians).
    pub fn pose(&self, hip_flexion: f64, knee_flexion: f64, ankle_dorsiflexion: f64) -> Vec<V> {
        let r_thigh = about_right(hip_flexion);
        let r_shank = mul(&r_thigh, &about_right(-knee_flexion));
        let r_foot = mul(&r_shank, &about_right(ankle_dorsiflexion));
        let knee = add(self.hip, apply(&r_thigh, sub(self.knee, self.hip)));
        let ankle = add(knee, apply(&r_shank, sub(self.ankle, self.knee)));
        self.markers
            .iter()
            .map(|(_, segment, p)| match segment {
                0 => *p,
                1 => add(self.hip, apply(&r_thigh, sub(*p, self.hip))),
                2 => add(knee, apply(&r_shank, sub(*p, self.knee))),
                _ => add(ankle, apply(&r_foot, sub(*p, self.ankle))),
            })
            .collect()
    }

    pub fn labels(&self) -> Vec<String> {
        self.markers.iter().map(|m| m.0.to_string()).collect()
    }
}

/// Index of a marker.
pub fn index(s: &Skeleton, label: &str) -> usize {
    s.markers.iter().position(|m| m.0 == label).expect("a marker of the set")
}

pub fn lerp(a: V, b: V, w: f64) -> V {
    add(a, scale(sub(b, a), w))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flexion_moves_the_knee_forward_and_the_ankle_back() {
        let s = Skeleton::new(1.75);
        let flexed = s.pose(0.5, 0.0, 0.0);
        let k = index(&s, "RLEPI");
        assert!(flexed[k][0] > s.markers[k].2[0] + 0.1, "hip flexion moves the knee forward");
        let bent = s.pose(0.0, 0.8, 0.0);
        let a = index(&s, "RLMAL");
        assert!(bent[a][0] < s.markers[a].2[0] - 0.1, "knee flexion moves the ankle back");
        let up = s.pose(0.0, 0.0, 0.3);
        let t = index(&s, "RTOE");
        assert!(up[t][2] > s.markers[t].2[2] + 0.03, "dorsiflexion lifts the toes");
    }
}
