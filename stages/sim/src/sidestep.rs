//! A typical sidestep on the engine, found by simulated annealing
//! ([`crate::anneal`]) rather than written by hand.
//!
//! McLean et al. 2008 fits each subject's stimulation to that subject's recorded
//! sidesteps. For synthetic cohorts there is no recording, so we fit a
//! **strategy** — contact posture, a two-phase tracking reference
//! ([`crate::control`]: weight acceptance, then push-off), its stiffness and
//! timing, and three stimulation levels — to what published sidesteps at
//! 4.5–5.5 m/s have in common, expressed as ranges ([`TARGETS`]):
//!
//! | feature | range | why |
//! |---|---|---|
//! | stance | the foot on the ground 0–200 ms | McLean et al. 2008's stance phase |
//! | peak vertical GRF | 2.0–3.5 BW | sidestep impact peaks at these speeds |
//! | least vertical GRF, 30–150 ms | ≥ 1.0 BW | the leg carries the body through mid-stance |
//! | COM deflection at 200 ms | ≥ 12° | a stance's share of a 35–55° cut (below) |
//! | horizontal speed at 200 ms | 3.5–5.0 m/s | braking, no launch |
//! | vertical COM velocity at 200 ms | ≥ −0.3 m/s | the body is not falling at push-off |
//! | COM drop | ≤ 0.12 m | a loaded, not a collapsing, leg |
//! | peak knee flexion | 40–65° | sidestep weight acceptance |
//! | pelvis angles | within ±25° | an upright trunk |
//! | peak external knee valgus moment | men 26–102, women 51–120 N m | McLean et al. 2008 Table 2: 64.0 ± 18.8, 85.3 ± 17.2 (± 2 SD) |
//! | peak external knee varus moment | men ≤ 66, women ≤ 80 N m | McLean et al. 2008: 33.4 ± 16.3, 28.9 ± 25.3 (+ 2 SD) |
//! | peak external knee flexion moment | men 140–442, women 77–362 N m | McLean et al. 2008: 291.2 ± 75.5, 219.3 ± 71.4 (± 2 SD) |
//!
//! The stance, the deflection, the speed, the vertical velocity and the COM
//! drop are the **task** ([`TASK`]): a trial of a synthetic cohort is
//! repeated when it fails them (the foot leaving the ground, no cut, a
//! fall), as a lab repeats a failed trial; the forces, the pelvis and the
//! knee loads are outcomes, never grounds to repeat a trial (that would
//! select the data on the effect).
//!
//! A strategy's penalty is Σ ((distance outside the range) / scale)², zero
//! inside every range; the tuner minimises it within ranges narrowed by one
//! scale, plus the plain penalty at the ends of the approach speeds and
//! with the contact posture 2° off ([`robust_cost`]), so that a fitted
//! strategy stays typical when a trial varies. **The cut angle.** McLean et al. 2008's 35–55° is the direction of the path
//! after the cut; a single stance at 5 m/s turns the centre of mass by
//! less (the lateral impulse needed grows with speed: Jindrich et al. 2006
//! measured 18° over a 0.22 s sidestep stance at 2.6 m/s), and the
//! following steps complete the turn. The deflection reached is reported.
//!
//! The fitted strategies of McLean et al. 2008's mean man (81.9 kg, 1.847 m) and
//! mean woman (76.1 kg, 1.760 m) are committed as
//! `data/scenarios/sidestep_typical_{male,female}.toml`, written by
//! `stance-sim tune-sidestep` (each file's header holds the command and the
//! features it reached). [`Strategy::params`] puts it on another subject,
//! scaling the controller's stiffness and damping by mass × height
//! (torques scale with body weight × lever length).

use std::collections::BTreeMap;

use crate::anneal::{self, Settings};
use crate::leg::joints;
use crate::scenario::{ControlSpec, Kind, Params, PostureSpec, ScenarioError, SubjectSpec, knee_loads, pelvis_angles_deg, prepare};
use stance_body::algorithms::{Data, centre_of_mass, forward_kinematics};

/// One strategy parameter: name, bounds, meaning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameter {
    pub name: &'static str,
    pub lower: f64,
    pub upper: f64,
    pub doc: &'static str,
}

