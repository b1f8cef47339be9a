//! Known truth: a Pinocchio-driven leg (tests/reference/leg_truth.py, pin
//! 4.1.0) with markers rigidly attached and a known ground reaction, written
//! as C3D. Our chain — import, static calibration, cluster tracking, frames,
//! angles, derivatives, Newton–Euler — must recover the true angles to
//! 0.5°, moments and powers to 2 % of their peaks. (No filtering: the
//! motion is smooth; 100 Hz central differences.)

use std::path::Path;

use stance_dynamics::limb::{GroundLoad, leg_kinetics};
use stance_kinematics::Vector3;
use stance_kinematics::inertia::Sex;
use stance_kinematics::jcs::Side;
use stance_kinematics::markerset::MarkerSet;
use stance_kinematics::model::{Trajectories, calibrate, joint_angles, limb_frames};
use stance_table::Table;

mod common;

fn dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/reference/fixtures/leg_truth")
}

fn imported(name: &str) -> stance_import::Imported {
    let opts = stance_import::ImportOptions::new("truth", name);
    stance_import::import(&dir().join(format!("{name}.c3d")), &opts).unwrap()
}

fn trajectories(i: &stance_import::Imported) -> Trajectories {
    let table = Table { path: "truth".into(), batch: i.markers.clone(), table_name: Some("markers".into()), provenance: None };
    Trajectories::from_table(&table).unwrap()
}

fn vec3(v: &serde_json::Value) -> Option<Vector3<f64>> {
    let a = v.as_array()?;
    Some(Vector3::new(a[0].as_f64()?, a[1].as_f64()?, a[2].as_f64()?))
}

