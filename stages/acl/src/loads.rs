//! Knee loads in the tibial frame and McLean et al. 2008's injury thresholds.
//!
//! From `stance-id`'s internal knee load (what the femur applies on the
//! tibia, resolved in the shank's ISB axes — X anterior, Y proximal, Z to
//! the right on both legs — per kg), the **external** loads the joint
//! resists, with McLean et al. 2008's signs (anterior shear, extension, valgus and
//! external rotation positive):
//!
//! * anterior tibial shear (intersegmental) = −F_x: the load pushing the
//!   tibia forward under the femur is what the femur must hold back;
//! * extension moment = −M_z (a rotation of the tibia about +Z swings its
//!   distal end forward on either leg);
//! * valgus moment = +M_x on the right, −M_x on the left (the internal
//!   adduction moment);
//! * external rotation moment = +M_y on the right, −M_y on the left.
//!
//! With muscle forces (from simulation), the anterior drawer adds the
//! quadriceps' pull through the patellar tendon, F_q·sin θ_PT, and
//! subtracts the hamstrings', F_h·sin θ_H, the tendons' sagittal angles to
//! the tibial long axis as functions of knee flexion ([`TendonAngles`]).

use serde::Serialize;
use stance_kinematics::jcs::Side;

/// External knee loads in one frame (N, N m).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct KneeLoads {
    pub anterior_shear_n: f64,
    pub extension_moment_nm: f64,
    pub valgus_moment_nm: f64,
    pub external_rotation_moment_nm: f64,
}

/// External loads from the internal knee force and moment (shank axes, per
/// kg) and the body mass.
pub fn knee_loads(side: Side, force_n_kg: [f64; 3], moment_nm_kg: [f64; 3], mass_kg: f64) -> KneeLoads {
    let mirror = if side == Side::Right { 1.0 } else { -1.0 };
    KneeLoads {
        anterior_shear_n: -force_n_kg[0] * mass_kg,
        extension_moment_nm: -moment_nm_kg[2] * mass_kg,
        valgus_moment_nm: mirror * moment_nm_kg[0] * mass_kg,
        external_rotation_moment_nm: mirror * moment_nm_kg[1] * mass_kg,
    }
}

/// Sagittal angles of the patellar tendon and hamstrings to the tibial long
/// axis against knee flexion, interpolated linearly (degrees).
#[derive(Debug, Clone, PartialEq)]
pub struct TendonAngles {
    pub flexion_deg: Vec<f64>,
    /// Positive: the patellar tendon pulls the tibia anteriorly.
    pub patellar_tendon_deg: Vec<f64>,
    /// Positive: the hamstrings pull the tibia posteriorly.
    pub hamstring_deg: Vec<f64>,
    pub source: String,
}

const GAIT2392_TENDON_ANGLES: &str = include_str!("../../../data/knee/gait2392_tendon_angles.csv");

fn interp(x: &[f64], y: &[f64], at: f64) -> f64 {
    let k = x.partition_point(|v| *v <= at).clamp(1, x.len() - 1);
    let (x0, x1) = (x[k - 1], x[k]);
    let w = ((at - x0) / (x1 - x0)).clamp(0.0, 1.0);
    y[k - 1] + w * (y[k] - y[k - 1])
}

