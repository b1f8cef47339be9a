//! One prepared model, many simulations, any number of threads: 64
//! perturbed drop landings (Monte Carlo's kind of perturbation: the knee
//! extensors' and flexors' stimulation multiplied by N(1, 1) numbers and
//! limited to [0, 1], the contact joint rates moved by N(0, 20 °/s)) from
//! one shared `Prepared`, each thread reusing one workspace, give
//! bit-identical tables on 1 and on 2 threads, and the same as fresh
//! workspaces.

use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, Int64Array, RecordBatch};
use rayon::prelude::*;
use stance_body::muscles::{GROUPS, Stimulation};
use stance_body::system::SystemData;
use stance_sim::leg::joints;
use stance_sim::random::SplitMix64;
use stance_sim::scenario::{ControlSpec, Kind, Params, PostureSpec, Prepared, SubjectSpec, knee_loads, prepare};

const SAMPLES: usize = 64;

fn prepared() -> Prepared {
    let params = Params {
        scenario: Kind::DropLanding,
        subject: Some(SubjectSpec {
            sex: "M".into(),
            mass_kg: 81.9,
            height_m: 1.84,
            thigh_m: None,
            shank_m: None,
            foot_m: None,
            wobbling_masses: None,
        }),
        trial: None,
        drop_height_m: Some(0.4),
        speed_m_s: None,
        posture: PostureSpec {
            hip_flexion_deg: Some(5.0),
            hip_adduction_deg: Some(4.0),
            knee_flexion_deg: Some(15.0),
            ankle_dorsiflexion_deg: Some(-33.0),
            ..Default::default()
        },
        velocity: Default::default(),
        pelvis: Default::default(),
        stimulation: Default::default(),
        default_stimulation: Some(0.2),
        duration_s: Some(0.1),
        step_s: Some(1e-3),
        integrator: None,
        tolerance: None,
        joint_limits: None,
        variability: None,
        physics: None,
        control: Some(ControlSpec {
            hip_flexion_deg: Some(33.0),
            hip_adduction_deg: Some(4.0),
            knee_flexion_deg: Some(70.0),
            ankle_dorsiflexion_deg: Some(22.0),
            stiffness_nm_per_rad: Some(900.0),
            damping_nms_per_rad: Some(36.0),
            ankle_relative_stiffness: Some(0.5),
            ..Default::default()
        }),
    };
    prepare(&params).unwrap()
}

/// Sample k's perturbed stimulation and initial state, from its own stream
/// (so the draw does not depend on which thread runs it).
fn perturbation(p: &Prepared, k: usize) -> (Stimulation, Vec<f64>) {
    let mut rng = SplitMix64::new(0x5EED ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut stim = p.sim.muscles.stimulation.clone();
    for group in ["rectus_femoris", "vasti", "hamstrings"] {
        let g = GROUPS.iter().position(|x| *x == group).unwrap();
        let factor = 1.0 + rng.normal();
        for v in &mut stim.values[g] {
            *v = (*v * factor).clamp(0.0, 1.0);
        }
    }
    let mut y = p.sim.initial_state.clone();
    let m = &p.sim.system.model;
    let j = joints(m);
    for joint in [j.hip[0], j.knee, j.ankle] {
        y[m.nq + m.joints[joint].idx_v] += 20f64.to_radians() * rng.normal();
    }
    (stim, y)
}

/// Rows of one simulation: time, vertical GRF, the ground's vertical
/// impulse over the last millisecond, knee flexion and the knee's anterior
/// drawer and valgus moment.
fn simulate(p: &Prepared, k: usize, data: &mut SystemData) -> Vec<[f64; 6]> {
    let (stim, y0) = perturbation(p, k);
    let m = &p.sim.system.model;
    let knee = joints(m).knee;
    let kq = m.joints[knee].idx_q;
    let mut rows = Vec::new();
    p.simulate_with(&stim, &y0, data, |o| {
        let loads = knee_loads(&o.system.joint_wrenches(o.time_s, o.state)[knee]);
        let impulse = o.system.take_impulse().0.z;
        rows.push([o.time_s, o.system.data.grf.z, impulse, -o.state[kq].to_degrees(), loads[0], loads[2]]);
    })
    .unwrap();
    rows
}

fn table(runs: &[Vec<[f64; 6]>]) -> Vec<u8> {
    let sample: Vec<i64> = runs.iter().enumerate().flat_map(|(k, r)| std::iter::repeat_n(k as i64, r.len())).collect();
    let col = |c: usize| Arc::new(Float64Array::from(runs.iter().flatten().map(|r| r[c]).collect::<Vec<_>>())) as ArrayRef;
    let batch = RecordBatch::try_from_iter([
        ("sample", Arc::new(Int64Array::from(sample)) as ArrayRef),
        ("time_s", col(0)),
        ("grf_z_n", col(1)),
        ("impulse_z_n_s", col(2)),
        ("knee_flexion_deg", col(3)),
        ("knee_anterior_drawer_n", col(4)),
        ("knee_valgus_moment_nm", col(5)),
    ])
    .unwrap();
    let path = std::env::temp_dir().join(format!("stance-threads-{}-{}.parquet", std::process::id(), runs.len() ^ runs[0].len()));
    let mut out = Vec::new();
    let prov = stance_table::Provenance::new("threads test", "0", serde_json::json!({}));
    stance_table::write_named(&path, "mc_samples", &batch, &prov).unwrap();
    out.extend(std::fs::read(&path).unwrap());
    std::fs::remove_file(&path).unwrap();
    out
}

fn on_threads(p: &Prepared, threads: usize) -> Vec<Vec<[f64; 6]>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| (0..SAMPLES).into_par_iter().map_init(|| SystemData::new(&p.sim.system), |data, k| simulate(p, k, data)).collect())
}

#[test]
fn one_shared_model_gives_the_same_bits_on_one_and_two_threads() {
    let p = prepared();
    let one = on_threads(&p, 1);
    let two = on_threads(&p, 2);
    let fresh: Vec<Vec<[f64; 6]>> = (0..SAMPLES).map(|k| simulate(&p, k, &mut SystemData::new(&p.sim.system))).collect();
    // The perturbations matter: the samples differ from each other.
    let peaks: Vec<f64> = one.iter().map(|r| r.iter().map(|x| x[4]).fold(f64::MIN, f64::max)).collect();
    let spread = peaks.iter().fold(f64::MIN, |a, b| a.max(*b)) - peaks.iter().fold(f64::MAX, |a, b| a.min(*b));
    eprintln!("{SAMPLES} samples × {} ms; peak anterior drawer spread {spread:.0} N", one[0].len() - 1);
    assert!(spread > 10.0, "{spread}");
    let (a, b, c) = (table(&one), table(&two), table(&fresh));
    assert!(a == b, "1 and 2 threads differ");
    assert!(a == c, "reused and fresh workspaces differ");
}
