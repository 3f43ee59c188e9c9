//! [`RemoteError`]: the errors of the bridge.

use thiserror::Error;

/// Every error of the bridge, each naming what was wrong.
#[derive(Debug, Error)]
pub enum RemoteError {
    /// A malformed endpoint.
    #[error(
        "{option}: {given:?} is not an endpoint: {why} (expected tcp/IP:PORT or tls/IP:PORT, e.g. tcp/127.0.0.1:7447)"
    )]
    Endpoint {
        /// The option that gave it.
        option: &'static str,
        /// What was given.
        given: String,
        /// What is wrong with it.
        why: String,
    },
    /// The link's security options do not fit together.
    #[error("{0}")]
    Security(String),
    /// A bad value of another option.
    #[error("{option}: {why}")]
    Option {
        /// The option.
        option: &'static str,
        /// What is wrong.
        why: String,
    },
    /// The other side refused the hello, or this side refused the other's.
    #[error("the plant's bridge refused this one: {}", .differences.join("; "))]
    Refused {
        /// What differs between the two sides.
        differences: Vec<String>,
    },
    /// No plant-side bridge answered the hello in time.
    #[error("no answer to the hello from the plant's bridge at {endpoint} within {waited_s} s")]
    NoHello {
        /// Where it was looked for.
        endpoint: String,
        /// How long, s.
        waited_s: u64,
    },
    /// Stopped by a signal before the link was up.
    #[error("stopped by a signal before the plant's bridge answered")]
    Stopped,
    /// The local plant went away before the run finished.
    #[error("the plant of run {0} is gone before it finished the run")]
    PlantGone(String),
    /// Zenoh failed.
    #[error("zenoh: {0}")]
    Zenoh(String),
    /// The scenario could not be loaded.
    #[error(transparent)]
    Scenario(#[from] plant::config::ConfigError),
    /// iceoryx2 failed.
    #[error(transparent)]
    Bridge(#[from] bridge::BridgeError),
    /// A file could not be written or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// A JSON document could not be written or read.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// A thread could not be started.
    #[error("cannot start thread {0}")]
    Thread(&'static str),
}

impl RemoteError {
    /// Wraps a Zenoh error.
    pub fn zenoh(e: impl std::fmt::Display) -> Self {
        RemoteError::Zenoh(e.to_string())
    }

    /// The process exit code: 2 for bad input and a refused hello, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            RemoteError::Endpoint { .. }
            | RemoteError::Security(_)
            | RemoteError::Option { .. }
            | RemoteError::Refused { .. }
            | RemoteError::Scenario(_) => 2,
            _ => 1,
        }
    }
}

impl From<bridge::NamespaceError> for RemoteError {
    fn from(e: bridge::NamespaceError) -> Self {
        RemoteError::Bridge(e.into())
    }
}
impl From<bridge::NodeError> for RemoteError {
    fn from(e: bridge::NodeError) -> Self {
        RemoteError::Bridge(e.into())
    }
}
impl From<bridge::OpenError> for RemoteError {
    fn from(e: bridge::OpenError) -> Self {
        RemoteError::Bridge(e.into())
    }
}
impl From<bridge::SenderError> for RemoteError {
    fn from(e: bridge::SenderError) -> Self {
        RemoteError::Bridge(e.into())
    }
}
impl From<bridge::ReceiverError> for RemoteError {
    fn from(e: bridge::ReceiverError) -> Self {
        RemoteError::Bridge(e.into())
    }
}
