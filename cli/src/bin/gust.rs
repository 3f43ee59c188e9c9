//! `gust`: the crosswind-gust process (see `runtime::programs::gust`).

use clap::Parser;
use runtime::programs::{self, PeerArgs};

fn main() -> std::process::ExitCode {
    runtime::init_logging("info");
    let args = PeerArgs::parse();
    programs::exit("gust", programs::gust::run("gust", &args))
}
