//! The bridge on the plant's host: `PlantState` from the local iceoryx2 to Zenoh; the remote
//! peers' `PilotCommand` / `WindSample` from Zenoh to the local iceoryx2, published under a
//! proxy node named as the peer (`rollout-<run_id>-pilot`), exactly as a local peer would
//! publish them. The plant itself is not touched: its tick stays shared memory only.
//!
//! What the plant sees of the remote peer: a command publisher and its node, which exist
//! while the remote pilot does. The remote side's liveliness tokens tell three things apart:
//! * the link cut (the remote bridge's token goes, with the peer's): reported as a cut; the
//!   proxy node stays (the pilot may well be alive), the plant's staleness engages its
//!   fallback, and the first fresh command after the link returns recovers it;
//! * the remote pilot dead (its token goes, its bridge's stays): the proxy node is removed,
//!   so the plant's dead-pilot watch sees the pilot's node gone, as for a local pilot; a
//!   restarted remote pilot brings it back and the plant sees a handover (a new `pilot_pid`);
//! * a slow link (both tokens stay, answers arrive late): counted and reported as slow.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use bridge::iceoryx2::prelude::{Node, ipc};
use bridge::messages::{PilotCommand, WindSample, state_flags};
use bridge::{Channel, DeliveryMode, Role, RunNamespace, Sender, StateReceiver};
use crossbeam_channel::{Receiver as ChanRx, RecvTimeoutError, Sender as ChanTx};
use zenoh::Wait;
use zenoh::qos::{CongestionControl, Priority};
use zenoh::sample::SampleKind;

use crate::RemoteError;
use crate::codec::{self, Ticked};
use crate::hello::{Hello, HelloReply};
use crate::keys::{self, Alive};
use crate::link::LinkOptions;
use crate::report::{BridgeReport, Counters, EventLog, LagTicks};

/// How long after a peer's token goes its bridge's token must stay for the peer to count as
/// dead rather than cut off (both go at once on a cut, in either order).
pub const DEATH_GRACE: Duration = Duration::from_millis(150);
/// How long the bridge stays after the run's last state, so that Zenoh delivers it.
pub const LINGER: Duration = Duration::from_millis(300);

/// What the plant-side bridge is given.
#[derive(Debug, Clone)]
pub struct PlantSideArgs {
    /// The run.
    pub ns: RunNamespace,
    /// This side's hello.
    pub hello: Hello,
    /// Delivery of the local publications.
    pub mode: DeliveryMode,
    /// The roles that come from the network.
    pub remote: Vec<Role>,
    /// The link.
    pub link: LinkOptions,
    /// An answer more than this many ticks behind the newest state carried is late.
    pub slow_ticks: u64,
    /// Where to write `zenoh_plant.json`.
    pub out: Option<PathBuf>,
    /// Written once every remote peer is up (its proxy node and publisher exist): the
    /// launcher starts the plant and the local peers then, so none of them waits for a host
    /// that is not there yet.
    pub ready_file: Option<PathBuf>,
}

/// What a peer thread is told.
enum Inbound<T> {
    Msg(T),
    Up,
    Down,
}

/// Creates the node `rollout-<run_id>-<suffix>` (refusing a second live one).
pub(crate) fn named_node(
    ns: &RunNamespace,
    suffix: &str,
) -> Result<Node<ipc::Service>, RemoteError> {
    let name = format!("{}-{}-{suffix}", bridge::PROJECT_PREFIX, ns.run_id());
    Ok(bridge::create_named_node(name)?)
}

/// A random session token (getrandom(2)).
fn random_token() -> u64 {
    let mut b = [0u8; 8];
    // SAFETY: getrandom writes at most b.len() bytes into b.
    let n = unsafe { libc::getrandom(b.as_mut_ptr().cast(), b.len(), 0) };
    let t = u64::from_le_bytes(b);
    if n == 8 && t != 0 {
        t
    } else {
        // No entropy source: the time and pid still differ between bridges.
        bridge::clock::now_ns() ^ (u64::from(std::process::id()) << 32) | 1
    }
}

