//! The real-time setup is applied, or refused with one warning per part, as root and as an
//! unprivileged user. Nothing here measures speed.
//!
//! The test process never changes its own scheduling: each test re-executes this test binary
//! with only itself selected (`--exact`) and `ROLLOUT_RT_CHILD=<case>` set; in that child the
//! same test, seeing the variable, applies the case's settings and prints what happened as one
//! JSON line after [`MARKER`] instead of checking anything (see [`run_child`]). There is no
//! child-only test that would pass, having done nothing, in a normal run. Unprivileged
//! children run as uid/gid 65534 when the parent is root. The tests that only mean something
//! as root are in [`needs_root`], `#[ignore]`d ("needs root"): `scripts/test.sh` runs them
//! when it is root and otherwise says it skipped them; run without root they fail naming the
//! uid. A part a root test cannot check on this machine (no `/dev/cpu_dma_latency`) says
//! `SKIPPED: ...` on the terminal (see [`skipped`]).

use std::io::Write;
use std::os::unix::process::CommandExt;
use std::process::{Command, ExitStatus};
use std::sync::Mutex;

use ipc::rt::apply;
use runtime::rt::{RtError, RtMode, RtPart, RtReport, RtSettings, SchedPolicy, parse_cpu_list};
use serde::{Deserialize, Serialize};

/// The variable that makes a re-executed test apply a case instead of checking one.
const CHILD_ENV: &str = "ROLLOUT_RT_CHILD";
/// The prefix of the child's result line on stdout.
const MARKER: &str = "ROLLOUT_RT_RESULT ";
/// The uid and gid the unprivileged cases run as (`nobody`).
const NOBODY: u32 = 65534;
const LATENCY_DEVICE: &str = "/dev/cpu_dma_latency";

/// One child at a time: the latency cases read a system-wide value.
static CHILDREN: Mutex<()> = Mutex::new(());

/// What a child saw.
#[derive(Debug, Serialize, Deserialize)]
struct Outcome {
    /// The report, if `apply` succeeded.
    report: Option<RtReport>,
    /// The error's text, if `apply` failed.
    error: Option<String>,
    /// The part named by a `Refused` error.
    refused_part: Option<String>,
    /// The calling thread's policy and priority before and after `apply`, e.g. `fifo 10`.
    sched_before: String,
    sched_after: String,
    /// The calling thread's CPUs before and after `apply`.
    cpus_before: Vec<usize>,
    cpus_after: Vec<usize>,
    /// The system-wide latency request read through another open of the device: before
    /// `apply`, while the guard lives, after it is dropped (`latency_held` case only).
    latency_probe: Option<[Result<i32, String>; 3]>,
}

fn full_settings() -> RtSettings {
    RtSettings {
        policy: SchedPolicy::Fifo,
        priority: 10,
        lock_memory: true,
        cpu_dma_latency_us: Some(0),
        cpus: vec![0],
    }
}

fn case(name: &str) -> (RtSettings, RtMode) {
    match name {
        "full_try" => (full_settings(), RtMode::Try),
        "off" => (full_settings(), RtMode::Off),
        "fifo_require" => (
            RtSettings {
                policy: SchedPolicy::Fifo,
                priority: 10,
                lock_memory: false,
                cpu_dma_latency_us: None,
                cpus: Vec::new(),
            },
            RtMode::Require,
        ),
        "latency_held" => (
            RtSettings {
                policy: SchedPolicy::Other,
                priority: 0,
                lock_memory: false,
                cpu_dma_latency_us: Some(0),
                cpus: Vec::new(),
            },
            RtMode::Try,
        ),
        other => panic!("unknown case {other:?}"),
    }
}

fn is_root() -> bool {
    // SAFETY: geteuid has no preconditions and cannot fail.
    unsafe { libc::geteuid() == 0 }
}

