//! `stance-dynamics`: inverse dynamics of the landing leg (the `stance-id`
//! stage).
//!
//! * [`plates`] — the force plates of a `forces` table, which foot is over
//!   each loaded plate, the ground reaction on the landing foot per frame;
//! * [`derivatives`] — velocities and accelerations of sampled poses;
//! * [`newton_euler`] — one segment's proximal load from its distal load;
//! * [`limb`] — the leg from the ground up (de Leva 1996 segments from the
//!   subject model's `segment_parameters`): joint loads in the distal
//!   segment's axes, joint powers;
//! * [`landing`] — initial contact, the landing phase, Xu et al. 2024's
//!   outcome variables, the impulse–momentum body mass and the energy the
//!   body loses.
//!
//! Checked against Pinocchio on a leg it drives (`tests/pinocchio_truth.rs`).

pub mod derivatives;
pub mod landing;
pub mod limb;
pub mod newton_euler;
pub mod plates;