const fn p(name: &'static str, lower: f64, upper: f64, doc: &'static str) -> Parameter {
    Parameter { name, lower, upper, doc }
}

/// The strategy's parameters, in order, with the search box.
pub const PARAMETERS: [Parameter; 22] = [
    p("hip_flexion_deg", 20.0, 50.0, "hip flexion at heel strike"),
    p("hip_adduction_deg", -35.0, -5.0, "hip adduction at heel strike (negative: abducted, the foot placed out to the side)"),
    p("hip_rotation_deg", -20.0, 20.0, "hip internal rotation at heel strike"),
    p("knee_flexion_deg", 10.0, 35.0, "knee flexion at heel strike"),
    p("ankle_dorsiflexion_deg", -15.0, 20.0, "ankle dorsiflexion at heel strike"),
    p("accept_hip_flexion_deg", 10.0, 50.0, "weight acceptance target: hip flexion"),
    p("accept_hip_adduction_deg", -35.0, 0.0, "weight acceptance target: hip adduction"),
    p("accept_knee_flexion_deg", 30.0, 70.0, "weight acceptance target: knee flexion"),
    p("accept_ankle_dorsiflexion_deg", -5.0, 30.0, "weight acceptance target: ankle dorsiflexion"),
    p("accept_time_s", 0.05, 0.15, "time of the weight acceptance target after heel strike"),
    p("push_hip_flexion_deg", -20.0, 25.0, "push-off target: hip flexion"),
    p("push_hip_adduction_deg", -35.0, 0.0, "push-off target: hip adduction"),
    p("push_knee_flexion_deg", 5.0, 45.0, "push-off target: knee flexion"),
    p("push_ankle_dorsiflexion_deg", -30.0, 10.0, "push-off target: ankle dorsiflexion"),
    p("push_duration_s", 0.06, 0.2, "from the weight acceptance target to the push-off target"),
    p("stiffness_nm_per_rad", 300.0, 2500.0, "tracking stiffness K (sagittal hip and knee)"),
    p("damping_s", 0.01, 0.06, "tracking damping as D / K"),
    p("ankle_relative_stiffness", 0.2, 1.0, "ankle and subtalar K and D relative to the others"),
    p("frontal_relative_stiffness", 0.2, 1.5, "hip adduction, rotation and subtalar K and D relative to the sagittal"),
    p("extensor_stimulation", 0.05, 0.6, "vasti, gluteus maximus, soleus and gastrocnemius level e: nodes 0.7e, e, e, 0.8e, 0.6e"),
    p("flexor_stimulation", 0.05, 0.5, "hamstrings and biceps femoris short head level f: nodes f, f, 0.8f, 0.6f, 0.5f"),
    p("abductor_stimulation", 0.05, 0.6, "gluteus medius, all five nodes"),
];

/// A feature's target range: zero cost inside, ((distance) / scale)² out.
/// An infinite end is no bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    pub name: &'static str,
    pub lower: f64,
    pub upper: f64,
    pub scale: f64,
}

const INF: f64 = f64::INFINITY;

/// The ranges of the module doc for men, in [`Features::values`] order
/// ([`targets`] gives a subject's).
pub const TARGETS: [Target; 12] = [
    Target { name: "contact_fraction", lower: 1.0, upper: INF, scale: 0.02 },
    Target { name: "peak_vertical_grf_bw", lower: 2.0, upper: 3.5, scale: 0.25 },
    Target { name: "least_midstance_vertical_grf_bw", lower: 1.0, upper: INF, scale: 0.1 },
    Target { name: "deflection_deg", lower: 12.0, upper: INF, scale: 2.0 },
    Target { name: "speed_end_m_s", lower: 3.5, upper: 5.0, scale: 0.2 },
    Target { name: "vertical_velocity_end_m_s", lower: -0.3, upper: INF, scale: 0.1 },
    Target { name: "com_drop_m", lower: -INF, upper: 0.12, scale: 0.02 },
    Target { name: "peak_knee_flexion_deg", lower: 40.0, upper: 65.0, scale: 3.0 },
    Target { name: "max_pelvis_angle_deg", lower: -INF, upper: 25.0, scale: 3.0 },
    Target { name: "peak_valgus_moment_nm", lower: 26.4, upper: 101.6, scale: 5.0 },
    Target { name: "peak_varus_moment_nm", lower: -INF, upper: 66.0, scale: 5.0 },
    Target { name: "peak_flexion_moment_nm", lower: 140.2, upper: 442.2, scale: 15.0 },
];

