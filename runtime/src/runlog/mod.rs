//! The run log, `OUT/run.mcap` (and its later files): everything a run needs to be stepped again bit for bit, in
//! MCAP (chunked, zstd-compressed) with JSON messages and JSON Schema, which Foxglove opens.
//!
//! - metadata records: `rollout` (log format version, crate version, mode, `--set` overrides,
//!   fault policy, what the state channel keeps), `scenario`, `aircraft`, `pilot` (each file's
//!   path and text as run) and `realtime` (the `[realtime]` table and the `--rt` mode);
//! - `/inputs`: per tick the inputs that acted on the step ([`StepInputs`]);
//! - `/pilot/command`, `/gust/wind`: each command and wind sample as it arrived, with its
//!   arrival tick;
//! - `/plant/state` (the state message, SI-free plant units as the wire has them) and
//!   `/plant/pose` (`foxglove.PoseInFrame`, metres, frame `runway`: x down the runway, y left,
//!   z up) at the row rate, or every tick with the scenario's `run_log_states = "ticks"`;
//! - `/events`: the fault records and the episodes (outages, handovers, i.e. restarts as the
//!   plant saw them, clock stalls); `/run/end`: the ticks run and what was dropped.
//!
//! A run is split into files of `run_log_segment_s` simulated seconds ([`segment_path`]:
//! `run.mcap`, `run-1.mcap`, ...), each a whole MCAP file with the run's metadata, so the
//! writer's index of a file's chunks is freed as each closes and a long run's memory stays
//! flat. The writer is a thread fed by two wait-free rings ([`RunLogWriter`]): in process
//! and in lockstep the tick waits for room, in real time an item that finds no room is
//! dropped and counted. [`RunLog::read`] reads a log back for `rollout replay`.

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use bridge::messages::{PilotCommand, PlantState, WindSample};
use plant::controls::Controls;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::arrival::Arrived;
use crate::sim::StepInputs;
use crate::tick::Inbox;

/// The MCAP profile of a rollout run log.
pub const PROFILE: &str = "rollout";
/// The version of the log's layout; a reader refuses any other.
pub const FORMAT_VERSION: u32 = 1;
/// Items the writer thread's ring holds (about five seconds of a 1 kHz run: three a tick).
pub const LOG_QUEUE: usize = 1 << 14;
/// States the writer thread's state ring holds (40 s of rows at 100 Hz).
pub const STATE_QUEUE: usize = 1 << 12;

/// How long the writer thread sleeps when its ring is empty: 10 ms (about 30 items at 1 kHz)
/// measured a lower record-phase p99 in the tick than 2 ms (docs/replay.md), and leaves the
/// ring five seconds of room.
const POLL: std::time::Duration = std::time::Duration::from_millis(10);
/// Uncompressed bytes per chunk: what a killed plant loses at most (besides the file buffer).
pub const CHUNK_BYTES: u64 = 256 * 1024;
/// The most uncompressed bytes a chunk of this writer holds (a chunk closes once it passes
/// [`CHUNK_BYTES`], so by less than one message): a larger claim is a damaged header.
const MAX_CHUNK_UNCOMPRESSED: u64 = 16 * CHUNK_BYTES;

/// Topic of the per-tick inputs.
pub const TOPIC_INPUTS: &str = "/inputs";
/// Topic of the commands as they arrived.
pub const TOPIC_COMMAND: &str = "/pilot/command";
/// Topic of the wind samples as they arrived.
pub const TOPIC_WIND: &str = "/gust/wind";
/// Topic of the plant state.
pub const TOPIC_STATE: &str = "/plant/state";
/// Topic of the aircraft pose (`foxglove.PoseInFrame`).
pub const TOPIC_POSE: &str = "/plant/pose";
/// Topic of the fault records and episodes.
pub const TOPIC_EVENTS: &str = "/events";
/// Topic of the end-of-run record.
pub const TOPIC_END: &str = "/run/end";

const FT_TO_M: f64 = 0.3048;

/// Why a run log could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum RunLogError {
    /// Reading or writing the file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The MCAP library refused a record while writing.
    #[error("{}: writing the run log: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: mcap::McapError,
    },
    /// The file is not an MCAP file, or is damaged.
    #[error("{}: not a readable run log ({problem})", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
    /// An MCAP file, but not one rollout wrote.
    #[error("{}: an MCAP file of profile `{profile}`, not a rollout run log (profile `{PROFILE}`)", path.display())]
    Foreign {
        /// The file.
        path: PathBuf,
        /// Its profile.
        profile: String,
    },
    /// A rollout log of another layout version.
    #[error("{}: run log format version {found}; this rollout reads version {FORMAT_VERSION} only (written by rollout {crate_version})", path.display())]
    Version {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: String,
        /// The crate version that wrote it.
        crate_version: String,
    },
    /// Something the log must hold is missing or malformed.
    #[error("{}: {problem}", path.display())]
    Incomplete {
        /// The file.
        path: PathBuf,
        /// What is missing.
        problem: String,
    },
    /// The writer thread could not be started.
    #[error("starting the run-log writer thread: {0}")]
    Thread(std::io::Error),
    /// The writer thread panicked.
    #[error("the run-log writer thread panicked")]
    Panicked,
}

impl RunLogError {
    /// [`RunLogError::Corrupt`] of the file `path`.
    fn corrupt(path: &Path, problem: String) -> Self {
        RunLogError::Corrupt {
            path: path.to_path_buf(),
            problem,
        }
    }
}

/// How a run was run, as the log's metadata keeps it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunMeta {
    /// `in-process`, `lockstep` or `realtime`.
    pub mode: String,
    /// The `--set` overrides, in order.
    pub overrides: Vec<String>,
    /// The scenario file and its text.
    pub scenario: (PathBuf, String),
    /// The aircraft file and its text.
    pub aircraft: (PathBuf, String),
    /// The pilot file and its text.
    pub pilot: (PathBuf, String),
    /// The fault policy's staleness limit, ticks.
    pub stale_ticks: u64,
    /// The fault policy's fallback (`hold` or `neutral-brake`).
    pub fallback: String,
    /// The `[realtime]` table and the process options, as JSON.
    pub realtime: Value,
    /// The crate version that wrote the log.
    pub crate_version: String,
    /// Whether the state channels keep every tick (else the row rate).
    pub states_every_tick: bool,
    /// Ticks per file of the log ([`segment_path`]).
    pub segment_ticks: u64,
    /// What every file of one run's log carries alike (the writer's pid and start time), so
    /// that a file of another run is never read as one of its segments.
    pub run_nonce: String,
}

