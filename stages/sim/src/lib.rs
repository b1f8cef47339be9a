//! `stance-sim`: the forward-dynamics engine (issue 8).
//!
//! * [`spatial`] — spatial algebra (motions, forces, transforms, inertias);
//! * [`model`] — the immutable tree of joints and bodies;
//! * [`algorithms`] — forward kinematics, RNEA, CRBA, ABA, point Jacobians,
//!   on a reusable [`algorithms::Data`] workspace;
//! * [`urdf`], [`toml_model`] — models from URDF and our TOML format.

pub mod algorithms;
pub mod contact;
pub mod integrate;
pub mod leg;
pub mod model;
pub mod muscle;
pub mod muscles;
pub mod spatial;
pub mod system;
pub mod toml_model;
pub mod urdf;
pub mod wobbling;
