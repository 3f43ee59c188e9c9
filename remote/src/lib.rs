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

/// Catches SIGINT and SIGTERM from the start (before any iceoryx2 node exists, which installs
/// its own handler), so that every loop of the bridge sees a stop request ([`stop_requested`],
/// [`stop_signalled`]).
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

/// True once a stop signal reached this process, as far as [`install_stop_handler`]'s handler
/// saw it (for the loops that have no iceoryx2 node yet).
pub fn stop_signalled() -> bool {
    STOP.load(Ordering::Relaxed)
}

/// True once SIGINT or SIGTERM has reached this process. iceoryx2 reports a signal once, to
/// whichever thread looks first; this keeps it for every thread of the bridge.
pub fn stop_requested(
    node: &bridge::iceoryx2::prelude::Node<bridge::iceoryx2::prelude::ipc::Service>,
) -> bool {
    if STOP.load(Ordering::Relaxed) {
        return true;
    }
    let now = bridge::termination_requested(node);
    if now {
        STOP.store(true, Ordering::Relaxed);
    }
    now
}
