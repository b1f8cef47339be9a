use stance_body::algorithms::{Data, aba, forward_kinematics, point_kinematics};
use stance_body::contact::ground_force;
use stance_body::integrate::Ode;
use stance_body::muscles::Stimulation;
use stance_body::system::Actuation;
use stance_sim::leg::{Posture, seed_wobbles, stance_simulation};
use std::hint::black_box;
use std::time::Instant;
fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let wob = seed_wobbles(&stance_sim::leg::rigid_model());
    let mut sim = stance_simulation(&wob, &Posture::default(), Stimulation::constant(0.2)).unwrap();
    let m = sim.system.model.clone();
    let (nq, nv) = (m.nq, m.nv);
    let mut y = sim.initial_state.clone();
    y[2] -= 0.004; // in contact
    let n = 20000;
    if std::env::args().any(|a| a == "step") {
        // Only the step, for profilers: `perf record … leg_parts step`.
        let mut sys = sim.start();
        let steps = std::env::var("STEPS").ok().and_then(|s| s.parse().ok()).unwrap_or(10 * n);
        for _ in 0..steps {
            let mut z = y.clone();
            sys.step_linearly_implicit(0.01, &mut z, 1e-3);
            black_box(&z);
        }
        return;
    }
    let mut d = Data::new(&m);
    let t = Instant::now();
    for _ in 0..n {
        forward_kinematics(&m, &mut d, &y[..nq], &y[nq..nq + nv], &vec![0.0; nv]);
    }
    println!("fk {:.2} µs", t.elapsed().as_secs_f64() / n as f64 * 1e6);
    let t = Instant::now();
    let tau = vec![0.0; nv];
    for _ in 0..n {
        aba(&m, &mut d, &y[..nq], &y[nq..nq + nv], &tau, None);
        black_box(&d.ddq);
    }
    println!("aba {:.2} µs", t.elapsed().as_secs_f64() / n as f64 * 1e6);
    let t = Instant::now();
    let c = stance_body::contact::ContactParameters::default();
    for _ in 0..n {
        for p in &sim.system.contacts {
            let (x, v, _) = point_kinematics(&d, p.body, &p.point);
            black_box(ground_force(&c, &x, &v));
        }
    }
    println!("contacts {:.2} µs", t.elapsed().as_secs_f64() / n as f64 * 1e6);
    let mut tau = vec![0.0; nv];
    let mut dx = vec![0.0; 62];
    let t = Instant::now();
    for _ in 0..n {
        sim.muscles.apply(&m, 0.01, &y[..nq], &y[nq..nq + nv], &y[nq + nv..], &mut tau, &mut dx);
    }
    println!("muscles {:.2} µs", t.elapsed().as_secs_f64() / n as f64 * 1e6);
    let c6: [f64; 6] = std::array::from_fn(|i| y[sim.muscles.model.q_index[i]]);
    let t = Instant::now();
    for _ in 0..n {
        for mm in sim.muscles.muscles() {
            black_box(mm.path.eval(black_box(&c6)));
        }
    }
    println!("paths {:.2} µs", t.elapsed().as_secs_f64() / n as f64 * 1e6);
    let t = Instant::now();
    for _ in 0..n {
        for (k, mm) in sim.muscles.muscles().iter().enumerate() {
            let (l, _) = mm.path.eval(&c6);
            black_box(stance_body::muscle::contraction(&mm.params, l, y[nq + nv + 2 * k + 1] * 1.001, 0.2));
        }
    }
    println!("paths+contraction {:.2} µs", t.elapsed().as_secs_f64() / n as f64 * 1e6);
    let mut sys = sim.start();
    let mut dy = vec![0.0; y.len()];
    let t = Instant::now();
    for _ in 0..n {
        sys.rhs(0.01, &y, &mut dy);
    }
    println!("rhs {:.2} µs", t.elapsed().as_secs_f64() / n as f64 * 1e6);
    let t = Instant::now();
    for _ in 0..n {
        let mut z = y.clone();
        sys.step_linearly_implicit(0.01, &mut z, 1e-3);
        black_box(&z);
    }
    println!("linearly implicit step {:.2} µs", t.elapsed().as_secs_f64() / n as f64 * 1e6);
}
