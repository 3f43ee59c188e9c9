//! iceoryx2 peers of the plant process: the pilot and the gust as other processes. In lockstep
//! the plant waits (sleeping on the services' events) for the answers that echo the tick, and
//! a peer silent past the timeout is an error naming it; in real time it takes whatever has
//! arrived and never waits. A watcher thread looks for the pilot's node off the tick path.
//! [`NodeProcesses`] names the run's live processes for the plant's window reports.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use bridge::clock::now_ns;
use bridge::iceoryx2::prelude::{Node, ipc};
use bridge::messages::PlantState;
use bridge::{CommandReceiver, Role, RunNamespace, StateSender, WindReceiver};
use runtime::Mode;
use runtime::error::RuntimeError;
use runtime::runlog::LoggedWind;
use runtime::tick::{Inbox, Peers};
use runtime::tick_stats::RunProcesses;

use crate::error::IpcError;

/// How often the watcher looks for the pilot's node (a killed process is silent to a publisher).
pub const DEAD_NODE_SCAN: Duration = Duration::from_millis(250);

/// Lockstep looks for a stop request every this many ticks (it costs a system call).
const LOCKSTEP_SIGNAL_CHECK_TICKS: u64 = 256;

/// The plant's side of the run's services.
#[derive(Debug)]
pub struct IpcPeers {
    node: Node<ipc::Service>,
    ns: RunNamespace,
    states: StateSender,
    commands: CommandReceiver,
    winds: WindReceiver,
    mode: Mode,
    timeout: Duration,
    watch: Option<PilotWatch>,
    held: Inbox,
    recorded_winds: Option<RecordedWinds>,
}

/// Wind samples from a run log, each delivered at its arrival tick in place of a gust process
/// (a closed-loop replay with a pilot program).
#[derive(Debug)]
struct RecordedWinds {
    winds: Vec<LoggedWind>,
    next: usize,
}

impl RecordedWinds {
    /// Puts the samples that arrived at tick `k` into `inbox`.
    fn deliver(&mut self, k: u64, inbox: &mut Inbox) {
        while let Some(w) = self.winds.get(self.next).filter(|w| w.arrival_tick <= k) {
            if w.arrival_tick == k {
                inbox.push_wind(w.sample, 0);
            }
            self.next += 1;
        }
    }
}

impl IpcPeers {
    /// Opens the plant's ports on `node` in `mode`; `timeout` is how long a lockstep peer may
    /// stay silent.
    pub fn open(
        node: Node<ipc::Service>,
        ns: RunNamespace,
        mode: Mode,
        timeout: Duration,
    ) -> Result<Self, IpcError> {
        Ok(IpcPeers {
            states: StateSender::open(&node, &ns, mode.delivery())?,
            // In real time the plant never waits for an answer: no listeners, so a pilot's or
            // a gust's notify sends nothing and the tick reads no datagrams.
            commands: CommandReceiver::open_with(&node, &ns, mode.wake())?,
            winds: WindReceiver::open_with(&node, &ns, mode.wake())?,
            node,
            ns,
            mode,
            timeout,
            watch: None,
            held: Inbox::new(),
            recorded_winds: None,
        })
    }

    /// Takes the wind from `winds` (a run log's samples, each at its arrival tick) instead of
    /// a gust process: none is waited for or expected.
    pub fn with_recorded_winds(mut self, winds: Vec<LoggedWind>) -> Self {
        self.recorded_winds = Some(RecordedWinds { winds, next: 0 });
        self
    }

