//! Helpers for the cross-process tests in `tests/tests/` (integration tests of the `rollout`
//! package, which builds every binary they start): find the binaries, give each test its own
//! run id and output directory, start the launcher or single processes, and never leave one
//! running ([`Proc`]: a deadline on every wait, killed when the test ends or panics).
#![deny(missing_docs)]

pub mod netns;
mod proc;
pub mod pty;

pub use proc::{Guarded, Proc};

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicU32, Ordering};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The Cargo target directory this test was built in (`CARGO_TARGET_DIR`, `--target-dir` or
/// the workspace's `target/`): the test executable is `TARGET/PROFILE/deps/NAME-HASH`.
pub fn target_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable's path");
    exe.ancestors()
        .nth(3)
        .expect("the test executable is in TARGET/PROFILE/deps")
        .to_path_buf()
}

/// A binary of the `rollout` package (`rollout`, `rollout-plant`, `pilot`, `gust`,
/// `pilot-human`), as cargo names it to the test that runs it: `CARGO_BIN_EXE_<name>`, set
/// when cargo builds and runs an integration test of the package that has the binary, and
/// built by cargo before the test. The cross-process tests are that package's tests.
pub fn bin(name: &str) -> PathBuf {
    let var = format!("CARGO_BIN_EXE_{name}");
    match std::env::var_os(&var) {
        Some(p) => PathBuf::from(p),
        None => panic!(
            "{var} is not set: run the cross-process tests through cargo \
             (cargo test -p rollout --test NAME), which builds the binaries and names them"
        ),
    }
}

/// The directory of the binaries ([`bin`]): the launcher and the other scripts are pointed
/// at it (`ROLLOUT_BIN_DIR`), so they start the binaries this test was built with.
pub fn bin_dir() -> PathBuf {
    bin("rollout-plant")
        .parent()
        .expect("a binary is in a directory")
        .to_path_buf()
}

/// The directory of `exe`, a binary of another package than `rollout` (the bridge, the
/// viewer), checked to hold cli's binaries beside it, as `cargo test --workspace` builds them.
pub fn bins_beside(exe: &Path) -> PathBuf {
    let dir = exe
        .parent()
        .expect("a binary is in a directory")
        .to_path_buf();
    let name = exe.file_name().unwrap_or_default().to_string_lossy();
    for b in ["rollout", "rollout-plant", "pilot", "gust"] {
        assert!(
            dir.join(b).is_file(),
            "no {b} beside {name} in {}: build the workspace's binaries too \
             (cargo test --release --workspace does; alone: cargo build --release --bins)",
            dir.display()
        );
    }
    dir
}

/// A shipped scenario file.
pub fn scenario(name: &str) -> PathBuf {
    root()
        .join("configs/scenarios")
        .join(format!("{name}.toml"))
}

/// An example program of the `ipc` crate (`ipc/examples/<name>.rs`). Cargo builds the
/// examples of every package it tests without a target filter (`cargo test --workspace`, as
/// `scripts/test.sh` runs it) into `PROFILE/examples/` beside the binaries, but names them in
/// no variable; a run that filtered them out is told how to build them.
pub fn example(name: &str) -> PathBuf {
    let p = bin_dir().join("examples").join(name);
    assert!(
        p.is_file(),
        "no example {} (cargo test --workspace builds it; alone: cargo build --release -p ipc --example {name})",
        p.display()
    );
    p
}

