//! Engines: thrust along each engine's thrust line from idle to maximum through a first-order
//! spool, reverse thrust through a reverser that travels in a set time, and the reverser
//! efflux's loss of rudder effectiveness.
//!
//! The spool speed `n` (0 idle, 1 maximum) runs toward the power lever at a constant rate, the
//! engine's acceleration (and deceleration) limit: idle to maximum in `spool_up_s`, back in
//! `spool_down_s`. The gross static thrust above idle goes as the square of the spool speed, as a
//! fan's static thrust does: `G = T_idle + (T_max - T_idle) n^2`. So the thrust rises slowly at
//! first and fast near the top, the S of a turbofan's spool-up (JSBSim's FGTurbine rate-limits
//! N2 the same way), where a first-order lag would give most of its thrust at once.
//!
//! - A **turbofan**'s net thrust is `G (1 - k V)`: the gross thrust less the ram drag of the
//!   air it swallows, linear in airspeed. With the reverser deployed a fraction `d`, the part
//!   `d` of the gross thrust is turned forward with efficiency `eta`, and the ram drag stays:
//!   `F = G (1 - d (1 + eta) - k V)`, so full reverse retards by `G (eta + k V)`.
//! - A **propeller**'s thrust falls from its static value toward `eta_p P / V`:
//!   `F = G V_c / sqrt(V^2 + V_c^2)`, `V_c = 550 eta_p P_max / T_max`, the static thrust at low
//!   speed and the power's thrust at high speed. A reversing propeller (beta range) gives
//!   `-eta G` at full reverse, speed-independent.
//!
//! The reverser interlock: the engine is held at idle while its reverser travels or while the
//! reverser does not match the lever (reverse asked, not yet deployed; forward asked, not yet
//! stowed), so power is only ever set with the sleeves at a stop, as on a transport.
//! `docs/physics.md, "Engines"` gives the sources of each shipped value.

use glam::DVec3;

use crate::config::ConfigError;

pub use crate::controls::MAX_ENGINES;

/// Power lever at or below which an engine counts as at idle (for the spoilers' and the
/// autobrake's logic).
pub const IDLE_LEVER: f64 = 0.05;

/// How an engine makes thrust.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EngineKind {
    /// Net thrust linear in airspeed (ram drag).
    Turbofan,
    /// Thrust from the static value toward `efficiency power / V`.
    Propeller,
}

/// A reverser: a thrust reverser or a reversing propeller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reverser {
    /// The fraction of the gross thrust turned forward, 0..1.
    pub efficiency: f64,
    /// Time to deploy or stow, s.
    pub deploy_s: f64,
    /// The fraction of the rudder's effectiveness lost at this engine's full reverse, 0..1.
    pub rudder_loss: f64,
}

/// A checked engine (radians and unit vectors inside).
#[derive(Debug, Clone, PartialEq)]
pub struct Engine {
    /// The engine's name.
    pub name: String,
    /// Turbofan or propeller.
    pub kind: EngineKind,
    /// Point of action of the thrust, body axes from the c.g., ft.
    pub pos_ft: DVec3,
    /// Unit vector along the forward thrust, body axes.
    pub axis: DVec3,
    /// Static thrust at the maximum lever, lbf.
    pub thrust_max_lbf: f64,
    /// Static thrust at idle, lbf.
    pub thrust_idle_lbf: f64,
    /// Turbofan net-thrust lapse, per ft/s.
    pub lapse_per_fps: f64,
    /// Propeller: the speed where the power's thrust equals the static thrust, ft/s
    /// (`550 eta_p P_max / T_max`; infinite for a turbofan).
    pub prop_speed_fps: f64,
    /// Spool-up time, idle to maximum, s.
    pub spool_up_s: f64,
    /// Spool-down time, maximum to idle, s.
    pub spool_down_s: f64,
    /// The reverser, if any.
    pub reverser: Option<Reverser>,
}

/// What one engine's lever asks.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EngineCommand {
    /// Power lever, 0 (idle) to 1 (maximum), forward or reverse.
    pub lever: f64,
    /// Whether the reverse lever is up (the reverser asked deployed).
    pub reverse: bool,
}

