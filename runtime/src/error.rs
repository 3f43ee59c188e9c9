//! The runtime's errors, and the exit code each maps to.

use std::path::PathBuf;

use bridge::BridgeError;
use plant::config::ConfigError;
use plant::dynamics::PlantError;

use crate::answer::PeerError;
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
    /// A transport error.
    #[error(transparent)]
    Bridge(#[from] BridgeError),
    /// The run id is not a valid namespace.
    #[error(transparent)]
    Namespace(#[from] bridge::NamespaceError),
    /// The fixed-rate clock could not be set up.
    #[error(transparent)]
    Clock(#[from] bridge::clock::ClockError),
    /// The real-time setup was refused (require mode) or is invalid.
    #[error(transparent)]
    Rt(#[from] crate::rt::RtError),
    /// A peer process's loop failed.
    #[error(transparent)]
    Peer(#[from] PeerError),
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
    /// The pilot or gust did not connect in time.
    #[error("{missing} did not connect within {waited_ms} ms")]
    PeersMissing {
        /// Who is missing.
        missing: String,
        /// How long the plant waited, ms.
        waited_ms: u128,
    },
    /// Lockstep: a peer sent nothing for a tick within the timeout.
    #[error("the {role} process sent nothing for tick {tick} within {waited_ms} ms ({})", if *.alive { "it is alive but silent" } else { "its node is gone: it died or exited" })]
    PeerSilent {
        /// `pilot` or `gust`.
        role: &'static str,
        /// The tick it did not answer.
        tick: u64,
        /// How long the plant waited, ms.
        waited_ms: u128,
        /// Whether its node was still alive.
        alive: bool,
    },
    /// A pilot program a replay started could not be started or did not end well.
    #[error("the pilot program {}: {problem}", program.display())]
    PilotProgram {
        /// The program.
        program: std::path::PathBuf,
        /// What went wrong.
        problem: String,
    },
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

/// Each port's own error converts into the one transport variant, so `?` works on any port call.
macro_rules! from_port_errors {
    ($target:ty: $($t:ty),*) => {
        $(impl From<$t> for $target {
            fn from(e: $t) -> Self {
                Self::Bridge(BridgeError::from(e))
            }
        })*
    };
}
from_port_errors!(RuntimeError: bridge::NodeError, bridge::OpenError, bridge::SenderError, bridge::ReceiverError);
from_port_errors!(PeerError: bridge::NodeError, bridge::OpenError, bridge::SenderError, bridge::ReceiverError);
