//! A pilot on another host: the run's services carried over Zenoh by `rollout-zenoh`. Each
//! side is a host of its own (`rollout_tests::netns`: a network namespace with addresses of
//! 198.18.0.0/15 and a private /dev/shm and /tmp/iceoryx2), the link between them a relay of
//! the tests' own (delay, jitter) that can be cut. The tests on two hosts need root
//! ([`needs_root`]); the ones on loopback run for everyone. These are tests of the `rollout-zenoh` package, which
//! builds the bridge; the other binaries are cli's, found beside it in the target directory
//! (`cargo test --workspace`, as `scripts/test.sh` runs it, builds both).

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use rollout_tests::netns::{self, Hosts, LinkDelay, Relay};
use rollout_tests::pty::Pty;
use rollout_tests::{Guarded, Proc, fault_count, json, root, run_id, scenario, target_dir};
use serde_json::Value;

const SCENARIO: &str = "sgs_1_34_bank_into_swerve";
const PORT: u16 = 7447;
const LISTEN: &str = "tcp/198.18.1.2:7447";
const CONNECT: &str = "tcp/198.18.2.1:7447";

/// The two-host tests one at a time: each runs a real-time plant, and two at once on a small
/// machine would measure each other.
static HOSTS: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    HOSTS.lock().unwrap_or_else(|e| e.into_inner())
}

/// The directory of the binaries: the bridge's, with cli's beside it.
fn bin_dir() -> PathBuf {
    rollout_tests::bins_beside(Path::new(env!("CARGO_BIN_EXE_rollout-zenoh")))
}

/// An output directory outside /tmp (each side's /tmp is its own).
fn out_dir(id: &str, side: &str) -> PathBuf {
    let d = target_dir().join("remote-tests").join(id).join(side);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("out dir");
    d
}

/// The launcher's command on `ns`'s host, for the shipped scenario `sc`.
fn launch_cmd_on(h: &Hosts, ns: &str, sc: &str, id: &str, out: &Path, args: &[&str]) -> Command {
    let mut c = h.on(ns, &root().join("scripts/launch.sh"));
    c.arg(scenario(sc))
        .args(["--run-id", id, "--out"])
        .arg(out)
        .args(args)
        .env("ROLLOUT_NO_BUILD", "1")
        .env("ROLLOUT_BIN_DIR", bin_dir())
        .env("CARGO_TARGET_DIR", target_dir())
        .env("RUST_LOG", "warn")
        .current_dir(root());
    c
}

/// The launcher on `ns`'s host, its output in OUT/launch.log.
fn launch_on(h: &Hosts, ns: &str, id: &str, out: &Path, args: &[&str]) -> Proc {
    launch_scenario_on(h, ns, SCENARIO, id, out, args)
}

/// [`launch_on`] for the shipped scenario `sc`.
fn launch_scenario_on(h: &Hosts, ns: &str, sc: &str, id: &str, out: &Path, args: &[&str]) -> Proc {
    let path = out.join("launch.log");
    let log = File::create(&path).expect("log");
    launch_cmd_on(h, ns, sc, id, out, args)
        .stdin(Stdio::null())
        .stdout(log.try_clone().expect("log"))
        .stderr(log)
        .start()
        .log(path)
}

/// Waits for a child at most `limit`; a child still running then is stopped (SIGTERM, then
/// SIGKILL to its process group) and the test fails, showing its log.
fn finish(c: Proc, limit: Duration) -> ExitStatus {
    c.wait_timeout(limit).status
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| format!("({}: {e})", p.display()))
}

fn assert_success(s: ExitStatus, what: &str, log: &Path) {
    assert!(s.success(), "{what} failed ({s}):\n{}", read(log));
}

/// A pilot-side bridge of the run `id` on the pilot's host, started by hand, that waits
/// `hello_timeout_s` for the plant's answer (its link options follow).
fn uninvited_bridge(h: &Hosts, id: &str, hello_timeout_s: &str) -> std::process::Command {
    let mut c = h.on(&h.pilot, &bin_dir().join("rollout-zenoh"));
    c.args(["bridge", "--side", "pilot", "--scenario"])
        .arg(scenario(SCENARIO))
        .args([
            "--run-id",
            id,
            "--mode",
            "lockstep",
            "--set",
            "duration_s=2",
        ])
        .args(["--hello-timeout-s", hello_timeout_s]);
    c
}

