//! `gust`: the crosswind-gust process (see `ipc::programs::gust`).

use clap::Parser;
use ipc::programs::{self, PeerArgs};

fn main() -> std::process::ExitCode {
    ipc::init_logging("info");
    let args = PeerArgs::parse();
    programs::exit("gust", programs::gust::run("gust", &args))
}
