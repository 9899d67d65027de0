//! maglev-core: physics of maglev vehicle / flexible guideway interaction.
#![deny(missing_docs)]

pub mod guideway;
pub mod levitation;
pub mod motion;
pub mod ride;
pub mod simulation;
pub mod solver;
pub mod vehicle;