/// One engine's state, advanced once a step ([`Engine::advance`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EngineState {
    /// Spool speed, 0 (idle) to 1 (maximum); the thrust above idle goes as its square.
    pub spool: f64,
    /// Reverser position, 0 (stowed) to 1 (deployed).
    pub reverser_pos: f64,
    /// The engine has failed: no thrust, spool running down to zero.
    pub failed: bool,
    /// The reverser does not deploy (a failure).
    pub reverser_inop: bool,
}

impl Engine {
    /// The checked engine of a file entry; `index` names it in messages. The position is
    /// checked against the airframe's box by [`crate::aircraft::Aircraft::from_file`].
    pub fn from_file(
        path: &std::path::Path,
        index: usize,
        f: &crate::aircraft::EngineFile,
    ) -> Result<Self, ConfigError> {
        let key = |k: &str| format!("engines[{index}].{k}");
        let kind = match f.kind.as_str() {
            "turbofan" => EngineKind::Turbofan,
            _ => EngineKind::Propeller,
        };
        if f.thrust_idle_lbf > f.thrust_max_lbf {
            return Err(ConfigError::key(
                path,
                key("thrust_idle_lbf"),
                format!(
                    "{} lbf is above thrust_max_lbf ({} lbf); must be in [0, thrust_max_lbf]",
                    f.thrust_idle_lbf, f.thrust_max_lbf
                ),
            ));
        }
        let prop_speed_fps = match kind {
            EngineKind::Turbofan => {
                if f.power_max_hp != 0.0 || f.propeller_efficiency != 0.0 {
                    return Err(ConfigError::key(
                        path,
                        key("power_max_hp"),
                        "a turbofan has no shaft power: power_max_hp and propeller_efficiency must be 0",
                    ));
                }
                f64::INFINITY
            }
            EngineKind::Propeller => {
                if f.thrust_lapse_per_fps != 0.0 {
                    return Err(ConfigError::key(
                        path,
                        key("thrust_lapse_per_fps"),
                        "must be 0 for a propeller (its thrust follows power_max_hp and propeller_efficiency)",
                    ));
                }
                if f.power_max_hp <= 0.0 || f.propeller_efficiency <= 0.0 {
                    return Err(ConfigError::key(
                        path,
                        key("power_max_hp"),
                        "a propeller needs power_max_hp in (0, 20000] and propeller_efficiency in (0, 1]",
                    ));
                }
                550.0 * f.propeller_efficiency * f.power_max_hp / f.thrust_max_lbf
            }
        };
        let reverser = if f.reverser {
            if f.reverse_efficiency <= 0.0 || f.reverse_deploy_s <= 0.0 {
                return Err(ConfigError::key(
                    path,
                    key("reverse_efficiency"),
                    "a reverser needs reverse_efficiency in (0, 1] and reverse_deploy_s in (0, 30] s",
                ));
            }
            Some(Reverser {
                efficiency: f.reverse_efficiency,
                deploy_s: f.reverse_deploy_s,
                rudder_loss: f.reverse_rudder_loss,
            })
        } else {
            if f.reverse_efficiency != 0.0
                || f.reverse_deploy_s != 0.0
                || f.reverse_rudder_loss != 0.0
            {
                return Err(ConfigError::key(
                    path,
                    key("reverse_efficiency"),
                    "reverser = false: reverse_efficiency, reverse_deploy_s and reverse_rudder_loss must be 0",
                ));
            }
            None
        };
        let (p, y) = (
            f.thrust_pitch_deg.to_radians(),
            f.thrust_yaw_deg.to_radians(),
        );
        Ok(Engine {
            name: f.name.clone(),
            kind,
            pos_ft: DVec3::new(f.xn_ft, f.yn_ft, f.zn_ft),
            // Pitched up (toward -Z) by p, then yawed right (toward +Y) by y.
            axis: DVec3::new(p.cos() * y.cos(), p.cos() * y.sin(), -p.sin()),
            thrust_max_lbf: f.thrust_max_lbf,
            thrust_idle_lbf: f.thrust_idle_lbf,
            lapse_per_fps: f.thrust_lapse_per_fps,
            prop_speed_fps,
            spool_up_s: f.spool_up_s,
            spool_down_s: f.spool_down_s,
            reverser,
        })
    }

