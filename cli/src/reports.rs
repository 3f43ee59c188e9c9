//! `rollout clockprobe`, `chaos`, `bench-report`, `soak-report` and `chaos-report`: the
//! measurements and reports of the `ops` crate, printed and drawn; a failed soak is an error
//! after its report is out.

use std::path::Path;

use anyhow::{Result, bail};
use ops::chaos::{self, ChaosOptions};
use ops::probe::{self, Floor, ProbeOptions};
use runtime::rt::RtMode;

use crate::args::{ChaosArgs, ProbeArgs};
use crate::plot;

/// `rollout clockprobe`: runs the probe ([`probe::run`]), prints what went wrong without failing
/// it on stderr and the floor it measured on stdout.
pub fn clockprobe(args: &ProbeArgs) -> Result<()> {
    let run = probe::run(&ProbeOptions::from(args))?;
    for w in &run.warnings {
        eprintln!("clockprobe: {w}");
    }
    match &run.floor {
        Some(f) => print_floor(f, args.json),
        None => Ok(()),
    }
}

/// `rollout chaos`: runs the injector ([`chaos::run`]) and says what it did on stderr.
pub fn chaos_run(args: &ChaosArgs) -> Result<()> {
    let r = chaos::run(&ChaosOptions::from(args))?;
    eprintln!(
        "chaos: {} faults injected; log {}",
        r.faults,
        r.log.display()
    );
    Ok(())
}

/// Prints a measured floor: one JSON line with `json`, else a table.
fn print_floor(f: &Floor, json: bool) -> Result<()> {
    if json {
        println!("{}", serde_json::to_string(f)?);
        return Ok(());
    }
    println!("timing floor at {} Hz, {} s each:", f.rate_hz, f.duration_s);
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
    println!("  publish (plant's floor)  {}", f.publish_floor_us);
    if let Some(cpu) = f.lockstep_chain_cpu {
        println!(
            "  lockstep chain, CPU {cpu}    {:.0} rounds/s ({} rounds), round trip {}",
            f.lockstep_chain_rounds_per_s, f.lockstep_chain_rounds, f.lockstep_chain_round_trip_us
        );
    }
    if f.rt.mode.is_some_and(|m| m != RtMode::Off) {
        println!("  real time, probe         {}", probe::rt_summary(&f.rt));
        for (name, r) in &f.peer_rt {
            println!("  real time, {name:<13} {}", probe::rt_summary(r));
        }
    }
    Ok(())
}

/// `rollout bench-report`: prints the tables `ops::bench::report` wrote to `out/bench.md`.
pub fn bench(out: &Path, criterion: &Path) -> Result<()> {
    print!("{}", ops::bench::report(out, criterion)?);
    Ok(())
}

/// `rollout soak-report`: prints the report, draws `soak.svg/png`, fails if the soak did.
pub fn soak(out: &Path, scenario: &Path, launch_status: i32) -> Result<()> {
    let r = ops::soak::report(out, scenario, launch_status)?;
    print!("{}", r.markdown);
    plot::save_time_history(&r.figure, &out.join("soak"))?;
    if !r.verdict.failures.is_empty() {
        bail!("soak failed: {}", r.verdict.failures.join("; "));
    }
    Ok(())
}

/// `rollout chaos-report`: prints the report, draws `chaos.svg/png`, fails if the soak did.
pub fn chaos(out: &Path, scenario: &Path, set: &[String], launch_status: i32) -> Result<()> {
    let r = ops::chaos::report(out, scenario, set, launch_status)?;
    print!("{}", r.markdown);
    plot::save_time_history(&r.figure, &out.join("chaos"))?;
    if !r.verdict.failures.is_empty() {
        bail!("chaos soak failed: {}", r.verdict.failures.join("; "));
    }
    Ok(())
}
