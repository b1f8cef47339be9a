//! The calibration's targets (McLean et al. 2008): per subject and task, the
//! ensemble mean and between-trial SD over the subject's trials of the
//! study's 12 variables over the 200 ms after heel strike, at 1 ms, and the
//! initial conditions at heel strike averaged over the trials.
//!
//! **Heel strike** is the landing plate's `Force On` in the trial's events
//! table: where its unfiltered vertical force first exceeds 10 N
//! (`stance-import`'s rule, as both studies and Visual3D).
//!
//! **Variables** ([`VARIABLES`]): the nine rotations of the model's own
//! coordinates (`model_coordinates` of `stance-sim ik`, normalised to the
//! standing trial): pelvis somersault, tilt and twist; hip flexion,
//! adduction and rotation; knee flexion; talocrural dorsiflexion and
//! subtalar inversion (deg) — and the landing plate's three ground-reaction
//! components in the lab (N; the ground's force on the foot, from
//! `stance-import`'s unfiltered `forces` table: the simulation's ground
//! reaction is unfiltered too, and the 20 Hz low-pass of the kinetics
//! spreads the impact, which a simulation's force does not). Sample i (0…199) is at heel strike + i ms: coordinates by cubic
//! Hermite interpolation between frames (slopes by central differences, so
//! a 200 Hz recording's curve is followed without the corners of linear
//! interpolation), forces by linear interpolation (exact at a 1 kHz
//! plate's samples). Every frame that interpolation touches must be
//! solved: a gap is an error naming the trial and the variable.
//!
//! **Ensemble**: at each sample the mean over trials and the sample SD
//! (n − 1); eq. 1's SD_j is the SD averaged over the 200 samples. At least
//! three trials ([`MIN_TRIALS`]).
//!
//! **Stance low-pass** ([`stance_lowpass`], `--stance-lowpass HZ`, what
//! the diagnosis's chain uses): the coordinates then come from the
//! inverse kinematics of the *unfiltered* markers, and the nine rotations
//! are low-passed over the 200 ms from heel strike on only (zero lag, the
//! ends reflected), never across it. A low-pass across heel strike mixes
//! the flight with the impact: on 8 synthetic sidesteps (200 Hz markers, 1
//! mm noise) the 20 Hz-filtered markers' ankle was +1.8° off the simulated
//! state at 20 ms, the subtalar +1.6° at 5 ms, the knee +1.1° at 15 ms —
//! shifts no model can fit. The simulation's rotations are filtered by the
//! same filter from its own heel strike before eq. 1 or a residual
//! compares them (`objective::simulated_curves`): like with like, so the
//! filter smooths noise and transients alike in both and biases neither.
//! Without it (the study pipelines' tables of filtered markers) the curves
//! are taken as they are.
//!
//! **Initial conditions**: each trial's coordinates and rates at heel
//! strike ([`stance_sim::initial::from_coordinates`]: the pelvis's
//! orientation, velocity and angular velocity, the six leg coordinates and
//! their rates, by default from a quadratic through the 100 ms of flight
//! before it: [`stance_sim::initial::RateEstimate`]), averaged over the
//! trials; with [`InitialAt::Onset`] (`--initial-at onset`) at the
//! contact's onset instead ([`stance_dynamics::landing::contact_onset`]:
//! the landing plate's rise extrapolated back from `Force On`, into the
//! flight). Either way a simulation starts there and its curves are taken
//! from its own `Force On` (`objective::simulated_curves`), as the
//! recordings' are from theirs. Why the onset: a 10 N threshold passes 1–2
//! ms after contact, and in a one-off analysis of 12 muscle-driven
//! synthetic sidesteps against their generator's truth (not a test) the
//! joint rates changed by up to 440 °/s in those milliseconds (hip
//! flexion; subtalar −250 °/s), where the flight's quadratic, which knows
//! nothing of the impact, was within 15 °/s of the state at contact (SD;
//! the means within 5 °/s). Started at the onset, the held-out predictions
//! of a no-effect control of the diagnosis benchmark differ from their
//! recordings in one window where at `Force On` they differed in five,
//! the impact peak of the vertical force among them (18–20 ms, 766 N, 3.3
//! SD); but another control then gives a false alarm, and of the five
//! benchmark attributions that were right at `Force On` the onset keeps
//! one (docs/measured.md), so `Force On` stays the default until the
//! benchmark is rerun and that is understood.

use arrow_array::Array;
use stance_sim::initial::{InitialConditions, RateEstimate, from_coordinates};
use stance_sim::scenario::{PelvisSpec, PostureSpec, VelocitySpec};
use stance_table::Table;

/// Samples per target curve: 0–199 ms after heel strike at 1 ms.
pub const SAMPLES: usize = 200;
/// The sampling step of the targets (s).
pub const STEP_S: f64 = 1e-3;
/// The fewest trials that make an ensemble.
pub const MIN_TRIALS: usize = 3;

