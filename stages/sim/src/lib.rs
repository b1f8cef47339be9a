//! `stance-sim`: scenarios on the engine ([`stance_body`]) and the
//! optimiser that fits them — the library that calibration, Monte Carlo and
//! diagnosis call in-process.
//!
//! * [`leg`] — McLean et al. 2008's right-leg model (`data/models/`: 12
//!   DoF, 91 foot contacts, wobbling masses, the 31 Gait2392 muscles) and a
//!   stance simulation of it at a posture;
//! * [`subject`] — a subject's leg from anthropometrics (de Leva masses and
//!   inertias, scaled geometry, muscles and contacts);
//! * [`control`] — the landing controller (joint-space tracking, taken
//!   implicitly);
//! * [`limits`] — joint-range limits (passive moments at the ends of the
//!   normal ranges of motion), for muscle-driven models;
//! * [`moments`] — a simulation's joint moments by source (muscles, limits,
//!   reserve: the controller) and the reserve's share of the net moment;
//! * [`scenario`] — sidestep and drop-landing runs at 1 ms (`stance-sim
//!   run`): [`scenario::prepare`] and [`scenario::Prepared::simulate`];
//! * [`ik`] — inverse kinematics of the subject's scaled leg to markers:
//!   the model's own 12 coordinates (`stance-sim ik`, `model_coordinates`);
//! * [`initial`] — initial conditions from a recording (the model's
//!   coordinates or the joint angles);
//! * [`anneal`] — simulated annealing with adaptive steps (Corana et al.
//!   1987, Goffe et al. 1994: McLean et al. 2008's fitting method);
//!   [`sidestep`] — the typical sidestep strategy fitted with it to
//!   published ranges (`stance-sim tune-sidestep`);
//! * [`random`] — the deterministic random streams of the optimiser and
//!   the synthetic cohorts.

pub mod anneal;
pub mod control;
pub mod ik;
pub mod initial;
pub mod leg;
pub mod limits;
pub mod moments;
pub mod peaks;
pub mod perturb;
pub mod random;
pub mod scenario;
pub mod sidestep;
pub mod subject;
