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
//!   simulation of it; [`subject`] — a subject's leg from anthropometrics
//!   (de Leva masses and inertias, scaled geometry, muscles and contacts);
//!   [`scenario`] — sidestep and drop-landing runs at 1 ms (`stance-sim run`).
//!
//! **Integrator choice** (`cargo bench -p stance-sim --bench leg`: the full
//! leg, 200 ms of stance; end-state error against Dormand–Prince at rtol
//! 1e-8 of the same model). Stiff contact friction and compliant tendons
//! hold explicit methods near 70 µs steps: Dormand–Prince at rtol 1e-4
//! takes ~2900 steps (≈ 230 ms, error 6e-7); symplectic Euler is stable at
//! 200 µs (≈ 13 ms, error 9e-3). Taking the contact implicitly and the
//! muscle states by Rosenbrock–Euler
//! ([`system::System::step_linearly_implicit`]) allows millisecond steps:
//! 0.5 ms ≈ 8.5 ms (error 5e-3), 1 ms ≈ 4.3 ms (1.5e-2), 2 ms ≈ 2.1 ms
//! (4.5e-2); with rigid tendons 2 ms ≈ 1.8 ms (8e-2). So: Dormand–Prince
//! for reference runs and calibration checks, linearly implicit Euler at
//! 0.5–1 ms for Monte Carlo. A step costs ≈ 16–21 µs: applied forces
//! ≈ 7 µs (muscles ≈ 4.5 µs), RNEA, CRBA, contact linearisation and the
//! 18×18 solve the rest. The 2 ms target is reached only at 2 ms
//! steps, where the end-state error is 2.6° (compliant) or 4.8° (rigid).

pub mod algorithms;
pub mod contact;
pub mod control;
pub mod integrate;
pub mod leg;
pub mod model;
pub mod muscle;
pub mod muscles;
pub mod scenario;
pub mod spatial;
pub mod subject;
pub mod synth;
pub mod system;
pub mod toml_model;
pub mod urdf;
pub mod wobbling;
