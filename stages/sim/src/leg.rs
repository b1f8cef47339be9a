//! McLean et al. 2008's right-leg model: Gait2392's pelvis and right leg (12 DoF,
//! `data/models/gait2392_right_leg.toml`), wobbling masses on the pelvis and
//! thigh, 91 foot–ground contact elements (`data/models/foot_contacts_91.csv`)
//! and the 31 Gait2392 muscles in 12 groups ([`stance_body::muscles`]).

use stance_body::model::{Model, ModelError};
use stance_body::muscles::{Muscle, MuscleSet, Stimulation, gait2392_muscles};
use stance_body::spatial::V3;
use stance_body::system::{ContactPoint, System, SystemData, SystemModel};
use stance_body::wobbling::{Wobble, add_wobbling_mass};

const LEG_TOML: &str = include_str!("../../../data/models/gait2392_right_leg.toml");
const CONTACTS_CSV: &str = include_str!("../../../data/models/foot_contacts_91.csv");

/// The rigid 12-DoF model.
pub fn rigid_model() -> Model {
    stance_body::toml_model::parse(LEG_TOML, "data/models/gait2392_right_leg.toml").expect("committed model is valid")
}

/// The 91 contact points (calcaneus frame).
pub fn contact_points() -> Vec<V3> {
    CONTACTS_CSV
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("element"))
        .map(|l| {
            let v: Vec<f64> = l.split(',').skip(1).map(|x| x.trim().parse().expect("committed table")).collect();
            V3::new(v[0], v[1], v[2])
        })
        .collect()
}

/// How far forward of the sole's back edge the heel pad reaches (m, in
/// the calcaneus frame, before scaling): the grid's first three rows, 21
/// of the 91 elements.
pub const HEEL_PAD_LENGTH_M: f64 = 0.06;

/// The contact elements under the heel pad (indices into
/// [`contact_points`]): those less than [`HEEL_PAD_LENGTH_M`] forward of
/// the back edge.
pub fn heel_elements() -> Vec<usize> {
    let points = contact_points();
    let back = points.iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
    (0..points.len()).filter(|&i| points[i].x < back + HEEL_PAD_LENGTH_M).collect()
}

/// Indices of the named joints in the rigid model.
pub struct LegJoints {
    pub pelvis: usize,
    pub hip: [usize; 3],
    pub knee: usize,
    pub ankle: usize,
    pub subtalar: usize,
}

pub fn joints(model: &Model) -> LegJoints {
    let idx = |n: &str| model.joints.iter().position(|j| j.name == n).unwrap_or_else(|| panic!("joint {n}"));
    LegJoints {
        pelvis: idx("pelvis"),
        hip: [idx("hip_r_1"), idx("hip_r_2"), idx("hip_r_3")],
        knee: idx("knee_r"),
        ankle: idx("ankle_r"),
        subtalar: idx("subtalar_r"),
    }
}

/// Wobbling-mass settings (McLean et al. 2008: 90 % of the pelvis mass, 15 Hz, 30 s⁻¹).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WobbleSpec {
    pub pelvis_mass_kg: f64,
    pub thigh_mass_kg: f64,
    pub natural_frequency_hz: f64,
    pub damping_rate: f64,
}

/// The model with its wobbling masses added, the contact elements on the
/// calcaneus, and the wobbles' spring–dampers.
pub fn model_with_soft_tissue(spec: &WobbleSpec) -> Result<(Model, Vec<ContactPoint>, Vec<Wobble>), ModelError> {
    add_soft_tissue(rigid_model(), spec)
}

/// [`model_with_soft_tissue`] on a given (e.g. scaled) rigid leg: wobbling
/// masses at the pelvis's and thigh's centres of mass, the 91 contact
/// elements (as given: scale them to the foot yourself) on the calcaneus.
pub fn add_soft_tissue(rigid: Model, spec: &WobbleSpec) -> Result<(Model, Vec<ContactPoint>, Vec<Wobble>), ModelError> {
    let mut m = rigid;
    let j = joints(&m);
    let pelvis_com = m.inertias[j.pelvis].com;
    let thigh_com = m.inertias[j.hip[2]].com;
    let mut wobbles = Vec::new();
    if spec.pelvis_mass_kg > 0.0 {
        wobbles.push(add_wobbling_mass(
            &mut m,
            "pelvis_wobble",
            j.pelvis,
            pelvis_com,
            spec.pelvis_mass_kg,
            spec.natural_frequency_hz,
            spec.damping_rate,
        )?);
    }
    if spec.thigh_mass_kg > 0.0 {
        wobbles.push(add_wobbling_mass(
            &mut m,
            "thigh_wobble",
            j.hip[2],
            thigh_com,
            spec.thigh_mass_kg,
            spec.natural_frequency_hz,
            spec.damping_rate,
        )?);
    }
    let contacts = contact_points().into_iter().map(|p| ContactPoint { body: j.subtalar, point: p }).collect();
    Ok((m, contacts, wobbles))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_leg_has_12_dof_and_91_contacts() {
        let m = rigid_model();
        assert_eq!(m.nv, 12);
        assert_eq!(m.nq, 13);
        assert_eq!(contact_points().len(), 91);
        let (m2, c, w) = model_with_soft_tissue(&WobbleSpec {
            pelvis_mass_kg: 10.6,
            thigh_mass_kg: 4.65,
            natural_frequency_hz: 15.0,
            damping_rate: 30.0,
        })
        .unwrap();
        assert_eq!((m2.nv, c.len(), w.len()), (18, 91, 2));
        assert!((m2.total_mass() - m.total_mass() - 10.6 - 4.65).abs() < 1e-12);
    }
}

