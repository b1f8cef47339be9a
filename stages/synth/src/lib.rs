//! Synthetic cohorts with a known truth (`stance-sim synth`): subjects drawn
//! from a seed's cohort description, each trial a forward simulation of
//! the scenario on the subject's leg, written as what a lab would have —
//! per subject a static trial and an MVC trial, per landing a C3D with
//! virtual markers of the LASEM set (`data/markersets/lasem.toml`), a
//! type-2 force platform and surface EMG — plus a cohort manifest and a
//! truth table per trial.
//!
//! **Scenarios.** Single-leg drop landings (Xu et al. 2024) and sidestep cuts
//! (McLean et al. 2008) off the right foot.
//!
//! **Subjects.** Drop landing (Xu et al. 2024): men, stature N(1.84, 0.12) m,
//! mass N(81.93, 12.81) kg. Sidestep (McLean et al. 2008): alternately men
//! N(184.7, 8.0) cm, N(81.9, 9.8) kg and women N(176.0, 11.1) cm,
//! N(76.1, 12.4) kg. Draws are truncated to ±2.5 SD. Each subject has a
//! landing strategy, drawn once: the ankle angle at initial contact (Xu et al.
//! 2024's AICA, plantarflexion N(33.5, 5.2)°), knee and hip flexion at
//! contact, a target (deepest) posture, the controller's stiffness (soft
//! below 900 N m/rad, stiff above; the manifest's `group`), its time to
//! target, and extensor stimulation. Each trial perturbs them (±2° posture,
//! ±5 % stiffness, ±0.03 stimulation, drop height ±1 cm); the hip is
//! adducted 4 ± 1° so the foot lands under the body's midline, and the
//! ankle's stiffness and damping are a quarter of the others' (it yields on
//! contact). Stimulation nodes (0, 50, …, 200 ms after contact): vasti,
//! soleus, gastrocnemius and gluteus maximus pre-activate at 0.6·e and
//! burst to e + 0.2, then e, 0.75·e, 0.6·e (e the extensor level, 0.2–0.45);
//! hamstrings, biceps femoris short head and dorsiflexors co-contract at
//! p ≈ 0.35 at contact and relax to 0.4·p; the other groups hold 0.15.
//!
//! **Sidesteps.** Each subject's strategy is the typical sidestep of their
//! sex ([`stance_sim::sidestep`], `data/scenarios/sidestep_typical_{male,female}.toml`,
//! fitted by simulated annealing to published sidestep ranges) with every parameter
//! moved by up to ±3 % of its search box ([`SUBJECT_SPREAD`]), its
//! controller scaled to the subject's mass × height, and — where that is
//! not a typical sidestep on the subject's body — refitted to it by a short
//! anneal from there (subject-specific, as McLean et al. 2008's models); each trial varies the
//! approach speed (4.5–5.5 m/s), the contact posture (±2°), the stiffness
//! (±5 %) and the stimulation levels (±0.03). The recording holds 120–150 ms
//! of running flight before heel strike and the 200 ms of stance McLean et al. 2008
//! simulates. The manifest's group is the subject's sex. A take that fails
//! the sidestep's task ([`stance_sim::sidestep::TASK`]: the foot leaving the
//! plate, no cut, the body falling) is repeated with fresh trial variation,
//! up to [`TAKES`], and the best take kept; its forces and knee loads never
//! decide.
//!
//! **Takes.** A landing whose foot leaves the plate (10 ms or more below
//! 20 N after contact: a hop) is repeated, as a lab would ask for, "softer":
//! take k scales the controller's stiffness and damping and the extensors'
//! stimulation by 0.85^k and stretches the time to target by 1/0.85^k, with
//! fresh trial perturbations; after [`TAKES`] (6) the last take is kept.
//! With the ankle at half the others' stiffness and e in 0.3–0.6 (earlier
//! versions) 61 of 180 landings of the 60-subject cohort hopped; now none
//! of the 180 does. A hop has two causes, both seen: a stiff leg and strong
//! extensors that launch the body after a heel slap, and a reference that
//! flexes the knee faster than the body, already stopped by the ankle, can
//! fall.
//!
//! **Simulation.** [`stance_sim::scenario`] with the landing controller
//! ([`stance_sim::control`]) from initial contact, 0.5 ms linearly implicit
//! steps, recorded at 1 ms. Before contact the leg falls ballistically
//! with its contact posture (a rigid body in free fall: zero joint loads,
//! no ground reaction), from 220–270 ms before contact (a 40 cm drop takes 286 ms).
//! A sidestep's 120–150 ms of running flight has the pelvis on its
//! ballistic path and the joints accelerating uniformly from rest to their
//! contact rates (the swing that holds the foot still at heel strike; the
//! hip extends through half its rate × the flight), so that the markers'
//! velocities are continuous at contact; that flight is kinematic, not
//! simulated, and the truth's joint loads there are missing.
//!
//! **Rates**: markers at 200 Hz (Xu et al. 2024's) or `--marker-rate-hz` (a
//! divisor of 1 kHz), analog channels (plate, EMG) at 1 kHz.
//!
//! **Markers** are fixed in the model's bodies so that the marker set's
//! anatomical frames are the model's: ASISs along the pelvis's lateral axis
//! and the sacrum behind their midpoint, placed so that Harrington's
//! regression puts the hip centre exactly on the model's hip joint; the
//! epicondyles and malleoli straddle the model's knee and ankle joint
//! centres along the segment's lateral axis; the foot markers on the
//! sole's outline (the contact elements). Measurement noise is white,
//! Gaussian, 1 mm per coordinate by default. An optional soft-tissue
//! artefact ([`SoftTissue`], `--soft-tissue-mm`) slides the thigh's and
//! shank's skin markers with knee flexion; none by default.
//!
//! **Force platform**: type 2 (or type 4 with `--plate-type 4`: the six
//! channels in volts, M⁻¹ of the calibrated values, with
//! [`TYPE4_CAL_MATRIX`] written as FORCE_PLATFORM:CAL_MATRIX), 600 × 400 mm, the transducer 40 mm below
//! the surface, the foot landing on its centre; channels are the simulated
//! ground reaction (the mean over the millisecond before each sample of the
//! linearised contact wrench the integrator applied, so that it and the
//! motion satisfy the momentum balance exactly) plus a constant offset per channel (removed by the
//! FORCE_PLATFORM:ZERO baseline, frames of flight) and white noise (1.5 N,
//! 0.3 N m).
//!
//! **EMG** (1 kHz, volts): for vastus lateralis (`RVL`), lateral
//! gastrocnemius (`RGAS`), biceps femoris long head (`RBF`) and tibialis
//! anterior (`RTA`), the sum of a 120-unit motor-unit pool's action
//! potentials (Fuglevand et al. 1993's recruitment and rate coding, [`emg`])
//! driven by the muscle's simulated excitation, 0.5 mV RMS at full
//! excitation over a 5 µV noise floor. No electromechanical delay is
//! written into it: the delay from EMG to force is the simulated muscle's
//! own (activation dynamics and tendon), which `stance-emg`'s delay and
//! recursion must stand for. The MVC trial holds full excitation of every
//! channel for a second.
//!
//! **Truth** (`synth_truth` table, 1 kHz, recording clock), computed from
//! the simulator's bodies and none of it by the measured chain's code
//! ([the `truth` module](mod@truth) states the formulas): joint angles of the model's anatomical
//! frames (Wu et al. 2002's definitions on the model's joint centres and
//! body axes) by Grood & Suntay's floating axis; internal joint moments
//! and forces from the simulation's joint wrenches (muscles, controller and
//! constraint), about the joint centres in the distal segment's anatomical
//! axes, per kg, as `joint_kinetics`; joint powers M·(ω_distal − ω_proximal)
//! from the bodies' angular velocities; activations of the EMG muscles;
//! the knee loads in the tibial frame (McLean et al. 2008's signs, as `stance-acl`),
//! with the quadriceps' and hamstrings' drawer ([`stance_sim::scenario::MuscleDrawer`]);
//! ACL bundle lengths of the Lenhart 2015 fibres fixed in the simulated
//! thigh and shank; the model's own 12 coordinates, the simulated state
//! itself (`q_…`). `stages/synth/tests/truth.rs` checks that the measured
//! chain's calibration, hip regression, frames, joint angles and ACL
//! geometry on the noise-free markers reproduce it.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result, bail};
use nalgebra::Vector3;
use stance_c3d::Event;
use stance_c3d::build::{PlateSpec, RecordingSpec, recording};
use stance_kinematics::markerset::MarkerSet;
use stance_kinematics::model::Trajectories;
use stance_sim::random::SplitMix64;

use stance_body::algorithms::{Data, forward_kinematics};
use stance_body::model::Model;
use stance_body::spatial::V3;
use stance_sim::leg::joints;
use stance_sim::scenario::{ControlSpec, Kind, Params, PostureSpec, Prepared, SubjectSpec, prepare};

pub mod emg;
pub mod truth;

const LASEM: &str = include_str!("../../../data/markersets/lasem.toml");
const GRAVITY: f64 = 9.81;
/// The default marker rate (Xu et al. 2024's 200 Hz) and the analog rate (1 kHz,
/// the simulation's recording rate); `--marker-rate-hz` picks another
/// divisor of 1000.
pub const VIDEO_HZ: f64 = 200.0;
pub const ANALOG_HZ: f64 = 1000.0;
/// The EMG channels: label, muscle (Gait2392 name), `stance-emg` muscle name.
pub const EMG: [(&str, &str, &str); 4] = [
    ("RVL", "vas_lat_r", "vastus_lateralis"),
    ("RGAS", "lat_gas_r", "gastrocnemius"),
    ("RBF", "bifemlh_r", "biceps_femoris"),
    ("RTA", "tib_ant_r", "tibialis_anterior"),
];
const PLATE: PlateSpec = PlateSpec {
    centre_mm: [300.0, 200.0, 0.0],
    half_mm: [300.0, 200.0],
    origin_mm: [0.0, 0.0, -40.0],
    zero_frames: [1, 20],
    cal_matrix: None,
};