impl TendonAngles {
    /// Parses `knee_flexion_deg,patellar_tendon_angle_deg,hamstring_angle_deg`
    /// (lines starting with `#` are comments; flexion strictly increasing).
    pub fn parse(text: &str, source: &str) -> Result<TendonAngles, String> {
        let mut t = TendonAngles { flexion_deg: vec![], patellar_tendon_deg: vec![], hamstring_deg: vec![], source: source.to_string() };
        let mut header = false;
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if !header {
                if cells != ["knee_flexion_deg", "patellar_tendon_angle_deg", "hamstring_angle_deg"] {
                    return Err(format!(
                        "{source}: header must be knee_flexion_deg,patellar_tendon_angle_deg,hamstring_angle_deg (found `{line}`)"
                    ));
                }
                header = true;
                continue;
            }
            let v: Vec<f64> = cells
                .iter()
                .map(|c| c.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| format!("{source}: line {}: `{line}` is not three numbers", i + 1))?;
            if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
                return Err(format!("{source}: line {}: expected three finite numbers", i + 1));
            }
            if t.flexion_deg.last().is_some_and(|last| v[0] <= *last) {
                return Err(format!("{source}: line {}: knee flexion must increase", i + 1));
            }
            t.flexion_deg.push(v[0]);
            t.patellar_tendon_deg.push(v[1]);
            t.hamstring_deg.push(v[2]);
        }
        if t.flexion_deg.len() < 2 {
            return Err(format!("{source}: needs at least two rows"));
        }
        Ok(t)
    }

    /// The bundled table, `data/knee/gait2392_tendon_angles.csv`: the
    /// patellar tendon from Gait2392's patella (its quadriceps paths) to
    /// Lenhart 2015's tibial tuberosity, the hamstrings' resultant line in
    /// Gait2392 (`tests/reference/tendon_angles.py`, OpenSim 4.6; see the
    /// file's header for the approximation).
    pub fn gait2392() -> TendonAngles {
        TendonAngles::parse(GAIT2392_TENDON_ANGLES, "data/knee/gait2392_tendon_angles.csv").expect("the bundled tendon-angle table parses")
    }

    /// Anterior drawer contribution (N) of the two muscle groups.
    pub fn muscle_shear_n(&self, flexion_deg: f64, quadriceps_n: f64, hamstrings_n: f64) -> f64 {
        let pt = interp(&self.flexion_deg, &self.patellar_tendon_deg, flexion_deg).to_radians();
        let h = interp(&self.flexion_deg, &self.hamstring_deg, flexion_deg).to_radians();
        quadriceps_n * pt.sin() - hamstrings_n * h.sin()
    }
}

/// McLean et al. 2008's injury thresholds, evaluated over a window from initial
/// contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Thresholds {
    pub anterior_shear_n: f64,
    pub valgus_moment_nm: f64,
    pub window_s: f64,
}

impl Default for Thresholds {
    /// 2000 N (Woo et al. 1991), 125 N m (Seering et al. 1980), first
    /// 100 ms of stance.
    fn default() -> Self {
        Thresholds { anterior_shear_n: 2000.0, valgus_moment_nm: 125.0, window_s: 0.1 }
    }
}

/// Peaks over the window and the flags.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InjuryCheck {
    pub peak_anterior_shear_n: f64,
    pub peak_valgus_moment_nm: f64,
    pub anterior_shear_injury: bool,
    pub valgus_injury: bool,
}

