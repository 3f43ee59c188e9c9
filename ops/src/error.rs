//! Why a measurement, a report or the chaos injector stopped, and what kind of stop it was.

use std::path::PathBuf;

use bridge::BridgeError;
use ipc::PeerError;
use plant::config::ConfigError;
use plant::dynamics::PlantError;
use runtime::error::RuntimeError;
use runtime::jsonl::ReportFileError;
use runtime::rt::RtError;
use thiserror::Error;

/// The error of every fallible function of the ops library.
#[derive(Debug, Error)]
pub enum OpsError {
    /// A configuration file or override is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// An option is missing, out of range or given where it does not apply.
    #[error("{0}")]
    Usage(String),
    /// A transport error (the probe's iceoryx2 ping-pong and chain).
    #[error(transparent)]
    Bridge(#[from] BridgeError),
    /// The fixed-rate clock could not be set up.
    #[error(transparent)]
    Clock(#[from] bridge::clock::ClockError),
    /// A real-time setting was refused (require mode) or is invalid; `what` says whose.
    #[error("{what}")]
    Rt {
        /// Whose setting, e.g. `real-time setup of the probe's pilot`.
        what: String,
        /// Why.
        source: RtError,
    },
    /// An answering process's loop failed.
    #[error(transparent)]
    Peer(#[from] PeerError),
    /// A run's own error (its timing files, its scenario).
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// A report file of a run (a JSON-lines file, a timing report) could not be read.
    #[error(transparent)]
    ReportFile(#[from] ReportFileError),
    /// A file or process operation failed; `what` names it and its path.
    #[error("{what}")]
    Io {
        /// What was being done, e.g. `writing out/bench.md`.
        what: String,
        /// Why.
        source: std::io::Error,
    },
    /// A JSON file did not parse.
    #[error("parsing {}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// Why.
        source: serde_json::Error,
    },
    /// A result could not be serialized.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// The plant of a scenario could not be set up.
    #[error("setting up {scenario}")]
    PlantSetup {
        /// The scenario's name.
        scenario: String,
        /// Why.
        source: PlantError,
    },
    /// A measurement failed: an answering process that exited early, did not connect or did
    /// not answer.
    #[error("{0}")]
    Probe(String),
    /// A file of a run is missing something or malformed, or a figure was not measured.
    #[error("{0}")]
    Data(String),
    /// The chaos injector's run did not start: its pid files never appeared.
    #[error("no run in {}: OUT/pids/plant, pilot and gust did not appear within {waited_s} s", out.display())]
    NoRun {
        /// The run's output directory.
        out: PathBuf,
        /// How long the injector waited, s.
        waited_s: u64,
    },
    /// The chaos injector was stopped by a signal (it resumed what it held stopped first).
    #[error("stopped by signal {signal} after {faults} faults; log {}", log.display())]
    Stopped {
        /// The signal.
        signal: i32,
        /// Faults injected before it.
        faults: u64,
        /// The injection log.
        log: PathBuf,
    },
}

/// What kind of stop an [`OpsError`] is: the `rollout` command exits 2, 1 or 128 + the signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OpsErrorKind {
    /// The input is at fault: a config or an option.
    BadInput,
    /// A measurement, a run or a file operation failed.
    Failed,
    /// Stopped by this signal.
    Signal(i32),
}

impl OpsError {
    /// The kind of this error, decided by its variant (and a wrapped runtime error's own).
    pub fn kind(&self) -> OpsErrorKind {
        match self {
            OpsError::Config(_) | OpsError::Usage(_) => OpsErrorKind::BadInput,
            OpsError::Runtime(e) if e.exit_code() == 2 => OpsErrorKind::BadInput,
            OpsError::Stopped { signal, .. } => OpsErrorKind::Signal(*signal),
            OpsError::Bridge(_)
            | OpsError::Clock(_)
            | OpsError::Rt { .. }
            | OpsError::Peer(_)
            | OpsError::Runtime(_)
            | OpsError::ReportFile(_)
            | OpsError::Io { .. }
            | OpsError::Parse { .. }
            | OpsError::Json(_)
            | OpsError::PlantSetup { .. }
            | OpsError::Probe(_)
            | OpsError::Data(_)
            | OpsError::NoRun { .. } => OpsErrorKind::Failed,
        }
    }

    /// Whether the input is at fault (a config or an option).
    pub fn is_bad_input(&self) -> bool {
        self.kind() == OpsErrorKind::BadInput
    }

    /// An [`OpsError::Io`] of `what` (its path named in it).
    pub(crate) fn io(what: impl Into<String>, source: std::io::Error) -> Self {
        OpsError::Io {
            what: what.into(),
            source,
        }
    }

    /// An [`OpsError::Rt`] of `what`.
    pub(crate) fn rt(what: impl Into<String>, source: RtError) -> Self {
        OpsError::Rt {
            what: what.into(),
            source,
        }
    }
}

/// Each port's own error converts into the one transport variant, so `?` works on any port call.
macro_rules! from_port_errors {
    ($($t:ty),*) => {
        $(impl From<$t> for OpsError {
            fn from(e: $t) -> Self {
                OpsError::Bridge(BridgeError::from(e))
            }
        })*
    };
}
from_port_errors!(
    bridge::NamespaceError,
    bridge::NodeError,
    bridge::OpenError,
    bridge::SenderError,
    bridge::ReceiverError
);

/// An error and its sources on one line, joined by `: ` (as the `rollout` command prints an
/// error): the reason a report gives for a figure it could not measure.
pub fn chain(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}

/// The result of the ops library.
pub type Result<T, E = OpsError> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_variant_says_its_kind() {
        let config = ConfigError::Override {
            text: "x=1".into(),
            problem: "no such key".into(),
        };
        assert_eq!(OpsError::from(config).kind(), OpsErrorKind::BadInput);
        assert!(OpsError::Usage("--gap-s takes two numbers".into()).is_bad_input());
        let stopped = OpsError::Stopped {
            signal: libc::SIGTERM,
            faults: 3,
            log: "out/chaos_log.jsonl".into(),
        };
        assert_eq!(stopped.kind(), OpsErrorKind::Signal(libc::SIGTERM));
        assert_eq!(
            stopped.to_string(),
            "stopped by signal 15 after 3 faults; log out/chaos_log.jsonl"
        );
        let io = std::io::Error::from(std::io::ErrorKind::NotFound);
        assert_eq!(
            OpsError::io("reading out/floor.json", io).kind(),
            OpsErrorKind::Failed
        );
        assert_eq!(
            OpsError::Probe("the probe's pong process exited early".into()).kind(),
            OpsErrorKind::Failed
        );
        let bad_scenario = RuntimeError::Config(ConfigError::Override {
            text: "x".into(),
            problem: "y".into(),
        });
        assert!(OpsError::from(bad_scenario).is_bad_input());
        assert!(!OpsError::from(RuntimeError::RecorderPanicked).is_bad_input());
    }
}
