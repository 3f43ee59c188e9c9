//! The `rollout` command line as a library: analysis, batch simulation, plots.
#![deny(missing_docs)]

pub mod analysis;
pub mod bench;
pub mod chaos;
pub mod commands;
pub mod envelope;
pub mod ops;
pub mod plot;
pub mod probe;
pub mod range;
pub mod simulate;
pub mod soak;
