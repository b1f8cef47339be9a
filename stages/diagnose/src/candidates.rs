//! The library of candidate physics: each a nested extension of the base
//! model whose **null** (its parameters at the base's own values) is the
//! base exactly, bit for bit (`tests/candidates.rs` asserts it), with named
//! parameters, units and bounds, marked `physics` (the simulation changes)
//! or `measurement` (the recordings' processing: the simulation is the
//! base's, what it is compared with moves).
//!
//! Built:
//!
//! | name | kind | parameters (bounds) | the null |
//! |---|---|---|---|
//! | `wobbling_masses` | physics | share of the pelvis's and thigh's mass 0–0.95, natural frequency 5–40 Hz, damping rate 5–120 s⁻¹ | the base's (0.9, 15 Hz, 30 s⁻¹ — McLean et al. 2008's; share 0 for a rigid base) |
//! | `foot_friction` | physics | Coulomb coefficient μ 0.1–2 | the base's (0.8) |
//! | `sole_compliance` | physics | contact stiffness 10⁴–10⁶ N/m^1.5 (log scale), Hunt–Crossley damping 0.1–5 s/m | the base's (10⁵, 1) |
//! | `heel_pad` | physics | the heel's 21 elements' (within 6 cm of the sole's back edge) own stiffness 10³–10⁶ N/m^1.5 (log scale) and damping 0.1–5 s/m | the sole's (10⁵, 1) |
//! | `joint_damping` | physics | viscous damping at the leg's six hinges 0–10 N m s/rad | 0 |
//! | `segment_inertia` | physics | the thigh's, shank's and foot's masses and inertias × 0.8–1.2 (the rest of the body keeps the total), the thigh's and shank's centres of mass moved −0.04…+0.04 of their length distally | 1, 0 (de Leva's) |
//! | `end_range_stiffness` | physics | the joint-range limits' stiffness 1–100 N m/deg (log scale) | the base's (10) |
//! | `sync_offset` | measurement | the force plate's clock behind the markers' −10…+10 ms | 0 |
//!
//! `sync_offset` δ: the recorded force at t is the force the body felt at
//! t − δ, so the extended model's ground-reaction channels are the
//! simulation's at t − δ (linearly interpolated between its 1 ms samples,
//! held at its first and last), its angles unchanged. The simulation's
//! initial conditions stay the recordings' at heel strike.
//!
//! **Not built yet** ([`NOT_BUILT`]): the diagnosis issue's other
//! candidates; the JSON lists them with the reason.

use stance_sim::scenario::{Params, Physics};

/// Which side of the comparison a candidate changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Physics,
    Measurement,
}

impl Side {
    pub fn name(self) -> &'static str {
        match self {
            Side::Physics => "physics",
            Side::Measurement => "measurement",
        }
    }
}

/// A candidate's parameter: its name (the `physics` field it sets, or the
/// measurement's), unit and bounds; fitted on a log scale where `log`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameter {
    pub name: &'static str,
    pub unit: &'static str,
    pub lower: f64,
    pub upper: f64,
    pub log: bool,
}

impl Parameter {
    /// The value at u ∈ [0, 1] of the (log) range.
    pub fn from_unit(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if self.log {
            (self.lower.ln() + u * (self.upper.ln() - self.lower.ln())).exp()
        } else {
            self.lower + u * (self.upper - self.lower)
        }
    }

    /// Where a value lies in the (log) range, in [0, 1].
    pub fn to_unit(&self, v: f64) -> f64 {
        let u = if self.log {
            (v.ln() - self.lower.ln()) / (self.upper.ln() - self.lower.ln())
        } else {
            (v - self.lower) / (self.upper - self.lower)
        };
        u.clamp(0.0, 1.0)
    }
}

/// A candidate extension of the base.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    pub name: &'static str,
    pub side: Side,
    /// One line: what physics (or measurement error) it stands for.
    pub about: &'static str,
    pub parameters: Vec<Parameter>,
}

/// The candidates of the diagnosis issue not built yet, with the reason.
pub const NOT_BUILT: [(&str, &str); 6] = [
    ("mtp_joint", "needs a toe segment and joint in the model; not built yet"),
    ("plate_offset", "needs the centre of pressure as a channel; not built yet"),
    ("electromechanical_delay", "testable only where EMG is recorded; EMG channels are not built yet"),
    ("tendon_compliance", "not built yet"),
    ("knee_frontal_dof", "needs a knee ab/adduction degree of freedom in the model; not built yet"),
    ("soft_tissue_artefact", "needs marker channels; not built yet"),
];

fn p(name: &'static str, unit: &'static str, lower: f64, upper: f64, log: bool) -> Parameter {
    Parameter { name, unit, lower, upper, log }
}

