//! The Zenoh link of a bridge: its endpoint, its security (loopback only by default, TLS with
//! client certificates for any other address, or an explicit `--insecure`), the Zenoh
//! configuration built from them, and the count of TLS connections the listener refused.

use std::fmt;
use std::net::{IpAddr, SocketAddr};
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::RemoteError;

/// The transport of an endpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Protocol {
    /// Plain TCP.
    Tcp,
    /// TLS over TCP.
    Tls,
}

/// A Zenoh endpoint of this bridge: `tcp/IP:PORT` or `tls/IP:PORT`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Endpoint {
    /// The transport.
    pub protocol: Protocol,
    /// The address and port.
    pub addr: SocketAddr,
}

impl Endpoint {
    /// Parses `given`, naming `option` in the error.
    pub fn parse(option: &'static str, given: &str) -> Result<Self, RemoteError> {
        let err = |why: &str| RemoteError::Endpoint {
            option,
            given: given.to_string(),
            why: why.to_string(),
        };
        let (protocol, rest) = if let Some(r) = given.strip_prefix("tcp/") {
            (Protocol::Tcp, r)
        } else if let Some(r) = given.strip_prefix("tls/") {
            (Protocol::Tls, r)
        } else {
            return Err(err("the protocol must be tcp/ or tls/"));
        };
        let addr = SocketAddr::from_str(rest).map_err(|_| {
            err("the address must be an IP address and a port, IP:PORT or [IPv6]:PORT")
        })?;
        if addr.port() == 0 {
            return Err(err("the port must be 1..=65535"));
        }
        Ok(Endpoint { protocol, addr })
    }

    /// Whether the address is a loopback one (127.0.0.0/8, ::1).
    pub fn is_loopback(&self) -> bool {
        self.addr.ip().is_loopback()
    }
}

impl fmt::Display for Endpoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = match self.protocol {
            Protocol::Tcp => "tcp",
            Protocol::Tls => "tls",
        };
        write!(f, "{p}/{}", self.addr)
    }
}

/// Whether the bridge listens for the other side or connects to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Accept the other side's connection.
    Listen,
    /// Connect to the other side (and reconnect after a cut).
    Connect,
}

/// The files of mutual TLS: the CA both sides' certificates are signed by, and this side's
/// certificate and key.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TlsFiles {
    /// The root CA certificate (PEM) the other side's certificate must chain to.
    pub ca: PathBuf,
    /// This side's certificate (PEM).
    pub cert: PathBuf,
    /// This side's private key (PEM).
    pub key: PathBuf,
}

/// How the link is protected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Security {
    /// Plain TCP on loopback: nothing off the host can reach it.
    Loopback,
    /// TLS, both sides presenting a certificate of the CA.
    MutualTls,
    /// Plain TCP on a network address, explicitly allowed (`--insecure`).
    Insecure,
}

/// Everything about the link of one bridge.
#[derive(Debug, Clone)]
pub struct LinkOptions {
    /// Listen or connect.
    pub direction: Direction,
    /// Where.
    pub endpoint: Endpoint,
    /// The TLS files, for a `tls/` endpoint.
    pub tls: Option<TlsFiles>,
    /// Plain TCP on a non-loopback address allowed.
    pub insecure: bool,
    /// A silent link is closed after this long (Zenoh's lease), ms; keep-alives go 4 times
    /// as often.
    pub lease_ms: u64,
}

