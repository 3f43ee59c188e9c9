//! The run log on its own: a log written from made-up ticks (no plant) is read back as written,
//! over several segments; a damaged chunk is refused before it is trusted; a log cut short is
//! read to its last whole chunk.

use std::path::{Path, PathBuf};

use bridge::DeliveryMode;
use bridge::messages::{NO_TICK, PilotCommand, PlantState, WindSample};
use plant::controls::Controls;
use serde_json::json;

use super::*;
use crate::arrival::{Arrived, Inbox};
use crate::episodes::Episodes;
use crate::faults::{Fallback, FaultLog};
use crate::sim::StepInputs;
use crate::sink::Row;

const DT_S: f64 = 1e-3;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rollout-runlog-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn meta(segment_ticks: u64) -> RunMeta {
    RunMeta {
        mode: "lockstep".into(),
        overrides: vec!["duration_s=1".into(), "wind.mean_fps=3.5".into()],
        scenario: (PathBuf::from("configs/s.toml"), "name = \"s\"\n".into()),
        aircraft: (PathBuf::from("configs/a.toml"), "mass_slug = 90.5\n".into()),
        pilot: (PathBuf::from("configs/p.toml"), "[gains]\nk = 0.7\n".into()),
        stale_ticks: 37,
        fallback: Fallback::Hold,
        realtime: json!({"table": {"cpus": [1, 2]}, "rt": null}),
        crate_version: "0.0.0-test".into(),
        states_every_tick: false,
        segment_ticks,
        run_nonce: "test-run".into(),
    }
}

/// Made-up inputs of tick `k`: no two ticks alike, values with long decimal expansions.
fn inputs(k: u64) -> StepInputs {
    let x = k as f64;
    StepInputs {
        tick: k,
        controls_set: k.is_multiple_of(3),
        controls: Controls {
            rudder_rad: (x * 0.37).sin() * 0.1,
            aileron_rad: -x / 7.0e3,
            elevator_rad: 1.0 / (x + 3.0),
            nose_steer_rad: (x * 0.11).cos() * 0.05,
            brake_left: (x / 1e3).min(1.0),
            brake_right: 0.1 * std::f64::consts::PI,
            brake_center: (x * 0.013).sin().abs(),
            tail_wheel_locked: k.is_multiple_of(2),
            throttle: [0.7, 1.0 / (x + 7.0), (x * 0.29).cos().abs(), x / (x + 1.0)],
            reverse: [k.is_multiple_of(2), k.is_multiple_of(3), false, k % 4 == 1],
            spoiler: 1.0 / 3.0 + x * 1e-4,
            spoilers_armed: k.is_multiple_of(5),
            autobrake: (k % 4) as u32,
        },
        wind_fps: [x * 0.01, -1.5, 1e-9 * x],
        command_tick: k.checked_sub(1).unwrap_or(NO_TICK),
        wind_tick: k / 2,
        fallback: k > 5,
        rejected_commands: k / 4,
        clamped_commands: k / 5,
    }
}

fn wind(k: u64) -> Arrived<WindSample> {
    Arrived {
        msg: WindSample {
            tick: k,
            seq: k + 100,
            wind_x_fps: 0.3 * k as f64,
            wind_y_fps: -2.0 / 3.0,
            wind_z_fps: 0.0,
            state_publish_ns: 5_000 + k,
            sent_ns: 6_000 + k,
        },
        received_ns: 7_000 + k,
    }
}

/// What became of tick `k`'s row: due every 5th tick, and every 15th dropped.
fn row(k: u64) -> Row {
    match (k.is_multiple_of(5), k.is_multiple_of(15)) {
        (true, true) => Row::Dropped,
        (true, false) => Row::Kept,
        _ => Row::NotDue,
    }
}

/// Writes `ticks` made-up ticks (one command and one wind arriving at each) to `base`.
fn write(base: &Path, meta: &RunMeta, ticks: u64) -> RunEnd {
    write_ticks(base, meta, 0..ticks)
}

