//! The 31 Gait2392 right-leg muscles in seed 000's 12 functional groups
//! (`data/muscles/gait2392_right_leg_muscles.csv`; our grouping, since the
//! seed does not list it), with musculotendon lengths as polynomials of the
//! six leg coordinates fitted to OpenSim 4.6 (`data/muscles/
//! gait2392_length_polynomials.csv`, by tests/reference/muscle_paths.py) and
//! moment arms as their negative derivatives. As an [`Actuation`], each
//! muscle has two states (activation, fibre length) and adds r·F_T to the
//! generalized forces of the coordinates it crosses; the excitation of each
//! group is piecewise linear through stimulation nodes.
//!
//! The groups: gluteus_maximus (glut_max1–3), gluteus_medius (glut_med1–3,
//! tfl), adductors (add_long, add_brev, add_mag1–3), iliopsoas (iliacus,
//! psoas), rectus_femoris, vasti (vas_med, vas_int, vas_lat), hamstrings
//! (semimem, semiten, bifemlh), biceps_femoris_short (bifemsh),
//! gastrocnemius (med_gas, lat_gas), soleus, dorsiflexors (tib_ant,
//! ext_dig, ext_hal), evertors_invertors (tib_post, per_long, per_brev).
//!
//! Fit quality against OpenSim on 500 held-out postures (from the fitting
//! script): RMS length error ≤ 0.34 mm and RMS moment-arm error ≤ 2.3 mm for
//! every group but iliopsoas (0.8 mm, 7.2 mm: its path jumps onto the hip
//! centre past 45° of hip flexion, which a degree-4 polynomial cannot follow).

use crate::model::Model;
use crate::muscle::{MuscleParameters, activation_rate, contraction, equilibrium_fiber_length, stimulation};
use crate::system::Actuation;

const MUSCLES_CSV: &str = include_str!("../../../data/muscles/gait2392_right_leg_muscles.csv");
const POLY_CSV: &str = include_str!("../../../data/muscles/gait2392_length_polynomials.csv");

/// The six coordinates the polynomials use, in their column order.
pub const COORDINATES: [&str; 6] = ["hip_flexion", "hip_adduction", "hip_rotation", "knee_angle", "ankle_angle", "subtalar_angle"];

pub const GROUPS: [&str; 12] = [
    "gluteus_maximus",
    "gluteus_medius",
    "adductors",
    "iliopsoas",
    "rectus_femoris",
    "vasti",
    "hamstrings",
    "biceps_femoris_short",
    "gastrocnemius",
    "soleus",
    "dorsiflexors",
    "evertors_invertors",
];

/// L(q) = Σ c·Π qᵢ^eᵢ.
#[derive(Debug, Clone, PartialEq)]
pub struct LengthPolynomial {
    pub terms: Vec<(f64, [u8; 6])>,
}