/// A ready-to-run stance simulation of the right leg: the system (the
/// model with soft tissue and contacts), the muscles, an initial state
/// (heel just above the ground, the given pelvis velocity in the world) and
/// a workspace.
pub struct LegSimulation {
    pub system: SystemModel,
    pub muscles: MuscleSet,
    pub initial_state: Vec<f64>,
    pub data: SystemData,
}

impl LegSimulation {
    /// Start a simulation of this leg in its workspace, its muscles acting.
    pub fn start(&mut self) -> System<'_> {
        System::actuated(&self.system, &mut self.data, &mut self.muscles)
    }
}

/// Joint angles (rad) of the leg at heel strike, in the model's coordinates:
/// hip flexion, adduction, rotation, knee (negative = flexion, Gait2392's
/// sign), ankle, subtalar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Posture {
    pub hip: [f64; 3],
    pub knee: f64,
    pub ankle: f64,
    pub subtalar: f64,
    /// Pelvis linear velocity in the world (m/s).
    pub pelvis_velocity: V3,
    /// Pelvis orientation against upright (somersault, tilt, twist, rad;
    /// [`crate::scenario::pelvis_angles_deg`]'s angles); upright if `None`.
    pub pelvis_angles: Option<[f64; 3]>,
    /// Pelvis angular velocity in the world (rad/s).
    pub pelvis_angular_velocity: V3,
    /// Swing the leg back at contact (hip flexion velocity) so that the
    /// lowest contact element has no forward velocity, as a runner's
    /// retracting leg touches down; otherwise the leg moves with the pelvis.
    pub foot_still: bool,
    /// The lowest contact element's height above the ground at time 0 (m;
    /// [`DEFAULT_CLEARANCE_M`] by default, 0: contact at time 0).
    pub clearance_m: f64,
    /// Rates of the six leg coordinates at contact (rad/s, model signs:
    /// hip ×3, knee, ankle, subtalar), e.g. from a recording; `None` keeps
    /// the coordinate's rate (zero, or the hip's foot-still swing).
    pub joint_rates: [Option<f64>; 6],
}

impl Default for Posture {
    fn default() -> Self {
        Posture {
            hip: [0.35, 0.0, 0.0],
            knee: -0.35,
            ankle: 0.1,
            subtalar: 0.0,
            pelvis_velocity: V3::new(0.0, 0.0, -1.0),
            pelvis_angles: None,
            pelvis_angular_velocity: V3::zeros(),
            foot_still: false,
            clearance_m: DEFAULT_CLEARANCE_M,
            joint_rates: [None; 6],
        }
    }
}

/// The lowest contact element's height above the ground at time 0 unless
/// the posture says otherwise (m).
pub const DEFAULT_CLEARANCE_M: f64 = 0.001;

pub fn stance_simulation(spec: &WobbleSpec, posture: &Posture, stimulation: Stimulation) -> Result<LegSimulation, ModelError> {
    let (model, contacts, wobbles) = model_with_soft_tissue(spec)?;
    Ok(stance_from(model, contacts, wobbles, gait2392_muscles(), posture, stimulation))
}

