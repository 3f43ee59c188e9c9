//! `rollout chaos`: the injector. It waits for the run's pid files, then kills or stops and
//! resumes the pilot, the gust or the plant at the times a seed gives, one line of
//! `OUT/chaos_log.jsonl` per fault. A pid is signalled only while its process's start time is
//! the one the launcher recorded beside it (`OUT/pids/ROLE.start`), so a pid the system has
//! given to another process since is never signalled.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicI32, Ordering};
use std::time::{Duration, Instant};

use analysis::seed::splitmix64;
use bridge::clock::now_ns;

use super::{ChaosKind, Injection};
use crate::error::{OpsError, Result};

/// What `rollout chaos` does (its command line, parsed by the binary).
#[derive(Debug, Clone)]
pub struct ChaosOptions {
    /// The run's output directory (the launcher writes OUT/pids/ROLE there); the log goes to
    /// OUT/chaos_log.jsonl.
    pub out: PathBuf,
    /// Seed of the schedule: the same seed gives the same kinds, gaps and spans.
    pub seed: u64,
    /// The run's length, s: no fault starts later than this minus `--quiet-end-s`.
    pub duration_s: f64,
    /// Quiet time after the run starts, s.
    pub warmup_s: f64,
    /// Quiet time before the run ends, s (room for the last recovery).
    pub quiet_end_s: f64,
    /// Shortest and longest gap between the end of one fault and the start of the next, s.
    pub gap_s: Vec<f64>,
    /// Shortest and longest SIGSTOP span of the pilot and the gust, s (longer than the
    /// plant's staleness limit, so that it is detectable).
    pub peer_stop_s: Vec<f64>,
    /// Shortest and longest SIGSTOP span of the plant, s (below the peers' 2 s timeout).
    pub plant_stop_s: Vec<f64>,
}

/// A small seeded generator: splitmix64 over a counter.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        splitmix64(self.0)
    }

    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The four kinds in a random order (a Fisher-Yates shuffle).
    fn shuffled_kinds(&mut self) -> [ChaosKind; 4] {
        let mut k = ChaosKind::ALL;
        for i in (1..k.len()).rev() {
            let j = (self.next_u64() % (i as u64 + 1)) as usize;
            k.swap(i, j);
        }
        k
    }
}

/// One planned fault: its kind, the gap before it and its span, s.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Planned {
    kind: ChaosKind,
    gap_s: f64,
    span_s: f64,
}

fn range(v: &[f64], what: &str) -> Result<(f64, f64)> {
    match v {
        [lo, hi] if lo.is_finite() && hi.is_finite() && *lo >= 0.0 && lo <= hi => Ok((*lo, *hi)),
        _ => Err(OpsError::Usage(format!(
            "--{what} takes two numbers MIN MAX with 0 <= MIN <= MAX, got {v:?}"
        ))),
    }
}

/// The schedule a seed gives: the kinds in shuffled rounds of four (so every kind comes up
/// equally often), each with a random gap before it and a random span.
fn plan(args: &ChaosOptions) -> Result<impl FnMut() -> Planned> {
    let gap = range(&args.gap_s, "gap-s")?;
    let peer = range(&args.peer_stop_s, "peer-stop-s")?;
    let plant = range(&args.plant_stop_s, "plant-stop-s")?;
    let mut rng = Rng(args.seed);
    let mut round = Vec::new();
    Ok(move || {
        if round.is_empty() {
            round = rng.shuffled_kinds().into_iter().rev().collect();
        }
        let kind = round.pop().expect("a round has four kinds");
        let gap_s = rng.uniform(gap.0, gap.1);
        let span_s = match kind {
            ChaosKind::PilotKill => 0.0,
            ChaosKind::PilotStop | ChaosKind::GustStop => rng.uniform(peer.0, peer.1),
            ChaosKind::PlantStop => rng.uniform(plant.0, plant.1),
        };
        Planned {
            kind,
            gap_s,
            span_s,
        }
    })
}

fn read_pid(out: &Path, role: &str) -> Option<i32> {
    std::fs::read_to_string(out.join("pids").join(role))
        .ok()?
        .trim()
        .parse()
        .ok()
}

/// The start time of process `pid`, in clock ticks after boot (field 22 of `/proc/PID/stat`,
/// the one `scripts/lib.sh` records); `None` if there is no such process or it is a zombie.
fn start_time(pid: i32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may itself hold spaces and parentheses:
    // the fields after it start past the last `)`, with the state (field 3) first.
    let (_, rest) = stat.rsplit_once(") ")?;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    if fields.first() == Some(&"Z") {
        return None;
    }
    fields.get(22 - 3)?.parse().ok()
}