/// Runs the plant side to the end of the run (the plant's last state carried) or a stop
/// request; returns its report (also written to `out`).
pub fn run(args: &PlantSideArgs) -> Result<BridgeReport, RemoteError> {
    let security = args.link.security()?;
    let config = args.link.zenoh_config()?;
    let session = zenoh::open(config).wait().map_err(RemoteError::zenoh)?;
    tracing::info!(endpoint = %args.link.endpoint, ?security, "listening for the remote side");
    let counters = Arc::new(Counters::default());
    let events = Arc::new(EventLog::default());
    let token = random_token();
    let ns = &args.ns;

    // The hello: answered for any run id, so a remote side of another run is told so.
    let hello_answer = {
        let (ours, counters, events) = (args.hello.clone(), counters.clone(), events.clone());
        session
            .declare_queryable(keys::HELLO_ANY_RUN)
            .callback(move |query| {
                let theirs: Option<Hello> = query
                    .payload()
                    .and_then(|p| serde_json::from_slice(&p.to_bytes()).ok());
                let differences = match &theirs {
                    Some(h) => ours.differences(h),
                    None => vec!["the hello is not a rollout-zenoh hello".to_string()],
                };
                let accepted = differences.is_empty();
                if accepted {
                    Counters::bump(&counters.hellos_accepted);
                    events.note("hello_accepted", "the remote side's hello matches".into());
                } else {
                    Counters::bump(&counters.hellos_refused);
                    events.note("hello_refused", differences.join("; "));
                }
                let reply = HelloReply {
                    accepted,
                    differences,
                    token: if accepted { token } else { 0 },
                    plant: ours.clone(),
                };
                let body = serde_json::to_vec(&reply).unwrap_or_default();
                if let Err(e) = query.reply(query.key_expr().clone(), body).wait() {
                    tracing::warn!("cannot answer a hello: {e}");
                }
            })
            .wait()
            .map_err(RemoteError::zenoh)?
    };
    let bridge_token = session
        .liveliness()
        .declare_token(keys::alive_bridge(ns, "plant"))
        .wait()
        .map_err(RemoteError::zenoh)?;

    let stop = Arc::new(AtomicBool::new(false));
    let last_state = Arc::new(AtomicU64::new(0));
    let lag = Arc::new(Mutex::new(
        hdrhistogram::Histogram::<u64>::new_with_bounds(1, 60_000_000_000, 3)
            .expect("valid bounds"),
    ));
    let up = Arc::new(AtomicUsize::new(0));
    let mut to_peer: HashMap<Role, ChanTx<Inbound<PeerMsg>>> = HashMap::new();
    let mut threads = Vec::new();
    let mut subscribers = Vec::new();
    for &role in &args.remote {
        let channel = keys::channel_of(role).ok_or(RemoteError::Option {
            option: "--remote",
            why: format!(
                "{} is not a role that can be remote (pilot, gust)",
                role.as_str()
            ),
        })?;
        let (tx, rx) = crossbeam_channel::unbounded::<Inbound<PeerMsg>>();
        let sub_tx = tx.clone();
        let c = counters.clone();
        let sub = session
            .declare_subscriber(keys::data(ns, channel))
            .callback(move |sample| {
                let ok = sample
                    .attachment()
                    .map(|a| a.to_bytes().as_ref() == token.to_le_bytes())
                    .unwrap_or(false);
                if !ok {
                    Counters::bump(&c.unauthenticated);
                    return;
                }
                let bytes = sample.payload().to_bytes();
                let msg = match channel {
                    Channel::Command => {
                        codec::from_bytes::<PilotCommand>(&bytes).map(PeerMsg::Command)
                    }
                    _ => codec::from_bytes::<WindSample>(&bytes).map(PeerMsg::Wind),
                };
                match msg {
                    Some(m) => {
                        let _ = sub_tx.send(Inbound::Msg(m));
                    }
                    None => Counters::bump(&c.malformed),
                }
            })
            .wait()
            .map_err(RemoteError::zenoh)?;
        subscribers.push(sub);
        to_peer.insert(role, tx);
        let ctx = PeerCtx {
            ns: ns.clone(),
            role,
            mode: args.mode,
            stop: stop.clone(),
            counters: counters.clone(),
            events: events.clone(),
            last_state: last_state.clone(),
            lag: lag.clone(),
            slow_ticks: args.slow_ticks,
            up: up.clone(),
        };
        threads.push(
            std::thread::Builder::new()
                .name(format!("carry-{}", role.as_str()))
                .spawn(move || carry_in(ctx, rx))
                .map_err(|_| RemoteError::Thread("carry-in"))?,
        );
    }

    let (live_tx, live_rx) = crossbeam_channel::unbounded::<(SampleKind, String)>();
    let liveliness = session
        .liveliness()
        .declare_subscriber(keys::alive_all(ns))
        .history(true)
        .callback(move |s| {
            let _ = live_tx.send((s.kind(), s.key_expr().as_str().to_string()));
        })
        .wait()
        .map_err(RemoteError::zenoh)?;

    let result = carry_states(
        args,
        &session,
        &last_state,
        &counters,
        &events,
        &live_rx,
        &to_peer,
        &up,
    );
    stop.store(true, Ordering::Relaxed);
    drop(to_peer);
    for t in threads {
        match t.join() {
            Ok(Err(e)) => tracing::error!("carrying from the remote side: {e}"),
            Err(_) => tracing::error!("a carrying thread panicked"),
            Ok(Ok(())) => {}
        }
    }
    drop((liveliness, subscribers, bridge_token, hello_answer));
    let _ = session.close().wait();
    let lag = lag.lock().map(|h| LagTicks::of(&h)).unwrap_or_default();
    let report = BridgeReport::new(
        "plant",
        ns.run_id(),
        &args.link.endpoint.to_string(),
        security,
        &counters,
        &events,
        lag,
    );
    if let Some(dir) = &args.out {
        report.write(dir)?;
    }
    result.map(|()| report)
}

