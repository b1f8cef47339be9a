//! The calibration objective, McLean et al. 2008 eq. 1:
//! J(p) = Σ_j Σ_i ((V_ij − V̂_ij) / SD_j)², over the 12 variables j and the
//! 200 samples i (0–199 ms after heel strike at 1 ms), V the targets'
//! ensemble mean, V̂ the simulation's and SD_j the between-trial SD
//! averaged over the samples ([`crate::targets`]).
//!
//! **Like with like.** The simulation's variables are its own coordinates
//! (the state it integrated, in `model_coordinates`' signs: the targets
//! come from the same model's inverse kinematics of the recordings) and
//! the ground's force on its foot in the world, whose axes are the lab's
//! when the pelvis starts at the recording's orientation.
//!
//! **The problem** ([`Problem`]): the subject's model prepared once at the
//! targets' initial conditions, muscle-driven (no tracking controller: the
//! study's model is driven by its muscles alone), integrated over
//! 0–207 ms (the 200 ms from its own Force On and up to 8 before it); each evaluation runs it with a candidate's stimulation — 12
//! groups × 5 nodes at 0, 50, …, 200 ms ([`PARAMETERS`], each in [0, 1])
//! — in a workspace of the caller's, so that evaluations can run on many
//! threads from one prepared model. Each candidate starts from the
//! prepared state with its own initial activations (its first node, as a
//! parameter file of it would), so that the calibrated file reproduces the
//! calibration's J exactly.
//!
//! **One heel strike for both** ([`simulated_curves`]). A recording's time
//! zero is its plate's Force On: the first sample above 10 N, which comes
//! 1–2 ms after the foot touches. A simulation starts with the foot at the
//! plate, its force rising from zero. Its curves are taken from its own
//! Force On by the same rule ([`FORCE_ON_N`] on its vertical ground
//! reaction at 1 ms), so that sample 0 of both is the same event: without
//! it every simulated force lagged the recordings' by that rise (on the
//! benchmark's controls the vertical force 53 N below at 0 ms, the
//! antero-posterior 263 N below at 3 ms, and a `sync_offset` of −2 to −3 ms
//! found where there was none). The simulation runs [`ALIGN_SAMPLES`] ms
//! longer for it; one whose force never reaches the threshold within them
//! is taken from its start.

use stance_body::muscles::{GROUPS, Stimulation};
use stance_body::system::SystemData;
use stance_sim::scenario::{Params, Prepared, ScenarioError, prepare};

use crate::targets::{SAMPLES, Targets, VARIABLES};

/// The Force On rule on the simulated vertical ground reaction (N), as
/// `stance-import`'s on a recording's.
pub const FORCE_ON_N: f64 = 10.0;
/// How many samples (ms) after its start a simulation's Force On may come.
pub const ALIGN_SAMPLES: usize = 8;

/// The duration to simulate for `samples` curve samples from the
/// simulation's own Force On.
pub fn duration_for(samples: usize) -> f64 {
    (samples.saturating_sub(1) + ALIGN_SAMPLES) as f64 * 1e-3
}

/// Stimulation parameters: 12 groups × 5 nodes.
pub const PARAMETERS: usize = 60;
/// The stimulation nodes (s after heel strike).
pub const NODES_S: [f64; 5] = [0.0, 0.05, 0.1, 0.15, 0.2];

/// One evaluation: J and each variable's share of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Objective {
    pub total: f64,
    pub per_variable: [f64; 12],
}

/// eq. 1 of simulated curves (`simulated[i][j]`, sample i, variable j)
/// against the targets.
pub fn objective(targets: &Targets, simulated: &[[f64; 12]]) -> Objective {
    let mut per_variable = [0.0; 12];
    for (i, row) in simulated.iter().take(SAMPLES).enumerate() {
        for j in 0..12 {
            per_variable[j] += ((targets.mean[i][j] - row[j]) / targets.sd_mean[j]).powi(2);
        }
    }
    // Fewer samples than the targets' (a simulation that stopped): the
    // missing ones count as infinitely far.
    let total = if simulated.len() < SAMPLES { f64::INFINITY } else { per_variable.iter().sum() };
    Objective { total, per_variable }
}

/// eq. 1 with a weight on each term (sample i, variable j).
pub fn weighted_objective(targets: &Targets, simulated: &[[f64; 12]], weights: &[[f64; 12]]) -> Objective {
    let mut per_variable = [0.0; 12];
    for ((i, row), w) in simulated.iter().take(SAMPLES).enumerate().zip(weights) {
        for j in 0..12 {
            per_variable[j] += w[j] * ((targets.mean[i][j] - row[j]) / targets.sd_mean[j]).powi(2);
        }
    }
    let total = if simulated.len() < SAMPLES { f64::INFINITY } else { per_variable.iter().sum() };
    Objective { total, per_variable }
}

/// A stimulation from the 60 parameters, group-major (the 5 nodes of
/// `GROUPS[0]`, then of `GROUPS[1]`, …).
pub fn stimulation(p: &[f64]) -> Stimulation {
    Stimulation { times_s: NODES_S.to_vec(), values: p.chunks(5).map(<[f64]>::to_vec).collect() }
}

