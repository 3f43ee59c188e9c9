//! `rollout clockprobe`: the timing floor of this machine, measured the way the plant runs.
//!
//! - a bare absolute-deadline sleep loop at the plant rate (the plant's clock, nothing else),
//! - a bare iceoryx2 ping-pong at the same rate with the plant's message sizes: this process
//!   publishes a `PlantState` (592 bytes) and notifies, a child process answers with a
//!   `PilotCommand` (80 bytes) from the pilot's own loop,
//! - a Unix-socket ping-pong between two threads, as a second transport floor.
//!
//! The same percentiles as `timing.json`, so every timing verdict is a ratio to the floor
//! measured in the same run.

use std::os::unix::net::UnixDatagram;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use bridge::clock::{FixedRateClock, now_ns};
use bridge::messages::{PilotCommand, PlantState, state_flags};
use bridge::{CommandReceiver, DeliveryMode, Role, RunNamespace, StateSender};
use runtime::latency::{LatencyStats, LatencySummary};
use serde::{Deserialize, Serialize};

/// What the probe measured.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Floor {
    /// Loop rate, Hz.
    pub rate_hz: f64,
    /// Length of each measurement, s.
    pub duration_s: f64,
    /// Bare sleep loop: lateness of each wake against its deadline, us.
    pub sleep_lateness_us: LatencySummary,
    /// Bare sleep loop: deadlines skipped after stalls.
    pub sleep_missed_ticks: u64,
    /// iceoryx2 ping-pong: ping published -> pong sent (the plant's loop latency), us.
    pub pingpong_loop_latency_us: LatencySummary,
    /// iceoryx2 ping-pong: ping published -> pong received back, us.
    pub pingpong_round_trip_us: LatencySummary,
    /// Pings without a pong within the period.
    pub pingpong_lost: u64,
    /// Unix datagram ping-pong between two threads, round trip, us.
    pub unix_round_trip_us: LatencySummary,
}

/// The bare absolute-deadline loop.
fn sleep_loop(rate_hz: f64, duration: Duration) -> Result<(LatencyStats, u64)> {
    let mut clock = FixedRateClock::new(Duration::from_secs_f64(1.0 / rate_hz))?;
    let mut lat = LatencyStats::new();
    let t0 = Instant::now();
    while t0.elapsed() < duration {
        lat.record_ns(clock.wait_next().lateness_ns);
    }
    Ok((lat, clock.missed_ticks()))
}

/// One tick of the ping-pong: how late the wake was, and the pong's (loop latency, round
/// trip) in ns, or `None` if no pong came within the period.
type PingTick = (u64, Option<(u64, u64)>);