/// The type-4 plate's calibration matrix (calibrated = M·volts): AMTI-like
/// sensitivities — 500 N/V for Fx and Fy, 1000 N/V for Fz, 3·10⁵ N·mm/V for
/// Mx and My, 1.5·10⁵ for Mz — and 0.5–2 % cross-talk between channels.
pub const TYPE4_CAL_MATRIX: [[f64; 6]; 6] = {
    let gain = [500.0, 500.0, 1000.0, 3e5, 3e5, 1.5e5];
    let talk = [
        [0.0, 0.012, -0.008, 0.005, -0.01, 0.006],
        [-0.01, 0.0, 0.007, -0.006, 0.009, -0.005],
        [0.015, -0.02, 0.0, 0.008, 0.011, -0.004],
        [0.006, -0.009, 0.005, 0.0, 0.012, -0.007],
        [-0.008, 0.007, -0.006, 0.01, 0.0, 0.009],
        [0.005, -0.006, 0.004, -0.008, 0.007, 0.0],
    ];
    let mut m = [[0.0; 6]; 6];
    let mut r = 0;
    while r < 6 {
        let mut k = 0;
        while k < 6 {
            m[r][k] = if r == k { gain[r] } else { talk[r][k] * gain[r] };
            k += 1;
        }
        r += 1;
    }
    m
};

#[derive(Debug, Clone, PartialEq)]
pub struct SynthOptions {
    pub scenario: Kind,
    pub subjects: usize,
    pub trials: usize,
    pub seed: u64,
    /// Marker noise per coordinate (m).
    pub marker_noise_m: f64,
    /// Plate noise (N; moments get 0.2 m × this).
    pub plate_noise_n: f64,
    /// Write the truth tables (`truth/`).
    pub truth: bool,
    /// Soft-tissue artefact amplitude on the thigh at 90° of knee flexion
    /// (m; 0 = none, the default). See [`SoftTissue`].
    pub soft_tissue_m: f64,
    /// McLean et al. 2008's wobbling masses on pelvis and thigh (default true);
    /// `false` gives rigid segments, the model inverse dynamics assumes.
    pub wobbling_masses: bool,
    /// The force platform's type: 2 (channels in N and N·mm, the default)
    /// or 4 (raw volts and [`TYPE4_CAL_MATRIX`] in FORCE_PLATFORM:CAL_MATRIX).
    pub plate_type: u8,
    /// Marker rate (Hz): 200 by default; a divisor of the 1 kHz analog rate.
    pub marker_rate_hz: f64,
    /// The muscle-driven mode: one subject per generator (a calibrated
    /// parameter file, named by its source), each trial the generator
    /// perturbed as McLean et al. 2008's Monte Carlo does
    /// ([`stance_sim::perturb`]). Empty: the controlled cohort.
    pub generators: Vec<(String, Params)>,
    /// The stimulation multipliers of the muscle-driven mode.
    pub multipliers: stance_sim::perturb::Multipliers,
    /// The force plate's clock behind the markers' (ms; 0 = in step, the
    /// default): the plate's sample at t records the force the body felt at
    /// t − delay (linearly interpolated between the simulation's 1 ms
    /// samples, held at the recording's ends), the markers and events
    /// untouched. The hidden effect of the diagnosis's `sync_offset`.
    pub plate_delay_ms: f64,
}

impl SynthOptions {
    /// Analog samples per marker frame.
    pub fn analog_per_frame(&self) -> usize {
        (ANALOG_HZ / self.marker_rate_hz).round() as usize
    }
}

impl SynthOptions {
    pub fn new(scenario: Kind, subjects: usize, trials: usize, seed: u64) -> SynthOptions {
        SynthOptions {
            scenario,
            subjects,
            trials,
            seed,
            marker_noise_m: 0.001,
            plate_noise_n: 1.5,
            truth: true,
            soft_tissue_m: 0.0,
            wobbling_masses: true,
            plate_type: 2,
            marker_rate_hz: VIDEO_HZ,
            generators: Vec::new(),
            multipliers: Default::default(),
            plate_delay_ms: 0.0,
        }
    }
}

/// A drawn subject.
#[derive(Debug, Clone, PartialEq)]
pub struct Subject {
    pub id: String,
    pub sex: &'static str,
    pub mass_kg: f64,
    pub height_m: f64,
    pub age_y: f64,
    pub strategy: Strategy,
    /// A sidestep cohort's subject strategy: the typical sidestep varied
    /// per subject (see the module doc); `None` in a landing cohort.
    pub sidestep: Option<stance_sim::sidestep::Strategy>,
    /// Drawn from a generator (the muscle-driven mode): `strategy` and
    /// `sidestep` are not used.
    pub muscle_driven: bool,
}

impl Subject {
    /// The manifest's group: a landing's stiffness ("soft", "stiff"), a
    /// sidestep cohort's sex ("male", "female"; McLean et al. 2008 compares them).
    pub fn group(&self) -> &'static str {
        match (&self.sidestep, self.sex) {
            (None, _) if !self.muscle_driven => self.strategy.group(),
            (_, "M") if self.muscle_driven => "male",
            (_, _) if self.muscle_driven => "female",
            (None, _) => self.strategy.group(),
            (Some(_), "M") => "male",
            (Some(_), _) => "female",
        }
    }
}

/// A landing strategy (degrees; see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strategy {
    pub aica_deg: f64,
    pub knee_contact_deg: f64,
    pub hip_contact_deg: f64,
    pub knee_target_deg: f64,
    pub hip_target_deg: f64,
    pub ankle_target_deg: f64,
    pub stiffness_nm_per_rad: f64,
    pub time_to_target_s: f64,
    pub extensor_stimulation: f64,
}

impl Strategy {
    pub fn group(&self) -> &'static str {
        if self.stiffness_nm_per_rad < 900.0 { "soft" } else { "stiff" }
    }
}

fn truncated(rng: &mut SplitMix64, mean: f64, sd: f64) -> f64 {
    loop {
        let z = rng.normal();
        if z.abs() <= 2.5 {
            return mean + sd * z;
        }
    }
}

/// The cohort's subjects (deterministic from the seed).
pub fn draw_subjects(kind: Kind, n: usize, seed: u64) -> Vec<Subject> {
    (0..n)
        .map(|s| {
            let mut rng = SplitMix64::new(seed ^ (0x5EED_0000_0000 + s as u64));
            let (sex, height, mass) = match kind {
                Kind::DropLanding => ("M", truncated(&mut rng, 1.84, 0.12), truncated(&mut rng, 81.93, 12.81)),
                Kind::Sidestep if s % 2 == 0 => ("M", truncated(&mut rng, 1.847, 0.080), truncated(&mut rng, 81.9, 9.8)),
                Kind::Sidestep => ("F", truncated(&mut rng, 1.760, 0.111), truncated(&mut rng, 76.1, 12.4)),
            };
            let knee_target = rng.range(60.0, 80.0);
            let strategy = Strategy {
                aica_deg: truncated(&mut rng, 33.5, 5.2),
                knee_contact_deg: rng.range(10.0, 20.0),
                hip_contact_deg: rng.range(0.0, 10.0),
                knee_target_deg: knee_target,
                hip_target_deg: 0.45 * knee_target + rng.range(-5.0, 5.0),
                ankle_target_deg: rng.range(15.0, 30.0),
                stiffness_nm_per_rad: rng.range(600.0, 1200.0),
                time_to_target_s: rng.range(0.15, 0.25),
                extensor_stimulation: rng.range(0.2, 0.45),
            };
            // Rounded as a lab would record them; the model uses these.
            let round = |v: f64, d: i32| (v * 10f64.powi(d)).round() / 10f64.powi(d);
            let (mass_kg, height_m, age_y) = (round(mass, 1), round(height, 3), rng.range(18.0, 30.0).floor());
            // Drawn after everything else, so landing cohorts are unchanged.
            let spec =
                SubjectSpec { sex: sex.into(), mass_kg, height_m, thigh_m: None, shank_m: None, foot_m: None, wobbling_masses: None };
            let sidestep = (kind == Kind::Sidestep).then(|| subject_sidestep(&mut rng, &spec));
            Subject { id: format!("S{:02}", s + 1), sex, mass_kg, height_m, age_y, strategy, sidestep, muscle_driven: false }
        })
        .collect()
}

/// A subject's sidestep: every parameter of the typical strategy moved by
/// up to ±[`SUBJECT_SPREAD`] of its search box's width (uniform), kept in
/// the box; then, if that is not a typical sidestep on this subject's body
/// (it fails the task under a trial variation, or its
/// [`stance_sim::sidestep::robust_cost`] is above the template's own on this
/// body), fitted to it from there by a short anneal
/// ([`SUBJECT_FIT_EVALUATIONS`] cost evaluations of 5 simulations at most, cold and with small
/// first steps so that it stays near the draw; kept unless it does the task
/// less well) — McLean et al. 2008's models are subject-specific fits too. The fit is
/// on the default body (wobbling masses on), also for a
/// `--no-wobbling-masses` cohort, whose trials check the task on their own
/// body.
fn subject_sidestep(rng: &mut SplitMix64, spec: &SubjectSpec) -> stance_sim::sidestep::Strategy {
    use stance_sim::sidestep::{PARAMETERS, Strategy, robust_cost, robust_costs, robust_task_cost, tune};
    let mut st = Strategy::typical_for(&spec.sex);
    for (v, p) in st.values.iter_mut().zip(&PARAMETERS) {
        *v = (*v + SUBJECT_SPREAD * (p.upper - p.lower) * rng.range(-1.0, 1.0)).clamp(p.lower, p.upper);
    }
    let seed = rng.next_u64();
    // The template's own cost on this body is what a fit need not beat
    // (zero for the men's; the women's knee-load ranges are not all met).
    let good_enough = robust_cost(&Strategy::typical_for(&spec.sex), spec, 5.0);
    let (cost, task) = robust_costs(&st, spec, 5.0);
    if task == 0.0 && cost <= good_enough {
        return st;
    }
    let settings = stance_sim::anneal::Settings {
        temperature: 1.0,
        cooling: 0.7,
        cycles: 2,
        adjustments: 2,
        good_enough,
        initial_step: SUBJECT_SPREAD,
        ..stance_sim::anneal::Settings::goffe(PARAMETERS.len(), SUBJECT_FIT_EVALUATIONS, seed)
    };
    // The fit is kept unless it does the task less well than the draw.
    match tune(spec, 5.0, &st, &settings) {
        Ok(t) if robust_task_cost(&t.strategy, spec, 5.0) <= task => t.strategy,
        _ => st,
    }
}