/// Both hosts' launchers must end well within 120 s (each one's `launch.log` shown if not).
fn finish_both(plant: Proc, pilot: Proc, plant_out: &Path, pilot_out: &Path) {
    for (g, out, what) in [
        (plant, plant_out, "the plant's host"),
        (pilot, pilot_out, "the pilot's host"),
    ] {
        let log = out.join("launch.log");
        assert_success(finish(g, Duration::from_secs(120)), what, &log);
    }
}

/// The plant's host and the pilot's, launched; both must finish within `limit`.
struct TwoHostRun {
    plant_out: PathBuf,
    pilot_out: PathBuf,
}

fn run_two_hosts(
    h: &Hosts,
    tag: &str,
    plant_args: &[&str],
    pilot_args: &[&str],
    during: impl FnOnce(&Path),
    limit: Duration,
) -> TwoHostRun {
    let id = run_id(tag);
    let plant_out = out_dir(&id, "plant");
    let pilot_out = out_dir(&id, "pilot");
    let plant = launch_on(h, &h.plant, &id, &plant_out, plant_args);
    let pilot = launch_on(h, &h.pilot, &id, &pilot_out, pilot_args);
    during(&plant_out);
    let (pl, ql) = (plant_out.join("launch.log"), pilot_out.join("launch.log"));
    let ps = finish(plant, limit);
    let qs = finish(pilot, limit);
    assert_success(ps, "the plant's host", &pl);
    assert_success(qs, "the pilot's host", &ql);
    TwoHostRun {
        plant_out,
        pilot_out,
    }
}

/// The plant's host listening and the pilot's connecting, plain TCP inside the test network.
const PLANT_SIDE: [&str; 5] = [
    "--remote",
    "pilot",
    "--zenoh-listen",
    LISTEN,
    "--zenoh-insecure",
];
const PILOT_SIDE: [&str; 5] = [
    "--only",
    "pilot",
    "--zenoh-connect",
    CONNECT,
    "--zenoh-insecure",
];

fn args<'a>(mode: &'a str, side: &'a [&'a str], extra: &'a [&'a str]) -> Vec<&'a str> {
    let mut v = vec!["--mode", mode];
    v.extend_from_slice(side);
    v.extend_from_slice(extra);
    v
}

fn u(v: &Value, key: &str) -> u64 {
    v[key].as_u64().unwrap_or_else(|| panic!("no {key} in {v}"))
}

