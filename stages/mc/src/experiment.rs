//! One model's Monte Carlo: each sample of each series is the calibrated
//! model with the series' prescribed change, perturbed by the draw of its
//! own stream ([`stance_sim::perturb`], keyed by (seed, model, series,
//! sample)), simulated over the window from heel strike, and reduced to
//! its peak knee loads ([`stance_sim::peaks`]) and injury flags.
//!
//! **Model key.** The model's place in the random streams is derived from
//! the subject's identifier (the first 8 bytes of its BLAKE3 hash), not
//! from its position in a cohort, so a subject draws the same
//! perturbations in any cohort and any run.
//!
//! **One model per series.** The series' model is prepared once; each
//! sample restarts it from its own initial state and stimulation
//! ([`Prepared::restart`], exactly the state `prepare` of the sample's
//! parameters starts from) and records only the knee loads, so a sample is
//! `stance_sim::scenario::run` of its parameters without building the leg
//! again (a test asserts the peaks equal, bit for bit).
//!
//! **Samples in parallel.** Samples are simulated in chunks of
//! [`CHUNK`], each chunk's samples on rayon's threads and collected in
//! sample order: a row depends only on its key, so the rows, and every
//! figure computed from them in order, are the same on any number of
//! threads and for any split of the samples into shards.

use rayon::prelude::*;
use stance_sim::peaks::{ACL_DRAWER_LIMIT_N, ACL_VALGUS_LIMIT_NM, KneeLoads, KneePeaks, peaks_of};
use stance_sim::perturb::{Multipliers, Perturbation, apply, draw, stream};
use stance_sim::scenario::{MuscleDrawer, Params, Prepared, Variability, knee_loads};

use crate::series::Series;

/// Samples simulated and written together.
pub const CHUNK: usize = 500;
/// The study's window: the first 100 ms of stance.
pub const WINDOW_S: f64 = 0.1;

/// One simulation's row.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub series: &'static str,
    pub sample: u64,
    pub perturbation: Perturbation,
    /// `None`: the simulation diverged (or could not start).
    pub peaks: Option<KneePeaks>,
}

/// The injury thresholds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    pub anterior_drawer_n: f64,
    pub valgus_nm: f64,
}

impl Default for Thresholds {
    fn default() -> Thresholds {
        Thresholds { anterior_drawer_n: ACL_DRAWER_LIMIT_N, valgus_nm: ACL_VALGUS_LIMIT_NM }
    }
}

impl Thresholds {
    /// (anterior drawer, valgus) injury flags of a row.
    pub fn flags(&self, p: &KneePeaks) -> (bool, bool) {
        (p.anterior_drawer_n > self.anterior_drawer_n, p.valgus_nm > self.valgus_nm)
    }
}

/// A model's experiment.
#[derive(Debug, Clone)]
pub struct Experiment {
    pub subject: String,
    pub base: Params,
    pub variability: Variability,
    pub scheme: Multipliers,
    pub seed: u64,
    pub window_s: f64,
    pub thresholds: Thresholds,
}

/// A series' prepared model.
pub struct SeriesModel {
    /// The calibrated model with the series' change, over the window.
    pub params: Params,
    pub prepared: Prepared,
    drawer: MuscleDrawer,
    knee: usize,
    knee_q: usize,
}

impl SeriesModel {
    /// The knee loads at every millisecond of the model at `params` (its
    /// initial conditions and stimulation; the model itself the series').
    pub fn loads(&self, params: &Params) -> Result<Vec<KneeLoads>, stance_sim::scenario::ScenarioError> {
        let (initial, stimulation) = self.prepared.restart(params)?;
        let mut data = self.prepared.sim.data.clone();
        let mut out = Vec::new();
        self.prepared.simulate_with(&stimulation, &initial, &mut data, |o| {
            let wrenches = o.system.joint_wrenches(o.time_s, o.state);
            let forces = o.system.actuation.as_ref().map_or_else(Vec::new, |a| a.outputs().to_vec());
            let flexion_deg = -o.state[self.knee_q].to_degrees();
            out.push(KneeLoads {
                time_s: o.time_s,
                knee: knee_loads(&wrenches[self.knee]),
                muscle_drawer: self.drawer.contributions(flexion_deg, &forces),
            });
        })?;
        Ok(out)
    }
}

/// The model's key in the random streams.
pub fn model_key(subject: &str) -> u64 {
    let h = blake3::hash(subject.as_bytes());
    u64::from_le_bytes(h.as_bytes()[..8].try_into().expect("8 bytes"))
}

