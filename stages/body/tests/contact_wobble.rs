//! Contact and wobbling masses in simulation: a dropped rigid body settles
//! at the static penetration its stiffness predicts, friction never exceeds
//! μ·F_n, and a wobbling mass rings at its frequency and decays at its rate.

use stance_body::contact::{ground_force, static_penetration};
use stance_body::integrate::{Tolerances, Workspace, dopri5};
use stance_body::model::{JointKind, Model};
use stance_body::spatial::{Inertia, M3, Se3, V3};
use stance_body::system::{ContactPoint, System, SystemData, SystemModel};
use stance_body::wobbling::add_wobbling_mass;

mod common;
use common::{block, block_on_corners};

/// A block on four corner contacts, 2 cm above the ground, falling at 1 m/s
/// and sliding sideways at 0.3 m/s.
fn dropped_block(mass: f64) -> (SystemModel, Vec<f64>) {
    let sys = block_on_corners(mass, 0.01);
    let mut y = vec![0.0; 13];
    y[2] = 0.07;
    y[6] = 1.0;
    y[7] = 0.3;
    y[9] = -1.0;
    (sys, y)
}

#[test]
fn dropped_block_settles_at_the_static_penetration() {
    let mass = 10.0;
    let (model, mut y) = dropped_block(mass);
    let mut data = SystemData::new(&model);
    let mut sys = System::new(&model, &mut data);
    let mut ws = Workspace::new(13);
    let tol = Tolerances { rtol: 1e-8, atol: 1e-10, h_init: 1e-5, h_max: 1e-3, max_steps: 2_000_000 };
    let mut worst_ratio: f64 = 0.0;
    let params = model.contact;
    let (t, stats) = dopri5(&mut sys, 0.0, &mut y, 1.5, &tol, &mut ws, |_, y| {
        // Friction bound at the state's contact points.
        let z = y[2] - 0.05;
        let f = ground_force(&params, &V3::new(0.0, 0.0, z), &V3::new(y[7], 0.0, y[9]));
        if f.z > 0.0 {
            worst_ratio = worst_ratio.max((f.x * f.x + f.y * f.y).sqrt() / f.z);
        }
        true
    })
    .unwrap();
    let last_grf = sys.data.grf;
    let expected = static_penetration(&params, mass * 9.81, 4);
    let penetration = 0.05 - y[2];
    eprintln!(
        "settled after {t} s ({} steps, {} rejected): penetration {:.4} mm vs static {:.4} mm; GRF {:.3} N vs weight {:.3} N; friction ≤ {worst_ratio:.3}·F_n",
        stats.accepted,
        stats.rejected,
        penetration * 1e3,
        expected * 1e3,
        last_grf.z,
        mass * 9.81
    );
    assert!((penetration - expected).abs() < 1e-3 * expected, "{penetration} vs {expected}");
    assert!((last_grf.z - mass * 9.81).abs() < 1e-3 * mass * 9.81);
    assert!(worst_ratio <= params.friction + 1e-12);
    // Friction has stopped the slide.
    assert!(y[7].abs() < 1e-3, "still sliding at {} m/s", y[7]);
}

#[test]
fn wobbling_mass_rings_at_its_frequency_and_decays_at_its_rate() {
    // A heavy fixed host (world) and a 10 kg wobbling mass, no gravity.
    let mut m = Model::new(V3::zeros());
    let host = m
        .add_joint(
            "host",
            JointKind::Prismatic { axis: V3::z() },
            None,
            Se3::identity(),
            Inertia { mass: 1e9, com: V3::zeros(), rot_inertia: M3::identity() },
        )
        .unwrap();
    let (f_n, sigma) = (15.0, 30.0);
    let w = add_wobbling_mass(&mut m, "wob", host, V3::zeros(), 10.0, f_n, sigma).unwrap();
    let mut model = SystemModel::new(m);
    model.wobbles.push(w);
    let n = model.nq() + model.nv();
    let mut data = SystemData::new(&model);
    let mut sys = System::new(&model, &mut data);
    let mut y = vec![0.0; n];
    y[1] = 0.01; // x displaced 1 cm
    let mut ws = Workspace::new(n);
    let tol = Tolerances { rtol: 1e-10, atol: 1e-13, h_init: 1e-5, h_max: 2e-4, max_steps: 1_000_000 };
    let mut samples = Vec::new();
    dopri5(&mut sys, 0.0, &mut y, 0.3, &tol, &mut ws, |t, y| {
        samples.push((t, y[1]));
        true
    })
    .unwrap();
    // Zero crossings give the damped period; peaks the decay.
    let crossings: Vec<f64> = samples
        .windows(2)
        .filter(|w| w[0].1 > 0.0 && w[1].1 <= 0.0)
        .map(|w| w[0].0 + (w[1].0 - w[0].0) * w[0].1 / (w[0].1 - w[1].1))
        .collect();
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let expected_period = 2.0 * std::f64::consts::PI / ((2.0 * std::f64::consts::PI * f_n).powi(2) - sigma * sigma).sqrt();
    // Decay: the analytic free response x(t) = e^{−σt}(A cos ωd t + B sin ωd t).
    let wd = 2.0 * std::f64::consts::PI / expected_period;
    let exact = |t: f64| 0.01 * (-sigma * t).exp() * ((wd * t).cos() + sigma / wd * (wd * t).sin());
    let worst = samples.iter().map(|(t, x)| (x - exact(*t)).abs()).fold(0.0f64, f64::max);
    eprintln!("period {period:.6} s vs {expected_period:.6} s; worst deviation from the analytic response {worst:.2e} m");
    assert!((period / expected_period - 1.0).abs() < 1e-4);
    assert!(worst < 1e-7);
}

