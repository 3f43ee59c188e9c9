//! The real-time setup every process of a run applies at start, as cyclictest does it:
//! CPU affinity, `mlockall`, a `/dev/cpu_dma_latency` request held for the whole run, and
//! the scheduling policy and priority. The settings, the report and the CPU lists are data of
//! the core ([`runtime::rt`]); this module applies them.
//!
//! [`apply`] validates the settings, then applies the parts in that order (the scheduler
//! last). In [`RtMode::Try`] a part the OS refuses is logged once as a warning and the process
//! goes on; in [`RtMode::Require`] the first refusal is an [`RtError::Refused`]. The
//! [`RtReport`] records what was asked and what was read back, for `timing.json`.

use std::fs::{File, OpenOptions};
use std::io::{self, Read, Write};
use std::os::unix::fs::FileExt;

use runtime::rt::{
    RtError, RtMode, RtPart, RtReport, RtSettings, SchedPolicy, cpu_set_size, current_cpus, pin_to,
};

/// The device that takes a CPU wake-up latency request for as long as it is held open.
const CPU_DMA_LATENCY: &str = "/dev/cpu_dma_latency";

/// The lowest and highest real-time priority Linux takes for `SCHED_FIFO` and `SCHED_RR`.
const RT_PRIORITIES: std::ops::RangeInclusive<i32> = 1..=99;

fn policy_to_libc(policy: SchedPolicy) -> libc::c_int {
    match policy {
        SchedPolicy::Other => libc::SCHED_OTHER,
        SchedPolicy::Batch => libc::SCHED_BATCH,
        SchedPolicy::Idle => libc::SCHED_IDLE,
        SchedPolicy::Fifo => libc::SCHED_FIFO,
        SchedPolicy::Rr => libc::SCHED_RR,
    }
}

/// Held for the life of the process: keeps `/dev/cpu_dma_latency` open (closing it drops the
/// request).
#[derive(Debug)]
pub struct RtGuard {
    /// The open latency device, if the request was taken.
    latency: Option<File>,
    /// What was applied.
    pub report: RtReport,
}

/// Applies `settings` to the calling process (the scheduler and affinity to the calling
/// thread, which at process start is the main thread; threads spawned later inherit them).
///
/// `Off` touches nothing and returns an empty report. Otherwise the settings are validated
/// ([`RtError::Invalid`]), then affinity, memory lock, `cpu_dma_latency` and the scheduler
/// are applied in that order. Keep the returned guard alive for the whole run.
pub fn apply(settings: &RtSettings, mode: RtMode) -> Result<RtGuard, RtError> {
    let mut guard = RtGuard {
        latency: None,
        report: RtReport {
            mode: Some(mode),
            parts: Vec::new(),
        },
    };
    if mode == RtMode::Off {
        return Ok(guard);
    }
    validate(settings)?;

    if !settings.cpus.is_empty() {
        let part = set_affinity(&settings.cpus);
        record(&mut guard.report, part, mode)?;
    }
    if settings.lock_memory {
        let part = lock_memory();
        record(&mut guard.report, part, mode)?;
    }
    if let Some(us) = settings.cpu_dma_latency_us {
        let (part, file) = request_latency(us);
        guard.latency = file;
        record(&mut guard.report, part, mode)?;
    }
    let part = set_scheduler(settings.policy, settings.priority);
    record(&mut guard.report, part, mode)?;
    Ok(guard)
}

/// Checks the settings against the policy's priorities and the machine's CPUs.
fn validate(settings: &RtSettings) -> Result<(), RtError> {
    let prio = settings.priority;
    match settings.policy {
        SchedPolicy::Other | SchedPolicy::Batch | SchedPolicy::Idle if prio != 0 => {
            return Err(RtError::Invalid(format!(
                "priority {prio} with policy {} (must be 0)",
                settings.policy.as_str()
            )));
        }
        SchedPolicy::Fifo | SchedPolicy::Rr if !RT_PRIORITIES.contains(&prio) => {
            return Err(RtError::Invalid(format!(
                "priority {prio} with policy {} (must be {}..={})",
                settings.policy.as_str(),
                RT_PRIORITIES.start(),
                RT_PRIORITIES.end()
            )));
        }
        _ => {}
    }
    if let Some(us) = settings.cpu_dma_latency_us
        && us < 0
    {
        return Err(RtError::Invalid(format!(
            "cpu_dma_latency {us} us (must be >= 0)"
        )));
    }
    let machine = machine_cpus();
    if let Some(&cpu) = settings.cpus.iter().find(|&&c| c >= machine) {
        return Err(RtError::Invalid(format!(
            "CPU {cpu} is beyond this machine's {machine} CPUs (0-{})",
            machine.saturating_sub(1)
        )));
    }
    Ok(())
}

