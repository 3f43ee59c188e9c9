//! `pilot-locked`: the pilot-model process closing the locked loops (see `common::Variant::Locked`).

#[allow(dead_code)]
mod common;

fn main() -> std::process::ExitCode {
    common::pilot_main("pilot-locked", common::Variant::Locked)
}
