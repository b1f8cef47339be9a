//! Frames per second of kinematics + inverse dynamics on a real drop jump
//! (LASEM SLDJ01, 693 frames, 84 markers): segment poses, frames, angles,
//! derivatives and Newton–Euler for one leg, in-process.
//!
//!     cargo bench -p stance-dynamics --bench landing

use std::path::Path;
use std::time::Instant;

use stance_dynamics::limb::leg_kinetics;
use stance_kinematics::inertia::Sex;
use stance_kinematics::jcs::Side;
use stance_kinematics::markerset::MarkerSet;
use stance_kinematics::model::{Trajectories, calibrate, joint_angles, limb_frames};
use stance_table::Table;

fn markers(c3d: &Path) -> Table {
    let opts = stance_import::ImportOptions::new("FAILT01", "t");
    stance_import::markers_table(c3d, &opts).unwrap()
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/c3d/psbiomech_lasem/Baseline");
    if !base.is_dir() {
        eprintln!("*** SKIPPED: {} is absent ***", base.display());
        return;
    }
    let set = MarkerSet::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/markersets/lasem.toml")).unwrap();
    let st = Trajectories::from_table(&markers(&base.join("FAILT01_static02.c3d"))).unwrap();
    let t = Trajectories::from_table(&markers(&base.join("FAILT01_SLDJ01.c3d"))).unwrap();
    let model = calibrate(&st, "static", &set, &[Side::Right, Side::Left]).unwrap();
    let segments = stance_kinematics::subject::leg_segments(&model, Side::Right, Sex::Male).unwrap();
    let ground = vec![None; t.frames];
    let mut times = Vec::new();
    for _ in 0..20 {
        let start = Instant::now();
        let frames = limb_frames(&model, Side::Right, &t);
        let angles = joint_angles(&model, Side::Right, &t);
        let k = leg_kinetics(&frames, &ground, t.rate_hz, 75.0, &segments);
        std::hint::black_box((angles, k));
        times.push(start.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let m = times[times.len() / 2];
    println!("kinematics + inverse dynamics, one leg, {} frames: {:.2} ms = {:.0} frames/s", t.frames, m * 1e3, t.frames as f64 / m);
}