/// Lockstep with `roles` on the other host: the in-process run's bytes.
fn lockstep_equals_the_in_process_run(roles: &str) {
    netns::available().expect("the two-host tests need root, ip and unshare");
    let _one = serial();
    let h = Hosts::create("ls");
    let _relay = Relay::start(&h, PORT, LinkDelay::default());
    let carried = if roles.contains("gust") {
        "winds"
    } else {
        "commands"
    };
    let set = ["--set", "wind.crosswind_fps=10", "--duration-s", "12"];
    let run = run_two_hosts(
        &h,
        "zls",
        &args(
            "lockstep",
            &[
                "--remote",
                roles,
                "--zenoh-listen",
                LISTEN,
                "--zenoh-insecure",
            ],
            &set,
        ),
        &args(
            "lockstep",
            &[
                "--only",
                roles,
                "--zenoh-connect",
                CONNECT,
                "--zenoh-insecure",
            ],
            &set,
        ),
        |_| {},
        Duration::from_secs(240),
    );
    let sim = run.plant_out.join("../simulate");
    let o = Command::new(bin_dir().join("rollout"))
        .arg("simulate")
        .arg(scenario(SCENARIO))
        .args([
            "--set",
            "wind.crosswind_fps=10",
            "--set",
            "duration_s=12",
            "--out",
        ])
        .arg(&sim)
        .output_within(Duration::from_secs(120));
    rollout_tests::assert_ok(&o);
    for f in ["timeseries.csv", "summary.json"] {
        let remote = std::fs::read(run.plant_out.join(f)).unwrap();
        let local = std::fs::read(sim.join(f)).unwrap();
        assert!(remote.len() > 100, "{f} is {} bytes", remote.len());
        assert!(
            remote == local,
            "{f} over the network differs from the in-process run"
        );
    }
    let z = json(&run.plant_out.join("zenoh_plant.json"));
    let states = u(&z, "states");
    // Every state answered (the last one too, if its answer was out before the bridge ended).
    let commands = u(&z, carried);
    assert!(
        commands == states || commands + 1 == states,
        "{commands} commands for {states} states: {z}"
    );
    assert_eq!(
        (
            u(&z, "hellos_accepted"),
            u(&z, "link_cuts"),
            u(&z, "unauthenticated")
        ),
        (1, 0, 0),
        "{z}"
    );
    let r = json(&run.pilot_out.join("zenoh_remote.json"));
    assert_eq!(u(&r, "states"), states, "{r}");
    for role in roles.split(',') {
        assert!(
            run.pilot_out.join(format!("timing_{role}.json")).is_file(),
            "{role}"
        );
    }
}

