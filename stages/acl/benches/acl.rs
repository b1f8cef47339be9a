//! Speed of the ACL stage's physics: the closed-form law (evaluations per
//! second over ε 0–0.5, ε̇ 0–50 s⁻¹), and bundle states per frame of a real
//! drop jump (LASEM SLDJ01, 693 frames: knee poses, 12 fibre lengths, strain,
//! rate, law), in-process. For comparison, `law_quad.py` beside this file
//! times SciPy's quadrature of the same integral.
//!
//!     cargo bench -p stance-acl --bench acl

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use stance_acl::geometry::{Translation, lenhart2015};
use stance_acl::law::Law;
use stance_acl::{Options, bundle_states, femur_scale, knee_poses, mean_lengths};
use stance_kinematics::jcs::Side;
use stance_kinematics::markerset::MarkerSet;
use stance_kinematics::model::{Trajectories, calibrate, limb_frames};
use stance_table::Table;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn markers(c3d: &Path) -> Table {
    let opts = stance_import::ImportOptions::new("FAILT01", "t");
    stance_import::markers_table(c3d, &opts).unwrap()
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let law = Law::default();
    let n = 200_000;
    let mut times = Vec::new();
    for _ in 0..10 {
        let start = Instant::now();
        let mut s = 0.0;
        for k in 0..n {
            let e = 0.5 * (k as f64 + 0.5) / n as f64;
            s += law.stress(black_box(e), black_box((k % 51) as f64));
        }
        black_box(s);
        times.push(start.elapsed().as_secs_f64());
    }
    let t = median(times);
    println!("law: {:.1} M evaluations/s ({:.0} ns each, median of 10)", n as f64 / t / 1e6, t / n as f64 * 1e9);

    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/c3d/psbiomech_lasem/Baseline");
    if !base.is_dir() {
        eprintln!("*** SKIPPED the per-frame benchmark: {} is absent ***", base.display());
        return;
    }
    let set = MarkerSet::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/markersets/lasem.toml")).unwrap();
    let st = Trajectories::from_table(&markers(&base.join("FAILT01_static02.c3d"))).unwrap();
    let tr = Trajectories::from_table(&markers(&base.join("FAILT01_SLDJ01.c3d"))).unwrap();
    let model = calibrate(&st, "static", &set, &[Side::Right]).unwrap();
    let fibres = lenhart2015();
    let opts = Options::default();
    let static_frames = limb_frames(&model, Side::Right, &st);
    let scale = femur_scale(&static_frames).unwrap();
    let rest = mean_lengths(&fibres, &knee_poses(&static_frames, Translation::None), Side::Right, scale).unwrap();
    let frames = limb_frames(&model, Side::Right, &tr);
    let mut times = Vec::new();
    for _ in 0..20 {
        let start = Instant::now();
        let poses = knee_poses(&frames, Translation::None);
        black_box(bundle_states(&fibres, &poses, Side::Right, scale, rest, tr.rate_hz, &opts));
        times.push(start.elapsed().as_secs_f64());
    }
    let t = median(times);
    println!(
        "bundle states: {:.0} k frames/s ({} frames in {:.2} ms, median of 20; segment frames excluded)",
        tr.frames as f64 / t / 1e3,
        tr.frames,
        t * 1e3
    );
}
