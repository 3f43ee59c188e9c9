//! The `gust` program: the scenario's wind, keyed to plant ticks, as a process.

use bridge::Role;
use bridge::messages::WindSample;

use super::PeerArgs;
use crate::answer::answer_states;
use crate::error::RuntimeError;
use crate::scenario::Scenario;
use crate::tasks::GustTask;

/// Answers every plant state with the wind sample for its tick until the plant finishes.
pub fn run(binary: &str, args: &PeerArgs) -> Result<(), RuntimeError> {
    let sc = Scenario::load(&args.run.scenario, &args.run.set)?;
    let mut task = GustTask::new(&sc);
    let rt = args.run.apply_rt(&sc, Role::Gust)?;
    let report = answer_states::<WindSample, _>(
        Role::Gust,
        &args.options(binary, rt.report.clone()),
        |s| task.answer(s),
    )?;
    tracing::info!(answered = report.answered, "{binary}: plant finished");
    Ok(())
}
