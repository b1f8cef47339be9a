//! `stance-calibrate`: a subject's forward-dynamics model fitted to the
//! subject's recordings, as McLean et al. 2008 calibrate theirs (eq. 1,
//! Table 1).
//!
//! * [`targets`] — the ensemble mean and between-trial SD of the study's
//!   12 variables over the 200 ms after heel strike, from the subject's
//!   `model_coordinates`, `forces` and `events` tables, and the initial
//!   conditions at heel strike averaged over the trials;
//! * [`objective`] — eq. 1 on a muscle-driven simulation of the subject's
//!   model from those initial conditions, with the 60 stimulation
//!   parameters (12 groups × 5 nodes);
//! * [`fit`] — the annealing of the 60 parameters (parallel seeded chains),
//!   the fit per variable and each trial's prediction from its own initial
//!   conditions;
//! * [`checkpoint`] — each chain's progress in a file, so that a killed
//!   calibration restarts where it stopped and ends as an uninterrupted
//!   one.
//!
//! The diagnosis (`stance-diagnose`) calls these in-process: it recalibrates
//! the base model on each fold's training trials.

pub mod checkpoint;
pub mod fit;
pub mod objective;
pub mod targets;