/// A CA, a certificate for the plant's bridge (the addresses it is reached at) and one for the
/// pilot's, and a client certificate of another CA.
fn certificates(dir: &Path) {
    let sh = |script: &str| {
        let o = Command::new("sh")
            .arg("-c")
            .arg(script)
            .current_dir(dir)
            .output_within(Duration::from_secs(60));
        assert!(
            o.status.success(),
            "{script}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    let openssl = "openssl";
    for ca in ["ca", "rogue-ca"] {
        sh(&format!(
            "{openssl} req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -days 2 \
             -subj /CN={ca} -keyout {ca}.key -out {ca}.pem"
        ));
    }
    for (name, ca, san) in [
        ("plant", "ca", "IP:198.18.1.2,IP:198.18.2.1"),
        ("pilot", "ca", "IP:198.18.2.2"),
        ("rogue", "rogue-ca", "IP:198.18.2.2"),
    ] {
        sh(&format!(
            "{openssl} req -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -subj /CN={name} \
             -keyout {name}.key -out {name}.csr && \
             printf 'subjectAltName={san}\\n' > {name}.ext && \
             {openssl} x509 -req -in {name}.csr -CA {ca}.pem -CAkey {ca}.key -CAcreateserial \
             -days 2 -extfile {name}.ext -out {name}.pem"
        ));
    }
}

/// On one host (loopback, no namespaces needed): the hello refuses a remote side whose
/// scenario overrides or run id differ, naming what differs, and the plant's bridge counts it.
#[test]
fn a_remote_side_with_another_scenario_or_run_id_is_refused_naming_what_differs() {
    let id = run_id("zhello");
    let out = target_dir().join("remote-tests").join(&id);
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let port = 20_000 + (std::process::id() % 20_000) as u16;
    let ep = format!("tcp/127.0.0.1:{port}");
    let bridge = |side: &[&str], run: &str, extra: &[&str]| {
        let mut c = Command::new(bin_dir().join("rollout-zenoh"));
        c.arg("bridge")
            .args(side)
            .arg("--scenario")
            .arg(scenario(SCENARIO))
            .args(["--run-id", run])
            .args(extra)
            .env("RUST_LOG", "warn");
        c
    };
    let plant = bridge(
        &["--side", "plant", "--remote", "pilot"],
        &id,
        &["--listen", &ep, "--out"],
    )
    .arg(&out)
    .stderr(File::create(out.join("plant.err")).unwrap())
    .start()
    .log(out.join("plant.err"));
    for (what, run, extra, says) in [
        (
            "overrides",
            id.as_str(),
            &["--set", "wind.crosswind_fps=10"][..],
            "scenario digest",
        ),
        (
            "mode",
            id.as_str(),
            &["--mode", "lockstep"][..],
            "mode differs",
        ),
        ("run id", "another-run", &[][..], "run id differs"),
    ] {
        let o = bridge(&["--side", "pilot"], run, extra)
            .args(["--connect", &ep, "--hello-timeout-s", "20"])
            .output_within(Duration::from_secs(60));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{what}: {err}");
        assert!(
            err.contains("refused") && err.contains(says),
            "{what}: {err}"
        );
    }
    rollout_tests::signal(plant.id(), libc::SIGTERM);
    let s = finish(plant, Duration::from_secs(20));
    assert!(s.success(), "{s}: {}", read(&out.join("plant.err")));
    let z = json(&out.join("zenoh_plant.json"));
    assert_eq!(
        (u(&z, "hellos_refused"), u(&z, "hellos_accepted")),
        (3, 0),
        "{z}"
    );
}

/// The launcher's new options are checked like the others: exit 2 naming the option (no root
/// needed: it stops before starting anything).
#[test]
fn the_launchers_remote_options_refuse_bad_values_naming_them() {
    for (args, says) in [
        (
            &["--remote", "plant", "--zenoh-listen", "tcp/127.0.0.1:7447"][..],
            "--remote takes pilot, gust or pilot,gust",
        ),
        (
            &["--only", "pilot"][..],
            "needs --zenoh-listen or --zenoh-connect",
        ),
        (
            &["--remote", "pilot", "--zenoh-listen", "udp/127.0.0.1:7447"][..],
            "--zenoh-listen takes tcp/IP:PORT",
        ),
        (
            &[
                "--remote",
                "pilot",
                "--zenoh-listen",
                "tcp/plant.example:7447",
            ][..],
            "an IP address",
        ),
        (
            &["--remote", "pilot", "--zenoh-listen", "tcp/198.18.1.2:7447"][..],
            "--zenoh-insecure",
        ),
        (
            &["--remote", "pilot", "--zenoh-listen", "tls/198.18.1.2:7447"][..],
            "--zenoh-tls-ca",
        ),
        (
            &["--zenoh-listen", "tcp/127.0.0.1:7447"][..],
            "are for a run with --remote or --only",
        ),
        (
            &[
                "--remote",
                "pilot",
                "--only",
                "pilot",
                "--zenoh-listen",
                "tcp/127.0.0.1:7447",
            ][..],
            "exclude each other",
        ),
        (
            &[
                "--remote",
                "pilot",
                "--zenoh-listen",
                "tcp/127.0.0.1:7447",
                "--zenoh-tls-ca",
                "/nonexistent.pem",
            ][..],
            "no file",
        ),
        (
            &[
                "--remote",
                "pilot",
                "--zenoh-listen",
                "tcp/127.0.0.1:7447",
                "--zenoh-wait-s",
                "soon",
            ][..],
            "--zenoh-wait-s takes a whole number",
        ),
        (
            &["--zenoh-wait-s", "5"][..],
            "are for a run with --remote or --only",
        ),
    ] {
        let o = rollout_tests::script_cmd_in("launch.sh", &bin_dir())
            .arg(scenario(SCENARIO))
            .args(args)
            .output_within(Duration::from_secs(120));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// (loopback, no root) Neither host waits for the other longer than `--zenoh-wait-s`: the
/// plant's host with no remote pilot, and a pilot's host with no plant's bridge, each fail
/// naming the wait, and leave no process of the run.
#[test]
fn a_host_whose_other_host_never_comes_fails_after_zenoh_wait_s() {
    let port = 20_000 + ((std::process::id() + 7) % 20_000) as u16;
    let ep = format!("tcp/127.0.0.1:{port}");
    for (side, says) in [
        (
            ["--remote", "pilot", "--zenoh-listen", &ep],
            "no remote pilot came up",
        ),
        (
            ["--only", "pilot", "--zenoh-connect", &ep],
            "no answer to the hello",
        ),
    ] {
        let id = run_id("zwait");
        let out = out_dir(&id, side[0].trim_start_matches('-'));
        let t0 = Instant::now();
        let o = rollout_tests::script_cmd_in("launch.sh", &bin_dir())
            .arg(scenario(SCENARIO))
            .args(["--run-id", &id, "--out"])
            .arg(&out)
            .args(side)
            .args(["--zenoh-wait-s", "2"])
            .env("RUST_LOG", "warn")
            .stdin(Stdio::null())
            .output_within(Duration::from_secs(120));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{side:?}: {err}");
        assert!(err.contains(says) && err.contains("2 s"), "{side:?}: {err}");
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "{side:?}: {:?}",
            t0.elapsed()
        );
        let ns = bridge::RunNamespace::new(&id).unwrap();
        assert_eq!(
            bridge::list_nodes(&ns).unwrap(),
            vec![],
            "{side:?}: nodes left"
        );
    }
}

/// The tests on two hosts: network namespaces and a mount namespace per host, so root (and
/// `ip`, `unshare`; the TLS test `openssl`). `#[ignore]`d with "needs root", run by
/// `scripts/test.sh` only as root (`-- --include-ignored`); elsewhere it skips them by this
/// module's path (`--skip needs_root::`) and says so.
mod needs_root {
    use super::*;

    #[test]
    #[ignore = "needs root: network and mount namespaces (ip netns, unshare); scripts/test.sh runs it as root"]
    fn lockstep_over_two_hosts_writes_the_bytes_of_the_in_process_run() {
        lockstep_equals_the_in_process_run("pilot");
    }

    /// The gust can be remote too, with the pilot: both answer over the network.
    #[test]
    #[ignore = "needs root: network and mount namespaces (ip netns, unshare); scripts/test.sh runs it as root"]
    fn lockstep_with_pilot_and_gust_on_the_other_host_writes_the_same_bytes() {
        lockstep_equals_the_in_process_run("pilot,gust");
    }

    #[test]
    #[ignore = "needs root: network and mount namespaces (ip netns, unshare); scripts/test.sh runs it as root"]
    fn two_ms_each_way_in_real_time_records_every_tick_and_counts_the_late_commands() {
        netns::available().expect("the two-host tests need root, ip and unshare");
        let _one = serial();
        let h = Hosts::create("rt");
        let _relay = Relay::start(
            &h,
            PORT,
            LinkDelay {
                delay: Duration::from_millis(2),
                jitter: Duration::ZERO,
            },
        );
        let set = ["--duration-s", "10"];
        let run = run_two_hosts(
            &h,
            "zrt",
            &args("realtime", &PLANT_SIDE, &set),
            &args("realtime", &PILOT_SIDE, &set),
            |_| {},
            Duration::from_secs(120),
        );
        let t = json(&run.plant_out.join("timing_plant.json"));
        let ticks = u(&t, "ticks");
        assert_eq!(ticks, 10_000, "every tick of 10 s at 1 kHz");
        let (fresh, late, none) = (
            u(&t, "ticks_fresh_command"),
            u(&t, "ticks_late_command"),
            u(&t, "ticks_without_command"),
        );
        assert_eq!(fresh + late + none, ticks, "{t}");
        // A command answering tick k cannot be back before 4 ms (2 ms each way): it is late.
        assert!(late > ticks / 2, "late {late} of {ticks}");
        assert_eq!(u(&t, "rows_dropped"), 0);
        let rows = std::fs::read_to_string(run.plant_out.join("timeseries.csv"))
            .unwrap()
            .lines()
            .count() as u64
            - 1;
        assert_eq!(rows, u(&t, "rows_recorded"));
        assert!(rows >= ticks / 10, "{rows} rows for {ticks} ticks");
        let z = json(&run.plant_out.join("zenoh_plant.json"));
        assert_eq!(u(&z, "link_cuts"), 0, "{z}");
        assert!(u(&z, "commands") > ticks * 9 / 10, "{z}");
    }

    /// The README's remote human pilot: `pilot-human` on the pilot's host, in a terminal there (a
    /// pty), flies the plant on the other host. Holding the left arrow there is positive rudder in
    /// the plant's CSV, which springs back after the release.
    #[test]
    #[ignore = "needs root: network and mount namespaces (ip netns, unshare); scripts/test.sh runs it as root"]
    fn pilot_human_on_the_other_host_flies_the_plant_from_its_terminal() {
        netns::available().expect("the two-host tests need root, ip and unshare");
        let _one = serial();
        let h = Hosts::create("hu");
        let _relay = Relay::start(&h, PORT, LinkDelay::default());
        let id = run_id("zhu");
        let (plant_out, pilot_out) = (out_dir(&id, "plant"), out_dir(&id, "pilot"));
        let sc = "sgs_1_34_centerline";
        let set = ["--duration-s", "6"];
        let plant = launch_scenario_on(
            &h,
            &h.plant,
            sc,
            &id,
            &plant_out,
            &args("realtime", &PLANT_SIDE, &set),
        );
        let mut pty = Pty::open();
        let mut pilot_args = args("realtime", &PILOT_SIDE, &set);
        pilot_args.extend(["--pilot", "pilot-human"]);
        let pilot = pty.spawn(launch_cmd_on(
            &h,
            &h.pilot,
            sc,
            &id,
            &pilot_out,
            &pilot_args,
        ));
        pty.wait_for("gamepad:", Duration::from_secs(60));
        // Left arrow, as its auto-repeat sends it (every 30 ms) for a second.
        pty.hold(b"\x1b[D", Duration::from_secs(1), Duration::from_millis(30));
        let pl = plant_out.join("launch.log");
        let ps = finish(plant, Duration::from_secs(120));
        assert_success(ps, "the plant's host", &pl);
        let qs = finish(pilot, Duration::from_secs(60));
        assert!(qs.success(), "the pilot's host: {qs}\n{}", pty.text());

        let csv = std::fs::read_to_string(plant_out.join("timeseries.csv")).unwrap();
        let mut lines = csv.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |n: &str| head.iter().position(|x| *x == n).unwrap();
        let rudder: Vec<f64> = lines
            .map(|l| {
                l.split(',')
                    .nth(col("rudder_deg"))
                    .unwrap()
                    .parse()
                    .unwrap()
            })
            .collect();
        let (peak_i, peak) = rudder
            .iter()
            .copied()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        // The left pedal is positive rudder (nose left), to the stop (30 deg) in 0.5 s of travel.
        assert!(peak > 20.0, "peak rudder {peak} deg");
        let lowest = rudder.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(lowest > -0.5, "never the wrong way: {lowest} deg");
        assert!(
            rudder[peak_i..].iter().any(|r| r.abs() < 0.1),
            "springs back to the centre after the release"
        );
        // The commands came over the link, from pilot-human on the other host.
        let z = json(&plant_out.join("zenoh_plant.json"));
        assert!(u(&z, "commands") > 3000, "{z}");
        let p = json(&pilot_out.join("timing_pilot.json"));
        assert_eq!(p["binary"], "pilot-human", "{p}");
    }

    #[test]
    #[ignore = "needs root: network and mount namespaces (ip netns, unshare); scripts/test.sh runs it as root"]
    fn a_link_cut_for_one_second_is_reported_as_a_cut_and_the_fallback_flies_until_it_returns() {
        netns::available().expect("the two-host tests need root, ip and unshare");
        let _one = serial();
        let h = Hosts::create("cut");
        let _relay = Relay::start(&h, PORT, LinkDelay::default());
        let set = ["--duration-s", "9"];
        let hosts = &h;
        let run = run_two_hosts(
            &h,
            "zcut",
            &args("realtime", &PLANT_SIDE, &set),
            &args("realtime", &PILOT_SIDE, &set),
            |plant_out| {
                let t0 = Instant::now();
                while !plant_out.join("pids/plant").exists() {
                    assert!(
                        t0.elapsed() < Duration::from_secs(60),
                        "the plant never started"
                    );
                    std::thread::sleep(Duration::from_millis(20));
                }
                std::thread::sleep(Duration::from_secs(3));
                hosts.cut_plant_link(Duration::from_secs(1));
            },
            Duration::from_secs(120),
        );
        let z = json(&run.plant_out.join("zenoh_plant.json"));
        assert!(
            u(&z, "link_cuts") >= 1 && u(&z, "link_restored") >= 1,
            "{z}"
        );
        assert_eq!(u(&z, "peer_deaths"), 0, "a cut is not a dead pilot: {z}");
        let t = json(&run.plant_out.join("timing_plant.json"));
        assert!(fault_count(&t, "pilot_stale") >= 1, "{}", t["faults"]);
        assert!(fault_count(&t, "pilot_recovered") >= 1, "{}", t["faults"]);
        assert_eq!(fault_count(&t, "pilot_dead"), 0, "{}", t["faults"]);
        assert!(u(&t, "fallback_ticks") > 0);
        // The pilot flew again to the end: its commands answer the run's last ticks.
        let last = t["processes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["peer"] == "pilot")
            .unwrap()["last_tick"]
            .as_u64()
            .unwrap();
        assert!(
            last + 100 >= u(&t, "ticks"),
            "the pilot's last answer was for tick {last}"
        );
        let r = json(&run.pilot_out.join("zenoh_remote.json"));
        assert!(
            u(&r, "link_cuts") >= 1,
            "the pilot's side saw the cut too: {r}"
        );
    }

    #[test]
    #[ignore = "needs root: network and mount namespaces (ip netns, unshare); scripts/test.sh runs it as root"]
    fn a_client_without_a_certificate_of_the_ca_is_refused_counted_and_never_heard() {
        netns::available().expect("the two-host tests need root, ip and unshare");
        let _one = serial();
        let h = Hosts::create("tls");
        let _relay = Relay::start(&h, PORT, LinkDelay::default());
        let id = run_id("ztls");
        let certs = out_dir(&id, "certs");
        certificates(&certs);
        let c = |f: &str| certs.join(f).display().to_string();
        let plant_out = out_dir(&id, "plant");
        let pilot_out = out_dir(&id, "pilot");
        let set = ["--duration-s", "2"];
        let (ca, pc, pk) = (c("ca.pem"), c("plant.pem"), c("plant.key"));
        let plant_side = [
            "--remote",
            "pilot",
            "--zenoh-listen",
            "tls/198.18.1.2:7447",
            "--zenoh-tls-ca",
            &ca,
            "--zenoh-tls-cert",
            &pc,
            "--zenoh-tls-key",
            &pk,
        ];
        let plant_args = args("lockstep", &plant_side, &set);
        let plant = launch_on(&h, &h.plant, &id, &plant_out, &plant_args);
        // A bridge with a certificate of another CA, then one with none at all (plain TCP to the
        // TLS port): neither gets through the handshake, so neither is ever answered.
        let rogue_log = pilot_out.join("rogue.log");
        let rogue = uninvited_bridge(&h, &id, "4")
            .args([
                "--connect",
                "tls/198.18.2.1:7447",
                "--tls-ca",
                &ca,
                "--tls-cert",
                &c("rogue.pem"),
                "--tls-key",
                &c("rogue.key"),
            ])
            .stdout(File::create(&rogue_log).unwrap())
            .stderr(File::create(pilot_out.join("rogue.err")).unwrap())
            .start()
            .log(pilot_out.join("rogue.err"));
        let s = finish(rogue, Duration::from_secs(60));
        let err = read(&pilot_out.join("rogue.err"));
        assert!(
            !s.success() && err.contains("no answer to the hello"),
            "{s}: {err}"
        );
        let plain = uninvited_bridge(&h, &id, "3")
            .args(["--connect", "tcp/198.18.2.1:7447", "--insecure"])
            .stderr(File::create(pilot_out.join("plain.err")).unwrap())
            .start()
            .log(pilot_out.join("plain.err"));
        let s = finish(plain, Duration::from_secs(60));
        assert!(!s.success(), "{}", read(&pilot_out.join("plain.err")));
        assert!(
            !plant_out.join("zenoh.ready").exists(),
            "no remote pilot may have come up"
        );
        // Then the pilot's host with its certificate: the run goes through.
        let (qc, qk) = (c("pilot.pem"), c("pilot.key"));
        let pilot_side = [
            "--only",
            "pilot",
            "--zenoh-connect",
            "tls/198.18.2.1:7447",
            "--zenoh-tls-ca",
            &ca,
            "--zenoh-tls-cert",
            &qc,
            "--zenoh-tls-key",
            &qk,
        ];
        let pilot_args = args("lockstep", &pilot_side, &set);
        let pilot = launch_on(&h, &h.pilot, &id, &pilot_out, &pilot_args);
        finish_both(plant, pilot, &plant_out, &pilot_out);
        let z = json(&plant_out.join("zenoh_plant.json"));
        assert_eq!(z["security"], "mutual_tls");
        assert!(
            u(&z, "tls_refused") >= 2,
            "both refused clients counted: {z}"
        );
        assert_eq!(
            (
                u(&z, "hellos_accepted"),
                u(&z, "hellos_refused"),
                u(&z, "unauthenticated")
            ),
            (1, 0, 0),
            "{z}"
        );
        // Every command the plant got came from the one accepted bridge.
        let r = json(&pilot_out.join("zenoh_remote.json"));
        assert_eq!(u(&z, "commands"), u(&r, "commands"), "{z}\n{r}");
    }

    #[test]
    #[ignore = "needs root: network and mount namespaces (ip netns, unshare); scripts/test.sh runs it as root"]
    fn a_remote_pilot_killed_is_reported_dead_to_the_plant_and_its_restart_is_a_handover() {
        netns::available().expect("the two-host tests need root, ip and unshare");
        let _one = serial();
        let h = Hosts::create("kill");
        let _relay = Relay::start(&h, PORT, LinkDelay::default());
        let set = ["--duration-s", "10"];
        let restart = [
            "--pilot-restart",
            "on-failure",
            "--pilot-restart-max",
            "1",
            "--pilot-restart-backoff-s",
            "1.5",
        ];
        let mut pilot_side = vec![
            "--only",
            "pilot",
            "--zenoh-connect",
            CONNECT,
            "--zenoh-insecure",
        ];
        pilot_side.extend_from_slice(&restart);
        let id = run_id("zkill");
        let plant_out = out_dir(&id, "plant");
        let pilot_out = out_dir(&id, "pilot");
        let plant = launch_on(
            &h,
            &h.plant,
            &id,
            &plant_out,
            &args(
                "realtime",
                &[
                    "--remote",
                    "pilot",
                    "--zenoh-listen",
                    LISTEN,
                    "--zenoh-insecure",
                ],
                &set,
            ),
        );
        let pilot = launch_on(
            &h,
            &h.pilot,
            &id,
            &pilot_out,
            &args("realtime", &pilot_side, &set),
        );
        let t0 = Instant::now();
        while !plant_out.join("pids/plant").exists() {
            assert!(
                t0.elapsed() < Duration::from_secs(60),
                "the plant never started"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        std::thread::sleep(Duration::from_secs(3));
        let pid: u32 = read(&pilot_out.join("pids/pilot"))
            .trim()
            .parse()
            .expect("the pilot's pid");
        // Killed: its node stays behind as a dead one; the restart comes 1.5 s later, longer than
        // the plant's pilot watch takes to look (250 ms), as for a local pilot.
        rollout_tests::signal(pid, libc::SIGKILL);
        finish_both(plant, pilot, &plant_out, &pilot_out);
        let z = json(&plant_out.join("zenoh_plant.json"));
        assert!(u(&z, "peer_deaths") >= 1, "a dead pilot, not a cut: {z}");
        assert_eq!(u(&z, "link_cuts"), 0, "{z}");
        let t = json(&plant_out.join("timing_plant.json"));
        for kind in [
            "pilot_dead",
            "pilot_stale",
            "pilot_handover",
            "pilot_recovered",
        ] {
            assert!(fault_count(&t, kind) >= 1, "{kind}: {}", t["faults"]);
        }
    }
}
