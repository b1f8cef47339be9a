//! `stance-dynamics`: inverse dynamics of the leg (issue 5, in progress).
//!
//! Here so far: segment inertial parameters ([`inertia`], de Leva 1996),
//! velocities and accelerations of sampled poses ([`derivatives`]), and the
//! Newton–Euler recursion from the ground up ([`newton_euler`]). Not yet:
//! the `stance-id` stage (ground-reaction assignment to the foot, joint
//! moments resolved in the distal segment's axes, power and energy), the
//! landing metrics, and the check against Pinocchio.

pub mod derivatives;
pub mod inertia;
pub mod landing;
pub mod limb;
pub mod newton_euler;
