//! maglev-core: physics of maglev vehicle / flexible guideway interaction.
#![deny(missing_docs)]

pub mod ride;
