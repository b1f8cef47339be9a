//! Scenarios on the engine: a subject's right leg from
//! heel strike, with the initial posture and velocity of a **sidestep** (McLean et al.
//! 2008: 0–200 ms) or a **single-leg drop landing** (Xu et al. 2024: from a
//! platform, initial contact velocity √(2gh), to 500 ms), stimulation nodes
//! per muscle group, integrated by linearly implicit Euler steps and
//! recorded at 1 ms. Parameters are TOML; every default is documented here.
//!
//! ```toml
//! scenario = "drop-landing"        # or "sidestep"
//! subject = { sex = "M", mass_kg = 81.9, height_m = 1.84 }
//! drop_height_m = 0.40             # drop landing
//! # speed_m_s = 5.0                # sidestep: horizontal approach speed
//! posture = { hip_flexion_deg = 20.0, knee_flexion_deg = 15.0, ankle_dorsiflexion_deg = -25.0 }
//! # optional initial velocities (e.g. measured at initial contact):
//! # velocity = { pelvis_m_s = [0.1, 0.0, -2.8], knee_flexion_deg_s = 150.0 }
//! # optional pelvis orientation against upright and angular velocity (world):
//! # pelvis = { somersault_deg = 5.0, tilt_deg = 0.0, twist_deg = 0.0, angular_velocity_deg_s = [0.0, 0.0, 0.0] }
//! stimulation = { vasti = [0.3, 0.6, 0.6, 0.4, 0.3], soleus = [0.4, 0.5, 0.5, 0.4, 0.3] }
//! default_stimulation = 0.2        # groups not listed, all five nodes
//! duration_s = 0.5
//! step_s = 0.0005
//! # integrator = "ros2"             # second order (default "euler")
//! # optional joint-range limits (crate::limits): passive moments at the ends of the normal ranges
//! # joint_limits = true
//! # optional physics beyond the study model's defaults (Physics; a diagnosis's candidates write it)
//! # physics = { wobble_share = 0.9, wobble_frequency_hz = 15.0, foot_friction = 0.8, joint_damping_nms_per_rad = 0.0 }
//! # optional between-trial SDs at heel strike, for Monte Carlo and synthetic trials (crate::perturb); a run ignores them
//! # variability = { trials = 10, posture_sd = { knee_flexion_deg = 2.1 }, velocity_sd = { knee_flexion_deg_s = 40.0 } }
//! # optional landing controller (crate::control): targets reached at T
//! control = { hip_flexion_deg = 33.0, knee_flexion_deg = 70.0, ankle_dorsiflexion_deg = 22.0,
//!             time_to_target_s = 0.2, stiffness_nm_per_rad = 900.0, damping_nms_per_rad = 36.0,
//!             ankle_relative_stiffness = 0.5, frontal_relative_stiffness = 1.0 }
//! ```
//!
//! Defaults — drop landing: 0.40 m, hip flexion 20°, knee flexion 15°,
//! ankle 25° plantarflexed (a forefoot landing; Xu et al. 2024's AICA range),
//! 0.5 s. Sidestep: 5.0 m/s forward and 0.5 m/s down at heel strike, hip
//! flexion 45°, abduction 10°, knee flexion 20°, ankle 10° dorsiflexed,
//! 0.2 s. Stimulation 0.2 in every group at the five nodes (0, 50, 100, 150,
//! 200 ms). Steps of 0.5 ms (the benchmark's accurate setting).
//!
//! The pelvis starts upright and still unless `pelvis` says otherwise; the
//! heel (or forefoot) 1 mm above the ground (`pelvis.clearance_mm`; 0 in
//! initial conditions from a recording's heel strike).
//! Without `control` the leg moves on open-loop stimulation alone and
//! collapses or kicks over within a few hundred milliseconds; with it the
//! six leg coordinates track a smooth reference (see [`crate::control`]).

use std::collections::BTreeMap;

use serde::Deserialize;
use stance_kinematics::inertia::Sex;

use crate::control::{Controlled, Tracking};
use crate::leg::{LegSimulation, Posture, joints};
use crate::subject::{Anthropometrics, subject_stance};
use stance_body::muscles::{GROUPS, MuscleSet, Stimulation};
use stance_body::spatial::V3;
use stance_body::system::{System, SystemData, SystemModel};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    Sidestep,
    DropLanding,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SubjectSpec {
    pub sex: String,
    pub mass_kg: f64,
    pub height_m: f64,
    pub thigh_m: Option<f64>,
    pub shank_m: Option<f64>,
    pub foot_m: Option<f64>,
    /// McLean et al. 2008's wobbling masses on the pelvis and thigh (default true).
    /// `false` keeps every segment rigid — the model inverse dynamics
    /// assumes — so that a synthetic cohort can test the measured chain
    /// without the soft tissue's own contribution to the joint loads.
    pub wobbling_masses: Option<bool>,
}

#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PostureSpec {
    pub hip_flexion_deg: Option<f64>,
    pub hip_adduction_deg: Option<f64>,
    pub hip_rotation_deg: Option<f64>,
    pub knee_flexion_deg: Option<f64>,
    pub ankle_dorsiflexion_deg: Option<f64>,
    pub subtalar_inversion_deg: Option<f64>,
}

/// Initial velocities at contact. The pelvis's replaces the scenario's
/// (√(2gh) down for a drop, the approach speed for a sidestep); a joint
/// rate replaces zero (or, for the sidestep's hip flexion, the swing that
/// keeps the foot still). Degrees per second, the studies' signs (knee flexion +).
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VelocitySpec {
    /// World frame: forward, left, up (m/s).
    pub pelvis_m_s: Option<[f64; 3]>,
    pub hip_flexion_deg_s: Option<f64>,
    pub hip_adduction_deg_s: Option<f64>,
    pub hip_rotation_deg_s: Option<f64>,
    pub knee_flexion_deg_s: Option<f64>,
    pub ankle_dorsiflexion_deg_s: Option<f64>,
    pub subtalar_inversion_deg_s: Option<f64>,
}

impl VelocitySpec {
    /// The six leg rates (deg/s) in the model's order: hip flexion,
    /// adduction, rotation, knee flexion, ankle dorsiflexion, subtalar
    /// inversion.
    pub fn leg_deg_s(&self) -> [Option<f64>; 6] {
        [
            self.hip_flexion_deg_s,
            self.hip_adduction_deg_s,
            self.hip_rotation_deg_s,
            self.knee_flexion_deg_s,
            self.ankle_dorsiflexion_deg_s,
            self.subtalar_inversion_deg_s,
        ]
    }
}