/// The iceoryx2 ping-pong against a child `rollout probe-pong` process, calling `on_tick`
/// for each tick.
fn pingpong_loop(
    rate_hz: f64,
    duration: Duration,
    mut on_tick: impl FnMut(PingTick),
) -> Result<()> {
    let id = format!("probe{}", std::process::id());
    let ns = RunNamespace::new(&id)?;
    let node = bridge::create_node(&ns, Role::Plant)?;
    let pings = StateSender::open(&node, &ns, DeliveryMode::RealTime)?;
    let pongs = CommandReceiver::open(&node, &ns)?;
    let exe = std::env::current_exe().context("locating this binary")?;
    let mut child = Command::new(exe)
        .args(["probe-pong", "--run-id", &id])
        .stdout(Stdio::null())
        .spawn()
        .context("starting the pong process")?;
    let t_start = Instant::now();
    while pings.subscriber_count() < 1 || pongs.publisher_count() < 1 {
        if t_start.elapsed() > Duration::from_secs(10) {
            let _ = child.kill();
            bail!("the pong process did not connect");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    pings.update_connections()?;
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    let mut clock = FixedRateClock::new(period)?;
    let t0 = Instant::now();
    let mut tick = 0u64;
    while t0.elapsed() < duration && !bridge::termination_requested(&node) {
        let late = clock.wait_next().lateness_ns;
        let sent = now_ns();
        pings.send(&PlantState {
            tick,
            publish_ns: sent,
            ..PlantState::default()
        })?;
        // Wait for this ping's pong, at most one period.
        let deadline = Instant::now() + period;
        let mut got = None;
        while got.is_none() && Instant::now() < deadline {
            while let Some(c) = pongs.try_recv()? {
                if c.tick == tick {
                    got = Some((
                        c.sent_ns.saturating_sub(c.state_publish_ns),
                        now_ns() - sent,
                    ));
                }
            }
            if got.is_none() {
                pongs.wait_events(deadline.saturating_duration_since(Instant::now()))?;
            }
        }
        on_tick((late, got));
        tick += 1;
    }
    pings.send(&PlantState {
        tick,
        flags: state_flags::FINISHED,
        publish_ns: now_ns(),
        ..PlantState::default()
    })?;
    let _ = child.wait();
    Ok(())
}

fn pingpong(rate_hz: f64, duration: Duration) -> Result<(LatencyStats, LatencyStats, u64)> {
    let (mut loop_lat, mut rtt, mut lost) = (LatencyStats::new(), LatencyStats::new(), 0u64);
    pingpong_loop(rate_hz, duration, |(_, got)| match got {
        Some((l, r)) => {
            loop_lat.record_ns(l);
            rtt.record_ns(r);
        }
        None => lost += 1,
    })?;
    Ok((loop_lat, rtt, lost))
}

/// One window of the continuous floor (soak mode), one JSON object per line.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct FloorWindow {
    /// Window index from 0.
    pub index: u64,
    /// Bare loop lateness (the ping loop's own wake), us.
    pub sleep_lateness_us: LatencySummary,
    /// Ping published -> pong sent, us.
    pub pingpong_loop_latency_us: LatencySummary,
    /// Pings without a pong.
    pub pingpong_lost: u64,
}

/// Runs the ping loop continuously, writing a [`FloorWindow`] line every `every_s` to `out`.
pub fn continuous(
    rate_hz: f64,
    duration_s: f64,
    every_s: f64,
    out: &std::path::Path,
) -> Result<()> {
    bridge::quiet_transport_logs();
    let mut file =
        std::fs::File::create(out).with_context(|| format!("creating {}", out.display()))?;
    let every = Duration::from_secs_f64(every_s.max(0.1));
    let (mut late, mut lat, mut lost, mut index) =
        (LatencyStats::new(), LatencyStats::new(), 0u64, 0u64);
    let mut started = Instant::now();
    let mut err = None;
    pingpong_loop(rate_hz, Duration::from_secs_f64(duration_s), |(l, got)| {
        late.record_ns(l);
        match got {
            Some((x, _)) => lat.record_ns(x),
            None => lost += 1,
        }
        if started.elapsed() >= every {
            let w = FloorWindow {
                index,
                sleep_lateness_us: late.summary(),
                pingpong_loop_latency_us: lat.summary(),
                pingpong_lost: lost,
            };
            use std::io::Write as _;
            if let Err(e) = serde_json::to_string(&w).map(|t| writeln!(file, "{t}")) {
                err = Some(e.to_string());
            }
            (index, lost, started) = (index + 1, 0, Instant::now());
            late.reset();
            lat.reset();
        }
    })?;
    err.map_or(Ok(()), |e| bail!("writing {}: {e}", out.display()))
}

/// Answers pings until the FINISHED one (the hidden `rollout probe-pong`).
pub fn pong(run_id: &str) -> Result<()> {
    bridge::quiet_transport_logs();
    let opts = runtime::answer::PeerOptions {
        run_id: run_id.to_string(),
        mode: DeliveryMode::RealTime,
        timeout: Duration::from_secs(5),
        out: None,
        binary: "probe-pong".into(),
        rt: Default::default(),
    };
    runtime::answer::answer_states::<PilotCommand, _>(Role::Pilot, &opts, |s| PilotCommand {
        tick: s.tick,
        seq: s.tick,
        ..PilotCommand::default()
    })?;
    Ok(())
}

/// A Unix datagram ping-pong between two threads at `rate_hz`.
fn unix_pingpong(rate_hz: f64, duration: Duration) -> Result<LatencyStats> {
    let (a, b) = UnixDatagram::pair()?;
    let echo = std::thread::spawn(move || -> std::io::Result<()> {
        let mut buf = [0u8; 592];
        loop {
            let n = b.recv(&mut buf)?;
            if n == 1 {
                return Ok(());
            }
            b.send(&buf[..80])?;
        }
    });
    let mut clock = FixedRateClock::new(Duration::from_secs_f64(1.0 / rate_hz))?;
    let mut rtt = LatencyStats::new();
    let msg = [7u8; 592];
    let mut buf = [0u8; 592];
    let t0 = Instant::now();
    while t0.elapsed() < duration {
        clock.wait_next();
        let s = now_ns();
        a.send(&msg)?;
        a.recv(&mut buf)?;
        rtt.record_ns(now_ns() - s);
    }
    a.send(&[0])?;
    echo.join()
        .map_err(|_| anyhow::anyhow!("echo thread panicked"))??;
    Ok(rtt)
}

/// Measures the floor: each part for `duration_s`, one after the other.
pub fn measure(rate_hz: f64, duration_s: f64) -> Result<Floor> {
    anyhow::ensure!(
        rate_hz.is_finite() && (1.0..=100_000.0).contains(&rate_hz),
        "--rate-hz must be in [1, 100000], got {rate_hz}"
    );
    anyhow::ensure!(
        duration_s.is_finite() && (0.1..=86_400.0).contains(&duration_s),
        "--duration-s must be in [0.1, 86400], got {duration_s}"
    );
    bridge::quiet_transport_logs();
    let d = Duration::from_secs_f64(duration_s);
    let (sleep, missed) = sleep_loop(rate_hz, d)?;
    let (loop_lat, rtt, lost) = pingpong(rate_hz, d)?;
    let unix = unix_pingpong(rate_hz, d)?;
    Ok(Floor {
        rate_hz,
        duration_s,
        sleep_lateness_us: sleep.summary(),
        sleep_missed_ticks: missed,
        pingpong_loop_latency_us: loop_lat.summary(),
        pingpong_round_trip_us: rtt.summary(),
        pingpong_lost: lost,
        unix_round_trip_us: unix.summary(),
    })
}

/// `rollout clockprobe`: measures and prints (or writes) the floor.
pub fn clockprobe(rate_hz: f64, duration_s: f64, json: bool, out: Option<PathBuf>) -> Result<()> {
    let f = measure(rate_hz, duration_s)?;
    let text = serde_json::to_string_pretty(&f)?;
    if let Some(p) = out {
        std::fs::write(&p, text.clone() + "\n")
            .with_context(|| format!("writing {}", p.display()))?;
    }
    if json {
        println!("{}", serde_json::to_string(&f)?);
    } else {
        println!("timing floor at {rate_hz} Hz, {duration_s} s each:");
        println!(
            "  sleep loop lateness      {} ({} missed ticks)",
            f.sleep_lateness_us, f.sleep_missed_ticks
        );
        println!("  iceoryx2 loop latency    {}", f.pingpong_loop_latency_us);
        println!(
            "  iceoryx2 round trip      {} ({} lost)",
            f.pingpong_round_trip_us, f.pingpong_lost
        );
        println!("  unix socket round trip   {}", f.unix_round_trip_us);
    }
    Ok(())
}
