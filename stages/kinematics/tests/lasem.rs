//! Kinematics on the real LASEM single-leg drop jumps, against the joint
//! angles Vicon Nexus stored in the same files (RKneeAngles, RHipAngles,
//! RAnkleAngles: a different model — its own hip centre, axes and
//! offsets — so agreement is in shape, not to the degree).

use std::path::Path;

use stance_kinematics::jcs::Side;
use stance_kinematics::markerset::MarkerSet;
use stance_kinematics::model::{calibrate, joint_angles};

mod common;
use common::{pearson, trajectories};

#[test]
fn drop_jump_angles_follow_vicons() {
    let Some(dir) = stance_table::testdata::shared_data("c3d/psbiomech_lasem/Baseline") else {
        return;
    };
    let set = MarkerSet::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/markersets/lasem.toml")).unwrap();
    let stat = stance_c3d::read_file(&dir.join("FAILT01_static02.c3d")).unwrap();
    let model = calibrate(&trajectories(&stat), "static02", &set, &[Side::Right, Side::Left]).unwrap();
    eprintln!("pelvic width {:.3} m, depth {:.3} m", model.pelvic_width_m, model.pelvic_depth_m);
    assert!((0.18..0.32).contains(&model.pelvic_width_m));
    for trial in ["FAILT01_SLDJ01.c3d", "FAILT01_SLDJ02.c3d", "FAILT01_SLDJ03.c3d", "FAILT01_SLDJ04.c3d"] {
        let c = stance_c3d::read_file(&dir.join(trial)).unwrap();
        let t = trajectories(&c);
        let ours = joint_angles(&model, Side::Right, &t);
        for (j, name) in ["RHipAngles", "RKneeAngles", "RAnkleAngles"].iter().enumerate() {
            let k = c.points.labels.iter().position(|l| l == name).unwrap();
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for (f, o) in ours.iter().enumerate() {
                let i = c.points.index(f, k);
                if let (Some(o), true) = (o, c.points.residual[i] >= 0.0) {
                    a.push(o[j][0]);
                    b.push(c.points.xyz[i][0] as f64);
                }
            }
            let r = pearson(&a, &b);
            let offset = a.iter().zip(&b).map(|(x, y)| x - y).sum::<f64>() / a.len() as f64;
            let rms = (a.iter().zip(&b).map(|(x, y)| (x - y - offset).powi(2)).sum::<f64>() / a.len() as f64).sqrt();
            let (lo, hi) = (a.iter().fold(f64::MAX, |m, v| m.min(*v)), a.iter().fold(f64::MIN, |m, v| m.max(*v)));
            eprintln!(
                "{trial} {name} sagittal: {} frames, r = {r:.3}, mean offset {offset:.1}°, rms after offset {rms:.1}°, ours {lo:.0}..{hi:.0}°",
                a.len()
            );
            assert!(a.len() > 100, "{trial}: too few tracked frames");
            // Measured on the four trials: r ≥ 0.993; mean offsets 0.4–1.4° (hip,
            // knee) and 7.5–8.0° (ankle: Vicon's foot takes its neutral from
            // the static trial, ours from the markers); 0.7–2.8° rms after it.
            assert!(r > 0.99, "{trial} {name}: r = {r}");
            let max_offset = if j == 2 { 10.0 } else { 3.0 };
            assert!(offset.abs() < max_offset && rms < 4.0, "{trial} {name}: offset {offset}, rms {rms}");
        }
    }
}
