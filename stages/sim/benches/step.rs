//! The linearly implicit step on the full leg (12 DoF + 2 wobbling masses,
//! 31 muscles, 91 contacts): time per 200 ms of simulated stance at 0.5, 1
//! and 2 ms steps, median of `--repeats` runs (default 15), single thread.
//! The checksum (the pelvis height summed over every run) shows that two
//! builds being compared simulate the same thing.
//!
//!     cargo bench -p stance-sim --bench step [-- --repeats 15]
//!
//! `compare_step.sh` beside it builds this bench at two commits and runs
//! both alternately in one run.

use std::time::Instant;

use stance_body::muscles::Stimulation;
use stance_sim::leg::{Posture, seed_wobbles, stance_simulation};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--list") {
        return;
    }
    let repeats: usize =
        args.iter().position(|a| a == "--repeats").and_then(|i| args.get(i + 1)).and_then(|s| s.parse().ok()).unwrap_or(15);
    let wob = seed_wobbles(&stance_sim::leg::rigid_model());
    let mut check = 0.0;
    for h in [5e-4f64, 1e-3, 2e-3] {
        let mut times = Vec::new();
        for _ in 0..repeats {
            let mut sim = stance_simulation(&wob, &Posture::default(), Stimulation::constant(0.2)).unwrap();
            let mut y = sim.initial_state.clone();
            let mut sys = sim.start();
            let steps = (0.2 / h).round() as usize;
            let start = Instant::now();
            for k in 0..steps {
                sys.step_linearly_implicit(k as f64 * h, &mut y, h);
            }
            times.push(start.elapsed().as_secs_f64());
            check += y[2];
        }
        times.sort_by(f64::total_cmp);
        println!(
            "linearly implicit Euler h = {:.1} ms: {:.2} ms per 200 ms simulated (median of {repeats})",
            h * 1e3,
            times[repeats / 2] * 1e3
        );
    }
    println!("checksum {check:.15e}");
}
