//! `pilot`: the pilot-model process; its loops come from the scenario's pilot file (see
//! `runtime::programs::pilot`).

use clap::Parser;
use runtime::programs::{self, PeerArgs};

fn main() -> std::process::ExitCode {
    runtime::init_logging("info");
    let args = PeerArgs::parse();
    programs::exit("pilot", programs::pilot::run("pilot", &args))
}
