//! Time per call of ABA, RNEA and CRBA on the 12-DoF branched tree of the
//! Pinocchio fixtures (tests/reference/fixtures/multibody/m1.urdf), single
//! thread; `pinocchio_timing.py` beside this file times Pinocchio on the
//! same model and states.
//!
//!     cargo bench -p stance-body --bench dynamics

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use stance_body::algorithms::{Data, aba, crba, rnea};
use stance_body::urdf::{Root, parse};

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/reference/fixtures/multibody/m1.urdf");
    let model = parse(&std::fs::read_to_string(&path).unwrap(), Root::Fixed).unwrap();
    let mut data = Data::new(&model);
    let n = 10_000;
    let mut seed = 1u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let states: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = (0..64)
        .map(|_| {
            (
                (0..model.nq).map(|_| 3.0 * rnd()).collect(),
                (0..model.nv).map(|_| rnd()).collect(),
                (0..model.nv).map(|_| 5.0 * rnd()).collect(),
            )
        })
        .collect();
    let mut time = |name: &str, f: &mut dyn FnMut(&mut Data, &(Vec<f64>, Vec<f64>, Vec<f64>))| {
        let mut times = Vec::new();
        for _ in 0..20 {
            let start = Instant::now();
            for k in 0..n {
                f(&mut data, &states[k % states.len()]);
            }
            times.push(start.elapsed().as_secs_f64() / n as f64);
        }
        times.sort_by(f64::total_cmp);
        println!("{name}: {:.3} µs per call (median of 20 × {n}, nv = {})", times[10] * 1e6, model.nv);
    };
    time("aba", &mut |d, s| {
        aba(&model, d, &s.0, &s.1, &s.2, None);
        black_box(&d.ddq);
    });
    time("rnea", &mut |d, s| {
        rnea(&model, d, &s.0, &s.1, &s.2, None);
        black_box(&d.tau);
    });
    time("crba", &mut |d, s| {
        crba(&model, d, &s.0);
        black_box(&d.mass);
    });
}