/// Between-subject variation of the sidestep strategy (fraction of each
/// parameter's box).
pub const SUBJECT_SPREAD: f64 = 0.03;

/// The most cost evaluations (5 simulations each) a subject's sidestep fit may take.
pub const SUBJECT_FIT_EVALUATIONS: usize = 150;

/// One sidestep trial: the subject's strategy with this trial's
/// variability — approach speed 4.5–5.5 m/s (McLean et al. 2008's range), contact
/// posture ±2°, stiffness ±5 %, stimulation levels ±0.03.
fn sidestep_trial_params(subject: &Subject, strategy: &stance_sim::sidestep::Strategy, rng: &mut SplitMix64) -> Params {
    let mut st = strategy.clone();
    for (v, p) in st.values.iter_mut().zip(&stance_sim::sidestep::PARAMETERS) {
        let jitter = match p.name {
            name if stance_sim::sidestep::CONTACT_POSTURE.contains(&name) => rng.range(-2.0, 2.0),
            "stiffness_nm_per_rad" => *v * rng.range(-0.05, 0.05),
            "extensor_stimulation" | "flexor_stimulation" | "abductor_stimulation" => rng.range(-0.03, 0.03),
            _ => 0.0,
        };
        *v = (*v + jitter).clamp(p.lower, p.upper);
    }
    let speed = rng.range(4.5, 5.5);
    let spec = SubjectSpec {
        sex: subject.sex.into(),
        mass_kg: subject.mass_kg,
        height_m: subject.height_m,
        thigh_m: None,
        shank_m: None,
        foot_m: None,
        wobbling_masses: None,
    };
    let mut p = st.params(spec, speed);
    // Recorded past the 200 ms the strategy is tuned over: heel strike on
    // the plate's raw force comes 1–2 ms after contact, and McLean et al.
    // 2008's calibration needs the 200 ms after it.
    p.duration_s = Some(SIDESTEP_STANCE_S);
    p
}

/// How long after contact a synthetic sidestep is simulated and recorded.
pub const SIDESTEP_STANCE_S: f64 = 0.22;

/// The scenario parameters of one trial: the subject's strategy with this
/// trial's variability.
pub fn trial_params(kind: Kind, subject: &Subject, rng: &mut SplitMix64) -> Params {
    if let (Kind::Sidestep, Some(st)) = (kind, &subject.sidestep) {
        return sidestep_trial_params(subject, st, rng);
    }
    let st = &subject.strategy;
    let mut jitter = |v: f64, d: f64| v + rng.range(-d, d);
    // Extensors pre-activate and burst after contact; flexors co-contract
    // before contact and relax (nodes at 0, 50, …, 200 ms after contact).
    let ext = jitter(st.extensor_stimulation, 0.03);
    let pre = jitter(0.35, 0.05);
    let other = 0.15;
    let mut stimulation = BTreeMap::new();
    let clamp = |v: [f64; 5]| v.map(|x: f64| x.clamp(0.0, 1.0));
    for g in EXTENSORS {
        stimulation.insert(g.to_string(), clamp([0.6 * ext, ext + 0.2, ext, 0.75 * ext, 0.6 * ext]));
    }
    for g in ["hamstrings", "biceps_femoris_short", "dorsiflexors"] {
        stimulation.insert(g.to_string(), clamp([pre, 0.8 * pre, 0.6 * pre, 0.45 * pre, 0.4 * pre]));
    }
    let drop = kind == Kind::DropLanding;
    // The foot under the body's midline: the hip adducted ≈ 4°.
    let adduction = jitter(4.0, 1.0);
    Params {
        scenario: kind,
        subject: Some(SubjectSpec {
            sex: subject.sex.into(),
            mass_kg: subject.mass_kg,
            height_m: subject.height_m,
            thigh_m: None,
            shank_m: None,
            foot_m: None,
            wobbling_masses: None,
        }),
        trial: None,
        drop_height_m: drop.then(|| jitter(0.40, 0.01)),
        speed_m_s: (!drop).then(|| jitter(5.0, 0.5)),
        posture: PostureSpec {
            hip_flexion_deg: Some(jitter(st.hip_contact_deg, 2.0)),
            hip_adduction_deg: Some(adduction),
            hip_rotation_deg: None,
            knee_flexion_deg: Some(jitter(st.knee_contact_deg, 2.0)),
            ankle_dorsiflexion_deg: Some(-jitter(st.aica_deg, 2.0)),
            subtalar_inversion_deg: None,
        },
        velocity: Default::default(),
        pelvis: Default::default(),
        stimulation,
        default_stimulation: Some(other),
        duration_s: Some(0.5),
        step_s: Some(5e-4),
        integrator: None,
        tolerance: None,
        joint_limits: None,
        variability: None,
        physics: None,
        control: Some(ControlSpec {
            hip_flexion_deg: Some(jitter(st.hip_target_deg, 2.0)),
            hip_adduction_deg: Some(adduction),
            hip_rotation_deg: None,
            knee_flexion_deg: Some(jitter(st.knee_target_deg, 2.0)),
            ankle_dorsiflexion_deg: Some(jitter(st.ankle_target_deg, 2.0)),
            subtalar_inversion_deg: None,
            time_to_target_s: Some(st.time_to_target_s),
            stiffness_nm_per_rad: Some(st.stiffness_nm_per_rad * jitter(1.0, 0.05)),
            damping_nms_per_rad: Some(st.stiffness_nm_per_rad / 25.0),
            ankle_relative_stiffness: Some(0.25),
            frontal_relative_stiffness: None,
            then: None,
            then_time_s: None,
        }),
    }
}

/// Simulated time after contact of a muscle-driven trial at least (s):
/// the 200 ms a calibration compares and room for the filters' ends.
pub const GENERATED_DURATION_S: f64 = 0.4;

/// The window after contact in which a muscle-driven drop landing must
/// stay on the plate (the calibration's 200 ms).
pub const GENERATED_WINDOW_S: f64 = 0.199;

/// The random series of the muscle-driven mode's takes ([`stance_sim::perturb::stream`]'s
/// series key `GENERATED_SERIES + take`): apart from a Monte Carlo's series
/// on the same seed.
pub const GENERATED_SERIES: u64 = 1000;

/// The subjects of a muscle-driven cohort: one per generator, S01, S02, …,
/// with the generator's sex, mass and height (and the age the controlled
/// cohort's draw gives that subject number).
pub fn generator_subjects(opts: &SynthOptions) -> Result<Vec<Subject>> {
    let drawn = draw_subjects(opts.scenario, opts.generators.len(), opts.seed);
    opts.generators
        .iter()
        .zip(drawn)
        .map(|((source, g), d)| {
            let s = g.subject.as_ref().with_context(|| format!("{source}: a generator needs its `subject`"))?;
            if g.scenario != opts.scenario {
                bail!("{source}: a {:?} model, but the cohort is {:?}", g.scenario, opts.scenario);
            }
            if g.control.is_some() {
                bail!("{source}: has a `control` section; a generator is muscle-driven (a calibrated model, stance-calibrate run)");
            }
            if s.thigh_m.is_some() || s.shank_m.is_some() || s.foot_m.is_some() {
                bail!("{source}: subject.thigh_m/shank_m/foot_m: the synthetic static trial scales the model from height and mass only");
            }
            if let Some(v) = &g.variability {
                stance_sim::perturb::check(v).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
            }
            let sex = match s.sex.as_str() {
                "M" => "M",
                "F" => "F",
                other => bail!("{source}: subject.sex `{other}`: expected M or F"),
            };
            Ok(Subject { sex, mass_kg: s.mass_kg, height_m: s.height_m, muscle_driven: true, sidestep: None, ..d })
        })
        .collect()
}

/// Take `take` of trial `k` of generator `model`: the generator perturbed
/// by the draw keyed (seed, model, [`GENERATED_SERIES`] + take, k), at
/// least [`GENERATED_DURATION_S`] long.
pub fn generated_params(opts: &SynthOptions, model: usize, generator: &Params, k: usize, take: usize) -> Params {
    use stance_sim::perturb::{apply, draw, stream};
    let v = generator.variability.clone().unwrap_or_default();
    let d = draw(&v, opts.multipliers, &mut stream(opts.seed, model as u64, GENERATED_SERIES + take as u64, k as u64));
    let mut p = apply(generator, &d);
    p.duration_s = Some(p.duration_s.unwrap_or(0.0).max(GENERATED_DURATION_S));
    p
}

/// A marker fixed in a body: label, body index, local position (m).
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerDef {
    pub label: &'static str,
    pub body: usize,
    pub local: V3,
}

fn translation(model: &Model, joint: usize) -> V3 {
    model.joints[joint].placement.pos
}