impl Experiment {
    /// An experiment on a calibrated, muscle-driven model whose parameter
    /// file carries the subject's between-trial variability.
    pub fn new(
        subject: &str,
        base: Params,
        scheme: Multipliers,
        seed: u64,
        window_s: f64,
        thresholds: Thresholds,
    ) -> Result<Experiment, String> {
        if base.control.is_some() {
            return Err(
                "the model has a `control` section: Monte Carlo perturbs a calibrated, muscle-driven model (stance-calibrate run)".into()
            );
        }
        let variability = base.variability.clone().ok_or_else(|| {
            "the model has no `variability` (the between-trial SDs at heel strike that Monte Carlo perturbs with): use a file of stance-calibrate run, or add them".to_string()
        })?;
        stance_sim::perturb::check(&variability)?;
        let d = draw(&variability, scheme, &mut stream(0, 0, 0, 0));
        let any = d
            .posture_deg
            .iter()
            .chain(&d.joint_rates_deg_s)
            .chain(&d.pelvis_velocity_m_s)
            .chain(&d.pelvis_deg)
            .chain(&d.pelvis_angular_velocity_deg_s)
            .any(|x| *x != 0.0);
        if !any {
            return Err("the model's `variability` has every SD zero: the initial conditions would not be perturbed".into());
        }
        if !(window_s > 0.0 && window_s <= 0.5) {
            return Err(format!("window {window_s} s: expected more than 0 and at most 0.5 s"));
        }
        if !(thresholds.anterior_drawer_n > 0.0 && thresholds.valgus_nm > 0.0) {
            return Err(format!("thresholds {thresholds:?}: expected positive loads"));
        }
        Ok(Experiment { subject: subject.to_string(), base, variability, scheme, seed, window_s, thresholds })
    }

    /// The series' model: the calibrated one with the series' change,
    /// prepared once (a model or change the scenario refuses is an error
    /// here rather than a column of diverged samples).
    pub fn series_model(&self, s: &Series) -> Result<SeriesModel, String> {
        let mut params = crate::series::apply(&self.base, s)?;
        params.duration_s = Some(self.window_s);
        let prepared = stance_sim::scenario::prepare(&params).map_err(|e| format!("series {}: {e}", s.name))?;
        let drawer = MuscleDrawer::new(prepared.sim.muscles.muscles());
        let j = stance_sim::leg::joints(&prepared.sim.system.model);
        let knee_q = prepared.sim.system.model.joints[j.knee].idx_q;
        Ok(SeriesModel { params, prepared, drawer, knee: j.knee, knee_q })
    }

    /// One sample of a series (`model` from [`Experiment::series_model`]).
    pub fn simulate(&self, s: &Series, model: &SeriesModel, sample: u64) -> Row {
        let mut rng = stream(self.seed, model_key(&self.subject), s.key, sample);
        let perturbation = draw(&self.variability, self.scheme, &mut rng);
        let params = apply(&model.params, &perturbation);
        let peaks = model.loads(&params).ok().and_then(|l| peaks_of(&l, self.window_s));
        Row { series: s.name, sample, perturbation, peaks }
    }

    /// Samples `range` of a series (`model` from
    /// [`Experiment::series_model`]), in chunks of [`CHUNK`] on rayon's
    /// threads; `each` gets every chunk's rows in sample order.
    pub fn run_series(
        &self,
        s: &Series,
        model: &SeriesModel,
        range: std::ops::Range<u64>,
        mut each: impl FnMut(Vec<Row>) -> Result<(), String>,
    ) -> Result<(), String> {
        let mut start = range.start;
        while start < range.end {
            let end = (start + CHUNK as u64).min(range.end);
            let rows: Vec<Row> = (start..end).into_par_iter().map(|k| self.simulate(s, model, k)).collect();
            each(rows)?;
            start = end;
        }
        Ok(())
    }
}

/// The samples of shard `i` of `n` (from 1) of `samples`: contiguous, in
/// order, sizes differing by at most one.
pub fn shard_range(samples: u64, i: u64, n: u64) -> std::ops::Range<u64> {
    let (base, extra) = (samples / n, samples % n);
    let start = (i - 1) * base + (i - 1).min(extra);
    let len = base + u64::from(i <= extra);
    start..start + len
}

/// Parse `I/N` (1 ≤ I ≤ N).
pub fn parse_shard(s: &str) -> Result<(u64, u64), String> {
    let bad = || format!("--shard `{s}`: expected I/N with 1 <= I <= N, e.g. 3/8");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (u64, u64) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if i == 0 || n == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_the_samples_once_in_order() {
        for (samples, n) in [(10u64, 3u64), (5000, 7), (2, 4), (7, 1)] {
            let mut next = 0;
            for i in 1..=n {
                let r = shard_range(samples, i, n);
                assert_eq!(r.start, next);
                next = r.end;
            }
            assert_eq!(next, samples);
        }
        assert_eq!(parse_shard("3/8").unwrap(), (3, 8));
        for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_model_key_depends_on_the_subject_only() {
        assert_eq!(model_key("S01"), model_key("S01"));
        assert_ne!(model_key("S01"), model_key("S02"));
    }
}
