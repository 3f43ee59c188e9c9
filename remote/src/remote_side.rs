//! The bridge on the remote host (the pilot's, or the gust's): the hello first; then
//! `PlantState` from Zenoh to the local iceoryx2 (under a proxy node named as the plant,
//! `rollout-<run_id>-plant`), and the local peers' answers from iceoryx2 to Zenoh, each with
//! the session token the plant's bridge gave. Every local peer process's iceoryx2 node is
//! watched and held up on Zenoh as a liveliness token, so the plant's bridge can tell a dead
//! pilot from a cut link. The peer programs run unchanged: to them the plant is local.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use bridge::messages::{PilotCommand, PlantState, WindSample, state_flags};
use bridge::{Channel, DeliveryMode, Receiver, Role, RunNamespace, StateSender};
use crossbeam_channel::RecvTimeoutError;
use zenoh::Wait;
use zenoh::qos::{CongestionControl, Priority};
use zenoh::sample::SampleKind;

use crate::RemoteError;
use crate::codec::{self, Ticked};
use crate::hello::{Hello, HelloReply};
use crate::keys::{self, Alive};
use crate::link::LinkOptions;
use crate::plant_side::named_node;
use crate::report::{BridgeReport, Counters, EventLog, LagTicks};

/// How often the local peers' nodes are looked for.
pub const PEER_SCAN: Duration = Duration::from_millis(50);
/// How long the bridge stays after the run's last state, so that the last answers go out.
pub const LINGER: Duration = Duration::from_millis(500);

/// What the remote-side bridge is given.
#[derive(Debug, Clone)]
pub struct RemoteSideArgs {
    /// The run.
    pub ns: RunNamespace,
    /// This side's hello.
    pub hello: Hello,
    /// Delivery of the local publications.
    pub mode: DeliveryMode,
    /// The roles that run on this host.
    pub roles: Vec<Role>,
    /// The link.
    pub link: LinkOptions,
    /// How long to wait for the plant's bridge to answer the hello, s (0: no limit).
    pub hello_timeout_s: u64,
    /// Where to write `zenoh_remote.json`.
    pub out: Option<PathBuf>,
    /// Written once the plant's bridge has accepted the hello: the launcher starts the local
    /// peers then, so that their wait for the first state starts with the link up.
    pub ready_file: Option<PathBuf>,
}

