//! The human operator around one loop: what turns a control law's ideal command into what a
//! pilot's hand or foot does. Per tick of `dt` the command `u_k` passes through
//!
//! 1. the equalization `(T_L s + 1) / (T_I s + 1)`: `u + (T_L / T_I - 1)(u - z)` with the lag
//!    state `z_k = z_(k-1) + (1 - e^(-dt/T_I)) (u_k - z_(k-1))` (a pure lead `T_L s + 1`, with
//!    `T_I = 0`, differentiates by the backward difference);
//! 2. the effective time delay: a delay line of `n = round(tau / dt)` ticks;
//! 3. the neuromuscular lag `1 / (T_N s + 1)`: `y_k = y_(k-1) + (1 - e^(-dt/T_N)) (x_k - y_(k-1))`,
//!    exact for an input held over each tick, so a step reaches `1 - e^(-m dt / T_N)` after `m`
//!    ticks counting the tick it arrives as the first;
//! 4. the remnant: first-order (corner `w_b`) unit-variance Gauss-Markov noise, scaled to
//!    `sqrt(fraction * var)`, `var` the exponentially weighted (time constant `remnant_window_s`)
//!    variance of the remnant-free output;
//! 5. the rate limit, on the command already inside the stops.
//!
//! Each stage with its parameter at zero is skipped, so the default operator hands the law's
//! command through unchanged, bit for bit. Every state starts at the first command (the pilot
//! is in trim when the run starts).

use std::collections::VecDeque;

use plant::wind::Normal;

use crate::config::HumanConfig;

/// The parameters of one loop's operator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelParams {
    /// Lead `T_L`, s.
    pub lead_s: f64,
    /// Lag `T_I`, s.
    pub lag_s: f64,
    /// Delay, ticks.
    pub delay_ticks: usize,
    /// Neuromuscular lag `T_N`, s.
    pub neuromuscular_lag_s: f64,
    /// Fastest movement, rad/s (0: no limit).
    pub rate_limit_rps: f64,
    /// Remnant variance per control variance.
    pub remnant_fraction: f64,
    /// Remnant corner, rad/s.
    pub remnant_bandwidth_rad_per_s: f64,
    /// Window of the running control variance, s.
    pub remnant_window_s: f64,
    /// Seed of this loop's noise.
    pub remnant_seed: u64,
}

/// The loops a pilot closes, in the order their noise streams are drawn from the seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Loop {
    /// Rudder (runway centerline).
    Rudder = 0,
    /// Aileron (bank).
    Aileron = 1,
    /// Elevator (pitch).
    Elevator = 2,
}

/// Ticks of a delay of `delay_s` at a tick of `dt_s` (nearest whole tick).
pub fn delay_ticks(delay_s: f64, dt_s: f64) -> usize {
    (delay_s / dt_s).round() as usize
}

impl ChannelParams {
    /// The parameters of loop `which` of `h` at a tick of `dt_s`.
    pub fn of(h: &HumanConfig, which: Loop, dt_s: f64) -> Self {
        let (lead_s, lag_s, rate_deg) = match which {
            Loop::Rudder => (
                h.rudder_lead_s,
                h.rudder_lag_s,
                h.rudder_rate_limit_deg_per_s,
            ),
            Loop::Aileron => (
                h.aileron_lead_s,
                h.aileron_lag_s,
                h.aileron_rate_limit_deg_per_s,
            ),
            Loop::Elevator => (
                h.elevator_lead_s,
                h.elevator_lag_s,
                h.elevator_rate_limit_deg_per_s,
            ),
        };
        ChannelParams {
            lead_s,
            lag_s,
            delay_ticks: delay_ticks(h.delay_s, dt_s),
            neuromuscular_lag_s: h.neuromuscular_lag_s,
            rate_limit_rps: rate_deg.to_radians(),
            remnant_fraction: h.remnant_fraction,
            remnant_bandwidth_rad_per_s: h.remnant_bandwidth_rad_per_s,
            remnant_window_s: h.remnant_window_s,
            // Distinct, reproducible streams per loop.
            remnant_seed: h.remnant_seed.wrapping_mul(3).wrapping_add(which as u64),
        }
    }
}