/// An answer from the remote side.
enum PeerMsg {
    Command(PilotCommand),
    Wind(WindSample),
}

/// What a peer thread shares.
struct PeerCtx {
    ns: RunNamespace,
    role: Role,
    mode: DeliveryMode,
    stop: Arc<AtomicBool>,
    counters: Arc<Counters>,
    events: Arc<EventLog>,
    last_state: Arc<AtomicU64>,
    lag: Arc<Mutex<hdrhistogram::Histogram<u64>>>,
    slow_ticks: u64,
    up: Arc<AtomicUsize>,
}

/// The proxy of a remote peer: its node, named as the peer's, its publisher, and a state
/// subscriber as the peer has (the plant counts its peers' subscribers before it starts); the
/// states it gets are dropped, the bridge's own subscriber carries them.
struct Proxy<T: Ticked> {
    sender: Sender<T>,
    states: StateReceiver,
    _node: Node<ipc::Service>,
}

impl<T: Ticked> Proxy<T> {
    fn open(ctx: &PeerCtx) -> Result<Self, RemoteError> {
        let node = bridge::create_node(&ctx.ns, ctx.role)?;
        let sender = Sender::<T>::open(&node, &ctx.ns, ctx.mode)?;
        let states = StateReceiver::open(&node, &ctx.ns)?;
        tracing::info!("proxy node of the remote {} up", ctx.role.as_str());
        Ok(Proxy {
            sender,
            states,
            _node: node,
        })
    }

    /// Drops what the proxy's state subscriber holds (in lockstep a full buffer would stop the
    /// plant).
    fn drain(&self) -> Result<(), RemoteError> {
        while self.states.try_recv()?.is_some() {}
        self.states.drain_events()?;
        Ok(())
    }
}

