//! `rollout-zenoh`: one run's services carried between a host's iceoryx2 and Zenoh, so that a
//! pilot (or gust) runs on another host, unchanged, over its own local iceoryx2.
//!
//! On the plant's host ([`plant_side`]) the bridge subscribes to `PlantState` and puts every
//! sample on Zenoh; it takes `PilotCommand` (and `WindSample`) from Zenoh and publishes them on
//! the local services with their event notify, under a proxy node named as the remote peer
//! (`rollout-<run_id>-pilot`), exactly as a local pilot would. On the remote host
//! ([`remote_side`]) it does the reverse. The plant's tick stays shared memory only.
//!
//! Before anything is carried the two sides exchange a [`hello`] (scenario digest, wire
//! version, run id, mode, roles); a mismatch is refused with what differs. Liveliness tokens
//! ([`keys`]) tell a cut link from a dead remote peer from a slow link. [`link`] builds the
//! Zenoh configuration: loopback by default, TLS with client certificates (mTLS) for any
//! other address unless `--insecure`. [`ping`] is the bare Zenoh ping-pong of the same link.
#![deny(missing_docs)]

pub mod codec;
mod error;
pub mod hello;
pub mod keys;
pub mod link;
pub mod ping;
pub mod plant_side;
pub mod remote_side;
pub mod report;

pub use error::RemoteError;

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_stop_signal(_: libc::c_int) {
    STOP.store(true, Ordering::Relaxed);
}

/// Catches SIGINT and SIGTERM from the start, until the first iceoryx2 node replaces this
/// handler with its own (behind bridge's latch), so that every loop of the bridge sees a stop
/// request ([`stop_requested`], [`stop_signalled`]).
pub fn install_stop_handler() {
    for sig in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
        unsafe {
            let mut sa: libc::sigaction = std::mem::zeroed();
            sa.sa_sigaction = on_stop_signal as *const () as usize;
            libc::sigemptyset(&mut sa.sa_mask);
            libc::sigaction(sig, &sa, std::ptr::null_mut());
        }
    }
}

/// True once a stop signal reached this process: before its first iceoryx2 node, as
/// [`install_stop_handler`]'s handler saw it, after, as bridge's latch did (for the loops that
/// hold no node).
pub fn stop_signalled() -> bool {
    STOP.load(Ordering::Relaxed) || bridge::termination_latched()
}

/// True once SIGINT or SIGTERM has reached this process, before or after its first node.
pub fn stop_requested(
    node: &bridge::iceoryx2::prelude::Node<bridge::iceoryx2::prelude::ipc::Service>,
) -> bool {
    STOP.load(Ordering::Relaxed) || bridge::termination_requested(node)
}
