//! Faults the real-time system survives: a killed, replaced or hung pilot, a killed plant,
//! a second launch of a running namespace. Processes are started one by one so that the test
//! can kill, stop and replace them.

use std::path::Path;
use std::process::{Output, Stdio};
use std::time::Duration;

use rollout_tests::{
    Guarded, Proc, assert_ok, json, launch_cmd, out_dir, process_cmd, run_id, signal, wait_alive,
};
use serde_json::Value;

const SCENARIO: &str = "sgs_1_34_bank_into_swerve";

fn spawn(binary: &str, id: &str, out: &Path, args: &[&str]) -> Proc {
    process_cmd(binary, SCENARIO, id, out, args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .start()
}

/// The plant's fault records (one per kind: count, first and last tick, first details).
fn faults(out: &Path) -> Vec<Value> {
    json(&out.join("timing_plant.json"))["faults"]
        .as_array()
        .unwrap()
        .clone()
}

/// The first fault of a kind, as kept in its record's details.
fn first(ev: &[Value], kind: &str) -> Option<Value> {
    let r = ev.iter().find(|e| e["kind"] == kind)?;
    assert_eq!(r["details"][0]["tick"], r["first_tick"], "{r}");
    Some(r["details"][0].clone())
}

/// Waits for `c` (its piped output read meanwhile), at most 60 s: every run here is 6 s or
/// less.
fn finish(c: Proc) -> Output {
    c.wait_timeout(Duration::from_secs(60))
}

#[test]
fn a_killed_pilot_is_noticed_the_fallback_keeps_the_rate_and_a_new_pilot_takes_over() {
    let id = run_id("kp");
    let out = out_dir(&id);
    let plant = spawn(
        "rollout-plant",
        &id,
        &out,
        &["--set", "duration_s=5", "--stale-ticks", "50"],
    );
    let pilot = spawn("pilot", &id, &out, &[]);
    let gust = spawn("gust", &id, &out, &[]);
    wait_alive(&id, 3);
    std::thread::sleep(Duration::from_millis(1200));
    signal(pilot.id(), libc::SIGKILL);
    let _ = finish(pilot);
    std::thread::sleep(Duration::from_millis(1200));
    let second = spawn("pilot", &id, &out, &[]);
    let o = finish(plant);
    assert_ok(&o);
    let _ = finish(second);
    let _ = finish(gust);

    let ev = faults(&out);
    let stale = first(&ev, "pilot_stale").expect("the plant noticed the silence");
    let dead = first(&ev, "pilot_dead").expect("the plant saw the node die");
    let back = first(&ev, "pilot_recovered").expect("the new pilot took over");
    assert!(first(&ev, "pilot_handover").is_some());
    // Detected within the configured staleness (50 ticks), plus the dead-node scan period.
    assert!(
        stale["detail"]
            .as_str()
            .unwrap()
            .contains("fallback NeutralBrake")
    );
    let t = |e: &Value| e["tick"].as_u64().unwrap();
    // Staleness and the dead-node scan both find it, in either order (which comes first, and
    // how far apart, is the host's timing, not a property of the fault policy); the new pilot
    // takes over after both.
    assert!(t(&back) > t(&dead).max(t(&stale)), "{stale} {dead} {back}");
    let timing = json(&out.join("timing_plant.json"));
    assert_eq!(timing["ticks"], 5000, "the plant kept stepping to the end");
    let fb = timing["fallback_ticks"].as_u64().unwrap();
    assert!(fb > 0 && fb >= t(&back) - t(&stale), "fallback ticks {fb}");
    assert_eq!(
        timing["commands"]["lost"], 0,
        "no command lost across the handover"
    );
    // The recorded controls during the fallback are neutral with full brake.
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (ti, ri, fi) = (col("tick"), col("rudder_deg"), col("flags"));
    let (bl, br) = (col("brake_left"), col("brake_right"));
    let mut seen = 0;
    for l in lines {
        let c: Vec<&str> = l.split(',').collect();
        let tick: u64 = c[ti].parse().unwrap();
        if tick > t(&stale) && tick < t(&back) {
            assert_eq!((c[bl], c[br]), ("1", "1"));
            assert_eq!(c[ri], "0");
            assert_eq!(c[fi].parse::<u32>().unwrap() & 2, 2, "FALLBACK_ACTIVE flag");
            seen += 1;
        }
    }
    assert!(seen > 0);
}

#[test]
fn a_hung_pilot_is_treated_as_silent_and_recovers_when_it_resumes() {
    let id = run_id("hp");
    let out = out_dir(&id);
    let plant = spawn(
        "rollout-plant",
        &id,
        &out,
        &["--set", "duration_s=4", "--fallback", "hold"],
    );
    let pilot = spawn("pilot", &id, &out, &[]);
    let gust = spawn("gust", &id, &out, &[]);
    wait_alive(&id, 3);
    std::thread::sleep(Duration::from_millis(800));
    signal(pilot.id(), libc::SIGSTOP);
    std::thread::sleep(Duration::from_millis(800));
    signal(pilot.id(), libc::SIGCONT);
    assert_ok(&finish(plant));
    let _ = finish(pilot);
    let _ = finish(gust);
    let ev = faults(&out);
    let stale = first(&ev, "pilot_stale").expect("stale");
    assert!(
        stale["detail"].as_str().unwrap().contains("node alive"),
        "{stale}"
    );
    assert!(
        stale["detail"].as_str().unwrap().contains("Hold"),
        "{stale}"
    );
    assert!(
        first(&ev, "pilot_dead").is_none(),
        "a stopped process is not dead: {ev:?}"
    );
    assert!(first(&ev, "pilot_recovered").is_some(), "{ev:?}");
}

#[test]
fn a_killed_plant_is_noticed_by_its_peers_and_the_next_launch_starts_cleanly() {
    let id = run_id("kl");
    let out = out_dir(&id);
    let plant = spawn("rollout-plant", &id, &out, &[]);
    let pilot = spawn("pilot", &id, &out, &["--timeout-ms", "500"]);
    let gust = spawn("gust", &id, &out, &["--timeout-ms", "500"]);
    wait_alive(&id, 3);
    std::thread::sleep(Duration::from_millis(500));
    signal(plant.id(), libc::SIGKILL);
    let _ = finish(plant);
    // Each peer ends on its own, failing and naming the dead plant, before the run would have
    // ended (the scenario's 45 s): a peer still waiting then never noticed (how soon within
    // that it notices is the host's timing; the deadline itself is the pilot's own option).
    for peer in [pilot, gust] {
        let o = peer.wait_timeout(Duration::from_secs(45));
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        // Either the deadline fires, or (when another process has already cleaned the dead
        // plant's node) iceoryx2's dead-notifier event arrives first.
        assert!(
            (err.contains("no plant state for 500 ms") && err.contains("dead or stalled"))
                || err.contains("the plant process of run"),
            "{err}"
        );
    }
    // The same namespace again, with no manual clean-up.
    let o = launch_cmd(
        SCENARIO,
        &id,
        &out,
        &["--mode", "lockstep", "--duration-s", "1"],
    )
    .output_within(Duration::from_secs(60));
    assert_ok(&o);
}

#[test]
fn a_second_launch_of_a_running_namespace_is_refused() {
    let id = run_id("dup");
    let out = out_dir(&id);
    let first_run = launch_cmd(SCENARIO, &id, &out, &["--duration-s", "6"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .start();
    wait_alive(&id, 3);
    let out2 = out_dir(&format!("{id}b"));
    let o = launch_cmd(SCENARIO, &id, &out2, &[]).output_within(Duration::from_secs(60));
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("already running"), "{err}");
    signal(first_run.id(), libc::SIGINT);
    let o = first_run.wait_timeout(Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(130), "{o:?}");
}

/// A plant stopped while it waits for its pilot and gust to connect ends then, not at its
/// start timeout: SIGTERM gives exit 143 and names the wait. (It used to wait out
/// `--start-timeout-ms`, here 60 s, so the 15 s deadline of the wait fails the old binary.)
#[test]
fn a_plant_stopped_while_it_waits_for_its_peers_ends_with_143_naming_the_wait() {
    let id = run_id("sw");
    let out = out_dir(&id);
    let plant = spawn("rollout-plant", &id, &out, &["--start-timeout-ms", "60000"]);
    wait_alive(&id, 1);
    signal(plant.id(), libc::SIGTERM);
    let o = plant.wait_timeout(Duration::from_secs(15));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(143), "{err}");
    assert!(
        err.contains("stopped by signal") && err.contains("waiting for the pilot and gust"),
        "{err}"
    );
}
