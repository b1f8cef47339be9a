//! `stance-id` with the Plug-in Gait marker set on Vicon's own Plug-in Gait
//! walking trial (BTKData PiG_Motion-FlatFoot-Full, static
//! PiG_Calibration-FlatFoot-Full), against the joint moments Vicon Nexus
//! computed and stored in the same file (RKneeMoment etc.).

use std::path::Path;
use std::process::Command;

use stance_table::read_table;

mod common;
use common::{model_and_poses, prepare};
use stance_kinematics::inertia::Sex;

#[test]
fn moments_follow_vicons_plugin_gait() {
    let Some(base) = stance_table::testdata::shared_data("c3d/BTKData/C3DSamples/PiG") else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("stance-id-pig-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (sm, _) = prepare(&dir, "BELT_C", "static", &base.join("PiG_Calibration-FlatFoot-Full.c3d"));
    let walk = base.join("PiG_Motion-FlatFoot-Full.c3d");
    let (dm, df) = prepare(&dir, "BELT_C", "walk", &walk);
    let set = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/markersets/plugin_gait_lower.toml");
    // PROCESSING:RKneeWidth, RAnkleWidth and Bodymass of the recording.
    let (model, segments, poses) = model_and_poses(&dir, &sm, &dm, &set, Sex::Female, &["knee_width=0.105", "ankle_width=0.055"]);
    let o = Command::new(env!("CARGO_BIN_EXE_stance-id"))
        .arg("--poses")
        .arg(&poses)
        .arg("--subject-model")
        .arg(&model)
        .arg("--segments")
        .arg(&segments)
        .arg("--forces")
        .arg(&df)
        .args(["--mass-kg", "47.5"])
        .arg("--out")
        .arg(dir.join("k.parquet"))
        .arg("--out-metrics")
        .arg(dir.join("m.parquet"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let k = read_table(&dir.join("k.parquet")).unwrap();
    let c = stance_c3d::read_file(&walk).unwrap();
    let (side, frame) = (k.str("side").unwrap(), k.i64("frame").unwrap());
    let landing = side.value(0).chars().next().unwrap();
    // (joint, our axis, Plug-in Gait component, expected sign of r): ours
    // are internal moments on the distal segment's ISB axes (Z to the
    // right on both sides), Plug-in Gait's are clinical components
    // (sagittal, frontal, transverse) with its own left-side mirroring.
    let pairs = [
        ("hip", "z", 0, -1.0),
        ("knee", "z", 0, 1.0),
        ("ankle", "z", 0, -1.0),
        ("hip", "x", 1, 1.0),
        ("knee", "x", 1, 1.0),
        ("ankle", "x", 1, 1.0),
    ];
    for (joint, axis, theirs, sign) in pairs {
        let name = format!("{landing}{}Moment", [joint[..1].to_uppercase(), joint[1..].to_string()].concat());
        let kk = c.points.labels.iter().position(|l| *l == name).unwrap();
        let col = k.f64(&format!("{joint}_moment_{axis}_nm_kg")).unwrap();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for r in 0..k.num_rows() {
            use arrow_array::Array;
            let i = c.points.index(frame.value(r) as usize, kk);
            if side.value(r).starts_with(landing) && !col.is_null(r) && c.points.residual[i] >= 0.0 {
                a.push(col.value(r));
                // Plug-in Gait stores N mm/kg.
                b.push(c.points.xyz[i][theirs] as f64 / 1e3);
            }
        }
        let r = sign * common::pearson(&a, &b);
        let peak = |v: &[f64]| v.iter().fold(0f64, |m, x| m.max(x.abs()));
        let ratio = peak(&a) / peak(&b);
        eprintln!(
            "{name}[{theirs}] vs our {joint}_moment_{axis}: {} frames, r = {r:.3}, peak {:.2} vs {:.2} N m/kg",
            a.len(),
            peak(&a),
            peak(&b)
        );
        // Measured: r 0.954–0.999, peaks within 22 % (the hip centres and
        // segment parameters differ: Harrington and de Leva here, Davis and
        // Dempster in Plug-in Gait).
        assert!(a.len() > 200 && r > 0.95 && (0.75..1.25).contains(&ratio), "{name}: r {r}, peak ratio {ratio}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
