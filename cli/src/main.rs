//! `rollout`: the command line of the landing-rollout simulator (the commands are in
//! `rollout::commands`). Exit code 0 on success, 2 for bad input (a config, a range, a
//! missing or conflicting option), 1 for a run that failed, 128 + n when stopped by signal n
//! (`rollout::exit`).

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
    rollout::exit::finish(commands::run(cli))
}
