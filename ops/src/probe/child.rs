//! The probe's answering processes: started (`rollout clockprobe --answer ROLE`), checked
//! while they connect, finished with their real-time report, and the answering side itself.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use bridge::Role;
use bridge::messages::{PilotCommand, WindSample};
use runtime::Mode;
use runtime::rt::RtReport;

use super::request::RtRequest;
use super::{AnswerRole, CONNECT_TIMEOUT, PEER_TIMEOUT};
use crate::error::{OpsError, Result};

/// What an answering process left when it finished: its real-time report, if it wrote one,
/// and why it did not end well, if it did not.
#[derive(Debug, Clone, Default)]
pub(super) struct Finished {
    /// Its real-time report.
    pub(super) rt: Option<RtReport>,
    /// Its exit status or the wait's error, when not a success.
    pub(super) warning: Option<String>,
}
/// One answering process of the probe (`rollout clockprobe --answer ROLE`), killed if dropped
/// before [`Answerer::finish`].
pub(super) struct Answerer {
    child: Option<Child>,
    name: String,
    report: PathBuf,
}

impl Answerer {
    /// Starts the answering process for `role` in namespace `run_id`; `name` keys its
    /// real-time report.
    pub(super) fn spawn(
        name: &str,
        role: AnswerRole,
        run_id: &str,
        lockstep: bool,
        pin: Option<usize>,
        rt: &RtRequest,
    ) -> Result<Self> {
        let exe = std::env::current_exe().map_err(|e| OpsError::io("locating this binary", e))?;
        let report = std::env::temp_dir().join(format!(
            "rollout-clockprobe-{}-{name}-rt.json",
            std::process::id()
        ));
        let _ = std::fs::remove_file(&report);
        let mut cmd = Command::new(exe);
        cmd.args(["clockprobe", "--answer", role.as_str(), "--run-id", run_id])
            .arg("--rt-report")
            .arg(&report)
            .args(rt.child_args())
            .stdout(Stdio::null());
        if lockstep {
            cmd.arg("--lockstep");
        }
        if let Some(cpu) = pin {
            cmd.args(["--pin-cpu", &cpu.to_string()]);
        }
        let child = cmd
            .spawn()
            .map_err(|e| OpsError::io(format!("starting the probe's {name} process"), e))?;
        Ok(Answerer {
            child: Some(child),
            name: name.to_string(),
            report,
        })
    }

    /// An error if the process has already exited (it cannot answer any more).
    fn check_running(&mut self) -> Result<()> {
        if let Some(child) = self.child.as_mut()
            && let Some(status) = child.try_wait().map_err(|e| {
                OpsError::io(format!("waiting for the probe's {} process", self.name), e)
            })?
        {
            self.child = None;
            return Err(OpsError::Probe(format!(
                "the probe's {} process exited early ({status})",
                self.name
            )));
        }
        Ok(())
    }

    /// Waits for the process to exit (after the FINISHED state) and returns its real-time
    /// report, if it wrote one, and how it ended, if not well.
    pub(super) fn finish(mut self) -> Finished {
        let warning = self.child.take().and_then(|mut child| match child.wait() {
            Ok(s) if s.success() => None,
            Ok(s) => Some(format!("the {} process exited with {s}", self.name)),
            Err(e) => Some(format!("waiting for the {} process: {e}", self.name)),
        });
        let rt = std::fs::read_to_string(&self.report)
            .ok()
            .and_then(|text| serde_json::from_str(&text).ok());
        let _ = std::fs::remove_file(&self.report);
        Finished { rt, warning }
    }
}

impl Drop for Answerer {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
        let _ = std::fs::remove_file(&self.report);
    }
}

/// Waits (sleeping) until `ready()`, failing if an answerer exits or the wait is too long.
pub(super) fn wait_connected(
    answerers: &mut [&mut Answerer],
    ready: impl Fn() -> bool,
) -> Result<()> {
    let t0 = Instant::now();
    while !ready() {
        for a in answerers.iter_mut() {
            a.check_running()?;
        }
        if t0.elapsed() > CONNECT_TIMEOUT {
            return Err(OpsError::Probe(format!(
                "the probe's answering processes did not connect within {} s",
                CONNECT_TIMEOUT.as_secs()
            )));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    Ok(())
}

/// An answering process of the probe: applies `role`'s real-time settings (on `pin` alone if
/// given), writes what it got to `rt_report`, and answers states until the FINISHED one.
pub(super) fn answer(
    run_id: &str,
    role: AnswerRole,
    lockstep: bool,
    pin: Option<usize>,
    rt: &RtRequest,
    rt_report: Option<&Path>,
) -> Result<()> {
    let mode = if lockstep {
        Mode::Lockstep
    } else {
        Mode::Realtime
    };
    let (_guard, report) = rt.apply(role.role(), mode, pin)?;
    if let Some(p) = rt_report {
        std::fs::write(p, serde_json::to_string(&report)?)
            .map_err(|e| OpsError::io(format!("writing {}", p.display()), e))?;
    }
    let opts = ipc::answer::PeerOptions {
        run_id: run_id.to_string(),
        mode: mode.delivery(),
        timeout: PEER_TIMEOUT,
        out: None,
        binary: format!("clockprobe --answer {}", role.as_str()),
        rt: report,
        every: None,
    };
    match role {
        AnswerRole::Pilot => {
            ipc::answer::answer_states::<PilotCommand, _>(Role::Pilot, &opts, |s| PilotCommand {
                tick: s.tick,
                seq: s.tick,
                ..PilotCommand::default()
            })?;
        }
        AnswerRole::Gust => {
            ipc::answer::answer_states::<WindSample, _>(Role::Gust, &opts, |s| WindSample {
                tick: s.tick,
                seq: s.tick,
                ..WindSample::default()
            })?;
        }
    }
    Ok(())
}
