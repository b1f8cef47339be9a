//! The second-order step (ROS2, `System::step_rosenbrock2`) and its
//! adaptive stepping, against Dormand–Prince at tight tolerance: second
//! order where the linearly implicit Euler step is first, as stable on the
//! stiff contact at millisecond steps, the ground's impulse equal to the
//! momentum it changed, and adaptive steps that meet their tolerance with
//! fewer steps than the shortest fixed step.

use stance_body::contact::static_penetration;
use stance_body::integrate::{Tolerances, Workspace, dopri5};
use stance_body::system::{Adaptive, Integrator, System, SystemData, SystemModel};

/// A block on four corner contacts, 1 cm above the ground, falling at
/// 1 m/s, sliding at 0.3 m/s and spinning, so it lands on one edge first
/// and its orientation moves (the free joint's group matters).
fn dropped_block() -> (SystemModel, Vec<f64>) {
    let sys = block_on_corners(10.0, 0.1);
    // q = [x, y, z, quaternion (x, y, z, w)], v = [linear, angular] (local).
    let mut y = vec![0.0; 13];
    y[2] = 0.06;
    y[6] = 1.0;
    y[7] = 0.3;
    y[9] = -1.0;
    y[10] = 2.0;
    y[11] = -1.5;
    (sys, y)
}

mod common;
use common::block_on_corners;

fn reference(t_end: f64) -> Vec<f64> {
    let (model, mut y) = dropped_block();
    let mut data = SystemData::new(&model);
    let mut sys = System::new(&model, &mut data);
    let mut ws = Workspace::new(13);
    let tol = Tolerances { rtol: 1e-11, atol: 1e-13, h_init: 1e-6, h_max: 1e-4, max_steps: 10_000_000 };
    dopri5(&mut sys, 0.0, &mut y, t_end, &tol, &mut ws, |_, _| true).unwrap();
    y
}

fn fixed(integrator: Integrator, h: f64, t_end: f64) -> Vec<f64> {
    let (model, mut y) = dropped_block();
    let mut data = SystemData::new(&model);
    let mut sys = System::new(&model, &mut data);
    for k in 0..(t_end / h).round() as usize {
        sys.step(integrator, k as f64 * h, &mut y, h);
    }
    y
}

/// The largest difference in position (m) and velocity (m/s, rad/s).
fn error(y: &[f64], reference: &[f64]) -> f64 {
    (0..3).chain(7..13).map(|k| (y[k] - reference[k]).abs()).fold(0.0, f64::max)
}

#[test]
fn ros2_converges_at_second_order_where_euler_is_first() {
    // 40 ms: the flight and 30 ms of the edge's impact and slide.
    let t_end = 0.04;
    let r = reference(t_end);
    let steps = [4e-4, 2e-4, 1e-4];
    let ros2: Vec<f64> = steps.iter().map(|&h| error(&fixed(Integrator::Ros2, h, t_end), &r)).collect();
    let euler: Vec<f64> = steps.iter().map(|&h| error(&fixed(Integrator::Euler, h, t_end), &r)).collect();
    eprintln!("errors at {steps:?} s: ROS2 {ros2:?}, linearly implicit Euler {euler:?}");
    for k in 0..2 {
        // Halving the step: second order divides the error by about 4.
        assert!(ros2[k] / ros2[k + 1] > 3.0, "ROS2 {ros2:?}");
        assert!(euler[k] / euler[k + 1] < 2.5, "Euler {euler:?}");
    }
    assert!(ros2.iter().zip(&euler).all(|(r, e)| r < e) && ros2[2] < euler[2] / 5.0, "ROS2 {ros2:?} vs Euler {euler:?}");
}

#[test]
fn ros2_holds_stiff_contact_at_millisecond_steps_and_its_impulse_is_the_momentum() {
    let (model, y0) = dropped_block();
    let (h, n) = (1e-3, 1500);
    let run = |integrator: Integrator| {
        let mut y = y0.clone();
        let mut data = SystemData::new(&model);
        let mut sys = System::new(&model, &mut data);
        for k in 0..n {
            sys.step(integrator, k as f64 * h, &mut y, h);
        }
        (sys.take_impulse().0, y)
    };
    let ((impulse, y), (euler_impulse, _)) = (run(Integrator::Ros2), run(Integrator::Euler));
    let expected = static_penetration(&model.contact, 10.0 * 9.81, 4);
    let penetration = 0.05 - y[2];
    // The ground's impulse stopped the fall and carried the weight: from
    // −1 m/s to rest, m·Δv_z + m·g·T.
    let momentum = 10.0 * (0.0 - (-1.0)) + 10.0 * 9.81 * (n as f64 * h);
    eprintln!(
        "ROS2 1 ms steps: penetration {:.4} mm vs static {:.4} mm; vertical impulse {:.4} N s vs momentum {momentum:.4} (linearly implicit Euler {:.4})",
        penetration * 1e3,
        expected * 1e3,
        impulse.z,
        euler_impulse.z
    );
    assert!((penetration - expected).abs() < 1e-3 * expected, "{penetration} vs {expected}");
    assert!(y.iter().all(|v| v.is_finite()) && y[7].abs() < 1e-2 && y[9].abs() < 1e-6);
    assert!((impulse.z - momentum).abs() < 1e-4 * momentum, "{} vs {momentum}", impulse.z);
}

#[test]
fn adaptive_steps_meet_their_tolerance_with_fewer_steps() {
    let t_end = 0.04;
    let r = reference(t_end);
    let run = |tolerance: f64| {
        let (model, mut y) = dropped_block();
        let mut data = SystemData::new(&model);
        let mut sys = System::new(&model, &mut data);
        let control = Adaptive { tolerance, max_step_s: 1e-3, min_step_s: 1e-3 / 64.0 };
        let (mut step, mut taken, mut rejected) = (control.min_step_s, 0, 0);
        for k in 0..(t_end / 1e-3).round() as usize {
            let (a, b) = sys.advance_adaptive(k as f64 * 1e-3, (k + 1) as f64 * 1e-3, &mut y, &mut step, &control);
            taken += a;
            rejected += b;
        }
        (error(&y, &r), taken, rejected, y)
    };
    let (loose, tight) = (run(1e-3), run(1e-5));
    // Fixed 0.1 ms ROS2 steps: 400 steps to about the loose run's error.
    let fixed_error = error(&fixed(Integrator::Ros2, 1e-4, t_end), &r);
    eprintln!(
        "adaptive ROS2: tolerance 1e-3 error {:.2e} in {} steps ({} rejected), 1e-5 error {:.2e} in {} steps ({} rejected); fixed 0.1 ms error {fixed_error:.2e} in 400 steps",
        loose.0, loose.1, loose.2, tight.0, tight.1, tight.2,
    );
    assert!(tight.0 < loose.0 / 10.0, "{} vs {}", tight.0, loose.0);
    assert!(loose.0 < 2.0 * fixed_error && loose.1 + loose.2 < 400, "{loose:?}");
    assert!(tight.1 + tight.2 < (t_end * 64e3) as usize, "{} steps", tight.1);
    // Deterministic: the same run, the same bits.
    assert_eq!(run(1e-5).3, tight.3);
    // With no error to control, every step is the longest.
    let (_, taken, rejected, _) = run(f64::INFINITY);
    assert_eq!(rejected, 0);
    assert!(taken <= 40 + 6, "{taken} steps");
}