/// The 60 parameters of a scenario's stimulation (its groups' nodes).
pub fn parameters(s: &Stimulation) -> Vec<f64> {
    s.values.iter().flatten().copied().collect()
}

/// A correction of simulated curves before they are compared with the
/// targets (e.g. a diagnosis's measurement candidate: the forces shifted
/// in time).
pub type Adjust = std::sync::Arc<dyn Fn(&mut [[f64; 12]]) + Send + Sync>;

/// The subject's model at the targets' initial conditions.
pub struct Problem {
    pub targets: Targets,
    pub prepared: Prepared,
    /// Applied to every simulation's curves before eq. 1; none by default.
    pub adjust: Option<Adjust>,
}

impl Problem {
    /// Prepare `params` (scenario, subject, initial conditions; its
    /// stimulation is the starting point) for the targets: muscle-driven,
    /// over the targets' 200 ms.
    pub fn new(targets: Targets, params: &Params) -> Result<Problem, ScenarioError> {
        if params.control.is_some() {
            return Err(ScenarioError::Params(
                "the parameters have a `control` section: a calibrated model is muscle-driven (McLean et al. 2008); remove it".into(),
            ));
        }
        let mut p = params.clone();
        p.duration_s = Some(duration_for(SAMPLES));
        let prepared = prepare(&p)?;
        Ok(Problem { targets, prepared, adjust: None })
    }

    /// A fresh workspace for [`Problem::curves`].
    pub fn workspace(&self) -> SystemData {
        self.prepared.sim.data.clone()
    }

    /// The simulated curves of a stimulation (sample i, variable j). A
    /// simulation that diverges is an error.
    pub fn curves(&self, stimulation: &Stimulation, data: &mut SystemData) -> Result<Vec<[f64; 12]>, ScenarioError> {
        simulated_curves(&self.prepared, stimulation, data, self.targets.lowpass_hz)
    }

    /// eq. 1 at the 60 parameters (of the adjusted curves, where the
    /// problem has an adjustment); a diverging simulation is +∞.
    pub fn evaluate(&self, p: &[f64], data: &mut SystemData) -> Objective {
        match self.curves(&stimulation(p), data) {
            Ok(mut c) => {
                if let Some(a) = &self.adjust {
                    a(&mut c);
                }
                objective(&self.targets, &c)
            }
            Err(_) => Objective { total: f64::INFINITY, per_variable: [f64::INFINITY; 12] },
        }
    }
}

/// The 12 variables of a prepared model's simulation with `stimulation`,
/// one row per ms (sample i, variable j) from its own Force On (see the
/// module doc), as many as its duration holds less [`ALIGN_SAMPLES`]
/// ([`duration_for`] gives the duration), from its prepared state with the
/// stimulation's own initial activations, its rotations low-passed from
/// there as the recordings' were (`lowpass_hz`:
/// [`crate::targets::stance_lowpass`]). A simulation that diverges is an
/// error.
pub fn simulated_curves(
    prepared: &Prepared,
    stimulation: &Stimulation,
    data: &mut SystemData,
    lowpass_hz: Option<f64>,
) -> Result<Vec<[f64; 12]>, ScenarioError> {
    let model = &prepared.sim.system.model;
    let j = stance_sim::leg::joints(model);
    let q = |y: &[f64], joint: usize| y[model.joints[joint].idx_q].to_degrees();
    let mut out = Vec::with_capacity(SAMPLES);
    // The candidate's own initial activations (its first node).
    let initial = prepared.initial_state_for(stimulation);
    prepared.simulate_with(stimulation, &initial, data, |o| {
        let y = o.state;
        let [som, tilt, twist] = stance_sim::scenario::pelvis_angles_deg(&y[3..7]);
        // At this state (the workspace's holds the last step's).
        let grf = o.system.ground_reaction(y);
        out.push([
            som,
            tilt,
            twist,
            q(y, j.hip[0]),
            q(y, j.hip[1]),
            q(y, j.hip[2]),
            -q(y, j.knee),
            q(y, j.ankle),
            q(y, j.subtalar),
            grf.x,
            grf.y,
            grf.z,
        ]);
    })?;
    let samples = out.len().saturating_sub(ALIGN_SAMPLES);
    let on = out.iter().take(ALIGN_SAMPLES + 1).position(|r| r[11] > FORCE_ON_N).unwrap_or(0);
    out.drain(..on);
    out.truncate(samples);
    if let Some(f) = lowpass_hz {
        crate::targets::stance_lowpass(&mut out, f).map_err(ScenarioError::Params)?;
    }
    Ok(out)
}

/// The parameters' names, group-major: `vasti@0ms`, …
pub fn parameter_names() -> Vec<String> {
    GROUPS.iter().flat_map(|g| NODES_S.iter().map(move |t| format!("{g}@{:.0}ms", t * 1e3))).collect()
}

/// The variables' names, for reports.
pub fn variable_names() -> [&'static str; 12] {
    VARIABLES.map(|v| v.0)
}