/// The process the launcher started for a role: its pid (`OUT/pids/ROLE`) and the start time
/// it recorded for it (`OUT/pids/ROLE.start`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Target {
    pid: i32,
    start: u64,
}

/// The target of `role`, or why there is none.
fn read_target(out: &Path, role: &str) -> Result<Target, String> {
    let pid = read_pid(out, role)
        .filter(|p| *p > 0)
        .ok_or_else(|| format!("no pid in OUT/pids/{role}"))?;
    let start = std::fs::read_to_string(out.join("pids").join(format!("{role}.start")))
        .ok()
        .and_then(|t| t.trim().parse().ok())
        .ok_or_else(|| {
            format!("no start time in OUT/pids/{role}.start for pid {pid}: not signalled")
        })?;
    Ok(Target { pid, start })
}

/// Sends `sig` to `t` if its pid still names the process the launcher started (same start
/// time); a pid that has exited, or been reused by another process, is not signalled.
fn send(t: Target, sig: i32) -> Result<(), String> {
    match start_time(t.pid) {
        Some(s) if s == t.start => {}
        Some(s) => {
            return Err(format!(
                "pid {} now has start time {s}, not the recorded {}: another process, not signalled",
                t.pid, t.start
            ));
        }
        None => return Err(format!("pid {} has exited: not signalled", t.pid)),
    }
    // SAFETY: kill(2) has no memory-safety preconditions.
    if unsafe { libc::kill(t.pid, sig) } == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error().to_string())
    }
}

/// The process the injector holds stopped (0: none): a stop signal to the injector resumes it
/// at once, in the handler, whatever the injector was doing.
static HELD: AtomicI32 = AtomicI32::new(0);
/// The signal (SIGINT, SIGTERM or SIGHUP) that asked the injector to stop, 0 before one.
static STOP_SIGNAL: AtomicI32 = AtomicI32::new(0);

extern "C" fn on_stop_signal(sig: libc::c_int) {
    let held = HELD.load(Ordering::SeqCst);
    if held > 0 {
        // SAFETY: kill(2) is async-signal-safe.
        unsafe {
            libc::kill(held, libc::SIGCONT);
        }
    }
    STOP_SIGNAL.store(sig, Ordering::SeqCst);
}

/// Catches SIGINT, SIGTERM and SIGHUP (also when the shell that started the injector in the
/// background set SIGINT to be ignored): the handler resumes a held process, and the injector
/// stops at its next check ([`pause`]). SIGKILL cannot be caught: a process held then stays
/// stopped until the launcher's SIGCONT.
fn catch_stop_signals() -> Result<()> {
    for sig in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
        // SAFETY: a zeroed sigaction with an extern "C" handler that only touches atomics and
        // calls kill(2), both async-signal-safe.
        let rc = unsafe {
            let mut sa: libc::sigaction = std::mem::zeroed();
            sa.sa_sigaction = on_stop_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
            libc::sigemptyset(&mut sa.sa_mask);
            libc::sigaction(sig, &sa, std::ptr::null_mut())
        };
        if rc != 0 {
            return Err(OpsError::io(
                format!("installing the handler of signal {sig}"),
                std::io::Error::last_os_error(),
            ));
        }
    }
    Ok(())
}

/// The stop signal received, if one was.
fn stop_signal() -> Option<i32> {
    match STOP_SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        sig => Some(sig),
    }
}

/// Sleeps `d`, or less if a stop signal arrives (checked every 5 ms); false if one did.
fn pause(d: Duration) -> bool {
    let end = Instant::now() + d;
    loop {
        if stop_signal().is_some() {
            return false;
        }
        let left = end.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return true;
        }
        std::thread::sleep(left.min(Duration::from_millis(5)));
    }
}

/// Waits until every role's pid file exists (the launcher has started the run), at most
/// `limit`, or until a stop signal (then false).
fn wait_for_run(out: &Path, limit: Duration) -> Result<bool> {
    let t0 = Instant::now();
    while ["plant", "pilot", "gust"]
        .iter()
        .any(|r| read_pid(out, r).is_none())
    {
        if t0.elapsed() > limit {
            return Err(OpsError::NoRun {
                out: out.to_path_buf(),
                waited_s: limit.as_secs(),
            });
        }
        if !pause(Duration::from_millis(20)) {
            return Ok(false);
        }
    }
    Ok(true)
}

/// Waits until the pilot's pid file names another process than `old` (its restart), at most
/// `limit`, or until a stop signal.
fn wait_for_restart(out: &Path, old: i32, limit: Duration) {
    let t0 = Instant::now();
    while read_pid(out, "pilot") == Some(old)
        && t0.elapsed() < limit
        && pause(Duration::from_millis(10))
    {}
}

