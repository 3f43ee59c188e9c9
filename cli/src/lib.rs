//! The `rollout` command line: clap, the printing and the plots over the `analysis` library,
//! and the tooling the scripts call (probe, bench, soak, chaos and their reports).
#![deny(missing_docs)]

pub mod analysis;
pub mod bench;
pub mod chaos;
pub mod commands;
pub mod envelope;
pub mod ops;
pub mod plot;
pub mod probe;
pub mod simulate;
pub mod soak;
pub mod targets;