/// World positions of markers at a configuration.
fn place(model: &Model, data: &mut Data, q: &[f64], markers: &[MarkerDef]) -> Vec<V3> {
    forward_kinematics(model, data, q, &vec![0.0; model.nv], &vec![0.0; model.nv]);
    markers.iter().map(|m| data.o_m_i[m.body].transform_point(&m.local)).collect()
}

/// The LASEM markers on a subject's model, with the pelvis landmarks
/// placed so that Harrington's regression (on these very markers in the
/// static posture `q_static`) returns the model's hip joint.
pub fn marker_layout(model: &Model, contacts: &[stance_body::system::ContactPoint], height_m: f64, q_static: &[f64]) -> Vec<MarkerDef> {
    let j = joints(model);
    let (pelvis, thigh, shank, foot) = (j.pelvis, j.hip[2], j.knee, j.subtalar);
    let hip = translation(model, j.hip[0]);
    let knee = translation(model, j.knee);
    let ankle = translation(model, j.ankle);
    let s = height_m / 1.84;
    let (lt, ls) = (knee.norm(), ankle.norm());
    let (knee_w, ankle_w) = (0.100 * s, 0.070 * s);
    // Sole outline from the contact elements (calcaneus frame).
    let pts: Vec<V3> = contacts.iter().map(|c| c.point).collect();
    let (x0, x1) = pts.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.x), b.max(p.x)));
    let (z0, z1) = pts.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.z), b.max(p.z)));
    let sole = pts.iter().map(|p| p.y).fold(f64::MAX, f64::min);
    let up = 0.02;
    let zc = 0.5 * (z0 + z1);
    let m = |label, body, local: V3| MarkerDef { label, body, local };
    let mut markers = vec![
        // Pelvis: placeholders, set below.
        m("RASI", pelvis, V3::zeros()),
        m("LASI", pelvis, V3::zeros()),
        m("SACR", pelvis, V3::zeros()),
        m("RTHLP", thigh, V3::new(0.01, -0.25 * lt, 0.085 * s)),
        m("RTHLD", thigh, V3::new(0.01, -0.65 * lt, 0.080 * s)),
        m("RTHAP", thigh, V3::new(0.07 * s, -0.30 * lt, 0.03 * s)),
        m("RTHAD", thigh, V3::new(0.065 * s, -0.70 * lt, 0.03 * s)),
        m("RLEPI", thigh, knee + V3::new(0.0, 0.0, knee_w / 2.0)),
        m("RMEPI", thigh, knee - V3::new(0.0, 0.0, knee_w / 2.0)),
        m("RTIAP", shank, V3::new(0.05 * s, -0.20 * ls, 0.0)),
        m("RTIAD", shank, V3::new(0.045 * s, -0.60 * ls, 0.01 * s)),
        m("RTILAT", shank, V3::new(0.0, -0.40 * ls, 0.055 * s)),
        m("RLMAL", shank, ankle + V3::new(0.0, 0.0, ankle_w / 2.0)),
        m("RMMAL", shank, ankle - V3::new(0.0, 0.0, ankle_w / 2.0)),
        m("RHEEL", foot, V3::new(x0 - 0.005, sole + up, zc)),
        m("RMFS", foot, V3::new(x0 + 0.35 * (x1 - x0), sole + up + 0.03, zc - 0.02)),
        m("RMFL", foot, V3::new(x0 + 0.35 * (x1 - x0), sole + up + 0.03, zc + 0.02)),
        m("RP5MT", foot, V3::new(x0 + 0.72 * (x1 - x0), sole + up, z1)),
        m("RP1MT", foot, V3::new(x0 + 0.72 * (x1 - x0), sole + up, z0)),
        m("RTOE", foot, V3::new(x1, sole + up, zc)),
    ];
    // Harrington's regression (stance-kinematics' `harrington_hip`) in the
    // ISB pelvis frame, which is the model's pelvis axes here: its lateral
    // offset 0.28 PD + 0.16 PW + 7.9 mm must equal the model hip's, so
    // choose PW and solve PD, then place the mid-ASIS from the other two
    // components. LL (ASIS to medial malleolus) depends on the ASIS, so
    // iterate.
    let pw = 0.24 * s;
    let pd = ((hip.z * 1e3 - 0.16 * pw * 1e3 - 7.9) / 0.28 * 1e-3).max(0.08 * s);
    let mut ll = 0.9 * s;
    let (rasi, mmal) = (index(&markers, "RASI"), index(&markers, "RMMAL"));
    let mut data = Data::new(model);
    for _ in 0..20 {
        let h = truth::harrington_2007(pd, pw, ll);
        let mid = hip - V3::new(h.x, h.y, hip.z);
        markers[0].local = mid + V3::new(0.0, 0.0, pw / 2.0);
        markers[1].local = mid - V3::new(0.0, 0.0, pw / 2.0);
        markers[2].local = mid - V3::new(pd, 0.0, 0.0);
        let w = place(model, &mut data, q_static, &markers);
        ll = (w[rasi] - w[mmal]).norm();
    }
    markers
}

fn index(markers: &[MarkerDef], label: &str) -> usize {
    markers.iter().position(|m| m.label == label).expect("a LASEM marker")
}

/// The marker set the layout serves.
pub fn lasem() -> MarkerSet {
    MarkerSet::parse(LASEM, "data/markersets/lasem.toml").expect("committed marker set")
}

/// Everything recorded of one simulated trial, at 1 kHz on the recording
/// clock (flight included).
pub struct Recorded {
    pub contact_s: f64,
    pub times: Vec<f64>,
    pub states: Vec<Vec<f64>>,
    pub grf: Vec<V3>,
    pub ground_moment: Vec<V3>,
    /// Joint wrenches per body (local joint frame, about the joint origin).
    pub wrenches: Vec<Vec<stance_body::spatial::Force>>,
    /// The quadriceps' and hamstrings' anterior drawer contributions (N).
    pub muscle_drawer: Vec<[f64; 2]>,
    /// Activations and excitations of the EMG muscles.
    pub activations: Vec<[f64; 4]>,
    pub excitations: Vec<[f64; 4]>,
}

/// Simulate a prepared trial with `pre_s` of ballistic flight before it.
pub fn record(prepared: &mut Prepared, pre_s: f64, analog_per_frame: usize) -> Result<Recorded> {
    let model = prepared.sim.system.model.clone();
    let (nq, nv) = (model.nq, model.nv);
    let pelvis = joints(&model).pelvis;
    let emg_index: Vec<usize> = EMG
        .iter()
        .map(|(_, m, _)| prepared.sim.muscles.muscles().iter().position(|x| x.params.name == *m).expect("a Gait2392 muscle"))
        .collect();
    let groups: Vec<usize> = emg_index.iter().map(|&k| prepared.sim.muscles.muscles()[k].group).collect();
    let stim = prepared.sim.muscles.stimulation.clone();
    let excitation = |t: f64| -> [f64; 4] {
        std::array::from_fn(|c| {
            stance_body::muscle::stimulation(&stim.times_s, &stim.values[groups[c]], t).max(stance_body::muscle::MIN_ACTIVATION)
        })
    };
    let y0 = prepared.sim.initial_state.clone();
    let pre_ms = (pre_s * 1e3).round() as usize;
    let mut out = Recorded {
        contact_s: pre_ms as f64 * 1e-3,
        times: vec![],
        states: vec![],
        grf: vec![],
        ground_moment: vec![],
        wrenches: vec![],
        muscle_drawer: vec![],
        activations: vec![],
        excitations: vec![],
    };
    // Flight: the contact posture translated along its ballistic path (the
    // free joint's linear velocity is in the pelvis frame).
    let (pq, pv) = (model.joints[pelvis].idx_q, model.joints[pelvis].idx_v);
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &y0[..nq], &y0[nq..nq + nv], &vec![0.0; nv]);
    let v_world = data.o_m_i[pelvis].rot * V3::new(y0[nq + pv], y0[nq + pv + 1], y0[nq + pv + 2]);
    // A contact state with joint rates (a sidestep's swing, which holds the
    // foot still at heel strike) cannot come from a rigid flight: the
    // joints reach their contact rates from rest at the flight's start, so
    // the markers' velocities are continuous at contact. That flight is kinematic — its
    // joint loads were not simulated, and the truth leaves them missing.
    // Without joint rates (a drop) the flight is a rigid body's free fall:
    // zero joint loads, exactly.
    let rates: Vec<(usize, usize, f64)> = model
        .joints
        .iter()
        .enumerate()
        .filter(|(i, j)| *i != pelvis && j.kind != stance_body::model::JointKind::Free)
        .map(|(_, j)| (j.idx_q, j.idx_v, y0[nq + j.idx_v]))
        .filter(|(_, _, r)| *r != 0.0)
        .collect();
    let flight_wrench = if rates.is_empty() {
        stance_body::spatial::Force::zero()
    } else {
        stance_body::spatial::Force { lin: V3::repeat(f64::NAN), ang: V3::repeat(f64::NAN) }
    };
    let zero_wrenches = vec![flight_wrench; model.joints.len()];
    let drawer = stance_sim::scenario::MuscleDrawer::new(prepared.sim.muscles.muscles());
    let knee_q = model.joints[joints(&model).knee].idx_q;
    for k in 0..pre_ms {
        let tau = (k as f64 - pre_ms as f64) * 1e-3;
        let mut y = y0.clone();
        let d = v_world * tau + V3::new(0.0, 0.0, -0.5 * GRAVITY * tau * tau);
        for c in 0..3 {
            y[pq + c] += d[c];
        }
        // The rates ramp up from zero at the flight's start to their contact
        // values (constant joint accelerations): q = q₀ + r·τ·(1 + τ/2T),
        // an excursion of r·T/2 (the late swing's hip extension).
        let span = pre_ms as f64 * 1e-3;
        for &(q, v, r) in &rates {
            y[q] += r * tau * (1.0 + tau / (2.0 * span));
            y[nq + v] = r * (1.0 + tau / span);
        }
        let v = v_world + V3::new(0.0, 0.0, -GRAVITY * tau);
        let local = data.o_m_i[pelvis].rot.transpose() * v;
        y[nq + pv..nq + pv + 3].copy_from_slice(local.as_slice());
        out.times.push(k as f64 * 1e-3);
        out.states.push(y);
        out.grf.push(V3::zeros());
        out.ground_moment.push(V3::zeros());
        out.wrenches.push(zero_wrenches.clone());
        out.muscle_drawer.push(if rates.is_empty() { [0.0; 2] } else { [f64::NAN; 2] });
        let a = &y0[nq + nv..];
        out.activations.push(std::array::from_fn(|c| a[2 * emg_index[c]]));
        out.excitations.push(excitation(0.0));
    }
    prepared.simulate(|o| {
        // The ground reaction of this sample: the mean the steps integrated
        // over the preceding millisecond (so the recorded force and the
        // recorded motion agree to the integrator's own momentum balance);
        // at contact itself, the sampled one.
        let (impulse, angular) = o.system.take_impulse();
        let w = o.system.joint_wrenches(o.time_s, o.state);
        out.times.push(out.contact_s + o.time_s);
        out.states.push(o.state.to_vec());
        if o.time_s > 0.0 {
            out.grf.push(impulse / 1e-3);
            out.ground_moment.push(angular / 1e-3);
        } else {
            out.grf.push(o.system.data.grf);
            out.ground_moment.push(o.system.data.ground_moment);
        }
        out.wrenches.push(w);
        let forces = o.system.actuation.as_ref().map_or(&[][..], |a| a.outputs());
        out.muscle_drawer.push(drawer.contributions(-o.state[knee_q].to_degrees(), forces));
        out.activations.push(std::array::from_fn(|c| o.state[nq + nv + 2 * emg_index[c]]));
        out.excitations.push(excitation(o.time_s));
    })?;
    // Whole video frames only: each frame holds `analog_per_frame` samples.
    let n = out.times.len() / analog_per_frame * analog_per_frame;
    out.times.truncate(n);
    out.states.truncate(n);
    out.grf.truncate(n);
    out.ground_moment.truncate(n);
    out.wrenches.truncate(n);
    out.muscle_drawer.truncate(n);
    out.activations.truncate(n);
    out.excitations.truncate(n);
    Ok(out)
}

