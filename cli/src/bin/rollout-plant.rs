//! `rollout-plant`: the fixed-rate plant process (see `runtime::programs::plant`).

use clap::Parser;
use runtime::programs::{self, plant::PlantArgs};

fn main() -> std::process::ExitCode {
    runtime::init_logging("info");
    let args = PlantArgs::parse();
    programs::exit("rollout-plant", programs::plant::run(&args))
}
