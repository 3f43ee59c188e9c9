//! `rollout`'s exit code follows from the kind of its error, through the binary: 2 for bad
//! input (a config file, a range, a missing or conflicting option), 1 for a run that failed,
//! 128 + n when stopped by signal n. Every child has a deadline and is killed when its test ends.

use std::os::unix::process::ExitStatusExt as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::Duration;

use rollout_tests::{Guarded, signal};

fn repo(p: &str) -> PathBuf {
    rollout_tests::root().join(p)
}

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("exit_codes_{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `rollout ARGS`, run from the repository root, its stderr piped.
fn rollout(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rollout"));
    c.args(args)
        .current_dir(repo(""))
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

/// Runs `rollout ARGS` to its end (at most 60 s): the exit code and stderr.
fn run(args: &[&str]) -> (Option<i32>, String) {
    let o = rollout(args).output_within(Duration::from_secs(60));
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

const SGS: &str = "configs/aircraft/sgs_1_34.toml";

/// `rollout roots` on the aircraft file `file` at 40 ft/s: exit code and stderr.
fn roots_at_40_fps(file: &Path) -> (Option<i32>, String) {
    run(&[
        "roots",
        "--aircraft",
        file.to_str().unwrap(),
        "--speed-fps",
        "40",
    ])
}

/// A copy in `dir` of the shipped file `src` with its first line starting with `key` replaced by
/// `line` (removed if empty), named after both.
fn edited(dir: &Path, src: &str, key: &str, line: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo(src)).unwrap();
    let mut done = false;
    let lines: Vec<&str> = text
        .lines()
        .map(|l| {
            if !done && l.starts_with(key) {
                done = true;
                line
            } else {
                l
            }
        })
        .collect();
    assert!(done, "{src} has a {key} line");
    let path = dir.join(format!("{key}_{}.toml", line.len()));
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    path
}

/// The shipped sailplane with its `mass_slug` line replaced by `line` (removed if empty).
fn aircraft_with_mass(dir: &Path, line: &str) -> PathBuf {
    edited(dir, SGS, "mass_slug", line)
}

#[test]
fn a_bad_config_file_exits_2_naming_the_file_the_key_and_the_range() {
    let dir = tmp("config");
    for (line, what) in [("mass_slug = -5.0", "got -5"), ("", "missing")] {
        let file = aircraft_with_mass(&dir, line);
        let (code, err) = roots_at_40_fps(&file);
        assert_eq!(code, Some(2), "{what}: {err}");
        for part in [
            file.to_str().unwrap(),
            "mass.mass_slug",
            "[0.001, 10000000] slug",
            what,
        ] {
            assert!(err.contains(part), "{what}: `{part}` not in {err}");
        }
    }
}

/// The shipped c172x import with `tables` in place of its own aero tables, written to `dir` as
/// `NAME.toml`.
fn c172x_with(dir: &Path, name: &str, tables: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo("configs/aircraft/jsbsim_c172x.toml")).unwrap();
    let mut own = false;
    let kept: String = text
        .lines()
        .filter(|l| {
            let t = l.trim_start();
            if t.starts_with('[') {
                own = t.starts_with("[aero.sideslip]") || t.starts_with("[aero.alpha]");
            }
            !own
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, kept + "\n" + tables + "\n").unwrap();
    path
}

#[test]
fn a_bad_aero_table_exits_2_naming_the_file_the_key_and_why() {
    let dir = tmp("aero_tables");
    let cases = [
        (
            "not_rising",
            "[aero.sideslip]\nbeta_deg = [0.0, 10.0, 5.0]\ncd = [0.0, 0.0297, 0.0149]",
            "aero.sideslip.beta_deg",
            "must be strictly rising",
        ),
        (
            "lengths",
            "[aero.sideslip]\nbeta_deg = [0.0, 5.0, 10.0]\ncy = [0.0, -0.03]",
            "aero.sideslip.cy",
            "has 2 values but beta_deg has 3",
        ),
        (
            "not_finite",
            "[aero.alpha]\nalpha_deg = [-5.0, 0.0, 10.0]\ncl = [0.0, nan, 1.2]",
            "aero.alpha.cl",
            "got NaN at index 1",
        ),
        (
            "nonzero",
            "[aero.sideslip]\nbeta_deg = [0.0, 5.0]\ncn = [0.002, 0.01]",
            "aero.sideslip.cn",
            "must be 0 at beta_deg = 0",
        ),
        (
            "range",
            "[aero.sideslip]\nbeta_deg = [0.0, 45.0, 120.0]\ncd = [0.0, 0.1, 0.2]",
            "aero.sideslip.beta_deg",
            "each in [0, 90] deg, got 120 at index 2",
        ),
        (
            "one_point",
            "[aero.alpha]\nalpha_deg = [0.0]\ncl = [0.3]",
            "aero.alpha.alpha_deg",
            "an array of 2 to 256 finite numbers",
        ),
        (
            "unknown",
            "[aero.alpha]\nalpha_deg = [0.0, 5.0]\ncz = [0.0, 0.1]",
            "aero.alpha.cz",
            "unknown key; allowed keys here: alpha_deg, cl, cd, cm",
        ),
    ];
    for (name, tables, key, why) in cases {
        let file = c172x_with(&dir, name, tables);
        let (code, err) = roots_at_40_fps(&file);
        assert_eq!(code, Some(2), "{name}: {err}");
        for part in [file.to_str().unwrap(), key, why] {
            assert!(err.contains(part), "{name}: `{part}` not in {err}");
        }
    }
    // The same tables, well formed, load and run.
    let good = c172x_with(
        &dir,
        "good",
        "[aero.sideslip]\nbeta_deg = [0.0, 5.0, 10.0]\ncd = [0.0, 0.0149, 0.0297]\n\n\
         [aero.alpha]\nalpha_deg = [-5.0, 0.0, 10.0]\ncl = [-0.2, 0.27, 1.2]",
    );
    let (code, err) = roots_at_40_fps(&good);
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn a_bad_range_exits_2() {
    let (code, err) = run(&[
        "sweep",
        "xn",
        "--aircraft",
        SGS,
        "--speed-fps",
        "40",
        "--from",
        "0",
        "--to",
        "1",
        "--step",
        "0",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--from 0 --to 1 --step 0"), "{err}");
    assert!(err.contains("STEP must be > 0"), "{err}");
}

#[test]
fn a_missing_option_exits_2() {
    let (code, err) = run(&[
        "sweep",
        "xn",
        "--aircraft",
        SGS,
        "--from",
        "0",
        "--to",
        "1",
        "--step",
        "0.5",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("an XN sweep needs --speed-fps"), "{err}");
}

#[test]
fn an_out_of_range_option_exits_2() {
    let (code, err) = run(&[
        "roots",
        "--aircraft",
        SGS,
        "--speed-fps",
        "40",
        "--xn-main-ft",
        "1000",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("--xn-main-ft must be finite, within +/-500 ft (got 1000)"),
        "{err}"
    );
}

#[test]
fn conflicting_options_exit_2() {
    // Refused by the library: a speed sweep runs at every speed of its range.
    let (code, err) = run(&[
        "sweep",
        "speed",
        "--aircraft",
        SGS,
        "--speed-fps",
        "40",
        "--from",
        "20",
        "--to",
        "40",
        "--step",
        "10",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("a speed sweep takes no --speed-fps"), "{err}");
    // Refused by clap.
    let (code, err) = run(&[
        "sweep",
        "xn",
        "--aircraft",
        SGS,
        "--speed-fps",
        "40",
        "--from",
        "0",
        "--to",
        "1",
        "--step",
        "0.5",
        "--json",
        "--csv",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("cannot be used with"), "{err}");
}

#[test]
fn a_run_that_fails_exits_1() {
    // The output directory cannot be created: a file is in its way.
    let dir = tmp("failed");
    let file = dir.join("in_the_way");
    std::fs::write(&file, "").unwrap();
    let out = file.join("run");
    let (code, err) = run(&[
        "simulate",
        "configs/scenarios/sgs_1_34_doublet.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains(&format!("creating {}", out.display())),
        "{err}"
    );
}

/// Starts `rollout ARGS`, lets it work for `after`, sends SIGTERM and returns how it ended.
fn terminated(args: &[&str], after: Duration) -> ExitStatus {
    let mut r = rollout(args).start();
    std::thread::sleep(after);
    assert!(r.try_wait().is_none(), "rollout ended before the signal");
    signal(r.id(), libc::SIGTERM);
    r.wait_timeout(Duration::from_secs(30)).status
}

#[test]
fn a_command_killed_by_sigterm_ends_by_the_signal() {
    // An envelope holds no signal handler: the default action ends it, as the shell's 143.
    let out = tmp("signal_envelope");
    let s = terminated(
        &[
            "envelope",
            "configs/scenarios/sgs_1_34_bank_into_swerve.toml",
            "--vary",
            "aircraft.gear[0].xn_ft=-0.5:1.5:0.01",
            "--vary",
            "wind.crosswind_fps=5:25:0.1",
            "--threads",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_millis(500),
    );
    assert!(
        s.code() == Some(143) || s.signal() == Some(libc::SIGTERM),
        "{s:?}"
    );
}

#[test]
fn a_command_that_catches_sigterm_exits_128_plus_15() {
    // The continuous probe's iceoryx2 node catches SIGTERM and ends its loop cleanly; the
    // command then exits 143 itself (it exited 0 before).
    let out = tmp("signal_probe").join("windows.jsonl");
    let s = terminated(
        &[
            "clockprobe",
            "--continuous",
            "--duration-s",
            "60",
            "--report-every-s",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_secs(3),
    );
    assert_eq!(s.code(), Some(143), "{s:?}");
}

#[test]
fn a_bad_wheel_or_runway_slope_exits_2_naming_the_file_the_key_and_the_range() {
    // The Cessna 182 (brush law): its first main's torque capacity and inertia removed, its
    // relaxation length and inertia not positive, and a runway sloping 6 %.
    let dir = tmp("wheels");
    let cessna = "configs/aircraft/cessna_182.toml";
    let first = |key: &str, line: &str| edited(&dir, cessna, key, line);
    let scenario = repo("configs/scenarios/cessna_182_crosswind.toml");
    let cases = [
        (
            first("brake_torque_max_lbf_ft", ""),
            "gear[0].brake_torque_max_lbf_ft",
            "missing",
            "[0.01, 10000000]",
        ),
        (
            first("wheel_inertia_slug_ft2", ""),
            "gear[0].wheel_inertia_slug_ft2",
            "missing",
            "[0.000001, 10000]",
        ),
        (
            first("relaxation_length_ft", "relaxation_length_ft = 0.0"),
            "gear[0].relaxation_length_ft",
            "got 0",
            "[0.01, 20]",
        ),
        (
            first("wheel_inertia_slug_ft2", "wheel_inertia_slug_ft2 = -0.1"),
            "gear[0].wheel_inertia_slug_ft2",
            "got -0.1",
            "[0.000001, 10000]",
        ),
    ];
    for (file, key, what, range) in &cases {
        let set = format!("aircraft={}", file.display());
        let (code, err) = run(&[
            "simulate",
            scenario.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
            "--set",
            &set,
        ]);
        assert_eq!(code, Some(2), "{key}: {err}");
        for part in [file.to_str().unwrap(), key, what, range] {
            assert!(err.contains(part), "{key}: `{part}` not in {err}");
        }
    }
    let (code, err) = run(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
        "--set",
        "runway.slope_pct=6",
    ]);
    assert_eq!(code, Some(2), "{err}");
    for part in [
        "cessna_182_crosswind.toml",
        "runway.slope_pct",
        "[-5, 5]",
        "6",
    ] {
        assert!(err.contains(part), "`{part}` not in {err}");
    }
}

#[test]
fn a_bad_touchdown_engine_or_failure_exits_2_naming_the_file_the_key_and_the_range() {
    let dir = tmp("landing");
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    let b747 = repo("configs/scenarios/boeing_747_ice_reverse.toml");
    let b747 = b747.to_str().unwrap();
    // Out of range on the scenario or the aircraft, through --set.
    for (set, file, key, range) in [
        (
            "touchdown.sink_fps=25",
            "boeing_747_ice_reverse.toml",
            "touchdown.sink_fps",
            "[0, 20]",
        ),
        (
            "touchdown.crab_deg=35",
            "boeing_747_ice_reverse.toml",
            "touchdown.crab_deg",
            "[-30, 30]",
        ),
        (
            "aircraft.engines[0].xn_ft=300",
            "boeing_747_100.toml",
            "engines[0].xn_ft",
            "outside the airframe's box",
        ),
        (
            "aircraft.engines[1].reverse_efficiency=1.5",
            "boeing_747_100.toml",
            "engines[1].reverse_efficiency",
            "[0, 1]",
        ),
    ] {
        let (code, err) = run(&["simulate", b747, "--out", out, "--set", set]);
        assert_eq!(code, Some(2), "{set}: {err}");
        for part in [file, key, range] {
            assert!(err.contains(part), "{set}: `{part}` not in {err}");
        }
    }
    // A failure naming a unit the aircraft does not have: the scenario file edited (its aircraft
    // and pilot given by absolute path, as the copy lives elsewhere).
    let src = "configs/scenarios/boeing_737_one_reverser.toml";
    let aircraft = format!(
        "aircraft={}",
        repo("configs/aircraft/jsbsim_737_landing.toml").display()
    );
    let pilot = format!(
        "pilot={}",
        repo("configs/pilots/boeing_737_landing.toml").display()
    );
    for (key, line, names) in [
        (
            "reverser_inop",
            "reverser_inop = [\"center\"]",
            "left, right",
        ),
        (
            "brake_inop",
            "brake_inop = [\"Tail Skid\"]",
            "Nose Gear, Left Main Gear, Right Main Gear",
        ),
    ] {
        let file = edited(&dir, src, key, line);
        let (code, err) = run(&[
            "simulate",
            file.to_str().unwrap(),
            "--out",
            out,
            "--set",
            &aircraft,
            "--set",
            &pilot,
        ]);
        assert_eq!(code, Some(2), "{key}: {err}");
        for part in [
            file.file_name().unwrap().to_str().unwrap(),
            &format!("failures.{key}"),
            names,
        ] {
            assert!(err.contains(part), "{key}: `{part}` not in {err}");
        }
    }
}
