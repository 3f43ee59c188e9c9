//! `rollout bench-report`: the benchmark tables of `scripts/bench.sh`. For each pass (`plain`:
//! no real-time settings; `rt`: the scenario's `[realtime]` table applied) every figure stands
//! beside its floor measured in the same pass, with the ratio, the target and a verdict.
//!
//! A pass directory holds `floor.json` (the clock probe, unpinned), `floor_cpu0.json` (the
//! probe on CPU 0, with the lockstep chain), `cyclictest.txt` (cyclictest's histogram beside
//! the probe's sleep loop), `lockstep/timing.json` and `realtime/timing.json`. A missing file
//! makes its rows "not measured" instead of failing the report.

//!
//! One job per file: [`parse`] (the files of a pass: JSON, criterion's estimates, cyclictest's
//! histogram, JSBSim's steps), [`rows`] (each figure judged against its floor) and [`markdown`]
//! (the tables and notes of bench.md). Here: the passes, the report, and the in-process RK4
//! step the soak report also uses.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{OpsError, Result};

mod markdown;
mod parse;
mod rows;

pub use parse::{Cyclictest, parse_cyclictest};

/// Plant steps per criterion iteration (`plant/benches/plant_step.rs`).
pub(crate) const STEPS_PER_ITERATION: f64 = 1000.0;
/// Batches (of [`RK4_BATCH_STEPS`]) in [`rk4_step_in_process_us`]; the median is kept.
const RK4_BATCHES: usize = 21;
/// RK4 steps per batch.
const RK4_BATCH_STEPS: u32 = 5_000;

/// One RK4 step of the scenario's plant in this process, us: the median of
/// [`RK4_BATCHES`] batches, each from the initial condition (the floor of the per-tick compute).
pub fn rk4_step_in_process_us(scenario: &Path) -> Result<f64> {
    let sc = runtime::scenario::Scenario::load(scenario, &[])?;
    let mut per_step: Vec<f64> = (0..RK4_BATCHES)
        .map(|_| -> Result<f64> {
            let mut plant = sc.plant().map_err(|source| OpsError::PlantSetup {
                scenario: sc.name.clone(),
                source,
            })?;
            let t0 = std::time::Instant::now();
            for _ in 0..RK4_BATCH_STEPS {
                plant.step(sc.dt_s);
            }
            Ok(t0.elapsed().as_secs_f64() * 1e6 / f64::from(RK4_BATCH_STEPS))
        })
        .collect::<Result<_>>()?;
    per_step.sort_by(f64::total_cmp);
    Ok(per_step[per_step.len() / 2])
}

/// The passes in `out`: `plain/` and `rt/`, or `out` itself as one plain pass (the layout of
/// earlier versions of `scripts/bench.sh`).
fn passes(out: &Path) -> Vec<(String, PathBuf)> {
    let found: Vec<(String, PathBuf)> = [("plain", "plain"), ("rt", "rt")]
        .into_iter()
        .map(|(n, d)| (n.to_string(), out.join(d)))
        .filter(|(_, d)| d.is_dir())
        .collect();
    if found.is_empty() && out.join("floor.json").is_file() {
        return vec![("plain".to_string(), out.to_path_buf())];
    }
    found
}

fn pass_title(name: &str) -> &'static str {
    match name {
        "rt" => "rt pass: the scenario's [realtime] table applied (`--rt try`)",
        _ => "plain pass: no real-time settings",
    }
}

/// Builds the tables from the files `scripts/bench.sh` wrote into `out` (criterion's from
/// `out/criterion` if bench.sh copied them there, else from `criterion`) and
/// writes `out/bench.md`; returns them (the command prints them).
pub fn report(out: &Path, criterion: &Path) -> Result<String> {
    let copied = out.join("criterion");
    let criterion = if copied.is_dir() { &copied } else { criterion };
    let list = passes(out);
    if list.is_empty() {
        return Err(OpsError::Data(format!(
            "{} holds no bench pass (plain/ or rt/ with floor.json): run scripts/bench.sh",
            out.display()
        )));
    }
    let rk4 = parse::rk4_step_us(criterion);
    let mut md = String::from("# Benchmarks\n\n");
    if let Ok(m) = std::fs::read_to_string(out.join("machine.txt")) {
        let _ = writeln!(md, "{}\n", m.trim());
    }
    md += "## In process (criterion, shared by both passes)\n\n";
    md += &markdown::inprocess_table(criterion);
    md += "\n## JSBSim beside the plant (same run)\n\n";
    md += &markdown::jsbsim_table(criterion, &parse::read_jsbsim(&out.join("jsbsim.json")));
    md += "\nJSBSim: `scripts/jsbsim_ground_roll.py` (Python bindings; only the `fdm.run()` loop \
           timed, 10,000 steps after a 1,000-step warm-up, 5 repeats; outputs and inputs off). \
           Plant: criterion's mean over 1,000 RK4 steps per iteration (batched: 1,000 steps of one \
           full batch of cases together, per case).\n";
    md += "\n## Sweeps: the scalar and the batched plant (same run)\n\n";
    md += &markdown::sweep_table(&parse::read_sweeps(&out.join("sweep.json")));
    for (name, dir) in list {
        let p = rows::Pass::load(&name, &dir);
        let _ = writeln!(md, "\n## {}\n", pass_title(&p.name));
        md += &markdown::table(&rows::pass_rows(&p, &rk4));
        md.push('\n');
        md += &markdown::pass_notes(&p);
        let _ = writeln!(
            md,
            "\n### {}: the plant with the viewer attached (the same real-time run again, `--view`)\n",
            p.name
        );
        md += &markdown::view_table(&p);
    }
    let path = out.join("bench.md");
    std::fs::write(&path, &md)
        .map_err(|e| OpsError::io(format!("writing {}", path.display()), e))?;
    Ok(md)
}
