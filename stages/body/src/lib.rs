//! `stance-body`: the multibody engine that simulations, calibration and
//! Monte Carlo run on. It knows nothing of subjects, scenarios or tables —
//! it depends on no other stance crate — so that every layer above calls
//! the same physics in-process.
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
//! * [`system`] — a simulated system as MuJoCo splits it: an immutable
//!   [`system::SystemModel`] (the multibody model, contact elements,
//!   wobbling masses), shared by reference across threads, a per-thread
//!   [`system::SystemData`] workspace that a step mutates, and
//!   [`system::System`], a simulation in progress; a step is a short list
//!   of named passes (kinematics, contact, passive forces, actuation,
//!   momentum rate, mass matrix, implicit assembly, solve, impulse,
//!   advance), and the second-order ROS2 step on the same passes;
//!   [`integrate`] —
//!   Dormand–Prince 5(4) with event location, and symplectic Euler.
//!
//! **Integrator choice** (`cargo bench -p stance-sim --bench leg`: the full
//! leg, 200 ms of stance; end-state error against Dormand–Prince at rtol
//! 1e-8 of the same model; quiet-machine medians, ±25 % on this shared VM).
//! Dormand–Prince at rtol 1e-4 takes ~330 steps (≈ 27 ms, error 3e-7);
//! symplectic Euler is stable at 200 µs (≈ 17 ms, error 7e-4). Taking the
//! contact, the controller and the muscle states implicitly
//! ([`system::System::step_linearly_implicit`]) allows millisecond steps:
//! 0.5 ms ≈ 7.9 ms (error 5e-3 rad), 1 ms ≈ 4.0 ms (8.5e-3), 2 ms ≈ 2.0 ms
//! (1.4e-2, 0.8°); with rigid tendons 2 ms ≈ 1.6 ms (2.8e-2). So:
//! Dormand–Prince for reference runs and calibration checks, linearly
//! implicit Euler at 0.5–2 ms for Monte Carlo (the synthetic cohorts use
//! 0.5 ms). A step is ≈ 171 k instructions (callgrind): the muscles ≈ 29 %
//! (path polynomials 13 %, contraction 8 %), the 18×18 solve 11 %, CRBA
//! 10 %, RNEA 8 %, contact evaluation and linearisation most of the rest.
//! The second-order step ([`system::System::step_rosenbrock2`], ROS2, a
//! Rosenbrock W-method on the same linearisation) costs about 1.5–1.7
//! Euler steps and is second order: in one run of the bench, ROS2 at
//! 0.25 / 0.5 / 1 / 2 ms took 49 / 22 / 10 / 5.3 ms (end-state error 3.5e-4,
//! 6.9e-4, 1.7e-3, 9.4e-3) where Euler took 24 / 13 / 7.3 / 3.5 ms (2.7e-3,
//! 5.0e-3, 8.5e-3, 1.4e-2); on the Monte Carlo's peak knee loads it meets
//! the step-size criterion at 0.25 ms where Euler meets it at no affordable
//! step (docs/measured.md), so the Monte Carlo uses it; calibration and
//! the synthetic cohorts keep Euler at 0.5 ms. Adaptive ROS2 steps
//! ([`system::System::advance_adaptive`]) are there for reference runs.
//! Friction's regularisation velocity (10 cm/s, see
//! [`contact::ContactParameters`]) is set by the step: with 1 cm/s the
//! stick–slip linearisation chattered at 0.5 ms steps.

pub mod algorithms;
pub mod contact;
pub mod integrate;
pub mod model;
pub mod muscle;
pub mod muscles;
pub mod spatial;
pub mod system;
pub mod toml_model;
pub mod urdf;
pub mod wobbling;