/// The pelvis at contact (e.g. from `model_coordinates` at initial
/// contact): its orientation against upright and its angular velocity.
/// Absent angles keep it upright, an absent angular velocity is zero.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PelvisSpec {
    /// Anterior tilt (+), about the pelvis's lateral axis (deg).
    pub somersault_deg: Option<f64>,
    /// Right side down (+), about its forward axis (deg).
    pub tilt_deg: Option<f64>,
    /// Front turning left (+), about its long axis (deg).
    pub twist_deg: Option<f64>,
    /// World frame: forward, left, up (deg/s).
    pub angular_velocity_deg_s: Option<[f64; 3]>,
    /// The lowest contact element's height above the ground at time 0
    /// (mm): the pelvis is placed so. 1 mm when absent (a short flight
    /// before contact); initial conditions taken at a recording's heel
    /// strike say 0, so that the simulated contact starts at time 0 as the
    /// recording's does (a clearance delays it by clearance / landing speed
    /// — 2.3 ms for 1 mm at 0.43 m/s — which a diagnosis would fit as a
    /// force plate's clock offset).
    pub clearance_mm: Option<f64>,
}

/// The landing controller ([`crate::control`]): the six leg coordinates
/// are tracked from the contact posture to a target posture reached at
/// `time_to_target_s`. Absent targets keep the contact posture's value.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControlSpec {
    pub hip_flexion_deg: Option<f64>,
    pub hip_adduction_deg: Option<f64>,
    pub hip_rotation_deg: Option<f64>,
    pub knee_flexion_deg: Option<f64>,
    pub ankle_dorsiflexion_deg: Option<f64>,
    pub subtalar_inversion_deg: Option<f64>,
    /// T (s), default 0.15.
    pub time_to_target_s: Option<f64>,
    /// K for hip, knee, ankle and subtalar (N m/rad), default 400.
    pub stiffness_nm_per_rad: Option<f64>,
    /// D (N m s/rad), default 25.
    pub damping_nms_per_rad: Option<f64>,
    /// K and D of the ankle and subtalar joints relative to the others
    /// (default 1): an ankle that yields on contact, as in forefoot landings.
    pub ankle_relative_stiffness: Option<f64>,
    /// K and D of hip adduction, hip rotation and subtalar inversion
    /// relative to the sagittal coordinates (default 1): low values let the
    /// closed chain (foot held by friction) settle its frontal and
    /// transverse angles, which otherwise fight the oblique ankle axis.
    pub frontal_relative_stiffness: Option<f64>,
    /// A second phase (a sidestep's push-off): from the target on to this
    /// posture (absent angles keep the target's), reached `then_time_s`
    /// after contact (after `time_to_target_s`).
    pub then: Option<PostureSpec>,
    pub then_time_s: Option<f64>,
}

impl ControlSpec {
    /// The first target as a posture.
    fn target(&self) -> PostureSpec {
        PostureSpec {
            hip_flexion_deg: self.hip_flexion_deg,
            hip_adduction_deg: self.hip_adduction_deg,
            hip_rotation_deg: self.hip_rotation_deg,
            knee_flexion_deg: self.knee_flexion_deg,
            ankle_dorsiflexion_deg: self.ankle_dorsiflexion_deg,
            subtalar_inversion_deg: self.subtalar_inversion_deg,
        }
    }
}

/// The six tracked coordinates (model signs: the knee's is −flexion) of a
/// posture, `fallback` where an angle is absent.
fn coordinates(p: &PostureSpec, fallback: &[f64; 6]) -> [f64; 6] {
    let angles = [
        p.hip_flexion_deg,
        p.hip_adduction_deg,
        p.hip_rotation_deg,
        p.knee_flexion_deg,
        p.ankle_dorsiflexion_deg,
        p.subtalar_inversion_deg,
    ];
    let sign = [1.0, 1.0, 1.0, -1.0, 1.0, 1.0];
    std::array::from_fn(|k| angles[k].map_or(fallback[k], |d| sign[k] * d.to_radians()))
}

/// The stimulation of groups a parameter file does not list (all five
/// nodes), unless it sets `default_stimulation`.
pub const DEFAULT_STIMULATION: f64 = 0.2;

/// A subject's between-trial variability at heel strike: the SD of each
/// initial condition over the subject's trials (`stance-calibrate targets`
/// writes it). The perturbations of Monte Carlo and of the muscle-driven
/// synthetic trials draw from it ([`crate::perturb`]); a simulation itself
/// ignores it. Absent fields are not perturbed.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Variability {
    /// Trials the SDs are over.
    pub trials: Option<usize>,
    /// SDs of the posture (deg).
    #[serde(default)]
    pub posture_sd: PostureSpec,
    /// SDs of the velocities (m/s, deg/s).
    #[serde(default)]
    pub velocity_sd: VelocitySpec,
    /// SDs of the pelvis's orientation (deg) and angular velocity (deg/s).
    #[serde(default)]
    pub pelvis_sd: PelvisSpec,
}

/// The depth at which a heel pad of another exponent
/// (`physics.heel_pad_exponent`) gives the force of its stiffness's
/// Hertzian law (m): a shoe sole's compression under standing.
pub const HEEL_PAD_REFERENCE_DEPTH_M: f64 = 0.003;