impl RunMeta {
    /// The metadata of a run of `sc` with `overrides`: the three files read as they are now.
    pub fn of(
        sc: &crate::scenario::Scenario,
        overrides: &[String],
        mode: &str,
        stale_ticks: u64,
        fallback: crate::faults::Fallback,
        realtime: Value,
    ) -> Result<Self, RunLogError> {
        let read = |p: &Path| {
            std::fs::read_to_string(p)
                .map(|t| (p.to_path_buf(), t))
                .map_err(|source| RunLogError::Io {
                    path: p.to_path_buf(),
                    source,
                })
        };
        Ok(RunMeta {
            mode: mode.into(),
            overrides: overrides.to_vec(),
            scenario: read(&sc.path)?,
            aircraft: read(&sc.aircraft_path)?,
            pilot: read(&sc.pilot_path)?,
            stale_ticks,
            fallback: fallback_name(fallback).into(),
            realtime,
            crate_version: env!("CARGO_PKG_VERSION").into(),
            states_every_tick: sc.run_log_states_every_tick,
            segment_ticks: ((sc.run_log_segment_s / sc.dt_s).round() as u64).max(1),
            run_nonce: format!(
                "{}-{}",
                std::process::id(),
                std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map(|d| d.as_nanos())
                    .unwrap_or(0)
            ),
        })
    }

    /// The metadata records of segment `segment`, whose first tick is `first_tick`.
    fn records(&self, segment: u32, first_tick: u64) -> Vec<(String, BTreeMap<String, String>)> {
        let map = |kv: &[(&str, String)]| -> BTreeMap<String, String> {
            kv.iter().map(|(k, v)| (k.to_string(), v.clone())).collect()
        };
        let file = |(p, t): &(PathBuf, String)| {
            map(&[("path", p.display().to_string()), ("text", t.clone())])
        };
        vec![
            (
                "rollout".into(),
                map(&[
                    ("format_version", FORMAT_VERSION.to_string()),
                    ("crate_version", self.crate_version.clone()),
                    ("mode", self.mode.clone()),
                    (
                        "overrides",
                        serde_json::to_string(&self.overrides).unwrap_or_default(),
                    ),
                    ("stale_ticks", self.stale_ticks.to_string()),
                    ("fallback", self.fallback.clone()),
                    (
                        "states",
                        if self.states_every_tick {
                            "ticks"
                        } else {
                            "rows"
                        }
                        .into(),
                    ),
                    ("segment_ticks", self.segment_ticks.to_string()),
                    ("run_nonce", self.run_nonce.clone()),
                    ("segment", segment.to_string()),
                    ("segment_first_tick", first_tick.to_string()),
                ]),
            ),
            ("scenario".into(), file(&self.scenario)),
            ("aircraft".into(), file(&self.aircraft)),
            ("pilot".into(), file(&self.pilot)),
            (
                "realtime".into(),
                map(&[("json", self.realtime.to_string())]),
            ),
        ]
    }
}

/// The fallback's name as the plant's `--fallback` takes it.
pub fn fallback_name(f: crate::faults::Fallback) -> &'static str {
    match f {
        crate::faults::Fallback::Hold => "hold",
        crate::faults::Fallback::NeutralBrake => "neutral-brake",
    }
}

/// The fallback of a name [`fallback_name`] gave.
pub fn fallback_of(name: &str) -> Option<crate::faults::Fallback> {
    match name {
        "hold" => Some(crate::faults::Fallback::Hold),
        "neutral-brake" => Some(crate::faults::Fallback::NeutralBrake),
        _ => None,
    }
}

/// One item for the writer thread.
#[derive(Debug, Clone)]
enum Item {
    /// The tick's inputs, its time, and whether its CSV row was dropped.
    Inputs(StepInputs, f64, bool),
    Command(u64, f64, Arrived<PilotCommand>),
    Wind(u64, f64, Arrived<WindSample>),
    Event(u64, f64, Value),
}

/// The end of a run, as `/run/end` keeps it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RunEnd {
    /// Ticks run.
    pub ticks: u64,
    /// Simulated time at the end, s.
    pub time_s: f64,
    /// Ticks whose log items found no room in real time (some were dropped).
    pub log_dropped_ticks: u64,
    /// CSV rows the recorder dropped.
    pub rows_dropped: u64,
}

/// The `/inputs` message.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct InputsMsg {
    tick: u64,
    time_s: f64,
    controls_set: bool,
    rudder_rad: f64,
    aileron_rad: f64,
    elevator_rad: f64,
    nose_steer_rad: f64,
    brake_left: f64,
    brake_right: f64,
    tail_wheel_locked: bool,
    wind_x_fps: f64,
    wind_y_fps: f64,
    wind_z_fps: f64,
    command_tick: u64,
    wind_tick: u64,
    fallback: bool,
    rejected_commands: u64,
    clamped_commands: u64,
    /// The tick's CSV row was due but the recorder dropped it (real time, not keeping up).
    #[serde(default)]
    row_dropped: bool,
}

impl InputsMsg {
    fn of(i: &StepInputs, time_s: f64, row_dropped: bool) -> Self {
        let c = &i.controls;
        InputsMsg {
            tick: i.tick,
            time_s,
            controls_set: i.controls_set,
            rudder_rad: c.rudder_rad,
            aileron_rad: c.aileron_rad,
            elevator_rad: c.elevator_rad,
            nose_steer_rad: c.nose_steer_rad,
            brake_left: c.brake_left,
            brake_right: c.brake_right,
            tail_wheel_locked: c.tail_wheel_locked,
            wind_x_fps: i.wind_fps[0],
            wind_y_fps: i.wind_fps[1],
            wind_z_fps: i.wind_fps[2],
            command_tick: i.command_tick,
            wind_tick: i.wind_tick,
            fallback: i.fallback,
            rejected_commands: i.rejected_commands,
            clamped_commands: i.clamped_commands,
            row_dropped,
        }
    }

    fn inputs(&self) -> StepInputs {
        StepInputs {
            tick: self.tick,
            controls_set: self.controls_set,
            controls: Controls {
                rudder_rad: self.rudder_rad,
                aileron_rad: self.aileron_rad,
                elevator_rad: self.elevator_rad,
                nose_steer_rad: self.nose_steer_rad,
                brake_left: self.brake_left,
                brake_right: self.brake_right,
                tail_wheel_locked: self.tail_wheel_locked,
            },
            wind_fps: [self.wind_x_fps, self.wind_y_fps, self.wind_z_fps],
            command_tick: self.command_tick,
            wind_tick: self.wind_tick,
            fallback: self.fallback,
            rejected_commands: self.rejected_commands,
            clamped_commands: self.clamped_commands,
        }
    }
}