#[test]
fn first_contact_is_located_as_an_event() {
    // A block falling from rest, its lowest point 0.1 m up: first contact at
    // √(2·0.1/g), the event located on the step's interpolant.
    use stance_body::integrate::dopri5_until;
    let mut model = SystemModel::new(block(2.0));
    model.contacts.push(ContactPoint { body: 0, point: V3::new(0.0, 0.0, -0.05) });
    let mut data = SystemData::new(&model);
    let mut sys = System::new(&model, &mut data);
    let mut y = vec![0.0; 13];
    y[2] = 0.15;
    y[6] = 1.0;
    let mut ws = Workspace::new(13);
    let tol = Tolerances { rtol: 1e-9, atol: 1e-12, h_init: 1e-3, h_max: 0.05, max_steps: 100_000 };
    let (t, _) = dopri5_until(&mut sys, 0.0, &mut y, 1.0, &tol, &mut ws, |_, _| true, Some(|_: f64, y: &[f64]| y[2] - 0.05)).unwrap();
    let expected = (2.0 * 0.1 / 9.81f64).sqrt();
    eprintln!("first contact at {t:.9} s (free fall {expected:.9} s)");
    assert!((t - expected).abs() < 1e-7 && (y[2] - 0.05).abs() < 1e-9);
}

#[test]
fn adaptive_integration_conserves_energy_without_damping() {
    // The wobbling mass with no damping and the free block under gravity:
    // Dormand–Prince at tight tolerances keeps kinetic + potential + spring
    // energy to 1e-8 relative over 0.5 s.
    let mut m = Model::new(V3::new(0.0, 0.0, -9.81));
    let host = m
        .add_joint(
            "host",
            JointKind::Free,
            None,
            Se3::identity(),
            Inertia { mass: 5.0, com: V3::new(0.01, 0.0, 0.02), rot_inertia: M3::from_diagonal(&V3::new(0.05, 0.06, 0.07)) },
        )
        .unwrap();
    let w = add_wobbling_mass(&mut m, "wob", host, V3::new(0.05, 0.0, 0.0), 2.0, 10.0, 0.0).unwrap();
    let mut model = SystemModel::new(m);
    model.wobbles.push(w);
    let (nq, nv) = (model.nq(), model.nv());
    let mut data = SystemData::new(&model);
    let mut sys = System::new(&model, &mut data);
    let mut y = vec![0.0; nq + nv];
    y[6] = 1.0;
    y[7] = 0.01; // wobble x displaced
    y[nq + 3] = 1.5; // spinning
    y[nq + 1] = 0.3;
    let energy = |sys: &mut System, y: &[f64]| {
        let m = &sys.model.model;
        stance_body::algorithms::forward_kinematics(m, &mut sys.data.multibody, &y[..nq], &y[nq..], &vec![0.0; nv]);
        let spring: f64 = (0..3).map(|k| 0.5 * w.stiffness * y[m.joints[w.joints[k]].idx_q].powi(2)).sum();
        stance_body::algorithms::energy(m, &sys.data.multibody) + spring
    };
    let e0 = energy(&mut sys, &y);
    let mut ws = Workspace::new(nq + nv);
    let tol = Tolerances { rtol: 1e-11, atol: 1e-13, h_init: 1e-5, h_max: 1e-3, max_steps: 1_000_000 };
    dopri5(&mut sys, 0.0, &mut y, 0.5, &tol, &mut ws, |_, _| true).unwrap();
    let e1 = energy(&mut sys, &y);
    eprintln!("energy {e0:.9} J → {e1:.9} J");
    assert!(((e1 - e0) / e0.abs()).abs() < 1e-8);
}

#[test]
fn linearly_implicit_steps_hold_stiff_contact_at_millisecond_steps() {
    // The dropped block again, with 1 ms linearly implicit steps: it settles
    // at the static penetration and friction stops the slide.
    let mass = 10.0;
    let (model, mut y) = dropped_block(mass);
    let mut data = SystemData::new(&model);
    let mut sys = System::new(&model, &mut data);
    let h = 1e-3;
    for k in 0..1500 {
        sys.step_linearly_implicit(k as f64 * h, &mut y, h);
    }
    let expected = static_penetration(&model.contact, mass * 9.81, 4);
    let penetration = 0.05 - y[2];
    eprintln!("implicit 1 ms steps: penetration {:.4} mm vs static {:.4} mm, sliding {:.1e} m/s", penetration * 1e3, expected * 1e3, y[7]);
    assert!((penetration - expected).abs() < 1e-3 * expected);
    assert!(y[7].abs() < 1e-3 && y.iter().all(|v| v.is_finite()));
}