/// A run id no other test (or test process) uses.
pub fn run_id(tag: &str) -> String {
    static N: AtomicU32 = AtomicU32::new(0);
    format!(
        "{tag}{}x{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    )
}

/// A fresh, empty output directory for a run.
pub fn out_dir(id: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rollout-test-{id}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// `scripts/NAME` run in the workspace, the script's own build skipped and the binaries taken
/// from [`bin_dir`] (`ROLLOUT_BIN_DIR`).
pub fn script_cmd(name: &str) -> Command {
    let mut c = Command::new(root().join("scripts").join(name));
    c.env("ROLLOUT_NO_BUILD", "1")
        .env("ROLLOUT_BIN_DIR", bin_dir())
        .env("CARGO_TARGET_DIR", target_dir())
        .env("RUST_LOG", "warn")
        .current_dir(root());
    c
}

/// `scripts/NAME` as [`script_cmd`] does, with the binaries taken from `bins` (for tests of
/// another package than `rollout`, which find cli's binaries beside their own).
pub fn script_cmd_in(name: &str, bins: &Path) -> Command {
    let mut c = Command::new(root().join("scripts").join(name));
    c.env("ROLLOUT_NO_BUILD", "1")
        .env("ROLLOUT_BIN_DIR", bins)
        .env("CARGO_TARGET_DIR", target_dir())
        .env("RUST_LOG", "warn")
        .current_dir(root());
    c
}

/// The launcher command for a shipped scenario (the launcher's build skipped).
pub fn launch_cmd(scenario_name: &str, id: &str, out: &Path, args: &[&str]) -> Command {
    let mut c = script_cmd("launch.sh");
    c.arg(scenario(scenario_name))
        .args(["--run-id", id, "--out"])
        .arg(out)
        .args(args);
    c
}

/// One process of a run, started directly (`rollout-plant`, `pilot-*`, `gust`).
pub fn process_cmd(
    binary: &str,
    scenario_name: &str,
    id: &str,
    out: &Path,
    args: &[&str],
) -> Command {
    let mut c = Command::new(bin(binary));
    c.arg("--scenario")
        .arg(scenario(scenario_name))
        .args(["--run-id", id, "--out"])
        .arg(out)
        .args(args)
        .env("RUST_LOG", "warn")
        .current_dir(root());
    c
}

/// Panics with the process's output unless it succeeded.
pub fn assert_ok(o: &Output) {
    assert!(
        o.status.success(),
        "process failed: {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Reads a JSON file.
pub fn json(path: &Path) -> serde_json::Value {
    let t = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&t).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Reads a JSON-lines file, a value per line.
pub fn lines(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
        .collect()
}

/// The record of fault `kind` in a plant's timing report (`timing.json`'s `plant`).
pub fn fault_record<'a>(plant: &'a serde_json::Value, kind: &str) -> Option<&'a serde_json::Value> {
    plant["faults"]
        .as_array()
        .expect("the plant's faults")
        .iter()
        .find(|r| r["kind"] == kind)
}

/// How many faults of `kind` a plant's timing report counts (0 without a record).
pub fn fault_count(plant: &serde_json::Value, kind: &str) -> u64 {
    fault_record(plant, kind).map_or(0, |r| r["count"].as_u64().expect("a count"))
}

/// Panics unless every peer process's account in a plant's timing report holds each sequence
/// number from 0 to its highest, once.
pub fn assert_accounts_complete(plant: &serde_json::Value) {
    for a in plant["processes"]
        .as_array()
        .expect("the plant's processes")
    {
        let s = &a["seq"];
        assert_eq!(
            (s["lost"].as_u64(), s["duplicates"].as_u64()),
            (Some(0), Some(0)),
            "{a}"
        );
        assert_eq!(
            s["received"].as_u64(),
            s["highest"].as_u64().map(|h| h + 1),
            "{a}"
        );
    }
}

/// Sends a signal to a process.
pub fn signal(pid: u32, sig: i32) {
    // SAFETY: kill(2) on a child process id.
    assert_eq!(
        unsafe { libc::kill(pid as i32, sig) },
        0,
        "kill({pid}, {sig})"
    );
}

/// Waits (up to 30 s) until `n` nodes of run `id` are alive, and returns them.
pub fn wait_alive(id: &str, n: usize) -> Vec<bridge::NodeInfo> {
    use bridge::RunNamespace;
    let ns = RunNamespace::new(id).expect("valid run id");
    let t0 = std::time::Instant::now();
    loop {
        let alive: Vec<_> = bridge::list_nodes(&ns)
            .expect("node list")
            .into_iter()
            .filter(|x| x.alive)
            .collect();
        if alive.len() >= n {
            return alive;
        }
        assert!(
            t0.elapsed() < std::time::Duration::from_secs(30),
            "{n} nodes of {id} never came up"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// The pid the launcher recorded in OUT/pids/ROLE.
pub fn role_pid(out: &Path, role: &str) -> Option<i32> {
    std::fs::read_to_string(out.join("pids").join(role))
        .ok()?
        .trim()
        .parse()
        .ok()
}

/// Waits (up to 60 s) until the launch `child` writing to `out` ticks (its CSV exists) with
/// all three pids written, then 300 ms more, so that the run has ticks to end.
pub fn wait_ticking(out: &Path, child: &mut Proc) {
    let t0 = std::time::Instant::now();
    while !(out.join("timeseries.csv").exists()
        && ["plant", "pilot", "gust"]
            .iter()
            .all(|r| role_pid(out, r).is_some()))
    {
        if let Some(st) = child.try_wait() {
            panic!(
                "the script ended before the run ticked: {st:?}\n{}",
                child.output_so_far()
            );
        }
        assert!(
            t0.elapsed() < std::time::Duration::from_secs(60),
            "the run never ticked"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
}

/// The systems [`engine_aircraft`] adds to the Cessna 182 (the same as the `runtime` crate's
/// own test aircraft): one reversible turbofan on the centerline, ground spoilers and a
/// two-level autobrake.
const ENGINE_SYSTEMS: &str = include_str!("../fixtures/engine_systems.toml");

/// A test aircraft with all the landing's systems: the shipped Cessna 182 with its propeller
/// replaced by [`ENGINE_SYSTEMS`] (engine 0 is then the reversible turbofan), written into
/// `dir`; its absolute path, for `--set aircraft=PATH`.
pub fn engine_aircraft(dir: &Path) -> PathBuf {
    let file = std::fs::read_to_string(root().join("configs/aircraft/cessna_182.toml"))
        .expect("the shipped Cessna 182");
    // The file's own [[engines]] come last: everything before them.
    let base = file.split("\n[[engines]]").next().unwrap_or(&file);
    let p = dir.join("cessna_182_engine.toml");
    std::fs::write(&p, format!("{base}\n{ENGINE_SYSTEMS}")).expect("write the test aircraft");
    p
}

/// The gear of [`split_747_aircraft`]: the 747-100's with each main bogie as four wheels.
pub const SPLIT_747_GEAR: &str = include_str!("../fixtures/boeing_747_100_split_gear.toml");

/// The shipped 747-100 with `gear` (`[[gear]]` tables) in place of its own gear tables, written
/// into `dir` as `name`; its absolute path, for `--set aircraft=PATH`.
pub fn aircraft_747_with_gear(dir: &Path, name: &str, gear: &str) -> PathBuf {
    let file = std::fs::read_to_string(root().join("configs/aircraft/boeing_747_100.toml"))
        .expect("the shipped 747-100");
    // Its gear tables sit between the first `[[gear]]` and the first `[[engines]]`.
    let gear_at = file.find("\n[[gear]]").expect("the 747's gear") + 1;
    let engines_at = file.find("\n[[engines]]").expect("the 747's engines") + 1;
    let p = dir.join(name);
    let text = format!("{}{gear}\n{}", &file[..gear_at], &file[engines_at..]);
    std::fs::write(&p, text).expect("write the test aircraft");
    p
}

/// The shipped 747-100 on 17 units ([`SPLIT_747_GEAR`]: the nose and each main bogie as four
/// quarter wheels at its station), written into `dir`.
pub fn split_747_aircraft(dir: &Path) -> PathBuf {
    aircraft_747_with_gear(dir, "boeing_747_100_split.toml", SPLIT_747_GEAR)
}
