//! ACL bundle geometry: the Lenhart et al. (2015) knee's ACL fibres placed
//! in the subject's thigh and shank.
//!
//! **Mapping.** The fibres' femoral points are given in Lenhart's
//! `femur_distal_r` frame and the tibial points in `tibia_proximal_r`
//! (`data/knee/acl_lenhart2015.csv`). Both frames have OpenSim axes — X
//! anterior, Y superior, Z to the right — which are the ISB axes of our
//! thigh and shank anatomical frames, and both sit at the knee joint centre
//! (they coincide when the knee's six coordinates are zero). So a femoral
//! point p_f is at `K + R_thigh·(s·p_f)` in the lab and a tibial point p_t at
//! `K_t + R_shank·(s·p_t)`, with K the knee centre carried by the thigh and
//! K_t the tibia's knee centre (see [`Translation`]).
//!
//! Why no coupled translation (such as the Delp 1990 knee's tibia path in
//! Gait2392): that path moves a tibial origin at the plateau, while
//! Lenhart's frames sit at the condyles' centre ~21 mm above it; applying one
//! model's translation to the other's frames stretches the ACL by some 30 %
//! at 75° flexion, an artefact of the mismatch, not a strain. On the left knee the
//! points are mirrored (z → −z), since our Z points right on both legs.
//!
//! **Scaling.** s = the subject's femur length (hip to knee centre in the
//! static trial) / Lenhart's (0.37423 m, the femur_r origin at the hip
//! centre to femur_distal_r). Strain with the rest length taken from the
//! static trial does not depend on s; strain against a given rest length
//! (Xu et al. 2024's 30 and 23.36 mm) does.
//!
//! **Bundle length** is the mean length of its six fibres (Lenhart's
//! fibres at the neutral pose: anteromedial 29.0 mm, posterolateral
//! 24.4 mm; Xu et al. 2024's rest lengths are 30 and 23.36 mm).

use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use stance_kinematics::jcs::Side;

/// Lenhart's femur length (m): |femur_r → femur_distal_r offset|.
pub const LENHART_FEMUR_LENGTH_M: f64 = 0.374_231;

