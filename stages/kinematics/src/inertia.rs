//! Segment inertial parameters: de Leva (1996), "Adjustments to
//! Zatsiorsky–Seluyanov's segment inertia parameters", J. Biomech.
//! 29(9):1223–1230, Table 4, as tabulated by BMClab
//! (`../shared/data/anthropometry/BSP{male,female}_ZdeLeva.txt`, CC BY 4.0).
//!
//! Thigh HJC→KJC, shank KJC→AJC, foot HEEL→TTIP; mass as a fraction of body
//! mass; centre of mass as a fraction of the segment length from the first
//! endpoint; radii of gyration as fractions of the length about the sagittal
//! (medio-lateral) axis, the transverse (antero-posterior) axis and the long
//! axis.
//!
//! Where the two BMClab files seem to disagree on the male shank centre of
//! mass (43.95 % vs 44.59 %), they describe different endpoints: 43.95 % is
//! the shank from the knee to the **ankle joint centre** (KJC–AJC), 44.59 %
//! from the knee to the lateral malleolus (KJC–LMAL, de Leva's "Shank 2").
//! stance's ankle centre is the malleoli midpoint, so it uses KJC–AJC:
//! 43.95 % (male), 43.52 % (female).

use nalgebra::{Matrix3, Vector3};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentParameters {
    pub mass_fraction: f64,
    pub com_fraction: f64,
    pub rg_sagittal: f64,
    pub rg_transverse: f64,
    pub rg_longitudinal: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sex {
    Female,
    Male,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Segment {
    Thigh,
    Shank,
    Foot,
}

const fn p(mass_fraction: f64, com_fraction: f64, rg_sagittal: f64, rg_transverse: f64, rg_longitudinal: f64) -> SegmentParameters {
    SegmentParameters { mass_fraction, com_fraction, rg_sagittal, rg_transverse, rg_longitudinal }
}

/// de Leva (1996) Table 4.
pub fn de_leva(sex: Sex, segment: Segment) -> SegmentParameters {
    match (sex, segment) {
        (Sex::Male, Segment::Thigh) => p(0.1416, 0.4095, 0.329, 0.329, 0.149),
        (Sex::Male, Segment::Shank) => p(0.0433, 0.4395, 0.251, 0.246, 0.102),
        (Sex::Male, Segment::Foot) => p(0.0137, 0.4415, 0.257, 0.245, 0.124),
        (Sex::Female, Segment::Thigh) => p(0.1478, 0.3612, 0.369, 0.364, 0.162),
        (Sex::Female, Segment::Shank) => p(0.0481, 0.4352, 0.267, 0.263, 0.092),
        (Sex::Female, Segment::Foot) => p(0.0129, 0.4014, 0.299, 0.279, 0.139),
    }
}

/// The principal moments of inertia about the centre of mass, kg·m², in the
/// segment's own axes: X, Y, Z as the segment frames of
/// [`crate::model`] (and the simulation model's bodies) define them.
///
/// de Leva's radii of gyration are about the segment's long axis, the
/// medio-lateral axis (his "sagittal" radius, flexion–extension) and the
/// axis perpendicular to both (his "transverse" radius). The thigh's and
/// shank's long axis is their Y axis (ISB: Y proximal, Z right, X anterior),
/// so X takes the transverse radius; the foot's long axis is its X axis
/// (heel → metatarsal heads, Z right), so X takes the longitudinal radius and
/// its vertical Y axis the transverse one.
pub fn principal_moments(params: SegmentParameters, segment: Segment, mass_kg: f64, length_m: f64) -> Vector3<f64> {
    let i = |rg: f64| mass_kg * (rg * length_m).powi(2);
    let (long, transverse, sagittal) = (i(params.rg_longitudinal), i(params.rg_transverse), i(params.rg_sagittal));
    match segment {
        Segment::Thigh | Segment::Shank => Vector3::new(transverse, long, sagittal),
        Segment::Foot => Vector3::new(long, transverse, sagittal),
    }
}

/// Mass (kg) and inertia about the centre of mass in the segment's axes
/// ([`principal_moments`]), kg·m².
pub fn scaled(params: SegmentParameters, segment: Segment, body_mass_kg: f64, length_m: f64) -> (f64, Matrix3<f64>) {
    let m = params.mass_fraction * body_mass_kg;
    (m, Matrix3::from_diagonal(&principal_moments(params, segment, m, length_m)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table agrees with the BMClab files it was taken from.
    #[test]
    fn matches_the_shared_tables() {
        let Some(dir) = stance_table::testdata::shared_data("anthropometry") else {
            return;
        };
        for (file, sex) in [("BSPmale_ZdeLeva.txt", Sex::Male), ("BSPfemale_ZdeLeva.txt", Sex::Female)] {
            let text = std::fs::read_to_string(dir.join(file)).unwrap();
            for (name, segment) in [("Thigh", Segment::Thigh), ("Shank", Segment::Shank), ("Foot", Segment::Foot)] {
                let row: Vec<f64> = text
                    .lines()
                    .find(|l| l.split('\t').next() == Some(name))
                    .unwrap()
                    .split('\t')
                    .skip(2)
                    .map(|v| v.trim().parse().unwrap())
                    .collect();
                let q = de_leva(sex, segment);
                assert_eq!([q.mass_fraction, q.com_fraction, q.rg_sagittal, q.rg_transverse, q.rg_longitudinal], row[..5], "{file} {name}");
            }
        }
    }

    #[test]
    fn scaling() {
        let (m, i) = scaled(de_leva(Sex::Male, Segment::Shank), Segment::Shank, 80.0, 0.4);
        assert!((m - 3.464).abs() < 1e-12);
        assert!((i[(2, 2)] - 3.464 * (0.251f64 * 0.4).powi(2)).abs() < 1e-12);
    }

    /// The foot is long along X: its smallest moment is about X, and its
    /// vertical (Y) axis carries the transverse radius. Fails if the foot is
    /// scaled like the leg segments, long along Y.
    #[test]
    fn the_foot_is_long_along_x() {
        let p = de_leva(Sex::Male, Segment::Foot);
        let (m, i) = scaled(p, Segment::Foot, 80.0, 0.26);
        let d = i.diagonal();
        assert!(d.x < d.y && d.x < d.z, "{d:?}");
        assert!((d.x - m * (p.rg_longitudinal * 0.26f64).powi(2)).abs() < 1e-15);
        assert!((d.y - m * (p.rg_transverse * 0.26f64).powi(2)).abs() < 1e-15);
        let (_, shank) = scaled(de_leva(Sex::Male, Segment::Shank), Segment::Shank, 80.0, 0.4);
        let s = shank.diagonal();
        assert!(s.y < s.x && s.y < s.z, "{s:?}");
    }
}