/// Adds `part` to the report; a refusal is a warning in `Try` mode and an error in `Require`.
fn record(report: &mut RtReport, part: RtPart, mode: RtMode) -> Result<(), RtError> {
    if !part.applied {
        if mode == RtMode::Require {
            return Err(RtError::Refused {
                part: part.part,
                requested: part.requested,
                detail: part.detail,
            });
        }
        tracing::warn!(
            "real-time setting refused, going on without it: {} ({}): {}",
            part.part,
            part.requested,
            part.detail
        );
    }
    report.parts.push(part);
    Ok(())
}

fn refused(part: &str, requested: String, detail: String) -> RtPart {
    RtPart {
        part: part.to_owned(),
        requested,
        applied: false,
        detail,
    }
}

/// The number of CPUs configured on this machine (at most what a `cpu_set_t` can name).
fn machine_cpus() -> usize {
    // SAFETY: sysconf has no preconditions.
    let n = unsafe { libc::sysconf(libc::_SC_NPROCESSORS_CONF) };
    usize::try_from(n)
        .ok()
        .filter(|&n| n > 0)
        .map_or(cpu_set_size(), |n| n.min(cpu_set_size()))
}

fn cpu_list_text(cpus: &[usize]) -> String {
    cpus.iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(",")
}

/// `sched_setaffinity(0, cpus)` on the calling thread, read back with `sched_getaffinity`.
pub fn set_affinity(cpus: &[usize]) -> RtPart {
    let mut wanted: Vec<usize> = cpus.to_vec();
    wanted.sort_unstable();
    wanted.dedup();
    let requested = format!("cpus {}", cpu_list_text(&wanted));
    if let Err(e) = pin_to(&wanted) {
        return refused("affinity", requested, e.to_string());
    }
    let read_back = match current_cpus() {
        Ok(c) => c,
        Err(e) => return refused("affinity", requested, format!("set, but reading back: {e}")),
    };
    let detail = format!("read back cpus {}", cpu_list_text(&read_back));
    RtPart {
        part: "affinity".to_owned(),
        requested,
        applied: read_back == wanted,
        detail,
    }
}

/// `mlockall(MCL_CURRENT | MCL_FUTURE)`; reports the locked size from `/proc/self/status`.
fn lock_memory() -> RtPart {
    let requested = "mlockall".to_owned();
    // SAFETY: mlockall takes only flags and touches no memory of ours.
    let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
    if rc != 0 {
        return refused(
            "memory_lock",
            requested,
            io::Error::last_os_error().to_string(),
        );
    }
    let locked = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmLck:").map(|v| v.trim().to_owned()))
        });
    let detail = match locked {
        Some(v) => format!("locked current and future pages; read back VmLck {v}"),
        None => "locked current and future pages".to_owned(),
    };
    RtPart {
        part: "memory_lock".to_owned(),
        requested,
        applied: true,
        detail,
    }
}

/// Opens `/dev/cpu_dma_latency`, writes `us` as a binary native-endian i32 and reads the
/// system-wide request back; the open file is returned to be held.
fn request_latency(us: i32) -> (RtPart, Option<File>) {
    let requested = format!("{us} us");
    let fail = |what: &str, err: io::Error| {
        let part = refused(
            "cpu_dma_latency",
            requested.clone(),
            format!("{what} {CPU_DMA_LATENCY}: {err}"),
        );
        (part, None)
    };
    let mut file = match OpenOptions::new()
        .read(true)
        .write(true)
        .open(CPU_DMA_LATENCY)
    {
        Ok(f) => f,
        Err(e) => return fail("opening", e),
    };
    // One write of exactly 4 bytes: the kernel takes that as a binary value.
    match file.write(&us.to_ne_bytes()) {
        Ok(4) => {}
        Ok(n) => {
            return fail(
                "writing",
                io::Error::other(format!("short write of {n} of 4 bytes")),
            );
        }
        Err(e) => return fail("writing", e),
    }
    let (applied, detail) = match read_latency_at(&file) {
        Ok(v) => (v <= us, format!("read back {v} us")),
        Err(e) => (true, format!("written; reading back failed: {e}")),
    };
    let part = RtPart {
        part: "cpu_dma_latency".to_owned(),
        requested,
        applied,
        detail,
    };
    (part, Some(file))
}

