//! The clap forms of the `ops` commands' options (`rollout clockprobe`, `rollout chaos`): the
//! command line is the binary's, so the ops crate links no clap.

use std::path::PathBuf;

use ops::{chaos, probe};
use runtime::rt::RtMode;

/// The command line of `rollout clockprobe`.
#[derive(Debug, Clone, clap::Args)]
pub struct ProbeArgs {
    /// Loop rate, Hz.
    #[arg(long, default_value_t = 1000.0)]
    pub rate_hz: f64,
    /// Length of each of the paced measurements (sleep loop, iceoryx2 and Unix ping-pong), s.
    #[arg(long, default_value_t = 5.0)]
    pub duration_s: f64,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Also write the JSON report to this file (with --continuous: the window lines).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run the ping loop (deadline wake + iceoryx2 ping-pong) for the whole duration,
    /// writing a report every --report-every-s: the floor beside a soak.
    #[arg(long, requires = "out")]
    pub continuous: bool,
    /// Window length with --continuous, s.
    #[arg(long, default_value_t = 60.0)]
    pub report_every_s: f64,
    /// Apply the scenario's [realtime] settings to the probe's processes: off, try (a refusal
    /// is a warning) or require (a refusal is an error).
    #[arg(long, value_parser = ipc::args::rt_mode(), default_value = "off")]
    pub rt: RtMode,
    /// The scenario whose [realtime] table --rt applies (read only with --rt try|require).
    #[arg(long, default_value = probe::DEFAULT_SCENARIO)]
    pub scenario: PathBuf,
    /// Rounds of the lockstep chain (0: skip it).
    #[arg(long, default_value_t = probe::DEFAULT_CHAIN_ROUNDS)]
    pub chain_rounds: u64,
    /// The CPU the lockstep chain's three processes run on.
    #[arg(long, default_value_t = 0)]
    pub chain_cpu: usize,
    /// Internal: run as the probe's answering process for this role.
    #[arg(long, value_enum, hide = true, requires = "run_id")]
    pub answer: Option<AnswerRole>,
    /// Internal: the probe's namespace (with --answer).
    #[arg(long, hide = true)]
    pub run_id: Option<String>,
    /// Internal: answer in lockstep delivery (with --answer).
    #[arg(long, hide = true)]
    pub lockstep: bool,
    /// Internal: run on this CPU only (with --answer).
    #[arg(long, hide = true)]
    pub pin_cpu: Option<usize>,
    /// Internal: write the real-time report of the answering process to this file.
    #[arg(long, hide = true)]
    pub rt_report: Option<PathBuf>,
}

/// Which answer one of the probe's answering processes sends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AnswerRole {
    /// A `PilotCommand` (160 bytes), with the pilot's real-time settings.
    Pilot,
    /// A `WindSample` (56 bytes), with the gust's real-time settings.
    Gust,
}

impl From<AnswerRole> for probe::AnswerRole {
    fn from(r: AnswerRole) -> Self {
        match r {
            AnswerRole::Pilot => probe::AnswerRole::Pilot,
            AnswerRole::Gust => probe::AnswerRole::Gust,
        }
    }
}

impl From<&ProbeArgs> for probe::ProbeOptions {
    fn from(a: &ProbeArgs) -> Self {
        probe::ProbeOptions {
            rate_hz: a.rate_hz,
            duration_s: a.duration_s,
            out: a.out.clone(),
            continuous: a.continuous,
            report_every_s: a.report_every_s,
            rt: a.rt,
            scenario: a.scenario.clone(),
            chain_rounds: a.chain_rounds,
            chain_cpu: a.chain_cpu,
            answer: a.answer.map(probe::AnswerRole::from),
            run_id: a.run_id.clone(),
            lockstep: a.lockstep,
            pin_cpu: a.pin_cpu,
            rt_report: a.rt_report.clone(),
        }
    }
}

/// The command line of `rollout chaos`.
#[derive(Debug, Clone, clap::Args)]
pub struct ChaosArgs {
    /// The run's output directory (the launcher writes OUT/pids/ROLE there); the log goes to
    /// OUT/chaos_log.jsonl.
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the schedule: the same seed gives the same kinds, gaps and spans.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The run's length, s: no fault starts later than this minus `--quiet-end-s`.
    #[arg(long)]
    pub duration_s: f64,
    /// Quiet time after the run starts, s.
    #[arg(long, default_value_t = 3.0)]
    pub warmup_s: f64,
    /// Quiet time before the run ends, s (room for the last recovery).
    #[arg(long, default_value_t = 5.0)]
    pub quiet_end_s: f64,
    /// Shortest and longest gap between the end of one fault and the start of the next, s.
    #[arg(long, num_args = 2, default_values_t = [1.5, 3.5])]
    pub gap_s: Vec<f64>,
    /// Shortest and longest SIGSTOP span of the pilot and the gust, s (longer than the
    /// plant's staleness limit, so that it is detectable).
    #[arg(long, num_args = 2, default_values_t = [0.1, 1.0])]
    pub peer_stop_s: Vec<f64>,
    /// Shortest and longest SIGSTOP span of the plant, s (below the peers' 2 s timeout).
    #[arg(long, num_args = 2, default_values_t = [0.02, 0.5])]
    pub plant_stop_s: Vec<f64>,
}

impl From<&ChaosArgs> for chaos::ChaosOptions {
    fn from(a: &ChaosArgs) -> Self {
        chaos::ChaosOptions {
            out: a.out.clone(),
            seed: a.seed,
            duration_s: a.duration_s,
            warmup_s: a.warmup_s,
            quiet_end_s: a.quiet_end_s,
            gap_s: a.gap_s.clone(),
            peer_stop_s: a.peer_stop_s.clone(),
            plant_stop_s: a.plant_stop_s.clone(),
        }
    }
}
