//! `stance-kinematics`: segment poses from marker clusters and joint angles.
//!
//! The first pieces of issue 5 (kinematics on the real drop jumps):
//! [`pose`] fits each segment's cluster per frame (Söderkvist & Wedin 1993)
//! and [`jcs`] turns two segment frames into clinical joint angles (Grood &
//! Suntay 1983 with ISB axes). Marker sets, static calibration, joint centres
//! and the stage binary are not here yet.
//!
//! Linear algebra is nalgebra's (its 3×3 SVD and rotations are well tested;
//! the later inverse and forward dynamics need the same types).

pub mod jcs;
pub mod pose;

pub use nalgebra::{Matrix3, Vector3};