/// The `/gust/wind` message.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct WindMsg {
    arrival_tick: u64,
    received_ns: u64,
    tick: u64,
    seq: u64,
    wind_x_fps: f64,
    wind_y_fps: f64,
    wind_z_fps: f64,
    state_publish_ns: u64,
    sent_ns: u64,
}

impl WindMsg {
    /// The sample as the gust sent it (what [`wind_msg`] took from it).
    fn sample(&self) -> WindSample {
        WindSample {
            tick: self.tick,
            seq: self.seq,
            wind_x_fps: self.wind_x_fps,
            wind_y_fps: self.wind_y_fps,
            wind_z_fps: self.wind_z_fps,
            state_publish_ns: self.state_publish_ns,
            sent_ns: self.sent_ns,
        }
    }
}

fn command_json(k: u64, a: &Arrived<PilotCommand>) -> Value {
    let c = &a.msg;
    json!({
        "arrival_tick": k, "received_ns": a.received_ns, "tick": c.tick, "seq": c.seq,
        "rudder_rad": c.rudder_rad, "aileron_rad": c.aileron_rad,
        "elevator_rad": c.elevator_rad, "nose_steer_rad": c.nose_steer_rad,
        "brake_left": c.brake_left, "brake_right": c.brake_right,
        "tail_wheel_locked": c.tail_wheel_locked, "pilot_pid": c.pilot_pid,
        "state_publish_ns": c.state_publish_ns, "sent_ns": c.sent_ns,
    })
}

fn wind_msg(k: u64, a: &Arrived<WindSample>) -> WindMsg {
    let w = &a.msg;
    WindMsg {
        arrival_tick: k,
        received_ns: a.received_ns,
        tick: w.tick,
        seq: w.seq,
        wind_x_fps: w.wind_x_fps,
        wind_y_fps: w.wind_y_fps,
        wind_z_fps: w.wind_z_fps,
        state_publish_ns: w.state_publish_ns,
        sent_ns: w.sent_ns,
    }
}

fn state_json(s: &PlantState) -> Value {
    let wheels: Vec<Value> = s
        .active_wheels()
        .iter()
        .map(|w| {
            json!({"fz_lbf": w.fz_lbf, "fy_lbf": w.fy_lbf, "fx_lbf": w.fx_lbf,
                   "slip_rad": w.slip_rad, "steer_rad": w.steer_rad})
        })
        .collect();
    json!({
        "tick": s.tick, "time_s": s.time_s, "x_ft": s.x_ft, "y_ft": s.y_ft, "z_ft": s.z_ft,
        "u_fps": s.u_fps, "v_fps": s.v_fps, "w_fps": s.w_fps,
        "p_rps": s.p_rps, "q_rps": s.q_rps, "r_rps": s.r_rps,
        "quat_w": s.quat_w, "quat_x": s.quat_x, "quat_y": s.quat_y, "quat_z": s.quat_z,
        "bank_rad": s.bank_rad, "pitch_rad": s.pitch_rad, "heading_rad": s.heading_rad,
        "ground_speed_fps": s.ground_speed_fps, "airspeed_fps": s.airspeed_fps,
        "sideslip_rad": s.sideslip_rad, "rudder_rad": s.rudder_rad,
        "aileron_rad": s.aileron_rad, "elevator_rad": s.elevator_rad,
        "nose_steer_rad": s.nose_steer_rad, "nose_wheel_steer_rad": s.nose_wheel_steer_rad,
        "brake_left": s.brake_left, "brake_right": s.brake_right,
        "wind_x_fps": s.wind_x_fps, "wind_y_fps": s.wind_y_fps, "wind_z_fps": s.wind_z_fps,
        "command_tick": s.command_tick, "wind_tick": s.wind_tick, "flags": s.flags,
        "wheel_count": s.wheel_count, "wheels": wheels,
        "rejected_commands": s.rejected_commands,
    })
}

/// Foxglove's `foxglove.PoseInFrame` of a state: metres, frame `runway` with x down the
/// runway, y left and z up (the plant's runway frame is x forward, y right, z down, so y and z
/// change sign, and so do the quaternion's y and z for the body's forward-left-up axes).
fn pose_json(s: &PlantState, log_ns: u64) -> Value {
    json!({
        "timestamp": {"sec": log_ns / 1_000_000_000, "nsec": log_ns % 1_000_000_000},
        "frame_id": "runway",
        "pose": {
            "position": {"x": s.x_ft * FT_TO_M, "y": -s.y_ft * FT_TO_M, "z": -s.z_ft * FT_TO_M},
            "orientation": {"x": s.quat_x, "y": -s.quat_y, "z": -s.quat_z, "w": s.quat_w},
        }
    })
}

/// The JSON Schema of `foxglove.PoseInFrame` (Foxglove's well-known schema, JSON encoding).
const POSE_SCHEMA: &str = r#"{"title":"foxglove.PoseInFrame","description":"A timestamped pose for an object or reference frame in 3D space","$comment":"Generated by https://github.com/foxglove/schemas","type":"object","properties":{"timestamp":{"type":"object","title":"time","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}},"description":"Timestamp of pose"},"frame_id":{"type":"string","description":"Frame of reference for pose position and orientation"},"pose":{"title":"foxglove.Pose","description":"Pose in 3D space","type":"object","properties":{"position":{"title":"foxglove.Vector3","description":"Point denoting position in 3D space","type":"object","properties":{"x":{"type":"number","description":"x coordinate length"},"y":{"type":"number","description":"y coordinate length"},"z":{"type":"number","description":"z coordinate length"}}},"orientation":{"title":"foxglove.Quaternion","description":"Quaternion denoting orientation in 3D space","type":"object","properties":{"x":{"type":"number","description":"x value"},"y":{"type":"number","description":"y value"},"z":{"type":"number","description":"z value"},"w":{"type":"number","description":"w value"}}}}}}}"#;