    /// Advances `s` over a step of `dt_s` under `cmd`: the reverser travels toward what the
    /// lever asks (it stays stowed when inoperative), the spool runs toward its demand at its
    /// rate limit (idle while the reverser does not match the lever, zero once failed).
    pub fn advance(&self, s: &mut EngineState, cmd: EngineCommand, dt_s: f64) {
        let want = match self.reverser {
            Some(r) if cmd.reverse && !s.reverser_inop => {
                s.reverser_pos = (s.reverser_pos + dt_s / r.deploy_s).min(1.0);
                1.0
            }
            Some(r) => {
                s.reverser_pos = (s.reverser_pos - dt_s / r.deploy_s).max(0.0);
                0.0
            }
            None => 0.0,
        };
        let matched = s.reverser_pos == want && (cmd.reverse == (want == 1.0));
        let demand = if s.failed || !matched {
            0.0
        } else {
            cmd.lever.clamp(0.0, 1.0)
        };
        s.spool = if demand > s.spool {
            (s.spool + dt_s / self.spool_up_s).min(demand)
        } else {
            (s.spool - dt_s / self.spool_down_s).max(demand)
        };
    }

    /// Gross static thrust at spool speed `spool`, lbf: `T_idle + (T_max - T_idle) n^2` (0 once
    /// failed).
    pub fn gross_lbf(&self, s: &EngineState) -> f64 {
        if s.failed {
            0.0
        } else {
            self.thrust_idle_lbf + (self.thrust_max_lbf - self.thrust_idle_lbf) * s.spool * s.spool
        }
    }

    /// Net thrust along the engine's axis, lbf (negative in reverse), at forward airspeed
    /// `airspeed_fps` (the air velocity along the body X axis; taken as 0 when negative).
    pub fn thrust_lbf(&self, s: &EngineState, airspeed_fps: f64) -> f64 {
        let g = self.gross_lbf(s);
        let v = airspeed_fps.max(0.0);
        let d = s.reverser_pos;
        let eta = self.reverser.map_or(0.0, |r| r.efficiency);
        match self.kind {
            EngineKind::Turbofan => g * (1.0 - d * (1.0 + eta) - self.lapse_per_fps * v),
            EngineKind::Propeller => {
                let vc = self.prop_speed_fps;
                let forward = vc / (v * v + vc * vc).sqrt();
                g * ((1.0 - d) * forward - d * eta)
            }
        }
    }

    /// The rudder's effectiveness this engine's efflux takes away, 0..1: its loss at full
    /// reverse times the reverser's position and the gross thrust's share of the maximum.
    pub fn rudder_loss(&self, s: &EngineState) -> f64 {
        match self.reverser {
            Some(r) => r.rudder_loss * s.reverser_pos * self.gross_lbf(s) / self.thrust_max_lbf,
            None => 0.0,
        }
    }
}

/// Force and moment of all engines, body axes (lbf, ft lbf), and the rudder's remaining
/// effectiveness (1 with no reverse efflux).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Propulsion {
    /// Force, lbf.
    pub force_lbf: DVec3,
    /// Moment about the c.g., ft lbf.
    pub moment_ft_lbf: DVec3,
    /// Rudder effectiveness factor, 0..1.
    pub rudder_factor: f64,
}