fn v3(v: &V3) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// Marker trajectories of recorded states (noise-free; m, lab), every
/// `every`-th state, shifted by `offset`.
pub fn trajectories(model: &Model, markers: &[MarkerDef], states: &[Vec<f64>], every: usize, offset: V3, rate_hz: f64) -> Trajectories {
    marker_trajectories(model, markers, states, every, offset, rate_hz, None)
}

/// Soft-tissue artefact: the thigh's and shank's skin markers (clusters,
/// epicondyles, malleoli) slide over the bone in proportion to knee flexion,
/// d = A·(θ_knee / 90°)·u in the segment's frame, u a fixed direction per
/// marker (unit length, drawn per subject), A the thigh's amplitude at 90°
/// and half of it on the shank (Cappozzo et al. 1996 report thigh
/// artefacts of 10–30 mm, larger than the shank's). Zero in the static
/// trial (knee extended).
pub struct SoftTissue {
    pub amplitude_m: f64,
    /// Per marker: its direction (zero for markers on other segments).
    pub directions: Vec<V3>,
    pub knee_q: usize,
}

impl SoftTissue {
    pub fn new(model: &Model, markers: &[MarkerDef], amplitude_m: f64, rng: &mut SplitMix64) -> SoftTissue {
        let j = joints(model);
        let directions = markers
            .iter()
            .map(|m| {
                let scale = if m.body == j.hip[2] {
                    1.0
                } else if m.body == j.knee {
                    0.5
                } else {
                    0.0
                };
                let v = V3::new(rng.normal(), rng.normal(), rng.normal());
                v / v.norm().max(1e-9) * scale
            })
            .collect();
        SoftTissue { amplitude_m, directions, knee_q: model.joints[j.knee].idx_q }
    }
}

/// [`trajectories`] with a soft-tissue artefact on the skin markers.
pub fn trajectories_with_artefact(
    model: &Model,
    markers: &[MarkerDef],
    states: &[Vec<f64>],
    every: usize,
    offset: V3,
    rate_hz: f64,
    sta: &SoftTissue,
) -> Trajectories {
    marker_trajectories(model, markers, states, every, offset, rate_hz, Some(sta))
}

fn marker_trajectories(
    model: &Model,
    markers: &[MarkerDef],
    states: &[Vec<f64>],
    every: usize,
    offset: V3,
    rate_hz: f64,
    sta: Option<&SoftTissue>,
) -> Trajectories {
    let mut data = Data::new(model);
    let mut moved = markers.to_vec();
    let rows: Vec<Vec<V3>> = states
        .iter()
        .step_by(every)
        .map(|y| {
            if let Some(sta) = sta {
                // Knee flexion is minus the knee coordinate (Gait2392's sign).
                let flexion = (-y[sta.knee_q]).max(0.0) / std::f64::consts::FRAC_PI_2;
                for (m, (orig, u)) in moved.iter_mut().zip(markers.iter().zip(&sta.directions)) {
                    m.local = orig.local + u * (sta.amplitude_m * flexion);
                }
            }
            place(model, &mut data, &y[..model.nq], &moved)
        })
        .collect();
    let mut t = Trajectories { frames: rows.len(), rate_hz, markers: BTreeMap::new() };
    for (k, m) in markers.iter().enumerate() {
        t.markers.insert(m.label.to_string(), rows.iter().map(|r| Some(v3(&(r[k] + offset)))).collect());
    }
    t
}