/// Physics beyond the study model's defaults (what a diagnosis's
/// candidates change; [`Physics::to_toml`] writes it back). Every absent
/// field keeps the model's own value, so an empty table — or one giving the
/// defaults — is the model exactly, bit for bit.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    /// The wobbling masses' share of the pelvis's (rest of the body's) and
    /// the thigh's mass, 0–0.95 (McLean et al. 2008: 0.9; 0 leaves them
    /// out). Needs wobbling masses (`subject.wobbling_masses` not false).
    pub wobble_share: Option<f64>,
    /// Their undamped natural frequency, 2–60 Hz (15).
    pub wobble_frequency_hz: Option<f64>,
    /// Their damping rate σ (the free oscillation decays as e^(−σt)),
    /// 0–300 s⁻¹ (30).
    pub wobble_damping_per_s: Option<f64>,
    /// The foot–ground Coulomb friction coefficient μ, 0.05–3 (0.8) …
    pub foot_friction: Option<f64>,
    /// … and its regularisation velocity v_ε, 0.02–1 m/s (0.1: full
    /// Coulomb friction once sliding is well past it; see
    /// `stance_body::contact`). No diagnosis candidate fits it: it draws
    /// friction by a law other than the `foot_friction` candidate's.
    pub foot_slip_velocity_m_s: Option<f64>,
    /// Each of the 91 contact elements' stiffness k, 10³–10⁸ N/m^1.5 (10⁵).
    pub contact_stiffness_n_per_m15: Option<f64>,
    /// Their Hunt–Crossley damping c, 0–20 s/m (1).
    pub contact_damping_s_per_m: Option<f64>,
    /// Viscous damping at every joint of the leg (the hip's three, knee,
    /// ankle, subtalar), 0–50 N m s/rad (0).
    pub joint_damping_nms_per_rad: Option<f64>,
    /// The joint-range limits' stiffness beyond their transition
    /// ([`crate::limits`]), 0.5–500 N m/deg (10); acts with
    /// `joint_limits = true`.
    pub end_range_stiffness_nm_per_deg: Option<f64>,
    /// A heel pad: the contact elements under the heel
    /// ([`crate::leg::heel_elements`]: the 21 within 6 cm of the sole's
    /// back edge) with a
    /// stiffness of their own, 10³–10⁸ N/m^1.5 (the sole's) …
    pub heel_pad_stiffness_n_per_m15: Option<f64>,
    /// … and Hunt–Crossley damping, 0–20 s/m (the sole's) …
    pub heel_pad_damping_s_per_m: Option<f64>,
    /// … and the exponent n of its force law, 1–3 (the sole's Hertzian
    /// 1.5): F = k·δ_r^1.5·(δ/δ_r)ⁿ·(1 + c·δ̇) with δ_r =
    /// [`HEEL_PAD_REFERENCE_DEPTH_M`], so that k keeps its unit and is the
    /// same force at 3 mm whatever n. No diagnosis candidate fits it: it
    /// draws a heel pad by a law other than the `heel_pad` candidate's.
    pub heel_pad_exponent: Option<f64>,
    /// The thigh's, shank's and foot's masses and moments of inertia ×
    /// this, 0.5–1.5 (1; the rest of the body keeps the total mass) …
    pub leg_mass_scale: Option<f64>,
    /// … and the thigh's and shank's centres of mass moved this share of
    /// the joint-to-joint length distally, −0.1…+0.1 (0; de Leva's
    /// fractions otherwise).
    pub leg_com_shift: Option<f64>,
}

impl Physics {
    /// The fields given, as (name, value), in declaration order.
    pub fn given(&self) -> Vec<(&'static str, f64)> {
        [
            ("wobble_share", self.wobble_share),
            ("wobble_frequency_hz", self.wobble_frequency_hz),
            ("wobble_damping_per_s", self.wobble_damping_per_s),
            ("foot_friction", self.foot_friction),
            ("foot_slip_velocity_m_s", self.foot_slip_velocity_m_s),
            ("contact_stiffness_n_per_m15", self.contact_stiffness_n_per_m15),
            ("contact_damping_s_per_m", self.contact_damping_s_per_m),
            ("joint_damping_nms_per_rad", self.joint_damping_nms_per_rad),
            ("end_range_stiffness_nm_per_deg", self.end_range_stiffness_nm_per_deg),
            ("heel_pad_stiffness_n_per_m15", self.heel_pad_stiffness_n_per_m15),
            ("heel_pad_damping_s_per_m", self.heel_pad_damping_s_per_m),
            ("heel_pad_exponent", self.heel_pad_exponent),
            ("leg_mass_scale", self.leg_mass_scale),
            ("leg_com_shift", self.leg_com_shift),
        ]
        .into_iter()
        .filter_map(|(n, v)| v.map(|v| (n, v)))
        .collect()
    }

    /// The field named `name` ([`Physics::given`]'s names), to set.
    pub fn slot_mut(&mut self, name: &str) -> Option<&mut Option<f64>> {
        Some(match name {
            "wobble_share" => &mut self.wobble_share,
            "wobble_frequency_hz" => &mut self.wobble_frequency_hz,
            "wobble_damping_per_s" => &mut self.wobble_damping_per_s,
            "foot_friction" => &mut self.foot_friction,
            "foot_slip_velocity_m_s" => &mut self.foot_slip_velocity_m_s,
            "contact_stiffness_n_per_m15" => &mut self.contact_stiffness_n_per_m15,
            "contact_damping_s_per_m" => &mut self.contact_damping_s_per_m,
            "joint_damping_nms_per_rad" => &mut self.joint_damping_nms_per_rad,
            "end_range_stiffness_nm_per_deg" => &mut self.end_range_stiffness_nm_per_deg,
            "heel_pad_stiffness_n_per_m15" => &mut self.heel_pad_stiffness_n_per_m15,
            "heel_pad_damping_s_per_m" => &mut self.heel_pad_damping_s_per_m,
            "heel_pad_exponent" => &mut self.heel_pad_exponent,
            "leg_mass_scale" => &mut self.leg_mass_scale,
            "leg_com_shift" => &mut self.leg_com_shift,
            _ => return None,
        })
    }

    /// A `physics = { … }` line that [`Params::parse`] reads back to the
    /// same values (shortest round-trip decimals); empty when nothing is
    /// given.
    pub fn to_toml(&self) -> String {
        let given = self.given();
        if given.is_empty() {
            return String::new();
        }
        let fields: Vec<String> = given.iter().map(|(n, v)| format!("{n} = {v}")).collect();
        format!("physics = {{ {} }}\n", fields.join(", "))
    }