const LENHART_CSV: &str = include_str!("../../../data/knee/acl_lenhart2015.csv");

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BundleId {
    Anteromedial = 0,
    Posterolateral = 1,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Fibre {
    pub name: String,
    pub bundle: BundleId,
    /// Femoral attachment, right knee, femoral frame at the knee centre (m).
    pub femur: Vector3<f64>,
    /// Tibial attachment, right knee, tibial frame at the knee centre (m).
    pub tibia: Vector3<f64>,
}

#[derive(Debug, thiserror::Error)]
pub enum GeometryError {
    #[error("{source_name}: {message}")]
    Table { source_name: String, message: String },
}

fn table_err(source_name: &str, message: impl Into<String>) -> GeometryError {
    GeometryError::Table { source_name: source_name.into(), message: message.into() }
}

fn records(text: &str, source_name: &str, columns: &[&str]) -> Result<Vec<csv::StringRecord>, GeometryError> {
    let body: String = text.lines().filter(|l| !l.starts_with('#')).map(|l| format!("{l}\n")).collect();
    let mut rdr = csv::Reader::from_reader(body.as_bytes());
    let header = rdr.headers().map_err(|e| table_err(source_name, e.to_string()))?.clone();
    for (i, c) in columns.iter().enumerate() {
        if header.get(i) != Some(*c) {
            return Err(table_err(
                source_name,
                format!("column {} must be `{c}` (found {:?}); expected columns {columns:?}", i + 1, header.get(i)),
            ));
        }
    }
    rdr.records().map(|r| r.map_err(|e| table_err(source_name, e.to_string()))).collect()
}

fn number(r: &csv::StringRecord, i: usize, source_name: &str, column: &str) -> Result<f64, GeometryError> {
    let v = r.get(i).unwrap_or("");
    let x: f64 = v.trim().parse().map_err(|_| table_err(source_name, format!("`{column}` = `{v}` is not a number")))?;
    if !x.is_finite() {
        return Err(table_err(source_name, format!("`{column}` = {x} is not finite")));
    }
    Ok(x)
}

/// Parses a fibre table (the columns of `data/knee/acl_lenhart2015.csv`).
pub fn parse_fibres(text: &str, source_name: &str) -> Result<Vec<Fibre>, GeometryError> {
    let cols = ["fibre", "bundle", "femur_x_m", "femur_y_m", "femur_z_m", "tibia_x_m", "tibia_y_m", "tibia_z_m"];
    let mut out = Vec::new();
    for r in records(text, source_name, &cols)? {
        let bundle = match r.get(1) {
            Some("am") => BundleId::Anteromedial,
            Some("pl") => BundleId::Posterolateral,
            other => return Err(table_err(source_name, format!("bundle {other:?}: expected `am` or `pl`"))),
        };
        let v = |k: usize| number(&r, k, source_name, cols[k]);
        let (femur, tibia) = (Vector3::new(v(2)?, v(3)?, v(4)?), Vector3::new(v(5)?, v(6)?, v(7)?));
        if femur.norm() > 0.1 || tibia.norm() > 0.1 {
            return Err(table_err(
                source_name,
                format!("fibre {}: attachments more than 10 cm from the knee centre; coordinates must be metres", &r[0]),
            ));
        }
        out.push(Fibre { name: r[0].to_string(), bundle, femur, tibia });
    }
    for b in [BundleId::Anteromedial, BundleId::Posterolateral] {
        if !out.iter().any(|f| f.bundle == b) {
            return Err(table_err(source_name, format!("no fibre of the {b:?} bundle")));
        }
    }
    Ok(out)
}

/// The committed Lenhart 2015 fibres.
pub fn lenhart2015() -> Vec<Fibre> {
    parse_fibres(LENHART_CSV, "data/knee/acl_lenhart2015.csv").expect("committed table is valid")
}

/// A fibre table from a file.
pub fn load_fibres(path: &Path) -> Result<Vec<Fibre>, GeometryError> {
    let text = std::fs::read_to_string(path).map_err(|e| table_err(&path.display().to_string(), e.to_string()))?;
    parse_fibres(&text, &path.display().to_string())
}

/// Where the tibia's knee centre is relative to the femur's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Translation {
    /// The two coincide: rotations about the knee centre only. Lenhart's
    /// frames sit at the femoral condyles' centre, near the flexion axis, so
    /// this is a knee rolling without translating.
    None,
    /// As the marker clusters give it: the shank's knee centre against the
    /// thigh's. Skin-marker tibiofemoral translations are mostly soft-tissue
    /// artefact (errors as large as the motion itself), so use with care.
    Measured,
}

/// The knee's relative pose: the tibia's axes in the femur's, and the
/// tibia's knee centre in femoral axes from the femur's (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KneePose {
    pub rotation: Matrix3<f64>,
    pub translation: Vector3<f64>,
}

