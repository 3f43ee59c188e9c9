//! The analysis library of the rollout simulator: linear-model conditions and sweeps, the
//! linearization and pilot-loop reports, the envelope grid (runner, Monte Carlo, limits and
//! their bisection, shards, CSV) and the data of every figure. It returns data: it prints
//! nothing, draws nothing and owns no thread pool (the `rollout` command prints, plots and
//! passes its rayon pool through [`parallel::Parallel`]; the Python extension uses
//! [`parallel::Threads`]).
#![deny(missing_docs)]

pub mod conditions;
pub mod crosswind_limit;
pub mod envelope;
pub mod error;
pub mod figure;
pub mod figures;
pub mod linearization;
pub mod parallel;
pub mod range;
pub mod seed;

pub use error::AnalysisError;
