//! `rollout envelope`: envelope.csv is a plain CSV whose grid is in the envelope.json beside it,
//! grid rows equal single runs, shards merge into the one run byte for byte (and a part without
//! its envelope.json is an error naming it), Monte Carlo does not depend on threads or shards,
//! refinement stays in its bracket, and bad `--vary` arguments are errors naming the key.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

use rollout_tests::Guarded;
use runtime::inproc;

const SCENARIO: &str = "sgs_1_34_bank_into_swerve";
const XN: &str = "aircraft.gear[0].xn_ft=0.25:1.0:0.75";
const WIND: &str = "wind.crosswind_fps=15:25:5";
const SHORT: &str = "duration_s=20";
const TURB: [&str; 3] = [
    "wind.turbulence_model=gauss_markov",
    "wind.turbulence_sigma_fps=4",
    "wind.turbulence_time_constant_s=0.5",
];

fn scenario() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/scenarios")
        .join(format!("{SCENARIO}.toml"))
}

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("envelope_{name}"));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn rollout(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rollout"))
        .args(args)
        .output_within(Duration::from_secs(600))
}

fn ok(args: &[&str]) {
    let o = rollout(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// `rollout envelope SCENARIO --vary ... [extra] --out out`.
fn envelope(out: &Path, vary: &[&str], extra: &[&str]) {
    let sc = scenario();
    let mut a = vec!["envelope", sc.to_str().unwrap()];
    for v in vary {
        a.extend(["--vary", v]);
    }
    a.extend_from_slice(extra);
    a.extend(["--out", out.to_str().unwrap()]);
    ok(&a);
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The column line and the rows of a CSV file, read as any CSV reader reads it: every line a
/// record of comma-separated fields (these files quote nothing), the first the column names.
fn read_plain_csv(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = read(p);
    assert!(text.ends_with('\n'), "{}: ends with a newline", p.display());
    let mut records = text
        .lines()
        .map(|l| l.split(',').map(String::from).collect::<Vec<_>>());
    let columns = records.next().expect("a column line");
    let rows: Vec<Vec<String>> = records.collect();
    for (n, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), columns.len(), "{}: row {}", p.display(), n + 1);
    }
    (columns, rows)
}

/// Checks that `dir/envelope.csv` is a plain CSV of shard `shard` of `count` whose grid is
/// `dir/envelope.json`'s: the columns start with its varied keys, and the rows are its cases
/// of that shard with their key values, in grid order (first key slowest).
fn check_csv_against_sidecar(dir: &Path, shard: usize, count: usize) {
    let (columns, rows) = read_plain_csv(&dir.join("envelope.csv"));
    let side: serde_json::Value = serde_json::from_str(&read(&dir.join("envelope.json"))).unwrap();
    assert_eq!(side["shard_index"], shard, "{side}");
    assert_eq!(side["shard_count"], count, "{side}");
    let grid = &side["grid"];
    let vary = grid["vary"].as_array().unwrap();
    let keys: Vec<&str> = vary.iter().map(|v| v["key"].as_str().unwrap()).collect();
    assert_eq!(columns[..keys.len()], keys, "{columns:?}");
    let tail = if grid["monte_carlo"] == 0 {
        "left_runway,left_runway_time_s,peak_lateral_offset_ft,peak_heading_deg,rudder_saturation_time_s,ground_loop"
    } else {
        "runs,left_runway_count,p_left_runway,p_low,p_high,ground_loop_count"
    };
    assert_eq!(columns[keys.len()..].join(","), tail);
    // The grid's cases, first key slowest.
    let mut cases: Vec<Vec<f64>> = vec![vec![]];
    for v in vary {
        let values: Vec<f64> = v["values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        cases = cases
            .iter()
            .flat_map(|c| values.iter().map(move |x| [c.as_slice(), &[*x]].concat()))
            .collect();
    }
    assert_eq!(grid["cases"], cases.len(), "{side}");
    let want: Vec<Vec<f64>> = cases.into_iter().skip(shard).step_by(count).collect();
    let got: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| r[..keys.len()].iter().map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(got, want, "{}", dir.display());
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

#[test]
fn grid_rows_equal_single_runs_and_the_map_is_drawn() {
    let out = tmp("rows");
    envelope(&out, &[XN, WIND], &["--set", SHORT, "--threads", "2"]);
    check_csv_against_sidecar(&out, 0, 1);
    let csv = read(&out.join("envelope.csv"));
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 6);
    let mut left = 0;
    for (k, (xn, w)) in [0.25, 1.0]
        .iter()
        .flat_map(|x| [15.0, 20.0, 25.0].map(|w| (*x, w)))
        .enumerate()
    {
        let set = vec![
            SHORT.to_string(),
            format!("aircraft.gear[0].xn_ft={xn}"),
            format!("wind.crosswind_fps={w}"),
        ];
        let (sc, pilot) = inproc::load(&scenario(), &set).unwrap();
        let s = inproc::run(&sc, &pilot).unwrap().summary;
        left += usize::from(s.left_runway);
        let want = format!(
            "{xn},{w},{},{},{},{},{},{}",
            u8::from(s.left_runway),
            opt(s.left_runway_time_s),
            s.peak_lateral_offset_ft,
            s.peak_heading_deg,
            opt(s.rudder_saturation_time_s),
            u8::from(s.peak_heading_deg.abs() > 90.0)
        );
        assert_eq!(rows[k], want, "case {k}");
    }
    assert!(left > 0 && left < 6, "outcomes vary: {left} of 6 leave");
    // And one case through `rollout simulate` itself, read from its summary.json.
    let sim = tmp("rows_sim");
    ok(&[
        "simulate",
        scenario().to_str().unwrap(),
        "--set",
        SHORT,
        "--set",
        "aircraft.gear[0].xn_ft=0.25",
        "--set",
        "wind.crosswind_fps=25",
        "--out",
        sim.to_str().unwrap(),
    ]);
    let s: serde_json::Value = serde_json::from_str(&read(&sim.join("summary.json"))).unwrap();
    let f: Vec<&str> = rows[2].split(',').collect();
    assert_eq!(f[2], if s["left_runway"] == true { "1" } else { "0" });
    assert_eq!(
        f[4],
        format!("{}", s["peak_lateral_offset_ft"].as_f64().unwrap())
    );
    for f in [
        "envelope.svg",
        "envelope.png",
        "summary.json",
        "envelope.json",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
}

#[test]
fn shards_merge_into_the_one_run_byte_for_byte() {
    let one = tmp("shard_one");
    envelope(&one, &[XN, WIND], &["--set", SHORT]);
    let mut parts = Vec::new();
    for i in 0..4 {
        let p = tmp(&format!("shard_part{i}"));
        let shard = format!("{i}/4");
        envelope(&p, &[XN, WIND], &["--set", SHORT, "--shard", &shard]);
        check_csv_against_sidecar(&p, i, 4);
        parts.push(p);
    }
    let merged = tmp("shard_merged");
    let mut a = vec!["envelope", "merge"];
    a.extend(parts.iter().map(|p| p.to_str().unwrap()));
    a.extend(["--out", merged.to_str().unwrap()]);
    ok(&a);
    assert_eq!(
        read(&one.join("envelope.csv")),
        read(&merged.join("envelope.csv"))
    );
    assert_eq!(
        read(&one.join("summary.json")),
        read(&merged.join("summary.json"))
    );
    assert_eq!(
        read(&one.join("envelope.json")),
        read(&merged.join("envelope.json"))
    );
    // Merging the one run's directory into itself draws its plots again and changes no file.
    let again = tmp("shard_again");
    std::fs::create_dir_all(&again).unwrap();
    for f in ["envelope.csv", "envelope.json"] {
        std::fs::copy(one.join(f), again.join(f)).unwrap();
    }
    let a = again.to_str().unwrap();
    ok(&["envelope", "merge", a, "--out", a]);
    for f in [
        "envelope.csv",
        "envelope.json",
        "summary.json",
        "envelope.svg",
    ] {
        assert_eq!(read(&one.join(f)), read(&again.join(f)), "{f}");
    }
    // A CSV without the envelope.json beside it is an error naming the missing file.
    let lone = tmp("shard_lone");
    std::fs::create_dir_all(&lone).unwrap();
    std::fs::copy(parts[0].join("envelope.csv"), lone.join("envelope.csv")).unwrap();
    let mut a = vec!["envelope", "merge", lone.to_str().unwrap()];
    a.extend(parts[1..].iter().map(|p| p.to_str().unwrap()));
    a.extend(["--out", merged.to_str().unwrap()]);
    let o = rollout(&a);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let missing = lone.join("envelope.json");
    assert!(
        err.contains(&format!("{}: no such file", missing.display())),
        "{err}"
    );
    // An incomplete set of shards is an error.
    let o = rollout(&[
        "envelope",
        "merge",
        parts[0].to_str().unwrap(),
        parts[1].to_str().unwrap(),
        "--out",
        tmp("shard_bad").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing"));
    // So is a shard of another grid.
    let other = tmp("shard_other");
    envelope(
        &other,
        &[XN, WIND],
        &["--set", "duration_s=5", "--shard", "1/4"],
    );
    let mut a = vec!["envelope", "merge", parts[0].to_str().unwrap()];
    a.extend([other.to_str().unwrap(), parts[2].to_str().unwrap()]);
    a.extend([parts[3].to_str().unwrap(), "--out"]);
    let bad = tmp("shard_bad2");
    a.push(bad.to_str().unwrap());
    let o = rollout(&a);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("different grid"));
}

#[test]
fn monte_carlo_does_not_depend_on_threads_or_shards() {
    let mut extra = vec![
        "--set",
        "duration_s=15",
        "--monte-carlo",
        "3",
        "--seed",
        "7",
    ];
    for t in TURB {
        extra.extend(["--set", t]);
    }
    let vary = [
        "wind.crosswind_fps=15:25:10",
        "aircraft.gear[0].xn_ft=0.25:1.0:0.75",
    ];
    let t1 = tmp("mc_t1");
    let t2 = tmp("mc_t2");
    envelope(
        &t1,
        &vary,
        &[extra.as_slice(), &["--threads", "1"]].concat(),
    );
    envelope(
        &t2,
        &vary,
        &[extra.as_slice(), &["--threads", "2"]].concat(),
    );
    let csv = read(&t1.join("envelope.csv"));
    assert_eq!(csv, read(&t2.join("envelope.csv")));
    assert!(csv.lines().next().unwrap().contains("p_low,p_high"));
    check_csv_against_sidecar(&t1, 0, 1);
    let (a, b) = (tmp("mc_s0"), tmp("mc_s1"));
    envelope(&a, &vary, &[extra.as_slice(), &["--shard", "0/2"]].concat());
    envelope(&b, &vary, &[extra.as_slice(), &["--shard", "1/2"]].concat());
    check_csv_against_sidecar(&b, 1, 2);
    let m = tmp("mc_merged");
    ok(&[
        "envelope",
        "merge",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        m.to_str().unwrap(),
    ]);
    assert_eq!(csv, read(&m.join("envelope.csv")));
    // Without a turbulence model, Monte Carlo is refused.
    let sc = scenario();
    let o = rollout(&[
        "envelope",
        sc.to_str().unwrap(),
        "--vary",
        WIND,
        "--monte-carlo",
        "2",
        "--out",
        tmp("mc_bad").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("wind.turbulence_model"));
}

#[test]
fn refinement_finds_a_limit_inside_its_grid_bracket() {
    let out = tmp("refine");
    envelope(&out, &[XN, WIND], &["--set", SHORT, "--refine", "0.5"]);
    let s: serde_json::Value = serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    let mut refined = 0;
    for l in s["limits"].as_array().unwrap() {
        if let (Some(lo), Some(hi)) = (l["grid_stays"].as_f64(), l["grid_leaves"].as_f64()) {
            let (rs, rl) = (
                l["refined_stays"].as_f64().unwrap(),
                l["refined_leaves"].as_f64().unwrap(),
            );
            assert!(lo <= rs && rs < rl && rl <= hi, "{l}");
            assert!(rl - rs <= 0.5, "{l}");
            refined += 1;
            // The refined values are what a single run gives on either side.
            let run = |w: f64| {
                let set = vec![
                    SHORT.to_string(),
                    format!("aircraft.gear[0].xn_ft={}", l["at"][0]),
                    format!("wind.crosswind_fps={w}"),
                ];
                let (sc, p) = inproc::load(&scenario(), &set).unwrap();
                inproc::run(&sc, &p).unwrap().summary.left_runway
            };
            assert!(!run(rs) && run(rl), "{l}");
        }
    }
    assert!(refined > 0, "{s}");
}

#[test]
fn bad_vary_arguments_are_errors_naming_the_key() {
    let sc = scenario();
    for (vary, want) in [
        ("wind.no_such_key=1:2:1", "no_such_key"),
        ("wind.crosswind_fps=1:2:0", "wind.crosswind_fps"),
        ("wind.crosswind_fps=1:2", "wind.crosswind_fps"),
        ("wind.crosswind_fps=a:2:1", "wind.crosswind_fps"),
        (
            "aircraft.gear[0].xn_ft=0:1e9:1e-3",
            "aircraft.gear[0].xn_ft",
        ),
    ] {
        let o = rollout(&[
            "envelope",
            sc.to_str().unwrap(),
            "--vary",
            vary,
            "--out",
            tmp("bad").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{vary}: bad input");
        assert!(err.contains(want), "{vary}: {err}");
    }
}

/// The README's grid (9 gear positions by 9 crosswinds, 45 s each): a case that ends 2 s after
/// the aircraft came to rest (the default for sweeps) gives the row a full-length run gives.
#[test]
fn ending_a_case_at_rest_changes_no_row_of_the_readme_grid() {
    let grid = [
        "aircraft.gear[0].xn_ft=-0.5:1.5:0.25",
        "wind.crosswind_fps=5:25:2.5",
    ];
    let (early, full) = (tmp("rest_early"), tmp("rest_full"));
    envelope(&early, &grid, &[]);
    envelope(&full, &grid, &["--set", "end_after_rest_s=0"]);
    let rows = |d: &Path| {
        read(&d.join("envelope.csv"))
            .lines()
            .map(String::from)
            .collect::<Vec<_>>()
    };
    let (a, b) = (rows(&early), rows(&full));
    assert_eq!(a.len(), 82, "header and 81 rows");
    assert_eq!(a, b);
    // The early end does act: most cases stop before 45 s (the default scenario's aircraft
    // stops after about 28 s), and a full run's summary says when it came to rest.
    let set = vec![
        "aircraft.gear[0].xn_ft=0.25".to_string(),
        "wind.crosswind_fps=5".to_string(),
    ];
    let (sc, pilot) = inproc::load(&scenario(), &set).unwrap();
    let full_run = inproc::run(&sc, &pilot).unwrap().summary;
    let rest = full_run.rest_time_s.expect("comes to rest within 45 s");
    assert!(!full_run.ended_at_rest && full_run.ticks == 45_000);
    let early_run = inproc::run(&sc.for_sweep(), &pilot).unwrap().summary;
    assert!(early_run.ended_at_rest, "{early_run:?}");
    assert!(
        (early_run.duration_s - (rest + 2.0)).abs() < 2e-3,
        "{early_run:?} vs rest {rest}"
    );
    assert_eq!(early_run.left_runway, full_run.left_runway);
    assert_eq!(early_run.peak_heading_deg, full_run.peak_heading_deg);
    assert_eq!(early_run.rest_time_s, full_run.rest_time_s);
}
