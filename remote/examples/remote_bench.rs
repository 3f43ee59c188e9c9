//! The measurements of `docs/remote.md`, printed as its table: the plant with its pilot on the
//! same host (iceoryx2 only) and on another (two network namespaces, the tests' relay between
//! them) at 0, 1 and 5 ms one-way delay, with jitter, with the link cut for 1 s; and the bare
//! Zenoh ping-pong over the same relay. Needs root (network and mount namespaces).
//!
//! ```text
//! cargo build --release --bins && cargo build --release -p rollout-zenoh --examples
//! sudo target/release/examples/remote_bench [--duration-s 10]
//! ```

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rollout_tests::netns::{self, Hosts, LinkDelay, Relay};
use rollout_tests::{json, root, run_id, scenario};
use serde_json::Value;

const SCENARIO: &str = "sgs_1_34_bank_into_swerve";
const PORT: u16 = 7447;

fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("own path");
    exe.parent()
        .and_then(Path::parent)
        .expect("TARGET/release/examples")
        .to_path_buf()
}

fn out_dir(id: &str, side: &str) -> PathBuf {
    let d = bin_dir().join("remote-bench").join(id).join(side);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("out dir");
    d
}

fn launch(c: &mut Command, id: &str, out: &Path, args: &[&str]) -> std::process::Child {
    let log = std::fs::File::create(out.join("launch.log")).expect("log");
    c.arg(scenario(SCENARIO))
        .args(["--run-id", id, "--out"])
        .arg(out)
        .args(args)
        .env("ROLLOUT_NO_BUILD", "1")
        .env("ROLLOUT_BIN_DIR", bin_dir())
        .env("RUST_LOG", "warn")
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(log.try_clone().expect("log"))
        .stderr(log)
        .spawn()
        .expect("launcher starts")
}

fn wait(mut c: std::process::Child, what: &str, log: &Path) {
    let s = c.wait().expect("wait");
    assert!(
        s.success(),
        "{what} failed ({s}): {}",
        std::fs::read_to_string(log).unwrap_or_default()
    );
}

/// One row: what the plant measured.
fn row(name: &str, t: &Value, z: Option<&Value>) -> String {
    let l = &t["pilot_as_seen_by_plant"]["loop_latency_us"];
    let r = &t["loop_latency_us"];
    let k = &t["tick_lateness_us"];
    let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    let n = |key: &str| t[key].as_u64().unwrap_or(0);
    let cuts = z.map_or("-".to_string(), |z| {
        format!(
            "{} cut / {} slow",
            z["link_cuts"].as_u64().unwrap_or(0),
            z["late_answers"].as_u64().unwrap_or(0)
        )
    });
    format!(
        "| {name} | {:.0} / {:.0} / {:.0} / {:.0} | {:.0} / {:.0} / {:.0} | {} / {} / {} / {} | {:.0} / {:.0} / {:.0} | {} | {cuts} |",
        f(&l["p50_us"]),
        f(&l["p99_us"]),
        f(&l["p999_us"]),
        f(&l["max_us"]),
        f(&r["p50_us"]),
        f(&r["p99_us"]),
        f(&r["max_us"]),
        n("ticks_fresh_command"),
        n("ticks_late_command"),
        n("fallback_ticks"),
        n("ticks_without_command"),
        f(&k["p50_us"]),
        f(&k["p99_us"]),
        f(&k["max_us"]),
        n("missed_ticks"),
    )
}

