//! The stop request (SIGINT or SIGTERM), kept until the process ends.
//!
//! iceoryx2 0.10 keeps the *last* signal of a process in one slot, overwritten by every signal
//! it catches (SIGCONT, SIGUSR1, ... as well) and emptied by each look (`Node::wait`, a WaitSet's
//! run) and by each shared-memory segment it creates. A SIGTERM can then be lost: a launcher
//! sends SIGCONT and SIGTERM to a process, the kernel hands them to two of its threads, and the
//! thread with SIGCONT runs its handler last. The plant then runs on to its end and is killed,
//! with no timing written. This module puts a handler of its own in front of iceoryx2's for
//! SIGINT and SIGTERM: it sets a flag that nothing clears, then calls iceoryx2's handler, so
//! iceoryx2's own termination handling (a WaitSet waking with a termination request) still works.

use core::sync::atomic::{AtomicBool, AtomicI32, AtomicUsize, Ordering};
use core::time::Duration;

use iceoryx2::prelude::*;

/// Set once SIGINT or SIGTERM has reached this process; never cleared.
static REQUESTED: AtomicBool = AtomicBool::new(false);
/// The first stop signal the latch's handler caught (0 before one).
static SIGNAL: AtomicI32 = AtomicI32::new(0);
/// The handlers [`catch_termination`] put itself in front of: SIGINT's, then SIGTERM's.
static CHAINED: [AtomicUsize; 2] = [AtomicUsize::new(0), AtomicUsize::new(0)];
const SIGNALS: [libc::c_int; 2] = [libc::SIGINT, libc::SIGTERM];

extern "C" fn on_termination(sig: libc::c_int) {
    REQUESTED.store(true, Ordering::SeqCst);
    let _ = SIGNAL.compare_exchange(0, sig, Ordering::SeqCst, Ordering::SeqCst);
    let Some(i) = SIGNALS.iter().position(|s| *s == sig) else {
        return;
    };
    let prev = CHAINED[i].load(Ordering::SeqCst);
    if prev != 0 {
        // SAFETY: `prev` is the plain handler that sigaction(2) reported for this signal before
        // ours (iceoryx2's, which only stores to an atomic); it takes the signal number.
        let f: extern "C" fn(libc::c_int) = unsafe { core::mem::transmute(prev) };
        f(sig);
    }
}

/// Installs the stop latch for SIGINT and SIGTERM, once per process, after iceoryx2's signal
/// handling (which `node`'s first look sets up, and which would replace a handler installed
/// before it). A stop signal that reached iceoryx2 before the latch was in place is kept too.
/// [`create_node`](crate::create_node) calls this.
pub(crate) fn catch_termination(node: &Node<ipc::Service>) {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The first look sets iceoryx2's handlers up, and reports a stop it already caught.
        if node.wait(Duration::ZERO).is_err() {
            REQUESTED.store(true, Ordering::SeqCst);
        }
        for (i, sig) in SIGNALS.into_iter().enumerate() {
            // SAFETY: sigaction(2) with valid pointers; the handler is async-signal-safe (two
            // atomic operations and the previous handler, itself one atomic store).
            unsafe {
                let mut old: libc::sigaction = core::mem::zeroed();
                if libc::sigaction(sig, core::ptr::null(), &mut old) != 0 {
                    continue;
                }
                // Only in front of a plain handler (iceoryx2's): the default action, an
                // ignored signal or a three-argument handler is not what this latch expects.
                let plain = old.sa_flags & libc::SA_SIGINFO == 0
                    && old.sa_sigaction != libc::SIG_DFL
                    && old.sa_sigaction != libc::SIG_IGN;
                if !plain {
                    tracing::debug!("signal {sig}: no iceoryx2 handler in place; no latch");
                    continue;
                }
                CHAINED[i].store(old.sa_sigaction, Ordering::SeqCst);
                let mut new = old;
                new.sa_sigaction = on_termination as *const () as usize;
                libc::sigaction(sig, &new, core::ptr::null_mut());
            }
        }
    });
}

/// True once SIGINT or SIGTERM has reached this process (and ever after), as far as this
/// process's latch has seen; for loops that hold no node.
pub fn termination_latched() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}

/// The stop signal (SIGINT or SIGTERM) that reached this process, the first if both did: `None`
/// before one, and when the only one reached iceoryx2 before the latch was in place (iceoryx2
/// keeps no number for it).
pub fn termination_signal() -> Option<i32> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        sig => Some(sig),
    }
}

/// True once SIGINT or SIGTERM has reached this process, and ever after. Loops poll this to
/// stop cleanly: iceoryx2 catches both signals for nodes created with its default signal
/// handling.
pub fn termination_requested(node: &Node<ipc::Service>) -> bool {
    if REQUESTED.load(Ordering::SeqCst) {
        return true;
    }
    let now = node.wait(Duration::ZERO).is_err();
    if now {
        REQUESTED.store(true, Ordering::SeqCst);
    }
    now
}
