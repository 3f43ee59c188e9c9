//! The pilot and the gust as tasks: each answers a plant state with its wire message. The same
//! task runs linked into `rollout simulate` ([`crate::inproc`]) and inside the `pilot` and
//! `gust` processes (the `ipc` crate's peer loop), so an override means the same in every mode.

use bridge::messages::{PilotCommand, PlantState, WindSample};
use glam::{DQuat, DVec3};
use pilot_model::{Observation, Pilot, PilotConfig, PilotContext};
use plant::aircraft::MAX_GEAR;
use plant::controls::Controls;
use plant::wind::WindGenerator;

use crate::scenario::Scenario;

/// What the pilot sees of a state message. The aerodynamic sideslip is worked out, `with_sideslip`
/// (else it is 0: a pilot reads it only with a `[landing]` table, [`Pilot::reads_sideslip`]),
/// from the body velocity over the ground, the attitude and the runway-frame wind the state
/// carries (the state's own `sideslip_rad` is the sideslip over the ground, the angle from the
/// heading to the track); the wheels' loads are those of the state's `wheel_count` units.
pub fn observation(s: &PlantState, with_sideslip: bool) -> Observation {
    let sideslip_rad = if with_sideslip {
        let att = DQuat::from_xyzw(s.quat_x, s.quat_y, s.quat_z, s.quat_w);
        let wind = DVec3::new(s.wind_x_fps, s.wind_y_fps, s.wind_z_fps);
        plant::aero::sideslip_rad(DVec3::new(s.u_fps, s.v_fps, s.w_fps) - att.inverse() * wind)
    } else {
        0.0
    };
    let mut wheel_fz_lbf = [0.0; MAX_GEAR];
    let n = (s.wheel_count as usize).min(MAX_GEAR);
    for (f, w) in wheel_fz_lbf.iter_mut().zip(&s.wheels).take(n) {
        *f = w.fz_lbf;
    }
    Observation {
        y_ft: s.y_ft,
        heading_rad: s.heading_rad,
        r_rps: s.r_rps,
        bank_rad: s.bank_rad,
        p_rps: s.p_rps,
        pitch_rad: s.pitch_rad,
        q_rps: s.q_rps,
        airspeed_fps: s.airspeed_fps,
        ground_speed_fps: s.ground_speed_fps,
        sideslip_rad,
        wheel_fz_lbf,
        tick: s.tick,
    }
}

/// The pilot of a scenario: its control laws (loops from the pilot file), its command counter
/// and the process id it signs its commands with.
#[derive(Debug, Clone)]
pub struct PilotTask {
    pilot: Pilot,
    seq: u64,
    pid: u32,
}

impl PilotTask {
    /// The pilot `cfg` flying the scenario's aircraft, told the truth about it.
    pub fn new(sc: &Scenario, cfg: PilotConfig, pid: u32) -> Self {
        Self::with_context(sc, cfg, PilotContext::of(&sc.aircraft), pid)
    }

    /// The same, with the pilot told `ctx` about the aircraft instead.
    pub fn with_context(sc: &Scenario, cfg: PilotConfig, ctx: PilotContext, pid: u32) -> Self {
        PilotTask {
            pilot: Pilot::new(cfg, ctx, sc.dt_s),
            seq: 0,
            pid,
        }
    }

    /// Whether the pilot reads the wheels' loads in the states it answers (only a pilot with a
    /// `[landing]` table does): a linked pilot's peers then work the wheels out every tick.
    pub fn reads_wheels(&self) -> bool {
        self.pilot.reads_wheels()
    }

    /// The command answering a state.
    pub fn answer(&mut self, s: &PlantState) -> PilotCommand {
        let c = self
            .pilot
            .command(&observation(s, self.pilot.reads_sideslip()));
        let cmd = pilot_command(s, &c, self.seq, self.pid);
        self.seq += 1;
        cmd
    }
}

/// The wire command carrying controls `c` in answer to state `s`, numbered `seq` and signed by
/// process `pid` (the answering loop stamps the times).
pub fn pilot_command(s: &PlantState, c: &Controls, seq: u64, pid: u32) -> PilotCommand {
    PilotCommand {
        tick: s.tick,
        seq,
        pilot_pid: pid,
        ..crate::sim::controls_command(c)
    }
}

/// The crosswind-gust source of a scenario, keyed to plant ticks.
#[derive(Debug, Clone)]
pub struct GustTask {
    wind: WindGenerator,
    seq: u64,
}

impl GustTask {
    /// The scenario's wind.
    pub fn new(sc: &Scenario) -> Self {
        GustTask {
            wind: WindGenerator::new(sc.wind, sc.dt_s),
            seq: 0,
        }
    }

