//! The real-time settings of a run's processes as data: what a process asks for
//! ([`RtSettings`]: CPU affinity, `mlockall`, a `/dev/cpu_dma_latency` request, the scheduling
//! policy and priority, as cyclictest sets them), how hard it insists ([`RtMode`]), and what
//! it got ([`RtReport`], for `timing.json`); CPU lists, and pinning a thread to CPUs.
//!
//! Applying the settings to a process is the `ipc` crate's (`ipc::rt::apply`): only the
//! process programs do it. In [`RtMode::Try`] a part the OS refuses is a warning and the
//! process goes on; in [`RtMode::Require`] the first refusal is an [`RtError::Refused`].

use std::io;

use serde::{Deserialize, Serialize};

/// Scheduling policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SchedPolicy {
    /// `SCHED_OTHER`, the default time-sharing policy (priority 0).
    Other,
    /// `SCHED_BATCH`, time-sharing that never preempts a running thread when it wakes
    /// (priority 0; no privilege needed).
    Batch,
    /// `SCHED_IDLE`, runs only when nothing else on the CPU wants it; any other woken thread
    /// preempts it (priority 0; no privilege needed).
    Idle,
    /// `SCHED_FIFO`, real-time first-in first-out (priority 1..=99).
    Fifo,
    /// `SCHED_RR`, real-time round-robin (priority 1..=99).
    Rr,
}

impl SchedPolicy {
    /// The policy's name as the scenario file and the reports write it (`other`, `fifo`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            SchedPolicy::Other => "other",
            SchedPolicy::Batch => "batch",
            SchedPolicy::Idle => "idle",
            SchedPolicy::Fifo => "fifo",
            SchedPolicy::Rr => "rr",
        }
    }
}

/// How hard to insist.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RtMode {
    /// Touch nothing.
    Off,
    /// Apply each part; a refusal is a warning and the process goes on.
    Try,
    /// Apply each part; a refusal is an error.
    Require,
}

impl RtMode {
    /// The mode's name as the command lines take it (`off`, `try`, `require`).
    pub fn as_str(self) -> &'static str {
        match self {
            RtMode::Off => "off",
            RtMode::Try => "try",
            RtMode::Require => "require",
        }
    }
}

/// What one process asks for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RtSettings {
    /// The scheduling policy of the calling thread.
    pub policy: SchedPolicy,
    /// 1..=99 for [`SchedPolicy::Fifo`] and [`SchedPolicy::Rr`]; must be 0 for
    /// the time-sharing policies.
    pub priority: i32,
    /// Lock all current and future pages in memory (`mlockall(MCL_CURRENT | MCL_FUTURE)`).
    pub lock_memory: bool,
    /// `Some(us)`: request a CPU wake-up latency of at most `us` microseconds (`>= 0`) through
    /// `/dev/cpu_dma_latency`, held while the guard that `ipc::rt::apply` returns lives.
    pub cpu_dma_latency_us: Option<i32>,
    /// The CPUs the calling thread may run on; empty leaves the affinity alone.
    pub cpus: Vec<usize>,
}

impl RtSettings {
    /// A time-sharing policy and nothing else (no privilege needed).
    pub fn time_sharing(policy: SchedPolicy) -> Self {
        RtSettings {
            policy,
            priority: 0,
            lock_memory: false,
            cpu_dma_latency_us: None,
            cpus: Vec::new(),
        }
    }
}

/// One part of the settings and what happened to it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RtPart {
    /// `scheduler`, `memory_lock`, `cpu_dma_latency` or `affinity`.
    pub part: String,
    /// What was asked, e.g. `fifo 80`, `mlockall`, `0 us`, `cpus 0,1`.
    pub requested: String,
    /// Whether the OS took it (and, where it can be read back, the read-back value matches).
    pub applied: bool,
    /// On refusal the OS error; on success what was read back.
    pub detail: String,
}

/// What was applied in this process (goes into `timing.json`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RtReport {
    /// The mode the settings were applied in; `None` if they never were.
    pub mode: Option<RtMode>,
    /// The parts tried, in the order they were applied.
    pub parts: Vec<RtPart>,
}

impl RtReport {
    /// The parts that were refused.
    pub fn refused(&self) -> impl Iterator<Item = &RtPart> {
        self.parts.iter().filter(|p| !p.applied)
    }

