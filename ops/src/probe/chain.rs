//! The lockstep chain: one state out, a `PilotCommand` and a `WindSample` back from two
//! answering processes, back to back with no sleep, all three on one CPU, with the plant's
//! lockstep wait (take what arrived, else sleep on the missing one's event): the floor of a
//! lockstep run.

use std::time::{Duration, Instant};

use bridge::clock::now_ns;
use bridge::messages::{PlantState, state_flags};
use bridge::{CommandReceiver, DeliveryMode, Role, RunNamespace, StateSender, WindReceiver};
use runtime::latency::LatencyStats;

use super::child::{Answerer, Finished, wait_connected};
use super::request::RtRequest;
use super::{AnswerRole, PEER_TIMEOUT};
use crate::error::{OpsError, Result};

/// What the lockstep chain measured.
pub(super) struct Chain {
    /// Rounds run.
    pub(super) rounds: u64,
    /// Their wall time, s.
    pub(super) loop_s: f64,
    /// State published -> both answers received, ns.
    pub(super) round_trip: LatencyStats,
    /// How the pilot's answering process finished.
    pub(super) pilot: Finished,
    /// How the gust's answering process finished.
    pub(super) gust: Finished,
    /// Why this thread's CPU affinity could not be restored, if it could not.
    pub(super) warning: Option<String>,
}

/// Lockstep: takes answers until both the command and the wind sample for round `k` are in,
/// sleeping on the event of the one still missing (`ipc::peers`'s plant-side wait).
fn wait_for_answers(
    commands: &CommandReceiver,
    winds: &WindReceiver,
    k: u64,
    timeout: Duration,
) -> Result<()> {
    let t0 = Instant::now();
    let (mut cmd, mut wind) = (false, false);
    loop {
        while let Some(c) = commands.try_recv()? {
            cmd |= c.tick == k;
        }
        while let Some(w) = winds.try_recv()? {
            wind |= w.tick == k;
        }
        if cmd && wind {
            return Ok(());
        }
        let left = timeout.saturating_sub(t0.elapsed());
        if left.is_zero() {
            return Err(OpsError::Probe(format!(
                "lockstep chain: no {} answering round {k} within {} ms",
                if cmd { "wind sample" } else { "command" },
                timeout.as_millis()
            )));
        }
        if cmd {
            winds.wait_events(left)?;
        } else {
            commands.wait_events(left)?;
        }
    }
}

/// The lockstep chain on `cpu`: this thread and both answering processes pinned there, `rounds`
/// rounds back to back. The thread's affinity is restored afterwards.
pub(super) fn lockstep_chain(rounds: u64, cpu: usize, rt: &RtRequest) -> Result<Chain> {
    let saved = runtime::rt::current_cpus()
        .map_err(|e| OpsError::io("reading this thread's CPU affinity", e))?;
    runtime::rt::pin_to(&[cpu])
        .map_err(|e| OpsError::io(format!("pinning the lockstep chain to CPU {cpu}"), e))?;
    let chain = chain_rounds(rounds, cpu, rt);
    let restored = runtime::rt::pin_to(&saved);
    let mut chain = chain?;
    chain.warning = restored
        .err()
        .map(|e| format!("restoring the CPU affinity: {e}"));
    Ok(chain)
}

fn chain_rounds(rounds: u64, cpu: usize, rt: &RtRequest) -> Result<Chain> {
    let id = format!("chain{}", std::process::id());
    let ns = RunNamespace::new(&id)?;
    let node = bridge::create_node(&ns, Role::Plant)?;
    let states = StateSender::open(&node, &ns, DeliveryMode::Lockstep)?;
    let commands = CommandReceiver::open(&node, &ns)?;
    let winds = WindReceiver::open(&node, &ns)?;
    let spawn = |name, role| Answerer::spawn(name, role, &id, true, Some(cpu), rt);
    let mut pilot = spawn("chain_pilot", AnswerRole::Pilot)?;
    let mut gust = spawn("chain_gust", AnswerRole::Gust)?;
    wait_connected(&mut [&mut pilot, &mut gust], || {
        states.subscriber_count() >= 2
            && commands.publisher_count() >= 1
            && winds.publisher_count() >= 1
    })?;
    states.update_connections()?;
    let mut round_trip = LatencyStats::new();
    let t0 = Instant::now();
    let mut done = 0u64;
    for k in 0..rounds {
        let sent = now_ns();
        states.send(&PlantState {
            tick: k,
            publish_ns: sent,
            ..PlantState::default()
        })?;
        wait_for_answers(&commands, &winds, k, PEER_TIMEOUT)?;
        round_trip.record_ns(now_ns().saturating_sub(sent));
        done = k + 1;
        if k.is_multiple_of(256) && bridge::termination_requested(&node) {
            break;
        }
    }
    let loop_s = t0.elapsed().as_secs_f64();
    states.send(&PlantState {
        tick: done,
        flags: state_flags::FINISHED,
        publish_ns: now_ns(),
        ..PlantState::default()
    })?;
    Ok(Chain {
        rounds: done,
        loop_s,
        round_trip,
        pilot: pilot.finish(),
        gust: gust.finish(),
        warning: None,
    })
}
