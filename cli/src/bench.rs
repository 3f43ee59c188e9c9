//! `rollout bench-report`: the benchmark table of `scripts/bench.sh`, each figure beside its
//! floor measured in the same run, as a ratio.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

use crate::ops::RunTiming;
use crate::probe::Floor;

fn read<T: for<'de> serde::Deserialize<'de>>(p: &Path) -> Result<T> {
    let t = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
    serde_json::from_str(&t).with_context(|| format!("parsing {}", p.display()))
}

/// Mean time of one criterion benchmark iteration, ns (from its `estimates.json`).
fn criterion_mean_ns(dir: &Path) -> Result<f64> {
    let v: serde_json::Value = read(&dir.join("new/estimates.json"))?;
    v["mean"]["point_estimate"]
        .as_f64()
        .context("estimates.json has no mean")
}

/// Builds the table from the files `scripts/bench.sh` wrote into `out`.
pub fn report(out: &Path, criterion: &Path) -> Result<()> {
    let floor: Floor = read(&out.join("floor.json"))?;
    let floor1: Floor = read(&out.join("floor_cpu0.json"))?;
    let lock: RunTiming = read(&out.join("lockstep/timing.json"))?;
    let rt: RunTiming = read(&out.join("realtime/timing.json"))?;
    let mut md =
        String::from("| benchmark | measured | floor (same run) | ratio |\n|---|---|---|---|\n");
    for (name, dir) in [
        ("sgs_1_34", "plant_rk4_steps/sgs_1_34"),
        ("weick_tricycle", "plant_rk4_steps/weick_tricycle"),
    ] {
        if let Ok(ns) = criterion_mean_ns(&criterion.join(dir)) {
            let steps = 1000.0 / (ns * 1e-9);
            let _ = writeln!(
                md,
                "| in-process plant, {name}, RK4 steps/s | {:.2} M | JSBSim 0.11-0.18 M (peer, not measured here) | {:.1}x the peer's best |",
                steps / 1e6,
                steps / 0.18e6
            );
        }
    }
    let l = &lock.plant;
    let lock_rate = l.ticks as f64 / l.loop_s.max(1e-9);
    // One lockstep tick is a state out and two answers back: its floor is one ping-pong round trip.
    let pp1 = floor1.pingpong_round_trip_us.p50_us;
    let _ = writeln!(
        md,
        "| lockstep, 3 processes on CPU 0, steps/s | {:.0} | {:.0} (1 / iceoryx2 round trip p50 {:.1} us, CPU 0) | {:.2} |",
        lock_rate,
        1e6 / pp1,
        pp1,
        lock_rate / (1e6 / pp1)
    );
    let r = &rt.plant;
    let _ = writeln!(
        md,
        "| realtime 1 kHz loop latency p50 / p99 (us) | {:.1} / {:.0} | iceoryx2 ping-pong {:.1} / {:.0}; Unix socket round trip {:.1} / {:.0} | {:.2} / {:.2} |",
        r.loop_latency_us.p50_us,
        r.loop_latency_us.p99_us,
        floor.pingpong_loop_latency_us.p50_us,
        floor.pingpong_loop_latency_us.p99_us,
        floor.unix_round_trip_us.p50_us,
        floor.unix_round_trip_us.p99_us,
        r.loop_latency_us.p50_us / floor.pingpong_loop_latency_us.p50_us,
        r.loop_latency_us.p99_us / floor.pingpong_loop_latency_us.p99_us
    );
    let _ = writeln!(
        md,
        "| realtime 1 kHz tick lateness p50 / p99 (us) | {:.0} / {:.0} | bare deadline loop {:.0} / {:.0} | {:.2} / {:.2} |",
        r.tick_lateness_us.p50_us,
        r.tick_lateness_us.p99_us,
        floor.sleep_lateness_us.p50_us,
        floor.sleep_lateness_us.p99_us,
        r.tick_lateness_us.p50_us / floor.sleep_lateness_us.p50_us,
        r.tick_lateness_us.p99_us / floor.sleep_lateness_us.p99_us
    );
    std::fs::write(out.join("bench.md"), &md)?;
    print!("{md}");
    Ok(())
}
