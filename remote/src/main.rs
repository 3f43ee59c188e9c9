//! `rollout-zenoh`: the bridge between a host's iceoryx2 and Zenoh (`bridge`), and the bare
//! Zenoh ping-pong of the same link (`ping`, `pong`).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use bridge::{DeliveryMode, Role, RunNamespace};
use clap::{Args, Parser, Subcommand, ValueEnum};
use rollout_zenoh::hello::{Hello, scenario_digest};
use rollout_zenoh::link::{Direction, Endpoint, LinkOptions, RefusalCounter, Security, TlsFiles};
use rollout_zenoh::{RemoteError, ping, plant_side, remote_side};
use tracing_subscriber::EnvFilter;
use tracing_subscriber::layer::SubscriberExt;
use tracing_subscriber::util::SubscriberInitExt;

#[derive(Debug, Parser)]
#[command(
    name = "rollout-zenoh",
    about = "Carries one run's services between this host's iceoryx2 and Zenoh"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Carry a run: on the plant's host (--side plant --remote pilot) or on the remote host
    /// (--side pilot, gust or pilot,gust).
    Bridge(BridgeArgs),
    /// The bare Zenoh round trip to a `pong` on the other side (prints JSON).
    Ping(PingArgs),
    /// Echo every ping until the ping side ends.
    Pong(PongArgs),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Mode {
    Realtime,
    Lockstep,
}

#[derive(Debug, Args)]
struct LinkArgs {
    /// Listen on this endpoint (tcp/IP:PORT, or tls/IP:PORT with the --tls files).
    #[arg(long, conflicts_with = "connect", required_unless_present = "connect")]
    listen: Option<String>,
    /// Connect to this endpoint, retrying until it answers and after a cut.
    #[arg(long)]
    connect: Option<String>,
    /// Root CA certificate (PEM) of mutual TLS.
    #[arg(long)]
    tls_ca: Option<PathBuf>,
    /// This side's certificate (PEM), signed by the CA.
    #[arg(long)]
    tls_cert: Option<PathBuf>,
    /// This side's private key (PEM).
    #[arg(long)]
    tls_key: Option<PathBuf>,
    /// Allow plain TCP on a non-loopback address (a closed test network only).
    #[arg(long)]
    insecure: bool,
    /// A silent link is closed after this many ms (Zenoh's lease; 100..=60000).
    #[arg(long, default_value_t = 500)]
    lease_ms: u64,
}

impl LinkArgs {
    fn options(&self) -> Result<LinkOptions, RemoteError> {
        let (direction, option, given) = match (&self.listen, &self.connect) {
            (Some(l), _) => (Direction::Listen, "--listen", l),
            (None, Some(c)) => (Direction::Connect, "--connect", c),
            (None, None) => {
                return Err(RemoteError::Option {
                    option: "--listen/--connect",
                    why: "one of the two is needed".into(),
                });
            }
        };
        if !(100..=60_000).contains(&self.lease_ms) {
            return Err(RemoteError::Option {
                option: "--lease-ms",
                why: format!("{} is outside 100..=60000", self.lease_ms),
            });
        }
        let tls = match (&self.tls_ca, &self.tls_cert, &self.tls_key) {
            (None, None, None) => None,
            (Some(ca), Some(cert), Some(key)) => Some(TlsFiles {
                ca: ca.clone(),
                cert: cert.clone(),
                key: key.clone(),
            }),
            _ => {
                return Err(RemoteError::Option {
                    option: "--tls-ca/--tls-cert/--tls-key",
                    why: "give all three or none".into(),
                });
            }
        };
        let link = LinkOptions {
            direction,
            endpoint: Endpoint::parse(option, given)?,
            tls,
            insecure: self.insecure,
            lease_ms: self.lease_ms,
        };
        if link.security()? == Security::Insecure {
            tracing::warn!(
                "{} is plain TCP on a network address (--insecure): anyone who reaches it can join the run",
                link.endpoint
            );
        }
        Ok(link)
    }
}

#[derive(Debug, Args)]
struct BridgeArgs {
    /// plant (the plant's host), or the roles this remote host runs: pilot, gust, pilot,gust.
    #[arg(long)]
    side: String,
    /// On the plant's side: the roles that come from the network (pilot, gust, pilot,gust).
    #[arg(long)]
    remote: Option<String>,
    /// Scenario file (the same, with the same --set, on both hosts).
    #[arg(long)]
    scenario: PathBuf,
    /// Run id: the iceoryx2 namespace and the Zenoh keys of the run.
    #[arg(long)]
    run_id: String,
    /// realtime or lockstep.
    #[arg(long, value_enum, default_value = "realtime")]
    mode: Mode,
    /// Scenario overrides, KEY=VALUE.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    #[command(flatten)]
    link: LinkArgs,
    /// Where to write zenoh_<side>.json.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Plant side: an answer more than this many ticks behind the newest state is late.
    #[arg(long, default_value_t = 5)]
    slow_ticks: u64,
    /// A file written once the link is up (for the launcher): on the plant's side when every
    /// remote peer is up, on a remote host when the plant's bridge accepted the hello.
    #[arg(long)]
    ready_file: Option<PathBuf>,
    /// Remote side: how long to wait for the plant's bridge to answer the hello, s (0: no limit).
    #[arg(long, default_value_t = 120)]
    hello_timeout_s: u64,
}

