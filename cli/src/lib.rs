//! The `rollout` command: clap, the printing and the plots over the `analysis` library and the
//! `ops` tooling (the command bodies are in `commands`).
#![deny(missing_docs)]

pub mod analysis;
pub mod args;
pub mod commands;
pub mod crosswind_limit;
pub mod envelope;
pub mod exit;
pub mod launcher;
pub mod plot;
pub mod reports;
pub mod simulate;