/// The 12 variables: column (in `model_coordinates`, or the force
/// component), unit.
pub const VARIABLES: [(&str, &str); 12] = [
    ("pelvis_somersault_deg", "deg"),
    ("pelvis_tilt_deg", "deg"),
    ("pelvis_twist_deg", "deg"),
    ("hip_flexion_deg", "deg"),
    ("hip_adduction_deg", "deg"),
    ("hip_rotation_deg", "deg"),
    ("knee_flexion_deg", "deg"),
    ("ankle_dorsiflexion_deg", "deg"),
    ("subtalar_inversion_deg", "deg"),
    ("grf_x_n", "N"),
    ("grf_y_n", "N"),
    ("grf_z_n", "N"),
];

/// The force columns of the `forces` table behind the three GRF variables.
const FORCE_COLUMNS: [&str; 3] = ["fx_n", "fy_n", "fz_n"];

#[derive(Debug, thiserror::Error)]
pub enum TargetError {
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Table(#[from] stance_table::TableError),
    #[error(transparent)]
    Initial(#[from] stance_sim::initial::InitialError),
}

fn err(m: impl Into<String>) -> TargetError {
    TargetError::Input(m.into())
}

/// One trial's tables: its `model_coordinates`, `forces` and `events`.
pub struct TrialTables<'a> {
    pub coordinates: &'a Table,
    pub forces: &'a Table,
    pub events: &'a Table,
}

/// How the trials are read: the landing plate ([`AUTO_PLATE`]: each
/// trial's own), the largest RMS marker error of a frame's inverse
/// kinematics, how the initial conditions' values and rates at heel strike
/// are estimated, and the stance low-pass of the rotations (Hz; see the
/// module doc), if any.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    pub plate: i64,
    pub max_marker_error_m: f64,
    pub rates: RateEstimate,
    pub lowpass_hz: Option<f64>,
    /// Where each trial's initial conditions are taken ([`InitialAt`]).
    pub initial_at: InitialAt,
}

/// Where a trial's initial conditions are taken: at `Force On` (the
/// default, what the calibrated models and the diagnosis benchmark's
/// figures were made with) or at the contact's onset before it
/// ([`stance_dynamics::landing::contact_onset`]; see the module doc for
/// what each does).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InitialAt {
    #[default]
    ForceOn,
    Onset,
}

impl InitialAt {
    /// `force-on` or `onset`, as the command lines take it.
    pub fn parse(s: &str) -> Result<InitialAt, String> {
        match s {
            "force-on" => Ok(InitialAt::ForceOn),
            "onset" => Ok(InitialAt::Onset),
            _ => Err(format!("`{s}`: expected force-on or onset")),
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            InitialAt::ForceOn => "force-on",
            InitialAt::Onset => "onset",
        }
    }
}

/// The order of the stance low-pass: a second-order Butterworth run
/// forwards and backwards (zero lag), as the pipelines' marker filter.
pub const LOWPASS_ORDER: usize = 2;

/// The stance low-pass: the nine rotations of `curves` (sample i at heel
/// strike + i ms) filtered from heel strike on, zero lag, at `cutoff_hz`,
/// the series' ends extended by odd reflection (SciPy's `sosfiltfilt`
/// padding), so that no sample before heel strike enters. The recordings'
/// curves and a simulation's get the same filter (eq. 1 compares like with
/// like); the forces are not filtered.
pub fn stance_lowpass(curves: &mut [[f64; 12]], cutoff_hz: f64) -> Result<(), String> {
    let sos = stance_filter::design(LOWPASS_ORDER, stance_filter::Band::Lowpass(cutoff_hz), 1.0 / STEP_S)
        .map_err(|e| format!("the stance low-pass at {cutoff_hz} Hz: {e}"))?;
    for j in 0..9 {
        let x: Vec<f64> = curves.iter().map(|r| r[j]).collect();
        let y = sos.filtfilt(&x).map_err(|e| format!("the stance low-pass of {}: {e}", VARIABLES[j].0))?;
        for (r, v) in curves.iter_mut().zip(y) {
            r[j] = v;
        }
    }
    Ok(())
}

/// One trial's 12 curves from heel strike.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialCurves {
    pub subject: String,
    pub trial: String,
    pub heel_strike_s: f64,
    /// values[i][j]: sample i, variable j.
    pub values: Vec<[f64; 12]>,
    pub initial: InitialConditions,
    /// The stance low-pass the rotations had (Hz), if any: a simulation
    /// compared with them gets the same ([`stance_lowpass`]).
    pub lowpass_hz: Option<f64>,
}