    /// Whether every part tried was applied (true when none was tried).
    pub fn all_applied(&self) -> bool {
        self.parts.iter().all(|p| p.applied)
    }
}

/// Why the real-time setup failed.
#[derive(Debug, thiserror::Error)]
pub enum RtError {
    /// Require mode: a part was refused.
    #[error("real-time setting refused: {part} ({requested}): {detail}")]
    Refused {
        /// The part (`scheduler`, `memory_lock`, `cpu_dma_latency`, `affinity`).
        part: String,
        /// What was asked.
        requested: String,
        /// The OS error, or what was read back instead.
        detail: String,
    },
    /// The settings themselves are invalid (e.g. priority out of range for the policy, CPU
    /// index beyond the machine's).
    #[error("invalid real-time setting: {0}")]
    Invalid(String),
}

/// Parses a CPU list as taskset takes it: `"0"`, `"0,1"`, `"0-3"`, `"0,2-3"`; an empty string
/// is an empty list. The CPUs come back ascending, without duplicates; errors name the text.
pub fn parse_cpu_list(text: &str) -> Result<Vec<usize>, RtError> {
    let bad = |why: String| RtError::Invalid(format!("CPU list {text:?}: {why}"));
    let trimmed = text.trim();
    if trimmed.is_empty() {
        return Ok(Vec::new());
    }
    let cpu = |s: &str, item: &str| -> Result<usize, RtError> {
        let n: usize = s
            .trim()
            .parse()
            .map_err(|_| bad(format!("{item:?} is not a CPU number or a range lo-hi")))?;
        if n >= cpu_set_size() {
            return Err(bad(format!(
                "CPU {n} is beyond the largest CPU set ({} CPUs)",
                cpu_set_size()
            )));
        }
        Ok(n)
    };
    let mut cpus = Vec::new();
    for item in trimmed.split(',') {
        if item.trim().is_empty() {
            return Err(bad("empty item".to_owned()));
        }
        match item.split_once('-') {
            Some((lo, hi)) => {
                let (lo, hi) = (cpu(lo, item)?, cpu(hi, item)?);
                if lo > hi {
                    return Err(bad(format!("range {lo}-{hi} is descending")));
                }
                cpus.extend(lo..=hi);
            }
            None => cpus.push(cpu(item, item)?),
        }
    }
    cpus.sort_unstable();
    cpus.dedup();
    Ok(cpus)
}

/// The number of CPUs a `cpu_set_t` can name.
pub fn cpu_set_size() -> usize {
    usize::try_from(libc::CPU_SETSIZE).unwrap_or(1024)
}

/// Restricts the calling thread to `cpus` (threads and processes it starts inherit it).
pub fn pin_to(cpus: &[usize]) -> io::Result<()> {
    // SAFETY: cpu_set_t is a plain bit array; all zeroes is the empty set.
    let mut set: libc::cpu_set_t = unsafe { std::mem::zeroed() };
    for &cpu in cpus {
        if cpu >= cpu_set_size() {
            return Err(io::Error::other(format!("CPU {cpu} is out of range")));
        }
        // SAFETY: `cpu` < CPU_SETSIZE, so the bit is inside the set.
        unsafe { libc::CPU_SET(cpu, &mut set) };
    }
    // SAFETY: pid 0 is the calling thread; `set` is a valid cpu_set_t of the size passed.
    let rc = unsafe { libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) };
    if rc != 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(())
}

/// The CPUs the calling thread may run on, ascending.
pub fn current_cpus() -> io::Result<Vec<usize>> {
    // SAFETY: cpu_set_t is a plain bit array; all zeroes is the empty set.
    let mut got: libc::cpu_set_t = unsafe { std::mem::zeroed() };
    // SAFETY: pid 0 is the calling thread; `got` is writable and of the size passed.
    let rc =
        unsafe { libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut got) };
    if rc != 0 {
        return Err(io::Error::last_os_error());
    }
    Ok((0..cpu_set_size())
        // SAFETY: `c` < CPU_SETSIZE, inside the set.
        .filter(|&c| unsafe { libc::CPU_ISSET(c, &got) })
        .collect())
}
