//! The control laws.

use plant::aircraft::{Aircraft, GearRole, MAX_GEAR};
use plant::controls::{ControlLimits, Controls, MAX_ENGINES};

use crate::config::{Landing, PilotConfig, ReverseUse};
use crate::human::Operator;

/// What a pilot knows about the aircraft it flies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PilotContext {
    /// Main-gear XN, ft (positive ahead of the c.g.).
    pub main_xn_ft: f64,
    /// Control limits, rad.
    pub limits: ControlLimits,
    /// Whether braked wheels sit on both sides of the centerline, so that braking one side
    /// yaws the aircraft (a single centerline wheel brake cannot).
    pub split_brakes: bool,
    /// Which gear units (by index, the aircraft file's order, as in
    /// [`Observation::wheel_fz_lbf`]) are main gear: any of them loaded is "mains down".
    pub main_wheels: [bool; MAX_GEAR],
    /// Which gear units carry the nose down: the nose units, or for an aircraft without one the
    /// tail units (a tail-dragger), or without either the mains. Any of them loaded is "nose
    /// wheel down".
    pub nose_wheels: [bool; MAX_GEAR],
    /// How many engines the aircraft has (at most [`MAX_ENGINES`]).
    pub engines: usize,
    /// Which engines have a reverser (thrust reverser or reversing propeller).
    pub reversers: [bool; MAX_ENGINES],
    /// The pedal above which the aircraft's autobrake disarms (`None` without an autobrake).
    pub autobrake_disarm_pedal: Option<f64>,
}

impl PilotContext {
    /// The context of an aircraft: its main-gear position, its control limits, whether
    /// its brakes are split left and right, which units are the mains and the nose (or tail)
    /// and which of its engines have reversers.
    pub fn of(ac: &Aircraft) -> Self {
        let braked = |side: f64| ac.gear.iter().any(|g| g.braked() && g.yn_ft * side > 0.0);
        let mask = |role: GearRole| {
            let mut m = [false; MAX_GEAR];
            for (slot, g) in m.iter_mut().zip(&ac.gear) {
                *slot = g.role == role;
            }
            m
        };
        let main_wheels = mask(GearRole::Main);
        let nose_wheels = [mask(GearRole::Nose), mask(GearRole::Tail)]
            .into_iter()
            .find(|m| m.contains(&true))
            .unwrap_or(main_wheels);
        let mut reversers = [false; MAX_ENGINES];
        for (r, e) in reversers.iter_mut().zip(&ac.engines) {
            *r = e.reverser.is_some();
        }
        PilotContext {
            main_xn_ft: ac.main_xn_ft().unwrap_or(0.0),
            limits: ac.limits,
            split_brakes: braked(-1.0) && braked(1.0),
            main_wheels,
            nose_wheels,
            engines: ac.engines.len().min(MAX_ENGINES),
            reversers,
            autobrake_disarm_pedal: ac.autobrake.as_ref().map(|a| a.disarm_pedal),
        }
    }
}

/// What the pilot sees of the plant at one tick (runway frame, radians).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Observation {
    /// Lateral offset of the c.g. from the centerline, ft (positive right).
    pub y_ft: f64,
    /// Heading from the centerline, rad (positive nose right).
    pub heading_rad: f64,
    /// Yaw rate, rad/s.
    pub r_rps: f64,
    /// Bank, rad (positive right wing down).
    pub bank_rad: f64,
    /// Roll rate, rad/s.
    pub p_rps: f64,
    /// Pitch, rad (positive nose up).
    pub pitch_rad: f64,
    /// Pitch rate, rad/s.
    pub q_rps: f64,
    /// Airspeed, ft/s.
    pub airspeed_fps: f64,
    /// Horizontal speed over the runway, ft/s (read by the `[landing]` reverse logic only).
    pub ground_speed_fps: f64,
    /// Aerodynamic sideslip, rad, positive with the air coming from the right
    /// ([`plant::aero::sideslip_rad`]; read by the `[landing]` into-wind aileron only,
    /// [`Pilot::reads_sideslip`], and a pilot's runtime may leave it 0 for the others).
    pub sideslip_rad: f64,
    /// Vertical tire force of each gear unit, lbf, positive carrying the aircraft, by the
    /// aircraft file's unit order (read by the `[landing]` technique only).
    pub wheel_fz_lbf: [f64; MAX_GEAR],
    /// The plant tick of the state: the pilot's clock (see [`Pilot::command`]).
    pub tick: u64,
}

impl Observation {
    /// What the pilot sees of a plant's current state (one derivative evaluation for the
    /// wheels' loads), as the runtime's wire state gives it.
    pub fn of_plant(p: &plant::dynamics::Plant) -> Self {
        let x = &p.state;
        let (bank_rad, pitch_rad) = p.bank_pitch_rad();
        let outs = p.wheel_outputs();
        let mut wheel_fz_lbf = [0.0; MAX_GEAR];
        for (f, o) in wheel_fz_lbf.iter_mut().zip(&outs).take(p.gear_count()) {
            *f = o.fz_lbf;
        }
        Observation {
            y_ft: x.pos_ft.y,
            heading_rad: p.heading_rad(),
            r_rps: x.omega_rps.z,
            bank_rad,
            p_rps: x.omega_rps.x,
            pitch_rad,
            q_rps: x.omega_rps.y,
            airspeed_fps: p.air_velocity_body_fps().length(),
            ground_speed_fps: p.ground_velocity_fps().truncate().length(),
            sideslip_rad: plant::aero::sideslip_rad(p.air_velocity_body_fps()),
            wheel_fz_lbf,
            tick: p.tick,
        }
    }

    /// Whether any unit marked in `units` carries load.
    fn any_loaded(&self, units: &[bool; MAX_GEAR]) -> bool {
        self.wheel_fz_lbf
            .iter()
            .zip(units)
            .any(|(&f, &on)| on && f > 0.0)
    }
}

/// Where the pilot's reverse technique is ([`ReversePhase::next`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ReversePhase {
    /// Before the nose wheel is down (or with `reverse = "none"`): reverse levers down.
    #[default]
    Waiting,
    /// Full reverse: reverse levers up, power levers at 1.
    Full,
    /// Idle reverse because directional control is being lost (heading past
    /// `reverse_loss_heading_deg` or the rudder at its stop); full reverse comes back once it
    /// is regained.
    IdleForControl,
    /// Idle reverse for the rest of the landing (`reverse = "idle"`, or below
    /// `reverse_idle_speed_fps`).
    Idle,
    /// Reverse levers down below `reverse_stow_speed_fps`, for the rest of the landing.
    Stowed,
}