    fn check(&self) -> Result<(), ScenarioError> {
        let ranges = [
            ("wobble_share", 0.0, 0.95),
            ("wobble_frequency_hz", 2.0, 60.0),
            ("wobble_damping_per_s", 0.0, 300.0),
            ("foot_friction", 0.05, 3.0),
            ("foot_slip_velocity_m_s", 0.02, 1.0),
            ("contact_stiffness_n_per_m15", 1e3, 1e8),
            ("contact_damping_s_per_m", 0.0, 20.0),
            ("joint_damping_nms_per_rad", 0.0, 50.0),
            ("end_range_stiffness_nm_per_deg", 0.5, 500.0),
            ("heel_pad_stiffness_n_per_m15", 1e3, 1e8),
            ("heel_pad_damping_s_per_m", 0.0, 20.0),
            ("heel_pad_exponent", 1.0, 3.0),
            ("leg_mass_scale", 0.5, 1.5),
            ("leg_com_shift", -0.1, 0.1),
        ];
        for (name, v) in self.given() {
            let (_, lo, hi) = ranges.iter().find(|r| r.0 == name).expect("every field has a range");
            if !(v >= *lo && v <= *hi) {
                return Err(err(format!("physics.{name} = {v}: expected {lo}–{hi}")));
            }
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Params {
    pub scenario: Kind,
    pub subject: Option<SubjectSpec>,
    #[serde(default)]
    pub trial: Option<String>,
    pub drop_height_m: Option<f64>,
    pub speed_m_s: Option<f64>,
    #[serde(default)]
    pub posture: PostureSpec,
    /// Initial velocities (e.g. from a recording at initial contact):
    /// absent ones keep the scenario's.
    #[serde(default)]
    pub velocity: VelocitySpec,
    /// The pelvis's orientation and angular velocity at contact: upright
    /// and still by default.
    #[serde(default)]
    pub pelvis: PelvisSpec,
    #[serde(default)]
    pub stimulation: BTreeMap<String, [f64; 5]>,
    pub default_stimulation: Option<f64>,
    pub duration_s: Option<f64>,
    pub step_s: Option<f64>,
    /// The fixed-step integrator: `euler` (linearly implicit Euler, first
    /// order, the default) or `ros2` (the second-order Rosenbrock
    /// W-method, about 1.5 times the cost of a step; docs/measured.md has
    /// the convergence study).
    #[serde(default)]
    pub integrator: Option<stance_body::system::Integrator>,
    /// With `ros2`: choose each step by its error estimate instead
    /// (`stance_body::system::System::advance_adaptive`), steps from 1 ms
    /// down to `step_s` halved (1 ms/16 when `step_s` is not given), each
    /// step's estimate at most this (rad, m; relative for velocities).
    #[serde(default)]
    pub tolerance: Option<f64>,
    /// Tracking control; none by default (open-loop stimulation only).
    #[serde(default)]
    pub control: Option<ControlSpec>,
    /// Joint-range limits ([`crate::limits`]): passive moments at the ends
    /// of the leg's normal ranges of motion; off by default.
    #[serde(default)]
    pub joint_limits: Option<bool>,
    /// The subject's between-trial variability at heel strike (what
    /// Monte Carlo perturbs with); not used by the simulation.
    #[serde(default)]
    pub variability: Option<Variability>,
    /// Physics beyond the study model's defaults ([`Physics`]).
    #[serde(default)]
    pub physics: Option<Physics>,
}

#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{0}")]
    Params(String),
    #[error(transparent)]
    Model(#[from] stance_body::model::ModelError),
}

/// One recorded millisecond.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub time_s: f64,
    pub grf: V3,
    pub cop: V3,
    /// Pelvis somersault, tilt, twist; hip flexion, adduction, rotation;
    /// knee flexion; ankle dorsiflexion; subtalar inversion (degrees).
    pub angles_deg: [f64; 9],
    /// Anterior drawer (N, intersegmental), extension, valgus, external
    /// rotation (N m).
    pub knee: [f64; 4],
    /// The quadriceps' and the hamstrings' contributions to the anterior
    /// drawer (N; see [`MuscleDrawer`]): the drawer the knee's passive
    /// structures carry is `knee[0]` plus both.
    pub knee_muscle_drawer: [f64; 2],
    pub muscle_forces: Vec<f64>,
    pub activations: Vec<f64>,
    pub excitations: Vec<f64>,
}

pub struct Outcome {
    pub params: Params,
    pub muscles: Vec<(String, String)>,
    pub samples: Vec<Sample>,
}

fn err(m: impl Into<String>) -> ScenarioError {
    ScenarioError::Params(m.into())
}

impl SubjectSpec {
    /// A subject of this sex, mass and height: segment lengths from the
    /// anthropometrics, wobbling masses by default.
    pub fn basic(sex: &str, mass_kg: f64, height_m: f64) -> SubjectSpec {
        SubjectSpec { sex: sex.to_string(), mass_kg, height_m, thigh_m: None, shank_m: None, foot_m: None, wobbling_masses: None }
    }

    /// The subject as an inline TOML table that [`Params::parse`] reads
    /// back to the same values (shortest round-trip decimals; absent
    /// fields left out).
    pub fn to_toml(&self) -> String {
        let mut fields =
            vec![format!("sex = \"{}\"", self.sex), format!("mass_kg = {}", self.mass_kg), format!("height_m = {}", self.height_m)];
        for (name, v) in [("thigh_m", self.thigh_m), ("shank_m", self.shank_m), ("foot_m", self.foot_m)] {
            if let Some(v) = v {
                fields.push(format!("{name} = {v}"));
            }
        }
        if let Some(w) = self.wobbling_masses {
            fields.push(format!("wobbling_masses = {w}"));
        }
        format!("{{ {} }}", fields.join(", "))
    }

    /// A subject from the command line's `SEX,MASS_KG,HEIGHT_M` (e.g.
    /// `M,81.9,1.84`); segment lengths from the anthropometrics, wobbling
    /// masses by default. `prepare` checks the values.
    pub fn from_cli(text: &str) -> Result<SubjectSpec, ScenarioError> {
        let f: Vec<&str> = text.split(',').map(str::trim).collect();
        if f.len() != 3 {
            return Err(err(format!("--subject `{text}`: expected SEX,MASS_KG,HEIGHT_M, e.g. M,81.9,1.84")));
        }
        let num = |x: &str, what: &str| -> Result<f64, ScenarioError> {
            x.parse().map_err(|_| err(format!("--subject `{text}`: {what} `{x}` is not a number")))
        };
        Ok(SubjectSpec {
            sex: f[0].to_string(),
            mass_kg: num(f[1], "mass")?,
            height_m: num(f[2], "height")?,
            thigh_m: None,
            shank_m: None,
            foot_m: None,
            wobbling_masses: None,
        })
    }
}

impl Params {
    pub fn parse(text: &str, source: &str) -> Result<Params, ScenarioError> {
        toml::from_str(text).map_err(|e| err(format!("{source}: {e}")))
    }
}

/// Pelvis somersault (anterior tilt +), tilt (right side down +) and twist
/// (front turning left +) in degrees, from the free joint's quaternion
/// [x, y, z, w]: its orientation against upright by Gait2392's sequence
/// (about the pelvis's lateral, then forward, then long axis). Gait2392's
/// pelvis_tilt about +Z (to the right) is posterior tilt, so somersault is
/// its negative, matching hip flexion's sense.
pub fn pelvis_angles_deg(quat_xyzw: &[f64]) -> [f64; 3] {
    let upright = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), std::f64::consts::FRAC_PI_2).into_inner();
    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(quat_xyzw[3], quat_xyzw[0], quat_xyzw[1], quat_xyzw[2]));
    let rel = upright.transpose() * q.to_rotation_matrix().into_inner();
    let [a, b, g] = stance_kinematics::jcs::cardan_zxy(&nalgebra::Matrix3::identity(), &rel);
    [-a.to_degrees(), b.to_degrees(), g.to_degrees()]
}

/// The pelvis's rotation against upright from its somersault, tilt and
/// twist (rad): the inverse of [`pelvis_angles_deg`] (Gait2392's sequence,
/// somersault the negative of the first angle).
pub fn pelvis_rotation_from_angles([somersault, tilt, twist]: [f64; 3]) -> nalgebra::UnitQuaternion<f64> {
    use nalgebra::{UnitQuaternion, Vector3};
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -somersault)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), tilt)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), twist)
}

