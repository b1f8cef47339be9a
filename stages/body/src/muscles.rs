//! The 31 Gait2392 right-leg muscles in McLean et al. 2008's 12 functional groups
//! (`data/muscles/gait2392_right_leg_muscles.csv`; our grouping, since the
//! study does not list it), with musculotendon lengths as polynomials of the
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

use std::sync::Arc;

use crate::model::Model;
use crate::muscle::{
    MuscleParameters, activation_rate, activation_time_constant, contraction_with_slope, equilibrium_fiber_length, stimulation,
};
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

/// L(q) = Σ c·Π qᵢ^eᵢ over the coordinates the muscle crosses (the others
/// have zero exponents in every term and are skipped).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LengthPolynomial {
    /// Which of the six coordinates appear.
    pub coords: Vec<usize>,
    /// Coefficient and exponents over `coords`.
    pub terms: Vec<(f64, Vec<u8>)>,
}

impl LengthPolynomial {
    /// Build from full six-coordinate terms.
    pub fn from_terms(full: &[(f64, [u8; 6])]) -> LengthPolynomial {
        let coords: Vec<usize> = (0..6).filter(|&i| full.iter().any(|(_, e)| e[i] > 0)).collect();
        let terms = full.iter().map(|(c, e)| (*c, coords.iter().map(|&i| e[i]).collect())).collect();
        LengthPolynomial { coords, terms }
    }

    /// Length and ∂L/∂qᵢ at the six coordinates, term by term (the
    /// reference for [`PathBasis`]).
    pub fn eval(&self, q: &[f64; 6]) -> (f64, [f64; 6]) {
        let pw = powers(&self.coords, q);
        let (mut l, mut g) = (0.0, [0.0; 6]);
        for (c, e) in &self.terms {
            let (m, d) = monomial(&pw, e, &self.coords);
            l += c * m;
            for i in 0..6 {
                g[i] += c * d[i];
            }
        }
        (l, g)
    }
}

/// Powers 0..=7 of each of `coords`' coordinates.
fn powers(coords: &[usize], q: &[f64; 6]) -> [[f64; 8]; 6] {
    let mut pw = [[1.0f64; 8]; 6];
    for (k, &i) in coords.iter().enumerate() {
        for p in 1..8 {
            pw[k][p] = pw[k][p - 1] * q[i];
        }
    }
    pw
}

/// A monomial Π q_k^e_k over `coords` and its gradient in the six
/// coordinates.
fn monomial(pw: &[[f64; 8]; 6], e: &[u8], coords: &[usize]) -> (f64, [f64; 6]) {
    let n = coords.len();
    let mut f = [1.0f64; 6];
    let mut prod = 1.0;
    for k in 0..n {
        f[k] = pw[k][e[k] as usize];
        prod *= f[k];
    }
    let mut d = [0.0; 6];
    for k in 0..n {
        if e[k] > 0 {
            let mut x = e[k] as f64 * pw[k][e[k] as usize - 1];
            for (j, fj) in f.iter().enumerate().take(n) {
                if j != k {
                    x *= fj;
                }
            }
            d[coords[k]] = x;
        }
    }
    (prod, d)
}

/// All muscles' lengths and moment arms from shared monomial tables: per
/// set of crossed coordinates, the values of every monomial that a length
/// polynomial or one of its derivatives uses; per muscle, dense coefficient
/// rows over its set's monomials for L and for each ∂L/∂qₖ (the derivative
/// polynomials are precomputed). An update is one product per monomial, an
/// evaluation (1 + coordinates) contiguous dot products. The basis is
/// immutable (part of a shared [`MuscleModel`]); the monomials' current
/// values live in a [`PathValues`] per simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct PathBasis {
    /// Per set: its coordinates and monomial exponents.
    sets: Vec<MonomialSet>,
    /// Per muscle: its set and its rows (row 0 = L, row 1 + k = ∂L/∂q of
    /// the set's k-th coordinate), each as long as the set's monomials.
    muscles: Vec<(usize, Vec<f64>)>,
}

