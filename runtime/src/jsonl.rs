//! JSON-lines files (one JSON object a line, blank lines skipped): the launcher's restart log,
//! the chaos injector's log, the soak's windows.

use std::path::{Path, PathBuf};

use thiserror::Error;

/// Why a JSON or JSON-lines report could not be read or written.
#[derive(Debug, Error)]
pub enum ReportFileError {
    /// The file could not be read.
    #[error("reading {}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A line (or the whole file) is not the JSON expected.
    #[error("parsing {}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: serde_json::Error,
    },
    /// Writing a report failed.
    #[error(transparent)]
    Write(#[from] std::io::Error),
    /// A report could not be serialized.
    #[error(transparent)]
    Serialize(#[from] serde_json::Error),
}

/// Reads `path` whole.
pub fn read_text(path: &Path) -> Result<String, ReportFileError> {
    std::fs::read_to_string(path).map_err(|source| ReportFileError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads one JSON value from `path`.
pub fn read_json<T: for<'de> serde::Deserialize<'de>>(path: &Path) -> Result<T, ReportFileError> {
    let text = read_text(path)?;
    serde_json::from_str(&text).map_err(|source| ReportFileError::Parse {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads a JSON-lines file: one value per non-blank line.
pub fn lines<T: for<'de> serde::Deserialize<'de>>(path: &Path) -> Result<Vec<T>, ReportFileError> {
    let text = read_text(path)?;
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            serde_json::from_str(l).map_err(|source| ReportFileError::Parse {
                path: path.to_path_buf(),
                source,
            })
        })
        .collect()
}
