//! Hostile input: a pilot sending NaN, infinity and absurd deflections, and malformed or
//! contradictory configuration files. Nothing panics, nothing non-finite is integrated, and a
//! bad file is refused with its name, the key and the allowed range (exit code 2).

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use rollout_tests::{
    Guarded, assert_ok, bin, fault_record, json, launch_cmd, out_dir, root, run_id, scenario,
};

/// Far longer than a 2 s lockstep run or a refused config takes; only a hang reaches it.
const LIMIT: Duration = Duration::from_secs(120);

#[test]
fn a_hostile_pilot_is_rejected_or_clamped_counted_and_never_integrated() {
    let id = run_id("ho");
    let out = out_dir(&id);
    let o = launch_cmd(
        "sgs_1_34_doublet",
        &id,
        &out,
        &[
            "--mode",
            "lockstep",
            "--duration-s",
            "2",
            "--pilot",
            "pilot-hostile",
            "--set",
            "output_every_steps=1",
        ],
    )
    .output_within(LIMIT);
    assert_ok(&o);
    let t = json(&out.join("timing.json"));
    let p = &t["plant"];
    // Lockstep answers every tick: commands 0..2000, seq % 10 == 1 (NaN brake), 3 (NaN),
    // 7 (infinity) and 9 (lock = 2) are refused, == 5 clamped.
    assert_eq!(p["rejected_commands"], 800, "{p}");
    assert_eq!(p["clamped_commands"], 200, "{p}");
    let rejections = fault_record(p, "command_rejected").expect("a command_rejected record");
    assert_eq!(
        rejections["count"], 800,
        "every refusal counted in one record"
    );
    // The first details are seq 1, 3, 7, 9, 11: each kind of refusal names its field.
    let details: Vec<&str> = rejections["details"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["detail"].as_str().unwrap())
        .collect();
    for field in [
        "brake_left",
        "rudder_rad",
        "aileron_rad",
        "tail_wheel_locked",
    ] {
        assert!(
            details.iter().any(|d| d.contains(field)),
            "{field} is named: {details:?}"
        );
    }
    assert!(
        details
            .iter()
            .any(|d| d.contains("must be 0 (free) or 1 (locked)")),
        "the lock's allowed values are given: {details:?}"
    );
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (r, e) = (col("rudder_deg"), col("elevator_deg"));
    let (bl, br) = (col("brake_left"), col("brake_right"));
    let mut n = 0;
    for l in lines {
        let c: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        assert!(
            c.iter().all(|x| x.is_finite()),
            "non-finite value recorded: {l}"
        );
        assert!(
            c[r].abs() <= 30.0 + 1e-9
                && c[e].abs() <= 30.0 + 1e-9
                && (0.0..=1.0).contains(&c[bl])
                && (0.0..=1.0).contains(&c[br]),
            "{l}"
        );
        n += 1;
    }
    assert_eq!(n, 2000);
    let s = json(&out.join("summary.json"));
    assert!(s["final_speed_fps"].as_f64().unwrap().is_finite());
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs `rollout simulate` and `rollout-plant` on a scenario; both must exit 2 with `needles`.
fn refused(sc: &Path, set: &[&str], needles: &[&str]) {
    let out = out_dir(&run_id("cfg"));
    let mut sets = Vec::new();
    for s in set {
        sets.extend(["--set", s]);
    }
    let sim = Command::new(bin("rollout"))
        .arg("simulate")
        .arg(sc)
        .args(&sets)
        .arg("--out")
        .arg(&out)
        .output_within(LIMIT);
    let plant = Command::new(bin("rollout-plant"))
        .arg("--scenario")
        .arg(sc)
        .args(["--run-id", &run_id("cfg"), "--out"])
        .arg(&out)
        .args(&sets)
        .output_within(LIMIT);
    for (who, o) in [("rollout simulate", sim), ("rollout-plant", plant)] {
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{who}: {err}");
        assert!(!err.contains("panicked"), "{who} panicked: {err}");
        for n in needles {
            assert!(err.contains(n), "{who}: {err:?} lacks {n:?}");
        }
    }
}

#[test]
fn malformed_and_contradictory_configs_exit_2_naming_file_key_and_range() {
    let dir = out_dir(&run_id("bad"));
    let good = std::fs::read_to_string(scenario("sgs_1_34_doublet")).unwrap();
    let abs = |t: &str| {
        t.replace(
            "../aircraft/",
            &format!("{}/configs/aircraft/", root().display()),
        )
        .replace(
            "../pilots/",
            &format!("{}/configs/pilots/", root().display()),
        )
    };
    let good = abs(&good);
    let f = write(
        &dir,
        "dt0.toml",
        &good.replace("dt_s = 0.001", "dt_s = 0.0"),
    );
    refused(&f, &[], &["dt0.toml", "dt_s", "[0.00001, 0.05]"]);
    let f = write(
        &dir,
        "fast.toml",
        &good.replace("dt_s = 0.001", "dt_s = 1e-7"),
    );
    refused(&f, &[], &["fast.toml", "dt_s", "[0.00001, 0.05]"]);
    let f = write(
        &dir,
        "unknown.toml",
        &good.replace("width_ft = ", "length_m = 3000.0\nwidth_ft = "),
    );
    refused(&f, &[], &["unknown.toml", "runway.length_m", "unknown key"]);
    let f = write(
        &dir,
        "gravel.toml",
        &good.replace("surface = \"dry\"", "surface = \"gravel\""),
    );
    refused(&f, &[], &["gravel.toml", "runway.surface", "dry", "ice"]);
    let f = write(
        &dir,
        "custom.toml",
        &good.replace("surface = \"dry\"", "surface = \"custom\""),
    );
    refused(
        &f,
        &[],
        &["custom.toml", "runway.mu_max", "custom", "[0.01, 2]"],
    );
    let f = write(
        &dir,
        "both.toml",
        &good.replace("surface = \"dry\"", "surface = \"dry\"\nmu_max = 0.3"),
    );
    refused(&f, &[], &["both.toml", "runway.mu_max", "not allowed"]);
    let f = write(&dir, "cut.toml", &good[..good.len() / 2]);
    refused(&f, &[], &["cut.toml"]);
    let f = write(&dir, "ok.toml", &good);
    refused(
        &f,
        &["aircraft.mass.mass_slug=-26"],
        &["sgs_1_34.toml", "mass.mass_slug", "[0.001, 10000000] slug"],
    );
    let doublet_end = good.replace("doublet_end_s = 5.0", "doublet_end_s = 0.5");
    let f = write(&dir, "contra.toml", &doublet_end);
    refused(
        &f,
        &[],
        &["contra.toml", "wind.doublet_end_s", "doublet_start_s"],
    );
    // An aircraft with no wheels.
    let ac = std::fs::read_to_string(root().join("configs/aircraft/sgs_1_34.toml")).unwrap();
    let head = &ac[..ac.find("[[gear]]").unwrap()];
    write(&dir, "nowheels.toml", &format!("gear = []\n{head}"));
    let f = write(
        &dir,
        "nw.toml",
        &good.replace(
            &format!("{}/configs/aircraft/sgs_1_34.toml", root().display()),
            "nowheels.toml",
        ),
    );
    refused(&f, &[], &["nowheels.toml", "gear", "1 to 20"]);
}