/// The truth table's columns of one recorded trial (see the module doc),
/// in [`stance_table::schema::SYNTH_TRUTH`]'s order after the keys.
pub struct Truth {
    pub contact: Vec<bool>,
    /// Column name → values (NaN where undefined).
    pub columns: Vec<(&'static str, Vec<f64>)>,
}

/// Build the truth of a recorded trial from the simulator's bodies
/// (the [`truth` module](mod@truth)'s formulas, none of them the measured chain's).
pub fn truth(model: &Model, rec: &Recorded, offset: V3, mass_kg: f64) -> Result<Truth> {
    let j = joints(model);
    let anatomy = truth::Anatomy::of(model);
    let mut data = Data::new(model);
    let (nq, nv) = (model.nq, model.nv);
    let n = rec.states.len();
    let names = stance_table::schema::SYNTH_TRUTH.columns.iter().skip(5).map(|c| c.name).collect::<Vec<_>>();
    let mut cols: Vec<Vec<f64>> = vec![vec![f64::NAN; n]; names.len()];
    for k in 0..n {
        let y = &rec.states[k];
        forward_kinematics(model, &mut data, &y[..nq], &y[nq..nq + nv], &vec![0.0; nv]);
        let frames = anatomy.frames(&data, offset);
        let mut row: Vec<f64> = Vec::with_capacity(names.len());
        row.extend(truth::clinical_angles(&frames).iter().flatten());
        let w = &rec.wrenches[k];
        // Hip, knee, ankle: the joint wrench's body (thigh, shank, talus),
        // the distal segment's anatomical axes (thigh, shank, foot) and the
        // proximal and distal angular velocities.
        for (which, body) in [j.hip[2], j.knee, j.ankle].into_iter().enumerate() {
            // The wrench is about the joint origin, in the body's axes.
            let (r, origin) = frames.joint_bodies[which];
            let (axes, centre) = (frames.axes[which + 1], frames.centres[which]);
            let f_world = r * w[body].lin;
            let m_world = r * w[body].ang;
            let m_c = m_world + (origin - centre).cross(&f_world);
            let (m_l, f_l) = (axes.transpose() * m_c, axes.transpose() * f_world);
            row.extend(m_l.iter().map(|v| v / mass_kg));
            row.extend(f_l.iter().map(|v| v / mass_kg));
            let relative = frames.omega[which + 1] - frames.omega[which];
            row.push(m_world.dot(&relative) / mass_kg);
            // About the distal segment's Z axis, as stance-id's sagittal power.
            let z = axes.column(2).into_owned();
            row.push(m_c.dot(&z) * relative.dot(&z) / mass_kg);
        }
        for c in 0..4 {
            row.push(rec.activations[k][c]);
            row.push(rec.excitations[k][c]);
        }
        row.extend([rec.grf[k].x, rec.grf[k].y, rec.grf[k].z]);
        let knee = stance_sim::scenario::knee_loads(&w[j.knee]);
        row.extend(knee);
        let [quadriceps, hamstrings] = rec.muscle_drawer[k];
        row.extend([quadriceps, hamstrings, knee[0] + quadriceps + hamstrings]);
        row.extend(anatomy.acl_lengths(&data));
        let mut q = stance_sim::ik::coordinates_of(model, y);
        q.pelvis_position += offset;
        row.extend(q.table_values());
        debug_assert_eq!(row.len(), names.len());
        for (c, v) in row.into_iter().enumerate() {
            cols[c][k] = v;
        }
    }
    let contact = rec.times.iter().map(|t| *t >= rec.contact_s - 1e-9).collect();
    Ok(Truth { contact, columns: names.into_iter().zip(cols).collect() })
}

/// Noisy marker rows (m) of noise-free trajectories.
fn noisy(t: &Trajectories, labels: &[String], rng: &mut SplitMix64, sd: f64) -> Vec<[f64; 3]> {
    let mut out = Vec::with_capacity(t.frames * labels.len());
    for f in 0..t.frames {
        for l in labels {
            let p = t.markers[l][f].expect("synthetic markers are complete");
            out.push([p.x + sd * rng.normal(), p.y + sd * rng.normal(), p.z + sd * rng.normal()]);
        }
    }
    out
}

fn spec(opts: &SynthOptions, name: &str, labels: Vec<String>, xyz_m: Vec<[f64; 3]>) -> RecordingSpec {
    RecordingSpec {
        name: name.into(),
        software: "stance-sim synth (SYNTHETIC)".into(),
        video_hz: opts.marker_rate_hz,
        labels,
        xyz_m,
        analog_per_frame: opts.analog_per_frame(),
        analog_labels: vec![],
        analog_units: vec![],
        analog_values: vec![],
        plate: None,
        events: vec![],
    }
}

/// A simulated landing trial: its parameters, recording, the lab shift
/// that puts its contact on the plate centre, and its random stream (for
/// the signals written from it).
pub struct TrialSim {
    pub params: Params,
    pub rec: Recorded,
    pub offset: V3,
    pub trng: SplitMix64,
    /// Landings simulated for this trial (see [`TAKES`]).
    pub takes: usize,
}

/// Simulate trial `k` (0-based) of a subject, as [`write_cohort`] does.
pub fn simulate_trial(opts: &SynthOptions, subject: &Subject, k: usize) -> Result<TrialSim> {
    check_options(opts)?;
    let id = &subject.id;
    let mut trng = SplitMix64::new(opts.seed ^ ((id.as_bytes()[1] as u64) << 40) ^ ((id.as_bytes()[2] as u64) << 32) ^ ((k as u64) << 8));
    if subject.muscle_driven {
        return simulate_generated(opts, subject, k, trng);
    }
    let mut take = 0;
    // A sidestep's best take so far by its task penalty.
    let mut best: Option<(f64, TrialSim)> = None;
    loop {
        let mut params = trial_params(opts.scenario, subject, &mut trng);
        if let Some(s) = params.subject.as_mut() {
            s.wobbling_masses = Some(opts.wobbling_masses);
        }
        let sidestep = opts.scenario == Kind::Sidestep;
        if !sidestep {
            soften(&mut params, take);
        }
        let mut prepared = prepare(&params).with_context(|| format!("{id} T{:02}", k + 1))?;
        // Before contact: a drop's fall from the platform, or a run's flight.
        let pre_s = (if sidestep { trng.range(0.12, 0.15) } else { trng.range(0.22, 0.27) } * 1e3).round() * 1e-3;
        let recorded = record(&mut prepared, pre_s, opts.analog_per_frame()).with_context(|| format!("{id} T{:02}: simulating", k + 1));
        take += 1;
        // A sidestep take whose simulation diverges is a failed take.
        let rec = match recorded {
            Ok(rec) => rec,
            Err(_) if sidestep && take < TAKES => continue,
            Err(e) => match best {
                Some((_, mut sim)) if sidestep => {
                    sim.trng = trng;
                    sim.takes = take;
                    return Ok(sim);
                }
                _ => return Err(e),
            },
        };
        let offset = plate_offset(&prepared, &rec);
        if !sidestep {
            if leaves_the_plate(&rec) && take < TAKES {
                continue;
            }
            return Ok(TrialSim { params, rec, offset, trng, takes: take });
        }
        let task = stance_sim::sidestep::assess(&params).map_or(f64::INFINITY, |f| f.task_penalty());
        if best.as_ref().is_none_or(|(b, _)| task < *b) {
            // (Its stream is set when it is returned.)
            best = Some((task, TrialSim { params, rec, offset, trng: SplitMix64::new(0), takes: take }));
        }
        if task == 0.0 || take == TAKES {
            let (_, mut sim) = best.expect("a take was kept");
            // The signals are drawn from the stream after the last take.
            sim.trng = trng;
            sim.takes = take;
            return Ok(sim);
        }
    }
}

/// The lab shift that puts the sole's centre at contact on the plate centre.
fn plate_offset(prepared: &Prepared, rec: &Recorded) -> V3 {
    let contact = (rec.contact_s * 1e3).round() as usize;
    let c = sole_centre(&prepared.sim.system.model, &prepared.sim.system.contacts, &rec.states[contact]);
    let plate_centre = V3::new(PLATE.centre_mm[0] * 1e-3, PLATE.centre_mm[1] * 1e-3, 0.0);
    V3::new(plate_centre.x - c.x, plate_centre.y - c.y, 0.0)
}

/// A muscle-driven trial: the subject's generator perturbed
/// ([`generated_params`]); a take whose simulation diverges, or (a drop)
/// whose foot leaves the plate within the calibrated 200 ms
/// ([`GENERATED_WINDOW_S`]; a hop the lab would repeat), is drawn again,
/// up to [`TAKES`], each rejection said on stderr. After 200 ms the
/// calibrated stimulation holds its last node, so what the model does then
/// is not a landing anyone calibrated.
fn simulate_generated(opts: &SynthOptions, subject: &Subject, k: usize, mut trng: SplitMix64) -> Result<TrialSim> {
    let id = &subject.id;
    let model: usize =
        id[1..].parse::<usize>().ok().and_then(|n| n.checked_sub(1)).with_context(|| format!("{id}: not a generator subject"))?;
    let (source, generator) = opts.generators.get(model).with_context(|| format!("{id}: no generator"))?;
    let sidestep = opts.scenario == Kind::Sidestep;
    let pre_s = (if sidestep { trng.range(0.12, 0.15) } else { trng.range(0.22, 0.27) } * 1e3).round() * 1e-3;
    let mut last = None;
    for take in 0..TAKES {
        let mut params = generated_params(opts, model, generator, k, take);
        if let Some(s) = params.subject.as_mut() {
            s.wobbling_masses = Some(opts.wobbling_masses);
        }
        let mut prepared = prepare(&params).with_context(|| format!("{id} T{:02}: the generator {source} perturbed", k + 1))?;
        match record(&mut prepared, pre_s, opts.analog_per_frame()) {
            Ok(rec) if sidestep || !leaves_the_plate_within(&rec, GENERATED_WINDOW_S) || take + 1 == TAKES => {
                let offset = plate_offset(&prepared, &rec);
                return Ok(TrialSim { params, rec, offset, trng, takes: take + 1 });
            }
            Ok(_) => last = Some("the foot left the plate".to_string()),
            Err(e) => last = Some(format!("{e:#}")),
        }
        eprintln!(
            "stance-sim synth: {id} T{:02}: draw {} from {source} rejected ({}); drawing again",
            k + 1,
            take + 1,
            last.as_deref().unwrap_or("")
        );
    }
    bail!("{id} T{:02}: {TAKES} draws from {source} failed to simulate (last: {})", k + 1, last.unwrap_or_default())
}

/// Takes per trial at most: a landing whose foot leaves the plate is
/// repeated softer (see [`soften`]), the last kept whatever it does; a
/// sidestep that fails its task is repeated, the best (least task penalty)
/// kept.
pub const TAKES: usize = 6;

/// Whether the foot leaves the plate after initial contact: 10 ms or more
/// below 20 N (a hop, which a lab would repeat).
pub fn leaves_the_plate(rec: &Recorded) -> bool {
    leaves_the_plate_within(rec, f64::INFINITY)
}

/// [`leaves_the_plate`] within `window_s` of contact.
pub fn leaves_the_plate_within(rec: &Recorded, window_s: f64) -> bool {
    let contact = (rec.contact_s * 1e3).round() as usize;
    let end = if window_s.is_finite() { (contact + (window_s * 1e3).round() as usize + 1).min(rec.grf.len()) } else { rec.grf.len() };
    let mut run = 0;
    for f in &rec.grf[contact.min(end)..end] {
        run = if f.z < 20.0 { run + 1 } else { 0 };
        if run >= 10 {
            return true;
        }
    }
    false
}

/// Take `take` (0-based) of a landing, as a subject told to "land softer":
/// the controller's stiffness and damping and the extensors' stimulation
/// scaled by 0.85^take, the time to the target posture by 1/0.85^take.
pub fn soften(params: &mut Params, take: usize) {
    if take == 0 {
        return;
    }
    let s = 0.85f64.powi(take as i32);
    if let Some(c) = params.control.as_mut() {
        c.stiffness_nm_per_rad = c.stiffness_nm_per_rad.map(|k| k * s);
        c.damping_nms_per_rad = c.damping_nms_per_rad.map(|d| d * s);
        c.time_to_target_s = c.time_to_target_s.map(|t| t / s);
        c.then_time_s = c.then_time_s.map(|t| t / s);
    }
    for g in EXTENSORS {
        if let Some(v) = params.stimulation.get_mut(g) {
            *v = v.map(|x| x * s);
        }
    }
}

/// The muscle groups that extend the leg in a landing.
const EXTENSORS: [&str; 4] = ["vasti", "soleus", "gastrocnemius", "gluteus_maximus"];

/// The mean position of the contact elements (the sole's centre).
fn sole_centre(model: &Model, contacts: &[stance_body::system::ContactPoint], y: &[f64]) -> V3 {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &y[..model.nq], &vec![0.0; model.nv], &vec![0.0; model.nv]);
    let sum = contacts.iter().fold(V3::zeros(), |a, p| a + data.o_m_i[p.body].transform_point(&p.point));
    sum / contacts.len() as f64
}

/// The plate every landing is written on (type 2).
pub fn plate() -> PlateSpec {
    PLATE
}

/// The plate of a cohort with these options.
pub fn plate_for(opts: &SynthOptions) -> PlateSpec {
    PlateSpec { cal_matrix: (opts.plate_type == 4).then_some(TYPE4_CAL_MATRIX), ..PLATE }
}

/// One subject's files: static, MVC and landing trials with their truth.
struct SubjectFiles {
    manifest: String,
}

/// A subject's model, its LASEM markers and its standing state (all
/// joint coordinates zero, at rest), and the lab shift of the static
/// trial (the standing foot's sole centre on the plate centre).
pub struct Layout {
    pub model: Model,
    pub markers: Vec<MarkerDef>,
    pub standing_state: Vec<f64>,
    pub static_offset: V3,
}

