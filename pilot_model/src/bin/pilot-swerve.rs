//! `pilot-swerve`: the pilot-model process closing the swerve loops (see `common::Variant::Swerve`).

#[allow(dead_code)]
mod common;

fn main() -> std::process::ExitCode {
    common::pilot_main("pilot-swerve", common::Variant::Swerve)
}
