//! The Plug-in Gait marker set on Vicon's own Plug-in Gait recordings
//! (BTKData PiG_Calibration-FlatFoot-Full static, PiG_Motion-FlatFoot-Full
//! walking), against the model outputs Vicon Nexus stored in the same files:
//! the femur and tibia origins RFEO/LFEO (knee centre) and RTIO/LTIO (ankle
//! centre) and the Hip/Knee/AnkleAngles. Plug-in Gait's hip centre is the
//! Davis regression and ours Harrington's, and its ankle angles carry static
//! offsets, so the angles agree up to a small constant offset.

use std::path::Path;

use stance_kinematics::jcs::Side;
use stance_kinematics::markerset::MarkerSet;
use stance_kinematics::model::{Measurements, calibrate_with, joint_angles, limb_frames};

mod common;
use common::{pearson, trajectories};

fn measurements(c: &stance_c3d::C3d) -> Measurements {
    let mut m = Measurements::new();
    for (side, prefix) in [("right", "R"), ("left", "L")] {
        for (name, param) in [("knee_width", "KneeWidth"), ("ankle_width", "AnkleWidth")] {
            let mm = c.parameters.number("PROCESSING", &format!("{prefix}{param}")).unwrap();
            m.insert(format!("{side}_{name}"), mm / 1e3);
        }
    }
    m
}

#[test]
fn plugin_gait_set_follows_vicons_model() {
    let Some(dir) = stance_table::testdata::shared_data("c3d/BTKData/C3DSamples/PiG") else {
        return;
    };
    let set = MarkerSet::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/markersets/plugin_gait_lower.toml")).unwrap();
    let stat = stance_c3d::read_file(&dir.join("PiG_Calibration-FlatFoot-Full.c3d")).unwrap();
    let sides = [Side::Right, Side::Left];
    let st = trajectories(&stat);
    let m = measurements(&stat);
    // Without the widths the chord cannot be placed: a clear error.
    let err = calibrate_with(&st, "static", &set, &sides, &Measurements::new()).unwrap_err().to_string();
    assert!(err.contains("knee_width") && err.contains("--measurement"), "{err}");
    let model = calibrate_with(&st, "static", &set, &sides, &m).unwrap();

    // Joint centres in the static trial against Vicon's segment origins.
    for (side, p) in [(Side::Right, 'R'), (Side::Left, 'L')] {
        let frames = limb_frames(&model, side, &st);
        for (ours, theirs, tol) in [("knee", format!("{p}FEO"), 0.015), ("ankle", format!("{p}TIO"), 0.015)] {
            let k = stat.points.labels.iter().position(|l| *l == theirs).unwrap();
            let to_m = 1e-3;
            let mut d = Vec::new();
            for (f, l) in frames.iter().enumerate() {
                let i = stat.points.index(f, k);
                if let (Some(l), true) = (l, stat.points.residual[i] >= 0.0) {
                    let v = stat.points.xyz[i];
                    let vicon = stance_kinematics::Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64) * to_m;
                    let c = if ours == "knee" { l.knee_centre } else { l.ankle_centre };
                    d.push((c - vicon).norm());
                }
            }
            let mean = d.iter().sum::<f64>() / d.len() as f64;
            eprintln!("{p} {ours} centre vs {theirs}: mean distance {:.1} mm over {} frames", mean * 1e3, d.len());
            assert!(!d.is_empty() && mean < tol, "{p} {ours}: {mean} m from Vicon's");
        }
    }

    let walk = stance_c3d::read_file(&dir.join("PiG_Motion-FlatFoot-Full.c3d")).unwrap();
    let t = trajectories(&walk);
    for (side, p) in [(Side::Right, 'R'), (Side::Left, 'L')] {
        let ours = joint_angles(&model, side, &t);
        for (j, joint) in ["Hip", "Knee", "Ankle"].iter().enumerate() {
            let name = format!("{p}{joint}Angles");
            let k = walk.points.labels.iter().position(|l| *l == name).unwrap();
            for plane in 0..3 {
                let (mut a, mut b) = (Vec::new(), Vec::new());
                for (f, o) in ours.iter().enumerate() {
                    let i = walk.points.index(f, k);
                    if let (Some(o), true) = (o, walk.points.residual[i] >= 0.0) {
                        a.push(o[j][plane]);
                        b.push(walk.points.xyz[i][plane] as f64);
                    }
                }
                let r = pearson(&a, &b);
                let offset = a.iter().zip(&b).map(|(x, y)| x - y).sum::<f64>() / a.len() as f64;
                let rms = (a.iter().zip(&b).map(|(x, y)| (x - y - offset).powi(2)).sum::<f64>() / a.len() as f64).sqrt();
                eprintln!("{name}[{plane}]: {} frames, r = {r:.3}, offset {offset:.1}°, rms after offset {rms:.1}°", a.len());
                assert!(a.len() > 200, "{name}: too few frames");
                // Measured: sagittal r ≥ 0.991, offsets ≤ 2.6°, rms ≤ 1.0°; all
                // planes rms ≤ 1.7° and offsets ≤ 3.2° (Plug-in Gait's ankle
                // frontal angle is nearly constant, so its r means nothing).
                if plane == 0 {
                    assert!(r > 0.99 && rms < 1.5 && offset.abs() < 3.0, "{name} sagittal: r {r}, offset {offset}, rms {rms}");
                }
                assert!(rms < 2.5 && offset.abs() < 4.0, "{name}[{plane}]: offset {offset}, rms {rms}");
            }
        }
    }
}
