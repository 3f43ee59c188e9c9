//! The real-time system as its users run it: `scripts/launch.sh` starting the plant, pilot and
//! gust processes. Every test uses its own run id (iceoryx2 namespace), so they run side by side.

use std::path::PathBuf;
use std::process::{Output, Stdio};
use std::time::Duration;

use bridge::messages::{NO_TICK, PilotCommand, PlantState};
use bridge::{Channel, Role, RunNamespace};
use rollout_tests::{
    Guarded, Proc, assert_ok, example, json, launch_cmd, out_dir, process_cmd, role_pid, root,
    run_id, signal, wait_alive, wait_ticking,
};

fn launch(scenario: &str, tag: &str, args: &[&str]) -> (PathBuf, Output) {
    let id = run_id(tag);
    let out = out_dir(&id);
    // The longest is a 45 s lockstep run; only a hang reaches the limit.
    let o = launch_cmd(scenario, &id, &out, args).output_within(Duration::from_secs(300));
    (out, o)
}

#[test]
fn lockstep_three_processes_write_the_same_bytes_as_the_in_process_run() {
    let scenario = root().join("configs/scenarios/sgs_1_34_bank_into_swerve.toml");
    let mut default_csv = None;
    // The default scenario, then overrides of a pilot, an aircraft and a wind key, Dryden
    // turbulence (whose frozen field moves at the airspeed the plant reports, so the wind
    // depends on the state sequence) and a human pilot (`[human]`): each must mean the same
    // in both modes, and each must change the run.
    let dryden: &[&str] = &[
        "wind.turbulence_model=dryden",
        "wind.dryden_w20_fps=25.3",
        "wind.dryden_height_ft=3",
        "wind.turbulence_seed=17",
    ];
    // A human pilot: delay, neuromuscular lag, lead/lag, rate limit, seeded remnant and a
    // swerve reaction time, all kept in the pilot process's own state.
    let human: &[&str] = &[
        "pilot.human.delay_s=0.25",
        "pilot.human.neuromuscular_lag_s=0.1",
        "pilot.human.rudder_lead_s=0.3",
        "pilot.human.rudder_lag_s=0.6",
        "pilot.human.rudder_rate_limit_deg_per_s=90",
        "pilot.human.remnant_fraction=0.05",
        "pilot.human.remnant_seed=7",
        "pilot.human.swerve_reaction_s=0.4",
    ];
    for (tag, set) in [
        ("ls", &[][..]),
        ("lsp", &["pilot.swerve.enabled=false"][..]),
        ("lsa", &["aircraft.gear[0].xn_ft=0.8"][..]),
        ("lsw", &["wind.crosswind_fps=10"][..]),
        ("lsd", dryden),
        ("lsh", human),
        // Static and sliding friction of the surface, and the early end at rest.
        (
            "lsr",
            &[
                "runway.surface=custom",
                "runway.mu_max=0.6",
                "runway.mu_slide=0.4",
                "end_after_rest_s=1",
            ][..],
        ),
    ] {
        let mut args = vec!["--mode", "lockstep"];
        args.extend(set.iter().flat_map(|s| ["--set", *s]));
        let (out, o) = launch("sgs_1_34_bank_into_swerve", tag, &args);
        assert_ok(&o);
        let overrides: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        let (sc, pilot) = runtime::inproc::load(&scenario, &overrides).unwrap();
        let batch = runtime::inproc::run(&sc, &pilot).unwrap();
        let multi = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
        assert!(multi.lines().count() > 2000);
        assert!(
            multi == batch.csv,
            "lockstep CSV differs from the in-process CSV with {set:?}"
        );
        let t = json(&out.join("timing.json"));
        assert_eq!(t["plant"]["commands"]["lost"], 0);
        assert_eq!(t["plant"]["winds"]["lost"], 0);
        // Banking into the swerve keeps the sailplane on the runway (paper Fig. 11); the pilot
        // process read `swerve.enabled=false` and, without the bank, it leaves.
        let s = json(&out.join("summary.json"));
        match tag {
            "ls" => assert_eq!(s["left_runway"], false, "{s}"),
            "lsp" => assert_eq!(s["left_runway"], true, "{s}"),
            "lsr" => assert_eq!(s["ended_at_rest"], true, "{s}"),
            _ => {}
        }
        match &default_csv {
            None => default_csv = Some(batch.csv),
            Some(d) => assert!(*d != batch.csv, "{set:?} changed nothing"),
        }
    }
}

