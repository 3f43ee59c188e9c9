//! `pilot-centerline`: the pilot-model process closing the centerline loops (see `common::Variant::Centerline`).

#[allow(dead_code)]
mod common;

fn main() -> std::process::ExitCode {
    common::pilot_main("pilot-centerline", common::Variant::Centerline)
}