/// The generalised positions and velocities of a leg at a posture: the
/// pelvis oriented, the joints set, the pelvis placed so that the lowest
/// contact element is `posture.clearance_m` above the ground, the velocities set (and, for
/// a foot kept still, the hip's swing solved) — the state
/// [`stance_from`] starts from, for a model already built (a Monte Carlo
/// sample of a prepared model).
pub fn stance_state(model: &Model, contacts: &[ContactPoint], posture: &Posture) -> (Vec<f64>, Vec<f64>) {
    use stance_body::algorithms::{Data, forward_kinematics, point_kinematics};
    let j = joints(model);
    let mut q = model.neutral();
    // Upright: OpenSim's Y-up pelvis turned +90° about x into the Z-up world.
    let upright = nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
    let orientation = match posture.pelvis_angles {
        Some(angles) => upright * crate::scenario::pelvis_rotation_from_angles(angles),
        None => upright,
    }
    .into_inner();
    let pq = model.joints[j.pelvis].idx_q;
    q[pq + 3..pq + 7].copy_from_slice(&[orientation.i, orientation.j, orientation.k, orientation.w]);
    let set = |q: &mut Vec<f64>, joint: usize, v: f64| q[model.joints[joint].idx_q] = v;
    for k in 0..3 {
        set(&mut q, j.hip[k], posture.hip[k]);
    }
    set(&mut q, j.knee, posture.knee);
    set(&mut q, j.ankle, posture.ankle);
    set(&mut q, j.subtalar, posture.subtalar);
    // Place the pelvis so the lowest contact element is at the clearance.
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &q, &vec![0.0; model.nv], &vec![0.0; model.nv]);
    let lowest = contacts.iter().map(|c| point_kinematics(&data, c.body, &c.point).0.z).fold(f64::MAX, f64::min);
    q[pq + 2] -= lowest - posture.clearance_m;
    let mut v = vec![0.0; model.nv];
    // The free joint's velocity is in the pelvis frame.
    let r = data.o_m_i[j.pelvis].rot;
    let local = r.transpose() * posture.pelvis_velocity;
    let pv = model.joints[j.pelvis].idx_v;
    v[pv..pv + 3].copy_from_slice(local.as_slice());
    v[pv + 3..pv + 6].copy_from_slice((r.transpose() * posture.pelvis_angular_velocity).as_slice());
    for (k, joint) in [j.hip[0], j.hip[1], j.hip[2], j.knee, j.ankle, j.subtalar].into_iter().enumerate() {
        if let Some(rate) = posture.joint_rates[k] {
            v[model.joints[joint].idx_v] = rate;
        }
    }
    // Given rates first; the foot-still swing then solves for the hip
    // flexion rate unless that is given too.
    if posture.foot_still && posture.joint_rates[0].is_none() {
        // The lowest element's forward velocity is linear in the hip
        // flexion rate ω: v(ω) = v(0) + ω·∂v/∂ω.
        let lowest = contacts
            .iter()
            .min_by(|a, b| point_kinematics(&data, a.body, &a.point).0.z.total_cmp(&point_kinematics(&data, b.body, &b.point).0.z))
            .expect("contact elements");
        let forward = |v: &[f64]| {
            let mut d = Data::new(model);
            forward_kinematics(model, &mut d, &q, v, &vec![0.0; model.nv]);
            point_kinematics(&d, lowest.body, &lowest.point).1.x
        };
        let hv = model.joints[j.hip[0]].idx_v;
        let mut unit = vec![0.0; model.nv];
        unit[hv] = 1.0;
        let (v0, dv) = (forward(&v), forward(&unit));
        if dv.abs() > 1e-9 {
            v[hv] = -v0 / dv;
        }
    }
    (q, v)
}

/// A stance simulation of a leg from its parts (e.g. a subject's scaled
/// leg, [`crate::subject::subject_stance`]): the initial state at the
/// posture, the lowest contact element at the posture's clearance.
pub fn stance_from(
    model: Model,
    contacts: Vec<ContactPoint>,
    wobbles: Vec<Wobble>,
    muscles: Vec<Muscle>,
    posture: &Posture,
    stimulation: Stimulation,
) -> LegSimulation {
    let (q, v) = stance_state(&model, &contacts, posture);
    let names = ["hip_r_1", "hip_r_2", "hip_r_3", "knee_r", "ankle_r", "subtalar_r"];
    let muscles = MuscleSet::with_muscles(&model, names, muscles, stimulation);
    let mut y = q.clone();
    y.extend(&v);
    y.extend(muscles.initial_states(&q));
    let system = SystemModel { contacts, wobbles, ..SystemModel::new(model) };
    let data = SystemData::new(&system);
    LegSimulation { system, muscles, initial_state: y, data }
}

/// McLean et al. 2008's wobbling masses for a model of this pelvis and thigh: 90 % of
/// the pelvis mass on the pelvis, and on the thigh the same share of its
/// mass (McLean et al. 2008 give no share for the thigh), 15 Hz, 30 s⁻¹.
pub fn seed_wobbles(model: &Model) -> WobbleSpec {
    let j = joints(model);
    WobbleSpec {
        pelvis_mass_kg: crate::subject::WOBBLE_SHARE * model.inertias[j.pelvis].mass,
        thigh_mass_kg: crate::subject::WOBBLE_SHARE * model.inertias[j.hip[2]].mass,
        natural_frequency_hz: crate::subject::WOBBLE_FREQUENCY_HZ,
        damping_rate: crate::subject::WOBBLE_DAMPING_PER_S,
    }
}
