//! maglev-core: physics of maglev vehicle / flexible guideway interaction.
//!
//! Data flow of a run, one way:
//!
//! ```text
//! scenario::Scenario ──► model::Model::new ──► simulation::Simulation::run ──► simulation::Record
//!  (validated input)     (assembly: guideway     (time loop: interaction      + simulation::Summary
//!                         modes, vehicle          prepare, solver step,        ──► ride::assess
//!                         matrices, laws,         failure check, recorder)
//!                         static equilibrium)
//! ```
//!
//! | module | physical concept |
//! |---|---|
//! | [`guideway`] | Euler-Bernoulli beam FE spans, structures, modes, static solutions |
//! | [`vehicle`] | moving forces, sprung mass, maglev multibody vehicle and its modes |
//! | [`levitation`] | EMS magnet force laws with gap control, operating points |
//! | [`interaction`] | where the vehicle meets the guideway: load points, gaps, surface |
//! | [`solver`] | generic coupled Newmark integration of blocks joined by connectors |
//! | [`scenario`] | everything a run needs |
//! | [`model`] | the assembled model and its recorded channels |
//! | [`simulation`] | the time loop, recorders, summary, failures |
//! | [`stability`] | the levitated vehicle (and guideway) linearised at rest: coils, controllers, eigenvalues |
//! | [`diagnostics`] | warnings about settings that make results suspect |
//! | [`ride`] | ride quality: Welch PSD, ISO 2631-1, Sperling, limit curves |
//! | [`motion`], [`problem`], [`paper`], [`linear`] | speed profiles (hold-ramp-cruise, segments, tables); input problems; the paper's numbers; eigenpairs of non-symmetric matrices |
//!
//! Units are SI throughout. Signs: guideway deflections are positive downward, vehicle
//! displacements positive upward, surface elevations positive upward (see [`interaction`]).
#![deny(missing_docs)]
// Numerical kernels index several arrays in step; index loops read better there.
#![allow(clippy::needless_range_loop)]

pub mod diagnostics;
pub mod guideway;
pub mod interaction;
pub mod levitation;
pub mod linear;
pub mod model;
pub mod motion;
pub mod paper;
pub mod problem;
pub mod ride;
pub mod scenario;
pub mod simulation;
pub mod solver;
pub mod stability;
pub mod vehicle;
