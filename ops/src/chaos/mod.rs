//! The chaos soak: `rollout chaos` injects faults into a running real-time run at seeded
//! random times (the pilot killed with SIGKILL, the pilot, the gust or the plant itself held
//! with SIGSTOP/SIGCONT for a random span) and writes an injection log; `rollout chaos-report`
//! joins that log with the run's `timing.json` (the plant's episodes, all on
//! `CLOCK_MONOTONIC`) and `timeseries.csv`, and computes the verdict: no crash, no loss, every
//! injected fault detected and recovered.
//!
//! One job per file: [`injector`] (`rollout chaos`) and [`report`] (`rollout chaos-report`);
//! here what both share: the kinds of fault and the injection log's line.

use serde::{Deserialize, Serialize};

pub mod injector;
pub mod report;

pub use injector::{ChaosOptions, ChaosRun, run};
pub use report::{ChaosReport, report};

/// A kind of injected fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChaosKind {
    /// The pilot killed with SIGKILL (its restart policy brings a new one).
    PilotKill,
    /// The pilot held with SIGSTOP, then SIGCONT.
    PilotStop,
    /// The gust held with SIGSTOP, then SIGCONT.
    GustStop,
    /// The plant itself held with SIGSTOP, then SIGCONT, for less than the peers' timeout.
    PlantStop,
}

impl ChaosKind {
    /// Every kind, in report order.
    pub const ALL: [ChaosKind; 4] = [
        ChaosKind::PilotKill,
        ChaosKind::PilotStop,
        ChaosKind::GustStop,
        ChaosKind::PlantStop,
    ];

    /// The name in the log and the report.
    pub fn as_str(self) -> &'static str {
        match self {
            ChaosKind::PilotKill => "pilot_kill",
            ChaosKind::PilotStop => "pilot_stop",
            ChaosKind::GustStop => "gust_stop",
            ChaosKind::PlantStop => "plant_stop",
        }
    }

    /// The role whose pid file (`OUT/pids/ROLE`) names the target.
    fn target(self) -> &'static str {
        match self {
            ChaosKind::PilotKill | ChaosKind::PilotStop => "pilot",
            ChaosKind::GustStop => "gust",
            ChaosKind::PlantStop => "plant",
        }
    }
}

/// One injected fault, a line of `OUT/chaos_log.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Injection {
    /// Number from 0.
    pub index: u64,
    /// The kind.
    pub kind: ChaosKind,
    /// The process signalled.
    pub pid: i32,
    /// Seconds since the injector started.
    pub t_s: f64,
    /// `CLOCK_MONOTONIC` at SIGKILL or SIGSTOP, ns.
    pub start_ns: u64,
    /// `CLOCK_MONOTONIC` at SIGCONT (at SIGKILL for a kill), ns.
    pub end_ns: u64,
    /// The span asked for, ms (0 for a kill).
    pub span_ms: f64,
    /// Whether the signals were delivered.
    pub injected: bool,
    /// Why not, when they were not.
    pub error: Option<String>,
}