/// Mean fibre length per bundle (m): [anteromedial, posterolateral].
pub fn bundle_lengths(fibres: &[Fibre], pose: &KneePose, side: Side, scale: f64) -> [f64; 2] {
    let mirror = |v: Vector3<f64>| if side == Side::Left { Vector3::new(v.x, v.y, -v.z) } else { v };
    let mut sum = [0.0; 2];
    let mut n = [0usize; 2];
    for f in fibres {
        let femur = mirror(f.femur) * scale;
        let tibia = pose.translation + pose.rotation * (mirror(f.tibia) * scale);
        sum[f.bundle as usize] += (tibia - femur).norm();
        n[f.bundle as usize] += 1;
    }
    [sum[0] / n[0] as f64, sum[1] / n[1] as f64]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    fn pose(r: Matrix3<f64>) -> KneePose {
        KneePose { rotation: r, translation: Vector3::zeros() }
    }

    #[test]
    fn neutral_lengths_are_lenharts() {
        let f = lenhart2015();
        assert_eq!(f.len(), 12);
        let [am, pl] = bundle_lengths(&f, &pose(Matrix3::identity()), Side::Right, 1.0);
        // At the neutral pose the frames coincide: each fibre's length is the
        // distance between its two attachment points as tabulated.
        let mean = |b: BundleId| {
            let d: Vec<f64> = f.iter().filter(|x| x.bundle == b).map(|x| (x.tibia - x.femur).norm()).collect();
            d.iter().sum::<f64>() / d.len() as f64
        };
        assert!((am - mean(BundleId::Anteromedial)).abs() < 1e-15 && (pl - mean(BundleId::Posterolateral)).abs() < 1e-15, "{am} {pl}");
        // Mirrored left knee: the same lengths.
        let [aml, pll] = bundle_lengths(&f, &pose(Matrix3::identity()), Side::Left, 1.0);
        assert!((aml - am).abs() < 1e-15 && (pll - pl).abs() < 1e-15);
        // Scaling scales lengths.
        let [am2, _] = bundle_lengths(&f, &pose(Matrix3::identity()), Side::Right, 1.1);
        assert!((am2 - 1.1 * am).abs() < 1e-15);
    }

    /// A hand-derivable case: one fibre from the knee centre to a tibial
    /// point straight below and in front; flexion by θ about Z (the tibia
    /// swings back: rotation by −θ) leaves its length unchanged, since the
    /// femoral end is on the axis; a femoral end off the axis gives the law
    /// of cosines.
    #[test]
    fn analytic_flexion_and_valgus() {
        let (d, a) = (0.02, 0.015);
        let fibre = |femur: Vector3<f64>| {
            vec![
                Fibre { name: "t".into(), bundle: BundleId::Anteromedial, femur, tibia: Vector3::new(a, -d, 0.0) },
                Fibre { name: "u".into(), bundle: BundleId::Posterolateral, femur, tibia: Vector3::new(a, -d, 0.0) },
            ]
        };
        let theta = 40f64.to_radians();
        let flex = Rotation3::from_axis_angle(&Vector3::z_axis(), -theta).into_inner();
        let on_axis = fibre(Vector3::zeros());
        let [l0, _] = bundle_lengths(&on_axis, &pose(flex), Side::Right, 1.0);
        assert!((l0 - (a * a + d * d).sqrt()).abs() < 1e-15);
        // Femoral end 5 mm posterior of the axis: |p_t(θ) − p_f| by the law
        // of cosines with the angle between them.
        let pf = Vector3::new(-0.005, 0.0, 0.0);
        let [l, _] = bundle_lengths(&fibre(pf), &pose(flex), Side::Right, 1.0);
        let r = (a * a + d * d).sqrt();
        let phi0 = (-d).atan2(a); // angle of the tibial point, from +X
        let phi = phi0 - theta;
        let expected = (r * r + 0.005f64.powi(2) - 2.0 * r * 0.005 * (phi - std::f64::consts::PI).cos()).sqrt();
        assert!((l - expected).abs() < 1e-15, "{l} vs {expected}");
        // Valgus of the right knee: the tibia rotated about +X by −β, its
        // distal end lateral, takes the tibial point's (y, z) = (−d, 0) to
        // (−d cos β, d sin β); the femoral end is 5 mm lateral (+Z).
        let beta = 8f64.to_radians();
        let valgus = Rotation3::from_axis_angle(&Vector3::x_axis(), -beta).into_inner();
        let pf = Vector3::new(0.0, 0.0, 0.005);
        let [l, _] = bundle_lengths(&fibre(pf), &pose(valgus), Side::Right, 1.0);
        let pt = Vector3::new(a, -d * beta.cos(), d * beta.sin());
        assert!((l - (pt - pf).norm()).abs() < 1e-15);
    }

    #[test]
    fn bad_fibre_tables_are_named() {
        let e = parse_fibres("fibre,bundle\nx,am\n", "f.csv").unwrap_err().to_string();
        assert!(e.contains("f.csv") && e.contains("femur_x_m"), "{e}");
        let mm = "fibre,bundle,femur_x_m,femur_y_m,femur_z_m,tibia_x_m,tibia_y_m,tibia_z_m\nA,am,1,3,2,16,-20,-5\nB,pl,1,3,2,16,-20,-5\n";
        assert!(parse_fibres(mm, "f.csv").unwrap_err().to_string().contains("metres"));
        let one = "fibre,bundle,femur_x_m,femur_y_m,femur_z_m,tibia_x_m,tibia_y_m,tibia_z_m\nA,am,0.001,0.003,0.002,0.016,-0.02,-0.005\n";
        assert!(parse_fibres(one, "f.csv").unwrap_err().to_string().contains("Posterolateral"));
    }
}
