//! Why an analysis could not be carried out, and whether that was the input's fault.

use std::path::PathBuf;

use pilot_model::margin::MarginError;
use plant::config::ConfigError;
use plant::dynamics::PlantError;
use plant::linear::LinearError;
use runtime::error::RuntimeError;
use thiserror::Error;

use crate::envelope::ReadError;
use crate::range::RangeError;

/// The error of every fallible function of the analysis library.
#[derive(Debug, Error)]
pub enum AnalysisError {
    /// A configuration file or `--set` override is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A range (`--from --to --step`) is invalid; `what` names it as given.
    #[error("{what}")]
    Range {
        /// The range's arguments as given, e.g. `--from 0 --to 1 --step 0`.
        what: String,
        /// Why it was refused.
        source: RangeError,
    },
    /// An argument is invalid: a malformed `--vary` or `--shard`, a key varied twice, options
    /// that do not go together. `arg` names it as given.
    #[error("`{arg}`: {problem}")]
    Argument {
        /// The argument as given.
        arg: String,
        /// What is wrong and what is allowed.
        problem: String,
    },
    /// An option that is missing, or given where it does not apply.
    #[error("{0}")]
    Usage(&'static str),
    /// A number given to an option is outside what it takes.
    #[error("{option} must be {allowed} (got {value})")]
    OutOfRange {
        /// The option, e.g. `--xn-main-ft`.
        option: &'static str,
        /// The values allowed.
        allowed: &'static str,
        /// The value given.
        value: f64,
    },
    /// `rollout pilot-loop` of a pilot whose rudder does not fly the centerline.
    #[error(
        "{}: the pilot's rudder is locked (rudder.centerline = false): no centerline loop",
        pilot.display()
    )]
    RudderLocked {
        /// The pilot file.
        pilot: PathBuf,
    },
    /// The linear model cannot be built at the condition asked for.
    #[error(transparent)]
    Linear(#[from] LinearError),
    /// The plant has no steady roll to linearize about.
    #[error(transparent)]
    Plant(#[from] PlantError),
    /// The pilot's loop has no margins.
    #[error(transparent)]
    Margin(#[from] MarginError),
    /// Loading or running a scenario failed.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// A `--vary` key's first or last value could not be loaded.
    #[error("--vary {arg}")]
    Vary {
        /// The key and value, `KEY=VALUE`.
        arg: String,
        /// Why.
        source: RuntimeError,
    },
    /// One run of a grid failed.
    #[error("running {overrides:?}")]
    Case {
        /// The run's overrides.
        overrides: Vec<String>,
        /// Why.
        source: RuntimeError,
    },
    /// An envelope directory could not be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// Shards that do not make one grid.
    #[error("{0}")]
    Merge(String),
    /// A directory could not be created.
    #[error("creating {}", path.display())]
    CreateDir {
        /// The directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A file could not be written.
    #[error("writing {}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A result could not be serialized.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// A parallel map ended with a case that neither returned nor failed.
    #[error("a case stopped without a result")]
    CaseLost,
}

impl AnalysisError {
    /// Whether the input is at fault (a config, a range, a missing, conflicting or
    /// out-of-range option, a condition the model does not cover, shards chosen that are not
    /// one grid): the `rollout` command exits 2 for these, 1 for the rest (a run, a write, the
    /// plant's set-up, or the files an earlier run left, missing or malformed).
    pub fn is_bad_input(&self) -> bool {
        match self {
            AnalysisError::Config(_)
            | AnalysisError::Range { .. }
            | AnalysisError::Argument { .. }
            | AnalysisError::Usage(_)
            | AnalysisError::OutOfRange { .. }
            | AnalysisError::RudderLocked { .. }
            | AnalysisError::Margin(_)
            | AnalysisError::Merge(_) => true,
            AnalysisError::Linear(e) => linear_is_bad_input(e),
            AnalysisError::Runtime(e) | AnalysisError::Vary { source: e, .. } => e.exit_code() == 2,
            AnalysisError::Case { source, .. } => source.exit_code() == 2,
            AnalysisError::Plant(_)
            | AnalysisError::Read(_)
            | AnalysisError::CreateDir { .. }
            | AnalysisError::Write { .. }
            | AnalysisError::Json(_)
            | AnalysisError::CaseLost => false,
        }
    }

    /// A [`AnalysisError::Write`] of `path`.
    pub(crate) fn write(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        AnalysisError::Write {
            path: path.into(),
            source,
        }
    }

    /// A [`AnalysisError::CreateDir`] of `path`.
    pub(crate) fn create_dir(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        AnalysisError::CreateDir {
            path: path.into(),
            source,
        }
    }
}

/// Whether the model could not be built because of what was asked (a speed, a load split, an
/// aircraft without the gear it needs), not because of how it was called.
fn linear_is_bad_input(e: &LinearError) -> bool {
    match e {
        LinearError::BadSpeed(_)
        | LinearError::Airborne { .. }
        | LinearError::NoMainGear
        | LinearError::NoAuxGear(_)
        | LinearError::Unbalanceable { .. } => true,
        LinearError::NeedsPlantLoads | LinearError::LoadCount { .. } => false,
    }
}

/// The result of the analysis library.
pub type Result<T, E = AnalysisError> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error as _;

    #[test]
    fn bad_input_and_failures_are_told_apart_by_the_variant() {
        let config = ConfigError::key(&PathBuf::from("a.toml"), "mass.weight_lbf", "must be > 0");
        assert!(AnalysisError::from(config).is_bad_input());
        let range = AnalysisError::Range {
            what: "--from 0 --to 1 --step 0".into(),
            source: RangeError::Step(0.0),
        };
        assert!(range.is_bad_input());
        assert!(AnalysisError::Usage("an XN sweep needs --speed-fps").is_bad_input());
        assert!(AnalysisError::from(LinearError::BadSpeed(-1.0)).is_bad_input());
        assert!(!AnalysisError::from(LinearError::NeedsPlantLoads).is_bad_input());
        assert!(!AnalysisError::from(PlantError::NoEquilibrium).is_bad_input());
        let io = std::io::Error::from(std::io::ErrorKind::PermissionDenied);
        assert!(!AnalysisError::write("x/summary.json", io).is_bad_input());
        assert!(!AnalysisError::CaseLost.is_bad_input());
        // A scenario that does not load is bad input; a run that fails is not.
        let bad = RuntimeError::Config(ConfigError::Override {
            text: "x".into(),
            problem: "no such key".into(),
        });
        assert!(AnalysisError::Runtime(bad).is_bad_input());
        let failed = RuntimeError::RecorderPanicked;
        assert!(!AnalysisError::Runtime(failed).is_bad_input());
    }

    #[test]
    fn a_wrapped_error_keeps_its_cause_as_the_source() {
        let io = std::io::Error::from(std::io::ErrorKind::PermissionDenied);
        let e = AnalysisError::write("out/summary.json", io);
        assert_eq!(e.to_string(), "writing out/summary.json");
        assert!(e.source().is_some());
        let e = AnalysisError::Range {
            what: "--from 1 --to 0 --step 0.1".into(),
            source: RangeError::Reversed { from: 1.0, to: 0.0 },
        };
        assert_eq!(e.to_string(), "--from 1 --to 0 --step 0.1");
        let cause = e.source().map(ToString::to_string);
        assert_eq!(cause.as_deref(), Some("TO (0) is below FROM (1)"));
    }
}