#[test]
fn recovers_pinocchios_angles_moments_and_powers() {
    let truth: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir().join("truth.json")).unwrap()).unwrap();
    let pf = &truth["per_frame"];
    let set = MarkerSet::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/markersets/lasem.toml")).unwrap();
    let model = calibrate(&trajectories(&imported("static")), "static", &set, &[Side::Right]).unwrap();
    let landing = imported("landing");
    let t = trajectories(&landing);
    assert_eq!(t.frames, 120);
    let frames = limb_frames(&model, Side::Right, &t);
    let angles = joint_angles(&model, Side::Right, &t);
    // The ground reaction as imported from the plate, at analog sample 10·f.
    let forces = Table { path: "truth".into(), batch: landing.forces.clone(), table_name: Some("forces".into()), provenance: None };
    let (fx, fy, fz) = (forces.f64("fx_n").unwrap(), forces.f64("fy_n").unwrap(), forces.f64("fz_n").unwrap());
    let (cx, cy, cz, tz) =
        (forces.f64("cop_x_m").unwrap(), forces.f64("cop_y_m").unwrap(), forces.f64("cop_z_m").unwrap(), forces.f64("tz_nm").unwrap());
    use arrow_array::Array;
    let ground: Vec<Option<GroundLoad>> = (0..t.frames)
        .map(|f| {
            let s = 10 * f;
            (fz.value(s) > 10.0 && cx.is_valid(s)).then(|| GroundLoad {
                force: Vector3::new(fx.value(s), fy.value(s), fz.value(s)),
                cop: Vector3::new(cx.value(s), cy.value(s), cz.value(s)),
                free_moment_z: tz.value(s),
            })
        })
        .collect();
    // The imported ground reaction is the true one.
    for (f, g) in ground.iter().enumerate() {
        if let (Some(g), Some(true_f)) = (g, vec3(&pf["grf"]["force_n"][f])) {
            assert!((g.force - true_f).norm() < 1e-3, "frame {f}: GRF {:?} vs {:?}", g.force, true_f);
            let true_cop = vec3(&pf["grf"]["cop_m"][f]).unwrap();
            assert!((g.cop - true_cop).norm() < 1e-5, "frame {f}: COP");
        }
    }
    let segments = stance_kinematics::subject::leg_segments(&model, Side::Right, Sex::Male).unwrap();
    // Masses and inertias as the reference built its Pinocchio bodies (the
    // foot long along its X axis).
    let geometry = stance_dynamics::limb::geometry(&segments, 75.0);
    for (k, name) in ["thigh", "shank", "foot"].iter().enumerate() {
        let s = &truth["model"]["segments"][name];
        let g = &geometry[k];
        assert!((g.mass_kg - s["mass_kg"].as_f64().unwrap()).abs() < 1e-9, "{name} mass");
        let want = vec3(&s["inertia_com_diag_xyz_kgm2"]).unwrap();
        assert!(
            (g.inertia_local.diagonal() - want).norm() <= 1e-6 * want.norm(),
            "{name} inertia {:?} vs {want:?}",
            g.inertia_local.diagonal()
        );
        assert!((g.inertia_local - nalgebra::Matrix3::from_diagonal(&g.inertia_local.diagonal())).norm() == 0.0);
    }
    let kinetics = leg_kinetics(&frames, &ground, t.rate_hz, 75.0, &segments);
    let joints = ["hip", "knee", "ankle"];
    let mut worst_angle = 0.0f64;
    let mut compared = 0;
    for f in 0..t.frames {
        let a = angles[f].expect("every frame tracked");
        for (j, name) in joints.iter().enumerate() {
            for k in 0..3 {
                let want = pf["angles_deg"][name][f][k].as_f64().unwrap();
                worst_angle = worst_angle.max((a[j][k] - want).abs());
            }
        }
    }
    assert!(worst_angle <= 0.5, "angles off by {worst_angle}°");
    let mut report = Vec::new();
    for (j, name) in joints.iter().enumerate() {
        let truth_m: Vec<Vector3<f64>> = (0..t.frames).map(|f| vec3(&pf["moment_distal_nm"][name][f]).unwrap()).collect();
        let truth_p: Vec<f64> = (0..t.frames).map(|f| pf["power_w"][name][f].as_f64().unwrap()).collect();
        let peak_m = truth_m.iter().map(|m| m.norm()).fold(0.0, f64::max);
        let peak_p = truth_p.iter().map(|p| p.abs()).fold(0.0, f64::max);
        let (mut worst_m, mut worst_p) = (0.0f64, 0.0f64);
        for f in 0..t.frames {
            let Some(k) = kinetics[f] else { continue };
            let jk = match j {
                0 => k.hip,
                1 => k.knee,
                _ => k.ankle,
            };
            worst_m = worst_m.max((jk.moment_distal - truth_m[f]).norm());
            worst_p = worst_p.max((jk.power - truth_p[f]).abs());
            compared += 1;
        }
        report.push(format!(
            "{name}: moment {:.2} % of its {peak_m:.0} N·m peak, power {:.2} % of its {peak_p:.0} W peak",
            100.0 * worst_m / peak_m,
            100.0 * worst_p / peak_p
        ));
        assert!(worst_m <= 0.02 * peak_m, "{name}: moment off by {worst_m} N·m (peak {peak_m})");
        assert!(worst_p <= 0.02 * peak_p, "{name}: power off by {worst_p} W (peak {peak_p})");
    }
    assert!(compared > 3 * 100, "{compared}");
    // Energies over the landing phase (initial contact to maximum knee
    // flexion), ours against the truth's sagittal powers on the same frames.
    let frame_time: Vec<f64> = (0..t.frames).map(|f| f as f64 / t.rate_hz).collect();
    let fzv: Vec<f64> = (0..fz.len()).map(|s| fz.value(s)).collect();
    let times: Vec<f64> = (0..fz.len()).map(|s| s as f64 / 1000.0).collect();
    let ic = stance_dynamics::landing::initial_contact(&fzv, &times, 10.0, 10).unwrap();
    let vgrf: Vec<f64> = (0..t.frames).map(|f| fz.value(10 * f)).collect();
    let m = stance_dynamics::landing::landing_metrics(Side::Right, &frame_time, &angles, &kinetics, &vgrf, ic, 75.0).unwrap();
    let (f0, f1) = (frame_time.iter().position(|x| *x >= ic).unwrap(), frame_time.iter().position(|x| *x >= m.landing_end_time_s).unwrap());
    let dissipated = |name: &str| -> f64 {
        let p: Vec<f64> = (f0..=f1).map(|f| pf["sagittal_power_w"][name][f].as_f64().unwrap().min(0.0)).collect();
        -p.windows(2).map(|w| 0.5 * (w[0] + w[1]) / t.rate_hz).sum::<f64>() / 75.0
    };
    for (name, ours) in [("hip", m.hip_energy_j_kg), ("knee", m.knee_energy_j_kg), ("ankle", m.ankle_energy_j_kg)] {
        let want = dissipated(name);
        eprintln!("{name} energy dissipation: ours {ours:.4} J/kg, truth {want:.4} J/kg");
        assert!((ours - want).abs() <= 0.02 * want.max(0.01), "{name}: {ours} vs {want}");
    }
    eprintln!("angles within {worst_angle:.2e}°; {}", report.join("; "));
}