/// Seeded remnant noise and the running variance it is scaled to.
#[derive(Debug, Clone)]
struct Remnant {
    fraction: f64,
    /// Gauss-Markov pole per tick, `e^(-w_b dt)`.
    a: f64,
    /// Gain of the driving draw, `sqrt(1 - a^2)` (keeps unit variance).
    g: f64,
    /// Weight of a new sample in the running mean and variance, `1 - e^(-dt / window)`.
    b: f64,
    normal: Normal,
    w: Option<f64>,
    mean: f64,
    var: f64,
}

impl Remnant {
    /// The noise to add to the remnant-free output `x` of this tick.
    fn add(&mut self, x: f64, first: bool) -> f64 {
        if first {
            self.mean = x;
        } else {
            let d = x - self.mean;
            self.mean += self.b * d;
            self.var = (1.0 - self.b) * (self.var + self.b * d * d);
        }
        let w = match self.w {
            // Start in the stationary distribution.
            None => self.normal.sample(),
            Some(w) => self.a * w + self.g * self.normal.sample(),
        };
        self.w = Some(w);
        (self.fraction * self.var).sqrt() * w
    }
}

/// The operator around one loop, with its state.
#[derive(Debug, Clone)]
pub struct Channel {
    p: ChannelParams,
    /// Lag-state weight of the equalization, `1 - e^(-dt/T_I)`.
    eq_alpha: f64,
    /// Neuromuscular weight, `1 - e^(-dt/T_N)`.
    nm_alpha: f64,
    dt_s: f64,
    started: bool,
    eq_z: f64,
    prev_u: f64,
    line: VecDeque<f64>,
    nm_y: f64,
    remnant: Option<Remnant>,
    pos: f64,
}

impl Channel {
    /// The operator `p` answering every `dt_s`.
    pub fn new(p: ChannelParams, dt_s: f64) -> Self {
        let weight = |t: f64| if t > 0.0 { -(-dt_s / t).exp_m1() } else { 1.0 };
        let remnant = (p.remnant_fraction > 0.0).then(|| {
            let a = (-p.remnant_bandwidth_rad_per_s * dt_s).exp();
            Remnant {
                fraction: p.remnant_fraction,
                a,
                g: (1.0 - a * a).sqrt(),
                b: weight(p.remnant_window_s),
                normal: Normal::new(p.remnant_seed),
                w: None,
                mean: 0.0,
                var: 0.0,
            }
        });
        Channel {
            p,
            eq_alpha: weight(p.lag_s),
            nm_alpha: weight(p.neuromuscular_lag_s),
            dt_s,
            started: false,
            eq_z: 0.0,
            prev_u: 0.0,
            line: VecDeque::with_capacity(p.delay_ticks + 1),
            nm_y: 0.0,
            remnant,
            // The surface starts where the first command puts it.
            pos: f64::NAN,
        }
    }

    /// The operator's command for the law's command `u` of this tick, before the stops and the
    /// rate limit (what the pilot means to do).
    pub fn shape(&mut self, u: f64) -> f64 {
        let first = !self.started;
        self.started = true;
        // 1. Equalization.
        let mut x = u;
        if self.p.lag_s > 0.0 {
            self.eq_z = if first {
                u
            } else {
                self.eq_z + self.eq_alpha * (u - self.eq_z)
            };
            x = u + (self.p.lead_s / self.p.lag_s - 1.0) * (u - self.eq_z);
        } else if self.p.lead_s > 0.0 {
            let du = if first { 0.0 } else { u - self.prev_u };
            x = u + self.p.lead_s * du / self.dt_s;
        }
        self.prev_u = u;
        // 2. Delay line: the value pushed `n` ticks ago (the first value before that).
        if self.p.delay_ticks > 0 {
            if first {
                self.line.extend(std::iter::repeat_n(x, self.p.delay_ticks));
            }
            self.line.push_back(x);
            x = self.line.pop_front().unwrap_or(x);
        }
        // 3. Neuromuscular lag.
        if self.p.neuromuscular_lag_s > 0.0 {
            self.nm_y = if first {
                x
            } else {
                self.nm_y + self.nm_alpha * (x - self.nm_y)
            };
            x = self.nm_y;
        }
        // 4. Remnant.
        if let Some(r) = self.remnant.as_mut() {
            x += r.add(x, first);
        }
        x
    }

