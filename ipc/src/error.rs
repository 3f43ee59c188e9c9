//! The transport's errors: [`IpcError`] (the plant's side and the programs) and [`PeerError`]
//! (a peer process's loop), and the exit code each maps to.

use std::path::PathBuf;

use bridge::BridgeError;
use runtime::error::RuntimeError;

/// Why a process of a run, or the plant's side of its services, stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum IpcError {
    /// An error of the core: a config (exit code 2), the plant, a file, the tick loop.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// A transport error.
    #[error(transparent)]
    Bridge(#[from] BridgeError),
    /// The run id is not a valid namespace.
    #[error(transparent)]
    Namespace(#[from] bridge::NamespaceError),
    /// A peer process's loop failed.
    #[error(transparent)]
    Peer(#[from] PeerError),
    /// The pilot or gust did not connect in time.
    #[error("{missing} did not connect within {waited_ms} ms")]
    PeersMissing {
        /// Who is missing.
        missing: String,
        /// How long the plant waited, ms.
        waited_ms: u128,
    },
    /// SIGINT or SIGTERM reached the plant while it waited for its peers to connect.
    #[error("stopped by signal after {waited_ms} ms of waiting for the pilot and gust to connect")]
    StoppedBeforeStart {
        /// The signal, when the stop latch saw its number.
        signal: Option<i32>,
        /// How long the plant had waited, ms.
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
        program: PathBuf,
        /// What went wrong.
        problem: String,
    },
}

impl IpcError {
    /// 2 for bad input (a configuration error is in the chain), 128 + n for a stop by signal n
    /// before the run began (SIGTERM when its number was not seen), 1 for any other failure.
    pub fn exit_code(&self) -> u8 {
        match self {
            IpcError::Runtime(e) => e.exit_code(),
            IpcError::StoppedBeforeStart { signal, .. } => {
                128 + signal.unwrap_or(libc::SIGTERM) as u8
            }
            _ => 1,
        }
    }
}

/// A transport error seen through the core's [`runtime::tick::Peers`] becomes the core's
/// `Transport` error; a core error comes back as it was.
impl From<IpcError> for RuntimeError {
    fn from(e: IpcError) -> Self {
        match e {
            IpcError::Runtime(e) => e,
            e => RuntimeError::Transport(Box::new(e)),
        }
    }
}

/// Why a peer process stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum PeerError {
    /// A transport error.
    #[error(transparent)]
    Bridge(#[from] BridgeError),
    /// The run id is not valid.
    #[error(transparent)]
    Namespace(#[from] bridge::NamespaceError),
    /// The plant published nothing within the timeout.
    #[error(
        "no plant state for {timeout_ms} ms after tick {last_tick:?}: the plant is dead or stalled"
    )]
    PlantSilent {
        /// The timeout, ms.
        timeout_ms: u64,
        /// The last tick seen, if any.
        last_tick: Option<u64>,
    },
    /// The plant's node disappeared.
    #[error("the plant process of run `{0}` is gone")]
    PlantGone(String),
    /// The WaitSet failed.
    #[error("waitset: {0}")]
    WaitSet(String),
    /// The timing report could not be written.
    #[error("writing {path}: {source}")]
    Report {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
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
from_port_errors!(IpcError: bridge::NodeError, bridge::OpenError, bridge::SenderError, bridge::ReceiverError);
from_port_errors!(PeerError: bridge::NodeError, bridge::OpenError, bridge::SenderError, bridge::ReceiverError);

/// The core's own errors convert through [`RuntimeError`], so `?` works on any core call.
macro_rules! via_runtime {
    ($($t:ty),*) => {
        $(impl From<$t> for IpcError {
            fn from(e: $t) -> Self {
                IpcError::Runtime(RuntimeError::from(e))
            }
        })*
    };
}
via_runtime!(
    plant::config::ConfigError,
    runtime::rt::RtError,
    runtime::runlog::RunLogError,
    bridge::clock::ClockError,
    serde_json::Error
);

#[cfg(test)]
mod tests {
    use super::*;

    /// A config error keeps exit code 2 through the transport's error; any transport error
    /// is 1; a transport error through the core's loop and back is still the transport's.
    #[test]
    fn exit_codes_follow_the_kind_of_error() {
        let config = IpcError::from(plant::config::ConfigError::Key {
            file: "scenario.toml".into(),
            key: "dt_s".into(),
            problem: "must be > 0".into(),
        });
        assert_eq!(config.exit_code(), 2);
        let missing = IpcError::PeersMissing {
            missing: "pilot".into(),
            waited_ms: 20,
        };
        let text = missing.to_string();
        assert_eq!(missing.exit_code(), 1);
        let stopped = |signal| IpcError::StoppedBeforeStart {
            signal,
            waited_ms: 5,
        };
        assert_eq!(stopped(Some(libc::SIGINT)).exit_code(), 130);
        assert_eq!(stopped(None).exit_code(), 143);
        let through_core = IpcError::from(RuntimeError::from(missing));
        assert_eq!(through_core.exit_code(), 1);
        assert_eq!(through_core.to_string(), text);
        assert!(matches!(
            RuntimeError::from(config),
            RuntimeError::Config(_)
        ));
    }
}