/// A JSON Schema describing `v`'s shape (every key, its JSON type), titled `title`.
fn schema_of(v: &Value, title: Option<&str>) -> Value {
    let mut s = match v {
        Value::Bool(_) => json!({"type": "boolean"}),
        Value::Number(n) if n.is_f64() => json!({"type": "number"}),
        Value::Number(_) => json!({"type": "integer"}),
        Value::String(_) => json!({"type": "string"}),
        Value::Array(a) => {
            json!({"type": "array", "items": a.first().map_or(json!({}), |x| schema_of(x, None))})
        }
        Value::Object(m) => {
            let props: serde_json::Map<String, Value> = m
                .iter()
                .map(|(k, x)| (k.clone(), schema_of(x, None)))
                .collect();
            json!({"type": "object", "properties": props})
        }
        Value::Null => json!({}),
    };
    if let (Some(t), Value::Object(m)) = (title, &mut s) {
        m.insert("title".into(), json!(t));
    }
    s
}

/// The log's channels: topic, schema name, and a sample message for its schema.
fn channels() -> Vec<(&'static str, &'static str, Option<Value>)> {
    let sample_state = PlantState {
        wheel_count: 1,
        ..PlantState::default()
    };
    let floats = |v: Value| v; // samples below write floats as floats (0.0)
    vec![
        (
            TOPIC_INPUTS,
            "rollout.StepInputs",
            Some(floats(
                serde_json::to_value(InputsMsg::of(
                    &StepInputs {
                        tick: 0,
                        controls_set: false,
                        controls: Controls::default(),
                        wind_fps: [0.0; 3],
                        command_tick: 0,
                        wind_tick: 0,
                        fallback: false,
                        rejected_commands: 0,
                        clamped_commands: 0,
                    },
                    0.0,
                    false,
                ))
                .unwrap_or_default(),
            )),
        ),
        (
            TOPIC_COMMAND,
            "rollout.PilotCommandArrival",
            Some(command_json(
                0,
                &Arrived {
                    msg: PilotCommand::default(),
                    received_ns: 0,
                },
            )),
        ),
        (
            TOPIC_WIND,
            "rollout.WindSampleArrival",
            Some(
                serde_json::to_value(wind_msg(
                    0,
                    &Arrived {
                        msg: WindSample::default(),
                        received_ns: 0,
                    },
                ))
                .unwrap_or_default(),
            ),
        ),
        (
            TOPIC_STATE,
            "rollout.PlantState",
            Some(state_json(&sample_state)),
        ),
        (TOPIC_POSE, "foxglove.PoseInFrame", None),
        (
            TOPIC_EVENTS,
            "rollout.Event",
            Some(json!({"kind": "", "tick": 0, "detail": {}})),
        ),
        (
            TOPIC_END,
            "rollout.RunEnd",
            Some(serde_json::to_value(RunEnd::default()).unwrap_or_default()),
        ),
    ]
}

/// The file of segment `n` of the log whose first file is `base`: `base` itself for 0, else
/// `run-N.mcap` beside it (`base` `OUT/run.mcap` gives `OUT/run-1.mcap`, `OUT/run-2.mcap`, ...).
pub fn segment_path(base: &Path, n: u32) -> PathBuf {
    if n == 0 {
        return base.to_path_buf();
    }
    let stem = base.file_stem().and_then(|s| s.to_str()).unwrap_or("run");
    base.with_file_name(format!("{stem}-{n}.mcap"))
}

/// Every file beside `base` named as one of its later segments (`run-N.mcap`), in no order.
fn later_segments(base: &Path) -> Vec<PathBuf> {
    let stem = base.file_stem().and_then(|s| s.to_str()).unwrap_or("run");
    let dir = match base.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .and_then(|n| {
                    n.strip_prefix(stem)?
                        .strip_prefix('-')?
                        .strip_suffix(".mcap")
                })
                .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
        })
        .collect()
}

/// The files of one run's log as the writer thread keeps them: one open MCAP writer at a time,
/// closed (its summary written, its chunk index freed) when the inputs reach the next
/// segment's first tick.
struct Segments {
    base: PathBuf,
    meta: RunMeta,
    index: u32,
    next_first_tick: u64,
    writer: mcap::Writer<BufWriter<std::fs::File>>,
    ids: BTreeMap<&'static str, u16>,
    seq: BTreeMap<u16, u32>,
}

impl Segments {
    /// Creates segment 0 at `base` and removes every later segment a previous run left there.
    fn create(base: &Path, meta: &RunMeta) -> Result<Self, RunLogError> {
        for p in later_segments(base) {
            std::fs::remove_file(&p).map_err(|source| RunLogError::Io { path: p, source })?;
        }
        let (writer, ids) = Self::open(&segment_path(base, 0), meta, 0, 0)?;
        Ok(Segments {
            base: base.to_path_buf(),
            meta: meta.clone(),
            index: 0,
            next_first_tick: meta.segment_ticks,
            writer,
            ids,
            seq: BTreeMap::new(),
        })
    }

