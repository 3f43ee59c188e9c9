//! The `pilot` program: the scenario's pilot file flown as a process. Which loops are closed
//! (rudder locked or on the centerline, bank into swerve) is the pilot file's, so a `--set
//! pilot.KEY=VALUE` means what it means in `rollout simulate`.

use bridge::Role;
use bridge::messages::PilotCommand;
use pilot_model::PilotConfig;
use runtime::scenario::Scenario;
use runtime::tasks::PilotTask;

use super::PeerArgs;
use crate::answer::answer_states;
use crate::error::IpcError;

/// Answers every plant state with the pilot's command until the plant finishes.
pub fn run(binary: &str, args: &PeerArgs) -> Result<(), IpcError> {
    let sc = Scenario::load(&args.run.scenario, &args.run.set)?;
    let cfg = PilotConfig::load(&sc.pilot_path, &sc.pilot_overrides)?;
    cfg.check_aircraft(&sc.pilot_path, &sc.aircraft)?;
    let mut task = PilotTask::new(&sc, cfg, std::process::id());
    let rt = args.run.apply_rt(&sc, Role::Pilot)?;
    let report = answer_states::<PilotCommand, _>(
        Role::Pilot,
        &args.options(binary, rt.report.clone()),
        |s| task.answer(s),
    )?;
    tracing::info!(answered = report.answered, "{binary}: plant finished");
    Ok(())
}
