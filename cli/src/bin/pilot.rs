//! `pilot`: the pilot-model process; its loops come from the scenario's pilot file (see
//! `ipc::programs::pilot`).

use clap::Parser;
use ipc::programs::{self, PeerArgs};

fn main() -> std::process::ExitCode {
    ipc::init_logging("info");
    let args = PeerArgs::parse();
    programs::exit("pilot", programs::pilot::run("pilot", &args))
}
