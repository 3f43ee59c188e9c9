//! Small commands the launcher scripts use: the process table, stale-resource clean-up,
//! and merging the per-process timing reports.

use std::path::Path;

use anyhow::{Context, Result};
use runtime::episodes::{RestartEvent, RestartLine, restart_events};
use runtime::scenario::Scenario;
use runtime::timing::{PeerTiming, PlantTiming};
use serde::{Deserialize, Serialize};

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

/// The merged timing report of one run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunTiming {
    /// The plant process.
    pub plant: PlantTiming,
    /// The pilot process.
    pub pilot: Option<PeerTiming>,
    /// The gust process.
    pub gust: Option<PeerTiming>,
    /// Each restart of a peer by the launcher (`OUT/restarts.jsonl`), joined with the
    /// plant's episodes: ticks from the death to the first fresh answer.
    #[serde(default)]
    pub restarts: Vec<RestartEvent>,
}

fn read<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

/// Restarts listed one by one in the digest; the rest are counted.
const RESTARTS_SHOWN: usize = 5;

/// The launcher's restart log, one JSON object per line (none when the file is absent).
pub fn restart_lines(path: &Path) -> Result<Vec<RestartLine>> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    crate::soak::lines(path)
}

/// Merges `timing_plant.json`, `timing_pilot.json` and `timing_gust.json` in `out` into
/// `timing.json`, and prints a one-screen digest. Only the plant's file is required: it
/// measures every peer itself (`pilot_as_seen_by_plant`, `gust_as_seen_by_plant`), so a peer
/// that writes no report (a foreign pilot) shows as `null` beside complete plant-side timing.
pub fn merge_timing(out: &Path) -> Result<RunTiming> {
    let plant: PlantTiming = read(&out.join("timing_plant.json"))?;
    let peer =
        |role: &str| -> Option<PeerTiming> { read(&out.join(format!("timing_{role}.json"))).ok() };
    let lines = restart_lines(&out.join("restarts.jsonl"))?;
    let t = RunTiming {
        restarts: restart_events(&lines, &plant.episodes),
        plant,
        pilot: peer("pilot"),
        gust: peer("gust"),
    };
    std::fs::write(
        out.join("timing.json"),
        serde_json::to_string_pretty(&t)? + "\n",
    )?;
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