/// Writes the made-up ticks `ks`, in order, to `base`.
fn write_ticks(base: &Path, meta: &RunMeta, ks: impl IntoIterator<Item = u64>) -> RunEnd {
    let mut w = RunLogWriter::start(base, meta, DT_S, DeliveryMode::Lockstep, &[]).unwrap();
    let mut inbox = Inbox::new();
    let mut ticks = 0;
    for k in ks {
        ticks = k + 1;
        inbox.clear();
        inbox.push_command(
            PilotCommand {
                tick: k,
                seq: k,
                ..PilotCommand::default()
            },
            k,
        );
        inbox.winds.push(wind(k));
        let state = PlantState {
            tick: k,
            time_s: k as f64 * DT_S,
            ..PlantState::default()
        };
        assert!(w.log_tick(&state, row(k), &inbox, &inputs(k)));
    }
    let end = RunEnd {
        ticks,
        time_s: ticks as f64 * DT_S,
        log_dropped_ticks: 0,
        rows_dropped: 4,
    };
    w.finish(&FaultLog::default(), &Episodes::default(), &[], end.clone())
        .unwrap();
    end
}

#[test]
fn a_log_written_over_several_segments_reads_back_as_written() {
    let d = dir("roundtrip");
    let base = d.join("run.mcap");
    let meta = meta(4);
    let end = write(&base, &meta, 10);
    let log = RunLog::read(&base).unwrap();
    // 10 ticks in files of 4: ticks 0-3, 4-7, 8-9.
    let names: Vec<_> = log
        .files
        .iter()
        .map(|p| p.file_name().unwrap().to_str().unwrap())
        .collect();
    assert_eq!(names, ["run.mcap", "run-1.mcap", "run-2.mcap"]);
    assert_eq!(log.meta, meta);
    assert_eq!(log.inputs, (0..10).map(inputs).collect::<Vec<_>>());
    let winds: Vec<_> = (0..10)
        .map(|k| LoggedWind {
            arrival_tick: k,
            sample: wind(k).msg,
        })
        .collect();
    assert_eq!(log.winds, winds);
    assert_eq!(log.dropped_rows, [0]);
    assert_eq!(log.end, Some(end));
    assert_eq!(log.cut_short, None);
    // States at the due rows only (0, 5: kept or dropped alike), each with its pose.
    let count = |t: &str| log.counts.get(t).copied().unwrap_or(0);
    assert_eq!(
        [
            TOPIC_INPUTS,
            TOPIC_COMMAND,
            TOPIC_WIND,
            TOPIC_STATE,
            TOPIC_POSE,
            TOPIC_END
        ]
        .map(count),
        [10, 10, 10, 2, 2, 1]
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// The MCAP summary's index of the chunks of the file at `p`.
fn chunks(p: &Path) -> (Vec<u8>, Vec<mcap::records::ChunkIndex>) {
    let bytes = std::fs::read(p).unwrap();
    let summary = mcap::read::Summary::read(&bytes).unwrap().unwrap();
    (bytes, summary.chunk_indexes)
}

/// The `rollout` metadata record of the file at `p`: its segment number and first tick.
fn segment_of(p: &Path) -> (String, String) {
    let bytes = std::fs::read(p).unwrap();
    for r in mcap::read::LinearReader::new(&bytes).unwrap() {
        if let mcap::records::Record::Metadata(m) = r.unwrap()
            && m.name == "rollout"
        {
            return (
                m.metadata["segment"].clone(),
                m.metadata["segment_first_tick"].clone(),
            );
        }
    }
    panic!("{}: no rollout metadata", p.display());
}

#[test]
fn segments_are_numbered_in_order_and_start_at_a_multiple_of_their_length() {
    let d = dir("numbering");
    let base = d.join("run.mcap");
    // Ticks 4..=8 lost (as real time may drop them): after tick 3 the next inputs are of
    // tick 9, which belongs to the ticks 8..=11; that file is the second, not the third.
    write_ticks(&base, &meta(4), (0..4).chain(9..11));
    assert_eq!(segment_of(&base), ("0".into(), "0".into()));
    assert_eq!(
        segment_of(&segment_path(&base, 1)),
        ("1".into(), "8".into())
    );
    assert!(!segment_path(&base, 2).exists());
    let log = RunLog::read(&base).unwrap();
    assert_eq!(log.files.len(), 2);
    // Replayable to the gap only.
    assert_eq!(log.inputs, (0..4).map(inputs).collect::<Vec<_>>());
    let why = log.cut_short.unwrap();
    assert!(why.contains("tick 4 are missing"), "{why}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_flipped_byte_in_a_chunk_is_refused() {
    let d = dir("flip");
    let base = d.join("run.mcap");
    write(&base, &meta(u64::MAX), 50);
    let (mut bytes, index) = chunks(&base);
    assert_eq!(index.len(), 1);
    let c = &index[0];
    // A byte in the middle of the compressed data (its offset from the MCAP spec's layout).
    let at = c.compressed_data_offset().unwrap() + c.compressed_size / 2;
    bytes[at as usize] ^= 0x10;
    std::fs::write(&base, &bytes).unwrap();
    match RunLog::read(&base) {
        Err(RunLogError::Corrupt { problem, .. }) => {
            assert!(problem.contains("chunk"), "{problem}")
        }
        other => panic!("a damaged chunk was read: {other:?}"),
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_chunk_claiming_exabytes_is_refused_before_it_is_decompressed() {
    let d = dir("claim");
    let base = d.join("run.mcap");
    write(&base, &meta(u64::MAX), 50);
    let (mut bytes, index) = chunks(&base);
    // The chunk record: opcode (1), record length (8), start and end time (8 + 8), then the
    // uncompressed size (8, little-endian).
    let at = index[0].chunk_start_offset as usize + 1 + 8 + 8 + 8;
    bytes[at..at + 8].copy_from_slice(&(1u64 << 60).to_le_bytes());
    std::fs::write(&base, &bytes).unwrap();
    match RunLog::read(&base) {
        Err(RunLogError::Corrupt { problem, .. }) => {
            assert!(problem.contains("header is damaged"), "{problem}")
        }
        other => panic!("a damaged chunk header was read: {other:?}"),
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_log_cut_inside_a_chunk_is_read_to_the_chunks_before_it() {
    let d = dir("cut");
    let base = d.join("run.mcap");
    // Enough ticks for several chunks of CHUNK_BYTES (each tick's messages take about 1 KiB).
    let ticks = 1500;
    write(&base, &meta(u64::MAX), ticks);
    let (bytes, index) = chunks(&base);
    assert!(index.len() >= 3, "{} chunks", index.len());
    // Cut a few bytes into the third chunk's data: the first two stay whole.
    let cut = index[2].compressed_data_offset().unwrap() as usize + 10;
    std::fs::write(&base, &bytes[..cut]).unwrap();
    let log = RunLog::read(&base).unwrap();
    assert!(log.cut_short.is_some());
    assert_eq!(log.end, None);
    let n = log.inputs.len() as u64;
    assert!(n > 0 && n < ticks, "{n} ticks read");
    assert_eq!(log.inputs, (0..n).map(inputs).collect::<Vec<_>>());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_file_that_is_not_a_run_log_is_refused_as_such() {
    let d = dir("foreign");
    let p = d.join("run.mcap");
    std::fs::write(&p, b"not an mcap file at all").unwrap();
    assert!(matches!(RunLog::read(&p), Err(RunLogError::Corrupt { .. })));
    // An MCAP file of another profile.
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .create(std::io::BufWriter::new(std::fs::File::create(&p).unwrap()))
        .unwrap();
    w.finish().unwrap();
    drop(w);
    match RunLog::read(&p) {
        Err(RunLogError::Foreign { profile, .. }) => assert_eq!(profile, "ros2"),
        other => panic!("{other:?}"),
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_log_of_an_older_format_version_is_refused_naming_both_versions() {
    let d = dir("version");
    let p = d.join("run.mcap");
    // A version-1 log's head (before the wheels carried their spin, before the landing's
    // controls): a rollout MCAP file whose `rollout` metadata says so.
    let mut w = mcap::WriteOptions::new()
        .profile(PROFILE)
        .create(std::io::BufWriter::new(std::fs::File::create(&p).unwrap()))
        .unwrap();
    let rollout = [("format_version", "1"), ("crate_version", "0.31.0")]
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .into_iter()
        .collect();
    w.write_metadata(&mcap::records::Metadata {
        name: "rollout".into(),
        metadata: rollout,
    })
    .unwrap();
    w.finish().unwrap();
    drop(w);
    let e = RunLog::read(&p).unwrap_err();
    match &e {
        RunLogError::Version {
            found,
            crate_version,
            ..
        } => assert_eq!((found.as_str(), crate_version.as_str()), ("1", "0.31.0")),
        other => panic!("{other:?}"),
    }
    let msg = e.to_string();
    for part in [
        p.display().to_string(),
        "format version 1".into(),
        format!("reads version {FORMAT_VERSION} only"),
        "rollout 0.31.0".into(),
    ] {
        assert!(msg.contains(&part), "{msg} lacks {part}");
    }
    assert_eq!(FORMAT_VERSION, 3, "the landing's controls are version 3's");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_state_channel_keeps_every_wheels_spin_slip_ratio_and_brake_torque() {
    // Three wheels, and all 20 of the largest aircraft the wire carries.
    for count in [3, bridge::messages::MAX_WHEELS] {
        logs_every_wheel(count);
    }
}

fn logs_every_wheel(count: usize) {
    let d = dir(&format!("wheels{count}"));
    let base = d.join("run.mcap");
    let mut w =
        RunLogWriter::start(&base, &meta(u64::MAX), DT_S, DeliveryMode::Lockstep, &[]).unwrap();
    let mut state = PlantState {
        wheel_count: count as u32,
        ..PlantState::default()
    };
    for (k, wh) in state.wheels.iter_mut().enumerate() {
        let k = k as f64;
        wh.fz_lbf = 1000.0 + k;
        wh.omega_radps = 0.1 + k;
        wh.slip_ratio = 1.0 / (k + 3.0);
        wh.brake_torque_lbf_ft = 2500.0 * k + 0.7;
    }
    assert!(w.log_tick(&state, Row::Kept, &Inbox::new(), &inputs(0)));
    let end = RunEnd {
        ticks: 1,
        time_s: DT_S,
        ..RunEnd::default()
    };
    w.finish(&FaultLog::default(), &Episodes::default(), &[], end)
        .unwrap();
    let bytes = std::fs::read(&base).unwrap();
    let mut states = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == TOPIC_STATE {
            // The channel's schema names the three fields of a wheel, as numbers.
            let schema: serde_json::Value =
                serde_json::from_slice(&m.channel.schema.as_ref().unwrap().data).unwrap();
            let props = &schema["properties"]["wheels"]["items"]["properties"];
            for f in ["omega_radps", "slip_ratio", "brake_torque_lbf_ft"] {
                assert_eq!(props[f]["type"], "number", "{f}: {schema}");
            }
            states.push(serde_json::from_slice::<serde_json::Value>(&m.data).unwrap());
        }
    }
    assert_eq!(states.len(), 1);
    let wheels = states[0]["wheels"].as_array().unwrap();
    // The valid wheels only, each its own values, read back to the bit.
    assert_eq!(wheels.len(), count);
    for (k, got) in wheels.iter().enumerate() {
        let want = &state.wheels[k];
        let f = |n: &str| got[n].as_f64().unwrap();
        assert_eq!(
            [
                f("fz_lbf"),
                f("omega_radps"),
                f("slip_ratio"),
                f("brake_torque_lbf_ft")
            ],
            [
                want.fz_lbf,
                want.omega_radps,
                want.slip_ratio,
                want.brake_torque_lbf_ft
            ],
            "wheel {k}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_state_and_command_channels_keep_the_landings_controls_and_every_engine() {
    let d = dir("engines");
    let base = d.join("run.mcap");
    let mut w =
        RunLogWriter::start(&base, &meta(u64::MAX), DT_S, DeliveryMode::Lockstep, &[]).unwrap();
    let mut state = PlantState {
        engine_count: 2,
        throttle: [0.7, 0.55, 0.0, 0.0],
        reverse_bits: 0b10,
        spoiler: 0.375,
        spoiler_pos: 0.8125,
        autobrake: 2,
        autobrake_pedal: 0.3,
        brake_center: 0.15,
        spoilers_armed: 1,
        ..PlantState::default()
    };
    for (i, e) in state.engines.iter_mut().enumerate() {
        let i = i as f64;
        e.thrust_lbf = 4000.0 - 9000.0 * i + 0.1;
        e.spool = 0.6 + i / 10.0;
        e.reverser_pos = i / 4.0;
        e.failed = i as u32;
    }
    let mut inbox = Inbox::new();
    inbox.push_command(
        PilotCommand {
            throttle: [0.7, 0.55, 0.25, 0.125],
            reverse: [0, 1, 1, 0],
            spoiler: 0.375,
            spoilers_armed: 1,
            autobrake: 2,
            brake_center: 0.15,
            ..PilotCommand::default()
        },
        0,
    );
    assert!(w.log_tick(&state, Row::Kept, &inbox, &inputs(0)));
    let end = RunEnd {
        ticks: 1,
        time_s: DT_S,
        ..RunEnd::default()
    };
    w.finish(&FaultLog::default(), &Episodes::default(), &[], end)
        .unwrap();
    let bytes = std::fs::read(&base).unwrap();
    let (mut states, mut commands) = (Vec::new(), Vec::new());
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v = serde_json::from_slice::<serde_json::Value>(&m.data).unwrap();
        let schema: serde_json::Value =
            serde_json::from_slice(&m.channel.schema.as_ref().unwrap().data).unwrap();
        if m.channel.topic == TOPIC_STATE {
            let props = &schema["properties"]["engines"]["items"]["properties"];
            for f in ["thrust_lbf", "spool", "reverser_pos"] {
                assert_eq!(props[f]["type"], "number", "{f}: {schema}");
            }
            assert_eq!(props["failed"]["type"], "integer", "{schema}");
            states.push(v);
        } else if m.channel.topic == TOPIC_COMMAND {
            assert_eq!(schema["properties"]["throttle"]["items"]["type"], "number");
            assert_eq!(schema["properties"]["reverse"]["items"]["type"], "integer");
            commands.push(v);
        }
    }
    let (s, c) = (&states[0], &commands[0]);
    // The valid engines only, each its own values, read back to the bit.
    let engines = s["engines"].as_array().unwrap();
    assert_eq!(engines.len(), 2);
    for (i, got) in engines.iter().enumerate() {
        let want = &state.engines[i];
        let f = |n: &str| got[n].as_f64().unwrap();
        assert_eq!(
            [f("thrust_lbf"), f("spool"), f("reverser_pos"), f("failed")],
            [
                want.thrust_lbf,
                want.spool,
                want.reverser_pos,
                f64::from(want.failed)
            ],
            "engine {i}"
        );
    }
    let f = |v: &serde_json::Value, n: &str| v[n].as_f64().unwrap();
    assert_eq!(
        [
            f(s, "spoiler"),
            f(s, "spoiler_pos"),
            f(s, "autobrake"),
            f(s, "autobrake_pedal"),
            f(s, "brake_center"),
            f(s, "spoilers_armed"),
            f(s, "reverse_bits"),
            s["throttle"][0].as_f64().unwrap(),
        ]
        .map(|x| x.to_bits()),
        [0.375, 0.8125, 2.0, 0.3, 0.15, 1.0, 2.0, 0.7].map(f64::to_bits)
    );
    assert_eq!(s["throttle"][1].as_f64(), Some(0.55));
    // The command as it arrived: every lever.
    assert_eq!(c["throttle"], json!([0.7, 0.55, 0.25, 0.125]));
    assert_eq!(c["reverse"], json!([0, 1, 1, 0]));
    assert_eq!(
        [
            f(c, "spoiler"),
            f(c, "spoilers_armed"),
            f(c, "autobrake"),
            f(c, "brake_center")
        ],
        [0.375, 1.0, 2.0, 0.15]
    );
    let _ = std::fs::remove_dir_all(&d);
}