fn main() {
    netns::available().expect("the measurements need root, ip and unshare");
    let mut duration = "10".to_string();
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let [flag, v] = &args[..]
        && flag == "--duration-s"
    {
        duration = v.clone();
    } else if !args.is_empty() {
        eprintln!("usage: remote_bench [--duration-s S]");
        std::process::exit(2);
    }
    let set = ["--duration-s", duration.as_str()];
    let mut rows = Vec::new();

    // The same host: plant, pilot and gust over iceoryx2 only (in a namespace of its own).
    {
        let h = Hosts::create("bl");
        let id = run_id("bl");
        let out = out_dir(&id, "local");
        let c = launch(
            &mut h.on(&h.plant, &root().join("scripts/launch.sh")),
            &id,
            &out,
            &set,
        );
        wait(c, "the local run", &out.join("launch.log"));
        rows.push(row(
            "same host (iceoryx2)",
            &json(&out.join("timing_plant.json")),
            None,
        ));
    }

    let cases: [(&str, LinkDelay, bool); 5] = [
        ("remote, 0 ms", LinkDelay::default(), false),
        (
            "remote, 1 ms",
            LinkDelay {
                delay: Duration::from_millis(1),
                jitter: Duration::ZERO,
            },
            false,
        ),
        (
            "remote, 5 ms",
            LinkDelay {
                delay: Duration::from_millis(5),
                jitter: Duration::ZERO,
            },
            false,
        ),
        (
            "remote, 1 ms + 0..2 ms jitter",
            LinkDelay {
                delay: Duration::from_millis(1),
                jitter: Duration::from_millis(2),
            },
            false,
        ),
        ("remote, 0 ms, cut 1 s", LinkDelay::default(), true),
    ];
    for (name, delay, cut) in cases {
        let h = Hosts::create("bm");
        let _relay = Relay::start(&h, PORT, delay);
        let id = run_id("bm");
        let (po, qo) = (out_dir(&id, "plant"), out_dir(&id, "pilot"));
        let mut pa = vec![
            "--remote",
            "pilot",
            "--zenoh-listen",
            "tcp/198.18.1.2:7447",
            "--zenoh-insecure",
        ];
        pa.extend_from_slice(&set);
        let mut qa = vec![
            "--only",
            "pilot",
            "--zenoh-connect",
            "tcp/198.18.2.1:7447",
            "--zenoh-insecure",
        ];
        qa.extend_from_slice(&set);
        let p = launch(
            &mut h.on(&h.plant, &root().join("scripts/launch.sh")),
            &id,
            &po,
            &pa,
        );
        let q = launch(
            &mut h.on(&h.pilot, &root().join("scripts/launch.sh")),
            &id,
            &qo,
            &qa,
        );
        if cut {
            let t0 = Instant::now();
            while !po.join("pids/plant").exists() && t0.elapsed() < Duration::from_secs(60) {
                std::thread::sleep(Duration::from_millis(20));
            }
            std::thread::sleep(Duration::from_secs(3));
            h.cut_plant_link(Duration::from_secs(1));
        }
        wait(p, name, &po.join("launch.log"));
        wait(q, name, &qo.join("launch.log"));
        let z = json(&po.join("zenoh_plant.json"));
        rows.push(row(name, &json(&po.join("timing_plant.json")), Some(&z)));
    }

    // The bare Zenoh round trip over the same relay, a state's size.
    let ping = {
        let h = Hosts::create("bp");
        let _relay = Relay::start(&h, PORT, LinkDelay::default());
        let z = bin_dir().join("rollout-zenoh");
        let mut pong = h.on(&h.plant, &z);
        let pong = pong
            .args([
                "pong",
                "--listen",
                "tcp/198.18.1.2:7447",
                "--insecure",
                "--idle-s",
                "30",
            ])
            .env("RUST_LOG", "error")
            .spawn()
            .expect("pong");
        let o = h
            .on(&h.pilot, &z)
            .args([
                "ping",
                "--connect",
                "tcp/198.18.2.1:7447",
                "--insecure",
                "--count",
                "10000",
            ])
            .env("RUST_LOG", "error")
            .output()
            .expect("ping");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let mut pong = pong;
        let _ = pong.wait();
        let v: Value = serde_json::from_slice(&o.stdout).expect("ping JSON");
        v
    };

    println!(
        "| run | loop: state published -> command taken, p50 / p99 / p99.9 / max, us | state published -> command sent, p50 / p99 / max, us | ticks fresh / late / stale (fallback) / none | tick lateness p50 / p99 / max, us | missed ticks | bridge: link cuts / late answers |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    for r in rows {
        println!("{r}");
    }
    let f = |k: &str| ping[k].as_f64().unwrap_or(f64::NAN);
    println!(
        "| bare Zenoh ping-pong, {} B, 0 ms relay | {:.0} / {:.0} / {:.0} / {:.0} | - | {} round trips, {} lost | - | - | - |",
        ping["size_bytes"],
        f("p50_us"),
        f("p99_us"),
        f("p999_us"),
        f("max_us"),
        ping["count"],
        ping["lost"]
    );
}
