//! Why a run log could not be written or read.

use std::path::{Path, PathBuf};

use super::format::{FORMAT_VERSION, PROFILE};

/// Why a run log could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum RunLogError {
    /// Reading or writing the file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The MCAP library refused a record while writing.
    #[error("{}: writing the run log: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: mcap::McapError,
    },
    /// The file is not an MCAP file, or is damaged.
    #[error("{}: not a readable run log ({problem})", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
    /// An MCAP file, but not one rollout wrote.
    #[error("{}: an MCAP file of profile `{profile}`, not a rollout run log (profile `{PROFILE}`)", path.display())]
    Foreign {
        /// The file.
        path: PathBuf,
        /// Its profile.
        profile: String,
    },
    /// A rollout log of another layout version.
    #[error("{}: run log format version {found}; this rollout reads version {FORMAT_VERSION} only (written by rollout {crate_version})", path.display())]
    Version {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: String,
        /// The crate version that wrote it.
        crate_version: String,
    },
    /// Something the log must hold is missing or malformed.
    #[error("{}: {problem}", path.display())]
    Incomplete {
        /// The file.
        path: PathBuf,
        /// What is missing.
        problem: String,
    },
    /// The writer thread could not be started.
    #[error("starting the run-log writer thread: {0}")]
    Thread(std::io::Error),
    /// The writer thread panicked.
    #[error("the run-log writer thread panicked")]
    Panicked,
}

impl RunLogError {
    /// [`RunLogError::Corrupt`] of the file `path`.
    pub(super) fn corrupt(path: &Path, problem: String) -> Self {
        RunLogError::Corrupt {
            path: path.to_path_buf(),
            problem,
        }
    }
}
