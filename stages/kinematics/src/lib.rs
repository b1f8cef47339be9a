//! `stance-kinematics`: segment poses from marker clusters and joint angles.
//!
//! [`markerset`] reads marker sets (TOML data: LASEM, Plug-in Gait lower body),
//! [`model`] calibrates a subject from the static trial (CAST landmarks,
//! Harrington hip centres, epicondyle/malleolus midpoints or Plug-in Gait's
//! chord function) and computes ISB anatomical frames and joint angles per
//! frame, [`pose`] fits each cluster (Söderkvist & Wedin 1993), [`jcs`]
//! gives clinical angles (Grood & Suntay 1983, ISB axes). The binary writes
//! the `joint_angles` table; velocities, events and inverse dynamics are
//! `stance-dynamics`' (`stance-id`).
//!
//! Linear algebra is nalgebra's (its 3×3 SVD and rotations are well tested;
//! the later inverse and forward dynamics need the same types).

pub mod inertia;
pub mod jcs;
pub mod markerset;
pub mod model;
pub mod pose;
pub mod poses;
pub mod subject;

pub use nalgebra::{Matrix3, Vector3};