impl ReversePhase {
    /// The phase after one tick: with the nose wheel down (`nose_down`), at ground speed
    /// `speed_fps`, heading `heading_rad` from the runway and the rudder at its stop or not.
    /// Full reverse after the nose is down; idle reverse when directional control is being lost
    /// (past the loss heading or at the rudder stop), full again once the heading is back within
    /// the regain heading with the rudder off its stop; idle reverse below the idle speed, never
    /// re-applied; levers down below the stow speed.
    pub fn next(
        self,
        l: &Landing,
        nose_down: bool,
        speed_fps: f64,
        heading_rad: f64,
        rudder_saturated: bool,
    ) -> Self {
        use ReversePhase::*;
        if l.reverse == ReverseUse::None || (self == Waiting && !nose_down) {
            return Waiting;
        }
        if self == Stowed || speed_fps < l.reverse_stow_speed_fps {
            return Stowed;
        }
        if self == Idle || l.reverse == ReverseUse::Idle || speed_fps < l.reverse_idle_speed_fps {
            return Idle;
        }
        let h = heading_rad.abs();
        let lost = rudder_saturated || h > l.reverse_loss_heading_deg.to_radians();
        let regained = !rudder_saturated && h < l.reverse_regain_heading_deg.to_radians();
        match self {
            IdleForControl if !regained => IdleForControl,
            Waiting | Full if lost => IdleForControl,
            _ => Full,
        }
    }

    /// `(reverse lever up, power lever)` of the phase.
    pub fn levers(self) -> (bool, f64) {
        match self {
            ReversePhase::Waiting | ReversePhase::Stowed => (false, 0.0),
            ReversePhase::Full => (true, 1.0),
            ReversePhase::IdleForControl | ReversePhase::Idle => (true, 0.0),
        }
    }
}

/// The landing technique's state: what the pilot has seen since the first tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct LandingState {
    /// The pitch of the first tick, held until the nose is lowered, rad.
    touchdown_pitch_rad: Option<f64>,
    /// The pilot's tick at which a main unit first carried load.
    mains_tick: Option<u64>,
    /// The pilot's tick at which the nose (or tail) first carried load.
    nose_tick: Option<u64>,
    /// The reverse technique's phase.
    reverse: ReversePhase,
}

/// The pitch target of the nose lowering, rad: `touchdown_rad` until `delay_s` after the
/// mains' load (`since_mains_s` is the time since it, `None` before), then moving toward
/// `ground_rad` at `rate_rad_per_s`, and `ground_rad` once there.
pub fn nose_lowering_target_rad(
    touchdown_rad: f64,
    ground_rad: f64,
    since_mains_s: Option<f64>,
    delay_s: f64,
    rate_rad_per_s: f64,
) -> f64 {
    let Some(t) = since_mains_s.map(|t| t - delay_s).filter(|t| *t > 0.0) else {
        return touchdown_rad;
    };
    let d = ground_rad - touchdown_rad;
    let moved = rate_rad_per_s * t;
    if moved >= d.abs() {
        ground_rad
    } else {
        touchdown_rad + moved.copysign(d)
    }
}

/// The most skipped ticks [`Pilot::command`] runs the laws through before an answer: 100 s at
/// 1 kHz, a few milliseconds of work (the laws take about 30 ns a tick in `rollout envelope`).
pub const MAX_CATCH_UP_TICKS: u64 = 100_000;

/// A pilot: configuration, context and the little state the laws keep.
#[derive(Debug, Clone)]
pub struct Pilot {
    cfg: PilotConfig,
    ctx: PilotContext,
    pitch_integral_rad_s: f64,
    dt_s: f64,
    swerve_active: bool,
    human: Operator,
    /// Ticks the laws have run since the first answer.
    tick: u64,
    /// The state last answered.
    last: Option<Observation>,
    swerve_triggered_tick: Option<u64>,
    /// Whether the pilot has let go of the brakes ([`crate::config::BrakeRelease`]).
    brakes_released: bool,
    /// Whether the pilot's own pedal has disarmed the autobrake (it then brakes by hand).
    autobrake_overridden: bool,
    /// The offset the pilot saw last, ft.
    last_offset_ft: f64,
    /// The landing technique's state (used only with a `[landing]` table).
    landing: LandingState,
}

impl Pilot {
    /// A pilot flying with `cfg` in `ctx`, answering every `dt_s`.
    pub fn new(cfg: PilotConfig, ctx: PilotContext, dt_s: f64) -> Self {
        Pilot {
            human: Operator::new(&cfg.human, dt_s),
            cfg,
            ctx,
            pitch_integral_rad_s: 0.0,
            dt_s,
            swerve_active: false,
            tick: 0,
            last: None,
            swerve_triggered_tick: None,
            brakes_released: false,
            autobrake_overridden: false,
            last_offset_ft: 0.0,
            landing: LandingState::default(),
        }
    }

    /// The reverse technique's phase (always [`ReversePhase::Waiting`] without a `[landing]`
    /// table).
    pub fn reverse_phase(&self) -> ReversePhase {
        self.landing.reverse
    }

    /// The ticks since a main unit first carried load and since the nose (or tail) did, as
    /// the `[landing]` technique saw them (`None` before, and always without the table).
    pub fn touchdown_ticks(&self) -> (Option<u64>, Option<u64>) {
        (self.landing.mains_tick, self.landing.nose_tick)
    }

    /// Whether the pilot reads the wheels' loads ([`Observation::wheel_fz_lbf`]): only with a
    /// `[landing]` table.
    pub fn reads_wheels(&self) -> bool {
        self.cfg.landing.is_some()
    }

    /// Whether the pilot reads the aerodynamic sideslip ([`Observation::sideslip_rad`]): only
    /// with a `[landing]` table (its into-wind aileron).
    pub fn reads_sideslip(&self) -> bool {
        self.cfg.landing.is_some()
    }

    /// Notes what the landing technique watches at pilot tick `tick`: the touchdown pitch
    /// (first tick), the first main-wheel load and the first nose-wheel load.
    fn observe_landing(&mut self, s: &Observation, tick: u64) {
        let st = &mut self.landing;
        st.touchdown_pitch_rad.get_or_insert(s.pitch_rad);
        if st.mains_tick.is_none() && s.any_loaded(&self.ctx.main_wheels) {
            st.mains_tick = Some(tick);
        }
        if st.nose_tick.is_none() && s.any_loaded(&self.ctx.nose_wheels) {
            st.nose_tick = Some(tick);
        }
    }

    /// Seconds from pilot tick `from` to `tick`.
    fn since_s(&self, from: Option<u64>, tick: u64) -> Option<f64> {
        from.map(|t0| (tick - t0) as f64 * self.dt_s)
    }