fn roles(option: &'static str, list: &str) -> Result<Vec<Role>, RemoteError> {
    let mut out = Vec::new();
    for r in list.split(',') {
        out.push(match r {
            "pilot" => Role::Pilot,
            "gust" => Role::Gust,
            other => {
                return Err(RemoteError::Option {
                    option,
                    why: format!("{other:?} is not a role that can be remote; allowed: pilot, gust, pilot,gust"),
                });
            }
        });
    }
    out.dedup();
    Ok(out)
}

fn bridge_run(a: &BridgeArgs) -> Result<(), RemoteError> {
    let ns = RunNamespace::new(&a.run_id)?;
    let (mode, delivery) = match a.mode {
        Mode::Realtime => ("realtime", DeliveryMode::RealTime),
        Mode::Lockstep => ("lockstep", DeliveryMode::Lockstep),
    };
    let digest = scenario_digest(&a.scenario, &a.set)?;
    let link = a.link.options()?;
    if let Some(out) = &a.out {
        std::fs::create_dir_all(out).map_err(|source| RemoteError::Io {
            path: out.clone(),
            source,
        })?;
    }
    if a.side == "plant" {
        let remote = roles(
            "--remote",
            a.remote.as_deref().ok_or(RemoteError::Option {
                option: "--remote",
                why: "the plant's side needs the roles that come from the network: pilot, gust or pilot,gust".into(),
            })?,
        )?;
        let args = plant_side::PlantSideArgs {
            hello: Hello::new(ns.run_id(), digest, mode, &remote),
            ns,
            mode: delivery,
            remote,
            link,
            slow_ticks: a.slow_ticks,
            out: a.out.clone(),
            ready_file: a.ready_file.clone(),
        };
        let r = plant_side::run(&args)?;
        tracing::info!(
            states = r.states,
            commands = r.commands,
            winds = r.winds,
            link_cuts = r.link_cuts,
            "plant side done"
        );
    } else {
        if a.remote.is_some() {
            return Err(RemoteError::Option {
                option: "--remote",
                why: "is for --side plant; on a remote host --side names its roles".into(),
            });
        }
        let here = roles("--side", &a.side).map_err(|_| RemoteError::Option {
            option: "--side",
            why: format!("{:?}: allowed: plant, pilot, gust, pilot,gust", a.side),
        })?;
        let args = remote_side::RemoteSideArgs {
            hello: Hello::new(ns.run_id(), digest, mode, &here),
            ns,
            mode: delivery,
            roles: here,
            link,
            hello_timeout_s: a.hello_timeout_s,
            out: a.out.clone(),
            ready_file: a.ready_file.clone(),
        };
        let r = remote_side::run(&args)?;
        tracing::info!(
            states = r.states,
            commands = r.commands,
            winds = r.winds,
            link_cuts = r.link_cuts,
            "remote side done"
        );
    }
    Ok(())
}

#[derive(Debug, Args)]
struct PingArgs {
    #[command(flatten)]
    link: LinkArgs,
    /// Round trips measured.
    #[arg(long, default_value_t = 10_000)]
    count: u64,
    /// Round trips before those measured.
    #[arg(long, default_value_t = 500)]
    warmup: u64,
    /// Payload bytes (default: a PlantState's size, 1776).
    #[arg(long, default_value_t = size_of::<bridge::messages::PlantState>())]
    size_bytes: usize,
}

#[derive(Debug, Args)]
struct PongArgs {
    #[command(flatten)]
    link: LinkArgs,
    /// Stop after this many seconds without a ping.
    #[arg(long, default_value_t = 60)]
    idle_s: u64,
}

/// An error and its sources on one line.
fn chain(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let t = s.to_string();
        if !text.contains(&t) {
            text.push_str(": ");
            text.push_str(&t);
        }
        source = s.source();
    }
    text
}

fn run(cli: &Cli) -> Result<(), RemoteError> {
    match &cli.command {
        Command::Bridge(a) => bridge_run(a),
        Command::Ping(a) => {
            let r = ping::ping(&a.link.options()?, a.count, a.warmup, a.size_bytes)?;
            println!("{}", serde_json::to_string(&r)?);
            Ok(())
        }
        Command::Pong(a) => {
            let n = ping::pong(&a.link.options()?, Duration::from_secs(a.idle_s))?;
            tracing::info!(echoed = n, "pong done");
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let filter = EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| EnvFilter::new(
            "info,zenoh=warn,zenoh::net::routing=error,zenoh::net::runtime::orchestrator=error,zenoh_link_tls=warn",
        ));
    tracing_subscriber::registry()
        .with(filter)
        .with(
            tracing_subscriber::fmt::layer()
                .with_writer(std::io::stderr)
                .with_ansi(false),
        )
        .with(RefusalCounter)
        .init();
    let cli = Cli::parse();
    rollout_zenoh::install_stop_handler();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rollout-zenoh: error: {}", chain(&e));
            ExitCode::from(e.exit_code())
        }
    }
}