    /// Opens one file: header, metadata (the whole run's, and this segment's number and first
    /// tick), schemas and channels.
    #[allow(clippy::type_complexity)]
    fn open(
        path: &Path,
        meta: &RunMeta,
        segment: u32,
        first_tick: u64,
    ) -> Result<
        (
            mcap::Writer<BufWriter<std::fs::File>>,
            BTreeMap<&'static str, u16>,
        ),
        RunLogError,
    > {
        let wr = |source| RunLogError::Write {
            path: path.to_path_buf(),
            source,
        };
        let file = std::fs::File::create(path).map_err(|source| RunLogError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut w = mcap::WriteOptions::new()
            .profile(PROFILE)
            .library(format!("rollout {}", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(CHUNK_BYTES))
            .create(BufWriter::new(file))
            .map_err(wr)?;
        for (name, metadata) in meta.records(segment, first_tick) {
            w.write_metadata(&mcap::records::Metadata { name, metadata })
                .map_err(wr)?;
        }
        let mut ids = BTreeMap::new();
        for (topic, schema_name, sample) in channels() {
            let schema = match sample {
                Some(v) => schema_of(&v, Some(schema_name)).to_string(),
                None => POSE_SCHEMA.to_string(),
            };
            let sid = w
                .add_schema(schema_name, "jsonschema", schema.as_bytes())
                .map_err(wr)?;
            let cid = w
                .add_channel(sid, topic, "json", &BTreeMap::new())
                .map_err(wr)?;
            ids.insert(topic, cid);
        }
        Ok((w, ids))
    }

    fn path(&self) -> PathBuf {
        segment_path(&self.base, self.index)
    }

    /// Closes the open file and opens the next if the inputs of `tick` belong to a later
    /// segment (a file holds the inputs of `segment_ticks` ticks; the other channels go to the
    /// file open when they are written).
    fn roll(&mut self, tick: u64) -> Result<(), RunLogError> {
        if tick < self.next_first_tick {
            return Ok(());
        }
        let path = self.path();
        self.writer
            .finish()
            .map_err(|source| RunLogError::Write { path, source })?;
        self.index += 1;
        let first = tick - tick % self.meta.segment_ticks;
        self.next_first_tick = first + self.meta.segment_ticks;
        let (writer, ids) = Self::open(&self.path(), &self.meta, self.index, first)?;
        // The old writer (and its index of every chunk) is dropped here.
        self.writer = writer;
        self.ids = ids;
        Ok(())
    }

    fn put(&mut self, topic: &str, t_ns: u64, pub_ns: u64, v: &[u8]) -> Result<(), RunLogError> {
        let channel_id = self.ids[topic];
        let s = self.seq.entry(channel_id).or_insert(0);
        *s = s.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: *s,
            log_time: t_ns,
            publish_time: pub_ns,
        };
        self.writer
            .write_to_known_channel(&header, v)
            .map_err(|source| RunLogError::Write {
                path: self.path(),
                source,
            })
    }

    fn finish(mut self) -> Result<(), RunLogError> {
        let path = self.path();
        self.writer
            .finish()
            .map_err(|source| RunLogError::Write { path, source })?;
        Ok(())
    }
}

/// Writes `run.mcap` (and its later segments) on its own thread; see the module documentation.
#[derive(Debug)]
pub struct RunLogWriter {
    tx: rtrb::Producer<Item>,
    states: rtrb::Producer<PlantState>,
    thread: std::thread::JoinHandle<Result<(), RunLogError>>,
    block: bool,
    dt_s: f64,
    states_every_tick: bool,
    dropped_ticks: u64,
}

/// Moves the calling thread to `SCHED_IDLE`: the writer's JSON and compression then run only
/// on time no other thread wants, and never preempt the tick (best effort: a refusal leaves
/// the default policy).
fn idle_priority() {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: `param` is a valid sched_param; pid 0 is the calling thread.
    let r = unsafe { libc::sched_setscheduler(0, libc::SCHED_IDLE, &param) };
    if r != 0 {
        tracing::debug!("run-log writer: SCHED_IDLE refused");
    }
}

fn ns_of(time_s: f64) -> u64 {
    (time_s * 1e9).round().max(0.0) as u64
}

/// Pushes `item`, or gives it back if the ring is full; with `block`, waits (sleeping) for
/// room instead, false only if the writer thread is gone.
fn push<T>(ring: &mut rtrb::Producer<T>, mut item: T, block: bool) -> bool {
    loop {
        match ring.push(item) {
            Ok(()) => return true,
            Err(rtrb::PushError::Full(back)) => {
                if !block || ring.is_abandoned() {
                    return false;
                }
                item = back;
                std::thread::sleep(BLOCK_RETRY);
            }
        }
    }
}

/// How long a tick that must wait for room in the writer's ring sleeps between tries.
const BLOCK_RETRY: std::time::Duration = std::time::Duration::from_micros(200);

/// The writer thread: drains both rings into the segments until the tick side is gone.
fn write_all(
    mut seg: Segments,
    mut rx: rtrb::Consumer<Item>,
    mut states_rx: rtrb::Consumer<PlantState>,
) -> Result<(), RunLogError> {
    idle_priority();
    let mut buf = Vec::with_capacity(4096);
    // Polled, not waited on: a tick's push then never has a sleeping writer to wake (a futex
    // call, microseconds, on the tick thread at every tick).
    loop {
        let item = match rx.pop() {
            Ok(item) => item,
            Err(rtrb::PopError::Empty) => {
                if rx.is_abandoned() && rx.is_empty() {
                    break;
                }
                std::thread::sleep(POLL);
                continue;
            }
        };
        buf.clear();
        match item {
            Item::Inputs(i, t, row_dropped) => {
                seg.roll(i.tick)?;
                // The states up to this tick (pushed to their own ring before its inputs).
                while states_rx.peek().is_ok_and(|st| st.tick <= i.tick) {
                    if let Ok(st) = states_rx.pop() {
                        write_state(&mut seg, &mut buf, &st)?;
                    }
                }
                let _ = serde_json::to_writer(&mut buf, &InputsMsg::of(&i, t, row_dropped));
                seg.put(TOPIC_INPUTS, ns_of(t), ns_of(t), &buf)?;
            }
            Item::Command(k, t, a) => {
                let _ = serde_json::to_writer(&mut buf, &command_json(k, &a));
                seg.put(TOPIC_COMMAND, ns_of(t), a.received_ns, &buf)?;
            }
            Item::Wind(k, t, a) => {
                let _ = serde_json::to_writer(&mut buf, &wind_msg(k, &a));
                seg.put(TOPIC_WIND, ns_of(t), a.received_ns, &buf)?;
            }
            Item::Event(tick, t, v) => {
                let topic = if tick == u64::MAX {
                    TOPIC_END
                } else {
                    TOPIC_EVENTS
                };
                let _ = serde_json::to_writer(&mut buf, &v);
                seg.put(topic, ns_of(t), ns_of(t), &buf)?;
            }
        }
    }
    while let Ok(st) = states_rx.pop() {
        write_state(&mut seg, &mut buf, &st)?;
    }
    seg.finish()
}

/// Writes a state to `/plant/state` and its pose to `/plant/pose`.
fn write_state(seg: &mut Segments, buf: &mut Vec<u8>, st: &PlantState) -> Result<(), RunLogError> {
    let ts = ns_of(st.time_s);
    buf.clear();
    let _ = serde_json::to_writer(&mut *buf, &state_json(st));
    seg.put(TOPIC_STATE, ts, ts, buf)?;
    buf.clear();
    let _ = serde_json::to_writer(&mut *buf, &pose_json(st, ts));
    seg.put(TOPIC_POSE, ts, ts, buf)?;
    buf.clear();
    Ok(())
}

/// Fills a ring once and empties it, so that its buffer's pages are mapped before the run
/// (otherwise the first pass through the ring takes a page fault every few pushes, on the
/// tick thread).
fn prefault<T>(tx: &mut rtrb::Producer<T>, rx: &mut rtrb::Consumer<T>, item: impl Fn() -> T) {
    while tx.push(item()).is_ok() {}
    while rx.pop().is_ok() {}
}

impl RunLogWriter {
    /// Creates `path` (the first segment; later ones beside it, [`segment_path`]), writes the
    /// metadata and starts the writer thread; `block`: wait for room in the rings (in
    /// process, lockstep) rather than drop (real time); `cpus`: the CPUs of the writer thread
    /// (empty: the caller's), so that a tick pinned to one CPU does not share it with the
    /// writer's JSON and compression.
    pub fn start(
        path: &Path,
        meta: &RunMeta,
        dt_s: f64,
        block: bool,
        cpus: &[usize],
    ) -> Result<Self, RunLogError> {
        let seg = Segments::create(path, meta)?;
        let (mut tx, mut rx) = rtrb::RingBuffer::<Item>::new(LOG_QUEUE);
        let (mut states, mut states_rx) = rtrb::RingBuffer::<PlantState>::new(STATE_QUEUE);
        prefault(&mut tx, &mut rx, || Item::Event(0, 0.0, Value::Null));
        prefault(&mut states, &mut states_rx, PlantState::default);
        let thread = std::thread::Builder::new()
            .name("run-log".into())
            .spawn({
                let cpus = cpus.to_vec();
                move || {
                    if !cpus.is_empty()
                        && let Err(e) = crate::rt::pin_to(&cpus)
                    {
                        tracing::debug!("run-log writer: cpus {cpus:?} refused: {e}");
                    }
                    write_all(seg, rx, states_rx)
                }
            })
            .map_err(RunLogError::Thread)?;
        Ok(RunLogWriter {
            tx,
            states,
            thread,
            block,
            dt_s,
            states_every_tick: meta.states_every_tick,
            dropped_ticks: 0,
        })
    }