    /// The wind sample answering a state. The state's airspeed carries the Dryden frozen
    /// field past the aircraft; the state is deterministic, so the wind stays a pure function
    /// of the state sequence and the seed (lockstep and in-process runs agree bit for bit).
    pub fn answer(&mut self, s: &PlantState) -> WindSample {
        let w = self.wind.at_tick(s.tick, s.airspeed_fps);
        let sample = WindSample {
            tick: s.tick,
            seq: self.seq,
            wind_x_fps: w.x,
            wind_y_fps: w.y,
            wind_z_fps: w.z,
            ..WindSample::default()
        };
        self.seq += 1;
        sample
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;
    use crate::sim::Sim;

    fn root() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
    }

    /// The wire's state, read back into what the pilot sees, is what the pilot would see of
    /// the plant itself: the aerodynamic sideslip rebuilt from the body velocity, the attitude
    /// and the wind (not the state's ground sideslip), the wheels' loads by unit.
    #[test]
    fn the_observation_of_a_state_is_the_pilot_s_view_of_the_plant() {
        let path = root().join("configs/scenarios/boeing_747_crosswind.toml");
        let sc = Scenario::load(&path, &[]).unwrap();
        let mut sim = Sim::new(&sc).unwrap();
        // The wind from the left (blowing toward +y) and some rudder.
        sim.plant.set_wind(glam::DVec3::new(-5.0, 30.0, 0.0));
        sim.apply_controls(
            Controls {
                rudder_rad: -0.1,
                ..Controls::default()
            },
            0,
        );
        for _ in 0..1500 {
            sim.advance();
        }
        let s = sim.state_message();
        let o = observation(&s, true);
        assert_eq!(o, Observation::of_plant(&sim.plant));
        assert!(
            o.sideslip_rad < 0.0,
            "air from the left: {}",
            o.sideslip_rad
        );
        assert!(
            (o.sideslip_rad - s.sideslip_rad).abs() > 0.05,
            "aerodynamic {} against ground {}",
            o.sideslip_rad,
            s.sideslip_rad
        );
        // The nose and the mains on the right carry load (the wind lifts the left wing gear).
        assert!(o.wheel_fz_lbf[0] > 0.0 && o.wheel_fz_lbf[2..5].iter().all(|&f| f > 0.0));
        assert!(o.wheel_fz_lbf[5..].iter().all(|&f| f == 0.0));
    }

    /// A linked pilot with a `[landing]` table reads the wheels on every tick, rows due or not
    /// (the in-process and replay peers ask the pilot), and acts on them: its brakes come on
    /// after the nose wheel's load. A pilot without the table reads none (the ticks with no
    /// row due skip working them out, as before).
    #[test]
    fn a_linked_landing_pilot_reads_the_wheels_on_every_tick() {
        use crate::tick::Peers;
        let path = root().join("configs/scenarios/boeing_747_crosswind.toml");
        let sc = Scenario::load(&path, &["duration_s=2".into()]).unwrap();
        let ctx = PilotContext::of(&sc.aircraft);
        let pilot = root().join("configs/pilots/light_crosswind_landing.toml");
        let cfg = PilotConfig::load(&pilot, &[]).unwrap();
        assert!(crate::inproc::InProcessPeers::of(&sc, &cfg, ctx).reads_wheels());
        let last = *crate::inproc::run(&sc, &cfg)
            .unwrap()
            .states
            .last()
            .unwrap();
        assert_eq!((last.brake_left, last.brake_right), (cfg.brake, cfg.brake));
        let plain = root().join("configs/pilots/boeing_747_centerline.toml");
        let plain = PilotConfig::load(&plain, &[]).unwrap();
        assert!(!crate::inproc::InProcessPeers::of(&sc, &plain, ctx).reads_wheels());
    }

    /// A pilot asking an autobrake level the scenario's aircraft does not have is refused at
    /// load, naming the pilot file and the key.
    #[test]
    fn loading_a_scenario_refuses_an_autobrake_level_its_aircraft_lacks() {
        // The Weick tricycle has no autobrake; the transport pilot asks level 3.
        let path = root().join("configs/scenarios/weick_tricycle.toml");
        let set = ["pilot=../pilots/transport_landing.toml".to_string()];
        let e = crate::inproc::load(&path, &set).unwrap_err().to_string();
        assert!(
            e.contains("transport_landing.toml") && e.contains("landing.autobrake"),
            "{e}"
        );
        let set = ["pilot=../pilots/light_crosswind_landing.toml".to_string()];
        crate::inproc::load(&path, &set).unwrap();
    }
}