/// What a scenario's observer sees at each recorded instant.
pub struct Observation<'a, 's> {
    pub time_s: f64,
    pub system: &'a mut System<'s>,
    pub state: &'a [f64],
}

/// A prepared scenario: the subject's leg, its initial state, controller
/// and integration settings.
pub struct Prepared {
    pub params: Params,
    pub sim: LegSimulation,
    pub tracking: Option<Tracking>,
    pub limits: Option<crate::limits::JointLimits>,
    pub duration_s: f64,
    pub step_s: f64,
    pub integrator: stance_body::system::Integrator,
    /// The step-size control when steps adapt (`tolerance` given).
    pub adaptive: Option<stance_body::system::Adaptive>,
}

/// The posture at contact and the stimulation of a scenario's parameters
/// (their initial conditions and stimulation checked): what [`prepare`]
/// builds the simulation at, and what [`Prepared::restart`] starts a
/// prepared model from.
fn posture_and_stimulation(params: &Params) -> Result<(Posture, Stimulation), ScenarioError> {
    let p = &params.posture;
    let drop = params.scenario == Kind::DropLanding;
    let deg = |v: Option<f64>, d: f64| v.unwrap_or(d).to_radians();
    let velocity = if drop {
        let h = params.drop_height_m.unwrap_or(0.40);
        if !(0.0..=1.5).contains(&h) {
            return Err(err(format!("drop_height_m = {h}: expected 0–1.5 m")));
        }
        V3::new(0.0, 0.0, -(2.0 * 9.81 * h).sqrt())
    } else {
        let s = params.speed_m_s.unwrap_or(5.0);
        if !(0.0..=10.0).contains(&s) {
            return Err(err(format!("speed_m_s = {s}: expected 0–10 m/s")));
        }
        V3::new(s, 0.0, -0.5)
    };
    let velocity = match params.velocity.pelvis_m_s {
        Some(v) if v.iter().all(|x| x.is_finite() && x.abs() <= 15.0) => V3::new(v[0], v[1], v[2]),
        Some(v) => return Err(err(format!("velocity.pelvis_m_s = {v:?}: expected three finite components of at most 15 m/s"))),
        None => velocity,
    };
    let w = &params.velocity;
    for (name, r) in [
        ("hip_flexion", w.hip_flexion_deg_s),
        ("hip_adduction", w.hip_adduction_deg_s),
        ("hip_rotation", w.hip_rotation_deg_s),
        ("knee_flexion", w.knee_flexion_deg_s),
        ("ankle_dorsiflexion", w.ankle_dorsiflexion_deg_s),
        ("subtalar_inversion", w.subtalar_inversion_deg_s),
    ] {
        if let Some(r) = r
            && !(r.is_finite() && r.abs() <= 3000.0)
        {
            return Err(err(format!("velocity.{name}_deg_s = {r}: expected at most 3000 °/s in magnitude")));
        }
    }
    let posture = Posture {
        hip: [
            deg(p.hip_flexion_deg, if drop { 20.0 } else { 45.0 }),
            deg(p.hip_adduction_deg, if drop { 0.0 } else { -10.0 }),
            deg(p.hip_rotation_deg, 0.0),
        ],
        knee: -deg(p.knee_flexion_deg, if drop { 15.0 } else { 20.0 }),
        ankle: deg(p.ankle_dorsiflexion_deg, if drop { -25.0 } else { 10.0 }),
        subtalar: deg(p.subtalar_inversion_deg, 0.0),
        pelvis_velocity: velocity,
        pelvis_angles: {
            let pl = &params.pelvis;
            let angles = [pl.somersault_deg, pl.tilt_deg, pl.twist_deg];
            for (name, a) in ["somersault", "tilt", "twist"].iter().zip(angles) {
                if let Some(a) = a
                    && !(a.is_finite() && a.abs() <= 180.0)
                {
                    return Err(err(format!("pelvis.{name}_deg = {a}: expected an angle of at most 180° in magnitude")));
                }
            }
            angles.iter().any(Option::is_some).then(|| angles.map(|a| a.unwrap_or(0.0).to_radians()))
        },
        clearance_m: match params.pelvis.clearance_mm {
            None => crate::leg::DEFAULT_CLEARANCE_M,
            Some(c) if c.is_finite() && (0.0..=50.0).contains(&c) => c * 1e-3,
            Some(c) => return Err(err(format!("pelvis.clearance_mm = {c}: expected millimetres from 0 to 50"))),
        },
        pelvis_angular_velocity: match params.pelvis.angular_velocity_deg_s {
            None => V3::zeros(),
            Some(w) if w.iter().all(|x| x.is_finite() && x.abs() <= 3000.0) => V3::new(w[0], w[1], w[2]) * std::f64::consts::PI / 180.0,
            Some(w) => {
                return Err(err(format!("pelvis.angular_velocity_deg_s = {w:?}: expected three finite components of at most 3000 °/s")));
            }
        },
        foot_still: !drop,
        joint_rates: {
            let rates = params.velocity.leg_deg_s();
            let sign = [1.0, 1.0, 1.0, -1.0, 1.0, 1.0];
            std::array::from_fn(|k| rates[k].map(|r| sign[k] * r.to_radians()))
        },
    };
    let level = params.default_stimulation.unwrap_or(DEFAULT_STIMULATION);
    if !(0.0..=1.0).contains(&level) {
        return Err(err(format!("default_stimulation = {level}: stimulation is 0–1")));
    }
    let mut stim = Stimulation::constant(level);
    for (group, values) in &params.stimulation {
        let g = GROUPS
            .iter()
            .position(|x| x == group)
            .ok_or_else(|| err(format!("stimulation.{group}: not a muscle group (groups: {})", GROUPS.join(", "))))?;
        if values.iter().any(|v| !(0.0..=1.0).contains(v)) {
            return Err(err(format!("stimulation.{group} = {values:?}: stimulation is 0–1")));
        }
        stim.values[g] = values.to_vec();
    }
    Ok((posture, stim))
}

