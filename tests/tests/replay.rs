//! Runs replayed from their run log (`OUT/run.mcap`, `rollout replay`): a lockstep run and a
//! real-time run of the Cessna in Dryden turbulence (with and without a pilot killed and
//! restarted mid-run) give back their timeseries.csv and summary.json to the byte; the same
//! pilot file in closed loop gives back the lockstep run; another aircraft changes the run;
//! a log cut short, a damaged one and a foreign file are told apart; a lockstep run of an
//! aircraft with an engine, spoilers and an autobrake whose pilot moves every lever replays
//! to the byte.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use bridge::Role;
use bridge::messages::{PilotCommand, PlantState};
use rollout_tests::{
    Guarded, assert_ok, bin, json, launch_cmd, out_dir, process_cmd, root, run_id, scenario, signal,
};

/// Far longer than any run or replay here takes (10 s runs); only a hang reaches it.
const LIMIT: Duration = Duration::from_secs(180);

fn replay(run: &Path, out: &Path, args: &[&str]) -> Output {
    Command::new(bin("rollout"))
        .arg("replay")
        .arg(run)
        .arg("--out")
        .arg(out)
        .args(args)
        .current_dir(root())
        .output_within(LIMIT)
}

/// The byte ranges of the chunk records of an MCAP file, by the MCAP specification: after the
/// 8-byte magic, records of an opcode byte, a little-endian u64 content length and the content;
/// a chunk's opcode is 0x06. Stops at the footer (0x02) or at a record that runs past the end.
fn chunk_ranges(mcap: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut at = 8;
    while at + 9 <= mcap.len() {
        let op = mcap[at];
        let len = u64::from_le_bytes(mcap[at + 1..at + 9].try_into().unwrap()) as usize;
        let end = at + 9 + len;
        if op == 0x02 || end > mcap.len() {
            break;
        }
        if op == 0x06 {
            out.push(at..end);
        }
        at = end;
    }
    out
}

fn same_file(a: &Path, b: &Path, name: &str) -> bool {
    std::fs::read(a.join(name)).unwrap() == std::fs::read(b.join(name)).unwrap()
}

fn assert_identical(run: &Path, rep: &Path) {
    for f in ["timeseries.csv", "summary.json"] {
        assert!(
            same_file(run, rep, f),
            "{f} of {} differs from {}",
            rep.display(),
            run.display()
        );
    }
}

fn launch(name: &str, mode: &str, secs: &str, extra: &[&str]) -> (String, std::path::PathBuf) {
    let id = run_id("rp");
    let out = out_dir(&id);
    let mut args = vec!["--mode", mode, "--duration-s", secs];
    args.extend_from_slice(extra);
    assert_ok(&launch_cmd(name, &id, &out, &args).output_within(LIMIT));
    (id, out)
}

#[test]
fn a_lockstep_run_replays_to_the_byte_open_and_closed_loop_and_another_aircraft_differs() {
    let (_, out) = launch("sgs_1_34_bank_into_swerve", "lockstep", "10", &[]);
    let rep = out.join("replayed");
    assert_ok(&replay(&out, &rep, &[]));
    assert_identical(&out, &rep);
    assert!(rep.join("replay-inputs/scenario.toml").is_file());
    let pilot = root().join("configs/pilots/swerve.toml");
    let closed = out.join("closed");
    assert_ok(&replay(
        &out,
        &closed,
        &["--pilot", pilot.to_str().unwrap()],
    ));
    assert_identical(&out, &closed);
    // The same pilot as a program (the `pilot` binary the run had), in lockstep against the
    // recorded wind, with no gust process: the run again.
    let program = out.join("program");
    let o = replay(&out, &program, &["--pilot", "pilot"]);
    assert_ok(&o);
    assert_identical(&out, &program);
    assert!(
        program.join("timing_pilot.json").is_file(),
        "the program ran and reported"
    );
    // A program that cannot be started is named.
    let o = replay(&out, &out.join("nope"), &["--pilot", "/nonexistent/pilot"]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("/nonexistent/pilot"),
        "{o:?}"
    );
    let moved = out.join("moved");
    assert_ok(&replay(
        &out,
        &moved,
        &["--set", "aircraft.gear[0].xn_ft=0.9"],
    ));
    assert!(!same_file(&out, &moved, "timeseries.csv"));
    // The open loop kept the run's controls: the rudder column is the run's on every row.
    let col = |d: &Path| -> Vec<String> {
        let t = std::fs::read_to_string(d.join("timeseries.csv")).unwrap();
        t.lines()
            .map(|l| l.split(',').nth(13).unwrap().to_string())
            .collect()
    };
    assert_eq!(col(&out), col(&moved));
    // Only aircraft and pilot keys may change in a replay.
    let o = replay(&out, &out.join("bad"), &["--set", "duration_s=99"]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("aircraft.KEY"),
        "{o:?}"
    );
}