/// Write the tables to `dir`, the subject model and poses as
/// `stance-kinematics` writes them, and run `stance-id` on them (75 kg, male).
fn run_stance_id(
    dir: &Path,
    static_markers: &arrow_array::RecordBatch,
    markers: &arrow_array::RecordBatch,
    forces: &arrow_array::RecordBatch,
) -> std::process::Output {
    let prov = stance_table::Provenance::new("test", "0", serde_json::json!({}));
    let write = |name: &str, schema: &stance_table::TableSchema, b: &arrow_array::RecordBatch| {
        let p = dir.join(name);
        stance_table::write_table(&p, schema, b, &prov).unwrap();
        p
    };
    let sm = write("static_markers.parquet", &stance_table::schema::MARKERS, static_markers);
    let dm = write("markers.parquet", &stance_table::schema::MARKERS, markers);
    let df = write("forces.parquet", &stance_table::schema::FORCES, forces);
    let set = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/markersets/lasem.toml");
    let (model, segments, poses) = common::model_and_poses(dir, &sm, &dm, &set, Sex::Male, &[]);
    std::process::Command::new(env!("CARGO_BIN_EXE_stance-id"))
        .arg("--poses")
        .arg(&poses)
        .arg("--subject-model")
        .arg(&model)
        .arg("--segments")
        .arg(&segments)
        .arg("--forces")
        .arg(&df)
        .args(["--mass-kg", "75"])
        .arg("--out")
        .arg(dir.join("k.parquet"))
        .arg("--out-metrics")
        .arg(dir.join("m.parquet"))
        .output()
        .unwrap()
}

/// The stage itself on the same recording: one instrumented leg is enough.
#[test]
fn stance_id_runs_on_a_one_legged_recording() {
    let tmp = std::env::temp_dir().join(format!("stance-truth-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let (st, la) = (imported("static"), imported("landing"));
    let o = run_stance_id(&tmp, &st.markers, &la.markers, &la.forces);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m = stance_table::read_table(&tmp.join("m.parquet")).unwrap();
    assert_eq!(m.str("side").unwrap().value(0), "R");
    assert!((m.f64("ic_time_s").unwrap().value(0) - 0.1).abs() < 0.01);
    std::fs::remove_dir_all(&tmp).unwrap();
}

/// The same recording with a mirrored left leg standing 8 cm beside the
/// right one, on the same plate: stance-id refuses to guess which foot loads it.
#[test]
fn two_feet_on_one_plate_is_an_error() {
    use arrow_array::{Array, ArrayRef, Float64Array, RecordBatch, StringArray};
    use std::sync::Arc;
    let tmp = std::env::temp_dir().join(format!("stance-twofeet-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    // Mirror every right-leg marker about the plane y = y_heel + 0.04 m.
    let with_left = |b: &RecordBatch| -> RecordBatch {
        let t = Table { path: "x".into(), batch: b.clone(), table_name: Some("markers".into()), provenance: None };
        let (label, y) = (t.str("marker").unwrap(), t.f64("y_m").unwrap());
        let heel = (0..t.num_rows()).find(|&i| label.value(i) == "RHEEL" && y.is_valid(i)).unwrap();
        let plane = y.value(heel) + 0.04;
        let rows: Vec<usize> = (0..t.num_rows()).filter(|&i| label.value(i).starts_with('R') && label.value(i) != "RASI").collect();
        let idx = arrow_array::UInt32Array::from(rows.iter().map(|&i| i as u32).collect::<Vec<_>>());
        let mut cols: Vec<ArrayRef> = b.columns().iter().map(|c| arrow_select::take::take(c.as_ref(), &idx, None).unwrap()).collect();
        cols[2] = Arc::new(StringArray::from(rows.iter().map(|&i| format!("L{}", &label.value(i)[1..])).collect::<Vec<_>>()));
        cols[6] = Arc::new(Float64Array::from(rows.iter().map(|&i| y.is_valid(i).then(|| 2.0 * plane - y.value(i))).collect::<Vec<_>>()));
        let extra = RecordBatch::try_new(b.schema(), cols).unwrap();
        arrow_select::concat::concat_batches(&b.schema(), [b, &extra]).unwrap()
    };
    let (st, la) = (imported("static"), imported("landing"));
    let o = run_stance_id(&tmp, &with_left(&st.markers), &with_left(&la.markers), &la.forces);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("both feet are over its centre of pressure"), "{err}");
    assert!(!tmp.join("m.parquet").exists());
    std::fs::remove_dir_all(&tmp).unwrap();
}
