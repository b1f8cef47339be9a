//! Calibration objective evaluations per second: one evaluation is one
//! muscle-driven simulation of 0–207 ms (0.5 ms linearly implicit steps)
//! of a subject's leg plus eq. 1, as the annealer will call it. A batch of
//! `--evaluations` (default 40) distinct stimulations from one prepared
//! problem, on 1 thread and on every core (rayon, one workspace per
//! thread); the median of `--repeats` (default 5) batches. The checksum
//! (the sum of J over a batch) is the same on any number of threads.
//!
//!     cargo bench -p stance-calibrate --bench objective [-- --evaluations 40 --repeats 5]

use std::time::Instant;

use rayon::prelude::*;
use stance_calibrate::objective::{PARAMETERS, Problem};
use stance_calibrate::targets::{SAMPLES, Targets};
use stance_sim::initial::InitialConditions;
use stance_sim::scenario::Params;

fn arg(args: &[String], name: &str, default: usize) -> usize {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--list") {
        return;
    }
    let (evaluations, repeats) = (arg(&args, "--evaluations", 40), arg(&args, "--repeats", 5));
    let params = Params::parse(
        r#"
scenario = "drop-landing"
subject = { sex = "M", mass_kg = 80.0, height_m = 1.80 }
drop_height_m = 0.3
posture = { hip_flexion_deg = 20.0, knee_flexion_deg = 15.0, ankle_dorsiflexion_deg = -25.0 }
"#,
        "bench",
    )
    .unwrap();
    let targets = Targets {
        subject: "bench".into(),
        trials: vec![],
        mean: vec![[0.0; 12]; SAMPLES],
        sd: vec![[1.0; 12]; SAMPLES],
        sd_mean: [1.0; 12],
        initial: InitialConditions { time_s: 0.0, posture: Default::default(), velocity: Default::default(), pelvis: Default::default() },
        lowpass_hz: None,
    };
    let problem = Problem::new(targets, &params).unwrap();
    // Distinct stimulations near 0.2 (all simulate the full 200 ms).
    let candidates: Vec<Vec<f64>> =
        (0..evaluations).map(|k| (0..PARAMETERS).map(|i| 0.15 + 0.1 * (((k * 61 + i * 17) % 97) as f64 / 97.0)).collect()).collect();
    let serial = || -> (f64, f64) {
        let mut data = problem.workspace();
        let start = Instant::now();
        let sum: f64 = candidates.iter().map(|p| problem.evaluate(p, &mut data).total).sum();
        (start.elapsed().as_secs_f64(), sum)
    };
    let parallel = || -> (f64, f64) {
        let start = Instant::now();
        let sum: f64 = candidates
            .par_iter()
            .map_init(|| problem.workspace(), |data, p| problem.evaluate(p, data).total)
            .collect::<Vec<f64>>()
            .iter()
            .sum();
        (start.elapsed().as_secs_f64(), sum)
    };
    for (name, f, threads) in [
        ("1 thread", &serial as &dyn Fn() -> (f64, f64), 1),
        ("all cores", &parallel as &dyn Fn() -> (f64, f64), rayon::current_num_threads()),
    ] {
        let mut times = Vec::new();
        let mut check = 0.0;
        for _ in 0..repeats {
            let (t, sum) = f();
            times.push(t);
            check = sum;
        }
        times.sort_by(f64::total_cmp);
        let t = times[repeats / 2];
        println!(
            "{name} ({threads}): {:.1} evaluations/s, {:.1} ms per evaluation (median of {repeats} batches of {evaluations}); checksum {check:.12e}",
            evaluations as f64 / t,
            t * 1e3 / evaluations as f64
        );
    }
}