/// Every built candidate, in the library's order.
pub fn library() -> Vec<Candidate> {
    vec![
        Candidate {
            name: "wobbling_masses",
            side: Side::Physics,
            about: "soft-tissue masses on the pelvis and thigh on spring-dampers (their share of the segments' mass, frequency, damping)",
            parameters: vec![
                p("wobble_share", "1", 0.0, 0.95, false),
                p("wobble_frequency_hz", "Hz", 5.0, 40.0, false),
                p("wobble_damping_per_s", "1/s", 5.0, 120.0, false),
            ],
        },
        Candidate {
            name: "foot_friction",
            side: Side::Physics,
            about: "the foot-ground Coulomb friction coefficient",
            parameters: vec![p("foot_friction", "1", 0.1, 2.0, false)],
        },
        Candidate {
            name: "sole_compliance",
            side: Side::Physics,
            about: "the shoe sole's contact stiffness and damping",
            parameters: vec![
                p("contact_stiffness_n_per_m15", "N/m^1.5", 1e4, 1e6, true),
                p("contact_damping_s_per_m", "s/m", 0.1, 5.0, false),
            ],
        },
        Candidate {
            name: "heel_pad",
            side: Side::Physics,
            about: "a compliant layer under the heel: the heel's contact elements with a stiffness and damping of their own",
            parameters: vec![
                p("heel_pad_stiffness_n_per_m15", "N/m^1.5", 1e3, 1e6, true),
                p("heel_pad_damping_s_per_m", "s/m", 0.1, 5.0, false),
            ],
        },
        Candidate {
            name: "joint_damping",
            side: Side::Physics,
            about: "viscous damping at the hip, knee, ankle and subtalar joints",
            parameters: vec![p("joint_damping_nms_per_rad", "N m s/rad", 0.0, 10.0, false)],
        },
        Candidate {
            name: "segment_inertia",
            side: Side::Physics,
            about: "the leg's segment masses, inertias and centres of mass within their anthropometric uncertainty",
            parameters: vec![p("leg_mass_scale", "1", 0.8, 1.2, false), p("leg_com_shift", "1", -0.04, 0.04, false)],
        },
        Candidate {
            name: "end_range_stiffness",
            side: Side::Physics,
            about: "the stiffness that stops each joint at the end of its range of motion (ligaments and capsule)",
            parameters: vec![p("end_range_stiffness_nm_per_deg", "N m/deg", 1.0, 100.0, true)],
        },
        Candidate {
            name: "sync_offset",
            side: Side::Measurement,
            about: "the force plate's clock shifted against the markers' (positive: the forces recorded late)",
            parameters: vec![p("sync_offset_ms", "ms", -10.0, 10.0, false)],
        },
    ]
}

/// The candidates `spec` names: `all`, `none`, or a comma-separated list.
pub fn select(spec: &str) -> Result<Vec<Candidate>, String> {
    let all = library();
    match spec.trim() {
        "all" => return Ok(all),
        "none" | "" => return Ok(Vec::new()),
        _ => {}
    }
    let mut out = Vec::new();
    for name in spec.split(',').map(str::trim) {
        if let Some(c) = all.iter().find(|c| c.name == name) {
            if !out.iter().any(|o: &Candidate| o.name == name) {
                out.push(c.clone());
            }
        } else if let Some((_, why)) = NOT_BUILT.iter().find(|(n, _)| *n == name) {
            return Err(format!("--candidates: `{name}` {why}"));
        } else {
            let names: Vec<&str> = all.iter().map(|c| c.name).collect();
            return Err(format!("--candidates: no candidate `{name}`: expected all, none or some of {}", names.join(", ")));
        }
    }
    Ok(out)
}

/// Whether the base has wobbling masses switched on.
fn wobbling(base: &Params) -> bool {
    base.subject.as_ref().and_then(|s| s.wobbling_masses).unwrap_or(true)
}

