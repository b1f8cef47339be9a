//! `stance-diagnose`: when a subject's simulation and recordings differ,
//! where, and (milestones to come) which physics the model left out.
//!
//! Built in milestones (the diagnosis issue); here are the first two,
//! **locate** and **candidates**:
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
//! * [`candidates`] — the library of candidate physics, each exactly the
//!   base at its null;
//! * [`simplex`], [`extend`] — each candidate fitted per fold jointly with
//!   the stimulation, and on every trial, with its held-out predictions;
//! * [`accept`], [`explain`] — held-out scores against the base given the
//!   same refit, the paired test (checked against SciPy), Holm's
//!   correction, the verdict (accepted, ambiguous, unexplained);
//! * [`diagnosis`] — `diagnosis.json`;
//! * [`summary`] — a cohort's diagnoses per channel (`stance-diagnose
//!   summary`).
//!
//! **Not here yet**: the other candidates (heel pad, toe joint,
//! plate offset, electromechanical delay, end-range stiffness, segment
//! inertia, tendon compliance, a knee ab/adduction DoF, soft-tissue
//! artefact), combining accepted candidates; the centre of pressure,
//! marker and EMG channels; the front door from a manifest of C3D files;
//! the benchmark on concealed effects.

pub mod accept;
pub mod benchmark;
pub mod candidates;
pub mod chain;
pub mod cluster;
pub mod diagnosis;
pub mod explain;
pub mod extend;
pub mod folds;
pub mod locate;
pub mod power;
pub mod simplex;
pub mod size;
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
