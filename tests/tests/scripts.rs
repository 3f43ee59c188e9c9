//! The scripts' argument handling and shutdown: every option's value is checked (exit 2 naming
//! the option, never a loop), `--help` is the usage text, and a launch or a soak sent SIGHUP,
//! SIGINT or SIGTERM ends every process it started (a SIGSTOPped one too) and still writes
//! `timing.json`. Every script runs in its own process group under a hang guard that kills the
//! group, so a regression fails instead of hanging the suite.

use std::process::{Command, ExitStatus, Output, Stdio};
use std::time::{Duration, Instant};

use bridge::RunNamespace;
use rollout_tests::{
    Guarded, Proc, json, out_dir, role_pid, run_id, scenario, script_cmd, wait_ticking,
};

/// Longer than any of these runs takes when it works; only a hang reaches it.
const HANG_GUARD: Duration = Duration::from_secs(90);
/// A check of the arguments is done long before this.
const ARGS_GUARD: Duration = Duration::from_secs(20);

/// `scripts/NAME ARGS...` in its own process group (stopped with it), output captured.
fn spawn(name: &str, args: &[&str]) -> Proc {
    script_cmd(name)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .start()
}

/// Waits for `child` at most `limit`; past it stops its whole process group and panics.
fn finish(child: Proc, limit: Duration) -> Output {
    child.wait_timeout(limit)
}

/// Runs a script that must refuse its arguments: exit 2, stderr naming `names`.
fn refused(name: &str, args: &[&str], names: &str) {
    let what = format!("scripts/{name} {}", args.join(" "));
    let o = finish(spawn(name, args), ARGS_GUARD);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{what}: {err}");
    assert!(
        err.contains(names),
        "{what}: the message names {names}: {err}"
    );
}

fn doublet() -> String {
    scenario("sgs_1_34_doublet").to_string_lossy().into_owned()
}

#[test]
fn every_option_with_its_value_missing_exits_2_naming_it() {
    let sc = doublet();
    for opt in [
        "--mode",
        "--pilot",
        "--gust",
        "--duration-s",
        "--out",
        "--set",
        "--run-id",
        "--cpus",
        "--report-every-s",
        "--pilot-restart",
        "--pilot-restart-max",
        "--pilot-restart-backoff-s",
        "--gust-restart",
        "--gust-restart-max",
        "--gust-restart-backoff-s",
        "--foxglove-port",
        "--flightgear",
    ] {
        // Last on the line, and followed by another option (which is not a value).
        refused("launch.sh", &[&sc, opt], opt);
        refused("launch.sh", &[&sc, opt, "--pace"], opt);
        refused("launch.sh", &[&sc, opt, ""], opt);
    }
    for opt in ["--minutes", "--scenario", "--out", "--window-s", "--seed"] {
        refused("soak.sh", &[opt], opt);
        refused("soak.sh", &["--minutes", "1", opt, "--chaos"], opt);
    }
    refused("bench.sh", &["--out"], "--out");
    refused("bench.sh", &["--out", "--install-cyclictest"], "--out");
    refused("bench.sh", &["--sweep-rounds"], "--sweep-rounds");
    for opt in ["--pairs", "--out", "--scenario", "--duration-s", "--set"] {
        refused("record_cost.sh", &[opt], opt);
        refused("record_cost.sh", &[opt, "--rt"], opt);
        refused("record_cost.sh", &[opt, ""], opt);
    }
}