/// The calling thread's policy and priority, e.g. `other 0`, `fifo 10`.
fn current_sched() -> String {
    // SAFETY: pid 0 is the calling thread; no memory is passed.
    let policy = unsafe { libc::sched_getscheduler(0) };
    let mut param = libc::sched_param { sched_priority: 0 };
    // SAFETY: pid 0 is the calling thread; `param` is writable.
    let rc = unsafe { libc::sched_getparam(0, &mut param) };
    let name = match policy & !libc::SCHED_RESET_ON_FORK {
        _ if policy < 0 || rc != 0 => return format!("error: {}", std::io::Error::last_os_error()),
        libc::SCHED_OTHER => "other".to_owned(),
        libc::SCHED_FIFO => "fifo".to_owned(),
        libc::SCHED_RR => "rr".to_owned(),
        p => format!("policy {p}"),
    };
    format!("{name} {}", param.sched_priority)
}

/// The calling thread's CPUs.
fn current_cpus() -> Vec<usize> {
    // SAFETY: cpu_set_t is a plain bit array; all zeroes is the empty set.
    let mut set: libc::cpu_set_t = unsafe { std::mem::zeroed() };
    // SAFETY: pid 0 is the calling thread; `set` is writable and of the size passed.
    let rc =
        unsafe { libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set) };
    assert_eq!(
        rc,
        0,
        "sched_getaffinity: {}",
        std::io::Error::last_os_error()
    );
    (0..1024)
        // SAFETY: `c` < CPU_SETSIZE (1024), inside the set.
        .filter(|&c| unsafe { libc::CPU_ISSET(c, &set) })
        .collect()
}

/// Reads the system-wide latency request through a fresh open: a binary i32, or text on
/// kernels that give text.
fn read_latency() -> Result<i32, String> {
    let bytes = std::fs::read(LATENCY_DEVICE).map_err(|e| format!("{LATENCY_DEVICE}: {e}"))?;
    if let Ok(b) = <[u8; 4]>::try_from(bytes.as_slice())
        && !bytes.ends_with(b"\n")
    {
        return Ok(i32::from_ne_bytes(b));
    }
    String::from_utf8_lossy(&bytes)
        .trim()
        .parse()
        .map_err(|_| format!("unreadable {bytes:?}"))
}

/// The child's side of [`run_child`]: applies case `name` and prints the outcome after
/// [`MARKER`].
fn apply_case_and_print_what_happened(name: &str) {
    let _ = tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_ansi(false)
        .try_init();
    let (settings, mode) = case(name);
    let probe = name == "latency_held";
    let sched_before = current_sched();
    let cpus_before = current_cpus();
    let latency_before = probe.then(read_latency);
    let result = apply(&settings, mode);
    let sched_after = current_sched();
    let cpus_after = current_cpus();
    let latency_held = probe.then(read_latency);
    let (report, error, refused_part) = match result {
        Ok(guard) => {
            let report = guard.report.clone();
            drop(guard);
            (Some(report), None, None)
        }
        Err(e) => {
            let part = match &e {
                RtError::Refused { part, .. } => Some(part.clone()),
                RtError::Invalid(_) => None,
            };
            (None, Some(e.to_string()), part)
        }
    };
    let latency_after = probe.then(read_latency);
    let latency_probe = match (latency_before, latency_held, latency_after) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    let outcome = Outcome {
        report,
        error,
        refused_part,
        sched_before,
        sched_after,
        cpus_before,
        cpus_after,
        latency_probe,
    };
    let line = serde_json::to_string(&outcome).expect("an outcome serializes");
    // libtest has already printed "test <name> ... " on this line: start a new one.
    println!("\n{MARKER}{line}");
}

/// What a parent sees of one child.
struct Child {
    outcome: Outcome,
    stderr: String,
    status: ExitStatus,
}

/// The temporary directories of the copies are named this, then the test process's id.
const COPY_PREFIX: &str = "rollout-rt-test-";

/// Removes the copies left by test processes that have ended (a copy is 35 MB).
fn remove_copies_of_finished_runs() {
    let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let pid = name.to_str().and_then(|n| n.strip_prefix(COPY_PREFIX));
        if let Some(pid) = pid.filter(|p| !std::path::Path::new("/proc").join(p).exists()) {
            let _ = std::fs::remove_dir_all(e.path());
            println!("removed the copy of finished test run {pid}");
        }
    }
}

