//! `gust`: the crosswind-gust process, publishing the scenario's wind keyed to plant ticks.

#[allow(dead_code)]
mod common;

fn main() -> std::process::ExitCode {
    common::gust_main("gust")
}
