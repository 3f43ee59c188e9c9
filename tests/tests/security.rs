//! Security: the run's shared-memory segments and iceoryx2 files are accessible to their
//! owner only, and no process of the system opens a network socket.

use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::Stdio;
use std::time::Duration;

use rollout_tests::{Guarded, launch_cmd, out_dir, run_id, signal, wait_alive};

fn walk(dir: &Path, out: &mut Vec<(std::path::PathBuf, u32, bool)>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let Ok(md) = e.path().symlink_metadata() else {
            continue;
        };
        out.push((e.path(), md.permissions().mode() & 0o777, md.is_dir()));
        if md.is_dir() {
            walk(&e.path(), out);
        }
    }
}

/// Socket inodes of the TCP/UDP/raw tables (IPv4 and IPv6).
fn network_socket_inodes() -> Vec<String> {
    let mut v = Vec::new();
    for t in [
        "tcp", "tcp6", "udp", "udp6", "raw", "raw6", "udplite", "udplite6",
    ] {
        if let Ok(text) = std::fs::read_to_string(format!("/proc/net/{t}")) {
            for l in text.lines().skip(1) {
                if let Some(inode) = l.split_whitespace().nth(9) {
                    v.push(inode.to_string());
                }
            }
        }
    }
    v
}

fn sockets_of(pid: i32) -> Vec<String> {
    let mut v = Vec::new();
    if let Ok(rd) = std::fs::read_dir(format!("/proc/{pid}/fd")) {
        for e in rd.flatten() {
            if let Ok(t) = std::fs::read_link(e.path()) {
                let t = t.to_string_lossy().into_owned();
                if let Some(i) = t.strip_prefix("socket:[").and_then(|x| x.strip_suffix(']')) {
                    v.push(i.to_string());
                }
            }
        }
    }
    v
}

#[test]
fn shared_memory_is_owner_only_and_no_process_listens_on_the_network() {
    let id = run_id("sec");
    let out = out_dir(&id);
    let child = launch_cmd(
        "sgs_1_34_bank_into_swerve",
        &id,
        &out,
        &["--duration-s", "4"],
    )
    .stdout(Stdio::null())
    .stderr(Stdio::piped())
    .start();
    let nodes = wait_alive(&id, 3);
    std::thread::sleep(Duration::from_millis(300));

    let mut files = Vec::new();
    walk(Path::new("/dev/shm"), &mut files);
    walk(Path::new("/tmp/iceoryx2"), &mut files);
    let iox: Vec<_> = files
        .iter()
        .filter(|(p, _, _)| p.to_string_lossy().contains("iox2"))
        .collect();
    assert!(!iox.is_empty());
    for (p, mode, is_dir) in &iox {
        if *is_dir {
            // iceoryx2 creates its directories 0750; nothing in them is open to others.
            assert_eq!(
                mode & 0o007,
                0,
                "{} is open to others ({mode:o})",
                p.display()
            );
        } else {
            assert_eq!(
                mode & 0o077,
                0,
                "{} is readable or writable beyond its owner ({mode:o})",
                p.display()
            );
        }
    }

    let net = network_socket_inodes();
    for n in &nodes {
        let socks = sockets_of(n.pid);
        for s in &socks {
            assert!(
                !net.contains(s),
                "{} (pid {}) holds network socket {s}",
                n.name,
                n.pid
            );
        }
    }
    signal(child.id(), libc::SIGINT);
    let _ = child.wait_timeout(Duration::from_secs(60));
}