impl LinkOptions {
    /// Checks that the options fit together and says how the link is protected.
    pub fn security(&self) -> Result<Security, RemoteError> {
        let ep = self.endpoint;
        match (ep.protocol, &self.tls) {
            (Protocol::Tls, None) => Err(RemoteError::Security(format!(
                "{ep} is a TLS endpoint: give --tls-ca, --tls-cert and --tls-key"
            ))),
            (Protocol::Tls, Some(files)) => {
                for (opt, p) in [
                    ("--tls-ca", &files.ca),
                    ("--tls-cert", &files.cert),
                    ("--tls-key", &files.key),
                ] {
                    if !p.is_file() {
                        return Err(RemoteError::Option {
                            option: opt,
                            why: format!("no file {}", p.display()),
                        });
                    }
                }
                Ok(Security::MutualTls)
            }
            (Protocol::Tcp, Some(_)) => Err(RemoteError::Security(format!(
                "--tls-ca/--tls-cert/--tls-key are for a tls/ endpoint, but {ep} is plain TCP"
            ))),
            (Protocol::Tcp, None) if ep.is_loopback() => Ok(Security::Loopback),
            (Protocol::Tcp, None) if self.insecure => Ok(Security::Insecure),
            (Protocol::Tcp, None) => Err(RemoteError::Security(format!(
                "{ep} is not a loopback address: use tls/{} with --tls-ca, --tls-cert and --tls-key \
                 (mutual TLS), or --insecure for a closed test network",
                ep.addr
            ))),
        }
    }

    /// The Zenoh configuration of this link: a peer, no scouting (multicast or gossip: it
    /// talks to the one endpoint given and nothing else), listening on the endpoint or on
    /// nothing, connecting with retries forever, the lease, and mutual TLS.
    pub fn zenoh_config(&self) -> Result<zenoh::Config, RemoteError> {
        self.security()?;
        let mut c = zenoh::Config::default();
        let mut set = |key: &str, value: String| {
            c.insert_json5(key, &value)
                .map_err(|e| RemoteError::Zenoh(format!("config {key}={value}: {e}")))
        };
        let ep = format!("{:?}", self.endpoint.to_string());
        set("mode", "\"peer\"".into())?;
        set("scouting/multicast/enabled", "false".into())?;
        set("scouting/gossip/enabled", "false".into())?;
        set("adminspace/enabled", "false".into())?;
        set("transport/link/tx/lease", self.lease_ms.to_string())?;
        set("transport/link/tx/keep_alive", "4".into())?;
        match self.direction {
            Direction::Listen => {
                set("listen/endpoints", format!("[{ep}]"))?;
                set("connect/endpoints", "[]".into())?;
                set("listen/timeout_ms", "0".into())?;
                set("listen/exit_on_failure", "true".into())?;
            }
            Direction::Connect => {
                set("listen/endpoints", "[]".into())?;
                set("connect/endpoints", format!("[{ep}]"))?;
                set("connect/timeout_ms", "-1".into())?;
                set("connect/exit_on_failure", "false".into())?;
                set(
                    "connect/retry",
                    "{period_init_ms: 50, period_max_ms: 200, period_increase_factor: 2}".into(),
                )?;
            }
        }
        if let Some(f) = &self.tls {
            let path = |p: &Path| format!("{:?}", p.display().to_string());
            set("transport/link/tls/root_ca_certificate", path(&f.ca))?;
            set("transport/link/tls/enable_mtls", "true".into())?;
            set("transport/link/tls/verify_name_on_connect", "true".into())?;
            let (cert, key) = match self.direction {
                Direction::Listen => ("listen_certificate", "listen_private_key"),
                Direction::Connect => ("connect_certificate", "connect_private_key"),
            };
            set(&format!("transport/link/tls/{cert}"), path(&f.cert))?;
            set(&format!("transport/link/tls/{key}"), path(&f.key))?;
        }
        Ok(c)
    }
}

/// TLS connections the listener refused (a failed handshake: no certificate, or one not of the
/// CA), counted from the warning Zenoh's TLS listener logs for each ([`RefusalCounter`]).
pub static TLS_REFUSED: AtomicU64 = AtomicU64::new(0);

/// A `tracing` layer that counts the TLS listener's refusals into [`TLS_REFUSED`] (Zenoh
/// reports a refused handshake only as a warning of `zenoh_link_tls`).
#[derive(Debug, Default, Clone, Copy)]
pub struct RefusalCounter;

