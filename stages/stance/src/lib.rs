//! `stance`, the orchestrator: runs a declarative `pipeline.toml` over a
//! cohort, make-style.
//!
//! Data flow: [`pipeline`] parses the file, [`cohort`] the manifest,
//! [`graph`] expands stages into tasks (per trial, per subject, or once) and
//! checks the graph, [`state`] knows what each completed task was run with,
//! and [`exec`] runs what is stale. The orchestrator knows stages only as
//! commands: it never links stage code, so a user's script is a stage like
//! any of ours.
//!
//! The bundled synthetic cohort is made by `stance-sim synth` (crate
//! `stance-sim`, module `synth`).

pub mod cohort;
pub mod dot;
pub mod exec;
pub mod graph;
pub mod pipeline;
pub mod state;
pub mod template;