/// Check the parameters and build the subject's leg at initial contact.
pub fn prepare(params: &Params) -> Result<Prepared, ScenarioError> {
    let Some(spec) = &params.subject else {
        return Err(err("no subject: give [subject] (sex, mass_kg, height_m) in the parameters or --subject SEX,MASS_KG,HEIGHT_M"));
    };
    let sex = match spec.sex.as_str() {
        "M" | "m" | "male" => Sex::Male,
        "F" | "f" | "female" => Sex::Female,
        other => return Err(err(format!("subject.sex = `{other}`: expected M or F"))),
    };
    let physics = params.physics.clone().unwrap_or_default();
    physics.check()?;
    let wobbling = spec.wobbling_masses.unwrap_or(true);
    if !wobbling && physics.wobble_share.is_some_and(|s| s > 0.0) {
        return Err(err("physics.wobble_share needs wobbling masses: the subject has wobbling_masses = false"));
    }
    let tissue = crate::subject::SoftTissue {
        share: if wobbling { physics.wobble_share.unwrap_or(crate::subject::WOBBLE_SHARE) } else { 0.0 },
        natural_frequency_hz: physics.wobble_frequency_hz.unwrap_or(crate::subject::WOBBLE_FREQUENCY_HZ),
        damping_rate: physics.wobble_damping_per_s.unwrap_or(crate::subject::WOBBLE_DAMPING_PER_S),
    };
    let subject = crate::subject::subject_leg_adjusted(
        &Anthropometrics {
            sex,
            mass_kg: spec.mass_kg,
            height_m: spec.height_m,
            thigh_m: spec.thigh_m,
            shank_m: spec.shank_m,
            foot_m: spec.foot_m,
        },
        &tissue,
        &crate::subject::SegmentAdjustment {
            mass_scale: physics.leg_mass_scale.unwrap_or(1.0),
            com_shift: physics.leg_com_shift.unwrap_or(0.0),
        },
    )?;
    let (posture, stim) = posture_and_stimulation(params)?;
    let drop = params.scenario == Kind::DropLanding;
    let duration = params.duration_s.unwrap_or(if drop { 0.5 } else { 0.2 });
    let step = params.step_s.unwrap_or(5e-4);
    if !(duration > 0.0 && duration <= 5.0) {
        return Err(err(format!("duration_s = {duration}: expected 0–5 s")));
    }
    let per_ms = (1e-3 / step).round();
    if !(per_ms >= 1.0 && ((1e-3 / step) - per_ms).abs() < 1e-9) {
        return Err(err(format!("step_s = {step}: must divide 1 ms (e.g. 0.001, 0.0005, 0.00025)")));
    }
    let integrator = params.integrator.unwrap_or_default();
    let adaptive = match params.tolerance {
        None => None,
        Some(t) if !(t > 0.0 && t.is_finite()) => return Err(err(format!("tolerance = {t}: expected a positive number"))),
        Some(_) if integrator != stance_body::system::Integrator::Ros2 => {
            return Err(err("tolerance: adaptive steps need integrator = \"ros2\"".to_string()));
        }
        Some(t) => Some(stance_body::system::Adaptive { tolerance: t, max_step_s: 1e-3, min_step_s: params.step_s.unwrap_or(1e-3 / 16.0) }),
    };
    let mut sim = subject_stance(subject, &posture, stim);
    let contact = &mut sim.system.contact;
    contact.friction = physics.foot_friction.unwrap_or(contact.friction);
    contact.slip_velocity = physics.foot_slip_velocity_m_s.unwrap_or(contact.slip_velocity);
    contact.stiffness = physics.contact_stiffness_n_per_m15.unwrap_or(contact.stiffness);
    contact.damping = physics.contact_damping_s_per_m.unwrap_or(contact.damping);
    if physics.heel_pad_stiffness_n_per_m15.is_some() || physics.heel_pad_damping_s_per_m.is_some() || physics.heel_pad_exponent.is_some() {
        let mut pad = *contact;
        pad.stiffness = physics.heel_pad_stiffness_n_per_m15.unwrap_or(pad.stiffness);
        pad.damping = physics.heel_pad_damping_s_per_m.unwrap_or(pad.damping);
        if let Some(n) = physics.heel_pad_exponent.filter(|n| *n != pad.exponent) {
            // k·δ_r^1.5·(δ/δ_r)ⁿ = (k·δ_r^(1.5−n))·δⁿ.
            pad.stiffness *= HEEL_PAD_REFERENCE_DEPTH_M.powf(pad.exponent - n);
            pad.exponent = n;
        }
        let mut laws = vec![None; sim.system.contacts.len()];
        for i in crate::leg::heel_elements() {
            laws[i] = Some(pad);
        }
        sim.system.element_contact = laws;
    }
    sim.system.joint_damping = physics.joint_damping_nms_per_rad.unwrap_or(sim.system.joint_damping);
    let tracking = match &params.control {
        None => None,
        Some(c) => {
            let j = joints(&sim.system.model);
            let ids = [j.hip[0], j.hip[1], j.hip[2], j.knee, j.ankle, j.subtalar];
            let q_index = ids.map(|i| sim.system.model.joints[i].idx_q);
            let v_index = ids.map(|i| sim.system.model.joints[i].idx_v);
            let start: [f64; 6] = std::array::from_fn(|k| sim.initial_state[q_index[k]]);
            let target = coordinates(&c.target(), &start);
            let t = c.time_to_target_s.unwrap_or(0.15);
            let k = c.stiffness_nm_per_rad.unwrap_or(400.0);
            let d = c.damping_nms_per_rad.unwrap_or(25.0);
            if !(t > 0.0 && t <= 5.0) || !(k >= 0.0 && k.is_finite()) || !(d >= 0.0 && d.is_finite()) {
                return Err(err(format!(
                    "control: time_to_target_s = {t} (expected 0–5 s), stiffness_nm_per_rad = {k}, damping_nms_per_rad = {d} (expected ≥ 0)"
                )));
            }
            let r = c.ankle_relative_stiffness.unwrap_or(1.0);
            if !(r > 0.0 && r <= 10.0) {
                return Err(err(format!("control.ankle_relative_stiffness = {r}: expected 0–10")));
            }
            let f = c.frontal_relative_stiffness.unwrap_or(1.0);
            if !(f > 0.0 && f <= 10.0) {
                return Err(err(format!("control.frontal_relative_stiffness = {f}: expected 0–10")));
            }
            let gain = [1.0, f, f, 1.0, r, r * f];
            let (ks, ds) = (gain.map(|g| g * k), gain.map(|g| g * d));
            let mut tracking = Tracking::new(q_index, v_index, start, target, t, ks, ds);
            if let Some(next) = &c.then {
                let at = c.then_time_s.unwrap_or(f64::NAN);
                if !(at > t && at <= 5.0) {
                    return Err(err(format!(
                        "control.then_time_s = {at}: control.then needs a time after time_to_target_s ({t} s), at most 5 s"
                    )));
                }
                tracking.then = Some((coordinates(next, &target), at));
            }
            let nq = sim.system.model.nq;
            tracking.start_rate = std::array::from_fn(|k| sim.initial_state[nq + v_index[k]]);
            Some(tracking)
        }
    };
    let limits = params.joint_limits.unwrap_or(false).then(|| {
        let mut limits = crate::limits::JointLimits::new(&sim.system.model);
        limits.stiffness_nm_per_deg = physics.end_range_stiffness_nm_per_deg.unwrap_or(limits.stiffness_nm_per_deg);
        limits
    });
    Ok(Prepared { params: params.clone(), sim, tracking, limits, duration_s: duration, step_s: step, integrator, adaptive })
}