#[test]
fn a_value_that_is_not_a_number_where_one_is_expected_exits_2_naming_it() {
    let sc = doublet();
    for (opt, value) in [
        ("--duration-s", "ten"),
        ("--report-every-s", "1s"),
        ("--pilot-restart-max", "1.5"),
        ("--gust-restart-max", "-1"),
        ("--pilot-restart-backoff-s", "0.2s"),
        ("--gust-restart-backoff-s", "x"),
        ("--cpus", "first"),
        ("--foxglove-port", "eighty"),
        ("--foxglove-port", "65536"),
        ("--flightgear", "no-port"),
    ] {
        refused("launch.sh", &[&sc, opt, value], opt);
    }
    refused("launch.sh", &[&sc, "--set", "duration_s"], "--set");
    refused("launch.sh", &[&sc, "--mode", "fast"], "--mode");
    for (opt, value) in [
        ("--minutes", "2.5"),
        ("--window-s", "ten"),
        ("--seed", "-3"),
    ] {
        refused("soak.sh", &["--minutes", "1", opt, value], opt);
    }
    refused("soak.sh", &["--minutes", "0"], "--minutes");
    refused("soak.sh", &[], "--minutes");
    refused("launch.sh", &[&sc, "--no-such-option"], "--no-such-option");
    refused("soak.sh", &["--no-such-option"], "--no-such-option");
    refused("bench.sh", &["--no-such-option"], "--no-such-option");
    refused("bench.sh", &["--sweep-rounds", "two"], "--sweep-rounds");
    refused("bench.sh", &["--sweep-rounds", "0"], "--sweep-rounds");
    refused("record_cost.sh", &["--no-such-option"], "--no-such-option");
    refused("record_cost.sh", &["--pairs", "two"], "--pairs");
    refused("record_cost.sh", &["--pairs", "0"], "--pairs");
    refused("record_cost.sh", &["--duration-s", "20s"], "--duration-s");
    // The pairs vary the log themselves: an override of it would make both sides alike.
    refused("record_cost.sh", &["--set", "run_log=true"], "run_log");
    // --rt did nothing (both passes always run): it is gone, not silently accepted.
    refused("bench.sh", &["--rt"], "--rt");
    refused("test.sh", &["--no-such-option"], "--no-such-option");
}

#[test]
fn help_is_the_usage_text_not_the_script() {
    for name in [
        "launch.sh",
        "soak.sh",
        "bench.sh",
        "test.sh",
        "record_cost.sh",
    ] {
        let o = finish(spawn(name, &["--help"]), ARGS_GUARD);
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{name} --help: {:?}", o.status);
        assert!(text.starts_with("Usage: scripts/"), "{name}: {text}");
        for code in [
            "set -uo",
            "set -euo",
            "#!/usr/bin/env bash",
            "$#",
            "case \"$1\"",
            "EOF",
        ] {
            assert!(
                !text.contains(code),
                "{name} --help shows code ({code}): {text}"
            );
        }
    }
    // Without a scenario the launcher prints the usage on stderr and refuses.
    let o = finish(spawn("launch.sh", &[]), ARGS_GUARD);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).starts_with("Usage: scripts/launch.sh"));
}

/// The start time of process `pid` (/proc/PID/stat field 22), if it exists and is no zombie.
fn start_time(pid: i32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let fields: Vec<&str> = stat.rsplit_once(") ")?.1.split_whitespace().collect();
    (fields[0] != "Z").then(|| fields[19].parse().ok())?
}

/// The state letter of process `pid` (R, S, T, ...).
fn state(pid: i32) -> Option<char> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    stat.rsplit_once(") ")?.1.chars().next()
}

/// Every live descendant of `root`, with its start time (so that a reused pid is not taken
/// for it later).
fn descendants(root: i32) -> Vec<(i32, u64)> {
    let mut parent_of: Vec<(i32, i32)> = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Some(pid) = e.file_name().to_str().and_then(|s| s.parse::<i32>().ok()) else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else {
            continue;
        };
        let Some((_, rest)) = stat.rsplit_once(") ") else {
            continue;
        };
        if let Some(ppid) = rest.split_whitespace().nth(1).and_then(|s| s.parse().ok()) {
            parent_of.push((pid, ppid));
        }
    }
    let mut found = vec![root];
    let mut i = 0;
    while i < found.len() {
        let p = found[i];
        found.extend(parent_of.iter().filter(|(_, pp)| *pp == p).map(|(c, _)| *c));
        i += 1;
    }
    found[1..]
        .iter()
        .filter_map(|&p| start_time(p).map(|t| (p, t)))
        .collect()
}

