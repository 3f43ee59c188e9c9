//! `rollout crosswind-limit`: less friction never holds more crosswind on a monotone pair of
//! rows; each limit the bisection gives stays on the runway and one tolerance above it fails,
//! run again through `rollout simulate` with overrides built here (the crab that tracks the
//! centerline, `-asin(crosswind / airspeed)`, and a custom runway at 0.75 mu of sliding); a
//! dry certification row is the friction sweep's row at the dry surface's 0.8 / 0.6; bad input
//! exits 2 naming the argument or key. The Cessna 182's crabbed touchdown, short runs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

use rollout_tests::Guarded;
use serde_json::Value;

/// ft/s in a knot (1852 m / 3600 s over 0.3048 m).
const FPS_PER_KT: f64 = 1852.0 / 3600.0 / 0.3048;
const TOLERANCE_KT: f64 = 0.5;

fn scenario(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/scenarios")
        .join(format!("{name}.toml"))
}

fn cessna() -> PathBuf {
    scenario("cessna_182_crab_crosswind")
}

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("crosswind_limit_{name}"));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn rollout(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rollout"))
        .args(args)
        .output_within(Duration::from_secs(600))
}

fn ok(args: &[&str]) -> Output {
    let o = rollout(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

/// The friction sweep of the Cessna at `mu` (FROM:TO:STEP), reverse none: summary.json's rows.
fn sweep(out: &Path, mu: &str) -> Vec<Value> {
    let sc = cessna();
    ok(&[
        "crosswind-limit",
        sc.to_str().unwrap(),
        "--mu",
        mu,
        "--reverse",
        "none",
        "--tolerance-kt",
        &TOLERANCE_KT.to_string(),
        "--coarse-step-kt",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(out.join("crosswind_limit.csv").is_file());
    assert!(out.join("crosswind_limit.svg").is_file());
    assert!(out.join("crosswind_limit.png").is_file());
    json(&out.join("summary.json"))["rows"]
        .as_array()
        .unwrap()
        .clone()
}

/// Runs the Cessna through `rollout simulate` at `kt` of crosswind from the left on a custom
/// runway of peak `mu`: whether it stayed on, did not loop and came to rest.
fn kept(mu: f64, kt: f64, name: &str) -> bool {
    let airspeed_fps = 95.0; // the scenario's touchdown.airspeed_fps
    let w = kt * FPS_PER_KT;
    let crab_deg = -(w / airspeed_fps).asin().to_degrees();
    let out = tmp(name);
    let sc = cessna();
    let sets = [
        "run_log=false".to_string(),
        "runway.surface=custom".into(),
        format!("runway.mu_max={mu}"),
        format!("runway.mu_slide={}", 0.75 * mu),
        "pilot.landing.reverse=none".into(),
        format!("wind.crosswind_fps={w}"),
        format!("touchdown.crab_deg={crab_deg}"),
    ];
    let mut args = vec!["simulate", sc.to_str().unwrap()];
    for s in &sets {
        args.extend(["--set", s]);
    }
    args.extend(["--out", out.to_str().unwrap()]);
    ok(&args);
    let s = json(&out.join("summary.json"));
    let _ = std::fs::remove_dir_all(&out);
    !s["left_runway"].as_bool().unwrap()
        && s["peak_heading_deg"].as_f64().unwrap().abs() <= 90.0
        && !s["rest_time_s"].is_null()
}

#[test]
fn less_friction_holds_no_more_crosswind_and_each_limit_is_the_last_that_stays() {
    let out = tmp("pair");
    let rows = sweep(&out, "0.3:0.8:0.5");
    assert_eq!(rows.len(), 2);
    let (low, high) = (&rows[0], &rows[1]);
    assert_eq!(low["mu"].as_f64(), Some(0.3));
    assert_eq!(high["mu"].as_f64(), Some(0.8));
    for r in [low, high] {
        assert!(r["monotone"].as_bool().unwrap(), "{r}");
    }
    let limit = |r: &Value| r["limit_kt"].as_f64().unwrap();
    eprintln!(
        "Cessna 182, reverse none: {:.2} kt at mu 0.3, {:.2} kt at mu 0.8",
        limit(low),
        limit(high)
    );
    // On the slippery row a limit was found below the top of the search (else nothing here
    // could fail), and it is no higher than the grippier row's.
    assert!(!low["bracket_high_kt"].is_null(), "{low}");
    assert!(limit(low) <= limit(high), "{low} {high}");
    // The bisection's answer, run again as a single simulation: it stays, one tolerance above
    // fails.
    let (l, h) = (limit(low), low["bracket_high_kt"].as_f64().unwrap());
    assert!(h - l <= TOLERANCE_KT + 1e-12, "bracket {l}..{h}");
    assert!(kept(0.3, l, "at_limit"), "the limit {l} kt does not stay");
    assert!(
        !kept(0.3, l + TOLERANCE_KT, "above_limit"),
        "{} kt, one tolerance above the limit, stays",
        l + TOLERANCE_KT
    );
    // The CSV holds the same rows.
    let csv = std::fs::read_to_string(out.join("crosswind_limit.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("mu,reverse,limit_kt,bracket_low_kt,bracket_high_kt,monotone"));
    assert_eq!(lines.len(), 3, "{csv}");
    assert!(lines[1].starts_with("0.3,none,"), "{csv}");
}

#[test]
fn a_dry_certification_row_is_the_sweeps_row_at_the_dry_surfaces_friction() {
    let out = tmp("certification");
    let sc = cessna();
    let args = [
        "--tolerance-kt",
        "0.5",
        "--coarse-step-kt",
        "5",
        "--max-kt",
        "25",
    ];
    let mut a = vec!["crosswind-limit", sc.to_str().unwrap(), "--certification"];
    a.extend(args);
    a.extend(["--out", out.to_str().unwrap()]);
    ok(&a);
    let cert = json(&out.join("certification.json"));
    let row = &cert[0];
    assert_eq!(row["basis"].as_str(), Some("light"));
    let sweep_out = tmp("certification_sweep");
    let mut a = vec![
        "crosswind-limit",
        sc.to_str().unwrap(),
        "--mu",
        "0.8:0.8:0.1",
    ];
    a.extend(["--reverse", "none"]);
    a.extend(args);
    a.extend(["--out", sweep_out.to_str().unwrap()]);
    ok(&a);
    let sweep = json(&sweep_out.join("summary.json"));
    assert_eq!(
        row["limit"]["limit_kt"], sweep["rows"][0]["limit_kt"],
        "dry {row} against custom 0.8 / 0.6 {sweep}"
    );
    assert_eq!(row["limit"]["coarse"], sweep["rows"][0]["coarse"]);
    let csv = std::fs::read_to_string(out.join("certification.csv")).unwrap();
    assert!(
        csv.lines().nth(1).unwrap().starts_with("\"Cessna 182\","),
        "{csv}"
    );
}

#[test]
fn bad_input_exits_2_naming_the_argument_or_key() {
    let out = tmp("bad");
    let sc = cessna();
    let o = out.to_str().unwrap();
    let rolling = scenario("cessna_182_crosswind");
    for (args, named) in [
        (vec![sc.to_str().unwrap(), "--mu", "0:0.5:0.1"], "--mu"),
        (vec![sc.to_str().unwrap(), "--mu", "0.5:2.5:0.5"], "--mu"),
        (
            vec![sc.to_str().unwrap(), "--reverse", "sideways"],
            "--reverse",
        ),
        (
            vec![sc.to_str().unwrap(), "--tolerance-kt", "0"],
            "--tolerance-kt",
        ),
        (
            vec![sc.to_str().unwrap(), "--set", "wind.crosswind_fps=3"],
            "wind.crosswind_fps",
        ),
        (vec![rolling.to_str().unwrap()], "touchdown"),
        (
            vec![rolling.to_str().unwrap(), "--certification"],
            "touchdown",
        ),
    ] {
        let mut a = vec!["crosswind-limit"];
        a.extend(&args);
        a.extend(["--out", o]);
        let r = rollout(&a);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{a:?}: {err}");
        assert!(err.contains(named), "{a:?} does not name {named}: {err}");
    }
    assert!(!out.join("summary.json").exists());
}