    /// Logs one tick: the answers that arrived, the state if due, the inputs of the step (and
    /// whether its row was dropped). False if anything had to be dropped.
    pub fn log_tick(
        &mut self,
        state: &PlantState,
        row: crate::tick::Row,
        inbox: &Inbox,
        inputs: &StepInputs,
    ) -> bool {
        let (k, t, block) = (state.tick, state.time_s, self.block);
        let mut ok = true;
        for a in &inbox.commands {
            ok &= push(&mut self.tx, Item::Command(k, t, *a), block);
        }
        for a in &inbox.winds {
            ok &= push(&mut self.tx, Item::Wind(k, t, *a), block);
        }
        if row != crate::tick::Row::NotDue || self.states_every_tick {
            ok &= push(&mut self.states, *state, block);
        }
        let row_dropped = row == crate::tick::Row::Dropped;
        ok &= push(&mut self.tx, Item::Inputs(*inputs, t, row_dropped), block);
        if !ok {
            self.dropped_ticks += 1;
        }
        ok
    }

    /// Ticks with an item dropped so far.
    pub fn dropped_ticks(&self) -> u64 {
        self.dropped_ticks
    }

    /// Writes the events (fault records, episodes, the launcher's restarts joined with what
    /// the plant saw of them) and the end record, and closes the file.
    pub fn finish(
        mut self,
        faults: &crate::faults::FaultLog,
        episodes: &crate::episodes::Episodes,
        restarts: &[crate::episodes::RestartEvent],
        mut end: RunEnd,
    ) -> Result<(), RunLogError> {
        self.block = true;
        let dt = self.dt_s;
        let mut events = Vec::new();
        if let Ok(Value::Array(records)) = serde_json::to_value(faults) {
            for r in records {
                let tick = r.get("first_tick").and_then(Value::as_u64).unwrap_or(0);
                events.push((tick, json!({"kind": "fault", "tick": tick, "detail": r})));
            }
        }
        if let Ok(Value::Object(m)) = serde_json::to_value(episodes) {
            for (kind, list) in m {
                let Value::Array(list) = list else { continue };
                for e in list {
                    let tick = ["detected_tick", "tick", "at_tick"]
                        .iter()
                        .find_map(|k| e.get(*k).and_then(Value::as_u64))
                        .unwrap_or(0);
                    let kind = kind.trim_end_matches('s').to_string();
                    events.push((tick, json!({"kind": kind, "tick": tick, "detail": e})));
                }
            }
        }
        for r in restarts {
            let tick = r.detected_tick.or(r.handover_tick).unwrap_or(0);
            let detail = serde_json::to_value(r).unwrap_or_default();
            events.push((
                tick,
                json!({"kind": "restart", "tick": tick, "detail": detail}),
            ));
        }
        for (tick, v) in events {
            push(&mut self.tx, Item::Event(tick, tick as f64 * dt, v), true);
        }
        end.log_dropped_ticks = self.dropped_ticks;
        let t = end.time_s;
        let v = serde_json::to_value(&end).unwrap_or_default();
        push(&mut self.tx, Item::Event(u64::MAX, t, v), true);
        drop(self.tx);
        drop(self.states);
        match self.thread.join() {
            Ok(r) => r,
            Err(_) => Err(RunLogError::Panicked),
        }
    }
}

/// A recorder that also keeps the run log: rows to `rows`, every tick to `log` (if any).
#[derive(Debug)]
pub struct Logged<R> {
    /// The row recorder.
    pub rows: R,
    /// The run log (`None`: the scenario turned it off).
    pub log: Option<RunLogWriter>,
}

impl<R: crate::tick::Record> crate::tick::Record for Logged<R> {
    fn record(&mut self, state: &PlantState) -> bool {
        self.rows.record(state)
    }

    fn logs(&self) -> bool {
        self.log.is_some()
    }

    fn log_tick(
        &mut self,
        state: &PlantState,
        row: crate::tick::Row,
        inbox: &Inbox,
        inputs: &StepInputs,
    ) -> bool {
        self.log
            .as_mut()
            .is_none_or(|l| l.log_tick(state, row, inbox, inputs))
    }
}

/// A wind sample as the log kept it: its arrival tick and the sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoggedWind {
    /// The tick it arrived at.
    pub arrival_tick: u64,
    /// The sample.
    pub sample: WindSample,
}