/// A copy of the test binary that every user can execute, in a fresh directory of the system's
/// temporary directory (made once per test process).
fn reachable_copy(exe: &std::path::Path) -> std::path::PathBuf {
    use std::os::unix::fs::PermissionsExt;
    static COPY: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();
    COPY.get_or_init(|| {
        remove_copies_of_finished_runs();
        let dir = std::env::temp_dir().join(format!("{COPY_PREFIX}{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temporary directory");
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755))
            .expect("the temporary directory's mode");
        let copy = dir.join("rt_settings");
        std::fs::copy(exe, &copy).expect("copying the test binary");
        std::fs::set_permissions(&copy, std::fs::Permissions::from_mode(0o755))
            .expect("the copy's mode");
        copy
    })
    .clone()
}

/// Runs `case` in a child of this test binary that runs only `test` (the caller), as nobody
/// when `unprivileged` and the parent is root, and returns what the child saw.
///
/// In that child (`ROLLOUT_RT_CHILD` set) it applies the case and returns `None`: the calling
/// test then returns at once. A `test` that is not the caller's name runs no test in the child,
/// which then prints no result, and the parent fails.
fn run_child(test: &str, case: &str, unprivileged: bool) -> Option<Child> {
    if let Ok(child_case) = std::env::var(CHILD_ENV) {
        assert_eq!(
            child_case, case,
            "the child of {test} was asked for another case"
        );
        apply_case_and_print_what_happened(case);
        return None;
    }
    let _one_at_a_time = CHILDREN.lock().unwrap_or_else(|e| e.into_inner());
    let exe = std::env::current_exe().expect("the test binary's path");
    let dropping = unprivileged && is_root();
    // Nobody may not be able to reach the build tree (a checkout under /root): run a copy.
    let exe = if dropping { reachable_copy(&exe) } else { exe };
    let mut cmd = Command::new(&exe);
    // --include-ignored: the root tests are #[ignore]d, and --exact alone would not run them.
    cmd.args([
        "--exact",
        test,
        "--include-ignored",
        "--nocapture",
        "--test-threads=1",
    ])
    .env(CHILD_ENV, case)
    .env_remove("RUST_LOG");
    // SAFETY: geteuid has no preconditions and cannot fail.
    let mut uid = unsafe { libc::geteuid() };
    if dropping {
        cmd.uid(NOBODY).gid(NOBODY);
        uid = NOBODY;
    }
    let out = cmd.output().expect("the child test binary starts");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let Some(line) = stdout
        .lines()
        .find_map(|l| l.split_once(MARKER).map(|(_, rest)| rest))
    else {
        panic!(
            "child {case} printed no result ({}):\n--- stdout\n{stdout}\n--- stderr\n{stderr}",
            out.status
        );
    };
    let outcome: Outcome = serde_json::from_str(line).expect("the child's result line parses");
    println!("child {case} (uid {uid}): {line}");
    if !stderr.trim().is_empty() {
        println!("child {case} stderr:\n{stderr}");
    }
    Some(Child {
        outcome,
        stderr,
        status: out.status,
    })
}

fn part<'a>(report: &'a RtReport, name: &str) -> &'a RtPart {
    report
        .parts
        .iter()
        .find(|p| p.part == name)
        .unwrap_or_else(|| panic!("no {name} part in {report:?}"))
}

/// Says on the terminal that `test` skipped `what` and `why`, even under libtest's output
/// capture (which takes `print!`/`eprint!` but not writes to the stderr handle), so that a
/// skipped check is never read as a passed one.
fn skipped(test: &str, what: &str, why: &str) {
    // One write, on a line of its own amid libtest's progress output.
    let line = format!("\nSKIPPED: {test}: {what}: {why}\n");
    let _ = std::io::stderr().lock().write_all(line.as_bytes());
}

/// Fails unless root: the root cases need CAP_SYS_NICE for SCHED_FIFO and root's
/// `/dev/cpu_dma_latency`, and unprivileged they would only repeat the refusal cases (which
/// run for everyone). A passing root test is never one that checked nothing.
fn require_root(test: &str) {
    // SAFETY: geteuid has no preconditions and cannot fail.
    let uid = unsafe { libc::geteuid() };
    assert!(
        is_root(),
        "{test} needs root (CAP_SYS_NICE, {LATENCY_DEVICE}); running as uid {uid}: \
         scripts/test.sh runs it only as root"
    );
}