impl Prepared {
    /// Integrate from initial contact, calling `observe` at every
    /// millisecond (t = 0, 1 ms, …, duration) before stepping on.
    pub fn simulate(&mut self, observe: impl FnMut(Observation)) -> Result<(), ScenarioError> {
        let sim = &mut self.sim;
        integrate_scenario(
            &sim.system,
            &mut sim.data,
            &mut sim.muscles,
            self.tracking.as_mut(),
            self.limits.as_mut(),
            &sim.initial_state,
            self.duration_s,
            Stepping { step: self.step_s, integrator: self.integrator, adaptive: self.adaptive },
            observe,
        )
    }

    /// The prepared initial state with the muscles' states of another
    /// stimulation — activation at its first node, fibres in static
    /// equilibrium — as [`prepare`] makes them for that stimulation, so
    /// that a candidate simulated from here is the simulation its
    /// parameter file gives.
    pub fn initial_state_for(&self, stimulation: &Stimulation) -> Vec<f64> {
        let model = &self.sim.system.model;
        let (nq, nv) = (model.nq, model.nv);
        let mut y = self.sim.initial_state.clone();
        let muscles = MuscleSet::of(self.sim.muscles.model.clone(), stimulation.clone());
        let x = muscles.initial_states(&y[..nq]);
        y[nq + nv..nq + nv + x.len()].copy_from_slice(&x);
        y
    }

    /// The initial state and stimulation of `params` for this prepared
    /// model: `params` differ from the prepared ones only in their initial
    /// conditions and stimulation (a Monte Carlo sample), so the model is
    /// not built again. The state is exactly the one [`prepare`] of
    /// `params` starts from.
    pub fn restart(&self, params: &Params) -> Result<(Vec<f64>, Stimulation), ScenarioError> {
        let (posture, stimulation) = posture_and_stimulation(params)?;
        let system = &self.sim.system;
        let (q, v) = crate::leg::stance_state(&system.model, &system.contacts, &posture);
        let muscles = MuscleSet::of(self.sim.muscles.model.clone(), stimulation.clone());
        let mut y = q.clone();
        y.extend(&v);
        y.extend(muscles.initial_states(&q));
        Ok((y, stimulation))
    }

    /// One simulation of the prepared scenario with its own stimulation and
    /// initial state (a Monte Carlo sample, a calibration's candidate) in a
    /// given workspace. The prepared system is only read, so one `Prepared`
    /// serves many simulations on many threads, each thread with its own
    /// workspace; the results do not depend on which workspace or thread.
    pub fn simulate_with(
        &self,
        stimulation: &Stimulation,
        initial_state: &[f64],
        data: &mut SystemData,
        observe: impl FnMut(Observation),
    ) -> Result<(), ScenarioError> {
        let mut muscles = MuscleSet::of(self.sim.muscles.model.clone(), stimulation.clone());
        muscles.rigid_tendons = self.sim.muscles.rigid_tendons;
        let (mut tracking, mut limits) = (self.tracking.clone(), self.limits.clone());
        integrate_scenario(
            &self.sim.system,
            data,
            &mut muscles,
            tracking.as_mut(),
            limits.as_mut(),
            initial_state,
            self.duration_s,
            Stepping { step: self.step_s, integrator: self.integrator, adaptive: self.adaptive },
            observe,
        )
    }
}

/// How a scenario steps: fixed steps of `step` by `integrator`, or
/// adaptive ROS2 steps.
#[derive(Debug, Clone, Copy)]
struct Stepping {
    step: f64,
    integrator: stance_body::system::Integrator,
    adaptive: Option<stance_body::system::Adaptive>,
}

/// The scenario's integration: steps of `step` by `integrator` from the
/// initial state, `observe` at every millisecond.
#[allow(clippy::too_many_arguments)]
fn integrate_scenario(
    system: &SystemModel,
    data: &mut SystemData,
    muscles: &mut MuscleSet,
    tracking: Option<&mut Tracking>,
    limits: Option<&mut crate::limits::JointLimits>,
    initial_state: &[f64],
    duration_s: f64,
    stepping: Stepping,
    mut observe: impl FnMut(Observation),
) -> Result<(), ScenarioError> {
    let Stepping { step, integrator, adaptive } = stepping;
    let per_ms = (1e-3 / step).round() as usize;
    let mut next_step = adaptive.map_or(step, |a| a.min_step_s);
    let mut y = initial_state.to_vec();
    let ms = (duration_s * 1e3).round() as usize;
    let mut act = Controlled { muscles, tracking, limits, impedance: Vec::new() };
    let mut sys = System::actuated(system, data, &mut act);
    for k in 0..=ms {
        let t = k as f64 * 1e-3;
        observe(Observation { time_s: t, system: &mut sys, state: &y });
        if k == ms {
            break;
        }
        match adaptive.as_ref() {
            Some(control) => {
                sys.advance_adaptive(t, t + 1e-3, &mut y, &mut next_step, control);
            }
            None => {
                for s in 0..per_ms {
                    sys.step(integrator, t + s as f64 * step, &mut y, step);
                }
            }
        }
        if y.iter().any(|v| !v.is_finite()) {
            return Err(err(format!("the simulation diverged at {:.3} s: check the posture, stimulation and step", t)));
        }
    }
    Ok(())
}

/// External loads on the (right) knee from the femur–tibia joint wrench:
/// anterior drawer (N, intersegmental), extension, valgus and external
/// rotation moments (N m), by [`stance_acl::loads::knee_loads`]' signs —
/// the one definition of them. Gait2392's tibia axes are the shank's ISB
/// axes (X anterior, Y proximal, Z to the right), and the wrench is what
/// the femur applies on the tibia, as that function takes it (a unit
/// "mass", so per-kg values are the loads themselves).
pub fn knee_loads(f: &stance_body::spatial::Force) -> [f64; 4] {
    let l =
        stance_acl::loads::knee_loads(stance_kinematics::jcs::Side::Right, [f.lin.x, f.lin.y, f.lin.z], [f.ang.x, f.ang.y, f.ang.z], 1.0);
    [l.anterior_shear_n, l.extension_moment_nm, l.valgus_moment_nm, l.external_rotation_moment_nm]
}