/// Publishes one remote peer's answers locally, under its proxy node, while it lives.
fn carry_in(ctx: PeerCtx, rx: ChanRx<Inbound<PeerMsg>>) -> Result<(), RemoteError> {
    let mut commands: Option<Proxy<PilotCommand>> = None;
    let mut winds: Option<Proxy<WindSample>> = None;
    let mut late_noted = 0u64;
    let mut counted_up = false;
    loop {
        if !counted_up && (commands.is_some() || winds.is_some()) {
            counted_up = true;
            ctx.up.fetch_add(1, Ordering::Relaxed);
        }
        if let Some(p) = &commands {
            p.drain()?;
        }
        if let Some(p) = &winds {
            p.drain()?;
        }
        let m = match rx.recv_timeout(Duration::from_millis(20)) {
            Ok(m) => m,
            Err(RecvTimeoutError::Timeout) if ctx.stop.load(Ordering::Relaxed) => break,
            Err(RecvTimeoutError::Timeout) => continue,
            Err(RecvTimeoutError::Disconnected) => break,
        };
        match (m, ctx.role) {
            (Inbound::Up, Role::Pilot) if commands.is_none() => commands = Some(Proxy::open(&ctx)?),
            (Inbound::Up, Role::Gust) if winds.is_none() => winds = Some(Proxy::open(&ctx)?),
            (Inbound::Up, _) => {}
            (Inbound::Down, _) => {
                commands = None;
                winds = None;
            }
            (Inbound::Msg(msg), _) => {
                let tick = match msg {
                    PeerMsg::Command(c) => {
                        let p = match &mut commands {
                            Some(p) => p,
                            None => commands.insert(Proxy::open(&ctx)?),
                        };
                        p.sender.send(&c)?;
                        Counters::bump(&ctx.counters.commands);
                        c.tick()
                    }
                    PeerMsg::Wind(w) => {
                        let p = match &mut winds {
                            Some(p) => p,
                            None => winds.insert(Proxy::open(&ctx)?),
                        };
                        p.sender.send(&w)?;
                        Counters::bump(&ctx.counters.winds);
                        w.tick()
                    }
                };
                let behind = ctx.last_state.load(Ordering::Relaxed).saturating_sub(tick);
                if let Ok(mut h) = ctx.lag.lock() {
                    h.saturating_record(behind);
                }
                if behind > ctx.slow_ticks {
                    Counters::bump(&ctx.counters.late_answers);
                    late_noted += 1;
                    if late_noted.is_power_of_two() {
                        ctx.events.note(
                            "slow",
                            format!(
                                "the remote {} answered tick {tick} {behind} ticks behind the newest state ({late_noted} late so far): the link is slow, not cut",
                                ctx.role.as_str()
                            ),
                        );
                    }
                }
            }
        }
    }
    Ok(())
}

/// What is known of the remote side's liveliness.
struct Liveness {
    remote_bridge: bool,
    cut: bool,
    pending: Vec<(Role, Instant)>,
}