/// The targets of one subject.
#[derive(Debug, Clone, PartialEq)]
pub struct Targets {
    pub subject: String,
    pub trials: Vec<String>,
    /// mean[i][j], sd[i][j]: sample i, variable j.
    pub mean: Vec<[f64; 12]>,
    pub sd: Vec<[f64; 12]>,
    /// SD_j: the between-trial SD averaged over the samples (eq. 1).
    pub sd_mean: [f64; 12],
    /// The initial conditions averaged over the trials (time: 0, heel strike).
    pub initial: InitialConditions,
    /// The stance low-pass of the rotations (Hz), if any: a simulation's
    /// get the same before eq. 1 compares them.
    pub lowpass_hz: Option<f64>,
}

fn first_str(t: &Table, column: &str) -> Result<String, TargetError> {
    let c = t.str(column)?;
    if c.is_empty() {
        return Err(err(format!("{}: has no rows", t.path.display())));
    }
    Ok(c.value(0).to_string())
}

fn expect_table(t: &Table, name: &str, from: &str) -> Result<(), TargetError> {
    if t.table_name.as_deref() != Some(name) {
        return Err(err(format!(
            "{}: is a `{}` table, expected `{name}` ({from})",
            t.path.display(),
            t.table_name.as_deref().unwrap_or("foreign")
        )));
    }
    Ok(())
}

/// A column as values, missing ones NaN.
fn series(t: &Table, column: &str) -> Result<Vec<f64>, TargetError> {
    let c = t.f64(column)?;
    Ok((0..c.len()).map(|r| if c.is_valid(r) { c.value(r) } else { f64::NAN }).collect())
}

/// Cubic Hermite interpolation at `t` with central-difference slopes
/// (one-sided at the ends); `None` where a sample it needs is missing or
/// `t` is outside the samples.
pub fn hermite(times: &[f64], values: &[f64], t: f64) -> Option<f64> {
    let n = times.len();
    if n < 2 || t < times[0] || t > times[n - 1] {
        return None;
    }
    let k = times.partition_point(|x| *x <= t).clamp(1, n - 1) - 1;
    let slope = |i: usize| -> Option<f64> {
        let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
        let (va, vb) = (values[a], values[b]);
        (va.is_finite() && vb.is_finite()).then(|| (vb - va) / (times[b] - times[a]))
    };
    let (p0, p1) = (values[k], values[k + 1]);
    if !p0.is_finite() || !p1.is_finite() {
        return None;
    }
    let (m0, m1) = (slope(k)?, slope(k + 1)?);
    let h = times[k + 1] - times[k];
    let s = (t - times[k]) / h;
    let (s2, s3) = (s * s, s * s * s);
    Some((2.0 * s3 - 3.0 * s2 + 1.0) * p0 + (s3 - 2.0 * s2 + s) * h * m0 + (-2.0 * s3 + 3.0 * s2) * p1 + (s3 - s2) * h * m1)
}

/// Linear interpolation at `t`; `None` outside the samples or where one of
/// the two is missing.
fn linear(times: &[f64], values: &[f64], t: f64) -> Option<f64> {
    let n = times.len();
    if n == 0 || t < times[0] || t > times[n - 1] {
        return None;
    }
    let k = times.partition_point(|x| *x <= t).clamp(1, n.max(2) - 1);
    if n == 1 {
        return values[0].is_finite().then_some(values[0]);
    }
    let (a, b) = (k - 1, k);
    let w = (t - times[a]) / (times[b] - times[a]);
    let v = values[a] + w * (values[b] - values[a]);
    v.is_finite().then_some(v)
}

/// The largest RMS marker error of the model's inverse kinematics a
/// calibrated trial may have in its 200 ms (m): skin markers sit a few
/// millimetres off a rigid model; centimetres mean a wrong solution.
pub const MAX_MARKER_ERROR_M: f64 = 0.02;

/// `--plate`'s value meaning "the landing plate of each trial": the plate
/// with a `Force On` event whose vertical force peaks highest (a single-leg
/// landing or a sidestep lands on one plate; a trial where a second plate
/// peaks above half as high, both feet or a hop onto another plate, is
/// refused: give the plate).
pub const AUTO_PLATE: i64 = 0;

/// `--plate`: `auto` ([`AUTO_PLATE`]) or a plate's number (from 1).
pub fn parse_plate(text: &str) -> Result<i64, String> {
    match text.trim() {
        t if t.eq_ignore_ascii_case("auto") => Ok(AUTO_PLATE),
        t => t.parse::<i64>().ok().filter(|&n| n >= 1).ok_or_else(|| format!("`{t}`: expected `auto` or a plate's number (1, 2, …)")),
    }
}

/// A plate as provenance and JSON give it: `"auto"` or its number.
pub fn plate_json(plate: i64) -> serde_json::Value {
    if plate == AUTO_PLATE { serde_json::json!("auto") } else { serde_json::json!(plate) }
}

