//! The rollout runtime over iceoryx2: what a run's processes need beyond the transport-free
//! core ([`runtime`]), which links no transport.
//!
//! - [`peers`]: the plant's side of the run's services, [`peers::IpcPeers`], the core's
//!   [`runtime::tick::Peers`] over iceoryx2 (the pilot and the gust as other processes);
//! - [`answer`]: the loop of a peer process (pilot, gust, any answering client in Rust);
//! - [`programs`]: the `rollout-plant`, `pilot` and `gust` processes, their clap arguments
//!   ([`args`]: the clap forms of the core's option values);
//! - [`rt`]: the real-time setup a process applies at start;
//! - [`replay`]: a run flown again by a pilot *program* over iceoryx2;
//! - [`error`]: [`IpcError`] and [`PeerError`], and the exit code each maps to;
//! - [`init_logging`]: a process's log to stderr.
#![deny(missing_docs)]

pub mod answer;
pub mod args;
pub mod error;
pub mod peers;
pub mod programs;
pub mod replay;
pub mod rt;

pub use error::{IpcError, PeerError};

/// Sets up logging to stderr (`RUST_LOG`, else `default_filter`), coloured only when stderr is
/// a terminal (a log written to a file or a pipe carries no ANSI escapes). The transport's own
/// log is quieted by `bridge` itself before its first call into iceoryx2.
pub fn init_logging(default_filter: &str) {
    use std::io::IsTerminal;
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| default_filter.into());
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .init();
}
