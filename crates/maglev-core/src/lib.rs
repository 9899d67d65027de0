//! maglev-core: physics of maglev vehicle / flexible guideway interaction.
#![deny(missing_docs)]
// Numerical kernels index several arrays in step; index loops read better there.
#![allow(clippy::needless_range_loop)]

pub mod diagnostics;
pub mod guideway;
pub mod levitation;
pub mod motion;
pub mod paper;
pub mod problem;
pub mod ride;
pub mod simulation;
pub mod solver;
pub mod vehicle;