/// The engines' loads at forward airspeed `airspeed_fps`.
pub fn propulsion(engines: &[Engine], states: &[EngineState], airspeed_fps: f64) -> Propulsion {
    let mut p = Propulsion {
        force_lbf: DVec3::ZERO,
        moment_ft_lbf: DVec3::ZERO,
        rudder_factor: 1.0,
    };
    let mut loss = 0.0;
    for (e, s) in engines.iter().zip(states) {
        let f = e.axis * e.thrust_lbf(s, airspeed_fps);
        p.force_lbf += f;
        p.moment_ft_lbf += e.pos_ft.cross(f);
        loss += e.rudder_loss(s);
    }
    p.rudder_factor = (1.0 - loss).max(0.0);
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fan() -> Engine {
        Engine {
            name: "left".into(),
            kind: EngineKind::Turbofan,
            pos_ft: DVec3::new(10.0, -16.0, 3.0),
            axis: DVec3::X,
            thrust_max_lbf: 20_000.0,
            thrust_idle_lbf: 1_000.0,
            lapse_per_fps: 0.001,
            prop_speed_fps: f64::INFINITY,
            spool_up_s: 5.0,
            spool_down_s: 3.0,
            reverser: Some(Reverser {
                efficiency: 0.4,
                deploy_s: 2.0,
                rudder_loss: 0.3,
            }),
        }
    }

    #[test]
    fn the_thrust_reaches_95_percent_of_its_rise_at_the_square_law_s_time() {
        // Thrust above idle as the square of a spool speed that ramps in spool_up_s: 95 % of
        // the rise at spool_up_s sqrt(0.95); back down to 5 % at spool_down_s (1 - sqrt(0.05)).
        let e = fan();
        let mut s = EngineState::default();
        let dt = 0.001;
        let at = |e: &Engine, s: &EngineState| {
            (e.gross_lbf(s) - e.thrust_idle_lbf) / (e.thrust_max_lbf - e.thrust_idle_lbf)
        };
        let up = EngineCommand {
            lever: 1.0,
            reverse: false,
        };
        let mut t = 0.0;
        // A quarter of the way in time, a sixteenth of the thrust: the S of a spool-up.
        while t < 0.25 * e.spool_up_s - 0.5 * dt {
            e.advance(&mut s, up, dt);
            t += dt;
        }
        assert!((at(&e, &s) - 1.0 / 16.0).abs() < 1e-3, "{}", at(&e, &s));
        while at(&e, &s) < 0.95 {
            e.advance(&mut s, up, dt);
            t += dt;
        }
        let closed = e.spool_up_s * 0.95f64.sqrt();
        assert!((t - closed).abs() <= 1.5 * dt, "{t} vs {closed}");
        while s.spool < 1.0 {
            e.advance(&mut s, up, dt);
        }
        let down = EngineCommand::default();
        let mut t = 0.0;
        while at(&e, &s) > 0.05 {
            e.advance(&mut s, down, dt);
            t += dt;
        }
        let closed = e.spool_down_s * (1.0 - 0.05f64.sqrt());
        assert!((t - closed).abs() <= 1.5 * dt, "{t} vs {closed}");
    }

    #[test]
    fn power_waits_for_the_reverser_and_full_reverse_retards_by_eta_plus_ram_drag() {
        let e = fan();
        let mut s = EngineState::default();
        let cmd = EngineCommand {
            lever: 1.0,
            reverse: true,
        };
        // Half the deploy time: still travelling, so the engine is held at idle.
        for _ in 0..1000 {
            e.advance(&mut s, cmd, 0.001);
        }
        assert!(s.reverser_pos > 0.49 && s.reverser_pos < 0.51);
        assert_eq!(s.spool, 0.0);
        for _ in 0..20_000 {
            e.advance(&mut s, cmd, 0.001);
        }
        assert_eq!(s.reverser_pos, 1.0);
        assert!(s.spool > 0.99);
        let v = 200.0;
        let g = e.gross_lbf(&s);
        let f = e.thrust_lbf(&s, v);
        assert!((f + g * (0.4 + 0.001 * v)).abs() < 1e-9 * g);
        // Forward thrust at the same power: the ram drag the other way.
        let fwd = EngineState {
            reverser_pos: 0.0,
            ..s
        };
        assert!((e.thrust_lbf(&fwd, v) - g * (1.0 - 0.001 * v)).abs() < 1e-9 * g);
    }

    #[test]
    fn an_inoperative_reverser_stays_stowed_and_holds_its_engine_at_idle() {
        let e = fan();
        let mut s = EngineState {
            reverser_inop: true,
            ..EngineState::default()
        };
        for _ in 0..10_000 {
            e.advance(
                &mut s,
                EngineCommand {
                    lever: 1.0,
                    reverse: true,
                },
                0.001,
            );
        }
        assert_eq!((s.reverser_pos, s.spool), (0.0, 0.0));
        assert!(e.thrust_lbf(&s, 0.0) > 0.0, "forward idle thrust");
    }

    #[test]
    fn a_propeller_gives_static_thrust_at_rest_and_the_power_s_thrust_at_speed() {
        let e = Engine {
            kind: EngineKind::Propeller,
            lapse_per_fps: 0.0,
            prop_speed_fps: 550.0 * 0.8 * 230.0 / 700.0,
            thrust_max_lbf: 700.0,
            thrust_idle_lbf: 40.0,
            reverser: None,
            ..fan()
        };
        let s = EngineState {
            spool: 1.0,
            ..EngineState::default()
        };
        assert_eq!(e.thrust_lbf(&s, 0.0), 700.0);
        let v = 2000.0;
        let power_thrust = 550.0 * 0.8 * 230.0 / v;
        assert!((e.thrust_lbf(&s, v) / power_thrust - 1.0).abs() < 0.01);
    }
}