/// A plate as `--plate` takes it: `auto` or its number.
pub fn plate_arg(plate: i64) -> String {
    if plate == AUTO_PLATE { "auto".into() } else { plate.to_string() }
}

/// The plate a trial lands on ([`AUTO_PLATE`]): of the plates with a
/// `Force On` event, the one whose vertical force peaks highest.
pub fn landing_plate(forces: &Table, events: &Table) -> Result<i64, TargetError> {
    let (plates, fz) = (forces.i64("plate")?, series(forces, "fz_n")?);
    let mut peaks: std::collections::BTreeMap<i64, f64> = std::collections::BTreeMap::new();
    for r in 0..forces.num_rows() {
        if fz[r].is_finite() {
            let peak = peaks.entry(plates.value(r)).or_insert(0.0);
            *peak = peak.max(fz[r].abs());
        }
    }
    let mut loaded: Vec<(i64, f64)> = Vec::new();
    for (p, f) in peaks {
        if stance_dynamics::landing::force_on(events, p)?.is_some() {
            loaded.push((p, f));
        }
    }
    loaded.sort_by(|a, b| b.1.total_cmp(&a.1));
    if let [(p1, f1), (p2, f2), ..] = loaded[..]
        && f2 > 0.5 * f1
    {
        return Err(err(format!(
            "{}: --plate auto: two plates are loaded (Plate {p1} peaks at {f1:.0} N, Plate {p2} at {f2:.0} N): give the landing plate with --plate",
            forces.path.display()
        )));
    }
    loaded.first().map(|(p, _)| *p).ok_or_else(|| {
        err(format!(
            "{}: no plate has a `Force On` event: the trial never lands on a plate (stance-import detects contacts on the unfiltered vertical force)",
            events.path.display()
        ))
    })
}

/// One trial's curves and initial conditions, heel strike on plate `plate`
/// ([`AUTO_PLATE`]: the plate it lands on, [`landing_plate`]);
/// a frame of the window whose inverse kinematics is more than
/// `max_marker_error_m` RMS from its markers refuses the trial
/// ([`MAX_MARKER_ERROR_M`] by default).
pub fn trial_curves(tables: &TrialTables, reading: &Reading) -> Result<TrialCurves, TargetError> {
    let TrialTables { coordinates, forces, events } = tables;
    let Reading { plate, max_marker_error_m, rates, lowpass_hz, initial_at } = *reading;
    expect_table(coordinates, "model_coordinates", "stance-sim ik")?;
    expect_table(forces, "forces", "stance-import or stance-filter")?;
    expect_table(events, "events", "stance-import")?;
    let (subject, trial) = (first_str(coordinates, "subject")?, first_str(coordinates, "trial")?);
    for t in [forces, events] {
        let (s, tr) = (first_str(t, "subject")?, first_str(t, "trial")?);
        if (s.as_str(), tr.as_str()) != (subject.as_str(), trial.as_str()) {
            return Err(err(format!("{}: is {s}'s `{tr}`, but {} is {subject}'s `{trial}`", t.path.display(), coordinates.path.display())));
        }
    }
    let plate = if plate == AUTO_PLATE { landing_plate(forces, events)? } else { plate };
    let heel_strike_s = stance_dynamics::landing::force_on(events, plate)?.ok_or_else(|| {
        err(format!(
            "{}: {subject} {trial} has no heel strike: no `Force On` event of Plate {plate} (stance-import detects them on the unfiltered force)",
            events.path.display()
        ))
    })?;
    let times = series(coordinates, "time_s")?;
    // A frame the model's inverse kinematics left far from its markers (a
    // wrong minimum, a mislabelled marker) would pass as a movement.
    let marker_error = series(coordinates, "rms_marker_error_m")?;
    let window = heel_strike_s - STEP_S..=heel_strike_s + SAMPLES as f64 * STEP_S;
    if let Some(k) = (0..times.len()).find(|&k| window.contains(&times[k]) && marker_error[k] > max_marker_error_m) {
        return Err(err(format!(
            "{}: {subject} {trial}: the model is {:.0} mm RMS from the markers at {:.3} s (at most {:.0} mm expected): check the markers' labels and the inverse kinematics before calibrating to this trial",
            coordinates.path.display(),
            marker_error[k] * 1e3,
            times[k],
            max_marker_error_m * 1e3
        )));
    }
    let mut values = vec![[f64::NAN; 12]; SAMPLES];
    for (j, (column, _)) in VARIABLES.iter().take(9).enumerate() {
        let v = series(coordinates, column)?;
        for (i, row) in values.iter_mut().enumerate() {
            let t = heel_strike_s + i as f64 * STEP_S;
            row[j] = hermite(&times, &v, t).ok_or_else(|| {
                err(format!(
                    "{}: {subject} {trial}: {column} is missing at {t:.3} s ({} ms after heel strike); the calibration needs the 200 ms after it solved",
                    coordinates.path.display(),
                    i
                ))
            })?;
        }
    }
    // The landing plate's rows of the forces table.
    let plates = forces.i64("plate")?;
    let rows: Vec<usize> = (0..forces.num_rows()).filter(|&r| plates.value(r) == plate).collect();
    if rows.is_empty() {
        return Err(err(format!("{}: no rows of plate {plate}", forces.path.display())));
    }
    let all_times = series(forces, "time_s")?;
    let ft: Vec<f64> = rows.iter().map(|&r| all_times[r]).collect();
    let mut onset_s = heel_strike_s;
    for (c, column) in FORCE_COLUMNS.iter().enumerate() {
        let all = series(forces, column)?;
        let v: Vec<f64> = rows.iter().map(|&r| all[r]).collect();
        if c == 2 {
            onset_s = stance_dynamics::landing::contact_onset(&ft, &v, heel_strike_s);
        }
        for (i, row) in values.iter_mut().enumerate() {
            let t = heel_strike_s + i as f64 * STEP_S;
            row[9 + c] = linear(&ft, &v, t).ok_or_else(|| {
                err(format!(
                    "{}: {subject} {trial}: plate {plate}'s {column} is missing at {t:.3} s ({i} ms after heel strike)",
                    forces.path.display()
                ))
            })?;
        }
    }
    if let Some(f) = lowpass_hz {
        stance_lowpass(&mut values, f).map_err(|e| err(format!("{}: {subject} {trial}: {e}", coordinates.path.display())))?;
    }
    let initial_s = match initial_at {
        InitialAt::ForceOn => heel_strike_s,
        InitialAt::Onset => onset_s,
    };
    let (posture, velocity, pelvis) = from_coordinates(coordinates, &coordinates.path.display().to_string(), initial_s, rates)?;
    Ok(TrialCurves {
        subject,
        trial,
        heel_strike_s,
        values,
        initial: InitialConditions { time_s: initial_s, posture, velocity, pelvis },
        lowpass_hz,
    })
}

