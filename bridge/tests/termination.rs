//! The stop latch: a SIGTERM is kept whatever signal comes after it and whoever looks first.
//! Its own test binary: signals are the whole process's, and the latch is never cleared.

use bridge::{Role, RunNamespace};

fn raise(sig: libc::c_int) {
    // SAFETY: raise(3) on this process, whose handlers for these signals are installed.
    assert_eq!(unsafe { libc::raise(sig) }, 0);
}

#[test]
fn a_sigterm_followed_by_sigcont_and_a_look_by_iceoryx2_is_still_a_stop_request() {
    let ns = RunNamespace::new(&format!("latch{}", std::process::id())).unwrap();
    let node = bridge::create_node(&ns, Role::Plant).unwrap();
    assert!(!bridge::termination_requested(&node), "no signal yet");
    assert_eq!(bridge::termination_signal(), None);
    raise(libc::SIGCONT);
    assert!(!bridge::termination_requested(&node), "SIGCONT is no stop");
    // What a launcher's stop can come to: SIGTERM handled on one thread, then the SIGCONT sent
    // before it handled on another; iceoryx2 keeps only the last signal, so SIGCONT replaces
    // SIGTERM in its slot.
    let t = std::thread::spawn(|| raise(libc::SIGTERM));
    t.join().unwrap();
    raise(libc::SIGCONT);
    // iceoryx2 itself no longer sees the stop (its slot holds SIGCONT, and a look empties it)...
    assert!(node.wait(core::time::Duration::ZERO).is_ok());
    // ...the latch does, and keeps it.
    assert!(bridge::termination_latched());
    assert!(bridge::termination_requested(&node));
    assert!(bridge::termination_requested(&node));
    // ...with its number, for the exit code 128 + n.
    assert_eq!(bridge::termination_signal(), Some(libc::SIGTERM));
}