#[test]
fn swapping_the_pilot_file_turns_a_divergent_run_into_one_that_stays_on() {
    let set = ["--mode", "lockstep", "--set", "aircraft.gear[0].xn_ft=1.5"];
    let (out, o) = launch(
        "sgs_1_34_doublet",
        "lk",
        &[&set[..], &["--set", "pilot=../pilots/locked.toml"]].concat(),
    );
    assert_ok(&o);
    let s = json(&out.join("summary.json"));
    assert_eq!(s["left_runway"], true, "{s}");
    let (out, o) = launch(
        "sgs_1_34_doublet",
        "cl",
        &[&set[..], &["--set", "pilot=../pilots/centerline.toml"]].concat(),
    );
    assert_ok(&o);
    let s = json(&out.join("summary.json"));
    assert_eq!(s["left_runway"], false, "{s}");
    assert!(s["peak_heading_deg"].as_f64().unwrap().abs() < 10.0, "{s}");
}

#[test]
fn a_short_realtime_run_records_every_tick_and_its_counts_add_up() {
    let (out, o) = launch(
        "sgs_1_34_bank_into_swerve",
        "rt",
        &[
            "--mode",
            "realtime",
            "--duration-s",
            "1.5",
            "--set",
            "output_every_steps=1",
        ],
    );
    assert_ok(&o);
    let t = json(&out.join("timing.json"));
    let p = &t["plant"];
    let ticks = p["ticks"].as_u64().unwrap();
    assert_eq!(ticks, 1500);
    let n = |k: &str| p[k].as_u64().unwrap();
    assert_eq!(
        n("ticks_fresh_command") + n("ticks_late_command") + n("ticks_without_command"),
        ticks
    );
    assert_eq!(n("rows_recorded") + n("rows_dropped"), ticks);
    // Whether the recorder kept up in real time is the host's load; what the accounting
    // guarantees is that the file holds exactly the rows it says it recorded, each tick at
    // most once and in order, and that the ticks missing from it are the ones it says it
    // dropped.
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let rows = csv.lines().count() as u64 - 1;
    assert_eq!(rows, n("rows_recorded"), "the CSV holds the rows recorded");
    // One tick of transport delay, whoever wins the race: the command acting on state k was
    // applied at tick k - 1 and answered a state no newer than k - 2.
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (ti, ci) = (col("tick"), col("command_tick"));
    let mut last: Option<i64> = None;
    for l in csv.lines().skip(1) {
        let c: Vec<&str> = l.split(',').collect();
        let (tick, answered): (i64, i64) = (c[ti].parse().unwrap(), c[ci].parse().unwrap());
        assert!(answered == -1 || answered + 2 <= tick, "{l}");
        assert!((0..ticks as i64).contains(&tick), "{l}");
        assert!(
            last.is_none_or(|t| tick > t),
            "ticks in order, once each: {l}"
        );
        last = Some(tick);
    }
    if n("rows_dropped") > 0 {
        println!(
            "note: the recorder dropped {} rows on this host",
            n("rows_dropped")
        );
    }
    for k in ["tick_lateness_us", "step_compute_us", "loop_latency_us"] {
        for q in ["p50_us", "p99_us", "p999_us", "max_us"] {
            assert!(p[k][q].as_f64().is_some(), "{k}.{q}");
        }
    }
    assert_eq!(p["tick_lateness_us"]["count"].as_u64().unwrap(), ticks);
    assert_eq!(p["commands"]["duplicates"], 0);
    assert_eq!(
        p["rt"]["parts"].as_array().unwrap().len(),
        0,
        "no --rt: the plant asks for nothing"
    );
    for (peer, policy) in [("pilot", "batch"), ("gust", "batch")] {
        // Without real-time service the peers still order themselves behind the plant.
        let part = &t[peer]["rt"]["parts"][0];
        assert_eq!(
            (&part["requested"], &part["applied"], &part["detail"]),
            (
                &format!("{policy} 0").into(),
                &true.into(),
                &format!("read back {policy} 0").into()
            ),
            "{peer}: {part}"
        );
        assert!(t[peer]["answered"].as_u64().unwrap() > 0, "{peer}");
        assert!(
            t[peer]["cpu_share"].as_f64().unwrap() < 0.5,
            "{peer} should idle, not spin"
        );
    }
}

fn processes_of(id: &str) -> Vec<String> {
    let mut found = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        if let Ok(cmd) = std::fs::read(e.path().join("cmdline")) {
            let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
            if cmd.contains(id) && !cmd.contains("launch.sh") {
                found.push(cmd);
            }
        }
    }
    found
}

