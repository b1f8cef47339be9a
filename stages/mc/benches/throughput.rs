//! Monte Carlo simulations per second on one core: baseline samples of a
//! committed calibrated study model (data/calibrated/sidestep/S02, a
//! woman), each perturbed and simulated over 0–100 ms as `stance-mc run`
//! does (the series' model prepared once, each sample restarted from its
//! own state), beside each sample prepared and run afresh
//! (`stance_sim::scenario::run`, what the first version did), at linearly
//! implicit Euler steps of 1, 0.5 (the calibration's) and 0.25 ms and ROS2
//! steps of 0.5 and 0.25 ms (the Monte Carlo's default). The
//! median of `--repeats` (default 3) batches of `--samples` (default 40) on
//! 1 thread; the study's budget is 2.5 ms per simulation per core.
//!
//!     cargo bench -p stance-mc --bench throughput [-- --samples 40 --repeats 3]

use std::time::Instant;

use stance_mc::experiment::{Experiment, Thresholds, WINDOW_S};
use stance_mc::series::ALL;
use stance_sim::perturb::{Multipliers, apply, draw, stream};

fn arg(args: &[String], name: &str, default: usize) -> usize {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--list") {
        return;
    }
    let (samples, repeats) = (arg(&args, "--samples", 40) as u64, arg(&args, "--repeats", 3));
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/calibrated/sidestep/S02_calibrated.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let base = stance_sim::scenario::Params::parse(&text, path).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    println!("stance-mc throughput, one core, {samples} baseline samples of S02 × {repeats} batches (median)");
    use stance_body::system::Integrator;
    for (integrator, step) in [
        (Integrator::Euler, 1e-3),
        (Integrator::Euler, 5e-4),
        (Integrator::Euler, 2.5e-4),
        (Integrator::Ros2, 5e-4),
        (Integrator::Ros2, 2.5e-4),
    ] {
        let mut model = base.clone();
        model.step_s = Some(step);
        model.integrator = Some(integrator);
        let e = Experiment::new("S02", model, Multipliers::Two, 1, WINDOW_S, Thresholds::default()).unwrap();
        let series = e.series_model(&ALL[0]).unwrap();
        let times: Vec<f64> = (0..repeats)
            .map(|_| {
                let start = Instant::now();
                pool.install(|| e.run_series(&ALL[0], &series, 0..samples, |_| Ok(())).unwrap());
                start.elapsed().as_secs_f64() / samples as f64
            })
            .collect();
        let afresh: Vec<f64> = (0..repeats)
            .map(|_| {
                let start = Instant::now();
                for k in 0..samples {
                    let d = draw(&e.variability, e.scheme, &mut stream(1, 0, 0, k));
                    std::hint::black_box(stance_sim::scenario::run(&apply(&series.params, &d)).unwrap());
                }
                start.elapsed().as_secs_f64() / samples as f64
            })
            .collect();
        let (t, a) = (median(times), median(afresh));
        println!(
            "{} step {:.2} ms: {:.2} ms per simulation ({:.0} per second per core); prepared and run afresh {:.2} ms ({:.2}x)",
            integrator.name(),
            step * 1e3,
            t * 1e3,
            1.0 / t,
            a * 1e3,
            a / t
        );
    }
}
