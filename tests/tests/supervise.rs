//! Supervised runs: the launcher's restart policies (a pilot killed and restarted, counted
//! exactly by the launcher, the plant and the processes themselves), their strict config
//! errors, and the chaos soak's verdict rules (the 60-second chaos soak itself is in `soaks.rs`).

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use rollout_tests::{
    Guarded, assert_accounts_complete, assert_ok, bin, fault_count, json, launch_cmd, lines,
    out_dir, run_id, scenario, signal,
};
use serde_json::Value;

const SCENARIO: &str = "sgs_1_34_bank_into_swerve";

/// The pid the launcher recorded for `role`, once it names another process than `not`.
fn pid_of(out: &Path, role: &str, not: Option<u32>, limit: Duration) -> u32 {
    let t0 = Instant::now();
    loop {
        let pid = std::fs::read_to_string(out.join("pids").join(role))
            .ok()
            .and_then(|t| t.trim().parse::<u32>().ok());
        if let Some(p) = pid.filter(|p| Some(*p) != not) {
            return p;
        }
        assert!(t0.elapsed() < limit, "no new {role} pid within {limit:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn an_on_failure_pilot_killed_three_times_is_restarted_three_times_and_nothing_is_lost() {
    let id = run_id("rs");
    let out = out_dir(&id);
    let launch = launch_cmd(
        SCENARIO,
        &id,
        &out,
        &[
            "--duration-s",
            "20",
            "--pilot-restart",
            "on-failure",
            "--pilot-restart-max",
            "3",
            "--pilot-restart-backoff-s",
            "0.2",
        ],
    )
    .stdout(Stdio::piped())
    .stderr(Stdio::piped())
    .start();
    let mut pid = pid_of(&out, "pilot", None, Duration::from_secs(20));
    let t0 = Instant::now();
    let mut killed = Vec::new();
    for at in [4, 9, 14].map(Duration::from_secs) {
        std::thread::sleep(at.saturating_sub(t0.elapsed()));
        signal(pid, libc::SIGKILL);
        killed.push(pid);
        pid = pid_of(&out, "pilot", Some(pid), Duration::from_secs(5));
    }
    // A 20 s run; only a hang reaches the limit.
    let o = launch.wait_timeout(Duration::from_secs(120));
    assert_ok(&o);

    // The launcher: three restarts, each of the process killed, by SIGKILL.
    let log = lines(&out.join("restarts.jsonl"));
    assert_eq!(log.len(), 3, "{log:?}");
    for (n, (l, k)) in log.iter().zip(&killed).enumerate() {
        assert_eq!(l["peer"], "pilot");
        assert_eq!(l["attempt"], n as u64 + 1);
        assert_eq!(l["old_pid"], *k);
        assert_eq!(
            (l["exit_code"].as_i64(), l["signal"].as_i64()),
            (Some(137), Some(9))
        );
    }
    let t = json(&out.join("timing.json"));
    let plant = &t["plant"];
    assert_eq!(plant["ticks"], 20_000, "the plant kept stepping to the end");
    // The plant, independently: three handovers, to the pids the launcher started.
    assert_eq!(fault_count(plant, "pilot_handover"), 3);
    let pilots: Vec<&Value> = plant["processes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|a| a["peer"] == "pilot")
        .collect();
    assert_eq!(pilots.len(), 4, "{pilots:?}");
    for (a, l) in pilots[1..].iter().zip(&log) {
        assert_eq!(a["process"], l["new_pid"]);
    }
    assert_accounts_complete(plant);
    let received: u64 = pilots
        .iter()
        .map(|a| a["seq"]["received"].as_u64().unwrap())
        .sum();
    assert_eq!(plant["commands"]["received"], received);
    assert_eq!(plant["commands"]["lost"], 0);
    // The last pilot's own count: the plant read all it sent but the answers to its last
    // tick and to the FINISHED state.
    let sent = t["pilot"]["answered"].as_u64().unwrap();
    assert_eq!(t["pilot"]["pid"], pilots[3]["process"]);
    let got = pilots[3]["seq"]["received"].as_u64().unwrap();
    assert!(
        (got..=got + 2).contains(&sent),
        "sent {sent}, received {got}"
    );
    // Each restart event: found stale by the 50-tick limit, recovered by the new pid's
    // first fresh command.
    let restarts = t["restarts"].as_array().unwrap();
    assert_eq!(restarts.len(), 3);
    for r in restarts {
        let tick = |k: &str| r[k].as_u64().unwrap_or_else(|| panic!("{k}: {r}"));
        let last = tick("last_answered_tick");
        assert_eq!(tick("detected_tick"), last + 51, "{r}");
        assert!(tick("recovered_tick") > tick("detected_tick"), "{r}");
        assert_eq!(tick("ticks_to_recover"), tick("recovered_tick") - last);
        // The new pilot's first command normally is fresh; a late first one only delays it.
        assert!(tick("handover_tick") <= tick("recovered_tick"), "{r}");
    }
}

#[test]
fn bad_restart_settings_are_refused_naming_the_file_the_key_and_the_range() {
    let sc = scenario(SCENARIO);
    for (set, needle) in [
        (
            "processes.pilot_restart=sometimes",
            "must be one of never, on-failure, always",
        ),
        (
            "processes.gust_restart_max=-1",
            "must be an integer in [0, 10000]",
        ),
        (
            "processes.pilot_restart_backoff_s=100",
            "must be a finite number in [0, 60] s",
        ),
    ] {
        let o = std::process::Command::new(bin("rollout"))
            .arg("processes")
            .arg(&sc)
            .args(["--set", set])
            .output_within(Duration::from_secs(60));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{set}: {err}");
        let key = set.split('=').next().unwrap();
        assert!(err.contains(&format!("key `{key}`")), "{err}");
        assert!(err.contains(needle) && err.contains(SCENARIO), "{err}");
    }
    // The launcher's flag is the same key, checked the same way, before anything starts.
    let id = run_id("rsbad");
    let out = out_dir(&id);
    let o = launch_cmd(SCENARIO, &id, &out, &["--pilot-restart", "sometimes"])
        .output_within(Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("key `processes.pilot_restart`"), "{err}");
    assert!(!out.join("timing_plant.json").exists());
}
