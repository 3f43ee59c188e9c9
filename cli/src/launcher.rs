//! Small commands the launcher scripts use: the process table, stale-resource clean-up,
//! and merging the per-process timing reports.

use std::path::Path;

use anyhow::Result;
use runtime::scenario::Scenario;
use runtime::timing::{PeerTiming, RunTiming};

/// Prints the scenario's process table as `KEY=VALUE` lines: `pilot=<bin>`, `gust=<bin>`
/// and each peer's restart policy (`pilot_restart=never`, `pilot_restart_max=3`,
/// `pilot_restart_backoff_s=0.5`, the same for `gust_`), checked by the strict loader.
pub fn processes(scenario: &Path, overrides: &[String]) -> Result<()> {
    let sc = Scenario::load(scenario, overrides)?;
    let p = &sc.processes;
    println!("pilot={}", p.pilot);
    println!("gust={}", p.gust);
    for (role, policy, max, backoff_s) in [
        (
            "pilot",
            p.pilot_restart,
            p.pilot_restart_max,
            p.pilot_restart_backoff_s,
        ),
        (
            "gust",
            p.gust_restart,
            p.gust_restart_max,
            p.gust_restart_backoff_s,
        ),
    ] {
        println!("{role}_restart={}", policy.as_str());
        println!("{role}_restart_max={max}");
        println!("{role}_restart_backoff_s={backoff_s}");
    }
    Ok(())
}

/// Removes the shared-memory and file resources left by dead rollout processes.
pub fn cleanup() -> Result<()> {
    let r = bridge::cleanup_dead_nodes()?;
    for n in &r.removed {
        println!("removed stale resources of dead node {n}");
    }
    for (n, why) in &r.failed {
        eprintln!("could not clean dead node {n}: {why}");
    }
    anyhow::ensure!(
        r.failed.is_empty(),
        "{} dead nodes could not be cleaned",
        r.failed.len()
    );
    Ok(())
}

/// Restarts listed one by one in the digest; the rest are counted.
const RESTARTS_SHOWN: usize = 5;

/// `rollout timing`: merges the per-process timing reports in `out` into `timing.json`
/// ([`runtime::timing::merge_timing`]) and prints a one-screen digest.
pub fn merge_timing(out: &Path) -> Result<RunTiming> {
    let t = runtime::timing::merge_timing(out)?;
    let p = &t.plant;
    println!(
        "{} run: {} ticks at {} Hz in {:.2} s ({:.0} ticks/s)",
        p.mode,
        p.ticks,
        p.rate_hz,
        p.loop_s,
        p.ticks as f64 / p.loop_s.max(1e-9)
    );
    println!("  tick lateness   {}", p.tick_lateness_us);
    println!("  step compute    {}", p.step_compute_us);
    println!("  loop latency    {}", p.loop_latency_us);
    let seen = &p.pilot_as_seen_by_plant;
    println!(
        "  pilot as seen by the plant: {} received, {} stale, {} rejected, {} bad stamps, {} unknown ticks; state -> command taken {}",
        seen.received,
        seen.stale,
        seen.rejected,
        seen.bad_stamps.total(),
        seen.unknown_tick,
        seen.loop_latency_us
    );
    println!(
        "  commands: fresh {} late {} none {}; missed ticks {}, overruns {}; lost commands {}, lost wind {}; rows {} dropped {}",
        p.ticks_fresh_command,
        p.ticks_late_command,
        p.ticks_without_command,
        p.missed_ticks,
        p.overruns,
        p.commands.lost,
        p.winds.lost,
        p.rows_recorded,
        p.rows_dropped
    );
    for r in t.restarts.iter().take(RESTARTS_SHOWN) {
        let ticks = r
            .ticks_to_recover
            .map_or("never recovered".to_string(), |n| {
                format!("{n} ticks to recover")
            });
        println!(
            "  restart {} of the {:?}: pid {} (exit {}) -> pid {}, {ticks}",
            r.restart.attempt,
            r.restart.peer,
            r.restart.old_pid,
            r.restart.exit_code,
            r.restart.new_pid
        );
    }
    if t.restarts.len() > RESTARTS_SHOWN {
        println!(
            "  ... and {} more restarts (timing.json: restarts)",
            t.restarts.len() - RESTARTS_SHOWN
        );
    }
    let share = |x: &Option<PeerTiming>| {
        x.as_ref()
            .map_or("-".to_string(), |x| format!("{:.1} %", 100.0 * x.cpu_share))
    };
    println!(
        "  CPU share: plant {:.1} %, pilot {}, gust {}",
        100.0 * p.cpu_share,
        share(&t.pilot),
        share(&t.gust)
    );
    Ok(t)
}
