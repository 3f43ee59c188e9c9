//! `rollout chaos` stopped by a signal while it holds a process stopped resumes that process
//! before it ends, and says why it ended.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The state letter of `pid` (R, S, T, ...).
fn state(pid: u32) -> Option<char> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    stat.rsplit_once(") ")?.1.chars().next()
}

fn sleeper() -> Child {
    Command::new("sleep")
        .arg("120")
        .spawn()
        .expect("sleep runs")
}

/// Records `pid` for `role` as scripts/launch.sh does: its start time (field 22 of
/// /proc/PID/stat) in OUT/pids/ROLE.start, then the pid in OUT/pids/ROLE.
fn write_pid(out: &Path, role: &str, pid: u32) {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    let start = stat
        .rsplit_once(") ")
        .unwrap()
        .1
        .split(' ')
        .nth(19)
        .unwrap();
    for (file, text) in [
        (format!("{role}.start"), start.to_string()),
        (role.to_string(), pid.to_string()),
    ] {
        let tmp = out.join("pids").join(format!("{file}.tmp"));
        std::fs::write(&tmp, text).unwrap();
        std::fs::rename(&tmp, out.join("pids").join(file)).unwrap();
    }
}

#[test]
fn a_signal_to_the_injector_resumes_what_it_holds_stopped() {
    for (sig, name) in [
        (libc::SIGTERM, "15"),
        (libc::SIGINT, "2"),
        (libc::SIGHUP, "1"),
    ] {
        let out =
            std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("chaos_sig{name}"));
        let _ = std::fs::remove_dir_all(&out);
        std::fs::create_dir_all(out.join("pids")).unwrap();
        // Stand-ins for the run's processes, each its own, so that a kill takes only one.
        let mut procs = vec![
            ("plant", sleeper()),
            ("pilot", sleeper()),
            ("gust", sleeper()),
        ];
        for (role, c) in &procs {
            write_pid(&out, role, c.id());
        }
        // Faults back to back, each stop far longer than the test.
        let mut chaos = Command::new(env!("CARGO_BIN_EXE_rollout"))
            .args(["chaos", "--out"])
            .arg(&out)
            .args([
                "--duration-s",
                "600",
                "--warmup-s",
                "0",
                "--gap-s",
                "0",
                "0",
            ])
            .args([
                "--peer-stop-s",
                "300",
                "300",
                "--plant-stop-s",
                "300",
                "300",
            ])
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let t0 = Instant::now();
        let held = loop {
            // A killed pilot is "restarted", as the launcher would.
            if let Some(i) = procs
                .iter_mut()
                .position(|(_, c)| c.try_wait().unwrap().is_some())
            {
                let c = sleeper();
                write_pid(&out, procs[i].0, c.id());
                procs[i].1 = c;
            }
            if let Some((role, c)) = procs.iter().find(|(_, c)| state(c.id()) == Some('T')) {
                break (*role, c.id());
            }
            assert!(
                t0.elapsed() < Duration::from_secs(30),
                "nothing was stopped"
            );
            std::thread::sleep(Duration::from_millis(5));
        };
        // SAFETY: kill(2) on the injector this test started.
        assert_eq!(unsafe { libc::kill(chaos.id() as i32, sig) }, 0);
        let t0 = Instant::now();
        let status = loop {
            if let Some(st) = chaos.try_wait().unwrap() {
                break st;
            }
            if t0.elapsed() > Duration::from_secs(30) {
                let _ = chaos.kill();
                panic!("signal {name}: the injector did not end");
            }
            std::thread::sleep(Duration::from_millis(10));
        };
        let err = std::io::read_to_string(chaos.stderr.take().unwrap()).unwrap();
        assert_eq!(status.code(), Some(128 + sig), "signal {name}: {err}");
        assert!(err.contains(&format!("stopped by signal {name}")), "{err}");
        assert_ne!(
            state(held.1),
            Some('T'),
            "signal {name}: the {} stays stopped",
            held.0
        );
        let log = std::fs::read_to_string(out.join("chaos_log.jsonl")).unwrap();
        assert!(
            log.lines()
                .any(|l| l.contains(&format!("\"pid\":{}", held.1))),
            "signal {name}: the stop in progress is logged: {log}"
        );
        for (_, mut c) in procs {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}
