//! The runtime's errors, and the exit code each maps to.

use std::path::PathBuf;

use plant::config::ConfigError;
use plant::dynamics::PlantError;

use crate::scenario::Scenario;

/// Why a run, or a process of one, stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum RuntimeError {
    /// A configuration file or override is invalid (exit code 2).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The plant could not be set up at the scenario's initial condition.
    #[error("setting up {scenario}: {source}")]
    PlantSetup {
        /// The scenario.
        scenario: String,
        /// Why.
        source: PlantError,
    },
    /// The transport to the peer processes failed: its own error (the `ipc` crate's
    /// `IpcError`), which this core does not know.
    #[error(transparent)]
    Transport(Box<dyn std::error::Error + Send + Sync + 'static>),
    /// The fixed-rate clock could not be set up.
    #[error(transparent)]
    Clock(#[from] bridge::clock::ClockError),
    /// The real-time setup was refused (require mode) or is invalid.
    #[error(transparent)]
    Rt(#[from] crate::rt::RtError),
    /// A file could not be written or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// The run log could not be written or read.
    #[error(transparent)]
    RunLog(#[from] crate::runlog::RunLogError),
    /// A report could not be serialized.
    #[error("serializing a report: {0}")]
    Json(#[from] serde_json::Error),
    /// A thread (recorder, pilot watch) could not be started.
    #[error("starting the {name} thread: {source}")]
    Thread {
        /// The thread's name.
        name: &'static str,
        /// Why.
        source: std::io::Error,
    },
    /// The recorder thread panicked.
    #[error("the recorder thread panicked")]
    RecorderPanicked,
}

impl RuntimeError {
    /// A plant set-up error of a scenario.
    pub fn plant_setup(sc: &Scenario, source: PlantError) -> Self {
        RuntimeError::PlantSetup {
            scenario: sc.name.clone(),
            source,
        }
    }

    /// 2 for bad input (a config or argument error), 1 for any other failure.
    pub fn exit_code(&self) -> u8 {
        exit_code(std::iter::once(self as &(dyn std::error::Error + 'static)))
    }
}

/// The exit code of an error chain: 2 if a configuration error is in it (bad input), else 1.
pub fn exit_code<'a>(mut chain: impl Iterator<Item = &'a (dyn std::error::Error + 'static)>) -> u8 {
    let config = |e: &(dyn std::error::Error + 'static)| {
        e.is::<ConfigError>() || matches!(e.downcast_ref(), Some(RuntimeError::Config(_)))
    };
    if chain.any(config) { 2 } else { 1 }
}
