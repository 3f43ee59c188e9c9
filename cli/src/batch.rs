//! In-process batch mode: the plant, pilot and gust code linked into one loop, no IPC.
//! The loop is tick for tick the one the plant process runs in lockstep mode.

use std::path::Path;

use anyhow::{Context, Result};
use bridge::messages::{PlantState, WindSample};
use pilot_model::{Pilot, PilotConfig, PilotContext};
use plant::record;
use plant::run::{Runner, Summary};
use plant::scenario::Scenario;
use plant::wind::WindGenerator;

/// What a batch run produced.
pub struct BatchResult {
    /// The time-series CSV text.
    pub csv: String,
    /// The run summary.
    pub summary: Summary,
    /// Every recorded state message, in order.
    pub states: Vec<PlantState>,
}

/// Loads a scenario (with overrides) and its pilot.
pub fn load(path: &Path, overrides: &[String]) -> Result<(Scenario, PilotConfig)> {
    let sc = Scenario::load(path, overrides)?;
    let pilot = PilotConfig::load(&sc.pilot_path, &sc.pilot_overrides)?;
    Ok((sc, pilot))
}

/// Runs a scenario to its end in this process.
pub fn run(sc: &Scenario, pilot_cfg: &PilotConfig) -> Result<BatchResult> {
    run_with_context(sc, pilot_cfg, PilotContext::from_scenario(sc))
}

/// As [`run`], with the pilot told `ctx` about the aircraft instead of the truth (e.g. to
/// show what a pilot who believes the main gear is on the other side of the c.g. does).
pub fn run_with_context(
    sc: &Scenario,
    pilot_cfg: &PilotConfig,
    ctx: PilotContext,
) -> Result<BatchResult> {
    let mut runner = Runner::new(sc).with_context(|| format!("setting up {}", sc.name))?;
    let mut pilot = Pilot::new(pilot_cfg.clone(), ctx, sc.dt_s, 0);
    let mut wind = WindGenerator::new(sc.wind, sc.dt_s);
    let mut csv = record::header(runner.plant.gear_count());
    let mut states = Vec::new();
    while !runner.done() {
        let k = runner.tick();
        let published = runner.state_message();
        let cmd = pilot.command(&published);
        let w = wind.at_tick(k);
        runner.apply_wind(&WindSample {
            tick: k,
            seq: k,
            wind_x_fps: w.x,
            wind_y_fps: w.y,
            wind_z_fps: w.z,
            ..WindSample::default()
        });
        // A refused command leaves the previous controls in place; it is counted.
        let _ = runner.apply_command(&cmd);
        if runner.record_due() {
            let m = runner.state_message();
            record::push_row(&mut csv, &m);
            states.push(m);
        }
        runner.advance();
    }
    Ok(BatchResult {
        csv,
        summary: runner.summary(),
        states,
    })
}
