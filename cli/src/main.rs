//! `rollout`: the command line of the landing-rollout simulator (the commands are in
//! `rollout::commands`). Exit code 2 means bad input (a config or argument error); 1 any other
//! failure.

use std::process::ExitCode;

use clap::Parser;
use rollout::commands::{self, Cli};

fn main() -> ExitCode {
    // Die quietly on a closed pipe (`rollout sweep ... | head`), as command-line tools do.
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    ipc::init_logging("error");
    let cli = Cli::parse();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rollout: error: {e:#}");
            ExitCode::from(runtime::error::exit_code(e.chain()))
        }
    }
}