/// `(subject, trial)` of a table's first row, for matching.
fn keys(t: &Table) -> Result<(String, String), TargetError> {
    Ok((first_str(t, "subject")?, first_str(t, "trial")?))
}

/// The tables of a subject's trials: `coordinates`, `forces` and `events`.
#[derive(Debug, Clone, Copy)]
pub struct TrialPaths<'a> {
    pub coordinates: &'a [std::path::PathBuf],
    pub forces: &'a [std::path::PathBuf],
    pub events: &'a [std::path::PathBuf],
}

impl TrialPaths<'_> {
    /// Every input table, for provenance.
    pub fn all(&self) -> impl Iterator<Item = &std::path::PathBuf> {
        self.coordinates.iter().chain(self.forces).chain(self.events)
    }
}

/// Each trial's curves and initial conditions from its tables, read as
/// `reading` says (the tables matched by their subject and trial keys, not
/// by their order), and whether any is synthetic.
pub fn read_trials(paths: &TrialPaths, reading: &Reading) -> Result<(Vec<TrialCurves>, bool), TargetError> {
    let TrialPaths { coordinates, forces, events } = *paths;
    let max_marker_error_m = reading.max_marker_error_m;
    if let Some(f) = reading.lowpass_hz
        && !(f.is_finite() && f > 0.0 && f < 0.5 / STEP_S)
    {
        return Err(err(format!("--stance-lowpass {f}: expected a cut-off in Hz between 0 and {} (the curves' Nyquist)", 0.5 / STEP_S)));
    }
    if !(max_marker_error_m > 0.0 && max_marker_error_m <= 0.2) {
        return Err(err(format!("--max-marker-error-m {max_marker_error_m}: expected metres, more than 0 and at most 0.2")));
    }
    let read = |paths: &[std::path::PathBuf]| -> Result<Vec<Table>, TargetError> {
        paths.iter().map(|p| stance_table::read_table(p).map_err(|e| err(format!("reading {}: {e}", p.display())))).collect()
    };
    let (ct, ft, et) = (read(coordinates)?, read(forces)?, read(events)?);
    let mut curves = Vec::new();
    for c in &ct {
        let key = keys(c)?;
        let find = |tables: &[Table], what: &str| -> Result<usize, TargetError> {
            let mut found = None;
            for (i, t) in tables.iter().enumerate() {
                if keys(t)? == key {
                    found = Some(i);
                }
            }
            found.ok_or_else(|| err(format!("{}: no {what} table of {} {} among --{what}", c.path.display(), key.0, key.1)))
        };
        let (f, e) = (find(&ft, "forces")?, find(&et, "events")?);
        curves.push(trial_curves(&TrialTables { coordinates: c, forces: &ft[f], events: &et[e] }, reading)?);
    }
    let synthetic = ct.iter().any(|c| c.provenance.as_ref().is_some_and(|p| p.synthetic));
    Ok((curves, synthetic))
}