/// Those of `procs` still running (the same pid with the same start time) 2 s after the
/// script ended (a grandchild, such as a script's `sleep`, may outlive its parent briefly).
fn still_running(procs: &[(i32, u64)]) -> Vec<i32> {
    let running = || -> Vec<i32> {
        procs
            .iter()
            .filter(|(p, t)| start_time(*p) == Some(*t))
            .map(|(p, _)| *p)
            .collect()
    };
    let t0 = Instant::now();
    while !running().is_empty() && t0.elapsed() < Duration::from_secs(2) {
        std::thread::sleep(Duration::from_millis(20));
    }
    running()
}

/// Sends `sig` (to the process group when `group`: what Ctrl-C, or Q in pilot-human, does).
fn send(child: &Proc, sig: i32, group: bool) {
    let pid = child.id() as i32;
    // SAFETY: kill(2) on the child (or its process group) this test created.
    assert_eq!(
        unsafe { libc::kill(if group { -pid } else { pid }, sig) },
        0,
        "kill"
    );
}

fn expect_signal_exit(st: ExitStatus, sig: i32, what: &str, err: &str) {
    assert_eq!(st.code(), Some(128 + sig), "{what}: {st:?}\n{err}");
}

/// A real-time launch of 60 s stopped early by `sig`, with `stopped` roles SIGSTOPped first.
fn stop_a_launch(tag: &str, sig: i32, group: bool, stopped: &[&str]) {
    let id = run_id(tag);
    let out = out_dir(&id);
    let out_s = out.to_string_lossy().into_owned();
    let sc = doublet();
    let mut child = spawn(
        "launch.sh",
        &[&sc, "--duration-s", "60", "--run-id", &id, "--out", &out_s],
    );
    wait_ticking(&out, &mut child);
    let procs = descendants(child.id() as i32);
    for role in ["plant", "pilot", "gust"] {
        let p = role_pid(&out, role).unwrap();
        assert!(
            procs.iter().any(|(d, _)| *d == p),
            "{role} (pid {p}) is a child of the launcher: {procs:?}"
        );
    }
    for role in stopped {
        let p = role_pid(&out, role).unwrap();
        // SAFETY: kill(2) on a process of this test's run.
        assert_eq!(unsafe { libc::kill(p, libc::SIGSTOP) }, 0);
        let t0 = Instant::now();
        while state(p) != Some('T') {
            assert!(
                t0.elapsed() < Duration::from_secs(10),
                "{role} never stopped"
            );
            std::thread::sleep(Duration::from_millis(5));
        }
    }
    send(&child, sig, group);
    let what = format!("launch.sh sent signal {sig} (stopped: {stopped:?})");
    let o = finish(child, HANG_GUARD);
    let err = String::from_utf8_lossy(&o.stderr);
    expect_signal_exit(o.status, sig, &what, &err);
    assert_eq!(
        still_running(&procs),
        Vec::<i32>::new(),
        "{what}: left running\n{err}"
    );
    assert!(
        bridge::list_nodes(&RunNamespace::new(&id).unwrap())
            .unwrap()
            .is_empty(),
        "{what}: iceoryx2 nodes left"
    );
    // What the run got to: the merged timing of a run shorter than asked for, and its plot.
    let timing = out.join("timing.json");
    assert!(timing.exists(), "{what}: no timing.json\n{err}");
    let t = json(&timing);
    let ticks = t["plant"]["ticks"].as_u64().unwrap();
    assert!(ticks > 0 && ticks < 60_000, "{what}: {ticks} ticks");
    assert!(out.join("timeseries.svg").exists(), "{what}: no plot");
    assert!(
        !err.contains('\u{1b}'),
        "{what}: ANSI escapes in a log that is no terminal:\n{err}"
    );
    assert!(
        !err.contains("No config file was loaded"),
        "{what}: iceoryx2's config warning:\n{err}"
    );
}

#[test]
fn a_launch_sent_sighup_ends_every_process_and_writes_timing() {
    stop_a_launch("hup", libc::SIGHUP, false, &[]);
}

