//! The tooling the rollout scripts call: the clock probe and the floor it measures (`probe`),
//! the bench report (`bench`), the soak report (`soak`), the chaos injector and its report
//! (`chaos`), and the timing targets the reports check (`targets`). The reports are written to
//! files and returned; the `rollout` command prints them and draws their figures.
#![deny(missing_docs)]

pub mod bench;
pub mod chaos;
pub mod error;
pub mod probe;
pub mod soak;
mod stats;
pub mod targets;

pub use error::{OpsError, OpsErrorKind};