/// The subject's [`Layout`], as [`write_cohort`] uses it.
pub fn layout(opts: &SynthOptions, subject: &Subject) -> Result<Layout> {
    // The standing posture: a neutral Params on the subject, zero velocity.
    let standing = Params {
        scenario: Kind::DropLanding,
        subject: Some(SubjectSpec {
            sex: subject.sex.into(),
            mass_kg: subject.mass_kg,
            height_m: subject.height_m,
            thigh_m: None,
            shank_m: None,
            foot_m: None,
            wobbling_masses: Some(opts.wobbling_masses),
        }),
        trial: None,
        drop_height_m: Some(0.0),
        speed_m_s: None,
        posture: PostureSpec {
            hip_flexion_deg: Some(0.0),
            hip_adduction_deg: Some(0.0),
            hip_rotation_deg: Some(0.0),
            knee_flexion_deg: Some(0.0),
            ankle_dorsiflexion_deg: Some(0.0),
            subtalar_inversion_deg: Some(0.0),
        },
        velocity: Default::default(),
        pelvis: Default::default(),
        stimulation: BTreeMap::new(),
        default_stimulation: None,
        duration_s: None,
        step_s: None,
        integrator: None,
        tolerance: None,
        joint_limits: None,
        variability: None,
        physics: None,
        control: None,
    };
    let stand = prepare(&standing)?;
    let model = stand.sim.system.model.clone();
    let q_static = stand.sim.initial_state[..model.nq].to_vec();
    let markers = marker_layout(&model, &stand.sim.system.contacts, subject.height_m, &q_static);
    let plate_centre = V3::new(PLATE.centre_mm[0] * 1e-3, PLATE.centre_mm[1] * 1e-3, 0.0);
    let centre = sole_centre(&model, &stand.sim.system.contacts, &q_static);
    let static_offset = V3::new(plate_centre.x - centre.x, plate_centre.y - centre.y, 0.0);
    Ok(Layout { model, markers, standing_state: stand.sim.initial_state.clone(), static_offset })
}

fn write_subject(dir: &Path, opts: &SynthOptions, subject: &Subject) -> Result<SubjectFiles> {
    let id = &subject.id;
    let mut rng =
        SplitMix64::new(opts.seed.wrapping_mul(0x9E37_79B9) ^ (0xC0DE_0000 + id.as_bytes().iter().map(|b| *b as u64).sum::<u64>()));
    let Layout { model, markers, standing_state, static_offset } = layout(opts, subject)?;
    let labels: Vec<String> = markers.iter().map(|m| m.label.to_string()).collect();
    let (video_hz, per_frame) = (opts.marker_rate_hz, opts.analog_per_frame());
    let static_states = vec![standing_state.clone(); video_hz as usize / 2];
    let static_t = trajectories(&model, &markers, &static_states, 1, static_offset, video_hz);
    let mut manifest = String::new();
    let row = |trial: &str, file: &str, kind: &str, st: &str, mvc: &str| {
        format!(
            "{id},{trial},{file},{},{:.1},{:.3},{},{},{kind},{st},{mvc}\n",
            subject.sex,
            subject.mass_kg,
            subject.height_m,
            subject.age_y,
            subject.group()
        )
    };
    let write = |name: &str, c: &stance_c3d::C3d| -> Result<String> {
        let file = format!("trials/{id}_{name}.c3d");
        stance_table::atomic::write_atomic(&dir.join(&file), &c.to_bytes()).with_context(|| format!("writing {file}"))?;
        Ok(file)
    };
    // Static: 1 s standing, markers only.
    let s = spec(opts, &format!("{id} static"), labels.clone(), noisy(&static_t, &labels, &mut rng, opts.marker_noise_m));
    manifest.push_str(&row("static", &write("static", &recording(&s))?, "static", "", ""));
    // MVC: 2 s standing (pelvis markers only), full excitation of every
    // EMG muscle from 0.5 to 1.5 s.
    let mvc_t = trajectories(&model, &markers[..3], &vec![standing_state.clone(); 2 * video_hz as usize], 1, static_offset, video_hz);
    let pelvis_labels = labels[..3].to_vec();
    let mut m = spec(opts, &format!("{id} MVC"), pelvis_labels.clone(), noisy(&mvc_t, &pelvis_labels, &mut rng, opts.marker_noise_m));
    let samples = mvc_t.frames * per_frame;
    let rate = ANALOG_HZ;
    let ramp = |t: f64| if (0.5..1.5).contains(&t) { 1.0 } else { 0.02 };
    // The EMG has streams of its own (so that its model can change without
    // changing the other recordings): each muscle's motor-unit pool, drawn
    // once per subject, then the MVC trial's discharges.
    let id_sum = id.as_bytes().iter().map(|b| *b as u64).sum::<u64>();
    let mut emg_rng = SplitMix64::new(opts.seed ^ 0xE3C0_0000 ^ id_sum);
    let pools: Vec<emg::Pool> = EMG.iter().map(|_| emg::Pool::new(&mut emg_rng)).collect();
    let signals: Vec<Vec<f64>> = pools.iter().map(|pool| pool.signal(&mut emg_rng, &ramp, samples, rate)).collect();
    m.analog_labels = EMG.iter().map(|e| e.0.to_string()).collect();
    m.analog_units = vec!["V".into(); EMG.len()];
    m.analog_values = (0..samples).flat_map(|i| signals.iter().map(move |s| s[i])).collect();
    manifest.push_str(&row("MVC", &write("MVC", &recording(&m))?, "mvc", "", ""));
    // The subject's artefact directions (drawn whether used or not, so the
    // other streams do not depend on the option).
    let sta = SoftTissue::new(
        &model,
        &markers,
        opts.soft_tissue_m,
        &mut SplitMix64::new(opts.seed ^ 0x57A0_0000 ^ id.as_bytes().iter().map(|b| *b as u64).sum::<u64>()),
    );
    for k in 0..opts.trials {
        let trial = format!("T{:02}", k + 1);
        let TrialSim { params, rec, offset, mut trng, .. } = simulate_trial(opts, subject, k)?;
        // Markers at the marker rate (every fifth millisecond at 200 Hz).
        let t = marker_trajectories(&model, &markers, &rec.states, per_frame, offset, video_hz, (opts.soft_tissue_m > 0.0).then_some(&sta));
        let mut sp = spec(opts, &format!("{id} {trial}"), labels.clone(), noisy(&t, &labels, &mut trng, opts.marker_noise_m));
        let frames = t.frames;
        let samples = frames * per_frame;
        let bias: [f64; 6] = std::array::from_fn(|c| if c < 3 { trng.range(-20.0, 20.0) } else { trng.range(-2000.0, 2000.0) });
        let exc = |c: usize| {
            let rec = &rec;
            move |t: f64| {
                let i = ((t * 1e3).round() as usize).min(rec.excitations.len() - 1);
                rec.excitations[i][c]
            }
        };
        let mut emg_rng = SplitMix64::new(opts.seed ^ 0xE3C1_0000 ^ id_sum ^ ((k as u64) << 16));
        // The trial stream skips what the EMG drew from it before it had a
        // stream of its own (two normals, four draws, per sample and
        // channel), so that the plate's noise after it, and so the force
        // recordings, are those of earlier versions.
        for _ in 0..4 * samples * EMG.len() {
            trng.next_u64();
        }
        let signals: Vec<Vec<f64>> = pools.iter().enumerate().map(|(c, pool)| pool.signal(&mut emg_rng, &exc(c), samples, rate)).collect();
        let mut values = Vec::with_capacity(samples * (6 + EMG.len()));
        let plate = plate_for(opts);
        for i in 0..samples {
            let (f, m_o) = delayed(&rec.grf, &rec.ground_moment, i, opts.plate_delay_ms * 1e-3 * ANALOG_HZ);
            // The lab shift moves the moment: M' = M + d × F.
            let m_lab = m_o + offset.cross(&f);
            let ch = plate.channels([f.x, f.y, f.z], [m_lab.x, m_lab.y, m_lab.z]);
            let calibrated: [f64; 6] = std::array::from_fn(|c| {
                let noise = if c < 3 { opts.plate_noise_n } else { opts.plate_noise_n * 200.0 };
                ch[c] + bias[c] + noise * trng.normal()
            });
            values.extend(plate.recorded(calibrated).expect("the calibration matrix is invertible"));
            for s in &signals {
                values.push(s[i]);
            }
        }
        sp.analog_labels =
            ["Fx1", "Fy1", "Fz1", "Mx1", "My1", "Mz1"].iter().map(|s| s.to_string()).chain(EMG.iter().map(|e| e.0.to_string())).collect();
        let plate_units = if plate.cal_matrix.is_some() { ["V"; 6] } else { ["N", "N", "N", "Nmm", "Nmm", "Nmm"] };
        sp.analog_units = plate_units.iter().map(|s| s.to_string()).chain(EMG.iter().map(|_| "V".to_string())).collect();
        sp.analog_values = values;
        sp.plate = Some(plate);
        sp.events = vec![Event {
            label: "Foot Strike".into(),
            context: "Right".into(),
            description: "Initial contact (simulated)".into(),
            time_s: rec.contact_s,
            source: "EVENT",
        }];
        let file = write(&trial, &recording(&sp))?;
        manifest.push_str(&row(&trial, &file, "dynamic", "static", "MVC"));
        if !opts.truth {
            continue;
        }
        // The truth, sample by sample.
        let tr = truth(&model, &rec, offset, subject.mass_kg).with_context(|| format!("{id} {trial}: truth"))?;
        write_truth(&dir.join(format!("truth/{id}_{trial}.parquet")), id, &trial, &rec, &tr, &params)?;
    }
    Ok(SubjectFiles { manifest })
}