impl<S: tracing::Subscriber> tracing_subscriber::Layer<S> for RefusalCounter {
    fn on_event(
        &self,
        event: &tracing::Event<'_>,
        _ctx: tracing_subscriber::layer::Context<'_, S>,
    ) {
        let m = event.metadata();
        if *m.level() == tracing::Level::WARN && m.target().starts_with("zenoh_link_tls") {
            let n = TLS_REFUSED.fetch_add(1, Ordering::Relaxed) + 1;
            eprintln!(
                "rollout-zenoh: refused a TLS connection (no valid client certificate); {n} refused so far"
            );
        }
    }
}

/// Whether an address is one the tests may use: loopback or 198.18.0.0/15.
pub fn is_test_address(ip: IpAddr) -> bool {
    match ip {
        IpAddr::V4(v4) => {
            v4.is_loopback() || (v4.octets()[0] == 198 && (v4.octets()[1] & 0xfe) == 18)
        }
        IpAddr::V6(v6) => v6.is_loopback(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(ep: &str, tls: bool, insecure: bool) -> LinkOptions {
        LinkOptions {
            direction: Direction::Listen,
            endpoint: Endpoint::parse("--listen", ep).unwrap(),
            tls: tls.then(|| TlsFiles {
                ca: "/nonexistent/ca.pem".into(),
                cert: "/nonexistent/c.pem".into(),
                key: "/nonexistent/k.pem".into(),
            }),
            insecure,
            lease_ms: 1000,
        }
    }

    #[test]
    fn endpoints_parse_or_say_what_is_wrong() {
        let e = Endpoint::parse("--listen", "tcp/127.0.0.1:7447").unwrap();
        assert_eq!(e.to_string(), "tcp/127.0.0.1:7447");
        assert!(e.is_loopback());
        assert_eq!(
            Endpoint::parse("--connect", "tls/[::1]:9")
                .unwrap()
                .protocol,
            Protocol::Tls
        );
        for (bad, says) in [
            ("udp/1.2.3.4:5", "tcp/ or tls/"),
            ("tcp/localhost:7447", "IP address"),
            ("tcp/1.2.3.4", "IP address"),
            ("tcp/1.2.3.4:0", "port"),
        ] {
            let m = Endpoint::parse("--listen", bad).unwrap_err().to_string();
            assert!(m.contains(says) && m.contains("--listen"), "{bad}: {m}");
        }
    }

    #[test]
    fn only_loopback_goes_without_tls_unless_insecure() {
        assert_eq!(
            opts("tcp/127.0.0.1:1", false, false).security().unwrap(),
            Security::Loopback
        );
        let m = opts("tcp/198.18.1.2:1", false, false)
            .security()
            .unwrap_err()
            .to_string();
        assert!(
            m.contains("--insecure") && m.contains("tls/198.18.1.2:1"),
            "{m}"
        );
        assert_eq!(
            opts("tcp/198.18.1.2:1", false, true).security().unwrap(),
            Security::Insecure
        );
        let m = opts("tls/198.18.1.2:1", false, false)
            .security()
            .unwrap_err()
            .to_string();
        assert!(m.contains("--tls-ca"), "{m}");
        let m = opts("tls/198.18.1.2:1", true, false)
            .security()
            .unwrap_err()
            .to_string();
        assert!(m.contains("--tls-ca") && m.contains("no file"), "{m}");
        let m = opts("tcp/127.0.0.1:1", true, false)
            .security()
            .unwrap_err()
            .to_string();
        assert!(m.contains("plain TCP"), "{m}");
        assert!(opts("tcp/127.0.0.1:1", false, false).zenoh_config().is_ok());
    }

    #[test]
    fn test_addresses_are_loopback_and_the_benchmarking_range_only() {
        for ok in ["127.0.0.1", "198.18.0.1", "198.19.255.254", "::1"] {
            assert!(is_test_address(ok.parse().unwrap()), "{ok}");
        }
        for no in ["198.20.0.1", "198.17.0.1", "10.0.0.1", "192.168.1.1"] {
            assert!(!is_test_address(no.parse().unwrap()), "{no}");
        }
    }
}