    /// Waits (sleeping, not spinning) until a pilot and a gust are connected; then, in real
    /// time, starts watching the pilot's node.
    pub fn wait_for_peers(&mut self, limit: Duration) -> Result<(), IpcError> {
        let t0 = Instant::now();
        loop {
            let recorded = self.recorded_winds.is_some();
            let pilot = self.commands.publisher_count() >= 1;
            let gust = recorded || self.winds.publisher_count() >= 1;
            let subscribers = if recorded { 1 } else { 2 };
            if pilot && gust && self.states.subscriber_count() >= subscribers {
                self.states.update_connections()?;
                if self.mode == Mode::Realtime {
                    self.watch = Some(PilotWatch::start(self.ns.clone())?);
                }
                return Ok(());
            }
            if bridge::termination_requested(&self.node) {
                return Err(IpcError::StoppedBeforeStart {
                    signal: bridge::termination_signal(),
                    waited_ms: t0.elapsed().as_millis(),
                });
            }
            if t0.elapsed() > limit {
                let missing: Vec<&str> = [(!pilot).then_some("pilot"), (!gust).then_some("gust")]
                    .into_iter()
                    .flatten()
                    .collect();
                return Err(IpcError::PeersMissing {
                    missing: if missing.is_empty() {
                        "a state subscriber".to_string()
                    } else {
                        missing.join(" and ")
                    },
                    waited_ms: limit.as_millis(),
                });
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// Sends a last state marked finished, so the peers stop (whatever ended the run).
    pub fn send_finished(&self, mut last: PlantState) -> Result<(), IpcError> {
        last.flags |= bridge::messages::state_flags::FINISHED;
        last.publish_ns = now_ns();
        self.states.send(&last)?;
        Ok(())
    }

    /// The run's namespace.
    pub fn namespace(&self) -> &RunNamespace {
        &self.ns
    }

    /// Takes every command and wind sample that has arrived, without waiting.
    fn take_arrived(&self, inbox: &mut Inbox) -> Result<(), IpcError> {
        while let Some(c) = self.commands.try_recv()? {
            inbox.push_command(c, now_ns());
        }
        while let Some(w) = self.winds.try_recv()? {
            inbox.push_wind(w, now_ns());
        }
        Ok(())
    }

    /// Real time: takes what has arrived, without waiting. An answer to tick `k` itself (the
    /// peers answer while the plant steps, but a fast one may beat it) is held for `k + 1`, so
    /// the transport delay is one tick whatever the race.
    fn take_previous_answers(&mut self, k: u64, inbox: &mut Inbox) -> Result<(), IpcError> {
        inbox.commands.append(&mut self.held.commands);
        inbox.winds.append(&mut self.held.winds);
        self.take_arrived(inbox)?;
        self.commands.drain_events()?;
        self.winds.drain_events()?;
        hold_current(&mut inbox.commands, &mut self.held.commands, |c| {
            c.msg.tick >= k
        });
        hold_current(&mut inbox.winds, &mut self.held.winds, |w| w.msg.tick >= k);
        Ok(())
    }

    /// Lockstep: takes answers until both the command and the wind sample for `k` are in (the
    /// command only, with recorded winds).
    fn wait_for_answers(&mut self, k: u64, inbox: &mut Inbox) -> Result<(), IpcError> {
        let t_wait = Instant::now();
        if let Some(r) = &mut self.recorded_winds {
            r.deliver(k, inbox);
        }
        let recorded = self.recorded_winds.is_some();
        loop {
            self.take_arrived(inbox)?;
            let cmd = inbox.commands.iter().any(|c| c.msg.tick == k);
            let wind = recorded || inbox.winds.iter().any(|w| w.msg.tick == k);
            if cmd && wind {
                return Ok(());
            }
            let left = self.timeout.saturating_sub(t_wait.elapsed());
            if left.is_zero() {
                let (role, r) = if cmd {
                    ("gust", Role::Gust)
                } else {
                    ("pilot", Role::Pilot)
                };
                return Err(IpcError::PeerSilent {
                    role,
                    tick: k,
                    waited_ms: self.timeout.as_millis(),
                    alive: bridge::peer_alive(&self.ns, r).unwrap_or(false),
                });
            }
            if cmd {
                self.winds.wait_events(left)?;
            } else {
                self.commands.wait_events(left)?;
            }
        }
    }
}

impl Peers for IpcPeers {
    fn publish(&mut self, state: &mut PlantState) -> Result<(), RuntimeError> {
        state.publish_ns = now_ns();
        self.states.send(state).map_err(IpcError::from)?;
        Ok(())
    }

    fn receive(&mut self, k: u64, inbox: &mut Inbox) -> Result<(), RuntimeError> {
        let r = match self.mode {
            Mode::Lockstep => self.wait_for_answers(k, inbox),
            Mode::Realtime => self.take_previous_answers(k, inbox),
        };
        Ok(r?)
    }

    fn stop_requested(&mut self, k: u64) -> bool {
        let due = match self.mode {
            Mode::Lockstep => k.is_multiple_of(LOCKSTEP_SIGNAL_CHECK_TICKS),
            Mode::Realtime => true,
        };
        due && bridge::termination_requested(&self.node)
    }

    fn pilot_alive(&self) -> Option<bool> {
        self.watch.as_ref().map(PilotWatch::alive)
    }
}

/// Moves the messages of `from` that satisfy `current` to `held`, keeping the order of both.
fn hold_current<T: Copy>(from: &mut Vec<T>, held: &mut Vec<T>, current: impl Fn(&T) -> bool) {
    held.extend(from.iter().filter(|m| current(m)).copied());
    from.retain(|m| !current(m));
}

/// A thread that looks for the pilot's node every [`DEAD_NODE_SCAN`].
#[derive(Debug)]
struct PilotWatch {
    alive: Arc<AtomicBool>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl PilotWatch {
    fn start(ns: RunNamespace) -> Result<Self, IpcError> {
        let alive = Arc::new(AtomicBool::new(true));
        let stop = Arc::new(AtomicBool::new(false));
        let (a, s) = (alive.clone(), stop.clone());
        let thread = std::thread::Builder::new()
            .name("pilot-watch".into())
            .spawn(move || {
                while !s.load(Ordering::Relaxed) {
                    // A failed look is no evidence of death.
                    let seen = bridge::peer_alive(&ns, Role::Pilot).unwrap_or(true);
                    a.store(seen, Ordering::Relaxed);
                    std::thread::sleep(DEAD_NODE_SCAN);
                }
            })
            .map_err(|source| RuntimeError::Thread {
                name: "pilot-watch",
                source,
            })?;
        Ok(PilotWatch {
            alive,
            stop,
            thread: Some(thread),
        })
    }

    fn alive(&self) -> bool {
        self.alive.load(Ordering::Relaxed)
    }
}

impl Drop for PilotWatch {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The live nodes of a run's namespace: the processes whose CPU and memory the plant's window
/// reports show.
#[derive(Debug, Clone)]
pub struct NodeProcesses(pub RunNamespace);

impl RunProcesses for NodeProcesses {
    fn live(&self) -> Result<Vec<(String, i32)>, RuntimeError> {
        let nodes = bridge::list_nodes(&self.0).map_err(IpcError::from)?;
        Ok(nodes
            .into_iter()
            .filter(|n| n.alive)
            .map(|n| (n.name, n.pid))
            .collect())
    }
}