#[derive(Debug, Clone, PartialEq)]
struct MonomialSet {
    coords: Vec<usize>,
    exponents: Vec<Vec<u8>>,
}

/// The current values of a [`PathBasis`]'s monomials, per set.
#[derive(Debug, Clone, PartialEq)]
pub struct PathValues(Vec<Vec<f64>>);

impl MonomialSet {
    fn index(&mut self, e: &[u8]) -> usize {
        match self.exponents.iter().position(|m| m == e) {
            Some(i) => i,
            None => {
                self.exponents.push(e.to_vec());
                self.exponents.len() - 1
            }
        }
    }
}

impl PathBasis {
    pub fn new(paths: &[&LengthPolynomial]) -> PathBasis {
        let mut sets: Vec<MonomialSet> = Vec::new();
        // (set, [(row, coefficient, monomial)]) per muscle; rows sized once
        // every monomial is known.
        let mut entries = Vec::new();
        for p in paths {
            let si = match sets.iter().position(|s| s.coords == p.coords) {
                Some(i) => i,
                None => {
                    sets.push(MonomialSet { coords: p.coords.clone(), exponents: Vec::new() });
                    sets.len() - 1
                }
            };
            let set = &mut sets[si];
            let mut list = Vec::new();
            for (c, e) in &p.terms {
                list.push((0, *c, set.index(e)));
                for k in 0..e.len() {
                    if e[k] > 0 {
                        let mut d = e.clone();
                        d[k] -= 1;
                        list.push((1 + k, c * e[k] as f64, set.index(&d)));
                    }
                }
            }
            entries.push((si, list));
        }
        let muscles = entries
            .into_iter()
            .map(|(si, list)| {
                let width = sets[si].exponents.len();
                let mut rows = vec![0.0; (1 + sets[si].coords.len()) * width];
                for (row, c, mi) in list {
                    rows[row * width + mi] += c;
                }
                (si, rows)
            })
            .collect();
        PathBasis { sets, muscles }
    }

    /// Zeroed monomial tables for this basis.
    pub fn values(&self) -> PathValues {
        PathValues(self.sets.iter().map(|s| vec![0.0; s.exponents.len()]).collect())
    }

    /// Refresh the monomial tables at the six coordinates.
    pub fn update(&self, q: &[f64; 6], values: &mut PathValues) {
        for (s, vals) in self.sets.iter().zip(&mut values.0) {
            let pw = powers(&s.coords, q);
            for (v, e) in vals.iter_mut().zip(&s.exponents) {
                *v = e.iter().enumerate().map(|(k, &p)| pw[k][p as usize]).product();
            }
        }
    }

