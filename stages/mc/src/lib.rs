//! `stance-mc`: McLean et al. 2008's Monte Carlo (§2.5) on calibrated
//! models, in-process on the engine.
//!
//! * [`series`] — the baseline and the six prescribed changes of initial
//!   contact (combined hip and knee flexion ±5°, hip internal rotation
//!   ±5°, its velocity ±100 °/s);
//! * [`experiment`] — each sample the calibrated model with its series'
//!   change, perturbed by the draw of its own stream (keyed by seed, model,
//!   series and sample: `stance_sim::perturb`, the code of the
//!   muscle-driven synthetic trials), simulated over the first 100 ms,
//!   reduced to its peak knee loads and injury flags; chunks of samples on
//!   rayon's threads; contiguous shards;
//! * [`table`] — the per-simulation rows as `mc_simulations` batches and
//!   back (for merging shards);
//! * [`summary`] — per series: injury counts and percentages, FD_A and
//!   M_Val's mean, SD and percentiles, in sample order.
//!
//! The Friedman test across series with models as blocks, and the
//! pairwise Wilcoxon tests with Holm's correction, are `stance-stats
//! friedman` on the summary tables (one writer per table); the report
//! draws Figs. 3–4 (`stance-report --mc-summary --mc-friedman`). Not here
//! yet: the engine's speed for the full study in 15 minutes, a step that
//! meets the convergence criterion (`proofs/convergence.sh`), Slurm array
//! shards.

pub mod experiment;
pub mod series;
pub mod summary;
pub mod table;
