//! Command line and glue shared by the pilot and gust binaries.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use bridge::messages::{PilotCommand, WindSample};
use bridge::services::{DeliveryMode, Role};
use clap::{Parser, ValueEnum};
use pilot_model::process::{PeerOptions, answer_states};
use pilot_model::{Pilot, PilotConfig, PilotContext};
use plant::scenario::Scenario;
use plant::wind::WindGenerator;

/// Transport mode, as the plant runs it.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Mode {
    /// Fixed-rate plant; never block.
    Realtime,
    /// The plant waits for every answer.
    Lockstep,
}

/// The command line of a peer process.
#[derive(Debug, Parser)]
pub struct PeerCli {
    /// Scenario file.
    #[arg(long)]
    pub scenario: PathBuf,
    /// Run id: the iceoryx2 namespace shared with the plant.
    #[arg(long)]
    pub run_id: String,
    /// Transport mode.
    #[arg(long, value_enum, default_value = "realtime")]
    pub mode: Mode,
    /// Directory for timing_<role>.json.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Scenario overrides, KEY=VALUE (as for `rollout simulate`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Plant silence longer than this is a fault, ms.
    #[arg(long, default_value_t = 2000)]
    pub timeout_ms: u64,
}

impl PeerCli {
    fn options(&self, binary: &str) -> PeerOptions {
        PeerOptions {
            run_id: self.run_id.clone(),
            mode: match self.mode {
                Mode::Realtime => DeliveryMode::RealTime,
                Mode::Lockstep => DeliveryMode::Lockstep,
            },
            timeout: Duration::from_millis(self.timeout_ms),
            out: self.out.clone(),
            binary: binary.to_string(),
        }
    }
}

/// Which loops a pilot binary closes; the gains come from the scenario's pilot file.
#[derive(Debug, Clone, Copy)]
pub enum Variant {
    /// Rudder locked, wings and pitch held.
    Locked,
    /// Adds the rudder loop to the centerline.
    Centerline,
    /// Adds bank-into-swerve.
    Swerve,
}

fn init_logs() {
    bridge::services::quiet_transport_logs();
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info".into()),
        )
        .with_writer(std::io::stderr)
        .init();
}

fn exit(binary: &str, r: Result<()>) -> ExitCode {
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{binary}: error: {e:#}");
            ExitCode::from(plant::config::exit_code(e.chain()))
        }
    }
}

/// Runs a pilot process of one variant.
pub fn pilot_main(binary: &str, variant: Variant) -> ExitCode {
    init_logs();
    let cli = PeerCli::parse();
    exit(binary, run_pilot(binary, variant, &cli))
}

fn run_pilot(binary: &str, variant: Variant, cli: &PeerCli) -> Result<()> {
    let sc = Scenario::load(&cli.scenario, &cli.set)?;
    let mut cfg = PilotConfig::load(&sc.pilot_path, &sc.pilot_overrides)?;
    cfg.rudder.centerline = !matches!(variant, Variant::Locked);
    cfg.swerve.enabled = matches!(variant, Variant::Swerve);
    let mut pilot = Pilot::new(
        cfg,
        PilotContext::from_scenario(&sc),
        sc.dt_s,
        std::process::id(),
    );
    let report =
        answer_states::<PilotCommand, _>(Role::Pilot, &cli.options(binary), |s| pilot.command(s))
            .with_context(|| format!("run {}", cli.run_id))?;
    tracing::info!(answered = report.answered, "{binary}: plant finished");
    Ok(())
}

/// Runs the crosswind-gust process.
pub fn gust_main(binary: &str) -> ExitCode {
    init_logs();
    let cli = PeerCli::parse();
    exit(binary, run_gust(binary, &cli))
}

fn run_gust(binary: &str, cli: &PeerCli) -> Result<()> {
    let sc = Scenario::load(&cli.scenario, &cli.set)?;
    let mut wind = WindGenerator::new(sc.wind, sc.dt_s);
    let mut seq = 0u64;
    let report = answer_states::<WindSample, _>(Role::Gust, &cli.options(binary), |s| {
        let w = wind.at_tick(s.tick);
        seq += 1;
        WindSample {
            tick: s.tick,
            seq: seq - 1,
            wind_x_fps: w.x,
            wind_y_fps: w.y,
            wind_z_fps: w.z,
            ..WindSample::default()
        }
    })
    .with_context(|| format!("run {}", cli.run_id))?;
    tracing::info!(answered = report.answered, "{binary}: plant finished");
    Ok(())
}