/// Injects one fault now. A stop signal during a SIGSTOP span ends the span early (the
/// process is resumed by the handler, and again here).
fn inject(out: &Path, index: u64, p: Planned, t0: Instant) -> Injection {
    let target = read_target(out, p.kind.target());
    let pid = target
        .as_ref()
        .map_or_else(|_| read_pid(out, p.kind.target()).unwrap_or(0), |t| t.pid);
    let t_s = t0.elapsed().as_secs_f64();
    let start_ns = now_ns();
    let result = match &target {
        Err(why) => Err(why.clone()),
        Ok(t) if p.kind == ChaosKind::PilotKill => send(*t, libc::SIGKILL),
        Ok(t) => {
            // Held before the SIGSTOP: a stop signal between the two still finds it, and the
            // SIGCONT below follows the SIGSTOP whatever happened in between.
            HELD.store(t.pid, Ordering::SeqCst);
            send(*t, libc::SIGSTOP).map(|()| {
                pause(Duration::from_secs_f64(p.span_s));
            })
        }
    };
    let end_ns = now_ns();
    let result = match (result, target) {
        (Ok(()), Ok(t)) if p.kind != ChaosKind::PilotKill => send(t, libc::SIGCONT),
        (r, _) => r,
    };
    HELD.store(0, Ordering::SeqCst);
    Injection {
        index,
        kind: p.kind,
        pid,
        t_s,
        start_ns,
        end_ns: if p.kind == ChaosKind::PilotKill {
            start_ns
        } else {
            end_ns
        },
        span_ms: p.span_s * 1e3,
        injected: result.is_ok(),
        error: result.err(),
    }
}

/// What a finished `rollout chaos` did.
#[derive(Debug, Clone, PartialEq)]
pub struct ChaosRun {
    /// Faults injected (each a line of the log).
    pub faults: u64,
    /// The injection log, `OUT/chaos_log.jsonl`.
    pub log: PathBuf,
}