#[test]
fn a_launch_sent_sigint_to_its_group_ends_every_process_and_writes_timing() {
    // Ctrl-C on a terminal, and Q in pilot-human, signal the whole foreground group.
    stop_a_launch("int", libc::SIGINT, true, &[]);
}

#[test]
fn a_launch_sent_sigterm_ends_every_process_and_writes_timing() {
    stop_a_launch("term", libc::SIGTERM, false, &[]);
}

#[test]
fn a_stopped_child_is_still_ended() {
    stop_a_launch("stopped", libc::SIGTERM, false, &["pilot", "gust"]);
}

#[test]
fn a_child_that_ignores_sigterm_is_killed_after_the_timeout() {
    let dir = out_dir(&run_id("stubborn-prog"));
    let prog = dir.join("stubborn-gust");
    std::fs::write(
        &prog,
        "#!/usr/bin/env bash\ntrap '' TERM INT HUP\nwhile :; do sleep 0.1; done\n",
    )
    .unwrap();
    std::fs::set_permissions(&prog, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    let id = run_id("stubborn");
    let out = out_dir(&id);
    let out_s = out.to_string_lossy().into_owned();
    let sc = doublet();
    let mut child = spawn(
        "launch.sh",
        &[
            &sc,
            "--gust",
            prog.to_str().unwrap(),
            "--run-id",
            &id,
            "--out",
            &out_s,
        ],
    );
    let t0 = Instant::now();
    while !["plant", "pilot", "gust"]
        .iter()
        .all(|r| role_pid(&out, r).is_some())
    {
        assert!(child.try_wait().is_none(), "the launch ended");
        assert!(t0.elapsed() < Duration::from_secs(60), "nothing started");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(500));
    let procs = descendants(child.id() as i32);
    send(&child, libc::SIGTERM, false);
    let o = finish(child, HANG_GUARD);
    let err = String::from_utf8_lossy(&o.stderr);
    expect_signal_exit(o.status, libc::SIGTERM, "stubborn", &err);
    assert!(err.contains("sending SIGKILL"), "{err}");
    assert_eq!(
        still_running(&procs),
        Vec::<i32>::new(),
        "left running\n{err}"
    );
}

/// A soak (plain, or `--chaos` with a process held stopped by the injector) sent SIGTERM ends
/// the probe or the injector, the launcher and the run's processes, and the run still writes
/// its timing.json.
fn stop_a_soak(chaos: bool) {
    let out = out_dir(&run_id(if chaos { "chaossoak" } else { "soak" }));
    let out_s = out.to_string_lossy().into_owned();
    let mut args = vec!["--minutes", "1", "--window-s", "5", "--out", &out_s];
    if chaos {
        args.push("--chaos");
    }
    let mut child = spawn("soak.sh", &args);
    wait_ticking(&out, &mut child);
    if chaos {
        // Until the injector holds a process stopped (the first fault comes after 3 s of
        // warm-up and a 1.5-3.5 s gap; a kill comes first at most once per round of four).
        let t0 = Instant::now();
        'held: loop {
            for role in ["plant", "pilot", "gust"] {
                if role_pid(&out, role).and_then(state) == Some('T') {
                    break 'held;
                }
            }
            assert!(child.try_wait().is_none(), "the soak ended");
            assert!(
                t0.elapsed() < Duration::from_secs(45),
                "the injector never stopped a process"
            );
            std::thread::sleep(Duration::from_millis(2));
        }
    }
    let procs = descendants(child.id() as i32);
    assert!(
        procs.len() >= 5,
        "probe or injector, launcher, three processes: {procs:?}"
    );
    send(&child, libc::SIGTERM, false);
    let what = if chaos { "soak.sh --chaos" } else { "soak.sh" };
    let o = finish(child, HANG_GUARD);
    let err = String::from_utf8_lossy(&o.stderr);
    expect_signal_exit(o.status, libc::SIGTERM, what, &err);
    assert_eq!(
        still_running(&procs),
        Vec::<i32>::new(),
        "{what}: left running\n{err}"
    );
    let t = json(&out.join("timing.json"));
    assert!(
        t["plant"]["ticks"].as_u64().unwrap() < 60_000,
        "{what}: {t}"
    );
}

