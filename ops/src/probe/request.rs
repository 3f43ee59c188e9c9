//! The real-time request the probe applies to itself and hands to its answering processes.

use std::path::PathBuf;

use bridge::Role;
use ipc::rt::RtGuard;
use runtime::Mode;
use runtime::rt::{RtMode, RtReport};
use runtime::scenario::Scenario;

use super::ProbeOptions;
use crate::error::{OpsError, Result};

/// The real-time request of the probe's processes: the mode and where the settings come from.
#[derive(Debug, Clone)]
pub(super) struct RtRequest {
    pub(super) mode: RtMode,
    pub(super) scenario: PathBuf,
}

impl RtRequest {
    pub(super) fn of(args: &ProbeOptions) -> Self {
        RtRequest {
            mode: args.rt,
            scenario: args.scenario.clone(),
        }
    }

    /// The arguments that hand this request to an answering process.
    pub(super) fn child_args(&self) -> Vec<String> {
        match self.mode {
            RtMode::Off => Vec::new(),
            m => vec![
                "--rt".into(),
                m.as_str().into(),
                "--scenario".into(),
                self.scenario.display().to_string(),
            ],
        }
    }

    /// Applies the scenario's settings for `role` in `mode` to the calling thread (and the
    /// process), on `pin` alone if given. The guard must live as long as the measurement.
    pub(super) fn apply(
        &self,
        role: Role,
        mode: Mode,
        pin: Option<usize>,
    ) -> Result<(Option<RtGuard>, RtReport)> {
        if self.mode == RtMode::Off {
            if let Some(cpu) = pin {
                runtime::rt::pin_to(&[cpu])
                    .map_err(|e| OpsError::io(format!("pinning to CPU {cpu}"), e))?;
            }
            let report = RtReport {
                mode: Some(RtMode::Off),
                parts: Vec::new(),
            };
            return Ok((None, report));
        }
        // The error names the file.
        let sc = Scenario::load(&self.scenario, &[])?;
        let mut settings = sc.realtime.settings(role, mode).map_err(|e| {
            OpsError::rt(
                format!("the [realtime] settings of the {}", role.as_str()),
                e,
            )
        })?;
        if let Some(cpu) = pin {
            settings.cpus = vec![cpu];
        }
        let guard = ipc::rt::apply(&settings, self.mode).map_err(|e| {
            OpsError::rt(
                format!("real-time setup of the probe's {}", role.as_str()),
                e,
            )
        })?;
        let report = guard.report.clone();
        Ok((Some(guard), report))
    }
}