    /// The surface moved toward `cmd` (from [`Channel::shape`]): with a rate limit, inside
    /// `[-max, max]` and no faster than the limit; without one, `cmd` itself.
    pub fn move_toward(&mut self, cmd: f64, max_rad: f64) -> f64 {
        if self.p.rate_limit_rps <= 0.0 {
            return cmd;
        }
        let target = cmd.clamp(-max_rad.abs(), max_rad.abs());
        let step = self.p.rate_limit_rps * self.dt_s;
        self.pos = if self.pos.is_nan() {
            target
        } else {
            self.pos + (target - self.pos).clamp(-step, step)
        };
        self.pos
    }
}

/// The three loops' operators of one pilot.
#[derive(Debug, Clone)]
pub struct Operator {
    /// Rudder.
    pub rudder: Channel,
    /// Aileron.
    pub aileron: Channel,
    /// Elevator.
    pub elevator: Channel,
    /// Ticks from the swerve trigger to the bank command.
    pub swerve_reaction_ticks: u64,
}

impl Operator {
    /// The operator of `h` at a tick of `dt_s`.
    pub fn new(h: &HumanConfig, dt_s: f64) -> Self {
        let ch = |w| Channel::new(ChannelParams::of(h, w, dt_s), dt_s);
        Operator {
            rudder: ch(Loop::Rudder),
            aileron: ch(Loop::Aileron),
            elevator: ch(Loop::Elevator),
            swerve_reaction_ticks: delay_ticks(h.swerve_reaction_s, dt_s) as u64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.001;

    fn channel(h: HumanConfig) -> Channel {
        Channel::new(ChannelParams::of(&h, Loop::Rudder, DT), DT)
    }

    #[test]
    fn the_default_operator_hands_every_command_through_unchanged() {
        let mut c = channel(HumanConfig::default());
        for k in 0..1000 {
            let u = (k as f64 * 0.37).sin() * 1e3;
            assert_eq!(c.shape(u).to_bits(), u.to_bits());
            assert_eq!(c.move_toward(u, 0.1).to_bits(), u.to_bits());
        }
    }

    #[test]
    fn a_lead_equal_to_the_lag_cancels_and_a_pure_lag_settles_at_the_command() {
        let mut c = channel(HumanConfig {
            rudder_lead_s: 0.5,
            rudder_lag_s: 0.5,
            ..HumanConfig::default()
        });
        for k in 0..100 {
            let u = (k as f64 * 0.1).cos();
            assert!((c.shape(u) - u).abs() < 1e-15);
        }
        // (T_L s + 1)/(T_I s + 1) to a unit step: T_L/T_I at once, 1 at the end.
        let mut c = channel(HumanConfig {
            rudder_lead_s: 1.0,
            rudder_lag_s: 0.25,
            ..HumanConfig::default()
        });
        c.shape(0.0);
        let first = c.shape(1.0);
        assert!((first - 4.0).abs() < 0.02, "{first}");
        let last = (0..10_000).map(|_| c.shape(1.0)).last().unwrap();
        assert!((last - 1.0).abs() < 1e-9, "{last}");
    }

    #[test]
    fn the_rate_limit_moves_the_surface_no_faster_than_its_rate_inside_the_stops() {
        let mut c = channel(HumanConfig {
            rudder_rate_limit_deg_per_s: 60.0,
            ..HumanConfig::default()
        });
        assert_eq!(c.move_toward(0.0, 0.5), 0.0);
        // A step to well past the stop: a ramp of 60 deg/s up to the stop, then held there.
        let trace: Vec<f64> = (0..1000).map(|_| c.move_toward(2.0, 0.5)).collect();
        let t_stop = 0.5f64.to_degrees() / 60.0;
        for (k, x) in trace.iter().enumerate() {
            let t = (k + 1) as f64 * DT;
            let ramp = (t * 60f64.to_radians()).min(0.5);
            assert!((x - ramp).abs() < 1e-12, "{k}: {x} vs {ramp}");
        }
        assert!(t_stop < 1.0 && trace[999] == 0.5);
    }
}
