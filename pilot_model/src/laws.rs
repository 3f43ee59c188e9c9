//! The control laws.

use plant::aircraft::Aircraft;
use plant::controls::{ControlLimits, Controls};

use crate::config::PilotConfig;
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
}

impl PilotContext {
    /// The context of an aircraft: its main-gear position, its control limits and whether
    /// its brakes are split left and right.
    pub fn of(ac: &Aircraft) -> Self {
        let braked = |side: f64| ac.gear.iter().any(|g| g.braked() && g.yn_ft * side > 0.0);
        PilotContext {
            main_xn_ft: ac.main_xn_ft().unwrap_or(0.0),
            limits: ac.limits,
            split_brakes: braked(-1.0) && braked(1.0),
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
    /// The plant tick of the state: the pilot's clock (see [`Pilot::command`]).
    pub tick: u64,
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
    /// The offset the pilot saw last, ft.
    last_offset_ft: f64,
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
            last_offset_ft: 0.0,
        }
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
        let demand = self.human.rudder.shape(if r.centerline {
            e
        } else {
            r.locked_deg.to_radians()
        });
        let rudder = self.human.rudder.move_toward(demand, l.rudder_max_rad);
        // At or past the stop either way: the clamp below cannot change the verdict.
        let saturated = l.rudder_saturated(rudder);
        let (brake_left, brake_right) = self.brakes(demand);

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
        let aileron = self.human.aileron.shape(
            -factor * (a.kp_rad_per_rad * (s.bank_rad - bank_cmd) + a.kd_rad_per_rps * s.p_rps),
        );
        let aileron = self.human.aileron.move_toward(aileron, l.aileron_max_rad);
        let el = &c.elevator;
        let pitch_err = s.pitch_rad - el.pitch_target_deg.to_radians();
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
        // The pilot's own stops are the aircraft's: the plant's clamp then changes nothing.
        // No tiller: a steerable wheel follows the pedals through its interconnect.
        let (controls, _) = l.clamp(&Controls {
            rudder_rad: rudder,
            aileron_rad: aileron,
            elevator_rad: elevator,
            nose_steer_rad: 0.0,
            brake_left,
            brake_right,
            // The pilot brakes by the pedals only; the wire has no center brake to send.
            brake_center: 0.0,
            tail_wheel_locked: c.tail_wheel_locked,
            ..Controls::default()
        });
        controls
    }

    /// `(left, right)` brakes for a rudder demand (before the stop): the symmetric brake of the
    /// file, plus, with the centerline loop closed and split brakes, the side the demand yaws
    /// toward (positive rudder yaws left) braked by `k_per_rad` per rad past the stop, up to
    /// `max`; with the symmetric brake off while the pilot has let go of the brakes
    /// ([`Pilot::release_brakes`]), the differential part still steering.
    fn brakes(&self, rudder_demand_rad: f64) -> (f64, f64) {
        let c = &self.cfg;
        let base = if self.brakes_released { 0.0 } else { c.brake };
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
}
