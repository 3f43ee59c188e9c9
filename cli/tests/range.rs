//! `rollout sweep` and `rollout envelope` read their ranges with the one `analysis::range::Range`:
//! the same points (never past TO) and the same refusals.

use rollout_tests::Guarded;
use std::path::PathBuf;
use std::process::{Command, Output};
use std::time::Duration;

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(path)
}

fn rollout(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rollout"))
        .args(args)
        .output_within(Duration::from_secs(60))
}

/// `rollout sweep xn` of the SGS 1-34 at 60 ft/s over FROM:TO:STEP, with `extra` arguments.
fn sweep(from: &str, to: &str, step: &str, extra: &[&str]) -> Output {
    let aircraft = repo("configs/aircraft/sgs_1_34.toml");
    let mut args = vec![
        "sweep",
        "xn",
        "--aircraft",
        aircraft.to_str().unwrap(),
        "--speed-fps",
        "60",
        "--from",
        from,
        "--to",
        to,
        "--step",
        step,
    ];
    args.extend_from_slice(extra);
    rollout(&args)
}

/// The XN column of `rollout sweep xn --csv` over FROM:TO:STEP.
fn sweep_xn(from: &str, to: &str, step: &str) -> Vec<f64> {
    let o = sweep(from, to, step, &["--csv"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "xn_main_ft").unwrap();
    lines
        .map(|l| l.split(',').nth(col).unwrap().parse().unwrap())
        .collect()
}

/// The first column of `rollout envelope`'s envelope.csv varying the crosswind over RANGE.
fn envelope_winds(range: &str) -> Vec<f64> {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("range_{range}"));
    let _ = std::fs::remove_dir_all(&out);
    let scenario = repo("configs/scenarios/sgs_1_34_doublet.toml");
    let o = rollout(&[
        "envelope",
        scenario.to_str().unwrap(),
        "--vary",
        &format!("wind.crosswind_fps={range}"),
        "--set",
        "duration_s=0.5",
        "--threads",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("envelope.csv")).unwrap();
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

#[test]
fn a_sweep_stops_at_the_last_step_within_to() {
    assert_eq!(sweep_xn("0", "1", "0.4"), vec![0.0, 0.4, 0.8]);
    assert_eq!(sweep_xn("-1", "1", "0.5"), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
    let v = sweep_xn("0", "1", "0.1");
    assert_eq!(v.len(), 11, "{v:?}");
    assert_eq!(*v.last().unwrap(), 1.0);
    assert_eq!(sweep_xn("0.3", "0.3", "1"), vec![0.3]);
}

#[test]
fn an_envelope_varies_a_key_over_the_same_points() {
    assert_eq!(envelope_winds("0:1:0.4"), vec![0.0, 0.4, 0.8]);
    assert_eq!(
        envelope_winds("-1:-0.25:0.25"),
        vec![-1.0, -0.75, -0.5, -0.25]
    );
}

#[test]
fn both_refuse_a_bad_range_with_the_same_reason() {
    let scenario = repo("configs/scenarios/sgs_1_34_doublet.toml");
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("range_bad");
    for ((from, to, step), reason) in [
        (("0", "1", "0"), "STEP must be > 0"),
        (("0", "1", "-0.1"), "STEP must be > 0"),
        (("1", "0", "0.1"), "TO (0) is below FROM (1)"),
    ] {
        let sweep = sweep(from, to, step, &[]);
        let envelope = rollout(&[
            "envelope",
            scenario.to_str().unwrap(),
            "--vary",
            &format!("wind.crosswind_fps={from}:{to}:{step}"),
            "--out",
            out.to_str().unwrap(),
        ]);
        for (what, o) in [("sweep", sweep), ("envelope", envelope)] {
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{what} {from}:{to}:{step}: {err}");
            assert!(err.contains(reason), "{what} {from}:{to}:{step}: {err}");
        }
    }
}