/// The pilot as a human operator with remnant (its delay, neuromuscular lag and seeded remnant:
/// `pilot_model::human`), so what the plant applied depends on when each answer arrived.
const HUMAN: [&str; 6] = [
    "--set",
    "pilot.human.delay_s=0.15",
    "--set",
    "pilot.human.neuromuscular_lag_s=0.1",
    "--set",
    "pilot.human.remnant_fraction=0.3",
];

#[test]
fn a_real_time_run_in_turbulence_with_a_human_operator_replays_to_the_byte() {
    // In files of 3 s: the replay reads the four as one log.
    let mut extra = vec![
        "--set",
        "wind.dryden_w20_fps=50.6",
        "--set",
        "run_log_segment_s=3",
    ];
    extra.extend(HUMAN);
    let (_, out) = launch("cessna_182_crosswind", "realtime", "10", &extra);
    assert!(out.join("run-3.mcap").is_file() && !out.join("run-4.mcap").exists());
    let rep = out.join("replayed");
    let o = replay(&out, &rep, &[]);
    assert_ok(&o);
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("read 4 files"),
        "{o:?}"
    );
    assert_identical(&out, &rep);
    let t = json(&out.join("timing.json"));
    assert_eq!(t["plant"]["log_dropped_ticks"], 0);
}

#[test]
fn a_real_time_run_with_the_human_operator_killed_and_restarted_replays_to_the_byte() {
    let id = run_id("rk");
    let out = out_dir(&id);
    let mut args = vec![
        "--mode",
        "realtime",
        "--duration-s",
        "8",
        "--pilot-restart",
        "on-failure",
        "--pilot-restart-backoff-s",
        "0.2",
    ];
    args.extend(HUMAN);
    let child = launch_cmd("cessna_182_crosswind", &id, &out, &args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .start();
    let t0 = Instant::now();
    let pid = loop {
        let p = std::fs::read_to_string(out.join("pids/pilot"))
            .ok()
            .and_then(|t| t.trim().parse::<u32>().ok());
        if let Some(p) = p {
            break p;
        }
        assert!(t0.elapsed() < Duration::from_secs(20), "no pilot pid");
        std::thread::sleep(Duration::from_millis(20));
    };
    std::thread::sleep(Duration::from_secs(3).saturating_sub(t0.elapsed()));
    signal(pid, libc::SIGKILL);
    assert_ok(&child.wait_timeout(LIMIT));
    let t = json(&out.join("timing.json"));
    assert!(
        t["plant"]["fallback_ticks"].as_u64().unwrap() > 0,
        "the fallback flew"
    );
    let rep = out.join("replayed");
    let o = replay(&out, &rep, &[]);
    assert_ok(&o);
    assert_identical(&out, &rep);
    // The launcher's restart is in the log, beside the plant's own episodes.
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("1 restart"), "{err}");
}