fn latency_device_missing(test: &str, report: &RtReport) -> bool {
    let latency = part(report, "cpu_dma_latency");
    let missing = !std::path::Path::new(LATENCY_DEVICE).exists();
    if missing {
        assert!(!latency.applied, "{latency:?}");
        assert!(latency.detail.contains(LATENCY_DEVICE), "{latency:?}");
        skipped(
            test,
            "the latency request",
            &format!(
                "{LATENCY_DEVICE} does not exist here; refused: {}",
                latency.detail
            ),
        );
    }
    missing
}

#[test]
fn unprivileged_scheduler_and_latency_are_refused_with_one_warning_each_and_the_process_goes_on() {
    const TEST: &str = "unprivileged_scheduler_and_latency_are_refused_with_one_warning_each_and_the_process_goes_on";
    let Some(child) = run_child(TEST, "full_try", true) else {
        return;
    };
    assert!(
        child.status.success(),
        "the child exits 0: {}",
        child.status
    );
    let report = child.outcome.report.expect("Try mode returns a report");
    assert_eq!(report.parts.len(), 4, "{report:?}");

    let sched = part(&report, "scheduler");
    assert!(!sched.applied, "{sched:?}");
    assert!(sched.detail.contains("os error"), "{sched:?}");
    assert_eq!(child.outcome.sched_after, child.outcome.sched_before);

    let latency = part(&report, "cpu_dma_latency");
    assert!(!latency.applied, "{latency:?}");
    assert!(latency.detail.contains("os error"), "{latency:?}");

    // Pinning oneself to an allowed CPU needs no privilege.
    let affinity = part(&report, "affinity");
    assert!(affinity.applied, "{affinity:?}");

    // mlockall is allowed up to RLIMIT_MEMLOCK: either outcome, reported as it happened.
    let lock = part(&report, "memory_lock");
    if lock.applied {
        println!("note: mlockall was allowed unprivileged: {}", lock.detail);
    } else {
        assert!(lock.detail.contains("os error"), "{lock:?}");
        println!("note: mlockall was refused unprivileged: {}", lock.detail);
    }

    let warnings: Vec<&str> = child
        .stderr
        .lines()
        .filter(|l| l.contains("WARN") && l.contains("refused"))
        .collect();
    let refused: Vec<&RtPart> = report.refused().collect();
    assert_eq!(
        warnings.len(),
        refused.len(),
        "one warning per refused part:\n{}",
        child.stderr
    );
    for p in refused {
        let lines: Vec<&&str> = warnings
            .iter()
            .filter(|l| l.contains(&format!("{} ({})", p.part, p.requested)))
            .collect();
        assert_eq!(
            lines.len(),
            1,
            "one warning naming {p:?}:\n{}",
            child.stderr
        );
        assert!(lines[0].contains(&p.detail), "{}", lines[0]);
    }
}

#[test]
fn unprivileged_require_mode_fails_naming_the_scheduler() {
    const TEST: &str = "unprivileged_require_mode_fails_naming_the_scheduler";
    let Some(child) = run_child(TEST, "fifo_require", true) else {
        return;
    };
    assert!(child.status.success(), "{}", child.status);
    assert!(child.outcome.report.is_none(), "{:?}", child.outcome);
    assert_eq!(child.outcome.refused_part.as_deref(), Some("scheduler"));
    let error = child.outcome.error.expect("an error");
    assert!(
        error.contains("real-time setting refused: scheduler (fifo 10):")
            && error.contains("os error"),
        "{error}"
    );
    assert_eq!(child.outcome.sched_after, child.outcome.sched_before);
}

