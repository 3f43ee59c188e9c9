//! The run log, `OUT/run.mcap`: everything a run needs to be stepped again bit for bit, in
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
//! The writer is a thread fed by a bounded channel ([`RunLogWriter`]): in process and in
//! lockstep the tick waits for room, in real time an item that finds no room is dropped and
//! counted. [`RunLog::read`] reads a log back for `rollout replay`.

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
/// Items the writer thread's queue holds (about four seconds of a 1 kHz run).
pub const LOG_QUEUE: usize = 1 << 14;
/// States the writer thread's state queue holds (40 s of rows at 100 Hz).
pub const STATE_QUEUE: usize = 1 << 12;

/// Fills a channel once and empties it, so that its buffer's pages are mapped before the run
/// (otherwise the first pass through the ring takes a page fault every few sends, on the
/// tick thread).
fn prefault<T>(
    tx: &crossbeam_channel::Sender<T>,
    rx: &crossbeam_channel::Receiver<T>,
    item: impl Fn() -> T,
) {
    while tx.try_send(item()).is_ok() {}
    while rx.try_recv().is_ok() {}
}

/// How long the writer thread sleeps when its queue is empty.
const POLL: std::time::Duration = std::time::Duration::from_millis(2);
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
        })
    }

    fn records(&self) -> Vec<(String, BTreeMap<String, String>)> {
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
    Inputs(StepInputs, f64),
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
}