/// A run log read back.
#[derive(Debug, Clone)]
pub struct RunLog {
    /// How the run was run.
    pub meta: RunMeta,
    /// The per-tick inputs, tick 0 onwards without a gap.
    pub inputs: Vec<StepInputs>,
    /// The ticks whose CSV row the run's recorder dropped (in order).
    pub dropped_rows: Vec<u64>,
    /// The wind samples as they arrived.
    pub winds: Vec<LoggedWind>,
    /// The end record, if the log has one (a log cut short has none).
    pub end: Option<RunEnd>,
    /// Why the log ends early, if it does (cut short, a tick's inputs missing).
    pub cut_short: Option<String>,
    /// Messages per topic, over every file.
    pub counts: BTreeMap<String, u64>,
    /// The `/events` records: `{"kind", "tick", "detail"}`, kinds `fault`, `outage`,
    /// `handover`, `stall`, `restart` (the launcher's, joined with what the plant saw).
    pub events: Vec<Value>,
    /// The files read: `run.mcap` and its later segments ([`segment_path`]).
    pub files: Vec<PathBuf>,
}

/// The head of one file: its magic, profile and metadata records.
fn read_head(
    p: &Path,
    bytes: &[u8],
) -> Result<BTreeMap<String, BTreeMap<String, String>>, RunLogError> {
    let corrupt = |problem: String| RunLogError::corrupt(p, problem);
    if bytes.len() < mcap::MAGIC.len() || bytes[..mcap::MAGIC.len()] != *mcap::MAGIC {
        return Err(corrupt("no MCAP magic at the start".into()));
    }
    let opts = enumset::EnumSet::only(mcap::read::Options::IgnoreEndMagic);
    let mut profile = None;
    let mut meta = BTreeMap::<String, BTreeMap<String, String>>::new();
    for r in mcap::read::LinearReader::new_with_options(bytes, opts)
        .map_err(|e| corrupt(e.to_string()))?
    {
        match r {
            Ok(mcap::records::Record::Header(h)) => profile = Some(h.profile),
            Ok(mcap::records::Record::Metadata(m)) => {
                meta.insert(m.name, m.metadata);
            }
            Ok(mcap::records::Record::Chunk { .. }) => break,
            Ok(_) => {}
            Err(mcap::McapError::UnexpectedEof) => break,
            Err(e) => return Err(corrupt(e.to_string())),
        }
    }
    let profile = profile.ok_or_else(|| corrupt("no header record".into()))?;
    if profile != PROFILE {
        return Err(RunLogError::Foreign {
            path: p.to_path_buf(),
            profile,
        });
    }
    Ok(meta)
}

/// Checks every chunk of a file whole before the mcap reader decompresses it: its size
/// against what this writer writes, then decompressed into at most that much and its CRC
/// compared. The reader trusts the lengths inside a chunk while it decompresses, so a damaged
/// one would have it ask for exabytes (and abort) before any CRC is checked.
fn check_chunks(p: &Path, bytes: &[u8], ends_whole: bool) -> Result<(), RunLogError> {
    let corrupt = |problem: String| RunLogError::corrupt(p, problem);
    let opts = enumset::EnumSet::only(mcap::read::Options::IgnoreEndMagic);
    for r in mcap::read::LinearReader::new_with_options(bytes, opts)
        .map_err(|e| corrupt(e.to_string()))?
    {
        match r {
            Ok(mcap::records::Record::Chunk { header, data }) => {
                if header.uncompressed_size > MAX_CHUNK_UNCOMPRESSED
                    || header.compressed_size != data.len() as u64
                    || !matches!(header.compression.as_str(), "zstd" | "")
                {
                    return Err(corrupt(format!(
                        "a chunk's header is damaged ({} bytes compressed of {} claimed, {} uncompressed claimed, compression {:?}; this writer's chunks hold at most {MAX_CHUNK_UNCOMPRESSED})",
                        data.len(),
                        header.compressed_size,
                        header.uncompressed_size,
                        header.compression
                    )));
                }
                let raw = if header.compression.is_empty() {
                    data.to_vec()
                } else {
                    zstd::bulk::decompress(&data, header.uncompressed_size as usize)
                        .map_err(|e| corrupt(format!("a chunk does not decompress: {e}")))?
                };
                if raw.len() as u64 != header.uncompressed_size
                    || (header.uncompressed_crc != 0
                        && crc32fast::hash(&raw) != header.uncompressed_crc)
                {
                    return Err(corrupt(format!(
                        "a chunk's content is damaged ({} bytes, {} claimed; CRC {:08x}, {:08x} claimed)",
                        raw.len(),
                        header.uncompressed_size,
                        crc32fast::hash(&raw),
                        header.uncompressed_crc
                    )));
                }
            }
            Ok(_) => {}
            Err(mcap::McapError::UnexpectedEof) if !ends_whole => break,
            Err(e) => return Err(corrupt(e.to_string())),
        }
    }
    Ok(())
}

