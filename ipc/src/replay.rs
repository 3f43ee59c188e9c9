//! `rollout replay --pilot-program`: a run flown again by a pilot *program*, in closed loop over
//! iceoryx2, against the wind samples as they arrived in the run (the replays that need no
//! transport are the core's, [`runtime::replay`]).

use std::path::Path;

use runtime::Mode;
use runtime::error::RuntimeError;
use runtime::replay::{Replayed, fly, overrides};
use runtime::runlog::RunLog;
use runtime::scenario::Scenario;

use crate::error::IpcError;
use crate::peers::IpcPeers;

/// How long a replay's pilot program may take to connect, and to answer one state.
const PROGRAM_CONNECT: std::time::Duration = std::time::Duration::from_secs(20);
const PROGRAM_ANSWER: std::time::Duration = std::time::Duration::from_secs(5);

/// Flies a pilot *program* again in closed loop against the recorded wind, in lockstep over
/// iceoryx2, under the run's fault policy. The program gets what the launcher gives every
/// pilot, `--scenario DIR/replay-inputs/scenario.toml --run-id ID --mode lockstep --out DIR
/// --set ...` (the replay's [`overrides`] with `extra`), so any pilot program runs unchanged;
/// no gust process runs. Its errors are the core's, as the other replays' are (a transport
/// error as [`RuntimeError::Transport`]).
pub fn closed_loop_program(
    sc: &Scenario,
    log: &RunLog,
    program: &Path,
    dir: &Path,
    extra: &[String],
) -> Result<Replayed, RuntimeError> {
    fly_program(sc, log, program, dir, extra).map_err(RuntimeError::from)
}

fn fly_program(
    sc: &Scenario,
    log: &RunLog,
    program: &Path,
    dir: &Path,
    extra: &[String],
) -> Result<Replayed, IpcError> {
    let fail = |problem: String| IpcError::PilotProgram {
        program: program.to_path_buf(),
        problem,
    };
    let run_id = format!("replay{}", std::process::id());
    let ns = bridge::RunNamespace::new(&run_id)?;
    let _ = bridge::cleanup_dead_nodes();
    let node = bridge::create_node(&ns, bridge::Role::Plant)?;
    let peers = IpcPeers::open(node, ns, Mode::Lockstep, PROGRAM_ANSWER)?;
    let mut peers = peers.with_recorded_winds(log.winds.clone());
    let mut cmd = std::process::Command::new(program);
    cmd.arg("--scenario")
        .arg(dir.join("replay-inputs/scenario.toml"))
        .args(["--run-id", &run_id, "--mode", "lockstep", "--out"])
        .arg(dir);
    for o in overrides(log, extra) {
        cmd.arg("--set").arg(o);
    }
    let mut child = cmd
        .stdin(std::process::Stdio::null())
        .spawn()
        .map_err(|e| fail(format!("could not be started: {e}")))?;
    let result = match peers.wait_for_peers(PROGRAM_CONNECT) {
        Err(e) => Err(e),
        Ok(()) => {
            let (r, last) = fly(sc, log, &mut peers);
            if let Some(last) = last {
                let _ = peers.send_finished(last);
            }
            r.map_err(IpcError::from)
        }
    };
    // The program stops on the finished state; one that does not is stopped.
    let t0 = std::time::Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(st)) => break Some(st),
            Ok(None) if t0.elapsed() < PROGRAM_ANSWER => {
                std::thread::sleep(std::time::Duration::from_millis(10))
            }
            _ => {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
        }
    };
    let r = result?;
    match status {
        Some(st) if st.success() => Ok(r),
        Some(st) => Err(fail(format!("ended with {st}"))),
        None => Err(fail(format!(
            "did not exit within {} s of the finished state; killed",
            PROGRAM_ANSWER.as_secs()
        ))),
    }
}