    /// Length and gradient of muscle `m` from the current tables.
    pub fn eval(&self, m: usize, values: &PathValues) -> (f64, [f64; 6]) {
        let (s, rows) = &self.muscles[m];
        let set = &self.sets[*s];
        let vals = &values.0[*s];
        let width = vals.len();
        let dot = |r: usize| rows[r * width..(r + 1) * width].iter().zip(vals).map(|(a, b)| a * b).sum::<f64>();
        let mut g = [0.0; 6];
        for (k, &c) in set.coords.iter().enumerate() {
            g[c] = dot(1 + k);
        }
        (dot(0), g)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Muscle {
    pub params: MuscleParameters,
    pub group: usize,
    pub path: LengthPolynomial,
}

impl Muscle {
    /// The muscle on bones `s` times as long: optimal fibre and tendon slack
    /// lengths and the whole path (so its length and moment arms) scaled by
    /// `s` (McLean et al. 2008 scales each muscle to the bone closest to it).
    pub fn scaled(&self, s: f64) -> Muscle {
        let mut m = self.clone();
        m.params.optimal_fiber_length_m *= s;
        m.params.tendon_slack_length_m *= s;
        for (c, _) in &mut m.path.terms {
            *c *= s;
        }
        m
    }
}

/// The committed muscles with their paths.
pub fn gait2392_muscles() -> Vec<Muscle> {
    let mut muscles: Vec<Muscle> = Vec::new();
    for line in MUSCLES_CSV.lines().filter(|l| !l.starts_with('#') && !l.starts_with("muscle,")) {
        let c: Vec<&str> = line.split(',').collect();
        let num = |k: usize| c[k].trim().parse::<f64>().expect("committed table");
        let group = GROUPS.iter().position(|g| *g == c[1]).unwrap_or_else(|| panic!("group {}", c[1]));
        muscles.push(Muscle {
            params: MuscleParameters {
                name: c[0].to_string(),
                max_isometric_force_n: num(2),
                optimal_fiber_length_m: num(3),
                tendon_slack_length_m: num(4),
                pennation_angle_rad: num(5),
                max_contraction_velocity: num(6),
            },
            group,
            path: LengthPolynomial::default(),
        });
    }
    let mut full: Vec<Vec<(f64, [u8; 6])>> = vec![Vec::new(); muscles.len()];
    for line in POLY_CSV.lines().filter(|l| !l.starts_with('#') && !l.starts_with("muscle,")) {
        let c: Vec<&str> = line.split(',').collect();
        let k = muscles.iter().position(|m| m.params.name == c[0]).unwrap_or_else(|| panic!("muscle {}", c[0]));
        let e: [u8; 6] = std::array::from_fn(|i| c[2 + i].trim().parse().expect("committed table"));
        full[k].push((c[1].trim().parse().expect("committed table"), e));
    }
    for (m, terms) in muscles.iter_mut().zip(&full) {
        m.path = LengthPolynomial::from_terms(terms);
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
    /// McLean et al. 2008: 5 nodes at 0, 50, 100, 150, 200 ms, all groups at `level`.
    pub fn constant(level: f64) -> Stimulation {
        Stimulation { times_s: vec![0.0, 0.05, 0.1, 0.15, 0.2], values: vec![vec![level; 5]; GROUPS.len()] }
    }
}

/// The muscles of a model and how they reach it through its six leg
/// coordinates: immutable, shared (`Arc`) by every simulation of it.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleModel {
    pub muscles: Vec<Muscle>,
    /// The model's velocity index of each of the six coordinates.
    pub v_index: [usize; 6],
    /// The model's configuration index of each of the six coordinates.
    pub q_index: [usize; 6],
    basis: PathBasis,
}

impl MuscleModel {
    /// Given (e.g. scaled) muscles on the model's joints named `joint_names`
    /// (the six coordinates, in [`COORDINATES`]' order).
    pub fn new(model: &Model, joint_names: [&str; 6], muscles: Vec<Muscle>) -> MuscleModel {
        let idx = |n: &str| model.joints.iter().find(|j| j.name == n).unwrap_or_else(|| panic!("joint {n}"));
        let q_index = joint_names.map(|n| idx(n).idx_q);
        let v_index = joint_names.map(|n| idx(n).idx_v);
        let basis = PathBasis::new(&muscles.iter().map(|m| &m.path).collect::<Vec<_>>());
        MuscleModel { muscles, v_index, q_index, basis }
    }
}

/// The muscles acting in one simulation: a shared [`MuscleModel`], this
/// simulation's stimulation, and the scratch and outputs of its last
/// evaluation. Cloning one is cheap (the model is shared).
#[derive(Debug, Clone)]
pub struct MuscleSet {
    pub model: Arc<MuscleModel>,
    pub stimulation: Stimulation,
    /// Rigid tendons: the fibre follows the musculotendon length (its state
    /// is then unused and constant), which removes the stiff fibre dynamics.
    pub rigid_tendons: bool,
    /// Last evaluation's tendon forces (N), for outputs.
    pub forces: Vec<f64>,
    /// Last evaluation's ∂ẋᵢ/∂xᵢ (activation −1/τ, fibre ∂v_M/∂l_M) and
    /// dẋᵢ/dt at fixed states (fibre ∂v_M/∂l_MT·l̇_MT; activation 0).
    diagonal: Vec<f64>,
    forcing: Vec<f64>,
    paths: PathValues,
}

impl MuscleSet {
    pub fn new(model: &Model, joint_names: [&str; 6], stimulation: Stimulation) -> MuscleSet {
        MuscleSet::with_muscles(model, joint_names, gait2392_muscles(), stimulation)
    }

    /// A set of given (e.g. scaled) muscles.
    pub fn with_muscles(model: &Model, joint_names: [&str; 6], muscles: Vec<Muscle>, stimulation: Stimulation) -> MuscleSet {
        MuscleSet::of(Arc::new(MuscleModel::new(model, joint_names, muscles)), stimulation)
    }

    /// The muscles of a shared model with this stimulation.
    pub fn of(model: Arc<MuscleModel>, stimulation: Stimulation) -> MuscleSet {
        let n = model.muscles.len();
        let paths = model.basis.values();
        MuscleSet {
            model,
            stimulation,
            rigid_tendons: false,
            forces: vec![0.0; n],
            diagonal: vec![0.0; 2 * n],
            forcing: vec![0.0; 2 * n],
            paths,
        }
    }

    /// The muscles, in the model's order.
    pub fn muscles(&self) -> &[Muscle] {
        &self.model.muscles
    }

    /// Initial states: activation at the first node, fibres in static
    /// equilibrium at the configuration q.
    pub fn initial_states(&self, q: &[f64]) -> Vec<f64> {
        let c: [f64; 6] = std::array::from_fn(|i| q[self.model.q_index[i]]);
        let mut x = Vec::with_capacity(2 * self.model.muscles.len());
        for m in &self.model.muscles {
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
        2 * self.model.muscles.len()
    }

    fn outputs(&self) -> &[f64] {
        &self.forces
    }

    fn rate_linearisation(&self) -> (&[f64], &[f64]) {
        (&self.diagonal, &self.forcing)
    }

    fn apply(&mut self, _model: &Model, t: f64, q: &[f64], v: &[f64], x: &[f64], tau: &mut [f64], dx: &mut [f64]) {
        let model = &*self.model;
        let c: [f64; 6] = std::array::from_fn(|i| q[model.q_index[i]]);
        model.basis.update(&c, &mut self.paths);
        for (k, m) in model.muscles.iter().enumerate() {
            let (a, l_m) = (x[2 * k], x[2 * k + 1]);
            let u = stimulation(&self.stimulation.times_s, &self.stimulation.values[m.group], t);
            dx[2 * k] = activation_rate(u, a);
            self.diagonal[2 * k] = -1.0 / activation_time_constant(u, a);
            let (l_mt, dl) = model.basis.eval(k, &self.paths);
            let v_mt: f64 = (0..6).map(|i| dl[i] * v[model.v_index[i]]).sum();
            let f_t = if self.rigid_tendons {
                dx[2 * k + 1] = 0.0;
                self.diagonal[2 * k + 1] = 0.0;
                self.forcing[2 * k + 1] = 0.0;
                crate::muscle::rigid_tendon_force(&m.params, l_mt, v_mt, a)
            } else {
                let (v_m, f_t, slope) = contraction_with_slope(&m.params, l_mt, l_m.max(0.2 * m.params.optimal_fiber_length_m), a);
                dx[2 * k + 1] = v_m;
                self.diagonal[2 * k + 1] = slope.fibre;
                self.forcing[2 * k + 1] = slope.musculotendon * v_mt;
                f_t
            };
            self.forces[k] = f_t;
            for i in 0..6 {
                // Moment arm r = −∂L/∂q; generalized force r·F.
                tau[model.v_index[i]] -= dl[i] * f_t;
            }
        }
    }
}