impl Candidate {
    /// The parameters' values at which the extension is the base.
    pub fn null(&self, base: &Params) -> Vec<f64> {
        let ph = base.physics.clone().unwrap_or_default();
        let c = stance_body::contact::ContactParameters::default();
        let value = |name: &str| -> f64 {
            match name {
                "wobble_share" => {
                    if wobbling(base) {
                        ph.wobble_share.unwrap_or(stance_sim::subject::WOBBLE_SHARE)
                    } else {
                        0.0
                    }
                }
                "wobble_frequency_hz" => ph.wobble_frequency_hz.unwrap_or(stance_sim::subject::WOBBLE_FREQUENCY_HZ),
                "wobble_damping_per_s" => ph.wobble_damping_per_s.unwrap_or(stance_sim::subject::WOBBLE_DAMPING_PER_S),
                "foot_friction" => ph.foot_friction.unwrap_or(c.friction),
                "contact_stiffness_n_per_m15" => ph.contact_stiffness_n_per_m15.unwrap_or(c.stiffness),
                "contact_damping_s_per_m" => ph.contact_damping_s_per_m.unwrap_or(c.damping),
                "joint_damping_nms_per_rad" => ph.joint_damping_nms_per_rad.unwrap_or(0.0),
                "heel_pad_stiffness_n_per_m15" => {
                    ph.heel_pad_stiffness_n_per_m15.unwrap_or(ph.contact_stiffness_n_per_m15.unwrap_or(c.stiffness))
                }
                "heel_pad_damping_s_per_m" => ph.heel_pad_damping_s_per_m.unwrap_or(ph.contact_damping_s_per_m.unwrap_or(c.damping)),
                "leg_mass_scale" => ph.leg_mass_scale.unwrap_or(1.0),
                "leg_com_shift" => ph.leg_com_shift.unwrap_or(0.0),
                "end_range_stiffness_nm_per_deg" => ph.end_range_stiffness_nm_per_deg.unwrap_or(stance_sim::limits::STIFFNESS_NM_PER_DEG),
                "sync_offset_ms" => 0.0,
                other => unreachable!("parameter {other} has no null"),
            }
        };
        self.parameters.iter().map(|q| value(q.name)).collect()
    }

    /// The base extended with the candidate at `values` (a measurement
    /// candidate leaves the model as it is).
    pub fn apply(&self, base: &Params, values: &[f64]) -> Params {
        let mut p = base.clone();
        if self.side == Side::Measurement {
            return p;
        }
        let mut ph: Physics = p.physics.take().unwrap_or_default();
        for (q, &v) in self.parameters.iter().zip(values) {
            let slot = ph.slot_mut(q.name).unwrap_or_else(|| unreachable!("physics parameter {}", q.name));
            *slot = Some(v);
        }
        if self.name == "wobbling_masses"
            && let Some(s) = p.subject.as_mut()
        {
            // A rigid base gains wobbling masses (share 0: still none).
            s.wobbling_masses = Some(true);
        }
        p.physics = Some(ph);
        p
    }

    /// The extended model's view of simulated curves (sample i, the 12
    /// variables): a measurement candidate's correction; physics
    /// candidates leave them alone.
    pub fn adjust(&self, values: &[f64], curves: &mut [[f64; 12]]) {
        if self.name != "sync_offset" {
            return;
        }
        let delta = values[0];
        if delta == 0.0 || curves.is_empty() {
            return;
        }
        let original: Vec<[f64; 12]> = curves.to_vec();
        let last = (original.len() - 1) as f64;
        for (i, row) in curves.iter_mut().enumerate() {
            // The simulation at t − δ (samples of 1 ms).
            let x = (i as f64 - delta).clamp(0.0, last);
            let (k, f) = (x.floor() as usize, x - x.floor());
            let next = (k + 1).min(original.len() - 1);
            for j in 9..12 {
                row[j] = original[k][j] * (1.0 - f) + original[next][j] * f;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_map_to_the_unit_range_and_back() {
        for c in library() {
            for q in &c.parameters {
                for u in [0.0, 0.3, 1.0] {
                    let v = q.from_unit(u);
                    assert!((q.to_unit(v) - u).abs() < 1e-12, "{} {u}", q.name);
                    let tol = 1e-12 * q.lower.abs().max(q.upper.abs()).max(1.0);
                    assert!(v >= q.lower - tol && v <= q.upper + tol, "{} {u}: {v}", q.name);
                }
            }
        }
    }

    #[test]
    fn the_sync_offset_shifts_the_forces_only() {
        let mut c: Vec<[f64; 12]> = (0..10).map(|i| std::array::from_fn(|j| if j >= 9 { i as f64 * 10.0 } else { i as f64 })).collect();
        let orig = c.clone();
        let sync = library().into_iter().find(|c| c.name == "sync_offset").unwrap();
        sync.adjust(&[0.0], &mut c);
        assert_eq!(c, orig);
        sync.adjust(&[2.5], &mut c);
        assert_eq!(c[5][11], 25.0);
        assert_eq!(c[5][3], 5.0);
        assert_eq!(c[1][9], 0.0);
        assert_eq!(c[9][10], 65.0);
    }

    #[test]
    fn selection_names_what_is_missing() {
        assert_eq!(select("all").unwrap().len(), library().len());
        assert!(select("none").unwrap().is_empty());
        assert_eq!(
            select("sync_offset, foot_friction").unwrap().iter().map(|c| c.name).collect::<Vec<_>>(),
            ["sync_offset", "foot_friction"]
        );
        assert!(select("mtp_joint").unwrap_err().contains("not built yet"));
        assert!(select("gravity").unwrap_err().contains("no candidate `gravity`"));
    }
}