    /// Whether bank-into-swerve has been triggered.
    pub fn swerve_active(&self) -> bool {
        self.swerve_active
    }

    /// The controls answering one observation. The laws and the operator around them run once
    /// per plant tick: when states were skipped since the last answer (a real-time pilot
    /// answers the newest state it has), they first run through the skipped ticks on the last
    /// state answered, held, so that the delay, the lags, the integral and the reaction time
    /// keep plant time rather than counting answers (at most [`MAX_CATCH_UP_TICKS`] of them, so
    /// that a corrupt tick cannot stall the pilot). Answering every state, each answer is one
    /// tick, as before.
    pub fn command(&mut self, s: &Observation) -> Controls {
        if let Some(held) = self.last {
            let from = s
                .tick
                .saturating_sub(MAX_CATCH_UP_TICKS)
                .max(held.tick.saturating_add(1));
            for tick in from..s.tick {
                self.tick_once(&Observation { tick, ..held });
            }
        }
        self.last = Some(*s);
        self.tick_once(s)
    }

    /// Whether the pilot lets go of the brakes at offset `y_ft`: while the offset, past the
    /// file's, still grows ([`crate::config::BrakeRelease`]; never without it).
    fn release_brakes(&mut self, y_ft: f64) {
        let growing = y_ft.abs() > self.last_offset_ft.abs();
        self.last_offset_ft = y_ft;
        if let Some(b) = self.cfg.brake_release {
            self.brakes_released = growing && y_ft.abs() > b.offset_ft;
        }
    }

    /// One tick of the laws and the operator on observation `s`.
    fn tick_once(&mut self, s: &Observation) -> Controls {
        self.release_brakes(s.y_ft);
        let landing = self.cfg.landing;
        if landing.is_some() {
            self.observe_landing(s, self.tick);
        }
        let nose_down = self.landing.nose_tick.is_some();
        let c = &self.cfg;
        let l = &self.ctx.limits;
        let u = s.airspeed_fps.max(1.0);
        let factor = (c.schedule.reference_speed_fps / u)
            .powi(2)
            .clamp(1.0, c.schedule.max_factor);

        // Rudder: locked, or closed on the centerline. `e > 0` asks for a yaw to the left.
        let r = &c.rudder;
        let e = r.k_offset_rad_per_ft * s.y_ft
            + r.k_heading_rad_per_rad * s.heading_rad
            + r.k_yaw_rate_rad_per_rps * s.r_rps;
        // Landing: de-crab closes the loop from the first tick; without it the rudder is held
        // at `locked_deg` until the nose wheel is down.
        let closed = match landing {
            Some(ld) if !ld.decrab && !nose_down => false,
            _ => r.centerline,
        };
        let demand = self
            .human
            .rudder
            .shape(if closed { e } else { r.locked_deg.to_radians() });
        let rudder = self.human.rudder.move_toward(demand, l.rudder_max_rad);
        // At or past the stop either way: the clamp below cannot change the verdict.
        let saturated = l.rudder_saturated(rudder);
        let base = self.symmetric_brake(landing.as_ref(), nose_down);
        // Landing: no wheel braking of any kind before the nose wheel is down (the de-crab's
        // rudder at its stop would otherwise brake one side in the first hundredth of a second,
        // and disarm the autobrake).
        let (brake_left, brake_right) = if landing.is_some() && !nose_down {
            (0.0, 0.0)
        } else {
            self.brakes(demand, base)
        };
        // A differential brake past the autobrake's disarm pedal has disarmed it: from then on
        // the pilot brakes by hand (the file's `brake`), as a crew does.
        if let (Some(ld), Some(disarm)) = (landing.as_ref(), self.ctx.autobrake_disarm_pedal)
            && ld.autobrake > 0
            && brake_left.max(brake_right) > disarm
        {
            self.autobrake_overridden = true;
        }

        // Bank into swerve: decided once the rudder is at its stop and a swerve has begun,
        // latched, and started the operator's reaction time later.
        let sw = &c.swerve;
        let tick = self.tick;
        self.tick += 1;
        if sw.enabled
            && self.swerve_triggered_tick.is_none()
            && saturated
            && s.heading_rad.abs() >= sw.heading_trigger_deg.to_radians()
        {
            self.swerve_triggered_tick = Some(tick);
        }
        if let Some(t0) = self.swerve_triggered_tick {
            self.swerve_active |= tick - t0 >= self.human.swerve_reaction_ticks;
        }
        let bank_cmd = if self.swerve_active {
            // Banking puts a side force at the c.g.; about a main gear ahead of the c.g. a
            // bank to the right yaws the nose left, about one behind it yaws it right.
            let sign = if self.ctx.main_xn_ft > 0.0 { 1.0 } else { -1.0 };
            let lim = sw.bank_limit_deg.to_radians();
            (sign * sw.k_bank_rad_per_rad * e).clamp(-lim, lim)
        } else {
            c.aileron.bank_target_deg.to_radians()
        };

        let a = &c.aileron;
        let mut wings =
            -factor * (a.kp_rad_per_rad * (s.bank_rad - bank_cmd) + a.kd_rad_per_rps * s.p_rps);
        if let Some(ld) = &landing {
            // Into the wind: the air from the left (negative sideslip) asks for a roll left
            // (negative aileron).
            wings += ld.aileron_into_wind_rad_per_rad * s.sideslip_rad;
        }
        let aileron = self.human.aileron.shape(wings);
        let aileron = self.human.aileron.move_toward(aileron, l.aileron_max_rad);
        let el = &c.elevator;
        let pitch_target_rad = match (&landing, self.landing.touchdown_pitch_rad) {
            (Some(ld), Some(td)) => nose_lowering_target_rad(
                td,
                el.pitch_target_deg.to_radians(),
                self.since_s(self.landing.mains_tick, tick),
                ld.nose_lowering_delay_s,
                ld.nose_lowering_rate_deg_per_s.to_radians(),
            ),
            _ => el.pitch_target_deg.to_radians(),
        };
        let pitch_err = s.pitch_rad - pitch_target_rad;
        let unsat = factor * (el.kp_rad_per_rad * pitch_err + el.kd_rad_per_rps * s.q_rps)
            + el.ki_rad_per_rad_s * self.pitch_integral_rad_s;
        // Integrate only while the elevator is inside its limits (no wind-up).
        if unsat.abs() < l.elevator_max_rad {
            self.pitch_integral_rad_s += pitch_err * self.dt_s;
        }
        let elevator = self.human.elevator.shape(unsat);
        let elevator = self
            .human
            .elevator
            .move_toward(elevator, l.elevator_max_rad);
        // Landing: power levers at idle and reverse as the phase says, on the engines there are
        // (reverse levers only on those with a reverser); spoilers armed and autobrake as set.
        let mut systems = Controls::default();
        if let Some(ld) = &landing {
            self.landing.reverse = self.landing.reverse.next(
                ld,
                nose_down,
                s.ground_speed_fps,
                s.heading_rad,
                saturated,
            );
            let (up, lever) = self.landing.reverse.levers();
            for i in 0..self.ctx.engines {
                let up = up && self.ctx.reversers[i];
                systems.reverse[i] = up;
                systems.throttle[i] = if up { lever } else { 0.0 };
            }
            systems.spoilers_armed = ld.spoilers_armed;
            systems.autobrake = ld.autobrake;
        }
        let l = &self.ctx.limits;
        let c = &self.cfg;
        // The pilot's own stops are the aircraft's: the plant's clamp then changes nothing.
        // No tiller: a steerable wheel follows the pedals through its interconnect.
        let (controls, _) = l.clamp(&Controls {
            rudder_rad: rudder,
            aileron_rad: aileron,
            elevator_rad: elevator,
            nose_steer_rad: 0.0,
            brake_left,
            brake_right,
            // The pilot brakes by the pedals only: the center brake (JSBSim's) stays off.
            brake_center: 0.0,
            tail_wheel_locked: c.tail_wheel_locked,
            ..systems
        });
        controls
    }