/// The contact-posture parameters that a trial (and [`VARIATIONS`]) vary.
pub const CONTACT_POSTURE: [&str; 5] =
    ["hip_flexion_deg", "hip_adduction_deg", "hip_rotation_deg", "knee_flexion_deg", "ankle_dorsiflexion_deg"];

/// The task's features (see the module doc), by name.
pub const TASK: [&str; 5] = ["contact_fraction", "deflection_deg", "speed_end_m_s", "vertical_velocity_end_m_s", "com_drop_m"];

/// The ranges for a subject of this sex ("M" or "F"): McLean et al. 2008 gives the
/// knee loads of men and women apart.
pub fn targets(sex: &str) -> [Target; 12] {
    let mut t = TARGETS;
    if matches!(sex, "F" | "f" | "female") {
        for x in t.iter_mut() {
            (x.lower, x.upper) = match x.name {
                "peak_valgus_moment_nm" => (50.9, 119.7),
                "peak_varus_moment_nm" => (-INF, 79.5),
                "peak_flexion_moment_nm" => (76.5, 362.1),
                _ => (x.lower, x.upper),
            };
        }
    }
    t
}

impl Target {
    /// "a–b", "≥ a" or "≤ b".
    pub fn range(&self) -> String {
        match (self.lower.is_finite(), self.upper.is_finite()) {
            (true, true) => format!("{}–{}", self.lower, self.upper),
            (true, false) => format!("≥ {}", self.lower),
            _ => format!("≤ {}", self.upper),
        }
    }
}

/// What a simulated sidestep did over 0–200 ms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Features {
    /// Share of 5–200 ms with vertical GRF ≥ 20 N.
    pub contact_fraction: f64,
    pub peak_vertical_grf_bw: f64,
    /// The least vertical GRF between 30 and 150 ms (BW).
    pub least_midstance_vertical_grf_bw: f64,
    /// The horizontal COM velocity's turn from its direction at contact
    /// towards the left (the cut off the right foot), degrees.
    pub deflection_deg: f64,
    pub speed_end_m_s: f64,
    pub vertical_velocity_end_m_s: f64,
    /// The COM's largest fall below its height at contact (m).
    pub com_drop_m: f64,
    pub peak_knee_flexion_deg: f64,
    /// The largest pelvis somersault, tilt or twist magnitude.
    pub max_pelvis_angle_deg: f64,
    /// Peak external knee valgus, varus and flexion moments (N m, ≥ 0;
    /// [`crate::scenario::knee_loads`]' signs).
    pub peak_valgus_moment_nm: f64,
    pub peak_varus_moment_nm: f64,
    pub peak_flexion_moment_nm: f64,
}

impl Features {
    pub fn values(&self) -> [f64; 12] {
        [
            self.contact_fraction,
            self.peak_vertical_grf_bw,
            self.least_midstance_vertical_grf_bw,
            self.deflection_deg,
            self.speed_end_m_s,
            self.vertical_velocity_end_m_s,
            self.com_drop_m,
            self.peak_knee_flexion_deg,
            self.max_pelvis_angle_deg,
            self.peak_valgus_moment_nm,
            self.peak_varus_moment_nm,
            self.peak_flexion_moment_nm,
        ]
    }

    /// The cost against these targets: zero when every feature is in its range.
    pub fn penalty(&self, targets: &[Target; 12]) -> f64 {
        self.penalty_within(targets, 0.0)
    }

    /// The cost against ranges narrowed by `margin` scales at each finite
    /// end, except the contact requirement (the tuner's: a strategy inside
    /// the narrowed ranges keeps its features in range when a subject's or
    /// a trial's variation moves them a little).
    pub fn penalty_within(&self, targets: &[Target; 12], margin: f64) -> f64 {
        self.values()
            .iter()
            .zip(targets)
            .map(|(v, t)| {
                let m = if t.name == "contact_fraction" { 0.0 } else { margin * t.scale };
                let (lo, hi) = (t.lower + m, t.upper - m);
                outside(*v, lo, hi, t.scale)
            })
            .sum()
    }