#[test]
fn off_mode_touches_nothing_and_reports_no_parts() {
    const TEST: &str = "off_mode_touches_nothing_and_reports_no_parts";
    // As root when possible: that is where something could be applied.
    let Some(child) = run_child(TEST, "off", false) else {
        return;
    };
    assert!(child.status.success(), "{}", child.status);
    let report = child.outcome.report.expect("Off returns a report");
    assert_eq!(report.mode, Some(RtMode::Off));
    assert!(report.parts.is_empty(), "{report:?}");
    assert!(report.all_applied());
    assert_eq!(child.outcome.sched_after, "other 0");
    assert_eq!(child.outcome.sched_after, child.outcome.sched_before);
    assert_eq!(child.outcome.cpus_after, child.outcome.cpus_before);
    assert!(child.stderr.trim().is_empty(), "{}", child.stderr);
}

#[test]
fn off_mode_does_not_even_validate() {
    let settings = RtSettings {
        policy: SchedPolicy::Fifo,
        priority: 100,
        lock_memory: true,
        cpu_dma_latency_us: Some(-5),
        cpus: vec![usize::MAX],
    };
    let guard = apply(&settings, RtMode::Off).expect("Off never fails");
    assert_eq!(
        guard.report,
        RtReport {
            mode: Some(RtMode::Off),
            parts: Vec::new()
        }
    );
}

fn invalid(settings: RtSettings, mode: RtMode) -> String {
    match apply(&settings, mode) {
        Err(RtError::Invalid(why)) => why,
        Err(e) => panic!("expected Invalid for {settings:?}, got {e}"),
        Ok(guard) => panic!("expected Invalid for {settings:?}, got {:?}", guard.report),
    }
}

/// Only the scheduler part, so that a validation gap could at worst hand the kernel an
/// invalid priority (which it refuses) rather than change this process.
fn scheduler_only(policy: SchedPolicy, priority: i32) -> RtSettings {
    RtSettings {
        policy,
        priority,
        lock_memory: false,
        cpu_dma_latency_us: None,
        cpus: Vec::new(),
    }
}

#[test]
fn priorities_outside_the_policy_range_and_cpus_beyond_the_machine_are_invalid_in_any_mode() {
    for mode in [RtMode::Try, RtMode::Require] {
        let why = invalid(scheduler_only(SchedPolicy::Fifo, 0), mode);
        assert!(why.contains("priority 0") && why.contains("fifo"), "{why}");
        let why = invalid(scheduler_only(SchedPolicy::Fifo, 100), mode);
        assert!(why.contains("priority 100"), "{why}");
        let why = invalid(scheduler_only(SchedPolicy::Rr, -1), mode);
        assert!(why.contains("priority -1") && why.contains("rr"), "{why}");
        let why = invalid(scheduler_only(SchedPolicy::Other, 5), mode);
        assert!(why.contains("priority 5") && why.contains("other"), "{why}");

        // SAFETY: sysconf has no preconditions.
        let configured = unsafe { libc::sysconf(libc::_SC_NPROCESSORS_CONF) };
        let beyond = usize::try_from(configured).expect("a CPU count");
        let settings = RtSettings {
            cpus: vec![beyond],
            ..scheduler_only(SchedPolicy::Other, 0)
        };
        let why = invalid(settings, mode);
        assert!(why.contains(&format!("CPU {beyond}")), "{why}");

        let settings = RtSettings {
            cpu_dma_latency_us: Some(-1),
            ..scheduler_only(SchedPolicy::Other, 0)
        };
        let why = invalid(settings, mode);
        assert!(why.contains("-1 us"), "{why}");
    }
    let err = RtError::Invalid("x".to_owned());
    assert_eq!(err.to_string(), "invalid real-time setting: x");
}

#[test]
fn cpu_lists_parse_as_taskset_takes_them() {
    assert_eq!(parse_cpu_list("0").ok(), Some(vec![0]));
    assert_eq!(parse_cpu_list("0,1").ok(), Some(vec![0, 1]));
    assert_eq!(parse_cpu_list("0-3").ok(), Some(vec![0, 1, 2, 3]));
    assert_eq!(parse_cpu_list("0,2-3").ok(), Some(vec![0, 2, 3]));
    assert_eq!(parse_cpu_list("3,1,1-2").ok(), Some(vec![1, 2, 3]));
    assert_eq!(parse_cpu_list("").ok(), Some(vec![]));
    for bad in ["a", "3-1", "1,,2", "1,", "-1", "0-", "1-2-3", "5000"] {
        match parse_cpu_list(bad) {
            Err(RtError::Invalid(why)) => {
                assert!(why.contains(&format!("{bad:?}")), "{bad}: {why}");
                println!("{bad:?}: {why}");
            }
            other => panic!("{bad:?} should be invalid, got {other:?}"),
        }
    }
}