impl InputsMsg {
    fn of(i: &StepInputs, time_s: f64) -> Self {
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

/// Writes `run.mcap` on its own thread; see the module documentation.
#[derive(Debug)]
pub struct RunLogWriter {
    tx: crossbeam_channel::Sender<Item>,
    states: crossbeam_channel::Sender<PlantState>,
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

impl RunLogWriter {
    /// Creates `path`, writes the metadata and starts the writer thread; `block`: wait for
    /// room in the queue (in process, lockstep) rather than drop (real time).
    pub fn start(path: &Path, meta: &RunMeta, dt_s: f64, block: bool) -> Result<Self, RunLogError> {
        let p = path.to_path_buf();
        let io = |source| RunLogError::Io {
            path: p.clone(),
            source,
        };
        let wr = |source| RunLogError::Write {
            path: p.clone(),
            source,
        };
        let file = std::fs::File::create(path).map_err(io)?;
        let mut w = mcap::WriteOptions::new()
            .profile(PROFILE)
            .library(format!("rollout {}", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(CHUNK_BYTES))
            .create(BufWriter::new(file))
            .map_err(wr)?;
        for (name, metadata) in meta.records() {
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
        let (tx, rx) = crossbeam_channel::bounded::<Item>(LOG_QUEUE);
        let (states, states_rx) = crossbeam_channel::bounded::<PlantState>(STATE_QUEUE);
        prefault(&tx, &rx, || Item::Event(0, 0.0, Value::Null));
        prefault(&states, &states_rx, PlantState::default);
        let thread = std::thread::Builder::new()
            .name("run-log".into())
            .spawn(move || {
                let wr = |source| RunLogError::Write {
                    path: p.clone(),
                    source,
                };
                let mut seq = BTreeMap::<u16, u32>::new();
                let mut put =
                    |w: &mut mcap::Writer<_>, topic: &str, t_ns: u64, pub_ns: u64, v: &[u8]| {
                        let channel_id = ids[topic];
                        let s = seq.entry(channel_id).or_insert(0);
                        *s = s.wrapping_add(1);
                        w.write_to_known_channel(
                            &mcap::records::MessageHeader {
                                channel_id,
                                sequence: *s,
                                log_time: t_ns,
                                publish_time: pub_ns,
                            },
                            v,
                        )
                    };
                idle_priority();
                let mut buf = Vec::with_capacity(4096);
                // Polled, not waited on: a tick's send then never has a sleeping writer to
                // wake (a futex call, microseconds, on the tick thread at every tick).
                loop {
                    for st in states_rx.try_iter() {
                        let t = ns_of(st.time_s);
                        buf.clear();
                        let _ = serde_json::to_writer(&mut buf, &state_json(&st));
                        put(&mut w, TOPIC_STATE, t, t, &buf).map_err(wr)?;
                        buf.clear();
                        let _ = serde_json::to_writer(&mut buf, &pose_json(&st, t));
                        put(&mut w, TOPIC_POSE, t, t, &buf).map_err(wr)?;
                    }
                    let item = match rx.try_recv() {
                        Ok(item) => item,
                        Err(crossbeam_channel::TryRecvError::Empty) => {
                            std::thread::sleep(POLL);
                            continue;
                        }
                        Err(crossbeam_channel::TryRecvError::Disconnected) => {
                            if states_rx.is_empty() {
                                break;
                            }
                            continue;
                        }
                    };
                    buf.clear();
                    match item {
                        Item::Inputs(i, t) => {
                            let _ = serde_json::to_writer(&mut buf, &InputsMsg::of(&i, t));
                            put(&mut w, TOPIC_INPUTS, ns_of(t), ns_of(t), &buf).map_err(wr)?;
                        }
                        Item::Command(k, t, a) => {
                            let _ = serde_json::to_writer(&mut buf, &command_json(k, &a));
                            put(&mut w, TOPIC_COMMAND, ns_of(t), a.received_ns, &buf)
                                .map_err(wr)?;
                        }
                        Item::Wind(k, t, a) => {
                            let _ = serde_json::to_writer(&mut buf, &wind_msg(k, &a));
                            put(&mut w, TOPIC_WIND, ns_of(t), a.received_ns, &buf).map_err(wr)?;
                        }
                        Item::Event(tick, t, v) => {
                            let topic = if tick == u64::MAX {
                                TOPIC_END
                            } else {
                                TOPIC_EVENTS
                            };
                            let _ = serde_json::to_writer(&mut buf, &v);
                            put(&mut w, topic, ns_of(t), ns_of(t), &buf).map_err(wr)?;
                        }
                    }
                }
                w.finish().map_err(wr)?;
                Ok(())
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

    fn send(&mut self, item: Item) -> bool {
        if self.block {
            self.tx.send(item).is_ok()
        } else {
            self.tx.try_send(item).is_ok()
        }
    }

    /// Logs one tick: the answers that arrived, the state if due, the inputs of the step.
    /// False if anything had to be dropped.
    pub fn log_tick(
        &mut self,
        state: &PlantState,
        row_due: bool,
        inbox: &Inbox,
        inputs: &StepInputs,
    ) -> bool {
        let (k, t) = (state.tick, state.time_s);
        let mut ok = true;
        for a in &inbox.commands {
            ok &= self.send(Item::Command(k, t, *a));
        }
        for a in &inbox.winds {
            ok &= self.send(Item::Wind(k, t, *a));
        }
        if row_due || self.states_every_tick {
            ok &= if self.block {
                self.states.send(*state).is_ok()
            } else {
                self.states.try_send(*state).is_ok()
            };
        }
        ok &= self.send(Item::Inputs(*inputs, t));
        if !ok {
            self.dropped_ticks += 1;
        }
        ok
    }

    /// Ticks with an item dropped so far.
    pub fn dropped_ticks(&self) -> u64 {
        self.dropped_ticks
    }

    /// Writes the events (fault records, episodes) and the end record, and closes the file.
    pub fn finish(
        mut self,
        faults: &crate::faults::FaultLog,
        episodes: &crate::episodes::Episodes,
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
        for (tick, v) in events {
            self.send(Item::Event(tick, tick as f64 * dt, v));
        }
        end.log_dropped_ticks = self.dropped_ticks;
        let t = end.time_s;
        let v = serde_json::to_value(&end).unwrap_or_default();
        self.send(Item::Event(u64::MAX, t, v));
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
        row_due: bool,
        inbox: &Inbox,
        inputs: &StepInputs,
    ) -> bool {
        self.log
            .as_mut()
            .is_none_or(|l| l.log_tick(state, row_due, inbox, inputs))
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
    /// The wind samples as they arrived.
    pub winds: Vec<LoggedWind>,
    /// The end record, if the log has one (a log cut short has none).
    pub end: Option<RunEnd>,
    /// Why the log ends early, if it does (cut short, a tick's inputs missing).
    pub cut_short: Option<String>,
    /// Messages per topic.
    pub counts: BTreeMap<String, u64>,
}

impl RunLog {
    /// Reads `path`: refuses a file that is not MCAP, is damaged, is another program's or
    /// another layout version's; a log cut short is read to its last complete tick.
    pub fn read(path: &Path) -> Result<Self, RunLogError> {
        let p = path.to_path_buf();
        let bytes = std::fs::read(path).map_err(|source| RunLogError::Io {
            path: p.clone(),
            source,
        })?;
        let corrupt = |problem: String| RunLogError::Corrupt {
            path: p.clone(),
            problem,
        };
        if bytes.len() < mcap::MAGIC.len() || bytes[..mcap::MAGIC.len()] != *mcap::MAGIC {
            return Err(corrupt("no MCAP magic at the start".into()));
        }
        let ends_whole = bytes.ends_with(mcap::MAGIC);
        let opts = enumset::EnumSet::only(mcap::read::Options::IgnoreEndMagic);
        let mut profile = None;
        let mut meta = BTreeMap::<String, BTreeMap<String, String>>::new();
        for r in mcap::read::LinearReader::new_with_options(&bytes, opts)
            .map_err(|e| corrupt(e.to_string()))?
        {
            match r {
                Ok(mcap::records::Record::Header(h)) => profile = Some(h.profile),
                Ok(mcap::records::Record::Metadata(m)) => {
                    meta.insert(m.name, m.metadata);
                }
                Ok(mcap::records::Record::Chunk { .. }) => break,
                Ok(_) => {}
                Err(e) => return Err(corrupt(e.to_string())),
            }
        }
        let profile = profile.ok_or_else(|| corrupt("no header record".into()))?;
        if profile != PROFILE {
            return Err(RunLogError::Foreign { path: p, profile });
        }
        let meta = parse_meta(&p, &meta)?;
        let mut log = RunLog {
            meta,
            inputs: Vec::new(),
            winds: Vec::new(),
            end: None,
            cut_short: None,
            counts: BTreeMap::new(),
        };
        // Every chunk checked whole before the mcap reader decompresses it: its size against
        // what this writer writes, then decompressed into at most that much and its CRC
        // compared. The reader trusts the lengths inside a chunk while it decompresses, so a
        // damaged one would have it ask for exabytes (and abort) before any CRC is checked.
        for r in mcap::read::LinearReader::new_with_options(&bytes, opts)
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
        let opts = opts | mcap::read::Options::ValidateChunkCrcs;
        let stream = mcap::MessageStream::new_with_options(&bytes, opts)
            .map_err(|e| corrupt(e.to_string()))?;
        for m in stream {
            let m = match m {
                Ok(m) => m,
                Err(mcap::McapError::UnexpectedEof) if !ends_whole => {
                    log.cut_short = Some("the file ends in the middle of a record".into());
                    break;
                }
                Err(e) => return Err(corrupt(e.to_string())),
            };
            let topic = m.channel.topic.as_str();
            *log.counts.entry(topic.to_string()).or_insert(0) += 1;
            let bad = |e: serde_json::Error| corrupt(format!("a {topic} message: {e}"));
            match topic {
                TOPIC_INPUTS => {
                    let i: InputsMsg = serde_json::from_slice(&m.data).map_err(bad)?;
                    log.inputs.push(i.inputs());
                }
                TOPIC_WIND => {
                    let w: WindMsg = serde_json::from_slice(&m.data).map_err(bad)?;
                    log.winds.push(LoggedWind {
                        arrival_tick: w.arrival_tick,
                        sample: w.sample(),
                    });
                }
                TOPIC_END => log.end = Some(serde_json::from_slice(&m.data).map_err(bad)?),
                _ => {}
            }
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
    })
}