/// Reads the current system-wide latency request from the start of the held file.
fn read_latency_at(file: &File) -> io::Result<i32> {
    let mut buf = [0u8; 32];
    let n = file.read_at(&mut buf, 0)?;
    if n == 0 {
        // Some devices do not honour an offset; read it through a fresh open instead.
        let mut other = File::open(CPU_DMA_LATENCY)?;
        let mut bytes = Vec::new();
        other.read_to_end(&mut bytes)?;
        return parse_latency(&bytes);
    }
    parse_latency(&buf[..n])
}

/// The device gives the value as a binary i32 (4 bytes) or, on some kernels, as text.
fn parse_latency(bytes: &[u8]) -> io::Result<i32> {
    if let Ok(b) = <[u8; 4]>::try_from(bytes)
        && !bytes.ends_with(b"\n")
    {
        return Ok(i32::from_ne_bytes(b));
    }
    std::str::from_utf8(bytes)
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .ok_or_else(|| io::Error::other(format!("unreadable value {bytes:?}")))
}

fn policy_name(policy: libc::c_int) -> String {
    match policy & !libc::SCHED_RESET_ON_FORK {
        libc::SCHED_OTHER => "other".to_owned(),
        libc::SCHED_FIFO => "fifo".to_owned(),
        libc::SCHED_RR => "rr".to_owned(),
        libc::SCHED_BATCH => "batch".to_owned(),
        libc::SCHED_IDLE => "idle".to_owned(),
        libc::SCHED_DEADLINE => "deadline".to_owned(),
        p => format!("policy {p}"),
    }
}

/// `sched_setscheduler(0, policy, priority)`, read back with `sched_getscheduler` and
/// `sched_getparam`.
fn set_scheduler(policy: SchedPolicy, priority: i32) -> RtPart {
    let requested = format!("{} {priority}", policy.as_str());
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: pid 0 is the calling thread; `param` is a valid sched_param.
    let rc = unsafe { libc::sched_setscheduler(0, policy_to_libc(policy), &param) };
    if rc != 0 {
        return refused(
            "scheduler",
            requested,
            io::Error::last_os_error().to_string(),
        );
    }
    // SAFETY: pid 0 is the calling thread; no memory is passed.
    let got_policy = unsafe { libc::sched_getscheduler(0) };
    if got_policy < 0 {
        let err = io::Error::last_os_error();
        return refused(
            "scheduler",
            requested,
            format!("set, but reading back: {err}"),
        );
    }
    let mut got = libc::sched_param { sched_priority: 0 };
    // SAFETY: pid 0 is the calling thread; `got` is a writable sched_param.
    let rc = unsafe { libc::sched_getparam(0, &mut got) };
    if rc != 0 {
        let err = io::Error::last_os_error();
        return refused(
            "scheduler",
            requested,
            format!("set, but reading back: {err}"),
        );
    }
    let read_back = format!("{} {}", policy_name(got_policy), got.sched_priority);
    RtPart {
        part: "scheduler".to_owned(),
        applied: read_back == requested,
        detail: format!("read back {read_back}"),
        requested,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latency_is_read_as_binary_or_text() {
        assert_eq!(parse_latency(&0i32.to_ne_bytes()).ok(), Some(0));
        assert_eq!(
            parse_latency(&2_000_000_000i32.to_ne_bytes()).ok(),
            Some(2_000_000_000)
        );
        assert_eq!(parse_latency(b"2000000000\n").ok(), Some(2_000_000_000));
        assert_eq!(parse_latency(b"10\n").ok(), Some(10));
        assert!(parse_latency(b"x").is_err());
    }
}