/// The cases that only mean something as root: `#[ignore]`d ("needs root"), run by
/// `scripts/test.sh` only as root (`-- --include-ignored`); elsewhere it skips them by this
/// module's path (`--skip needs_root::`) and says so.
mod needs_root {
    use super::*;

    #[test]
    #[ignore = "needs root: CAP_SYS_NICE for SCHED_FIFO, /dev/cpu_dma_latency; scripts/test.sh runs it as root"]
    fn as_root_fifo_memory_lock_latency_and_affinity_are_applied_and_read_back() {
        const TEST: &str =
            "needs_root::as_root_fifo_memory_lock_latency_and_affinity_are_applied_and_read_back";
        require_root(TEST);
        let Some(child) = run_child(TEST, "full_try", false) else {
            return;
        };
        assert!(child.status.success(), "{}", child.status);
        let report = child.outcome.report.expect("Try mode returns a report");
        assert_eq!(report.mode, Some(RtMode::Try));
        let names: Vec<&str> = report.parts.iter().map(|p| p.part.as_str()).collect();
        assert_eq!(
            names,
            ["affinity", "memory_lock", "cpu_dma_latency", "scheduler"]
        );

        let sched = part(&report, "scheduler");
        assert!(sched.applied, "{sched:?}");
        assert_eq!(sched.requested, "fifo 10");
        assert_eq!(sched.detail, "read back fifo 10");
        assert_eq!(child.outcome.sched_after, "fifo 10");

        let affinity = part(&report, "affinity");
        assert!(affinity.applied, "{affinity:?}");
        assert_eq!(affinity.requested, "cpus 0");
        assert_eq!(affinity.detail, "read back cpus 0");
        assert_eq!(child.outcome.cpus_after, [0]);

        let lock = part(&report, "memory_lock");
        assert!(lock.applied, "{lock:?}");
        assert_eq!(lock.requested, "mlockall");

        if !latency_device_missing(TEST, &report) {
            let latency = part(&report, "cpu_dma_latency");
            assert!(latency.applied, "{latency:?}");
            assert_eq!(latency.requested, "0 us");
            assert_eq!(latency.detail, "read back 0 us");
            assert!(report.all_applied());
        }
        assert!(
            !child.stderr.contains("refused"),
            "no warning expected:\n{}",
            child.stderr
        );
    }

    #[test]
    #[ignore = "needs root: CAP_SYS_NICE for SCHED_FIFO, /dev/cpu_dma_latency; scripts/test.sh runs it as root"]
    fn as_root_the_guard_holds_the_latency_request_until_dropped() {
        const TEST: &str = "needs_root::as_root_the_guard_holds_the_latency_request_until_dropped";
        require_root(TEST);
        let Some(child) = run_child(TEST, "latency_held", false) else {
            return;
        };
        assert!(child.status.success(), "{}", child.status);
        let report = child.outcome.report.expect("Try mode returns a report");
        if latency_device_missing(TEST, &report) {
            return;
        }
        assert!(part(&report, "cpu_dma_latency").applied, "{report:?}");
        let [before, held, after] = child.outcome.latency_probe.expect("the probe ran");
        let (before, held, after) = (
            before.expect("readable before"),
            held.expect("readable while held"),
            after.expect("readable after"),
        );
        println!(
            "system-wide latency request: before {before} us, held {held} us, after {after} us"
        );
        assert_eq!(held, 0, "while the guard lives the request is 0 us");
        if before == 0 {
            skipped(
                TEST,
                "the release on drop",
                "another process already holds a 0 us request",
            );
        } else {
            assert_eq!(after, before, "dropping the guard releases the request");
        }
    }
}