/// `rollout chaos`: waits for the run, then injects the seeded schedule until the quiet end,
/// one line of `OUT/chaos_log.jsonl` per fault. SIGINT, SIGTERM or SIGHUP stop it: what it
/// holds stopped is resumed at once, the fault in progress is logged, and it fails with
/// [`OpsError::Stopped`] naming the signal.
pub fn run(args: &ChaosOptions) -> Result<ChaosRun> {
    let mut next = plan(args)?;
    catch_stop_signals()?;
    let log_path = args.out.join("chaos_log.jsonl");
    let mut log = std::fs::File::create(&log_path)
        .map_err(|e| OpsError::io(format!("creating {}", log_path.display()), e))?;
    let stopped = |index: u64| OpsError::Stopped {
        signal: stop_signal().unwrap_or(0),
        faults: index,
        log: log_path.clone(),
    };
    let write_error = |e| OpsError::io(format!("writing {}", log_path.display()), e);
    if !wait_for_run(&args.out, Duration::from_secs(60))? {
        return Err(stopped(0));
    }
    let t0 = Instant::now();
    let end = args.duration_s - args.quiet_end_s;
    let mut at = args.warmup_s;
    let mut index = 0;
    loop {
        let p = next();
        at += p.gap_s;
        if at + p.span_s > end {
            break;
        }
        let wait = at - t0.elapsed().as_secs_f64();
        if wait > 0.0 && !pause(Duration::from_secs_f64(wait)) {
            return Err(stopped(index));
        }
        let inj = inject(&args.out, index, p, t0);
        writeln!(log, "{}", serde_json::to_string(&inj)?).map_err(write_error)?;
        log.flush().map_err(write_error)?;
        index += 1;
        if stop_signal().is_some() {
            return Err(stopped(index));
        }
        if inj.injected && p.kind == ChaosKind::PilotKill {
            // The next fault waits for the restart, so that faults never overlap.
            wait_for_restart(&args.out, inj.pid, Duration::from_secs(10));
        }
        at = t0.elapsed().as_secs_f64();
    }
    Ok(ChaosRun {
        faults: index,
        log: log_path,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(seed: u64) -> ChaosOptions {
        ChaosOptions {
            out: PathBuf::new(),
            seed,
            duration_s: 60.0,
            warmup_s: 3.0,
            quiet_end_s: 5.0,
            gap_s: vec![1.5, 3.5],
            peer_stop_s: vec![0.1, 1.0],
            plant_stop_s: vec![0.02, 0.5],
        }
    }

    #[test]
    fn a_seed_gives_one_schedule_with_every_kind_in_each_round_and_spans_in_range() {
        let take = |seed| {
            let a = args(seed);
            let mut next = plan(&a).unwrap();
            (0..40).map(|_| next()).collect::<Vec<_>>()
        };
        let a = take(7);
        assert_eq!(a, take(7));
        assert_ne!(a, take(8));
        for round in a.chunks(4) {
            let mut kinds: Vec<_> = round.iter().map(|p| p.kind.as_str()).collect();
            kinds.sort();
            assert_eq!(
                kinds,
                ["gust_stop", "pilot_kill", "pilot_stop", "plant_stop"]
            );
        }
        for p in &a {
            assert!((1.5..3.5).contains(&p.gap_s), "{p:?}");
            let (lo, hi) = match p.kind {
                ChaosKind::PilotKill => (0.0, 0.0),
                ChaosKind::PlantStop => (0.02, 0.5),
                _ => (0.1, 1.0),
            };
            assert!(p.span_s >= lo && p.span_s <= hi, "{p:?}");
        }
    }

    /// A pids directory naming `pid` for the pilot with start time `start`.
    fn pids(name: &str, pid: u32, start: Option<u64>) -> PathBuf {
        let out = std::env::temp_dir().join(format!("rollout-chaos-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        std::fs::create_dir_all(out.join("pids")).unwrap();
        std::fs::write(out.join("pids/pilot"), format!("{pid}\n")).unwrap();
        if let Some(s) = start {
            std::fs::write(out.join("pids/pilot.start"), format!("{s}\n")).unwrap();
        }
        out
    }

    /// A child that lives until killed, killed when dropped.
    struct Sleeper(std::process::Child);

    impl Drop for Sleeper {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }

    fn sleeper() -> Sleeper {
        Sleeper(
            std::process::Command::new("sleep")
                .arg("60")
                .spawn()
                .unwrap(),
        )
    }

    /// Waits at most 5 s for the child to exit: its status, or None if it did not.
    fn exit_of(s: &mut Sleeper) -> Option<std::process::ExitStatus> {
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(5) {
            if let Some(st) = s.0.try_wait().unwrap() {
                return Some(st);
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        None
    }

    const KILL: Planned = Planned {
        kind: ChaosKind::PilotKill,
        gap_s: 0.0,
        span_s: 0.0,
    };

    #[test]
    fn the_start_time_is_the_one_proc_reports_and_lib_sh_records() {
        let mut s = sleeper();
        let pid = s.0.id() as i32;
        // Field 22 read independently: /proc/PID/stat split after the command name.
        let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
        let after = &stat[stat.rfind(')').unwrap() + 2..];
        let want: u64 = after.split(' ').nth(19).unwrap().parse().unwrap();
        assert_eq!(start_time(pid), Some(want));
        s.0.kill().unwrap();
        s.0.wait().unwrap();
        assert_eq!(start_time(pid), None, "an exited process has no start time");
    }

    #[test]
    fn a_pid_with_another_start_time_is_never_signalled_and_the_recorded_one_is() {
        use std::os::unix::process::ExitStatusExt as _;
        let mut s = sleeper();
        let pid = s.0.id();
        let start = start_time(pid as i32).unwrap();
        // The pid now names a process started at another time than the one recorded (what a
        // reused pid looks like): refused, and the process lives on.
        let out = pids("reused", pid, Some(start + 1));
        let inj = inject(&out, 0, KILL, Instant::now());
        assert!(!inj.injected, "{inj:?}");
        assert!(
            inj.error.as_deref().unwrap().contains("not signalled"),
            "{inj:?}"
        );
        assert!(
            s.0.try_wait().unwrap().is_none(),
            "the other process was signalled"
        );
        // No recorded start time: refused too.
        let out = pids("unrecorded", pid, None);
        let inj = inject(&out, 1, KILL, Instant::now());
        assert!(
            !inj.injected && s.0.try_wait().unwrap().is_none(),
            "{inj:?}"
        );
        // The recorded start time: signalled, and the kernel says it died of SIGKILL.
        let out = pids("recorded", pid, Some(start));
        let inj = inject(&out, 2, KILL, Instant::now());
        assert!(inj.injected, "{inj:?}");
        assert_eq!(
            exit_of(&mut s).and_then(|st| st.signal()),
            Some(libc::SIGKILL)
        );
        std::fs::remove_dir_all(&out).unwrap();
    }

    #[test]
    fn a_bad_range_is_refused() {
        let mut a = args(1);
        a.gap_s = vec![2.0, 1.0];
        assert!(plan(&a).is_err());
    }
}