/// Gait2392's quadriceps and hamstrings, whose pull on the tibia adds to
/// the intersegmental anterior drawer.
pub const QUADRICEPS: [&str; 4] = ["vas_med_r", "vas_int_r", "vas_lat_r", "rect_fem_r"];
pub const HAMSTRINGS: [&str; 4] = ["semimem_r", "semiten_r", "bifemlh_r", "bifemsh_r"];

/// The muscles' share of the anterior drawer (McLean et al. 2008: "anterior drawer
/// with quadriceps and hamstring contributions"). The simulation's muscles
/// act as joint torques, so the joint wrench is the intersegmental load of
/// inverse dynamics; the load on the knee's passive structures (ACL
/// included) adds the muscles' pull on the tibia along the tibial plateau:
/// F_q·sin θ_PT for the quadriceps through the patellar tendon and
/// −F_h·sin θ_H for the hamstrings, the tendons' sagittal angles to the
/// tibial long axis against knee flexion from
/// [`stance_acl::loads::TendonAngles::gait2392`] (Gait2392's hamstring lines
/// and patella, Lenhart 2015's tibial tuberosity).
pub struct MuscleDrawer {
    quadriceps: Vec<usize>,
    hamstrings: Vec<usize>,
    angles: stance_acl::loads::TendonAngles,
}

impl MuscleDrawer {
    pub fn new(muscles: &[stance_body::muscles::Muscle]) -> MuscleDrawer {
        let find =
            |names: &[&str]| muscles.iter().enumerate().filter(|(_, m)| names.contains(&m.params.name.as_str())).map(|(i, _)| i).collect();
        MuscleDrawer { quadriceps: find(&QUADRICEPS), hamstrings: find(&HAMSTRINGS), angles: stance_acl::loads::TendonAngles::gait2392() }
    }

    /// [quadriceps, hamstrings] contributions (N) at this knee flexion
    /// (degrees) and these tendon forces (N, in the muscles' order).
    pub fn contributions(&self, knee_flexion_deg: f64, forces: &[f64]) -> [f64; 2] {
        let sum = |idx: &[usize]| idx.iter().filter_map(|&i| forces.get(i)).sum::<f64>();
        [
            self.angles.muscle_shear_n(knee_flexion_deg, sum(&self.quadriceps), 0.0),
            self.angles.muscle_shear_n(knee_flexion_deg, 0.0, sum(&self.hamstrings)),
        ]
    }
}

/// Run a scenario (deterministic: no randomness in it).
pub fn run(params: &Params) -> Result<Outcome, ScenarioError> {
    let mut prepared = prepare(params)?;
    let names: Vec<(String, String)> =
        prepared.sim.muscles.muscles().iter().map(|m| (m.params.name.clone(), GROUPS[m.group].to_string())).collect();
    let groups: Vec<usize> = prepared.sim.muscles.muscles().iter().map(|m| m.group).collect();
    let stim = prepared.sim.muscles.stimulation.clone();
    let model = prepared.sim.system.model.clone();
    let j = joints(&model);
    let (nq, nv) = (model.nq, model.nv);
    let mut samples = Vec::new();
    let coord = |y: &[f64], joint: usize| y[model.joints[joint].idx_q];
    let drawer = MuscleDrawer::new(prepared.sim.muscles.muscles());
    prepared.simulate(|o| {
        let (t, y) = (o.time_s, o.state);
        // Record: loads from the joint wrenches at this state.
        let wrenches = o.system.joint_wrenches(t, y);
        let knee = knee_loads(&wrenches[j.knee]);
        let [som, tilt, twist] = pelvis_angles_deg(&y[3..7]);
        let angles_deg = [
            som,
            tilt,
            twist,
            coord(y, j.hip[0]).to_degrees(),
            coord(y, j.hip[1]).to_degrees(),
            coord(y, j.hip[2]).to_degrees(),
            -coord(y, j.knee).to_degrees(),
            coord(y, j.ankle).to_degrees(),
            coord(y, j.subtalar).to_degrees(),
        ];
        let forces = o.system.actuation.as_ref().map_or_else(Vec::new, |a| a.outputs().to_vec());
        let nm = forces.len();
        let activations: Vec<f64> = (0..nm).map(|m| y[nq + nv + 2 * m]).collect();
        let excitations: Vec<f64> = groups.iter().map(|&g| stance_body::muscle::stimulation(&stim.times_s, &stim.values[g], t)).collect();
        let knee_muscle_drawer = drawer.contributions(angles_deg[6], &forces);
        samples.push(Sample {
            time_s: t,
            grf: o.system.data.grf,
            cop: o.system.data.cop,
            angles_deg,
            knee,
            knee_muscle_drawer,
            muscle_forces: forces,
            activations,
            excitations,
        });
    })?;
    Ok(Outcome { params: params.clone(), muscles: names, samples })
}

#[cfg(test)]
mod tests {
    use nalgebra::{Rotation3, UnitQuaternion, Vector3};

    fn angles(world_rotation: Rotation3<f64>) -> [f64; 3] {
        let upright = Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
        let q = UnitQuaternion::from_rotation_matrix(&(world_rotation * upright)).into_inner();
        super::pelvis_angles_deg(&[q.i, q.j, q.k, q.w])
    }

    #[test]
    fn pelvis_angles_invert() {
        let upright = nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
        let angles = [0.3, -0.2, 0.5];
        let q = (upright * super::pelvis_rotation_from_angles(angles)).into_inner();
        let back = super::pelvis_angles_deg(&[q.i, q.j, q.k, q.w]);
        for k in 0..3 {
            assert!((back[k] - angles[k].to_degrees()).abs() < 1e-9, "{back:?}");
        }
    }

    #[test]
    fn pelvis_angle_signs() {
        // World: x forward, y left, z up. Nose down = +10° about y.
        let [s, t, w] = angles(Rotation3::from_axis_angle(&Vector3::y_axis(), 10f64.to_radians()));
        assert!((s - 10.0).abs() < 1e-9 && t.abs() < 1e-9 && w.abs() < 1e-9, "{s} {t} {w}");
        // Right side down: +10° about x (forward) lifts y (the left side).
        let [s, t, w] = angles(Rotation3::from_axis_angle(&Vector3::x_axis(), 10f64.to_radians()));
        assert!(s.abs() < 1e-9 && (t - 10.0).abs() < 1e-9 && w.abs() < 1e-9, "{s} {t} {w}");
        // Front turning left: +10° about z.
        let [s, t, w] = angles(Rotation3::from_axis_angle(&Vector3::z_axis(), 10f64.to_radians()));
        assert!(s.abs() < 1e-9 && t.abs() < 1e-9 && (w - 10.0).abs() < 1e-9, "{s} {t} {w}");
    }
}
