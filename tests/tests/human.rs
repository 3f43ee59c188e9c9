//! `pilot-human` flown through a pseudo-terminal: the launcher runs in a new session whose
//! controlling terminal is the pty, the test types on the master side as a person would (a
//! held key is its auto-repeat) and reads the screen, then checks what the plant recorded.

use std::process::ExitStatus;
use std::time::Duration;

use rollout_tests::pty::Pty;
use rollout_tests::{Proc, launch_cmd, out_dir, run_id};

/// The launcher's exit status, within `within` (past it, it is stopped and the test fails).
fn wait(child: Proc, within: Duration) -> ExitStatus {
    child.wait_timeout(within).status
}

/// The `rudder_deg` column of a run against its `time_s`.
fn rudder_deg(out: &std::path::Path) -> Vec<(f64, f64)> {
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (t, r) = (col("time_s"), col("rudder_deg"));
    lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[t].parse().unwrap(), c[r].parse().unwrap())
        })
        .collect()
}

fn launch(pty: &Pty, id: &str, out: &std::path::Path, duration_s: &str) -> Proc {
    launch_with(pty, id, out, duration_s, &[])
}

fn launch_with(
    pty: &Pty,
    id: &str,
    out: &std::path::Path,
    duration_s: &str,
    extra: &[&str],
) -> Proc {
    let mut args = vec![
        "--mode",
        "lockstep",
        "--pace",
        "--pilot",
        "pilot-human",
        "--duration-s",
        duration_s,
    ];
    args.extend_from_slice(extra);
    pty.spawn(launch_cmd("sgs_1_34_centerline", id, out, &args))
}

/// The named columns of every row of a run's `timeseries.csv`.
fn columns(out: &std::path::Path, names: &[&str]) -> Vec<Vec<f64>> {
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at: Vec<usize> = names
        .iter()
        .map(|n| {
            head.iter()
                .position(|h| h == n)
                .unwrap_or_else(|| panic!("no column {n}"))
        })
        .collect();
    lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            at.iter().map(|&i| c[i].parse().unwrap()).collect()
        })
        .collect()
}

#[test]
fn holding_left_gives_positive_rudder_that_springs_back_after_release() {
    let id = run_id("hu");
    let out = out_dir(&id);
    let mut pty = Pty::open();
    let child = launch(&pty, &id, &out, "5");
    pty.wait_for("gamepad:", Duration::from_secs(30));
    // Left arrow, as its auto-repeat sends it (every 30 ms) for a second.
    pty.hold(b"\x1b[D", Duration::from_secs(1), Duration::from_millis(30));
    let st = wait(child, Duration::from_secs(60));
    let screen = pty.text();
    assert!(st.success(), "launcher: {st:?}\n{screen}");
    for word in [
        "heading",
        "lateral",
        "ground speed",
        "airspeed",
        "wind",
        "rudder",
        "brakes",
        "nose wheel",
        "tail-wheel lock",
        "FALLBACK",
        "tick",
        "Left/Right pedals",
    ] {
        assert!(screen.contains(word), "the display lacks {word}");
    }
    // Alternate screen left and cursor shown again: the terminal is back.
    assert!(screen.contains("\x1b[?1049l") && screen.contains("\x1b[?25h"));
    let r = rudder_deg(&out);
    let (peak_i, &(peak_t, peak)) = r
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.1.total_cmp(&b.1.1))
        .unwrap();
    // The left pedal is positive rudder (nose left), to the stop (30 deg) in 0.5 s of travel.
    assert!(peak > 20.0, "peak rudder {peak} deg at {peak_t} s");
    let lowest = r.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
    assert!(lowest > -0.5, "never the wrong way: {lowest} deg");
    let deflected: Vec<f64> = r.iter().filter(|x| x.1 > 1.0).map(|x| x.0).collect();
    let span_s = deflected.last().unwrap() - deflected.first().unwrap();
    // About a second of holding, a hold timeout of 0.15 s and a third of a second back.
    assert!((0.7..3.0).contains(&span_s), "deflected for {span_s} s");
    let after = &r[peak_i..];
    assert!(
        after.iter().any(|x| x.1.abs() < 0.1),
        "springs back to the centre after the release"
    );
    assert!(r.last().unwrap().1.abs() < 0.1, "centred at the end");
    let t = rollout_tests::json(&out.join("timing.json"));
    assert_eq!(t["pilot"]["binary"], "pilot-human", "{}", t["pilot"]);
    assert!(t["pilot"]["answered"].as_u64().unwrap() > 4000);
}

#[test]
fn q_stops_the_whole_run_and_puts_the_terminal_back() {
    let id = run_id("hq");
    let out = out_dir(&id);
    let mut pty = Pty::open();
    let child = launch(&pty, &id, &out, "30");
    pty.wait_for("gamepad:", Duration::from_secs(30));
    pty.hold(b"q", Duration::from_millis(1), Duration::from_millis(1));
    let st = wait(child, Duration::from_secs(20));
    let screen = pty.text();
    assert_eq!(st.code(), Some(130), "the launcher's Ctrl-C exit\n{screen}");
    assert!(screen.contains("\x1b[?1049l") && screen.contains("\x1b[?25h"));
}

#[test]
fn the_lever_keys_reach_the_plants_applied_controls_and_the_display() {
    let id = run_id("hl");
    let out = out_dir(&id);
    let ac = rollout_tests::engine_aircraft(&out);
    let aircraft = format!("aircraft={}", ac.display());
    let mut pty = Pty::open();
    let child = launch_with(&pty, &id, &out, "6", &["--set", &aircraft]);
    pty.wait_for("gamepad:", Duration::from_secs(30));
    let press = |pty: &mut Pty, key: &[u8]| {
        pty.hold(key, Duration::from_millis(1), Duration::from_millis(150))
    };
    // Power up three steps (0.3 forward), then reverse (the levers to idle first) and two
    // steps of reverse power; the spoiler lever a quarter up, armed; the autobrake to 1 then 2.
    for _ in 0..3 {
        press(&mut pty, b"+");
    }
    std::thread::sleep(Duration::from_millis(300));
    for k in [&b"r"[..], b"+", b"+", b"]", b"s", b"b", b"b"] {
        press(&mut pty, k);
    }
    let st = child.wait_timeout(Duration::from_secs(60)).status;
    let screen = pty.text();
    assert!(st.success(), "launcher: {st:?}\n{screen}");
    for word in [
        "power",
        "engines  e0",
        "spoilers lever",
        "autobrake",
        "+/- power levers",
    ] {
        assert!(screen.contains(word), "the display lacks {word}");
    }
    let rows = columns(
        &out,
        &[
            "e0_throttle",
            "e0_reverse",
            "spoiler",
            "spoilers_armed",
            "autobrake",
            "e0_reverser_pos",
        ],
    );
    // Forward 0.3 was applied for a while, with the reverse lever down.
    assert!(
        rows.iter()
            .any(|r| (r[0] - 0.3).abs() < 1e-12 && r[1] == 0.0),
        "power 0.3 forward never applied"
    );
    // At the end: reverse 0.2, the reverser out, spoiler lever 0.25 and armed, autobrake 2.
    let end = rows.last().unwrap();
    assert!((end[0] - 0.2).abs() < 1e-12, "{end:?}");
    assert_eq!(&end[1..], &[1.0, 0.25, 1.0, 2.0, 1.0], "{end:?}");
    // The levers moved in the order keyed: reverse never up while forward power was applied.
    assert!(rows.iter().all(|r| r[1] == 0.0 || r[0] <= 0.2 + 1e-12));
}