impl RunLog {
    /// Reads the log whose first file is `path` and every later segment beside it: refuses a
    /// file that is not MCAP, is damaged, is another program's, another layout version's or
    /// another run's; a log cut short is read to its last complete tick.
    pub fn read(path: &Path) -> Result<Self, RunLogError> {
        let read = |p: &Path| {
            std::fs::read(p).map_err(|source| RunLogError::Io {
                path: p.to_path_buf(),
                source,
            })
        };
        let bytes = read(path)?;
        let head = read_head(path, &bytes)?;
        let meta = parse_meta(path, &head)?;
        let first = head.get("rollout").and_then(|m| m.get("segment"));
        if first.is_some_and(|n| n != "0") {
            return Err(RunLogError::Incomplete {
                path: path.to_path_buf(),
                problem: format!(
                    "this is segment {} of a run log; read its first file, {}",
                    first.map_or("?", |s| s.as_str()),
                    segment_path(&path.with_file_name("run.mcap"), 0).display()
                ),
            });
        }
        let mut log = RunLog {
            meta,
            inputs: Vec::new(),
            dropped_rows: Vec::new(),
            winds: Vec::new(),
            end: None,
            cut_short: None,
            counts: BTreeMap::new(),
            events: Vec::new(),
            files: vec![path.to_path_buf()],
        };
        let mut whole = log.read_messages(path, &bytes)?;
        for n in 1.. {
            let p = segment_path(path, n);
            if !p.exists() {
                // Files numbered past a missing one: the log has a hole.
                let mut later = later_segments(path);
                if later.len() >= n as usize {
                    later.sort();
                    return Err(RunLogError::Incomplete {
                        path: p,
                        problem: format!(
                            "segment {n} of the run log is missing, but {} later files are there ({})",
                            later.len() + 1 - n as usize,
                            later
                                .iter()
                                .filter(|l| !log.files.contains(l))
                                .map(|l| l.display().to_string())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    });
                }
                break;
            }
            let corrupt = |problem: String| RunLogError::corrupt(&p, problem);
            if !whole {
                return Err(corrupt(format!(
                    "{} is cut short but this later segment follows it",
                    segment_path(path, n - 1).display()
                )));
            }
            let bytes = read(&p)?;
            let head = read_head(&p, &bytes)?;
            let r = head.get("rollout");
            let field = |k: &str| r.and_then(|m| m.get(k)).cloned().unwrap_or_default();
            if field("run_nonce") != log.meta.run_nonce {
                return Err(corrupt(format!(
                    "a segment of another run (run `{}`, the first file's is `{}`)",
                    field("run_nonce"),
                    log.meta.run_nonce
                )));
            }
            if field("segment") != n.to_string() {
                return Err(corrupt(format!(
                    "segment {n} expected here, the file says `{}`",
                    field("segment")
                )));
            }
            whole = log.read_messages(&p, &bytes)?;
            log.files.push(p);
        }
        // The inputs must run from tick 0 without a gap; a gap (dropped in real time) ends
        // what can be replayed exactly.
        if let Some(gap) = log
            .inputs
            .iter()
            .enumerate()
            .position(|(i, x)| x.tick != i as u64)
        {
            let tick = log.inputs[gap].tick;
            log.cut_short = Some(format!(
                "the inputs of tick {gap} are missing (the next logged is tick {tick}; dropped in real time)"
            ));
            log.inputs.truncate(gap);
        }
        if log.end.is_none() && log.cut_short.is_none() {
            log.cut_short =
                Some("the log has no end record (the plant stopped before closing it)".into());
        }
        Ok(log)
    }

    /// Reads the messages of one file into the log; whether the file ends whole (a file
    /// cut short ends in the middle of a record, and is read to its last whole message).
    fn read_messages(&mut self, p: &Path, bytes: &[u8]) -> Result<bool, RunLogError> {
        let corrupt = |problem: String| RunLogError::corrupt(p, problem);
        let ends_whole = bytes.ends_with(mcap::MAGIC);
        check_chunks(p, bytes, ends_whole)?;
        let opts = mcap::read::Options::IgnoreEndMagic | mcap::read::Options::ValidateChunkCrcs;
        let stream = mcap::MessageStream::new_with_options(bytes, opts)
            .map_err(|e| corrupt(e.to_string()))?;
        for m in stream {
            let m = match m {
                Ok(m) => m,
                Err(mcap::McapError::UnexpectedEof) if !ends_whole => {
                    self.cut_short = Some(format!(
                        "{} ends in the middle of a record",
                        p.file_name().unwrap_or_default().to_string_lossy()
                    ));
                    break;
                }
                Err(e) => return Err(corrupt(e.to_string())),
            };
            let topic = m.channel.topic.as_str();
            *self.counts.entry(topic.to_string()).or_insert(0) += 1;
            let bad = |e: serde_json::Error| corrupt(format!("a {topic} message: {e}"));
            match topic {
                TOPIC_INPUTS => {
                    let i: InputsMsg = serde_json::from_slice(&m.data).map_err(bad)?;
                    if i.row_dropped {
                        self.dropped_rows.push(i.tick);
                    }
                    self.inputs.push(i.inputs());
                }
                TOPIC_WIND => {
                    let w: WindMsg = serde_json::from_slice(&m.data).map_err(bad)?;
                    self.winds.push(LoggedWind {
                        arrival_tick: w.arrival_tick,
                        sample: w.sample(),
                    });
                }
                TOPIC_END => self.end = Some(serde_json::from_slice(&m.data).map_err(bad)?),
                TOPIC_EVENTS => self
                    .events
                    .push(serde_json::from_slice(&m.data).map_err(bad)?),
                _ => {}
            }
        }
        Ok(ends_whole)
    }
}

fn parse_meta(
    p: &Path,
    meta: &BTreeMap<String, BTreeMap<String, String>>,
) -> Result<RunMeta, RunLogError> {
    let missing = |what: &str| RunLogError::Incomplete {
        path: p.to_path_buf(),
        problem: format!("the run log has no {what} metadata"),
    };
    let rollout = meta.get("rollout").ok_or_else(|| missing("`rollout`"))?;
    let get = |m: &BTreeMap<String, String>, k: &str, of: &str| {
        m.get(k)
            .cloned()
            .ok_or_else(|| missing(&format!("`{of}.{k}`")))
    };
    let version = get(rollout, "format_version", "rollout")?;
    let crate_version = rollout.get("crate_version").cloned().unwrap_or_default();
    if version != FORMAT_VERSION.to_string() {
        return Err(RunLogError::Version {
            path: p.to_path_buf(),
            found: version,
            crate_version,
        });
    }
    let bad = |what: &str, e: String| RunLogError::Incomplete {
        path: p.to_path_buf(),
        problem: format!("metadata `{what}`: {e}"),
    };
    let file = |name: &str| -> Result<(PathBuf, String), RunLogError> {
        let m = meta
            .get(name)
            .ok_or_else(|| missing(&format!("`{name}`")))?;
        Ok((PathBuf::from(get(m, "path", name)?), get(m, "text", name)?))
    };
    let overrides: Vec<String> = serde_json::from_str(&get(rollout, "overrides", "rollout")?)
        .map_err(|e| bad("rollout.overrides", e.to_string()))?;
    let stale_ticks = get(rollout, "stale_ticks", "rollout")?
        .parse()
        .map_err(|e: std::num::ParseIntError| bad("rollout.stale_ticks", e.to_string()))?;
    let fallback = get(rollout, "fallback", "rollout")?;
    if fallback_of(&fallback).is_none() {
        return Err(bad(
            "rollout.fallback",
            format!("unknown fallback `{fallback}`"),
        ));
    }
    let realtime = meta
        .get("realtime")
        .and_then(|m| m.get("json"))
        .and_then(|t| serde_json::from_str(t).ok())
        .unwrap_or(Value::Null);
    Ok(RunMeta {
        mode: get(rollout, "mode", "rollout")?,
        overrides,
        scenario: file("scenario")?,
        aircraft: file("aircraft")?,
        pilot: file("pilot")?,
        stale_ticks,
        fallback,
        realtime,
        crate_version,
        states_every_tick: rollout.get("states").is_some_and(|s| s == "ticks"),
        segment_ticks: get(rollout, "segment_ticks", "rollout")?
            .parse()
            .map_err(|e: std::num::ParseIntError| bad("rollout.segment_ticks", e.to_string()))?,
        run_nonce: get(rollout, "run_nonce", "rollout")?,
    })
}