/// Peaks of the loads at `times` within [start, start + window] (inclusive).
pub fn injury_check(times: &[f64], loads: &[Option<KneeLoads>], start_s: f64, th: &Thresholds) -> Option<InjuryCheck> {
    let inside: Vec<KneeLoads> = times
        .iter()
        .zip(loads)
        .filter(|(t, _)| **t >= start_s - 1e-9 && **t <= start_s + th.window_s + 1e-9)
        .filter_map(|(_, l)| *l)
        .collect();
    if inside.is_empty() {
        return None;
    }
    let shear = inside.iter().map(|l| l.anterior_shear_n).fold(f64::MIN, f64::max);
    let valgus = inside.iter().map(|l| l.valgus_moment_nm).fold(f64::MIN, f64::max);
    Some(InjuryCheck {
        peak_anterior_shear_n: shear,
        peak_valgus_moment_nm: valgus,
        anterior_shear_injury: shear > th.anterior_shear_n,
        valgus_injury: valgus > th.valgus_moment_nm,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signs_follow_the_seed() {
        // Femur pushing the tibia back (internal −X): anterior shear.
        let r = knee_loads(Side::Right, [-5.0, 0.0, 0.0], [1.0, 0.5, 2.0], 80.0);
        assert_eq!(r.anterior_shear_n, 400.0);
        // Internal extensor moment (+Z) resists an external flexion load.
        assert_eq!(r.extension_moment_nm, -160.0);
        assert_eq!(r.valgus_moment_nm, 80.0);
        assert_eq!(r.external_rotation_moment_nm, 40.0);
        let l = knee_loads(Side::Left, [-5.0, 0.0, 0.0], [1.0, 0.5, 2.0], 80.0);
        assert_eq!(
            (l.anterior_shear_n, l.extension_moment_nm, l.valgus_moment_nm, l.external_rotation_moment_nm),
            (400.0, -160.0, -80.0, -40.0)
        );
    }

    #[test]
    fn thresholds_and_window() {
        let times: Vec<f64> = (0..40).map(|k| k as f64 * 0.01).collect();
        // A valgus spike at 0.25 s, outside the first 100 ms after 0.1 s.
        let loads: Vec<Option<KneeLoads>> = times
            .iter()
            .map(|t| {
                Some(KneeLoads {
                    anterior_shear_n: 1000.0 + 5000.0 * t,
                    valgus_moment_nm: if (*t - 0.25).abs() < 1e-9 { 200.0 } else { 50.0 },
                    ..Default::default()
                })
            })
            .collect();
        let c = injury_check(&times, &loads, 0.1, &Thresholds::default()).unwrap();
        assert!((c.peak_anterior_shear_n - 2000.0).abs() < 1e-9 && !c.anterior_shear_injury);
        assert_eq!(c.peak_valgus_moment_nm, 50.0);
        assert!(!c.valgus_injury);
        let wide = Thresholds { window_s: 0.2, ..Default::default() };
        let c = injury_check(&times, &loads, 0.1, &wide).unwrap();
        assert!(c.valgus_injury && c.anterior_shear_injury);
        let strict = Thresholds { valgus_moment_nm: 40.0, ..Default::default() };
        assert!(injury_check(&times, &loads, 0.1, &strict).unwrap().valgus_injury);
        assert!(injury_check(&times, &loads, 5.0, &Thresholds::default()).is_none());
    }

    #[test]
    fn the_bundled_tendon_angles_follow_the_literature_trend() {
        // Patellar tendon: anterior near extension, past vertical by 60°
        // (van Eijden 1985, Nunley 2003: ≈ +15…+20° falling to ≈ 0…−5° at
        // 90°); hamstrings: posterior, growing with flexion.
        let t = TendonAngles::gait2392();
        let at = |f: f64| (interp(&t.flexion_deg, &t.patellar_tendon_deg, f), interp(&t.flexion_deg, &t.hamstring_deg, f));
        let ((pt0, h0), (pt30, h30), (pt90, h90)) = (at(0.0), at(30.0), at(90.0));
        assert!((12.0..25.0).contains(&pt0) && pt30 < pt0 && (-12.0..0.0).contains(&pt90), "{pt0} {pt30} {pt90}");
        assert!(h0 < h30 && h30 < h90 && h90 > 40.0, "{h0} {h30} {h90}");
        // The quadriceps at 1 kN pull the tibia forward near extension.
        assert!(t.muscle_shear_n(10.0, 1000.0, 0.0) > 150.0 && t.muscle_shear_n(10.0, 0.0, 1000.0) < 0.0);
    }

    #[test]
    fn tendon_angles() {
        let t = TendonAngles::parse("# src\nknee_flexion_deg,patellar_tendon_angle_deg,hamstring_angle_deg\n0,20,10\n90,0,50\n", "t.csv")
            .unwrap();
        let s = t.muscle_shear_n(45.0, 1000.0, 0.0);
        assert!((s - 1000.0 * 10f64.to_radians().sin()).abs() < 1e-9);
        let h = t.muscle_shear_n(90.0, 0.0, 1000.0);
        assert!((h + 1000.0 * 50f64.to_radians().sin()).abs() < 1e-9);
        assert!(TendonAngles::parse("a,b,c\n", "t.csv").unwrap_err().contains("header"));
        assert!(
            TendonAngles::parse("knee_flexion_deg,patellar_tendon_angle_deg,hamstring_angle_deg\n10,1,1\n5,1,1\n", "t.csv")
                .unwrap_err()
                .contains("increase")
        );
    }
}