fn mean_of(values: &[Option<f64>]) -> Option<f64> {
    let v: Vec<f64> = values.iter().flatten().copied().collect();
    (v.len() == values.len() && !v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn mean3(values: &[Option<[f64; 3]>]) -> Option<[f64; 3]> {
    let cols: [Vec<Option<f64>>; 3] = std::array::from_fn(|c| values.iter().map(|v| v.map(|x| x[c])).collect());
    Some([mean_of(&cols[0])?, mean_of(&cols[1])?, mean_of(&cols[2])?])
}

/// Each field of the trials' initial conditions reduced over the trials
/// (`scalar` for angles and rates, `vector` for the pelvis's vectors).
fn reduce(
    ics: &[InitialConditions],
    scalar: fn(&[Option<f64>]) -> Option<f64>,
    vector: fn(&[Option<[f64; 3]>]) -> Option<[f64; 3]>,
) -> (PostureSpec, VelocitySpec, PelvisSpec) {
    let m = |f: &dyn Fn(&InitialConditions) -> Option<f64>| scalar(&ics.iter().map(f).collect::<Vec<_>>());
    let m3 = |f: &dyn Fn(&InitialConditions) -> Option<[f64; 3]>| vector(&ics.iter().map(f).collect::<Vec<_>>());
    (
        PostureSpec {
            hip_flexion_deg: m(&|i| i.posture.hip_flexion_deg),
            hip_adduction_deg: m(&|i| i.posture.hip_adduction_deg),
            hip_rotation_deg: m(&|i| i.posture.hip_rotation_deg),
            knee_flexion_deg: m(&|i| i.posture.knee_flexion_deg),
            ankle_dorsiflexion_deg: m(&|i| i.posture.ankle_dorsiflexion_deg),
            subtalar_inversion_deg: m(&|i| i.posture.subtalar_inversion_deg),
        },
        VelocitySpec {
            pelvis_m_s: m3(&|i| i.velocity.pelvis_m_s),
            hip_flexion_deg_s: m(&|i| i.velocity.hip_flexion_deg_s),
            hip_adduction_deg_s: m(&|i| i.velocity.hip_adduction_deg_s),
            hip_rotation_deg_s: m(&|i| i.velocity.hip_rotation_deg_s),
            knee_flexion_deg_s: m(&|i| i.velocity.knee_flexion_deg_s),
            ankle_dorsiflexion_deg_s: m(&|i| i.velocity.ankle_dorsiflexion_deg_s),
            subtalar_inversion_deg_s: m(&|i| i.velocity.subtalar_inversion_deg_s),
        },
        PelvisSpec {
            somersault_deg: m(&|i| i.pelvis.somersault_deg),
            tilt_deg: m(&|i| i.pelvis.tilt_deg),
            twist_deg: m(&|i| i.pelvis.twist_deg),
            angular_velocity_deg_s: m3(&|i| i.pelvis.angular_velocity_deg_s),
            clearance_mm: m(&|i| i.pelvis.clearance_mm),
        },
    )
}

/// The initial conditions averaged over trials (a field is set where every
/// trial has it).
pub fn mean_initial(ics: &[InitialConditions]) -> InitialConditions {
    let (posture, velocity, pelvis) = reduce(ics, mean_of, mean3);
    InitialConditions { time_s: 0.0, posture, velocity, pelvis }
}

fn sd_of(values: &[Option<f64>]) -> Option<f64> {
    let v: Vec<f64> = values.iter().flatten().copied().collect();
    (v.len() == values.len() && v.len() >= 2).then(|| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    })
}

fn sd3(values: &[Option<[f64; 3]>]) -> Option<[f64; 3]> {
    let cols: [Vec<Option<f64>>; 3] = std::array::from_fn(|c| values.iter().map(|v| v.map(|x| x[c])).collect());
    Some([sd_of(&cols[0])?, sd_of(&cols[1])?, sd_of(&cols[2])?])
}

/// The between-trial SD (sample SD, n − 1) of each initial condition at
/// heel strike, where every trial has it: what Monte Carlo perturbs the
/// calibrated model with (McLean et al. 2008 §2.5).
pub fn initial_variability(ics: &[InitialConditions]) -> stance_sim::scenario::Variability {
    let (posture_sd, velocity_sd, mut pelvis_sd) = reduce(ics, sd_of, sd3);
    // The start's clearance is a setting, not a perturbed quantity.
    pelvis_sd.clearance_mm = None;
    stance_sim::scenario::Variability { trials: Some(ics.len()), posture_sd, velocity_sd, pelvis_sd }
}

/// The ensemble of one subject's trials.
pub fn ensemble(curves: &[TrialCurves]) -> Result<Targets, TargetError> {
    if curves.len() < MIN_TRIALS {
        let names: Vec<String> = curves.iter().map(|c| format!("{} {}", c.subject, c.trial)).collect();
        return Err(err(format!(
            "{} trial(s) ({}): a calibration needs at least {MIN_TRIALS} trials of the subject for the between-trial SD",
            curves.len(),
            names.join(", ")
        )));
    }
    let subject = curves[0].subject.clone();
    if let Some(other) = curves.iter().find(|c| c.subject != subject) {
        return Err(err(format!("trial {} is {}'s, the others {subject}'s: one subject per calibration", other.trial, other.subject)));
    }
    let mut trials: Vec<String> = curves.iter().map(|c| c.trial.clone()).collect();
    let unique: std::collections::BTreeSet<&String> = trials.iter().collect();
    if unique.len() != trials.len() {
        return Err(err(format!("{subject}: a trial is given twice ({})", trials.join(", "))));
    }
    trials.sort();
    let n = curves.len() as f64;
    let mut mean = vec![[0.0; 12]; SAMPLES];
    let mut sd = vec![[0.0; 12]; SAMPLES];
    for i in 0..SAMPLES {
        for j in 0..12 {
            let m = curves.iter().map(|c| c.values[i][j]).sum::<f64>() / n;
            let var = curves.iter().map(|c| (c.values[i][j] - m).powi(2)).sum::<f64>() / (n - 1.0);
            mean[i][j] = m;
            sd[i][j] = var.sqrt();
        }
    }
    let sd_mean: [f64; 12] = std::array::from_fn(|j| sd.iter().map(|s| s[j]).sum::<f64>() / SAMPLES as f64);
    if let Some(j) = (0..12).find(|&j| !(sd_mean[j] > 0.0)) {
        return Err(err(format!(
            "{subject}: {} has no between-trial variation over the 200 ms (SD {}); eq. 1 divides by it",
            VARIABLES[j].0, sd_mean[j]
        )));
    }
    let initial = mean_initial(&curves.iter().map(|c| c.initial.clone()).collect::<Vec<_>>());
    let lowpass_hz = curves[0].lowpass_hz;
    if let Some(other) = curves.iter().find(|c| c.lowpass_hz != lowpass_hz) {
        return Err(err(format!(
            "{subject}: trial {} was low-passed at {:?} Hz, {} at {:?} Hz: one stance low-pass per ensemble",
            other.trial, other.lowpass_hz, curves[0].trial, lowpass_hz
        )));
    }
    Ok(Targets { subject, trials, mean, sd, sd_mean, initial, lowpass_hz })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_follows_a_quadratic_exactly_and_refuses_gaps() {
        // Central-difference slopes of a quadratic on a uniform grid are its
        // derivative, so the cubic Hermite interpolant is the quadratic.
        let t: Vec<f64> = (0..12).map(|k| k as f64 * 0.005).collect();
        let f = |x: f64| 1.0 - 40.0 * x + 900.0 * x * x;
        let v: Vec<f64> = t.iter().map(|x| f(*x)).collect();
        for x in [0.0051, 0.0173, 0.031, 0.049] {
            assert!((hermite(&t, &v, x).unwrap() - f(x)).abs() < 1e-12, "{x}");
        }
        assert!(hermite(&t, &v, -0.001).is_none() && hermite(&t, &v, 0.06).is_none());
        let mut gap = v.clone();
        gap[5] = f64::NAN;
        assert!(hermite(&t, &gap, 0.0301).is_none(), "a missing neighbour's slope");
        assert!(hermite(&t, &gap, 0.0451).is_some(), "far from the gap");
    }

    fn curves(trial: &str, offset: f64) -> TrialCurves {
        let values = (0..SAMPLES).map(|i| std::array::from_fn(|j| offset * (j as f64 + 1.0) + i as f64)).collect();
        TrialCurves {
            subject: "S01".into(),
            trial: trial.into(),
            heel_strike_s: 0.1,
            values,
            initial: InitialConditions {
                time_s: 0.1,
                posture: PostureSpec { knee_flexion_deg: Some(10.0 + offset), ..Default::default() },
                velocity: VelocitySpec { pelvis_m_s: Some([offset, 0.0, -1.0]), ..Default::default() },
                pelvis: PelvisSpec::default(),
            },
            lowpass_hz: None,
        }
    }

    #[test]
    fn the_stance_low_pass_filters_the_rotations_from_heel_strike_on() {
        // Away from the ends a ramp passes unchanged (zero lag); at heel
        // strike the padding's transient is the filter's, the same for a
        // recording and a simulation: the filter is linear, so the
        // residual of two filtered curves is the filtered residual.
        let ramp: Vec<[f64; 12]> = (0..SAMPLES).map(|i| std::array::from_fn(|j| 3.0 + (j as f64 + 1.0) * i as f64 * 0.1)).collect();
        let wave: Vec<[f64; 12]> = (0..SAMPLES).map(|i| std::array::from_fn(|j| (i as f64 * 0.05 * (j as f64 + 1.0)).sin())).collect();
        let (mut fr, mut fw) = (ramp.clone(), wave.clone());
        let mut diff: Vec<[f64; 12]> = ramp.iter().zip(&wave).map(|(a, b)| std::array::from_fn(|j| a[j] - b[j])).collect();
        for c in [&mut fr, &mut fw, &mut diff] {
            stance_lowpass(c, 20.0).unwrap();
        }
        let end = (0..9).map(|j| (fr[0][j] - ramp[0][j]).abs() / ((j as f64 + 1.0) * 0.1)).fold(0.0, f64::max);
        eprintln!("the stance low-pass of a ramp at heel strike: {end:.3} samples' rise off");
        for i in 0..SAMPLES {
            for j in 0..12 {
                // Within 0.05 samples' rise of the ramp by 50 ms from the ends.
                let inside = (50..SAMPLES - 50).contains(&i);
                let rise = (j as f64 + 1.0) * 0.1;
                assert!(!inside || (fr[i][j] - ramp[i][j]).abs() < 0.05 * rise, "{i} {j}: {} vs {}", fr[i][j], ramp[i][j]);
                assert!((fr[i][j] - fw[i][j] - diff[i][j]).abs() < 1e-9, "not linear at {i} {j}");
            }
        }
        // A step at 100 ms is smoothed in the rotations, not in the forces.
        let mut step: Vec<[f64; 12]> = (0..SAMPLES).map(|i| [if i < 100 { 0.0 } else { 1.0 }; 12]).collect();
        stance_lowpass(&mut step, 20.0).unwrap();
        assert!(step[99][0] > 0.2 && step[99][0] < 0.8 && step[99][9] == 0.0 && step[100][11] == 1.0, "{:?}", step[99]);
        assert!(stance_lowpass(&mut step, 600.0).unwrap_err().contains("600 Hz"));
        // One low-pass per ensemble.
        let mut mixed = vec![curves("T01", 0.0), curves("T02", 1.0), curves("T03", 2.0)];
        mixed[1].lowpass_hz = Some(20.0);
        let e = ensemble(&mixed).unwrap_err().to_string();
        assert!(e.contains("one stance low-pass per ensemble"), "{e}");
        for c in &mut mixed {
            c.lowpass_hz = Some(20.0);
        }
        assert_eq!(ensemble(&mixed).unwrap().lowpass_hz, Some(20.0));
    }

    #[test]
    fn the_ensemble_is_the_mean_and_sample_sd_over_trials() {
        let t = ensemble(&[curves("T01", 1.0), curves("T02", 2.0), curves("T03", 3.0)]).unwrap();
        // Offsets 1, 2, 3 times (j + 1): mean 2 (j + 1), sample SD (j + 1).
        for j in 0..12 {
            assert!((t.mean[7][j] - (2.0 * (j as f64 + 1.0) + 7.0)).abs() < 1e-12);
            assert!((t.sd[7][j] - (j as f64 + 1.0)).abs() < 1e-12 && (t.sd_mean[j] - (j as f64 + 1.0)).abs() < 1e-12);
        }
        assert_eq!(t.initial.posture.knee_flexion_deg, Some(12.0));
        assert_eq!(t.initial.velocity.pelvis_m_s, Some([2.0, 0.0, -1.0]));
        assert_eq!(t.initial.posture.hip_flexion_deg, None);
    }

    #[test]
    fn too_few_trials_another_subject_and_no_variation_are_errors() {
        let e = ensemble(&[curves("T01", 1.0), curves("T02", 2.0)]).unwrap_err().to_string();
        assert!(e.contains("2 trial(s) (S01 T01, S01 T02)") && e.contains("at least 3"), "{e}");
        let mut other = curves("T03", 3.0);
        other.subject = "S02".into();
        let e = ensemble(&[curves("T01", 1.0), curves("T02", 2.0), other]).unwrap_err().to_string();
        assert!(e.contains("T03 is S02's"), "{e}");
        let e = ensemble(&[curves("T01", 1.0), curves("T02", 1.0), curves("T03", 1.0)]).unwrap_err().to_string();
        assert!(e.contains("pelvis_somersault_deg has no between-trial variation"), "{e}");
    }
}