fn write_truth(path: &Path, subject: &str, trial: &str, rec: &Recorded, tr: &Truth, params: &Params) -> Result<()> {
    use arrow_array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
    use std::sync::Arc;
    let n = rec.times.len();
    let fin = |v: &[f64]| Arc::new(Float64Array::from(v.iter().map(|x| x.is_finite().then_some(*x)).collect::<Vec<_>>())) as ArrayRef;
    let mut cols: Vec<ArrayRef> = vec![
        Arc::new(StringArray::from(vec![subject; n])),
        Arc::new(StringArray::from(vec![trial; n])),
        Arc::new(Int64Array::from((0..n as i64).collect::<Vec<_>>())),
        fin(&rec.times),
        Arc::new(BooleanArray::from(tr.contact.clone())),
    ];
    cols.extend(tr.columns.iter().map(|(_, v)| fin(v)));
    let schema = &stance_table::schema::SYNTH_TRUTH;
    let batch = RecordBatch::try_new(Arc::new(schema.arrow_schema()), cols)?;
    let prov = stance_table::provenance::Provenance::new(
        "stance-sim synth",
        env!("CARGO_PKG_VERSION"),
        serde_json::json!({"params": format!("{params:?}")}),
    )
    .synthetic(true);
    stance_table::write_table(path, schema, &batch, &prov)?;
    Ok(())
}

/// The plate's force and moment at analog sample `i` when its clock is
/// `delay` samples behind: the simulation's at `i − delay`, linearly
/// interpolated, held at the first and last samples.
fn delayed(grf: &[V3], moment: &[V3], i: usize, delay: f64) -> (V3, V3) {
    if delay == 0.0 {
        return (grf[i], moment[i]);
    }
    let last = (grf.len().min(moment.len()) - 1) as f64;
    let x = (i as f64 - delay).clamp(0.0, last);
    let (k, w) = (x.floor() as usize, x - x.floor());
    let next = (k + 1).min(last as usize);
    (grf[k] * (1.0 - w) + grf[next] * w, moment[k] * (1.0 - w) + moment[next] * w)
}

/// The `synth` flags that reproduce `opts` beyond scenario, counts and seed.
fn options_differing_from_defaults(opts: &SynthOptions) -> String {
    let d = SynthOptions::new(opts.scenario, opts.subjects, opts.trials, opts.seed);
    let mut s = String::new();
    if !opts.truth {
        s += " --no-truth";
    }
    if opts.marker_noise_m != d.marker_noise_m {
        s += &format!(" --marker-noise-mm {}", opts.marker_noise_m * 1e3);
    }
    if opts.soft_tissue_m > 0.0 {
        s += &format!(" --soft-tissue-mm {}", opts.soft_tissue_m * 1e3);
    }
    if !opts.wobbling_masses {
        s += " --no-wobbling-masses";
    }
    if opts.plate_type != d.plate_type {
        s += &format!(" --plate-type {}", opts.plate_type);
    }
    if opts.marker_rate_hz != d.marker_rate_hz {
        s += &format!(" --marker-rate-hz {}", opts.marker_rate_hz);
    }
    if !opts.generators.is_empty() {
        s += " --generator";
        for (source, _) in &opts.generators {
            s += &format!(" {source}");
        }
    }
    if opts.multipliers != d.multipliers {
        s += &format!(" --multipliers {}", opts.multipliers.name());
    }
    if opts.plate_delay_ms != 0.0 {
        s += &format!(" --plate-delay-ms {}", opts.plate_delay_ms);
    }
    if opts.plate_noise_n != d.plate_noise_n {
        s += &format!(" (plate noise {} N: library option)", opts.plate_noise_n);
    }
    s
}

/// Check the options a library caller may set (the CLI checks its own).
pub fn check_options(opts: &SynthOptions) -> Result<()> {
    if !opts.generators.is_empty() && opts.generators.len() != opts.subjects {
        bail!("{} generators for {} subjects: the muscle-driven mode has one subject per generator", opts.generators.len(), opts.subjects);
    }
    let per = ANALOG_HZ / opts.marker_rate_hz;
    if !(opts.marker_rate_hz > 0.0 && per >= 1.0 && (per - per.round()).abs() < 1e-9) {
        anyhow::bail!(
            "marker rate {} Hz: expected a divisor of the 1 kHz analog rate (100, 125, 200, 250, 500 or 1000)",
            opts.marker_rate_hz
        );
    }
    if opts.plate_type != 2 && opts.plate_type != 4 {
        anyhow::bail!("plate type {}: expected 2 or 4", opts.plate_type);
    }
    if !(opts.plate_delay_ms.is_finite() && opts.plate_delay_ms.abs() <= 50.0) {
        anyhow::bail!("plate delay {} ms: expected −50 to +50 ms", opts.plate_delay_ms);
    }
    if !(0.0..=0.02).contains(&opts.marker_noise_m)
        || !(0.0..=0.05).contains(&opts.soft_tissue_m)
        || !(opts.plate_noise_n >= 0.0 && opts.plate_noise_n.is_finite())
    {
        anyhow::bail!(
            "noise {} m, soft tissue {} m, plate noise {} N: expected 0–20 mm, 0–50 mm and ≥ 0 N",
            opts.marker_noise_m,
            opts.soft_tissue_m,
            opts.plate_noise_n
        );
    }
    Ok(())
}

pub fn write_cohort(dir: &Path, opts: &SynthOptions) -> Result<()> {
    check_options(opts)?;
    let subjects =
        if opts.generators.is_empty() { draw_subjects(opts.scenario, opts.subjects, opts.seed) } else { generator_subjects(opts)? };
    let mut manifest = format!(
        "# SYNTHETIC cohort generated by `stance-sim synth --scenario {} --subjects {} --trials {} --seed {}{}` (simulated, not recorded data)\n\
         subject,trial,file,sex,mass_kg,height_m,age_y,group,kind,static,mvc\n",
        match opts.scenario {
            Kind::DropLanding => "drop-landing",
            Kind::Sidestep => "sidestep",
        },
        opts.subjects,
        opts.trials,
        opts.seed,
        options_differing_from_defaults(opts)
    );
    for s in &subjects {
        manifest.push_str(&write_subject(dir, opts, s)?.manifest);
    }
    stance_table::atomic::write_atomic(&dir.join("cohort.csv"), manifest.as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn recorded(contact_ms: usize, fz: &[f64]) -> Recorded {
        Recorded {
            contact_s: contact_ms as f64 * 1e-3,
            times: (0..fz.len()).map(|k| k as f64 * 1e-3).collect(),
            states: vec![],
            grf: fz.iter().map(|z| V3::new(0.0, 0.0, *z)).collect(),
            ground_moment: vec![],
            wrenches: vec![],
            muscle_drawer: vec![],
            activations: vec![],
            excitations: vec![],
        }
    }

    #[test]
    fn a_hop_is_ten_or_more_milliseconds_off_the_plate_after_contact() {
        let dip = |n: usize| {
            let mut f = vec![0.0; 5];
            f.extend(vec![800.0; 20]);
            f.extend(vec![5.0; n]);
            f.extend(vec![800.0; 20]);
            f
        };
        assert!(!leaves_the_plate(&recorded(5, &dip(9))), "9 ms below 20 N");
        assert!(leaves_the_plate(&recorded(5, &dip(10))), "10 ms below 20 N");
        // The flight before contact does not count; a contact index past the
        // recording is no hop.
        assert!(!leaves_the_plate(&recorded(5, &dip(0))));
        assert!(!leaves_the_plate(&recorded(500, &dip(30))));
        // Within a window: a dip after it does not count.
        assert!(leaves_the_plate_within(&recorded(5, &dip(10)), 0.03));
        assert!(!leaves_the_plate_within(&recorded(5, &dip(10)), 0.015));
    }

    #[test]
    fn a_softer_take_scales_the_controller_and_the_extensors() {
        let subject = &draw_subjects(Kind::DropLanding, 1, 3)[0];
        let base = trial_params(Kind::DropLanding, subject, &mut SplitMix64::new(9));
        let mut first = base.clone();
        soften(&mut first, 0);
        assert_eq!(format!("{first:?}"), format!("{base:?}"), "take 0 is the landing as drawn");
        let mut third = base.clone();
        soften(&mut third, 2);
        let s = 0.85f64.powi(2);
        let (c0, c2) = (base.control.as_ref().unwrap(), third.control.as_ref().unwrap());
        assert!((c2.stiffness_nm_per_rad.unwrap() - s * c0.stiffness_nm_per_rad.unwrap()).abs() < 1e-9);
        assert!((c2.damping_nms_per_rad.unwrap() - s * c0.damping_nms_per_rad.unwrap()).abs() < 1e-9);
        assert!((c2.time_to_target_s.unwrap() - c0.time_to_target_s.unwrap() / s).abs() < 1e-12);
        for g in EXTENSORS {
            let (a, b) = (base.stimulation[g], third.stimulation[g]);
            assert!((0..5).all(|k| (b[k] - s * a[k]).abs() < 1e-12), "{g}");
        }
        assert_eq!(third.stimulation["hamstrings"], base.stimulation["hamstrings"], "flexors unchanged");
    }

    #[test]
    fn library_options_are_checked() {
        let mut o = SynthOptions::new(Kind::DropLanding, 1, 1, 1);
        o.marker_rate_hz = 300.0;
        assert!(check_options(&o).unwrap_err().to_string().contains("300 Hz"));
        o.marker_rate_hz = 4000.0;
        assert!(check_options(&o).is_err());
        o.marker_rate_hz = 250.0;
        o.plate_type = 3;
        assert!(check_options(&o).unwrap_err().to_string().contains("plate type 3"));
        o.plate_type = 4;
        check_options(&o).unwrap();
        assert_eq!(options_differing_from_defaults(&o), " --plate-type 4 --marker-rate-hz 250");
    }
}