/// Asks the plant's bridge until it answers: the session token, or the refusal.
fn say_hello(
    session: &zenoh::Session,
    args: &RemoteSideArgs,
    events: &EventLog,
) -> Result<u64, RemoteError> {
    let body = serde_json::to_vec(&args.hello)?;
    let t0 = Instant::now();
    let mut told = false;
    loop {
        let replies = session
            .get(keys::hello(&args.ns))
            .payload(body.clone())
            .timeout(Duration::from_millis(1000))
            .wait()
            .map_err(RemoteError::zenoh)?;
        while let Ok(reply) = replies.recv() {
            let Ok(sample) = reply.result() else { continue };
            let r: HelloReply = match serde_json::from_slice(&sample.payload().to_bytes()) {
                Ok(r) => r,
                Err(e) => {
                    tracing::warn!("an answer to the hello that is not one: {e}");
                    continue;
                }
            };
            if !r.accepted {
                events.note("hello_refused", r.differences.join("; "));
                return Err(RemoteError::Refused {
                    differences: r.differences,
                });
            }
            events.note(
                "hello_accepted",
                format!(
                    "the plant's bridge accepted: scenario {} digest {}",
                    r.plant.scenario, r.plant.scenario_digest
                ),
            );
            return Ok(r.token);
        }
        if crate::stop_signalled() {
            return Err(RemoteError::Stopped);
        }
        if args.hello_timeout_s > 0 && t0.elapsed().as_secs() >= args.hello_timeout_s {
            return Err(RemoteError::NoHello {
                endpoint: args.link.endpoint.to_string(),
                waited_s: args.hello_timeout_s,
            });
        }
        if !told {
            told = true;
            tracing::info!("waiting for the plant's bridge at {}", args.link.endpoint);
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// Runs the remote side to the end of the run (the plant's last state delivered) or a stop
/// request; returns its report (also written to `out`).
pub fn run(args: &RemoteSideArgs) -> Result<BridgeReport, RemoteError> {
    let security = args.link.security()?;
    let session = zenoh::open(args.link.zenoh_config()?)
        .wait()
        .map_err(RemoteError::zenoh)?;
    let counters = Arc::new(Counters::default());
    let events = Arc::new(EventLog::default());
    let ns = &args.ns;
    let token = say_hello(&session, args, &events)?;
    // Set once the plant's last state is delivered: what goes away after it is the run's end.
    let finished = Arc::new(AtomicBool::new(false));
    let bridge_token = session
        .liveliness()
        .declare_token(keys::alive_bridge(ns, "remote"))
        .wait()
        .map_err(RemoteError::zenoh)?;
    if let Some(path) = &args.ready_file {
        std::fs::write(path, "ready\n").map_err(|source| RemoteError::Io {
            path: path.clone(),
            source,
        })?;
    }

    // The plant's bridge, seen from here: a cut is reported on this side too.
    let plant_live = {
        let (c, e, ns2, done) = (
            counters.clone(),
            events.clone(),
            ns.clone(),
            finished.clone(),
        );
        let cut = Arc::new(AtomicBool::new(false));
        session
            .liveliness()
            .declare_subscriber(keys::alive_bridge(ns, "plant"))
            .history(true)
            .callback(move |s| {
                if keys::parse_alive(&ns2, s.key_expr().as_str()) != Some(Alive::Bridge { remote: false }) {
                    return;
                }
                match s.kind() {
                    SampleKind::Delete if done.load(Ordering::Relaxed) => {}
                    SampleKind::Delete => {
                        cut.store(true, Ordering::Relaxed);
                        Counters::bump(&c.link_cuts);
                        e.note("link_cut", "the plant's bridge is gone: the link is cut (or the plant's host is down); reconnecting".into());
                    }
                    SampleKind::Put if cut.swap(false, Ordering::Relaxed) => {
                        Counters::bump(&c.link_restored);
                        e.note("link_restored", "the plant's bridge is back".into());
                    }
                    SampleKind::Put => {}
                }
            })
            .wait()
            .map_err(RemoteError::zenoh)?
    };

    let (state_tx, state_rx) = crossbeam_channel::unbounded::<PlantState>();
    let state_sub = {
        let c = counters.clone();
        session
            .declare_subscriber(keys::data(ns, Channel::State))
            .callback(move |sample| {
                match codec::from_bytes::<PlantState>(&sample.payload().to_bytes()) {
                    Some(s) => {
                        let _ = state_tx.send(s);
                    }
                    None => Counters::bump(&c.malformed),
                }
            })
            .wait()
            .map_err(RemoteError::zenoh)?
    };

    let stop = Arc::new(AtomicBool::new(false));
    let mut threads = Vec::new();
    for &role in &args.roles {
        let ctx = OutCtx {
            ns: ns.clone(),
            role,
            session: session.clone(),
            token,
            stop: stop.clone(),
            counters: counters.clone(),
            events: events.clone(),
            mode: args.mode,
            finished: finished.clone(),
        };
        let t = std::thread::Builder::new()
            .name(format!("carry-{}", role.as_str()))
            .spawn(move || match role {
                Role::Pilot => carry_out::<PilotCommand>(ctx),
                _ => carry_out::<WindSample>(ctx),
            })
            .map_err(|_| RemoteError::Thread("carry-out"))?;
        threads.push(t);
    }

    let result = deliver_states(args, &state_rx, &counters, &finished);
    stop.store(true, Ordering::Relaxed);
    for t in threads {
        match t.join() {
            Ok(Err(e)) => tracing::error!("carrying to the plant's side: {e}"),
            Err(_) => tracing::error!("a carrying thread panicked"),
            Ok(Ok(())) => {}
        }
    }
    drop((state_sub, plant_live, bridge_token));
    let _ = session.close().wait();
    let report = BridgeReport::new(
        "remote",
        ns.run_id(),
        &args.link.endpoint.to_string(),
        security,
        &counters,
        &events,
        LagTicks::default(),
    );
    if let Some(dir) = &args.out {
        report.write(dir)?;
    }
    result.map(|()| report)
}

/// The plant's states, published locally under the plant's proxy node, until the last one.
fn deliver_states(
    args: &RemoteSideArgs,
    rx: &crossbeam_channel::Receiver<PlantState>,
    counters: &Counters,
    finished: &AtomicBool,
) -> Result<(), RemoteError> {
    let node = bridge::create_node(&args.ns, Role::Plant)?;
    let states = StateSender::open(&node, &args.ns, args.mode)?;
    loop {
        match rx.recv_timeout(Duration::from_millis(50)) {
            Ok(s) => {
                states.send(&s)?;
                Counters::bump(&counters.states);
                if s.flags & state_flags::FINISHED != 0 {
                    finished.store(true, Ordering::Relaxed);
                    tracing::info!("the plant finished the run; its last state is delivered");
                    std::thread::sleep(LINGER);
                    return Ok(());
                }
            }
            // A peer that subscribed since the last state gets it (history 1), as the plant
            // does for its own peers: in lockstep nothing else would wake it.
            Err(RecvTimeoutError::Timeout) => states.update_connections()?,
            Err(RecvTimeoutError::Disconnected) => return Ok(()),
        }
        if crate::stop_requested(&node) {
            tracing::info!("stopped by signal");
            return Ok(());
        }
    }
}

/// What a carrying thread shares.
struct OutCtx {
    ns: RunNamespace,
    role: Role,
    session: zenoh::Session,
    token: u64,
    stop: Arc<AtomicBool>,
    counters: Arc<Counters>,
    events: Arc<EventLog>,
    mode: DeliveryMode,
    finished: Arc<AtomicBool>,
}

/// One local peer's answers to Zenoh, and its node held up as a liveliness token.
fn carry_out<T: Ticked>(ctx: OutCtx) -> Result<(), RemoteError> {
    let ns = &ctx.ns;
    let node = named_node(ns, &format!("zenoh-{}", ctx.role.as_str()))?;
    let answers: Receiver<T> = Receiver::open(&node, ns)?;
    let congestion = match ctx.mode {
        DeliveryMode::Lockstep => CongestionControl::Block,
        DeliveryMode::RealTime => CongestionControl::Drop,
    };
    let publisher = ctx
        .session
        .declare_publisher(keys::data(ns, T::CHANNEL))
        .congestion_control(congestion)
        .priority(Priority::RealTime)
        .express(true)
        .wait()
        .map_err(RemoteError::zenoh)?;
    let counter = match T::CHANNEL {
        Channel::Command => &ctx.counters.commands,
        _ => &ctx.counters.winds,
    };
    let attachment = ctx.token.to_le_bytes();
    let mut token: Option<zenoh::liveliness::LivelinessToken> = None;
    let mut last_scan: Option<Instant> = None;
    let mut ever = false;
    while !ctx.stop.load(Ordering::Relaxed) {
        if let Err(e) = answers.wait_events(Duration::from_millis(20)) {
            if crate::stop_requested(&node) {
                break;
            }
            return Err(e.into());
        }
        while let Some(a) = answers.try_recv()? {
            publisher
                .put(codec::to_bytes(&a))
                .attachment(attachment.to_vec())
                .wait()
                .map_err(RemoteError::zenoh)?;
            Counters::bump(counter);
        }
        if last_scan.is_none_or(|t| t.elapsed() >= PEER_SCAN) {
            last_scan = Some(Instant::now());
            let alive = bridge::peer_alive(ns, ctx.role).unwrap_or(token.is_some());
            match (alive, token.is_some()) {
                (true, false) => {
                    token = Some(
                        ctx.session
                            .liveliness()
                            .declare_token(keys::alive_peer(ns, ctx.role))
                            .wait()
                            .map_err(RemoteError::zenoh)?,
                    );
                    ever = true;
                    tracing::info!("the local {} is up", ctx.role.as_str());
                }
                (false, true) => {
                    token = None;
                    if ever && !ctx.finished.load(Ordering::Relaxed) {
                        ctx.events.note(
                            "peer_died",
                            format!("the local {}'s node is gone", ctx.role.as_str()),
                        );
                        Counters::bump(&ctx.counters.peer_deaths);
                    }
                }
                _ => {}
            }
        }
    }
    Ok(())
}