impl LengthPolynomial {
    /// Length and ∂L/∂qᵢ at the six coordinates.
    pub fn eval(&self, q: &[f64; 6]) -> (f64, [f64; 6]) {
        // Powers 0..=6 of each coordinate.
        let mut pw = [[1.0f64; 7]; 6];
        for i in 0..6 {
            for k in 1..7 {
                pw[i][k] = pw[i][k - 1] * q[i];
            }
        }
        let (mut l, mut g) = (0.0, [0.0; 6]);
        for (c, e) in &self.terms {
            let mut prod = *c;
            for i in 0..6 {
                prod *= pw[i][e[i] as usize];
            }
            l += prod;
            for i in 0..6 {
                if e[i] > 0 {
                    let mut d = *c * e[i] as f64 * pw[i][e[i] as usize - 1];
                    for k in 0..6 {
                        if k != i {
                            d *= pw[k][e[k] as usize];
                        }
                    }
                    g[i] += d;
                }
            }
        }
        (l, g)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Muscle {
    pub params: MuscleParameters,
    pub group: usize,
    pub path: LengthPolynomial,
}

/// The committed muscles with their paths.
pub fn gait2392_muscles() -> Vec<Muscle> {
    let mut muscles: Vec<Muscle> = Vec::new();
    for line in MUSCLES_CSV.lines().filter(|l| !l.starts_with('#') && !l.starts_with("muscle,")) {
        let c: Vec<&str> = line.split(',').collect();
        let num = |k: usize| c[k].trim().parse::<f64>().expect("committed table");
        let group = GROUPS.iter().position(|g| *g == c[1]).unwrap_or_else(|| panic!("group {}", c[1]));
        muscles.push(Muscle {
            params: MuscleParameters { name: c[0].to_string(), max_isometric_force_n: num(2), optimal_fiber_length_m: num(3), tendon_slack_length_m: num(4), pennation_angle_rad: num(5), max_contraction_velocity: num(6) },
            group,
            path: LengthPolynomial { terms: vec![] },
        });
    }
    for line in POLY_CSV.lines().filter(|l| !l.starts_with('#') && !l.starts_with("muscle,")) {
        let c: Vec<&str> = line.split(',').collect();
        let m = muscles.iter_mut().find(|m| m.params.name == c[0]).unwrap_or_else(|| panic!("muscle {}", c[0]));
        let e: [u8; 6] = std::array::from_fn(|i| c[2 + i].trim().parse().expect("committed table"));
        m.path.terms.push((c[1].trim().parse().expect("committed table"), e));
    }
    muscles
}

/// Stimulation of each group: node times and values.
#[derive(Debug, Clone, PartialEq)]
pub struct Stimulation {
    pub times_s: Vec<f64>,
    /// values[group][node]
    pub values: Vec<Vec<f64>>,
}

impl Stimulation {
    /// Seed 000: 5 nodes at 0, 50, 100, 150, 200 ms, all groups at `level`.
    pub fn constant(level: f64) -> Stimulation {
        Stimulation { times_s: vec![0.0, 0.05, 0.1, 0.15, 0.2], values: vec![vec![level; 5]; GROUPS.len()] }
    }
}

/// The muscles acting on a model through its six leg coordinates.
pub struct MuscleSet {
    pub muscles: Vec<Muscle>,
    /// The model's velocity index of each of the six coordinates.
    pub v_index: [usize; 6],
    /// The model's configuration index of each of the six coordinates.
    pub q_index: [usize; 6],
    pub stimulation: Stimulation,
    /// Last evaluation's tendon forces (N), for outputs.
    pub forces: Vec<f64>,
}

impl MuscleSet {
    pub fn new(model: &Model, joint_names: [&str; 6], stimulation: Stimulation) -> MuscleSet {
        let idx = |n: &str| model.joints.iter().find(|j| j.name == n).unwrap_or_else(|| panic!("joint {n}"));
        let q_index = joint_names.map(|n| idx(n).idx_q);
        let v_index = joint_names.map(|n| idx(n).idx_v);
        let muscles = gait2392_muscles();
        let n = muscles.len();
        MuscleSet { muscles, v_index, q_index, stimulation, forces: vec![0.0; n] }
    }

    /// Initial states: activation at the first node, fibres in static
    /// equilibrium at the configuration q.
    pub fn initial_states(&self, q: &[f64]) -> Vec<f64> {
        let c: [f64; 6] = std::array::from_fn(|i| q[self.q_index[i]]);
        let mut x = Vec::with_capacity(2 * self.muscles.len());
        for m in &self.muscles {
            let a = self.stimulation.values[m.group][0].max(crate::muscle::MIN_ACTIVATION);
            let (l_mt, _) = m.path.eval(&c);
            x.push(a);
            x.push(equilibrium_fiber_length(&m.params, l_mt, a));
        }
        x
    }
}

impl Actuation for MuscleSet {
    fn states(&self) -> usize {
        2 * self.muscles.len()
    }

    fn apply(&mut self, _model: &Model, t: f64, q: &[f64], _v: &[f64], x: &[f64], tau: &mut [f64], dx: &mut [f64]) {
        let c: [f64; 6] = std::array::from_fn(|i| q[self.q_index[i]]);
        for (k, m) in self.muscles.iter().enumerate() {
            let (a, l_m) = (x[2 * k], x[2 * k + 1]);
            let u = stimulation(&self.stimulation.times_s, &self.stimulation.values[m.group], t);
            dx[2 * k] = activation_rate(u, a);
            let (l_mt, dl) = m.path.eval(&c);
            let (v_m, f_t) = contraction(&m.params, l_mt, l_m.max(0.2 * m.params.optimal_fiber_length_m), a);
            dx[2 * k + 1] = v_m;
            self.forces[k] = f_t;
            for i in 0..6 {
                // Moment arm r = −∂L/∂q; generalized force r·F.
                tau[self.v_index[i]] -= dl[i] * f_t;
            }
        }
    }
}