    /// The symmetric brake on both sides, 0..1: without a `[landing]` table the file's `brake`
    /// throughout; with it, the file's `brake` from `brake_delay_s` after the nose wheel is down
    /// with the autobrake off or disarmed by the pilot's own pedal, and none while it brakes. Off either way while
    /// the pilot has let go of the brakes ([`Pilot::release_brakes`]).
    fn symmetric_brake(&self, landing: Option<&Landing>, nose_down: bool) -> f64 {
        if self.brakes_released {
            return 0.0;
        }
        match landing {
            None => self.cfg.brake,
            Some(ld) if ld.autobrake > 0 && !self.autobrake_overridden => 0.0,
            Some(ld) => {
                let since = self.since_s(self.landing.nose_tick, self.tick);
                if nose_down && since.is_some_and(|t| t >= ld.brake_delay_s) {
                    self.cfg.brake
                } else {
                    0.0
                }
            }
        }
    }

    /// `(left, right)` brakes for a rudder demand (before the stop): the symmetric brake
    /// `base` ([`Pilot::symmetric_brake`]), plus, with the centerline loop closed and split
    /// brakes, the side the demand yaws toward (positive rudder yaws left) braked by
    /// `k_per_rad` per rad past the stop, up to `max` (the differential part steers also while
    /// the symmetric brake is off).
    fn brakes(&self, rudder_demand_rad: f64, base: f64) -> (f64, f64) {
        let c = &self.cfg;
        let d = &c.differential_brake;
        let excess = rudder_demand_rad.abs() - self.ctx.limits.rudder_max_rad.abs();
        if !(c.rudder.centerline && self.ctx.split_brakes && excess > 0.0) {
            return (base, base);
        }
        let extra = (d.k_per_rad * excess).min(d.max);
        if rudder_demand_rad > 0.0 {
            (base + extra, base)
        } else {
            (base, base + extra)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{
        AileronLoop, DifferentialBrake, ElevatorLoop, HumanConfig, RudderLoop, Schedule,
        SwerveLogic,
    };

    fn pilot(split_brakes: bool) -> Pilot {
        let cfg = PilotConfig {
            name: "test".into(),
            description: String::new(),
            elevator: ElevatorLoop {
                pitch_target_deg: 0.0,
                kp_rad_per_rad: 0.0,
                kd_rad_per_rps: 0.0,
                ki_rad_per_rad_s: 0.0,
            },
            aileron: AileronLoop {
                bank_target_deg: 0.0,
                kp_rad_per_rad: 0.0,
                kd_rad_per_rps: 0.0,
            },
            // Rudder demand = heading error, rad.
            rudder: RudderLoop {
                centerline: true,
                locked_deg: 0.0,
                k_offset_rad_per_ft: 0.0,
                k_heading_rad_per_rad: 1.0,
                k_yaw_rate_rad_per_rps: 0.0,
            },
            swerve: SwerveLogic {
                enabled: false,
                bank_limit_deg: 0.0,
                heading_trigger_deg: 0.0,
                k_bank_rad_per_rad: 0.0,
            },
            schedule: Schedule {
                reference_speed_fps: 1.0,
                max_factor: 1.0,
            },
            brake: 0.1,
            tail_wheel_locked: true,
            differential_brake: DifferentialBrake {
                k_per_rad: 2.0,
                max: 0.5,
            },
            human: HumanConfig::default(),
            brake_release: None,
            landing: None,
        };
        let ctx = PilotContext {
            main_xn_ft: -1.0,
            limits: ControlLimits {
                rudder_max_rad: 0.4,
                aileron_max_rad: 0.3,
                elevator_max_rad: 0.3,
                nose_steer_max_rad: 0.2,
                autobrake_levels: 0,
            },
            split_brakes,
            // Units 0 and 1 the mains, unit 2 the nose; two engines, the first with a reverser.
            main_wheels: std::array::from_fn(|i| i < 2),
            nose_wheels: std::array::from_fn(|i| i == 2),
            engines: 2,
            reversers: [true, false, false, false],
            autobrake_disarm_pedal: Some(0.25),
        };
        Pilot::new(cfg, ctx, 0.001)
    }

    fn brakes_at(p: &mut Pilot, heading_rad: f64) -> (f64, f64) {
        let c = p.command(&Observation {
            heading_rad,
            airspeed_fps: 50.0,
            ..Observation::default()
        });
        (c.brake_left, c.brake_right)
    }

    #[test]
    fn the_brakes_come_off_while_the_offset_past_the_file_s_grows_and_back_on_as_it_shrinks() {
        let mut p = pilot(true);
        p.cfg.brake_release = Some(crate::config::BrakeRelease { offset_ft: 20.0 });
        let mut at = |y_ft: f64| {
            let c = p.command(&Observation {
                y_ft,
                airspeed_fps: 50.0,
                ..Observation::default()
            });
            (c.brake_left, c.brake_right)
        };
        assert_eq!(at(5.0), (0.1, 0.1));
        assert_eq!(at(19.0), (0.1, 0.1), "growing, inside the offset");
        assert_eq!(at(-21.0), (0.0, 0.0), "past 20 ft either side and growing");
        assert_eq!(at(-25.0), (0.0, 0.0));
        assert_eq!(at(-24.0), (0.1, 0.1), "shrinking: back on");
        assert_eq!(at(-24.5), (0.0, 0.0), "growing again");
    }

    #[test]
    fn inside_the_rudder_stop_both_brakes_hold_the_file_s_symmetric_brake() {
        let mut p = pilot(true);
        assert_eq!(brakes_at(&mut p, 0.39), (0.1, 0.1));
        assert_eq!(brakes_at(&mut p, -0.39), (0.1, 0.1));
    }

    #[test]
    fn past_the_stop_the_side_to_turn_toward_is_braked_in_proportion_up_to_the_limit() {
        let mut p = pilot(true);
        // Nose right of the centerline: the loop asks for left yaw (positive rudder), 0.1 rad
        // past the stop: the left brake gets 2.0 * 0.1 more.
        let (l, r) = brakes_at(&mut p, 0.5);
        assert!((l - 0.3).abs() < 1e-12 && r == 0.1, "{l} {r}");
        let (l, r) = brakes_at(&mut p, -0.5);
        assert!(l == 0.1 && (r - 0.3).abs() < 1e-12, "{l} {r}");
        // Far past it: the extra brake stops at its limit.
        assert_eq!(brakes_at(&mut p, 3.0), (0.6, 0.1));
    }

    #[test]
    fn without_split_brakes_or_with_the_rudder_locked_no_differential_brake() {
        let mut p = pilot(false);
        assert_eq!(brakes_at(&mut p, 0.5), (0.1, 0.1));
        let mut p = pilot(true);
        p.cfg.rudder.centerline = false;
        assert_eq!(brakes_at(&mut p, 0.5), (0.1, 0.1));
    }

    #[test]
    fn the_tail_wheel_lock_comes_from_the_file_and_no_tiller_is_used() {
        let mut p = pilot(true);
        let c = p.command(&Observation {
            heading_rad: 0.1,
            airspeed_fps: 50.0,
            ..Observation::default()
        });
        assert!(c.tail_wheel_locked);
        assert_eq!(c.nose_steer_rad, 0.0);
    }

    fn at_heading(p: &mut Pilot, heading_rad: f64) -> Controls {
        p.command(&Observation {
            heading_rad,
            airspeed_fps: 50.0,
            ..Observation::default()
        })
    }

    #[test]
    fn a_heading_step_moves_the_rudder_one_delay_later_rising_with_the_neuromuscular_lag() {
        let (tau, tn, step) = (0.25, 0.1, 0.1);
        let mut p = pilot(false);
        p.cfg.human.delay_s = tau;
        p.cfg.human.neuromuscular_lag_s = tn;
        p = Pilot::new(p.cfg.clone(), p.ctx, 0.001);
        let dt = p.dt_s;
        // Heading zero for 0.5 s, then a step of 0.1 rad (the law asks for 0.1 rad of rudder).
        let t0 = 0.5;
        let trace: Vec<(f64, f64)> = (0..3000)
            .map(|k| {
                let t = k as f64 * dt;
                let h = if t >= t0 - 1e-9 { step } else { 0.0 };
                (t, at_heading(&mut p, h).rudder_rad)
            })
            .collect();
        let first = trace.iter().find(|(_, r)| *r != 0.0).unwrap().0;
        assert!((first - (t0 + tau)).abs() <= dt + 1e-9, "starts at {first}");
        let e_fold = trace
            .iter()
            .find(|(_, r)| *r >= (1.0 - (-1.0f64).exp()) * step)
            .unwrap()
            .0;
        assert!(
            (e_fold - (t0 + tau + tn)).abs() <= dt + 1e-9,
            "1 - 1/e at {e_fold}"
        );
        // The whole response is the first-order lag's closed form, to within a tick of it.
        for &(t, r) in &trace {
            let want = if t < t0 + tau {
                0.0
            } else {
                step * (1.0 - (-(t - t0 - tau) / tn).exp())
            };
            assert!(
                (r - want).abs() <= step * dt / tn + 1e-12,
                "{t}: {r} vs {want}"
            );
        }
    }

    /// The observation of tick `k` of a heading step at tick `at` (pitch and bank moving too,
    /// so that every loop and the pitch integral are at work).
    fn stepped(k: u64, at: u64, size_rad: f64) -> Observation {
        let h = if k >= at { size_rad } else { 0.0 };
        Observation {
            tick: k,
            heading_rad: h,
            y_ft: 3.0 * h,
            bank_rad: 0.02 * h,
            pitch_rad: 0.01 + 0.05 * h,
            airspeed_fps: 50.0,
            ..Observation::default()
        }
    }

    #[test]
    fn a_pilot_that_skips_states_keeps_its_delay_in_plant_ticks() {
        // A 0.25 s delay at 1 ms ticks, no lag: the rudder moves exactly 250 ticks after the
        // heading step. Answering every seventh state it must move at the first answer from
        // then on, not 250 answers (1,750 ticks) later.
        let (at, every) = (1001, 7);
        let mut one = pilot(false);
        one.cfg.human.delay_s = 0.25;
        let mut skip = Pilot::new(one.cfg.clone(), one.ctx, 0.001);
        one = Pilot::new(one.cfg.clone(), one.ctx, 0.001);
        let moved = |p: &mut Pilot, every: usize| {
            (0..5000)
                .step_by(every)
                .find(|&k| p.command(&stepped(k, at, 0.1)).rudder_rad != 0.0)
                .unwrap()
        };
        assert_eq!(moved(&mut one, 1), at + 250);
        let first_answer_after = (at + 250).div_ceil(every) * every;
        assert_eq!(moved(&mut skip, every as usize), first_answer_after);
    }

    #[test]
    fn skipped_states_are_ticks_of_the_last_state_held() {
        // Every stage of the operator, the pitch integral and the swerve reaction: a pilot
        // answering every fifth state gives, at each answer, bit for bit what a pilot answering
        // every state gives when the states in between repeat the last one it saw.
        let mut cfg = pilot(false).cfg;
        cfg.rudder.k_offset_rad_per_ft = 0.05;
        cfg.aileron.kp_rad_per_rad = 1.0;
        cfg.aileron.kd_rad_per_rps = 0.1;
        cfg.elevator.kp_rad_per_rad = 1.0;
        cfg.elevator.kd_rad_per_rps = 0.1;
        cfg.elevator.ki_rad_per_rad_s = 0.5;
        cfg.swerve = SwerveLogic {
            enabled: true,
            bank_limit_deg: 10.0,
            heading_trigger_deg: 2.0,
            k_bank_rad_per_rad: 1.0,
        };
        let h = &mut cfg.human;
        h.delay_s = 0.12;
        h.neuromuscular_lag_s = 0.1;
        h.rudder_lead_s = 0.3;
        h.rudder_lag_s = 0.05;
        h.aileron_lead_s = 0.2;
        h.elevator_rate_limit_deg_per_s = 20.0;
        h.rudder_rate_limit_deg_per_s = 40.0;
        h.remnant_fraction = 0.1;
        h.remnant_bandwidth_rad_per_s = 3.0;
        h.remnant_window_s = 1.0;
        h.remnant_seed = 7;
        h.swerve_reaction_s = 0.2;
        let ctx = pilot(false).ctx;
        let (mut every, mut skip) = (
            Pilot::new(cfg.clone(), ctx, 0.001),
            Pilot::new(cfg, ctx, 0.001),
        );
        let mut last = stepped(0, 400, 0.5);
        let mut compared = 0;
        for k in 0..3000u64 {
            if k % 5 == 0 {
                last = stepped(k, 400, 0.5);
            }
            let c = every.command(&Observation { tick: k, ..last });
            if k % 5 == 0 {
                assert_eq!(skip.command(&last), c, "tick {k}");
                compared += 1;
            }
        }
        assert!(every.swerve_active(), "the swerve was reached");
        assert_eq!(compared, 600);
    }

    #[test]
    fn the_bank_into_swerve_starts_the_reaction_time_after_the_rudder_saturates() {
        let mut p = pilot(false);
        p.cfg.swerve.enabled = true;
        p.cfg.human.swerve_reaction_s = 0.4;
        p = Pilot::new(p.cfg.clone(), p.ctx, 0.001);
        // Below the stop for 100 ticks, then past it: the decision comes 400 ticks later.
        let active: Vec<bool> = (0..1000)
            .map(|k| {
                at_heading(&mut p, if k < 100 { 0.1 } else { 0.5 });
                p.swerve_active()
            })
            .collect();
        let first = active.iter().position(|a| *a).unwrap();
        assert_eq!(first, 500);
        assert!(active[first..].iter().all(|a| *a), "latched");
    }

    /// Rudder traces of the ideal pilot and of one with remnant `fraction` and `seed`, for a
    /// heading that swings 0.05 rad at 0.7 Hz, `n` ticks.
    fn remnant_traces(fraction: f64, seed: u64, n: usize) -> (Vec<f64>, Vec<f64>) {
        let mut ideal = pilot(false);
        let mut noisy = pilot(false);
        noisy.cfg.human.remnant_fraction = fraction;
        noisy.cfg.human.remnant_seed = seed;
        noisy = Pilot::new(noisy.cfg.clone(), noisy.ctx, 0.001);
        (0..n)
            .map(|k| {
                let h = 0.05 * (std::f64::consts::TAU * 0.7 * k as f64 * 0.001).sin();
                (
                    at_heading(&mut ideal, h).rudder_rad,
                    at_heading(&mut noisy, h).rudder_rad,
                )
            })
            .unzip()
    }

    #[test]
    fn the_remnant_is_reproducible_by_seed_and_has_the_configured_share_of_the_variance() {
        let n = 400_000;
        let (ideal, a) = remnant_traces(0.1, 5, n);
        let (_, again) = remnant_traces(0.1, 5, n);
        let (_, other) = remnant_traces(0.1, 6, n);
        assert!(
            a.iter()
                .zip(&again)
                .all(|(x, y)| x.to_bits() == y.to_bits())
        );
        assert!(a.iter().zip(&other).filter(|(x, y)| x != y).count() > n / 2);
        // Past the running variance's warm-up (10 windows of 2 s).
        let skip = 20_000;
        let noise: Vec<f64> = a[skip..]
            .iter()
            .zip(&ideal[skip..])
            .map(|(x, y)| x - y)
            .collect();
        let var = |x: &[f64]| {
            let m = x.iter().sum::<f64>() / x.len() as f64;
            x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64
        };
        let ratio = var(&noise) / var(&ideal[skip..]);
        // First-order noise of correlation time 1/w_b = 0.1 s over T = 380 s: the sample
        // variance has a relative standard deviation of sqrt(2 * 0.1 / T) = 2.3 %; allow 4 of it.
        let sd = (2.0 * 0.1 / ((n - skip) as f64 * 0.001)).sqrt();
        assert!(
            (ratio / 0.1 - 1.0).abs() < 4.0 * sd,
            "ratio {ratio}, sd {sd}"
        );
        // Its spectrum is first order at 10 rad/s: the autocorrelation at 0.1 s is 1/e.
        let lag = 100;
        let m = noise.len() - lag;
        let c0: f64 = noise.iter().map(|x| x * x).sum::<f64>() / noise.len() as f64;
        let c1: f64 = (0..m).map(|i| noise[i] * noise[i + lag]).sum::<f64>() / m as f64;
        let rho = c1 / c0;
        assert!((rho - (-1.0f64).exp()).abs() < 0.05, "rho(0.1 s) = {rho}");
    }

    fn landing() -> Landing {
        Landing {
            spoilers_armed: true,
            autobrake: 0,
            brake_delay_s: 0.5,
            nose_lowering_delay_s: 1.0,
            nose_lowering_rate_deg_per_s: 2.0,
            decrab: true,
            aileron_into_wind_rad_per_rad: 0.0,
            reverse: ReverseUse::Full,
            reverse_idle_speed_fps: 100.0,
            reverse_stow_speed_fps: 30.0,
            reverse_loss_heading_deg: 5.0,
            reverse_regain_heading_deg: 2.0,
        }
    }

    /// The test pilot with `l` as its `[landing]` table.
    fn landing_pilot(l: Landing) -> Pilot {
        let mut p = pilot(true);
        p.cfg.landing = Some(l);
        p.ctx.limits.autobrake_levels = 5;
        Pilot::new(p.cfg.clone(), p.ctx, 0.001)
    }

    /// An observation at tick `tick`: the mains (units 0, 1) loaded from `mains_tick`, the nose
    /// (unit 2) from `nose_tick`, at 200 ft/s.
    fn rolling(tick: u64, mains_tick: u64, nose_tick: u64) -> Observation {
        let mut wheel_fz_lbf = [0.0; MAX_GEAR];
        if tick >= mains_tick {
            wheel_fz_lbf[0] = 1000.0;
            wheel_fz_lbf[1] = 1000.0;
        }
        if tick >= nose_tick {
            wheel_fz_lbf[2] = 100.0;
        }
        Observation {
            tick,
            airspeed_fps: 200.0,
            ground_speed_fps: 200.0,
            wheel_fz_lbf,
            ..Observation::default()
        }
    }

    #[test]
    fn reverse_is_full_once_the_nose_is_down_idle_while_control_is_lost_and_again_full_once_regained()
     {
        use ReversePhase::*;
        let l = landing();
        let deg = |d: f64| d.to_radians();
        // (nose down, ground speed, heading, rudder at its stop) -> phase, in sequence.
        let steps = [
            ((false, 200.0, 0.0, false), Waiting),
            ((false, 200.0, 8.0, true), Waiting),
            ((true, 200.0, 0.0, false), Full),
            ((true, 190.0, 4.9, false), Full),
            ((true, 180.0, -5.1, false), IdleForControl),
            // Hysteresis: back inside the loss heading but not yet inside the regain heading.
            ((true, 170.0, 3.0, false), IdleForControl),
            ((true, 160.0, 1.9, true), IdleForControl),
            ((true, 150.0, -1.9, false), Full),
            // The rudder at its stop alone is a loss of directional control.
            ((true, 140.0, 0.0, true), IdleForControl),
            ((true, 130.0, 0.0, false), Full),
            // Below the idle speed: idle reverse, not re-applied whatever follows.
            ((true, 99.0, 0.0, false), Idle),
            ((true, 101.0, 0.0, false), Idle),
            ((true, 50.0, 10.0, true), Idle),
            // Below the stow speed: levers down for good.
            ((true, 29.0, 0.0, false), Stowed),
            ((true, 40.0, 0.0, false), Stowed),
        ];
        let mut phase = Waiting;
        for (i, ((nose, v, h, sat), want)) in steps.into_iter().enumerate() {
            phase = phase.next(&l, nose, v, deg(h), sat);
            assert_eq!(phase, want, "step {i}");
        }
        // Lost directional control below the idle speed goes to idle reverse for good.
        let lost = Full.next(&l, true, 150.0, deg(6.0), false);
        assert_eq!(lost, IdleForControl);
        assert_eq!(lost.next(&l, true, 90.0, 0.0, false), Idle);
        // Lost at the nose-wheel touchdown: reversers up at idle.
        assert_eq!(
            Waiting.next(&l, true, 150.0, deg(6.0), false),
            IdleForControl
        );
        // Already slow at the nose-wheel touchdown.
        assert_eq!(Waiting.next(&l, true, 90.0, 0.0, false), Idle);
        assert_eq!(Waiting.next(&l, true, 20.0, 0.0, false), Stowed);
        // Idle reverse: never full.
        let idle = Landing {
            reverse: ReverseUse::Idle,
            ..l
        };
        assert_eq!(Waiting.next(&idle, true, 200.0, 0.0, false), Idle);
        assert_eq!(Idle.next(&idle, true, 20.0, 0.0, false), Stowed);
        // No reverse: the levers stay down.
        let none = Landing {
            reverse: ReverseUse::None,
            ..l
        };
        assert_eq!(Waiting.next(&none, true, 200.0, 0.0, false), Waiting);
        assert_eq!(Full.levers(), (true, 1.0));
        assert_eq!(IdleForControl.levers(), (true, 0.0));
        assert_eq!(Idle.levers(), (true, 0.0));
        assert_eq!(Waiting.levers(), (false, 0.0));
        assert_eq!(Stowed.levers(), (false, 0.0));
    }

    #[test]
    fn the_levers_move_only_on_engines_there_are_and_reverse_only_where_a_reverser_is() {
        let mut p = landing_pilot(Landing {
            autobrake: 2,
            ..landing()
        });
        let before = p.command(&rolling(0, 0, 10));
        assert_eq!(before.throttle, [0.0; 4]);
        assert_eq!(before.reverse, [false; 4]);
        assert!(before.spoilers_armed);
        assert_eq!(before.autobrake, 2);
        let c = (1..=10)
            .map(|k| p.command(&rolling(k, 0, 10)))
            .last()
            .unwrap();
        assert_eq!(p.reverse_phase(), ReversePhase::Full);
        // Engine 0 has the reverser; engine 1 has none (its lever stays at idle); engines 2
        // and 3 do not exist.
        assert_eq!(c.reverse, [true, false, false, false]);
        assert_eq!(c.throttle, [1.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn the_nose_is_held_then_lowered_at_the_file_s_rate_to_the_ground_attitude() {
        // Elevator = pitch - target (kp 1, no other term): held at a constant 5 deg pitch the
        // pilot's elevator is the distance the target has come down.
        let mut p = pilot(true);
        p.cfg.elevator.kp_rad_per_rad = 1.0;
        p.cfg.elevator.pitch_target_deg = -1.0;
        p.cfg.landing = Some(landing());
        p.ctx.limits.elevator_max_rad = 1.0;
        let mut p = Pilot::new(p.cfg.clone(), p.ctx, 0.001);
        let td = 5.0f64.to_radians();
        let (mains, delay, rate) = (200u64, 1000u64, 2.0f64.to_radians());
        let lowered: Vec<f64> = (0..6000)
            .map(|k| {
                let o = Observation {
                    pitch_rad: td,
                    ..rolling(k, mains, u64::MAX)
                };
                p.command(&o).elevator_rad
            })
            .collect();
        // Held until the delay after the mains' first load.
        assert!(
            lowered[..=(mains + delay) as usize]
                .iter()
                .all(|&e| e == 0.0)
        );
        // Then down at the rate: 2 deg/s for (6 deg / 2 deg/s) = 3 s.
        for k in [1500usize, 2500, 3500] {
            let t = (k as u64 - mains - delay) as f64 * 0.001;
            assert!((lowered[k] - rate * t).abs() < 1e-12, "{k}: {}", lowered[k]);
        }
        let slope = (lowered[3000] - lowered[2000]) / 1.0;
        assert!((slope - rate).abs() < 1e-9, "{slope}");
        // At the ground attitude (-1 deg) from 3 s on, and held there.
        let done = (mains + delay + 3000) as usize;
        assert!(
            lowered[done + 1..]
                .iter()
                .all(|&e| (e - 6.0f64.to_radians()).abs() < 1e-12)
        );
        assert!(lowered[done - 100] < 6.0f64.to_radians() - 1e-3);
    }

    #[test]
    fn the_pitch_of_the_first_tick_is_the_one_held() {
        let mut p = pilot(true);
        p.cfg.elevator.kp_rad_per_rad = 1.0;
        p.cfg.landing = Some(landing());
        let mut p = Pilot::new(p.cfg.clone(), p.ctx, 0.001);
        let first = Observation {
            pitch_rad: 0.08,
            ..rolling(0, 0, u64::MAX)
        };
        assert_eq!(p.command(&first).elevator_rad, 0.0);
        // Pitched 0.01 rad down from it: 0.01 rad of nose-up (negative) elevator.
        let c = p.command(&Observation {
            pitch_rad: 0.07,
            ..rolling(1, 0, u64::MAX)
        });
        assert!((c.elevator_rad + 0.01).abs() < 1e-12, "{}", c.elevator_rad);
    }

    #[test]
    fn without_decrab_the_rudder_is_held_until_the_nose_wheel_is_down() {
        // Heading 0.1 rad: the loop asks for 0.1 rad of rudder.
        let run = |decrab: bool| {
            let mut p = landing_pilot(Landing {
                decrab,
                ..landing()
            });
            p.cfg.rudder.locked_deg = 2.0;
            let mut p = Pilot::new(p.cfg.clone(), p.ctx, 0.001);
            (0..20)
                .map(|k| {
                    p.command(&Observation {
                        heading_rad: 0.1,
                        ..rolling(k, 0, 10)
                    })
                    .rudder_rad
                })
                .collect::<Vec<_>>()
        };
        let locked = run(false);
        assert!(locked[..10].iter().all(|&r| r == 2.0f64.to_radians()));
        assert!(locked[10..].iter().all(|&r| (r - 0.1).abs() < 1e-12));
        assert!(run(true).iter().all(|&r| (r - 0.1).abs() < 1e-12));
    }

    #[test]
    fn manual_brakes_start_the_delay_after_the_nose_wheel_and_the_autobrake_keeps_the_pedals_off() {
        // Nose down at tick 100, brake_delay_s 0.5: the file's 0.1 from tick 600.
        let mut p = landing_pilot(landing());
        let brakes: Vec<(f64, f64)> = (0..1000)
            .map(|k| {
                let c = p.command(&rolling(k, 0, 100));
                (c.brake_left, c.brake_right)
            })
            .collect();
        assert!(brakes[..600].iter().all(|&b| b == (0.0, 0.0)));
        assert!(brakes[600..].iter().all(|&b| b == (0.1, 0.1)));
        // Autobrake: no symmetric pedal; past the rudder stop the differential brake as before.
        let mut p = landing_pilot(Landing {
            autobrake: 3,
            ..landing()
        });
        for k in 0..1000 {
            let c = p.command(&rolling(k, 0, 100));
            assert_eq!((c.brake_left, c.brake_right), (0.0, 0.0), "{k}");
        }
        let c = p.command(&Observation {
            heading_rad: 0.5,
            ..rolling(1000, 0, 100)
        });
        assert!(
            (c.brake_left - 0.2).abs() < 1e-12 && c.brake_right == 0.0,
            "{c:?}"
        );
        // A differential brake past the disarm pedal (0.25) has disarmed the autobrake: the
        // pilot brakes by hand from then on, the file's 0.1 on both sides.
        let c = p.command(&Observation {
            heading_rad: 1.0,
            ..rolling(1001, 0, 100)
        });
        assert!(c.brake_left > 0.25, "{c:?}");
        let c = p.command(&rolling(1002, 0, 100));
        assert_eq!((c.brake_left, c.brake_right), (0.1, 0.1));
    }

    #[test]
    fn the_into_wind_aileron_rolls_toward_the_wind() {
        let mut p = landing_pilot(Landing {
            aileron_into_wind_rad_per_rad: 0.5,
            ..landing()
        });
        assert!(p.reads_sideslip());
        // Air from the left: negative sideslip; into the wind is a roll left (negative).
        let c = p.command(&Observation {
            sideslip_rad: -0.1,
            ..rolling(0, 0, 0)
        });
        assert!((c.aileron_rad + 0.05).abs() < 1e-12, "{}", c.aileron_rad);
    }

    #[test]
    fn without_a_landing_table_the_new_observations_change_nothing() {
        // Wheels, ground speed and sideslip differ; the controls are the same, bit for bit,
        // and carry no lever, spoiler or autobrake: a runtime may leave what the pilot does not
        // read unworked ([`Pilot::reads_sideslip`], [`Pilot::reads_wheels`]).
        let (mut a, mut b) = (pilot(true), pilot(true));
        assert!(!a.reads_sideslip() && !a.reads_wheels());
        for k in 0..3000u64 {
            let base = stepped(k, 400, 0.3);
            let other = Observation {
                sideslip_rad: 0.2,
                ground_speed_fps: 10.0,
                ..rolling(k, 0, 100)
            };
            let ca = a.command(&base);
            let cb = b.command(&Observation {
                sideslip_rad: other.sideslip_rad,
                ground_speed_fps: other.ground_speed_fps,
                wheel_fz_lbf: other.wheel_fz_lbf,
                ..base
            });
            assert_eq!(ca, cb, "{k}");
            assert_eq!(
                Controls {
                    rudder_rad: 0.0,
                    aileron_rad: 0.0,
                    elevator_rad: 0.0,
                    brake_left: 0.0,
                    brake_right: 0.0,
                    tail_wheel_locked: false,
                    ..ca
                },
                Controls::default()
            );
        }
        assert!(!a.reads_wheels());
        assert_eq!(a.touchdown_ticks(), (None, None));
    }

    #[test]
    fn the_context_knows_the_mains_the_nose_or_the_tail_and_the_engines() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft");
        let ctx = |f: &str| PilotContext::of(&Aircraft::load(&dir.join(f)).unwrap());
        // The 747: nose unit 0, four mains.
        let c = ctx("boeing_747_100.toml");
        assert_eq!(&c.main_wheels[..5], &[false, true, true, true, true]);
        assert_eq!(&c.nose_wheels[..5], &[true, false, false, false, false]);
        // The Weick tail-dragger: no nose, so its tail wheel carries the "nose" down.
        let ac = Aircraft::load(&dir.join("weick_tailwheel.toml")).unwrap();
        let c = PilotContext::of(&ac);
        for (i, g) in ac.gear.iter().enumerate() {
            assert_eq!(c.main_wheels[i], g.role == GearRole::Main);
            assert_eq!(c.nose_wheels[i], g.role == GearRole::Tail);
        }
        // The JSBSim c172x has a nose wheel and a tail skid: the nose wheel alone counts.
        let ac = Aircraft::load(&dir.join("jsbsim_c172x.toml")).unwrap();
        let c = PilotContext::of(&ac);
        for (i, g) in ac.gear.iter().enumerate() {
            assert_eq!(c.nose_wheels[i], g.role == GearRole::Nose, "{}", g.name);
        }
        assert_eq!(c.engines, ac.engines.len());
    }
}
