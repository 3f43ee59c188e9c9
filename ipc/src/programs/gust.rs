//! The `gust` program: the scenario's wind, keyed to plant ticks, as a process.

use bridge::Role;
use bridge::messages::WindSample;
use runtime::scenario::Scenario;
use runtime::tasks::GustTask;

use super::PeerArgs;
use crate::answer::answer_states;
use crate::error::IpcError;

/// Answers plant states with the wind sample for their tick until the plant finishes: in
/// lockstep every state, in real time the newest one every `processes.gust_period_s` (the
/// wind needs no wake every tick; 0: every state).
pub fn run(binary: &str, args: &PeerArgs) -> Result<(), IpcError> {
    let sc = Scenario::load(&args.run.scenario, &args.run.set)?;
    let mut task = GustTask::new(&sc);
    let rt = args.run.apply_rt(&sc, Role::Gust)?;
    let mut opts = args.options(binary, rt.report.clone());
    if args.run.mode == runtime::Mode::Realtime && sc.processes.gust_period_s > 0.0 {
        opts.every = Some(std::time::Duration::from_secs_f64(
            sc.processes.gust_period_s,
        ));
    }
    let report = answer_states::<WindSample, _>(Role::Gust, &opts, |s| task.answer(s))?;
    tracing::info!(answered = report.answered, "{binary}: plant finished");
    Ok(())
}