#[test]
fn a_soak_sent_sigterm_ends_the_probe_the_launcher_and_the_run() {
    stop_a_soak(false);
}

#[test]
fn a_chaos_soak_sent_sigterm_while_a_process_is_held_stopped_ends_everything() {
    stop_a_soak(true);
}

#[test]
fn the_scripts_find_the_binaries_in_cargo_target_dir() {
    // A target directory without binaries: the launcher looks there, not in target/.
    let empty = out_dir(&run_id("notarget"));
    let o = Command::new(rollout_tests::root().join("scripts/launch.sh"))
        .arg(doublet())
        .args(["--out"])
        .arg(empty.join("out"))
        .env("ROLLOUT_NO_BUILD", "1")
        .env_remove("ROLLOUT_BIN_DIR")
        .env("CARGO_TARGET_DIR", &empty)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .start();
    let o = finish(o, ARGS_GUARD);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    let want = format!("no Rust binary {}/release/rollout", empty.display());
    assert!(err.contains(&want), "{err}");
}

/// `scripts/lib.sh`'s check of the bash version (every script sources it first), called with
/// other versions than this bash's: `BASH_VERSINFO` is read-only, so the check takes the
/// version as its arguments, and lib.sh calls it with the running bash's.
#[test]
fn a_bash_older_than_5_1_is_refused_naming_the_version_found_and_the_one_needed() {
    for (major, minor, ok) in [
        ("3", "2", false),
        ("4", "4", false),
        ("5", "0", false),
        ("5", "1", true),
        ("5", "2", true),
        ("6", "0", true),
    ] {
        let o = Command::new("bash")
            .arg("-c")
            .arg(r#"me=launch; root="$1"; . "$root/scripts/lib.sh" && require_bash "$2" "$3" && echo went on"#)
            .arg("bash")
            .arg(rollout_tests::root())
            .args([major, minor])
            .output_within(ARGS_GUARD);
        let (out, err) = (
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr),
        );
        if ok {
            assert!(o.status.success(), "bash {major}.{minor}: {err}");
            assert_eq!(out.trim(), "went on", "bash {major}.{minor}");
        } else {
            assert_eq!(o.status.code(), Some(2), "bash {major}.{minor}: {err}");
            assert!(out.is_empty(), "bash {major}.{minor} went on: {out}");
            assert!(
                err.starts_with("launch: needs bash 5.1 or newer")
                    && err.contains(&format!("found bash {major}.{minor}")),
                "bash {major}.{minor}: {err}"
            );
        }
    }
}

/// A soak whose run fails at once (its pilot does not exist) stops the clock probe beside it
/// instead of waiting out the probe's minute, and fails.
#[test]
fn a_soak_whose_launch_fails_at_once_stops_its_probe_and_fails_within_seconds() {
    let out = out_dir(&run_id("soakfail"));
    let out_s = out.to_string_lossy().into_owned();
    let child = spawn(
        "soak.sh",
        &[
            "--minutes",
            "1",
            "--pilot",
            "/nonexistent/pilot",
            "--out",
            &out_s,
        ],
    );
    let soak = child.id() as i32;
    // Well short of the probe's 60 s: a soak still running then waited it out.
    let o = finish(child, Duration::from_secs(40));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("/nonexistent/pilot"),
        "the launch named it: {err}"
    );
    assert!(err.contains("stopping the clock probe"), "{err}");
    // No probe of this soak left (its command line names the soak's output directory).
    let probes: Vec<String> = std::fs::read_dir("/proc")
        .unwrap()
        .flatten()
        .filter_map(|e| std::fs::read(e.path().join("cmdline")).ok())
        .map(|c| String::from_utf8_lossy(&c).replace('\0', " "))
        .filter(|c| c.contains("clockprobe") && c.contains(&out_s))
        .collect();
    assert!(probes.is_empty(), "soak {soak} left its probe: {probes:?}");
}
