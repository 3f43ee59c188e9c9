//! `pilot-human`: a person flies the rollout from the terminal or a gamepad; the same
//! arguments as `pilot`, so `scripts/launch.sh SCENARIO --pilot pilot-human` starts it (see
//! the `human` crate).

use clap::Parser;
use ipc::programs::{self, PeerArgs};

fn main() -> std::process::ExitCode {
    // Warnings only: the display owns the terminal (logs go to the same one).
    ipc::init_logging("warn");
    let args = PeerArgs::parse();
    programs::exit("pilot-human", human::run("pilot-human", &args))
}