    /// The features outside their ranges, as text ("" when none).
    pub fn misses(&self, targets: &[Target; 12]) -> String {
        self.misses_of(targets, |_| true)
    }

    /// The penalty of the [`TASK`] features alone (plain ranges).
    pub fn task_penalty(&self) -> f64 {
        self.values()
            .iter()
            .zip(&TARGETS)
            .filter(|(_, t)| TASK.contains(&t.name))
            .map(|(v, t)| outside(*v, t.lower, t.upper, t.scale))
            .sum()
    }

    /// The [`TASK`] features outside their ranges ("" when the task was done).
    pub fn task_misses(&self) -> String {
        self.misses_of(&TARGETS, |t| TASK.contains(&t.name))
    }

    fn misses_of(&self, targets: &[Target; 12], which: impl Fn(&Target) -> bool) -> String {
        self.values()
            .iter()
            .zip(targets)
            .filter(|(v, t)| which(t) && outside(**v, t.lower, t.upper, 1.0) > 0.0)
            .map(|(v, t)| format!("{} {v:.3} (range {})", t.name, t.range()))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// ((distance outside [lo, hi]) / scale)²; +∞ for a value that is not a
/// number (a feature that could not be measured is no typical sidestep).
fn outside(v: f64, lo: f64, hi: f64, scale: f64) -> f64 {
    if v.is_nan() {
        return f64::INFINITY;
    }
    let out = if v < lo {
        lo - v
    } else if v > hi {
        v - hi
    } else {
        0.0
    };
    (out / scale).powi(2)
}

/// A sidestep strategy: values in [`PARAMETERS`] order, for the reference
/// subject it was fitted on.
#[derive(Debug, Clone, PartialEq)]
pub struct Strategy {
    pub values: Vec<f64>,
    pub reference_mass_kg: f64,
    pub reference_height_m: f64,
}

const TYPICAL_MALE: &str = include_str!("../../../data/scenarios/sidestep_typical_male.toml");
const TYPICAL_FEMALE: &str = include_str!("../../../data/scenarios/sidestep_typical_female.toml");

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct StrategyFile {
    reference_mass_kg: f64,
    reference_height_m: f64,
    strategy: BTreeMap<String, f64>,
}

fn err(m: impl Into<String>) -> ScenarioError {
    ScenarioError::Params(m.into())
}

impl Strategy {
    /// The committed typical sidestep of McLean et al. 2008's mean man
    /// (`data/scenarios/sidestep_typical_male.toml`).
    pub fn typical() -> Strategy {
        Strategy::typical_for("M")
    }

    /// The committed typical sidestep of McLean et al. 2008's mean man or woman
    /// (`data/scenarios/sidestep_typical_{male,female}.toml`; the women's is
    /// fitted to the women's knee-load ranges from the men's).
    pub fn typical_for(sex: &str) -> Strategy {
        if matches!(sex, "F" | "f" | "female") {
            Strategy::parse(TYPICAL_FEMALE, "data/scenarios/sidestep_typical_female.toml").expect("the committed strategy is valid")
        } else {
            Strategy::parse(TYPICAL_MALE, "data/scenarios/sidestep_typical_male.toml").expect("the committed strategy is valid")
        }
    }

    /// The middle of the search box (the tuner's default start).
    pub fn centre() -> Strategy {
        Strategy {
            values: PARAMETERS.iter().map(|p| 0.5 * (p.lower + p.upper)).collect(),
            reference_mass_kg: 81.9,
            reference_height_m: 1.847,
        }
    }

    pub fn parse(text: &str, source: &str) -> Result<Strategy, ScenarioError> {
        let f: StrategyFile = toml::from_str(text).map_err(|e| err(format!("{source}: {e}")))?;
        if !(f.reference_mass_kg > 20.0 && f.reference_mass_kg < 200.0 && f.reference_height_m > 1.0 && f.reference_height_m < 2.5) {
            return Err(err(format!(
                "{source}: reference subject {} kg, {} m: expected 20–200 kg and 1–2.5 m",
                f.reference_mass_kg, f.reference_height_m
            )));
        }
        if let Some(k) = f.strategy.keys().find(|k| !PARAMETERS.iter().any(|p| p.name == k.as_str())) {
            return Err(err(format!("{source}: strategy.{k}: not a sidestep parameter")));
        }
        let values = PARAMETERS
            .iter()
            .map(|p| match f.strategy.get(p.name) {
                Some(v) if (p.lower..=p.upper).contains(v) => Ok(*v),
                Some(v) => Err(err(format!("{source}: strategy.{} = {v}: expected {}–{}", p.name, p.lower, p.upper))),
                None => Err(err(format!("{source}: strategy.{} is missing", p.name))),
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Strategy { values, reference_mass_kg: f.reference_mass_kg, reference_height_m: f.reference_height_m })
    }

    /// TOML with a comment header (each line prefixed by `# `).
    pub fn to_toml(&self, header: &str) -> String {
        let mut s: String = header.lines().map(|l| format!("# {l}\n")).collect();
        s += &format!("reference_mass_kg = {}\nreference_height_m = {}\n\n[strategy]\n", self.reference_mass_kg, self.reference_height_m);
        for (p, v) in PARAMETERS.iter().zip(&self.values) {
            s += &format!("{} = {v:?}  # {}\n", p.name, p.doc);
        }
        s
    }

    /// The same strategy with `subject` as its reference: the stiffness
    /// rescaled by mass × height (kept in its box).
    pub fn on(&self, subject: &SubjectSpec) -> Strategy {
        let size = (subject.mass_kg * subject.height_m) / (self.reference_mass_kg * self.reference_height_m);
        let mut st = Strategy { values: self.values.clone(), reference_mass_kg: subject.mass_kg, reference_height_m: subject.height_m };
        let k = PARAMETERS.iter().position(|p| p.name == "stiffness_nm_per_rad").expect("a parameter");
        st.values[k] = (st.values[k] * size).clamp(PARAMETERS[k].lower, PARAMETERS[k].upper);
        st
    }

    pub fn get(&self, name: &str) -> f64 {
        self.values[PARAMETERS.iter().position(|p| p.name == name).unwrap_or_else(|| panic!("sidestep parameter {name}"))]
    }

    /// The scenario parameters of this strategy on a subject approaching at
    /// `speed_m_s` (0–200 ms, 0.5 ms steps).
    pub fn params(&self, subject: SubjectSpec, speed_m_s: f64) -> Params {
        let g = |n: &str| self.get(n);
        let size = (subject.mass_kg * subject.height_m) / (self.reference_mass_kg * self.reference_height_m);
        let k = g("stiffness_nm_per_rad") * size;
        let (e, f, a) = (g("extensor_stimulation"), g("flexor_stimulation"), g("abductor_stimulation"));
        let mut stimulation = BTreeMap::new();
        for group in ["vasti", "gluteus_maximus", "soleus", "gastrocnemius"] {
            stimulation.insert(group.to_string(), [0.7 * e, e, e, 0.8 * e, 0.6 * e]);
        }
        for group in ["hamstrings", "biceps_femoris_short"] {
            stimulation.insert(group.to_string(), [f, f, 0.8 * f, 0.6 * f, 0.5 * f]);
        }
        stimulation.insert("gluteus_medius".to_string(), [a; 5]);
        let posture = |prefix: &str| PostureSpec {
            hip_flexion_deg: Some(g(&format!("{prefix}hip_flexion_deg"))),
            hip_adduction_deg: Some(g(&format!("{prefix}hip_adduction_deg"))),
            hip_rotation_deg: None,
            knee_flexion_deg: Some(g(&format!("{prefix}knee_flexion_deg"))),
            ankle_dorsiflexion_deg: Some(g(&format!("{prefix}ankle_dorsiflexion_deg"))),
            subtalar_inversion_deg: None,
        };
        let accept = posture("accept_");
        let mut contact = posture("");
        contact.hip_rotation_deg = Some(g("hip_rotation_deg"));
        Params {
            scenario: Kind::Sidestep,
            subject: Some(subject),
            trial: None,
            drop_height_m: None,
            speed_m_s: Some(speed_m_s),
            posture: contact,
            velocity: Default::default(),
            pelvis: Default::default(),
            stimulation,
            default_stimulation: Some(0.15),
            duration_s: Some(0.2),
            step_s: Some(5e-4),
            integrator: None,
            tolerance: None,
            joint_limits: None,
            variability: None,
            physics: None,
            control: Some(ControlSpec {
                hip_flexion_deg: accept.hip_flexion_deg,
                hip_adduction_deg: accept.hip_adduction_deg,
                hip_rotation_deg: None,
                knee_flexion_deg: accept.knee_flexion_deg,
                ankle_dorsiflexion_deg: accept.ankle_dorsiflexion_deg,
                subtalar_inversion_deg: None,
                time_to_target_s: Some(g("accept_time_s")),
                stiffness_nm_per_rad: Some(k),
                damping_nms_per_rad: Some(k * g("damping_s")),
                ankle_relative_stiffness: Some(g("ankle_relative_stiffness")),
                frontal_relative_stiffness: Some(g("frontal_relative_stiffness")),
                then: Some(posture("push_")),
                then_time_s: Some(g("accept_time_s") + g("push_duration_s")),
            }),
        }
    }
}

/// Simulate a sidestep and measure its [`Features`] over 0–200 ms (the
/// parameters' duration, at least 200 ms).
pub fn assess(params: &Params) -> Result<Features, ScenarioError> {
    let mut prepared = prepare(params)?;
    if prepared.duration_s < 0.2 - 1e-9 {
        return Err(err(format!("duration_s = {}: a sidestep is assessed over 0–200 ms", prepared.duration_s)));
    }
    // Only the stance's 200 ms are assessed.
    prepared.duration_s = 0.2;
    let model = prepared.sim.system.model.clone();
    let (nq, nv) = (model.nq, model.nv);
    let weight = model.total_mass() * 9.81;
    let knee = joints(&model).knee;
    let knee_q = model.joints[knee].idx_q;
    let mut data = Data::new(&model);
    let zero = vec![0.0; nv];
    let (mut x0, mut v0) = (None, None);
    let mut f = Features {
        contact_fraction: 0.0,
        peak_vertical_grf_bw: 0.0,
        least_midstance_vertical_grf_bw: f64::INFINITY,
        deflection_deg: 0.0,
        speed_end_m_s: 0.0,
        vertical_velocity_end_m_s: 0.0,
        com_drop_m: 0.0,
        peak_knee_flexion_deg: f64::NEG_INFINITY,
        max_pelvis_angle_deg: 0.0,
        peak_valgus_moment_nm: 0.0,
        peak_varus_moment_nm: 0.0,
        peak_flexion_moment_nm: 0.0,
    };
    let (mut in_contact, mut counted) = (0usize, 0usize);
    prepared.simulate(|o| {
        let ms = (o.time_s * 1e3).round() as usize;
        if ms > 200 {
            return;
        }
        let y = o.state;
        forward_kinematics(&model, &mut data, &y[..nq], &y[nq..nq + nv], &zero);
        let (x, v) = centre_of_mass(&model, &data);
        let (x0, v0) = (*x0.get_or_insert(x), *v0.get_or_insert(v));
        let (impulse, _) = o.system.take_impulse();
        if ms > 0 {
            let fz = impulse.z / 1e-3;
            f.peak_vertical_grf_bw = f.peak_vertical_grf_bw.max(fz / weight);
            if (30..=150).contains(&ms) {
                f.least_midstance_vertical_grf_bw = f.least_midstance_vertical_grf_bw.min(fz / weight);
            }
            if ms >= 5 {
                counted += 1;
                in_contact += usize::from(fz >= 20.0);
            }
        }
        f.com_drop_m = f.com_drop_m.max(x0.z - x.z);
        let [_, extension, valgus, _] = knee_loads(&o.system.joint_wrenches(o.time_s, y)[knee]);
        f.peak_valgus_moment_nm = f.peak_valgus_moment_nm.max(valgus);
        f.peak_varus_moment_nm = f.peak_varus_moment_nm.max(-valgus);
        f.peak_flexion_moment_nm = f.peak_flexion_moment_nm.max(-extension);
        f.peak_knee_flexion_deg = f.peak_knee_flexion_deg.max(-y[knee_q].to_degrees());
        f.max_pelvis_angle_deg = pelvis_angles_deg(&y[3..7]).iter().fold(f.max_pelvis_angle_deg, |m, a| m.max(a.abs()));
        if ms == 200 {
            // The signed angle from v0 to v (horizontal), without wrap-around.
            f.deflection_deg = (v0.x * v.y - v0.y * v.x).atan2(v0.x * v.x + v0.y * v.y).to_degrees();
            f.speed_end_m_s = v.x.hypot(v.y);
            f.vertical_velocity_end_m_s = v.z;
        }
    })?;
    f.contact_fraction = in_contact as f64 / counted.max(1) as f64;
    Ok(f)
}

/// The result of [`tune`].
pub struct Tuned {
    pub strategy: Strategy,
    pub features: Features,
    pub outcome: anneal::Outcome,
}

/// The tuner's margin (in target scales; see [`Features::penalty_within`]).
pub const TUNING_MARGIN: f64 = 1.0;

/// The variations a strategy must stay typical under ([`robust_cost`]):
/// the ends of McLean et al. 2008's approach speeds, and the contact posture (hip,
/// knee and ankle angles) 2° either way.
pub const VARIATIONS: [(f64, f64); 4] = [(-0.5, 0.0), (0.5, 0.0), (0.0, 2.0), (0.0, -2.0)];

/// The tuner's cost: the strategy's penalty (the subject's [`targets`])
/// within [`TUNING_MARGIN`] at
/// `speed_m_s` plus its plain penalty under each of [`VARIATIONS`] (speed
/// change, contact-angle change) — zero when it is a typical sidestep with
/// room to spare and stays one when a trial varies. A simulation that
/// fails costs +∞.
pub fn robust_cost(strategy: &Strategy, subject: &SubjectSpec, speed_m_s: f64) -> f64 {
    robust_costs(strategy, subject, speed_m_s).0
}

/// [`robust_cost`] of the [`TASK`] features alone (plain ranges): zero when
/// the strategy does the task at the speed and under each variation.
pub fn robust_task_cost(strategy: &Strategy, subject: &SubjectSpec, speed_m_s: f64) -> f64 {
    robust_costs(strategy, subject, speed_m_s).1
}

/// ([`robust_cost`], [`robust_task_cost`]) from one set of simulations.
pub fn robust_costs(strategy: &Strategy, subject: &SubjectSpec, speed_m_s: f64) -> (f64, f64) {
    let targets = targets(&subject.sex);
    let (mut cost, mut task) = (0.0, 0.0);
    for (k, (dv, da)) in [(0.0, 0.0)].into_iter().chain(VARIATIONS).enumerate() {
        let mut st = strategy.clone();
        for (v, p) in st.values.iter_mut().zip(&PARAMETERS) {
            if CONTACT_POSTURE.contains(&p.name) {
                *v = (*v + da).clamp(p.lower, p.upper);
            }
        }
        let Ok(f) = assess(&st.params(subject.clone(), speed_m_s + dv)) else {
            return (f64::INFINITY, f64::INFINITY);
        };
        // The nominal run within the tuner's margin, the variations plain.
        cost += f.penalty_within(&targets, if k == 0 { TUNING_MARGIN } else { 0.0 });
        task += f.task_penalty();
    }
    (cost, task)
}

/// Fit a strategy on a subject from `start` by simulated annealing
/// (deterministic from `settings.seed`) on [`robust_cost`].
pub fn tune(subject: &SubjectSpec, speed_m_s: f64, start: &Strategy, settings: &Settings) -> Result<Tuned, ScenarioError> {
    // Bad input (sex, mass, …) is reported as itself, not as a cost of +∞.
    prepare(&start.params(subject.clone(), speed_m_s))?;
    // The fit is on this subject's body: the start's stiffness rescaled to
    // it, so that the fitted strategy's reference is the subject.
    let start = start.on(subject);
    let lower: Vec<f64> = PARAMETERS.iter().map(|p| p.lower).collect();
    let upper: Vec<f64> = PARAMETERS.iter().map(|p| p.upper).collect();
    let with =
        |values: &[f64]| Strategy { values: values.to_vec(), reference_mass_kg: subject.mass_kg, reference_height_m: subject.height_m };
    let outcome = anneal::minimise(|values| robust_cost(&with(values), subject, speed_m_s), &start.values, &lower, &upper, settings)
        .map_err(|e| err(format!("tuning the sidestep: {e}")))?;
    let strategy = with(&outcome.best);
    let features = assess(&strategy.params(subject.clone(), speed_m_s))?;
    Ok(Tuned { strategy, features, outcome })
}
