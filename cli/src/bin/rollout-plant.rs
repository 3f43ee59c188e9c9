//! `rollout-plant`: the fixed-rate plant process (see `ipc::programs::plant`).

use clap::Parser;
use ipc::programs::{self, plant::PlantArgs};

fn main() -> std::process::ExitCode {
    ipc::init_logging("info");
    let args = PlantArgs::parse();
    programs::exit("rollout-plant", programs::plant::run(&args))
}
