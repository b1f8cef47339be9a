//! Time per 200 ms of simulated stance of the full right-leg model: 12 DoF,
//! 31 Hill muscles (compliant tendons, 62 states), 2 wobbling masses (6 DoF)
//! and 91 contact elements; single thread. Two integrators: Dormand–Prince
//! 5(4) adaptive (rtol 1e-4, atol 1e-6), fixed-step symplectic Euler, and
//! the linearly implicit steps: Euler (first order) and ROS2 (second).
//!
//!     cargo bench -p stance-sim --bench leg

use std::time::Instant;

use stance_body::integrate::{Ode, Tolerances, Workspace, dopri5, semi_implicit_euler};
use stance_body::model::configuration_rate;
use stance_body::muscles::Stimulation;
use stance_sim::leg::{Posture, seed_wobbles, stance_simulation};

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let wob = seed_wobbles(&stance_sim::leg::rigid_model());
    let mut results = Vec::new();
    // Reference end states: Dormand–Prince at rtol 1e-8, with compliant and
    // with rigid tendons (each integrator is compared with its own model).
    let reference = |rigid: bool| {
        let mut sim = stance_simulation(&wob, &Posture::default(), Stimulation::constant(0.2)).unwrap();
        sim.muscles.rigid_tendons = rigid;
        let mut y = sim.initial_state.clone();
        let mut sys = sim.start();
        let mut ws = Workspace::new(sys.dim());
        let tol = Tolerances { rtol: 1e-8, atol: 1e-10, h_init: 1e-5, h_max: 1e-3, max_steps: 10_000_000 };
        dopri5(&mut sys, 0.0, &mut y, 0.2, &tol, &mut ws, |_, _| true).unwrap();
        y
    };
    let (compliant, rigid_reference) = (reference(false), reference(true));
    // Accuracy: the largest joint-angle / pelvis-position difference at 200 ms
    // from the reference of the same model.
    let error_of = |y: &[f64], reference: &[f64]| (0..13).map(|k| (y[k] - reference[k]).abs()).fold(0.0f64, f64::max);
    println!("compliant vs rigid tendons (model difference, not an integration error): {:.1e}", error_of(&compliant, &rigid_reference));
    for (label, rtol, rigid) in
        [("dopri5 rtol 1e-4", 1e-4, false), ("dopri5 rtol 1e-6", 1e-6, false), ("dopri5 rtol 1e-4, rigid tendons", 1e-4, true)]
    {
        let mut times = Vec::new();
        let mut info = String::new();
        for _ in 0..5 {
            let mut sim = stance_simulation(&wob, &Posture::default(), Stimulation::constant(0.2)).unwrap();
            sim.muscles.rigid_tendons = rigid;
            let mut y = sim.initial_state.clone();
            let mut sys = sim.start();
            let mut ws = Workspace::new(sys.dim());
            let tol = Tolerances { rtol, atol: rtol * 1e-2, h_init: 1e-5, h_max: 1e-3, max_steps: 10_000_000 };
            let start = Instant::now();
            let (_, stats) = dopri5(&mut sys, 0.0, &mut y, 0.2, &tol, &mut ws, |_, _| true).unwrap();
            times.push(start.elapsed().as_secs_f64());
            info = format!(
                "{} steps, {} rejected, {} evaluations; end-state error {:.1e}",
                stats.accepted,
                stats.rejected,
                stats.evaluations,
                error_of(&y, if rigid { &rigid_reference } else { &compliant })
            );
        }
        times.sort_by(f64::total_cmp);
        results.push(format!("{label}: {:.1} ms per 200 ms simulated ({info}; median of 5)", times[2] * 1e3));
    }
    for h in [2e-5, 5e-5, 1e-4, 2e-4, 4e-4] {
        let mut times = Vec::new();
        let mut ok = true;
        let mut last_error = f64::NAN;
        for _ in 0..5 {
            let mut sim = stance_simulation(&wob, &Posture::default(), Stimulation::constant(0.2)).unwrap();
            let mut y = sim.initial_state.clone();
            let model = sim.system.model.clone();
            let nq = model.nq;
            let nv = model.nv;
            let mut sys = sim.start();
            let start = Instant::now();
            let qdot = |y: &[f64], dq: &mut [f64]| configuration_rate(&model, &y[..nq], &y[nq..nq + nv], dq);
            let proj = |y: &mut [f64]| stance_body::model::normalize(&model, &mut y[..nq]);
            semi_implicit_euler(nq, &mut y, 0.0, 0.2, h, &mut |t, y, dy| sys.rhs(t, y, dy), &qdot, &proj, |_, _| true);
            times.push(start.elapsed().as_secs_f64());
            ok &= y.iter().all(|v| v.is_finite());
            last_error = error_of(&y, &compliant);
        }
        times.sort_by(f64::total_cmp);
        results.push(format!(
            "symplectic Euler h = {:.0} µs: {:.1} ms per 200 ms simulated ({} steps; {}; end-state error {last_error:.1e})",
            h * 1e6,
            times[2] * 1e3,
            (0.2 / h) as usize,
            if ok { "stable" } else { "BLEW UP" }
        ));
    }
    use stance_body::system::Integrator;
    for (h, rigid, integrator) in [
        (2.5e-4f64, false, Integrator::Euler),
        (5e-4, false, Integrator::Euler),
        (1e-3, false, Integrator::Euler),
        (2e-3, false, Integrator::Euler),
        (1e-3, true, Integrator::Euler),
        (2e-3, true, Integrator::Euler),
        (2.5e-4, false, Integrator::Ros2),
        (5e-4, false, Integrator::Ros2),
        (1e-3, false, Integrator::Ros2),
        (2e-3, false, Integrator::Ros2),
        (2e-3, true, Integrator::Ros2),
    ] {
        let mut times = Vec::new();
        let mut last_error = f64::NAN;
        let mut ok = true;
        for _ in 0..5 {
            let mut sim = stance_simulation(&wob, &Posture::default(), Stimulation::constant(0.2)).unwrap();
            sim.muscles.rigid_tendons = rigid;
            let mut y = sim.initial_state.clone();
            let mut sys = sim.start();
            let steps = (0.2 / h).round() as usize;
            let start = Instant::now();
            for k in 0..steps {
                sys.step(integrator, k as f64 * h, &mut y, h);
            }
            times.push(start.elapsed().as_secs_f64());
            ok &= y.iter().all(|v| v.is_finite());
            last_error = error_of(&y, if rigid { &rigid_reference } else { &compliant });
        }
        times.sort_by(f64::total_cmp);
        results.push(format!(
            "{} h = {:.2} ms{}: {:.1} ms per 200 ms simulated ({} steps; {}; end-state error {last_error:.1e})",
            match integrator {
                Integrator::Euler => "linearly implicit Euler",
                Integrator::Ros2 => "ROS2",
            },
            h * 1e3,
            if rigid { ", rigid tendons" } else { "" },
            times[2] * 1e3,
            (0.2 / h).round(),
            if ok { "stable" } else { "BLEW UP" }
        ));
    }
    for r in results {
        println!("{r}");
    }
}