#[test]
fn sigint_to_the_launcher_leaves_no_process_and_no_iceoryx2_resources() {
    let id = run_id("si");
    let out = out_dir(&id);
    let child = launch_cmd(
        "sgs_1_34_bank_into_swerve",
        &id,
        &out,
        &["--mode", "realtime"],
    )
    .stdout(Stdio::null())
    .stderr(Stdio::piped())
    .start();
    wait_alive(&id, 3);
    let ns = RunNamespace::new(&id).unwrap();
    // The plant creates its CSV once its peers are connected and the tick loop is about to
    // start: from then on a stop must leave partial results (before it, a loaded machine may
    // still be connecting, where there is nothing to write).
    let t0 = std::time::Instant::now();
    while !out.join("timeseries.csv").exists() {
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "the plant never started ticking"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    signal(child.id(), libc::SIGINT);
    let o = child.wait_timeout(Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(130), "{o:?}");
    assert!(
        processes_of(&id).is_empty(),
        "left running: {:?}",
        processes_of(&id)
    );
    assert!(
        bridge::list_nodes(&ns).unwrap().is_empty(),
        "nodes left: {:?}",
        bridge::list_nodes(&ns)
    );
    // No file in /dev/shm or the iceoryx2 directories names a service of this run.
    for c in Channel::ALL {
        for name in [ns.service_name(c), ns.event_name(c)] {
            use bridge::iceoryx2::prelude::*;
            let sn = ServiceName::new(&name).unwrap();
            for pattern in [MessagingPattern::PublishSubscribe, MessagingPattern::Event] {
                assert!(
                    !ipc::Service::does_exist(&sn, Config::global_config(), pattern).unwrap(),
                    "service {name} left behind"
                );
            }
        }
    }
    // And the run wrote its partial results.
    assert!(out.join("timing_plant.json").exists());
}

/// The launcher must say which process failed: its report line names a process and pid, that
/// pid is one the launcher recorded (`out/pids/<role>`) for a role running the gust program
/// (the pilot role is given it too, so two gust processes compete for the wind channel), under
/// that program's name, with a nonzero code.
#[test]
fn a_failing_process_stops_the_run_and_is_named() {
    let (out, o) = launch(
        "sgs_1_34_doublet",
        "bad",
        &["--mode", "lockstep", "--duration-s", "2", "--pilot", "gust"],
    );
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    let line = err
        .lines()
        .find(|l| l.contains("failed with exit code"))
        .unwrap_or_else(|| panic!("no failure line:\n{err}"));
    // "launch: process NAME (pid PID) failed with exit code RC; stopping the run"
    let named = line
        .strip_prefix("launch: process ")
        .and_then(|r| r.split_once(" (pid "))
        .and_then(|(name, r)| {
            r.split_once(") failed with exit code ")
                .map(|(p, r)| (name, p, r))
        })
        .and_then(|(name, pid, r)| {
            let code = r.split(|c: char| !c.is_ascii_digit()).next()?;
            Some((name, pid.parse::<u32>().ok()?, code.parse::<i32>().ok()?))
        });
    let Some((name, pid, code)) = named else {
        panic!("unparsed failure line: {line}");
    };
    // Both the pilot role (given the gust program) and the gust role run `gust`; which of the
    // two fails depends on which opens the wind channel second, so either may be named.
    let role = ["plant", "pilot", "gust"].into_iter().find(|role| {
        std::fs::read_to_string(out.join("pids").join(role))
            .is_ok_and(|recorded| recorded.trim() == pid.to_string())
    });
    assert!(
        matches!(role, Some("pilot" | "gust")),
        "the named pid {pid} is the pilot's or the gust's (recorded {role:?}): {line}"
    );
    assert_eq!(name, "gust", "named as the program it runs: {line}");
    assert_ne!(code, 0, "{line}");
}

#[test]
fn a_realtime_run_with_rt_records_what_each_process_applied() {
    let (out, o) = launch(
        "sgs_1_34_bank_into_swerve",
        "rtset",
        &["--mode", "realtime", "--duration-s", "1", "--rt"],
    );
    assert_ok(&o);
    let t = json(&out.join("timing.json"));
    // SAFETY: geteuid has no preconditions.
    let is_root = unsafe { libc::geteuid() } == 0;
    for (who, prio, cpus) in [("plant", 80, "0"), ("pilot", 79, "1"), ("gust", 78, "1")] {
        let rt = &t[who]["rt"];
        assert_eq!(rt["mode"], "try", "{who}: {rt}");
        let parts = rt["parts"].as_array().unwrap();
        let part = |name: &str| parts.iter().find(|p| p["part"] == name).unwrap();
        assert_eq!(
            part("scheduler")["requested"],
            format!("fifo {prio}"),
            "{who}: {rt}"
        );
        assert_eq!(part("affinity")["requested"], format!("cpus {cpus}"));
        if is_root {
            // The scenario's [realtime] table, read back by each process.
            for p in parts {
                assert_eq!(p["applied"], true, "{who}: {p}");
            }
            assert_eq!(
                part("scheduler")["detail"],
                format!("read back fifo {prio}")
            );
        }
    }
}

/// The plant and the gust of a lockstep run of `ticks` ticks, one CSV row per tick, started
/// directly; the pilot is the caller's.
fn plant_and_gust(id: &str, out: &std::path::Path, ticks: u64) -> [Proc; 2] {
    let duration = format!("duration_s={}", ticks as f64 / 1000.0);
    let args = [
        "--mode",
        "lockstep",
        "--set",
        &duration,
        "--set",
        "output_every_steps=1",
    ];
    let start = |bin: &str, args: &[&str]| {
        process_cmd(bin, "sgs_1_34_doublet", id, out, args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .start()
    };
    [start("rollout-plant", &args), start("gust", &args)]
}

/// Both must succeed within 120 s (a lockstep run of 2000 ticks takes a second or two).
fn wait_ok(children: [Proc; 2]) {
    for c in children {
        assert_ok(&c.wait_timeout(Duration::from_secs(120)));
    }
}

#[test]
fn the_plant_measures_a_pilot_that_writes_no_report_and_timing_json_is_complete() {
    // The minimal example pilot, given no --out, writes no timing_pilot.json, like a foreign
    // pilot: the plant's own account of it must still be there, one sample per tick answered.
    let pilot = example("minimal_pilot");
    let id = run_id("seen");
    let out = out_dir(&id);
    let ticks = 2000;
    let peers = plant_and_gust(&id, &out, ticks);
    let p = std::process::Command::new(&pilot)
        .arg("--scenario")
        .arg(rollout_tests::scenario("sgs_1_34_doublet"))
        .args(["--run-id", &id, "--mode", "lockstep"])
        .output_within(Duration::from_secs(120));
    assert_ok(&p);
    wait_ok(peers);
    assert!(!out.join("timing_pilot.json").exists());
    runtime::timing::merge_timing(&out).unwrap();
    let t = json(&out.join("timing.json"));
    assert!(t["pilot"].is_null(), "no pilot report: {}", t["pilot"]);
    let plant = &t["plant"];
    assert_eq!(plant["ticks"], ticks);
    for who in ["pilot_as_seen_by_plant", "gust_as_seen_by_plant"] {
        let s = &plant[who];
        // Lockstep: one answer per tick, each for the state just published (the answer to
        // the FINISHED state is sent after the plant stopped reading).
        assert_eq!(s["received"], ticks, "{who}: {s}");
        for k in ["stale", "rejected", "unknown_tick"] {
            assert_eq!(s[k], 0, "{who}.{k}: {s}");
        }
        for k in ["zero", "echo_mismatch", "before_state", "in_future"] {
            assert_eq!(s["bad_stamps"][k], 0, "{who}.{k}: {s}");
        }
        for h in ["response_latency_us", "loop_latency_us"] {
            assert_eq!(s[h]["count"], ticks, "{who}.{h}: {s}");
            for q in ["p50_us", "p99_us", "p999_us", "max_us"] {
                let v = s[h][q].as_f64().unwrap();
                assert!(v.is_finite() && v >= 0.0, "{who}.{h}.{q}: {s}");
            }
        }
    }
    // The minimal pilot flew the doublet on the runway.
    let s = json(&out.join("summary.json"));
    assert_eq!(s["ticks"], ticks, "{s}");
}

#[test]
fn command_tick_means_the_same_in_the_states_a_peer_receives_and_in_the_csv() {
    // This test is the pilot: it keeps every state it is sent and answers each with a rudder
    // that names the tick it answers, so the CSV shows which command acted on each state.
    let id = run_id("ct");
    let out = out_dir(&id);
    let ticks = 1000u64;
    let peers = plant_and_gust(&id, &out, ticks);
    let rudder_of = |tick: u64| (tick % 97) as f64 * 1e-3;
    let mut received: Vec<PlantState> = Vec::new();
    let opts = ipc::answer::PeerOptions {
        run_id: id.clone(),
        mode: bridge::DeliveryMode::Lockstep,
        timeout: Duration::from_secs(20),
        out: None,
        binary: "test-pilot".into(),
        rt: Default::default(),
        every: None,
    };
    ipc::answer::answer_states::<PilotCommand, _>(Role::Pilot, &opts, |s| {
        received.push(*s);
        PilotCommand {
            tick: s.tick,
            seq: s.tick,
            rudder_rad: rudder_of(s.tick),
            pilot_pid: std::process::id(),
            ..Default::default()
        }
    })
    .unwrap();
    wait_ok(peers);
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let rows = runtime::record::parse_csv(&csv).unwrap();
    // Every state 0..ticks, then the FINISHED one.
    assert_eq!(received.len() as u64, ticks + 1);
    assert_eq!(rows.len() as u64, ticks);
    assert!(received[ticks as usize].has_flag(bridge::messages::state_flags::FINISHED));
    for (k, (wire, row)) in received.iter().zip(&rows).enumerate() {
        let k = k as u64;
        assert_eq!((wire.tick, row.tick), (k, k));
        assert_eq!(
            (wire.command_tick, wire.wind_tick),
            (row.command_tick, row.wind_tick),
            "tick {k}: wire and CSV disagree"
        );
        // The definition: the tick of the state the applied command answered; the command
        // whose controls the state reports, applied for the step into tick k. In lockstep
        // that is k - 1 (none at tick 0).
        let want = if k == 0 { NO_TICK } else { k - 1 };
        assert_eq!(wire.command_tick, want, "tick {k}");
        assert_eq!(wire.wind_tick, want, "tick {k}");
        if k > 0 {
            assert_eq!(wire.rudder_rad, rudder_of(k - 1), "tick {k}");
            assert!(
                (row.rudder_rad - rudder_of(k - 1)).abs() < 1e-12,
                "tick {k}"
            );
        }
        // Every wheel the peer received is the CSV row's, field for field: the forces, the
        // spin, the slip ratio and the brake torque to the bit (the CSV prints the shortest
        // round-trip form), the two angles through the CSV's degrees.
        assert_eq!(wire.wheel_count, row.wheel_count, "tick {k}");
        for (i, (w, r)) in wire
            .active_wheels()
            .iter()
            .zip(row.active_wheels())
            .enumerate()
        {
            let exact = |s: &bridge::messages::WheelState| {
                [
                    s.fz_lbf,
                    s.fy_lbf,
                    s.fx_lbf,
                    s.omega_radps,
                    s.slip_ratio,
                    s.brake_torque_lbf_ft,
                ]
            };
            assert_eq!(exact(w), exact(r), "tick {k} wheel {i}");
            for (a, b) in [(w.slip_rad, r.slip_rad), (w.steer_rad, r.steer_rad)] {
                assert!(
                    (a - b).abs() <= 1e-15 * a.abs().max(1.0),
                    "tick {k} wheel {i}"
                );
            }
        }
    }
    // The wheels were there to compare: the aircraft stood on them.
    assert!(
        received[..ticks as usize]
            .iter()
            .all(|s| s.wheel_count > 0 && s.active_wheels().iter().any(|w| w.fz_lbf > 0.0)),
        "states without loaded wheels"
    );
}

#[test]
fn the_landings_levers_a_pilot_process_sends_arrive_in_the_plants_state_and_the_csv() {
    // This test is the pilot of an aircraft with an engine, spoilers and an autobrake: power
    // 0.7 and the spoilers armed, then reverse at idle with the spoiler lever up and the
    // autobrake on. Every applied lever is read back from the state it was sent and from the
    // CSV row of the same tick, and the engine's state is the CSV's to the bit.
    let id = run_id("lv");
    let out = out_dir(&id);
    let ac = rollout_tests::engine_aircraft(&out);
    let aircraft = format!("aircraft={}", ac.display());
    let ticks = 1500u64;
    let duration = format!("duration_s={}", ticks as f64 / 1000.0);
    let args = [
        "--mode",
        "lockstep",
        "--set",
        &duration,
        "--set",
        "output_every_steps=1",
        "--set",
        &aircraft,
    ];
    let start = |bin: &str| {
        process_cmd(bin, "sgs_1_34_centerline", &id, &out, &args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .start()
    };
    let peers = [start("rollout-plant"), start("gust")];
    let lever = |tick: u64| -> PilotCommand {
        if tick < 800 {
            PilotCommand {
                throttle: [0.7, 0.0, 0.0, 0.0],
                spoilers_armed: 1,
                ..Default::default()
            }
        } else {
            PilotCommand {
                reverse: [1, 0, 0, 0],
                spoiler: 1.0,
                autobrake: 2,
                brake_center: 0.25,
                ..Default::default()
            }
        }
    };
    let mut received: Vec<PlantState> = Vec::new();
    let opts = ipc::answer::PeerOptions {
        run_id: id.clone(),
        mode: bridge::DeliveryMode::Lockstep,
        timeout: Duration::from_secs(20),
        out: None,
        binary: "test-pilot".into(),
        rt: Default::default(),
        every: None,
    };
    ipc::answer::answer_states::<PilotCommand, _>(Role::Pilot, &opts, |s| {
        received.push(*s);
        PilotCommand {
            tick: s.tick,
            seq: s.tick,
            pilot_pid: std::process::id(),
            ..lever(s.tick)
        }
    })
    .unwrap();
    wait_ok(peers);
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for c in [
        "e0_throttle",
        "e0_reverse",
        "e0_thrust_lbf",
        "spoiler",
        "autobrake",
    ] {
        assert!(head.contains(&c), "no column {c}: {head:?}");
    }
    assert!(
        !head.contains(&"e1_throttle"),
        "one engine, one engine's columns"
    );
    let rows = runtime::record::parse_csv(&csv).unwrap();
    assert_eq!(rows.len() as u64, ticks);
    for (k, (wire, row)) in received.iter().zip(&rows).enumerate().skip(1) {
        let sent = lever(k as u64 - 1);
        // The command of tick k - 1 is what the state of tick k reports as applied.
        assert_eq!(wire.throttle, sent.throttle, "tick {k}");
        assert_eq!(row.throttle[0], sent.throttle[0], "tick {k}: CSV");
        let bits = u32::from(sent.reverse[0] == 1);
        assert_eq!(
            (wire.reverse_bits, row.reverse_bits),
            (bits, bits),
            "tick {k}"
        );
        for s in [wire, row] {
            assert_eq!(
                (s.spoiler, s.spoilers_armed, s.autobrake, s.brake_center),
                (
                    sent.spoiler,
                    sent.spoilers_armed,
                    sent.autobrake,
                    sent.brake_center
                ),
                "tick {k}"
            );
        }
        assert_eq!(wire.engine_count, 1, "tick {k}");
        let e = |s: &PlantState| {
            let e = s.engines[0];
            [e.thrust_lbf, e.spool, e.reverser_pos, f64::from(e.failed)]
        };
        assert_eq!(
            e(wire),
            e(row),
            "tick {k}: engine on the wire and in the CSV"
        );
        assert_eq!(
            (wire.spoiler_pos, wire.autobrake_pedal, wire.flags),
            (row.spoiler_pos, row.autobrake_pedal, row.flags),
            "tick {k}"
        );
    }
    // The levers acted: power spooled the engine up toward 0.7 (a 0.4 s time constant: past
    // 0.6 by 0.8 s), reverse turned the thrust aft, the spoilers came out and the autobrake
    // engaged, at its highest level (2, the aircraft's).
    let at = |k: usize| &received[k];
    assert!(at(799).engines[0].spool > 0.6, "{:?}", at(799).engines[0]);
    assert!(at(799).engines[0].thrust_lbf > 400.0);
    assert!(at(1499).engines[0].reverser_pos == 1.0 && at(1499).engines[0].thrust_lbf < 0.0);
    assert!(at(1499).spoiler_pos > 0.9);
    assert!(at(1499).has_flag(bridge::messages::state_flags::AUTOBRAKE_ENGAGED));
}

/// The CPUs each thread of `pid` may run on, by thread name (`Cpus_allowed_list`).
fn thread_cpus(pid: i32) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for t in std::fs::read_dir(format!("/proc/{pid}/task"))
        .unwrap()
        .flatten()
    {
        let comm = std::fs::read_to_string(t.path().join("comm")).unwrap_or_default();
        let status = std::fs::read_to_string(t.path().join("status")).unwrap_or_default();
        let cpus = status
            .lines()
            .find_map(|l| l.strip_prefix("Cpus_allowed_list:"))
            .unwrap_or("")
            .trim()
            .to_string();
        out.push((comm.trim().to_string(), cpus));
    }
    out
}

#[test]
fn lockstep_shares_cpu_0_between_the_ticks_and_leaves_the_run_log_writer_the_others() {
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let id = run_id("pin");
    let out = out_dir(&id);
    let mut child = launch_cmd(
        "sgs_1_34_bank_into_swerve",
        &id,
        &out,
        &["--mode", "lockstep", "--pace", "--duration-s", "30"],
    )
    .stdout(Stdio::null())
    .stderr(Stdio::piped())
    .start();
    wait_ticking(&out, &mut child);
    let pid = |role: &str| role_pid(&out, role);
    let plant = thread_cpus(pid("plant").unwrap());
    let peers: Vec<_> = ["pilot", "gust"]
        .iter()
        .map(|r| (r.to_string(), thread_cpus(pid(r).unwrap())))
        .collect();
    signal(child.id(), libc::SIGINT);
    let o = child.wait_timeout(Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(130), "{o:?}");
    // The plant's report says where its tick ran.
    let t = json(&out.join("timing.json"));
    let part = &t["plant"]["rt"]["parts"][0];
    assert_eq!(part["part"], "affinity", "{}", t["plant"]["rt"]);
    assert_eq!(part["detail"], "read back cpus 0", "{}", t["plant"]["rt"]);

    let of = |name: &str| -> Vec<&String> {
        plant
            .iter()
            .filter(|(n, _)| n == name)
            .map(|(_, c)| c)
            .collect()
    };
    // The tick thread (the main one, named as the program) and the recorder on CPU 0, with
    // every thread of the pilot and the gust.
    assert!(of("rollout-plant").contains(&&"0".to_string()), "{plant:?}");
    assert_eq!(of("recorder"), vec!["0"], "{plant:?}");
    for (role, threads) in &peers {
        assert!(threads.iter().all(|(_, c)| c == "0"), "{role}: {threads:?}");
    }
    // The run-log writer off CPU 0, where there is another.
    let writer = of("run-log");
    assert_eq!(writer.len(), 1, "{plant:?}");
    if cpus >= 2 {
        assert!(
            !writer[0]
                .split(',')
                .any(|p| p == "0" || p.starts_with("0-")),
            "the run-log writer may run on CPU 0: {}",
            writer[0]
        );
    }
}

/// The static load of each unit of `ac` (lbf) rolling at 230 ft/s on a dry runway, settled in
/// height and pitch.
fn static_loads_lbf(ac: &std::path::Path) -> Vec<f64> {
    use plant::dynamics::{Initial, Plant};
    use plant::surface::{Runway, Surface};
    let ac = plant::aircraft::Aircraft::load(ac).unwrap();
    let p = Plant::new(&ac, &Initial::rolling(230.0), &Runway::of(Surface::Dry)).unwrap();
    let out = p.wheel_outputs();
    out[..p.gear_count()].iter().map(|w| w.fz_lbf).collect()
}

#[test]
fn a_747_on_17_wheels_carries_each_bogies_load_and_runs_alike_in_three_processes_and_one() {
    // The 747-100 with each main bogie as four quarter wheels at its station (the nose, then
    // four wheels per bogie in the shipped file's order): more units than the 8 the wire held.
    let id = run_id("w17");
    let out = out_dir(&id);
    let split = rollout_tests::split_747_aircraft(&out);
    let shipped = root().join("configs/aircraft/boeing_747_100.toml");
    let (whole, quarters) = (static_loads_lbf(&shipped), static_loads_lbf(&split));
    assert_eq!((whole.len(), quarters.len()), (5, 17));
    // Four quarter springs at one station carry what the one spring did: the static load of
    // every original unit is the sum of its four, to rounding, and every quarter carries a
    // quarter (the nose is the same unit in both).
    assert!((quarters[0] - whole[0]).abs() <= 1e-9 * whole[0], "nose");
    for (j, w) in whole.iter().enumerate().skip(1) {
        let four = &quarters[1 + 4 * (j - 1)..1 + 4 * j];
        let sum: f64 = four.iter().sum();
        assert!(
            *w > 1e4 && (sum - w).abs() <= 1e-9 * w,
            "bogie {j}: {sum} vs {w}"
        );
        for q in four {
            assert!((q - w / 4.0).abs() <= 1e-9 * w, "bogie {j}: {q} vs {w}/4");
        }
    }
    // The crosswind landing's first 3 s, every tick in the CSV: the three processes in
    // lockstep write the in-process run's bytes, every one of the 17 wheels in it.
    let aircraft = format!("aircraft={}", split.display());
    let set = [aircraft.as_str(), "duration_s=3", "output_every_steps=1"];
    let mut args = vec!["--mode", "lockstep"];
    args.extend(set.iter().flat_map(|s| ["--set", *s]));
    let o = launch_cmd("boeing_747_crosswind", &id, &out, &args)
        .output_within(Duration::from_secs(300));
    assert_ok(&o);
    let scenario = root().join("configs/scenarios/boeing_747_crosswind.toml");
    let overrides: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let (sc, pilot) = runtime::inproc::load(&scenario, &overrides).unwrap();
    let batch = runtime::inproc::run(&sc, &pilot).unwrap();
    let multi = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert_eq!(
        multi.lines().count(),
        3001,
        "a header and a row per tick of the 3 s"
    );
    assert!(
        multi == batch.csv,
        "the lockstep CSV differs from the in-process CSV"
    );
    let head: Vec<&str> = multi.lines().next().unwrap().split(',').collect();
    assert!(head.contains(&"w16_brake_torque_lbf_ft") && !head.contains(&"w17_fz_lbf"));
    // The states a peer receives carry the same 17 wheels: the CSV read back.
    let rows = runtime::record::parse_csv(&multi).unwrap();
    assert!(rows.iter().all(|r| r.wheel_count == 17));
    // And the split aircraft rolls as the shipped one: each bogie's four quarters together
    // carry its load and the track is the same, all along the 3 s, to rounding (measured
    // over the whole 45 s landing: 5e-13 ft, 3e-15 deg, 6e-10 lbf).
    let whole_overrides = vec![
        "duration_s=3".to_string(),
        "output_every_steps=1".to_string(),
    ];
    let (sc, pilot) = runtime::inproc::load(&scenario, &whole_overrides).unwrap();
    let shipped_rows =
        runtime::record::parse_csv(&runtime::inproc::run(&sc, &pilot).unwrap().csv).unwrap();
    assert_eq!(shipped_rows.len(), rows.len());
    for (a, b) in shipped_rows.iter().zip(&rows) {
        assert!((a.x_ft - b.x_ft).abs() < 1e-9, "tick {}: x", a.tick);
        assert!((a.y_ft - b.y_ft).abs() < 1e-9, "tick {}: y", a.tick);
        assert!(
            (a.heading_rad - b.heading_rad).abs() < 1e-12,
            "tick {}",
            a.tick
        );
        for j in 1..5 {
            let sum: f64 = b.wheels[1 + 4 * (j - 1)..1 + 4 * j]
                .iter()
                .map(|w| w.fz_lbf)
                .sum();
            let w = a.wheels[j].fz_lbf;
            assert!(
                (sum - w).abs() <= 1e-9 * w.abs().max(1e3),
                "tick {} bogie {j}: {sum} vs {w}",
                a.tick
            );
        }
    }
}

#[test]
fn an_aircraft_of_21_units_is_refused_naming_the_limit() {
    // The 17-unit 747 and four more quarter wheels: one past the 20 units the wire carries.
    // The plant process and `rollout simulate` both refuse it as bad input (exit 2), naming
    // the file, the key and the limit.
    let id = run_id("w21");
    let out = out_dir(&id);
    let extra = rollout_tests::SPLIT_747_GEAR
        .split("[[gear]]\n")
        .last()
        .unwrap()
        .replace("name = \"wing_right_4\"", "name = \"extra\"");
    let gear = format!(
        "{}{}",
        rollout_tests::SPLIT_747_GEAR,
        format!("\n[[gear]]\n{extra}").repeat(4)
    );
    assert_eq!(gear.matches("[[gear]]").count(), 21);
    let ac = rollout_tests::aircraft_747_with_gear(&out, "boeing_747_100_21.toml", &gear);
    let aircraft = format!("aircraft={}", ac.display());
    let want = |err: &str| {
        assert!(
            err.contains("boeing_747_100_21.toml")
                && err.contains("`gear`")
                && err.contains("21 elements")
                && err.contains("1 to 20"),
            "{err}"
        )
    };
    let o = std::process::Command::new(rollout_tests::bin("rollout"))
        .arg("simulate")
        .arg(rollout_tests::scenario("boeing_747_crosswind"))
        .args(["--set", &aircraft, "--out"])
        .arg(out.join("simulate"))
        .current_dir(root())
        .output_within(Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    want(&String::from_utf8_lossy(&o.stderr));
    let o = process_cmd(
        "rollout-plant",
        "boeing_747_crosswind",
        &id,
        &out,
        &["--mode", "lockstep", "--set", &aircraft],
    )
    .output_within(Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    want(&String::from_utf8_lossy(&o.stderr));
    // Twenty units, the limit itself, load.
    let twenty = gear[..gear.rfind("\n[[gear]]").unwrap()].to_string();
    let ac = rollout_tests::aircraft_747_with_gear(&out, "boeing_747_100_20.toml", &twenty);
    assert_eq!(plant::aircraft::Aircraft::load(&ac).unwrap().gear.len(), 20);
}