#[test]
fn a_log_cut_short_replays_to_its_last_tick_and_a_damaged_or_foreign_one_is_refused() {
    let id = run_id("rc");
    let out = out_dir(&id);
    let o = Command::new(bin("rollout"))
        .arg("simulate")
        .arg(scenario("weick_tricycle"))
        .arg("--out")
        .arg(&out)
        .output_within(LIMIT);
    assert_ok(&o);
    let log = std::fs::read(out.join("run.mcap")).unwrap();
    let cut = out.join("cut.mcap");
    std::fs::write(&cut, &log[..log.len() * 2 / 3]).unwrap();
    let o = replay(&cut, &out.join("cut"), &[]);
    assert_ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("cut short"), "{err}");
    let csv = std::fs::read_to_string(out.join("cut/timeseries.csv")).unwrap();
    let whole = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert!(
        csv.len() < whole.len() && whole.starts_with(&csv),
        "a prefix of the run"
    );

    // Bytes flipped in the data: a chunk among them (its CRC or its zstd frame fails). Seven
    // evenly spaced blocks can all miss the chunks (the message indexes between them are a
    // third of the file, and the spacing can fall in step with the chunks'), so one more
    // block sits in the middle of the middle chunk, found from the records' own lengths.
    let mut bad = log.clone();
    let chunks = chunk_ranges(&log);
    assert!(chunks.len() >= 3, "{} chunks", chunks.len());
    let middle = &chunks[chunks.len() / 2];
    let in_a_chunk = (middle.start + middle.end) / 2;
    for at in (1..8).map(|q| log.len() * q / 8).chain([in_a_chunk]) {
        for b in &mut bad[at..at + 64] {
            *b ^= 0x5a;
        }
    }
    let damaged = out.join("damaged.mcap");
    std::fs::write(&damaged, &bad).unwrap();
    let o = replay(&damaged, &out.join("damaged"), &[]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("not a readable run log"), "{err}");
    assert!(!err.contains("panicked"), "{err}");

    // One 64-byte block flipped anywhere (25 places, the chunk headers' sizes among them):
    // replay either reads past it or refuses it; it never aborts (a damaged size once made the
    // reader ask for exabytes) or panics.
    for q in 1..26 {
        let mut one = log.clone();
        let at = one.len() * q / 26;
        for b in &mut one[at..(at + 64).min(log.len())] {
            *b ^= 0xa5;
        }
        let f = out.join(format!("one{q}.mcap"));
        std::fs::write(&f, &one).unwrap();
        let o = replay(&f, &out.join(format!("one{q}")), &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            o.status.code().is_some(),
            "killed by a signal at {at}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        assert!(
            o.status.success() || err.contains("not a readable run log"),
            "{err}"
        );
    }

    let foreign = out.join("foreign.mcap");
    std::fs::write(&foreign, b"time_s,tick\n0,0\n").unwrap();
    let o = replay(&foreign, &out.join("foreign"), &[]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("no MCAP magic"),
        "{o:?}"
    );
}

#[test]
fn a_lockstep_run_moving_the_landings_levers_replays_to_the_byte() {
    // The plant and the gust as processes, this test the pilot: forward power with the
    // spoilers armed, reverse at idle, reverse power with the spoiler lever up, then the levers
    // down with the autobrake and the center brake on.
    let id = run_id("rl");
    let out = out_dir(&id);
    let ac = rollout_tests::engine_aircraft(&out);
    let aircraft = format!("aircraft={}", ac.display());
    let args = [
        "--mode",
        "lockstep",
        "--set",
        "duration_s=4",
        "--set",
        "initial.speed_fps=60",
        "--set",
        &aircraft,
    ];
    let start = |b: &str| {
        process_cmd(b, "sgs_1_34_centerline", &id, &out, &args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .start()
    };
    let peers = [start("rollout-plant"), start("gust")];
    let opts = ipc::answer::PeerOptions {
        run_id: id.clone(),
        mode: bridge::DeliveryMode::Lockstep,
        timeout: Duration::from_secs(20),
        out: None,
        binary: "test-pilot".into(),
        rt: Default::default(),
        every: None,
    };
    let mut last = PlantState::default();
    let (mut forward, mut reverse, mut autobrake) = (0.0f64, 0.0f64, false);
    ipc::answer::answer_states::<PilotCommand, _>(Role::Pilot, &opts, |s| {
        last = *s;
        let thrust = s.engines[0].thrust_lbf;
        forward = forward.max(thrust);
        reverse = reverse.min(thrust);
        autobrake |= s.autobrake_pedal > 0.0;
        let k = s.tick;
        let mut c = PilotCommand {
            tick: k,
            seq: k,
            pilot_pid: std::process::id(),
            rudder_rad: 0.01 * (k as f64 * 1e-3).sin(),
            ..Default::default()
        };
        match k {
            0..1000 => (c.throttle[0], c.spoilers_armed) = (0.7, 1),
            1000..2000 => (c.reverse[0], c.spoiler) = (1, 0.5),
            2000..3000 => (c.reverse[0], c.throttle[0], c.spoiler) = (1, 0.6, 1.0),
            _ => (c.autobrake, c.brake_center) = (2, 0.3),
        }
        c
    })
    .unwrap();
    for p in peers {
        assert_ok(&p.wait_timeout(LIMIT));
    }
    // The levers acted (the replay has them to get right).
    assert!(last.has_flag(bridge::messages::state_flags::FINISHED));
    assert!(forward > 300.0 && reverse < -50.0, "{forward} {reverse}");
    assert!(autobrake, "the autobrake never engaged");
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .contains(",e0_throttle,e0_reverse,")
    );
    let rep = out.join("replayed");
    assert_ok(&replay(&out, &rep, &[]));
    assert_identical(&out, &rep);
    let _ = std::fs::remove_dir_all(&out);
}
