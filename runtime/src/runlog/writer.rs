//! The writer thread: the tick pushes its items into two wait-free rings ([`RunLogWriter`]),
//! the thread turns them into JSON messages of the open segment, on time no other thread
//! wants.

use std::path::Path;

use bridge::DeliveryMode;
use bridge::messages::{PilotCommand, PlantState, WindSample};
use serde_json::{Value, json};

use super::error::RunLogError;
use super::format::{
    TOPIC_COMMAND, TOPIC_END, TOPIC_EVENTS, TOPIC_INPUTS, TOPIC_POSE, TOPIC_STATE, TOPIC_WIND,
};
use super::meta::RunMeta;
use super::schema::{InputsMsg, RunEnd, command_json, pose_json, state_json, wind_msg};
use super::segment::Segments;
use crate::arrival::{Arrived, Inbox};
use crate::sim::StepInputs;
use crate::sink::Row;

/// Items the writer thread's ring holds (about five seconds of a 1 kHz run: three a tick).
pub const LOG_QUEUE: usize = 1 << 14;

/// States the writer thread's state ring holds (40 s of rows at 100 Hz).
pub const STATE_QUEUE: usize = 1 << 12;

/// How long the writer thread sleeps when its ring is empty: 10 ms (about 30 items at 1 kHz)
/// measured a lower record-phase p99 in the tick than 2 ms (docs/replay.md), and leaves the
/// ring five seconds of room.
const POLL: std::time::Duration = std::time::Duration::from_millis(10);

/// One item for the writer thread.
#[derive(Debug, Clone)]
enum Item {
    /// The tick's inputs, its time, and whether its CSV row was dropped.
    Inputs(StepInputs, f64, bool),
    Command(u64, f64, Arrived<PilotCommand>),
    Wind(u64, f64, Arrived<WindSample>),
    Event(u64, f64, Value),
}

/// Writes `run.mcap` (and its later segments) on its own thread; see the module documentation.
#[derive(Debug)]
pub struct RunLogWriter {
    tx: rtrb::Producer<Item>,
    states: rtrb::Producer<PlantState>,
    thread: std::thread::JoinHandle<Result<(), RunLogError>>,
    delivery: DeliveryMode,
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

/// Pushes `item`: in [`DeliveryMode::RealTime`] false (the item dropped) if the ring is full;
/// in [`DeliveryMode::Lockstep`] waits (sleeping) for room instead, false only if the writer
/// thread is gone.
fn push<T>(ring: &mut rtrb::Producer<T>, mut item: T, delivery: DeliveryMode) -> bool {
    loop {
        match ring.push(item) {
            Ok(()) => return true,
            Err(rtrb::PushError::Full(back)) => {
                if delivery == DeliveryMode::RealTime || ring.is_abandoned() {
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
    /// Creates `path` (the first segment; later ones beside it,
    /// [`super::segment::segment_path`]), writes the metadata and starts the writer thread;
    /// `delivery`: [`DeliveryMode::Lockstep`] waits
    /// for room in the rings (in process, lockstep), [`DeliveryMode::RealTime`] drops an item
    /// that finds none and counts its tick (real time); `cpus`: the CPUs of the writer thread
    /// (empty: the caller's), so that a tick pinned to one CPU does not share it with the
    /// writer's JSON and compression.
    pub fn start(
        path: &Path,
        meta: &RunMeta,
        dt_s: f64,
        delivery: DeliveryMode,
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
            delivery,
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
        row: Row,
        inbox: &Inbox,
        inputs: &StepInputs,
    ) -> bool {
        let (k, t, delivery) = (state.tick, state.time_s, self.delivery);
        let mut ok = true;
        for a in &inbox.commands {
            ok &= push(&mut self.tx, Item::Command(k, t, *a), delivery);
        }
        for a in &inbox.winds {
            ok &= push(&mut self.tx, Item::Wind(k, t, *a), delivery);
        }
        if row != Row::NotDue || self.states_every_tick {
            ok &= push(&mut self.states, *state, delivery);
        }
        let row_dropped = row == Row::Dropped;
        ok &= push(
            &mut self.tx,
            Item::Inputs(*inputs, t, row_dropped),
            delivery,
        );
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
        self.delivery = DeliveryMode::Lockstep;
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
            push(
                &mut self.tx,
                Item::Event(tick, tick as f64 * dt, v),
                DeliveryMode::Lockstep,
            );
        }
        end.log_dropped_ticks = self.dropped_ticks;
        let t = end.time_s;
        let v = serde_json::to_value(&end).unwrap_or_default();
        push(
            &mut self.tx,
            Item::Event(u64::MAX, t, v),
            DeliveryMode::Lockstep,
        );
        drop(self.tx);
        drop(self.states);
        match self.thread.join() {
            Ok(r) => r,
            Err(_) => Err(RunLogError::Panicked),
        }
    }
}
