//! Two hosts on one machine for the remote-pilot tests: a network namespace per side (the
//! plant's, the pilot's) and one in the middle (the relay's), joined by veth pairs with
//! addresses of 198.18.0.0/15 only, the benchmarking range; each side's processes run in a
//! mount namespace of their own with a private /dev/shm and /tmp/iceoryx2 (the directories
//! iceoryx2 keeps its shared memory and its service and node files in: its config's
//! `root_path` and the shared-memory directory), so iceoryx2 cannot reach across, and nothing
//! else is hidden: a checkout under /tmp stays visible to both hosts. The link's delay, jitter and cuts come from [`Relay`], a TCP relay of the tests' own
//! in the middle namespace (this kernel has no netem), and from taking the middle link down.
//! Everything is removed when the [`Hosts`] is dropped, also when a test fails.

use std::io::{Read, Write};
use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4, TcpListener, TcpStream};
use std::process::Command;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::time::{Duration, Instant};

use crate::Guarded;

/// The plant's host address (on its link to the relay).
pub const PLANT_ADDR: Ipv4Addr = Ipv4Addr::new(198, 18, 1, 2);
/// The relay's address on the plant's link.
pub const RELAY_PLANT_SIDE: Ipv4Addr = Ipv4Addr::new(198, 18, 1, 1);
/// The relay's address on the pilot's link: where the pilot's host connects.
pub const RELAY_PILOT_SIDE: Ipv4Addr = Ipv4Addr::new(198, 18, 2, 1);
/// The pilot's host address.
pub const PILOT_ADDR: Ipv4Addr = Ipv4Addr::new(198, 18, 2, 2);

/// The directories iceoryx2 0.10 keeps its state in on Linux, each host's own: its shared
/// memory (`SHARED_MEMORY_DIRECTORY` of iceoryx2-pal-configuration) and its root path
/// (`ICEORYX2_ROOT_PATH`, the config's `global.root-path`: services and nodes). A run writes
/// nothing else under /tmp.
pub const ICEORYX2_DIRS: [&str; 2] = ["/dev/shm", "/tmp/iceoryx2"];

/// Whether an address is one these tests may use: loopback or 198.18.0.0/15.
pub fn allowed(ip: Ipv4Addr) -> bool {
    ip.is_loopback() || (ip.octets()[0] == 198 && (ip.octets()[1] & 0xfe) == 18)
}

fn ip(args: &[&str]) {
    let o = Command::new("ip")
        .args(args)
        .output_within(Duration::from_secs(30));
    assert!(
        o.status.success(),
        "ip {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Whether this process may create network namespaces (root, and `ip` and `unshare` there).
pub fn available() -> Result<(), String> {
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        return Err("the two-host tests need root (ip netns, mount namespaces)".into());
    }
    for tool in ["ip", "unshare"] {
        let on_path = std::env::var_os("PATH")
            .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(tool).is_file()));
        if !on_path {
            return Err(format!("no {tool} on PATH"));
        }
    }
    Ok(())
}

/// The three namespaces of a test and their links.
#[derive(Debug)]
pub struct Hosts {
    /// The plant's network namespace.
    pub plant: String,
    /// The relay's.
    pub relay: String,
    /// The pilot's.
    pub pilot: String,
}

impl Hosts {
    /// Creates the namespaces `rz<tag><pid><n>-{p,r,q}` and their links:
    /// plant 198.18.1.2/24 — 198.18.1.1 relay 198.18.2.1 — 198.18.2.2/24 pilot, each side
    /// routed to the other through the relay's addresses (the relay forwards nothing itself;
    /// [`Relay`] carries the bytes).
    pub fn create(tag: &str) -> Hosts {
        static N: AtomicU32 = AtomicU32::new(0);
        let base = format!(
            "rz{tag}{}x{}",
            std::process::id(),
            N.fetch_add(1, Ordering::SeqCst)
        );
        let h = Hosts {
            plant: format!("{base}-p"),
            relay: format!("{base}-r"),
            pilot: format!("{base}-q"),
        };
        for ns in [&h.plant, &h.relay, &h.pilot] {
            ip(&["netns", "add", ns]);
            ip(&["-n", ns, "link", "set", "lo", "up"]);
        }
        // The veths are made inside the namespaces, so no name is ever seen by the host.
        let link = |a_ns: &str, a: &str, a_ip: Ipv4Addr, b_ns: &str, b: &str, b_ip: Ipv4Addr| {
            ip(&[
                "-n", a_ns, "link", "add", a, "type", "veth", "peer", "name", b, "netns", b_ns,
            ]);
            for (ns, dev, addr) in [(a_ns, a, a_ip), (b_ns, b, b_ip)] {
                assert!(allowed(addr));
                ip(&["-n", ns, "addr", "add", &format!("{addr}/24"), "dev", dev]);
                ip(&["-n", ns, "link", "set", dev, "up"]);
            }
        };
        link(
            &h.plant,
            "vplant",
            PLANT_ADDR,
            &h.relay,
            "vrp",
            RELAY_PLANT_SIDE,
        );
        link(
            &h.pilot,
            "vpilot",
            PILOT_ADDR,
            &h.relay,
            "vrq",
            RELAY_PILOT_SIDE,
        );
        h
    }

    /// A command run on `ns`'s host: in its network namespace and a mount namespace of its
    /// own with a private /dev/shm and /tmp/iceoryx2 (see [`ICEORYX2_DIRS`]).
    pub fn on(&self, ns: &str, program: &std::path::Path) -> Command {
        let mut c = Command::new("ip");
        c.args([
            "netns",
            "exec",
            ns,
            "unshare",
            "-m",
            "--propagation",
            "private",
            "sh",
            "-c",
        ])
        .arg(format!(
            "mkdir -p {dirs} && for d in {dirs}; do mount -t tmpfs none \"$d\" || exit 1; done && exec \"$@\"",
            dirs = ICEORYX2_DIRS.join(" ")
        ))
        .arg("sh")
        .arg(program);
        c
    }

