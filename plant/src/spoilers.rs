//! Ground spoilers: increments of lift, drag and pitching moment proportional to their
//! deployment, which travels at a set rate toward the lever or, armed, to full once the
//! aircraft is on its main wheels with the power levers at idle.
//!
//! The auto-deploy logic is a transport's (Boeing 737 FCOM, "Speedbrakes": with the lever
//! armed the ground spoilers deploy when both main gears are on the ground and the thrust
//! levers are at idle; unarmed, they deploy when a reverse lever is raised on the ground).

use crate::config::ConfigError;

/// Checked ground spoilers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spoilers {
    /// Lift coefficient change at full deployment.
    pub cl_full: f64,
    /// Drag coefficient change at full deployment.
    pub cd_full: f64,
    /// Pitching-moment coefficient change at full deployment.
    pub cm_full: f64,
    /// Time from retracted to fully deployed, s.
    pub deploy_s: f64,
}

/// What the spoilers' logic reads each step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpoilerInputs {
    /// Spoiler lever, 0 (down) to 1 (up).
    pub lever: f64,
    /// Whether the lever is armed for auto-deployment.
    pub armed: bool,
    /// Whether every main-gear unit carries load.
    pub mains_on_ground: bool,
    /// Whether every power lever is at idle.
    pub levers_idle: bool,
    /// Whether a reverse lever is up.
    pub reverse_asked: bool,
}

impl Spoilers {
    /// The checked spoilers of a file table.
    pub fn from_file(
        _path: &std::path::Path,
        f: &crate::aircraft::SpoilersFile,
    ) -> Result<Self, ConfigError> {
        Ok(Spoilers {
            cl_full: f.cl_full,
            cd_full: f.cd_full,
            cm_full: f.cm_full,
            deploy_s: f.deploy_s,
        })
    }

    /// The deployment the logic asks, 0..1: the lever, or full once armed (or a reverse lever
    /// up) with the mains on the ground and the power levers at idle. `deployed` latches the
    /// auto-deployment for the rest of the landing (the logic retracts on a go-around's
    /// power, which a rollout does not see).
    pub fn target(&self, i: &SpoilerInputs, deployed: &mut bool) -> f64 {
        if i.mains_on_ground && ((i.armed && i.levers_idle) || i.reverse_asked) {
            *deployed = true;
        }
        if *deployed {
            1.0
        } else {
            i.lever.clamp(0.0, 1.0)
        }
    }

    /// `pos` moved toward `target` at the travel rate over `dt_s`.
    pub fn travel(&self, pos: f64, target: f64, dt_s: f64) -> f64 {
        let step = dt_s / self.deploy_s;
        if target > pos {
            (pos + step).min(target)
        } else {
            (pos - step).max(target)
        }
    }
}