#[allow(clippy::too_many_arguments)]
/// The plant's states to Zenoh, in the calling thread, until the run's last state; and the
/// liveliness events turned into what happened.
fn carry_states(
    args: &PlantSideArgs,
    session: &zenoh::Session,
    last_state: &AtomicU64,
    counters: &Counters,
    events: &EventLog,
    live_rx: &ChanRx<(SampleKind, String)>,
    to_peer: &HashMap<Role, ChanTx<Inbound<PeerMsg>>>,
    up: &AtomicUsize,
) -> Result<(), RemoteError> {
    let ns = &args.ns;
    let mut ready_written = args.ready_file.is_none();
    let node = named_node(ns, "zenoh")?;
    let states = StateReceiver::open(&node, ns)?;
    let congestion = match args.mode {
        DeliveryMode::Lockstep => CongestionControl::Block,
        DeliveryMode::RealTime => CongestionControl::Drop,
    };
    let publisher = session
        .declare_publisher(keys::data(ns, Channel::State))
        .congestion_control(congestion)
        .priority(Priority::RealTime)
        .express(true)
        .wait()
        .map_err(RemoteError::zenoh)?;
    let mut live = Liveness {
        remote_bridge: false,
        cut: false,
        pending: Vec::new(),
    };
    let (mut plant_seen, mut last_look) = (false, Instant::now());
    loop {
        // A signal interrupts the wait: that is a stop request, looked at below.
        if let Err(e) = states.wait_events(Duration::from_millis(20))
            && !crate::stop_requested(&node)
        {
            return Err(e.into());
        }
        let mut finished = false;
        while let Some(s) = states.try_recv()? {
            publisher
                .put(codec::to_bytes(&s))
                .wait()
                .map_err(RemoteError::zenoh)?;
            Counters::bump(&counters.states);
            last_state.store(s.tick, Ordering::Relaxed);
            plant_seen = true;
            finished |= s.flags & state_flags::FINISHED != 0;
        }
        while let Ok((kind, key)) = live_rx.try_recv() {
            note_liveliness(
                ns, &mut live, kind, &key, counters, events, to_peer, finished,
            );
        }
        if !ready_written && up.load(Ordering::Relaxed) >= args.remote.len() {
            ready_written = true;
            if let Some(path) = &args.ready_file {
                std::fs::write(path, "ready\n").map_err(|source| RemoteError::Io {
                    path: path.clone(),
                    source,
                })?;
                tracing::info!("every remote peer is up: {}", path.display());
            }
        }
        let now = Instant::now();
        live.pending.retain(|&(role, since)| {
            if now - since < DEATH_GRACE {
                return true;
            }
            if live.remote_bridge {
                Counters::bump(&counters.peer_deaths);
                events.note(
                    "peer_died",
                    format!(
                        "the remote {r} died (its token is gone, its bridge is still connected): its proxy node is removed, so the plant sees a dead {r}",
                        r = role.as_str()
                    ),
                );
                if let Some(tx) = to_peer.get(&role) {
                    let _ = tx.send(Inbound::Down);
                }
            }
            false
        });
        if finished {
            tracing::info!("the plant finished the run; the last state is carried");
            std::thread::sleep(LINGER);
            return Ok(());
        }
        if crate::stop_requested(&node) {
            tracing::info!("stopped by signal");
            return Ok(());
        }
        if now - last_look > Duration::from_millis(500) {
            last_look = now;
            let alive = bridge::peer_alive(ns, Role::Plant).unwrap_or(true);
            if plant_seen && !alive {
                return Err(RemoteError::PlantGone(ns.run_id().to_string()));
            }
        }
    }
}

/// One liveliness change of the remote side.
#[allow(clippy::too_many_arguments)]
fn note_liveliness(
    ns: &RunNamespace,
    live: &mut Liveness,
    kind: SampleKind,
    key: &str,
    counters: &Counters,
    events: &EventLog,
    to_peer: &HashMap<Role, ChanTx<Inbound<PeerMsg>>>,
    finished: bool,
) {
    let Some(what) = keys::parse_alive(ns, key) else {
        return;
    };
    match (what, kind) {
        (Alive::Bridge { remote: true }, SampleKind::Put) => {
            live.remote_bridge = true;
            if live.cut {
                live.cut = false;
                Counters::bump(&counters.link_restored);
                events.note("link_restored", "the remote bridge is back".into());
            } else {
                tracing::info!("the remote bridge is connected");
            }
        }
        (Alive::Bridge { remote: true }, SampleKind::Delete) => {
            live.remote_bridge = false;
            live.pending.clear();
            if !finished {
                live.cut = true;
                Counters::bump(&counters.link_cuts);
                events.note(
                    "link_cut",
                    "the remote bridge's liveliness token is gone: the link is cut (or the remote host is down); the plant's staleness and fallback take over until it returns".into(),
                );
            }
        }
        (Alive::Peer(role), SampleKind::Put) => {
            live.pending.retain(|(r, _)| *r != role);
            tracing::info!("the remote {} is alive", role.as_str());
            if let Some(tx) = to_peer.get(&role) {
                let _ = tx.send(Inbound::Up);
            }
        }
        (Alive::Peer(role), SampleKind::Delete) => {
            live.pending.push((role, Instant::now()));
        }
        (Alive::Bridge { remote: false }, _) => {}
    }
}