    /// Takes the relay's link to the plant down for `cut`, then up again.
    pub fn cut_plant_link(&self, cut: Duration) {
        ip(&["-n", &self.relay, "link", "set", "vrp", "down"]);
        std::thread::sleep(cut);
        ip(&["-n", &self.relay, "link", "set", "vrp", "up"]);
    }
}

impl Drop for Hosts {
    fn drop(&mut self) {
        for ns in [&self.plant, &self.relay, &self.pilot] {
            // Deleting a namespace deletes its veths.
            // At most 10 s each (a Proc still running when dropped is stopped); never a panic
            // here, where the test may already be unwinding.
            let mut del = Command::new("ip")
                .args(["netns", "del", ns])
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .start();
            let t0 = Instant::now();
            while del.try_wait().is_none() && t0.elapsed() < Duration::from_secs(10) {
                std::thread::sleep(Duration::from_millis(10));
            }
        }
    }
}

/// Moves the calling thread into the network namespace `ns`.
fn enter(ns: &str) {
    let f = std::fs::File::open(format!("/run/netns/{ns}")).expect("netns file");
    use std::os::fd::AsRawFd;
    // SAFETY: setns on an open namespace file; it changes this thread's namespace only.
    let r = unsafe { libc::setns(f.as_raw_fd(), libc::CLONE_NEWNET) };
    assert_eq!(r, 0, "setns {ns}: {}", std::io::Error::last_os_error());
}

/// The one-way delay of a relayed link: `delay` plus a uniform `0..jitter`, in order.
#[derive(Debug, Clone, Copy, Default)]
pub struct LinkDelay {
    /// Fixed one-way delay.
    pub delay: Duration,
    /// Extra delay, uniform in `0..jitter` per chunk (order kept: a chunk never overtakes).
    pub jitter: Duration,
}

/// A TCP relay in the middle namespace: accepts on the pilot's side and connects through to
/// the plant's, each direction delayed by a [`LinkDelay`].
#[derive(Debug)]
pub struct Relay {
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Relay {
    /// Starts relaying `RELAY_PILOT_SIDE:port` to `PLANT_ADDR:port` in `hosts.relay`.
    pub fn start(hosts: &Hosts, port: u16, delay: LinkDelay) -> Relay {
        let ns = hosts.relay.clone();
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let thread = std::thread::spawn(move || {
            enter(&ns);
            let listener =
                TcpListener::bind(SocketAddrV4::new(RELAY_PILOT_SIDE, port)).expect("relay binds");
            listener.set_nonblocking(true).expect("nonblocking");
            ready_tx.send(()).expect("ready");
            let upstream = SocketAddr::V4(SocketAddrV4::new(PLANT_ADDR, port));
            let mut seed = 0x9e37_79b9_7f4a_7c15u64 ^ u64::from(port);
            while !s.load(Ordering::Relaxed) {
                match listener.accept() {
                    Ok((down, _)) => {
                        let _ = down.set_nonblocking(false);
                        // Connected from this thread, in the relay's namespace.
                        match TcpStream::connect_timeout(&upstream, Duration::from_millis(500)) {
                            Ok(up) => {
                                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
                                pump(down, up, delay, seed, s.clone());
                            }
                            Err(_) => drop(down),
                        }
                    }
                    Err(_) => std::thread::sleep(Duration::from_millis(5)),
                }
            }
        });
        ready_rx
            .recv_timeout(Duration::from_secs(5))
            .expect("relay up");
        Relay {
            stop,
            thread: Some(thread),
        }
    }
}

impl Drop for Relay {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Both directions of one relayed connection, each a reader and a delaying writer.
fn pump(a: TcpStream, b: TcpStream, delay: LinkDelay, seed: u64, stop: Arc<AtomicBool>) {
    let _ = a.set_nodelay(true);
    let _ = b.set_nodelay(true);
    for (from, to, seed) in [
        (
            a.try_clone().expect("clone"),
            b.try_clone().expect("clone"),
            seed,
        ),
        (b, a, seed ^ 0xdead_beef),
    ] {
        let (tx, rx) = std::sync::mpsc::channel::<(Instant, Vec<u8>)>();
        let stop_r = stop.clone();
        let mut from = from;
        std::thread::spawn(move || {
            let mut rng = seed | 1;
            let mut last = Instant::now();
            let mut buf = vec![0u8; 64 * 1024];
            while !stop_r.load(Ordering::Relaxed) {
                let n = match from.read(&mut buf) {
                    Ok(0) | Err(_) => break,
                    Ok(n) => n,
                };
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                let extra = if delay.jitter.is_zero() {
                    Duration::ZERO
                } else {
                    Duration::from_nanos(rng % delay.jitter.as_nanos() as u64)
                };
                let at = (Instant::now() + delay.delay + extra).max(last);
                last = at;
                if tx.send((at, buf[..n].to_vec())).is_err() {
                    break;
                }
            }
            let _ = from.shutdown(std::net::Shutdown::Both);
        });
        let mut to = to;
        std::thread::spawn(move || {
            while let Ok((at, bytes)) = rx.recv() {
                let now = Instant::now();
                if at > now {
                    std::thread::sleep(at - now);
                }
                if to.write_all(&bytes).is_err() {
                    break;
                }
            }
            let _ = to.shutdown(std::net::Shutdown::Both);
        });
    }
}
