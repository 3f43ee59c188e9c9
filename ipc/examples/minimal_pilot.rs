//! A complete minimal pilot: "Write a pilot in 10 minutes: Rust" in `docs/wire.md`.
//!
//! It takes the arguments the launcher gives every peer (`--scenario --run-id --mode --out
//! --set ...`), joins the run's services with `bridge`'s QoS through `ipc::answer`, and
//! answers every plant state with rudder against the heading and the yaw rate, until the plant
//! flags the state FINISHED. Build and run:
//!
//! ```text
//! cargo build --release --example minimal_pilot
//! target/release/examples/minimal_pilot --scenario configs/scenarios/sgs_1_34_doublet.toml \
//!     --run-id demo --mode lockstep
//! ```

use std::process::ExitCode;

use bridge::Role;
use bridge::messages::{PilotCommand, PlantState};
use clap::Parser;
use ipc::answer::answer_states;
use ipc::programs::PeerArgs;
use runtime::rt::RtReport;

/// Rudder per radian of heading (nose right) and per rad/s of yaw rate: positive rudder yaws
/// the nose left, so a positive gain turns the nose back to the centerline.
const K_HEADING: f64 = 2.0;
const K_YAW_RATE_S: f64 = 0.5;

/// One command for one state: the tick echoed, the controls, everything else neutral.
/// `answer_states` numbers nothing: `seq` is ours; it stamps the echo and send times.
fn command(s: &PlantState, seq: u64) -> PilotCommand {
    PilotCommand {
        tick: s.tick,
        seq,
        rudder_rad: K_HEADING * s.heading_rad + K_YAW_RATE_S * s.r_rps,
        pilot_pid: std::process::id(),
        ..PilotCommand::default()
    }
}

fn main() -> ExitCode {
    let args = PeerArgs::parse();
    let mut seq = 0;
    let result = answer_states::<PilotCommand, _>(
        Role::Pilot,
        &args.options("minimal_pilot", RtReport::default()),
        |s| {
            let c = command(s, seq);
            seq += 1;
            c
        },
    );
    match result {
        Ok(report) => {
            eprintln!("minimal_pilot: answered {} states", report.answered);
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("minimal_pilot: error: {e}");
            ExitCode::FAILURE
        }
    }
}
