//! `stance-sim`: the forward-dynamics engine (issue 8) that calibration and
//! Monte Carlo will run.
//!
//! * [`spatial`] — spatial algebra (motions, forces, transforms, inertias),
//!   Pinocchio's [linear; angular] conventions;
//! * [`model`] — the immutable tree of joints (revolute, prismatic, free;
//!   universal and spherical as Cardan chains) and bodies, q ⊕ v, q̇(v);
//! * [`algorithms`] — forward kinematics, RNEA (with the full spatial force
//!   transmitted across each joint), CRBA, ABA, point kinematics and
//!   Jacobians, on a reusable [`algorithms::Data`] workspace (no allocation
//!   per call); matches Pinocchio 4.1.0 to ~1e-15;
//! * [`urdf`], [`toml_model`] — models from URDF and our TOML format;
//! * [`muscle`] — three-element Hill muscles (Thelen 2003 curves, compliant
//!   or rigid tendon, activation dynamics, stimulation nodes); [`muscles`]
//!   — the 31 Gait2392 right-leg muscles in 12 groups with OpenSim-fitted
//!   length polynomials;
//! * [`contact`] — Hunt–Crossley point contact with regularised friction;
//!   [`wobbling`] — wobbling masses;
//! * [`system`] — the model with contacts, wobbling masses and actuation as
//!   an ODE; [`integrate`] — Dormand–Prince 5(4) with event location, and
//!   symplectic Euler; [`leg`] — seed 000's right-leg model and a stance
//!   simulation of it.
//!
//! **Integrator choice** (`cargo bench -p stance-sim --bench leg`, the full
//! leg, 200 ms): stiff contact keeps any explicit method near 50–100 µs
//! steps. Dormand–Prince at rtol 1e-4 takes ~2800 steps (≈ 250 ms here,
//! end-state error 1e-5); symplectic Euler at 200 µs is stable and ~15×
//! faster (≈ 17 ms) with a 1e-2 end-state error, at 50 µs ≈ 65 ms and 9e-4.
//! Use Dormand–Prince for reference and calibration, symplectic Euler for
//! Monte Carlo screening; a linearly implicit contact step (not here yet)
//! is the way to the 2 ms target.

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
