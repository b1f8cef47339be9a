//! `stance-diagnose`: when a subject's simulation and recordings differ,
//! where, and (milestones to come) which physics the model left out.
//!
//! Built in milestones (the diagnosis issue); this is the first, **locate**:
//!
//! * [`folds`] — K-fold cross-validation over the subject's trials: the
//!   base model recalibrated to each fold's training trials (McLean et al.
//!   2008's eq. 1, in-process through `stance-calibrate`'s library), each
//!   held-out trial predicted from its own initial conditions;
//! * [`cluster`] — the one-sample permutation test over time clusters with
//!   the family-wise error controlled across every channel and sample
//!   (checked against MNE-Python);
//! * [`locate`] — the residual curves per channel in physical units and in
//!   floored between-trial SDs, the located windows and their signatures
//!   (direction, lag, dominant frequency);
//! * [`diagnosis`] — `diagnosis.json`;
//! * [`summary`] — a cohort's diagnoses per channel (`stance-diagnose
//!   summary`).
//!
//! **Not here yet**: the library of candidate physics, their fits,
//! cross-validated acceptance and the extended `model.toml` (so no window
//! is explained and `left_out` is always empty); the centre of pressure,
//! marker and EMG channels; the front door from a manifest of C3D files;
//! the benchmark on concealed effects. The JSON says so in `library`.

pub mod cluster;
pub mod diagnosis;
pub mod folds;
pub mod locate;
pub mod summary;

#[derive(Debug, thiserror::Error)]
pub enum DiagnoseError {
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Targets(#[from] stance_calibrate::targets::TargetError),
    #[error(transparent)]
    Fit(#[from] stance_calibrate::fit::FitError),
}
