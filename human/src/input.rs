//! The input model: keys held or tapped, gamepad axes, and the control positions they move,
//! on a clock the caller gives (seconds), so it is tested without a terminal or real time.
//!
//! A key drives its control at a limited rate while it is held and the control springs back
//! to centre (brakes: to released) once it is let go. Terminals report key releases only with
//! the kitty keyboard protocol ([`InputModel::set_release_events`]); without it a key counts
//! as held while its auto-repeat keeps arriving: the first press moves the control for
//! [`HoldTiming::tap_s`] (a tap is a small deflection) and holds it there until the
//! auto-repeat starts (within [`HoldTiming::first_hold_s`], a bit longer than the usual
//! auto-repeat delays of 250 to 660 ms); after a repeat the key stays held for
//! [`HoldTiming::repeat_hold_s`].
//!
//! The landing's levers are not sprung: the power levers (all engines together) and the
//! spoiler lever move one step per press or auto-repeat and stay; the reverse levers and the
//! spoilers' arming toggle and the autobrake selector cycles, on the press.

use plant::controls::{ControlLimits, Controls, MAX_ENGINES};

/// What a key (or gamepad button) asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Left pedal: positive rudder (trailing edge left), yawing the nose left.
    PedalLeft,
    /// Right pedal: negative rudder, yawing the nose right.
    PedalRight,
    /// Stick left: negative aileron, rolling left.
    RollLeft,
    /// Stick right: positive aileron, rolling right.
    RollRight,
    /// Stick forward: positive elevator, pitching the nose down.
    Push,
    /// Stick back: negative elevator, pitching the nose up.
    Pull,
    /// Both brakes.
    BrakeBoth,
    /// The left brake.
    BrakeLeft,
    /// The right brake.
    BrakeRight,
    /// Lock or free the tail wheel (on the press only).
    ToggleTailWheelLock,
    /// Every power lever one [`POWER_STEP`] up (per press or auto-repeat).
    PowerUp,
    /// Every power lever one [`POWER_STEP`] down, to idle.
    PowerDown,
    /// Every reverse lever up, or down (on the press only); the power levers go to idle
    /// first, as the reverse levers only lift from idle.
    ToggleReverse,
    /// The spoiler lever one [`SPOILER_STEP`] up (per press or auto-repeat).
    SpoilerUp,
    /// The spoiler lever one [`SPOILER_STEP`] down.
    SpoilerDown,
    /// Arm or disarm the ground spoilers (on the press only).
    ToggleSpoilersArmed,
    /// The autobrake selector to its next level, past the highest back to off (on the press
    /// only; see [`InputModel::set_autobrake_levels`]).
    CycleAutobrake,
}

/// Power-lever travel per press, of the full 0..1.
pub const POWER_STEP: f64 = 0.1;

/// Spoiler-lever travel per press, of the full 0..1.
pub const SPOILER_STEP: f64 = 0.25;

/// The held actions, in [`InputModel`]'s key table order.
const HELD: [Action; 9] = [
    Action::PedalLeft,
    Action::PedalRight,
    Action::RollLeft,
    Action::RollRight,
    Action::Push,
    Action::Pull,
    Action::BrakeBoth,
    Action::BrakeLeft,
    Action::BrakeRight,
];

/// What a key event says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyPhase {
    /// The key went down (without release events: also every auto-repeat).
    Press,
    /// An auto-repeat reported as such (kitty keyboard protocol).
    Repeat,
    /// The key came up (kitty keyboard protocol only).
    Release,
}

/// How long a key counts as held without a release event, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldTiming {
    /// A first press moves its control for this long, s.
    pub tap_s: f64,
    /// After a first press the control stays put this long waiting for the auto-repeat, s;
    /// longer than the terminal's auto-repeat delay.
    pub first_hold_s: f64,
    /// After an auto-repeat the key stays held this long, s; longer than the repeat interval.
    pub repeat_hold_s: f64,
}

impl Default for HoldTiming {
    /// A 50 ms tap; 700 ms for the first repeat (X11's default delay is 660 ms, most desktops
    /// use 250 to 500 ms); 150 ms between repeats (rates of 10 Hz and up).
    fn default() -> Self {
        HoldTiming {
            tap_s: 0.05,
            first_hold_s: 0.7,
            repeat_hold_s: 0.15,
        }
    }
}

/// Travel rates of the controls, in fractions of full deflection per second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    /// Rudder, aileron and elevator towards a held key's side, 1/s.
    pub surface_travel_per_s: f64,
    /// Rudder, aileron and elevator back to centre once released, 1/s.
    pub surface_spring_per_s: f64,
    /// Brakes on while held, 1/s.
    pub brake_apply_per_s: f64,
    /// Brakes off once released, 1/s.
    pub brake_release_per_s: f64,
}

impl Default for Rates {
    /// Full surface travel in 0.5 s (a 50 ms tap moves it 10 %), back to centre from full in
    /// a third of a second; full brake in 0.5 s, released in a quarter of a second.
    fn default() -> Self {
        Rates {
            surface_travel_per_s: 2.0,
            surface_spring_per_s: 3.0,
            brake_apply_per_s: 2.0,
            brake_release_per_s: 4.0,
        }
    }
}

/// Gamepad positions, each already normalised: sticks -1..1 (0 centred), triggers 0..1.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PadAxes {
    /// Pedals, -1 (full right pedal) .. 1 (full left pedal): the sign of the rudder.
    pub pedals: f64,
    /// Aileron, -1 (roll left) .. 1 (roll right).
    pub aileron: f64,
    /// Elevator, -1 (pull, nose up) .. 1 (push, nose down).
    pub elevator: f64,
    /// Left brake, 0..1.
    pub brake_left: f64,
    /// Right brake, 0..1.
    pub brake_right: f64,
}

impl PadAxes {
    /// The same with every value finite and inside its range (NaN counts as centred).
    pub fn sanitized(self) -> Self {
        let sym = |v: f64| {
            if v.is_finite() {
                v.clamp(-1.0, 1.0)
            } else {
                0.0
            }
        };
        let pos = |v: f64| {
            if v.is_finite() {
                v.clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        PadAxes {
            pedals: sym(self.pedals),
            aileron: sym(self.aileron),
            elevator: sym(self.elevator),
            brake_left: pos(self.brake_left),
            brake_right: pos(self.brake_right),
        }
    }
}

/// The state of one held key.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Hold {
    /// Up.
    Idle,
    /// Down until its release event (kitty keyboard protocol).
    Down,
    /// Pressed once at `at_s`, no auto-repeat yet.
    Tapped { at_s: f64 },
    /// Auto-repeating, the last event at `last_s`.
    Repeating { last_s: f64 },
}

/// What a key does to its control at a given time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Drive {
    /// Moves it.
    Move,
    /// Keeps it where it is (a tap waiting for the auto-repeat).
    Stay,
    /// Nothing: the control springs back.
    Free,
}

impl Hold {
    fn drive(self, t_s: f64, h: &HoldTiming) -> Drive {
        match self {
            Hold::Idle => Drive::Free,
            Hold::Down => Drive::Move,
            Hold::Tapped { at_s } if t_s < at_s + h.tap_s => Drive::Move,
            Hold::Tapped { at_s } if t_s < at_s + h.first_hold_s => Drive::Stay,
            Hold::Repeating { last_s } if t_s < last_s + h.repeat_hold_s => Drive::Move,
            _ => Drive::Free,
        }
    }

    /// The first time after `t_s` at which the key's drive changes by itself, if any.
    fn next_change_s(self, t_s: f64, h: &HoldTiming) -> Option<f64> {
        let candidates = match self {
            Hold::Tapped { at_s } => [at_s + h.tap_s, at_s + h.first_hold_s],
            Hold::Repeating { last_s } => [last_s + h.repeat_hold_s; 2],
            Hold::Idle | Hold::Down => return None,
        };
        candidates.into_iter().find(|c| *c > t_s)
    }

    /// The key after time `t_s`: a timed-out hold is up.
    fn expire(self, t_s: f64, h: &HoldTiming) -> Hold {
        match self.drive(t_s, h) {
            Drive::Free => Hold::Idle,
            _ => self,
        }
    }
}

/// The control positions of the keyboard, normalised: surfaces -1..1, brakes 0..1.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KeyPositions {
    /// Pedals, positive = left pedal = positive rudder.
    pub pedals: f64,
    /// Aileron, positive rolls right.
    pub aileron: f64,
    /// Elevator, positive pushes (nose down).
    pub elevator: f64,
    /// Left brake.
    pub brake_left: f64,
    /// Right brake.
    pub brake_right: f64,
}

/// Longest stretch integrated at once, s (a stalled caller does not loop for ever).
const MAX_GAP_S: f64 = 10.0;

/// Keys and gamepad in, control positions out.
#[derive(Debug, Clone)]
pub struct InputModel {
    timing: HoldTiming,
    rates: Rates,
    release_events: bool,
    keys: [Hold; HELD.len()],
    keyboard: KeyPositions,
    pad: PadAxes,
    tail_wheel_locked: bool,
    levers: Levers,
    autobrake_levels: u32,
    now_s: Option<f64>,
}

/// The landing's levers, where the keys left them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Levers {
    /// Every engine's power lever, 0 (idle) to 1 (maximum).
    pub throttle: f64,
    /// Every engine's reverse lever up.
    pub reverse: bool,
    /// The spoiler lever, 0 (down) to 1 (up).
    pub spoiler: f64,
    /// The ground spoilers armed.
    pub spoilers_armed: bool,
    /// The autobrake selector, 0 off.
    pub autobrake: u32,
}

impl Default for InputModel {
    fn default() -> Self {
        Self::new(HoldTiming::default(), Rates::default())
    }
}

impl InputModel {
    /// Every control centred (brakes off, tail wheel free, power at idle, reverse and spoiler
    /// levers down, spoilers unarmed, autobrake off), with these timings and rates.
    pub fn new(timing: HoldTiming, rates: Rates) -> Self {
        InputModel {
            timing,
            rates,
            release_events: false,
            keys: [Hold::Idle; HELD.len()],
            keyboard: KeyPositions::default(),
            pad: PadAxes::default(),
            tail_wheel_locked: false,
            levers: Levers::default(),
            autobrake_levels: 0,
            now_s: None,
        }
    }

    /// Whether the terminal reports key releases (kitty keyboard protocol): then a pressed
    /// key is held until its release, whatever the time.
    pub fn set_release_events(&mut self, on: bool) {
        self.release_events = on;
    }

    /// True if key releases are reported.
    pub fn release_events(&self) -> bool {
        self.release_events
    }

    /// The number of autobrake levels the selector cycles through (the aircraft's
    /// [`ControlLimits::autobrake_levels`]; 0, the default, keeps it off).
    pub fn set_autobrake_levels(&mut self, levels: u32) {
        self.autobrake_levels = levels;
        self.levers.autobrake = self.levers.autobrake.min(levels);
    }

    /// A key event at `now_s` (the model is first advanced to it).
    pub fn key(&mut self, action: Action, phase: KeyPhase, now_s: f64) {
        self.advance(now_s);
        let t = self.now_s.unwrap_or(now_s);
        let press = phase == KeyPhase::Press;
        let stepped = phase != KeyPhase::Release;
        let l = &mut self.levers;
        let step = |v: f64, by: f64| ((v + by).clamp(0.0, 1.0) * 1e9).round() / 1e9;
        match action {
            Action::ToggleTailWheelLock if press => {
                self.tail_wheel_locked = !self.tail_wheel_locked
            }
            Action::PowerUp if stepped => l.throttle = step(l.throttle, POWER_STEP),
            Action::PowerDown if stepped => l.throttle = step(l.throttle, -POWER_STEP),
            Action::SpoilerUp if stepped => l.spoiler = step(l.spoiler, SPOILER_STEP),
            Action::SpoilerDown if stepped => l.spoiler = step(l.spoiler, -SPOILER_STEP),
            Action::ToggleReverse if press => {
                l.throttle = 0.0;
                l.reverse = !l.reverse;
            }
            Action::ToggleSpoilersArmed if press => l.spoilers_armed = !l.spoilers_armed,
            Action::CycleAutobrake if press => {
                l.autobrake = if l.autobrake >= self.autobrake_levels {
                    0
                } else {
                    l.autobrake + 1
                };
            }
            _ => {}
        }
        if !HELD.contains(&action) {
            return;
        }
        let Some(k) = HELD.iter().position(|a| *a == action) else {
            return;
        };
        let old = self.keys[k].expire(t, &self.timing);
        self.keys[k] = match (phase, self.release_events) {
            (KeyPhase::Release, _) => Hold::Idle,
            (_, true) => Hold::Down,
            (KeyPhase::Repeat, false) => Hold::Repeating { last_s: t },
            (KeyPhase::Press, false) => match old {
                Hold::Idle | Hold::Down => Hold::Tapped { at_s: t },
                Hold::Tapped { .. } | Hold::Repeating { .. } => Hold::Repeating { last_s: t },
            },
        };
    }

    /// Sets the gamepad's positions (out-of-range or NaN values are clamped or centred).
    pub fn set_pad(&mut self, pad: PadAxes) {
        self.pad = pad.sanitized();
    }

    /// Moves the controls to time `now_s`; a time before the last one is ignored.
    pub fn advance(&mut self, now_s: f64) {
        if !now_s.is_finite() {
            return;
        }
        let Some(mut t) = self.now_s else {
            self.now_s = Some(now_s);
            return;
        };
        if now_s <= t {
            return;
        }
        // A stall longer than MAX_GAP_S (a suspended process) integrates only its end.
        t = t.max(now_s - MAX_GAP_S);
        // Between two key timeouts every key does one thing, and the motion is linear up to a
        // stop: one step per stretch is exact.
        while t < now_s {
            let end = self
                .keys
                .iter()
                .filter_map(|k| k.next_change_s(t, &self.timing))
                .fold(now_s, f64::min);
            self.step(t, end - t);
            t = end;
        }
        for k in &mut self.keys {
            *k = k.expire(now_s, &self.timing);
        }
        self.now_s = Some(now_s);
    }

    /// A stretch of `dt_s` from `t_s` in which every key does what it does at `t_s`.
    fn step(&mut self, t_s: f64, dt_s: f64) {
        let drive = |a: Action| {
            let k = HELD.iter().position(|h| *h == a).unwrap_or(0);
            self.keys[k].drive(t_s, &self.timing)
        };
        let r = self.rates;
        let surface = |p: f64, plus: Drive, minus: Drive| {
            let dir = f64::from(u8::from(plus == Drive::Move))
                - f64::from(u8::from(minus == Drive::Move));
            if dir != 0.0 {
                (p + dir * r.surface_travel_per_s * dt_s).clamp(-1.0, 1.0)
            } else if plus == Drive::Stay || minus == Drive::Stay {
                p
            } else {
                towards_zero(p, r.surface_spring_per_s * dt_s)
            }
        };
        let brake = |b: f64, on: [Drive; 2]| {
            if on.contains(&Drive::Move) {
                (b + r.brake_apply_per_s * dt_s).min(1.0)
            } else if on.contains(&Drive::Stay) {
                b
            } else {
                towards_zero(b, r.brake_release_per_s * dt_s)
            }
        };
        let kp = &mut self.keyboard;
        let both = drive(Action::BrakeBoth);
        let (pl, pr) = (drive(Action::PedalLeft), drive(Action::PedalRight));
        let (rr, rl) = (drive(Action::RollRight), drive(Action::RollLeft));
        let (push, pull) = (drive(Action::Push), drive(Action::Pull));
        let (bl, br) = (drive(Action::BrakeLeft), drive(Action::BrakeRight));
        kp.pedals = surface(kp.pedals, pl, pr);
        kp.aileron = surface(kp.aileron, rr, rl);
        kp.elevator = surface(kp.elevator, push, pull);
        kp.brake_left = brake(kp.brake_left, [both, bl]);
        kp.brake_right = brake(kp.brake_right, [both, br]);
    }

    /// The keyboard's positions alone.
    pub fn keyboard(&self) -> KeyPositions {
        self.keyboard
    }

    /// The gamepad's positions alone.
    pub fn pad(&self) -> PadAxes {
        self.pad
    }

    /// Whether the tail wheel lock is asked for.
    pub fn tail_wheel_locked(&self) -> bool {
        self.tail_wheel_locked
    }

    /// The landing's levers.
    pub fn levers(&self) -> Levers {
        self.levers
    }

    /// Keyboard and gamepad together, normalised: surfaces add (then -1..1), each brake is the
    /// larger of the two.
    pub fn positions(&self) -> KeyPositions {
        let (k, p) = (self.keyboard, self.pad);
        KeyPositions {
            pedals: (k.pedals + p.pedals).clamp(-1.0, 1.0),
            aileron: (k.aileron + p.aileron).clamp(-1.0, 1.0),
            elevator: (k.elevator + p.elevator).clamp(-1.0, 1.0),
            brake_left: k.brake_left.max(p.brake_left).clamp(0.0, 1.0),
            brake_right: k.brake_right.max(p.brake_right).clamp(0.0, 1.0),
        }
    }

    /// The controls in the aircraft's units: each position times its limit, through
    /// [`ControlLimits::clamp`]; no tiller (the pedals steer a steerable wheel through the
    /// aircraft's interconnect); the levers as they stand, the same for every engine.
    pub fn controls(&self, limits: &ControlLimits) -> Controls {
        let p = self.positions();
        let l = self.levers;
        let levers = Controls {
            tail_wheel_locked: self.tail_wheel_locked,
            throttle: [l.throttle; MAX_ENGINES],
            reverse: [l.reverse; MAX_ENGINES],
            spoiler: l.spoiler,
            spoilers_armed: l.spoilers_armed,
            autobrake: l.autobrake,
            ..Controls::default()
        };
        let c = Controls {
            rudder_rad: p.pedals * limits.rudder_max_rad.abs(),
            aileron_rad: p.aileron * limits.aileron_max_rad.abs(),
            elevator_rad: p.elevator * limits.elevator_max_rad.abs(),
            nose_steer_rad: 0.0,
            brake_left: p.brake_left,
            brake_right: p.brake_right,
            // No key or axis for JSBSim's center brake (the jsbsim law's alone): released.
            brake_center: 0.0,
            ..levers
        };
        let c = if c.first_non_finite().is_some() {
            levers
        } else {
            c
        };
        limits.clamp(&c).0
    }
}

/// `v` moved towards 0 by at most `by` (never past it).
fn towards_zero(v: f64, by: f64) -> f64 {
    if v > 0.0 {
        (v - by).max(0.0)
    } else {
        (v + by).min(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: ControlLimits = ControlLimits {
        rudder_max_rad: 0.5,
        aileron_max_rad: 0.3,
        elevator_max_rad: 0.4,
        nose_steer_max_rad: 0.0,
        autobrake_levels: 0,
    };

    /// Presses `a` every `every_s` from `from_s` to `to_s` (auto-repeat) and advances to `to_s`;
    /// returns the time of the last press.
    fn repeat(m: &mut InputModel, a: Action, from_s: f64, to_s: f64, every_s: f64) -> f64 {
        let (mut t, mut last) = (from_s, from_s);
        while t < to_s {
            m.key(a, KeyPhase::Press, t);
            last = t;
            t += every_s;
        }
        m.advance(to_s);
        last
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn a_tap_is_a_small_deflection_held_until_the_repeat_delay_then_it_springs_back() {
        let mut m = InputModel::default();
        m.advance(0.0);
        m.key(Action::PedalLeft, KeyPhase::Press, 0.0);
        m.advance(0.3);
        // 50 ms at 2 per s.
        assert!(close(m.keyboard().pedals, 0.1), "{:?}", m.keyboard());
        m.advance(0.69);
        assert!(
            close(m.keyboard().pedals, 0.1),
            "it waits for the auto-repeat"
        );
        m.advance(0.75);
        assert!(
            m.keyboard().pedals < 0.1,
            "sprung back after the first-hold timeout"
        );
        m.advance(1.0);
        assert_eq!(m.keyboard().pedals, 0.0);
        // Left pedal is positive rudder, within the limit.
        m.key(Action::PedalLeft, KeyPhase::Press, 2.0);
        m.advance(2.1);
        assert!(close(m.controls(&LIMITS).rudder_rad, 0.1 * 0.5));
        m.key(Action::PedalRight, KeyPhase::Press, 3.0);
        m.advance(3.05);
        assert!(
            m.controls(&LIMITS).rudder_rad < 0.0,
            "right pedal is negative rudder"
        );
    }

    #[test]
    fn a_held_key_travels_at_the_rate_limit_to_the_stop_and_springs_back_after_release() {
        let mut m = InputModel::default();
        m.advance(0.0);
        // Auto-repeat after a 500 ms delay, then every 33 ms.
        m.key(Action::PedalRight, KeyPhase::Press, 0.0);
        repeat(&mut m, Action::PedalRight, 0.5, 0.6, 0.033);
        // 50 ms of tap, then travel from the first repeat at 0.5 s: about 0.1 + 0.2.
        let p = m.keyboard().pedals;
        assert!((-0.31..=-0.29).contains(&p), "{p}");
        let last = repeat(&mut m, Action::PedalRight, 0.6, 2.0, 0.033);
        assert_eq!(m.keyboard().pedals, -1.0, "clamped at full deflection");
        assert!(
            close(m.controls(&LIMITS).rudder_rad, -0.5),
            "the aircraft's limit"
        );
        // Released: the hold runs out 150 ms after the last repeat, then 3 per s back.
        m.advance(last + 0.14);
        assert_eq!(m.keyboard().pedals, -1.0);
        m.advance(last + 0.15 + 0.1);
        assert!(
            (m.keyboard().pedals + 0.7).abs() < 1e-9,
            "{:?}",
            m.keyboard()
        );
        m.advance(last + 1.0);
        assert_eq!(m.keyboard().pedals, 0.0, "centred, not overshot");
    }

    #[test]
    fn with_release_events_a_key_is_held_until_released_whatever_the_time() {
        let mut m = InputModel::default();
        m.set_release_events(true);
        m.advance(0.0);
        m.key(Action::Push, KeyPhase::Press, 0.0);
        m.advance(0.25);
        assert!(close(m.keyboard().elevator, 0.5));
        m.key(Action::Push, KeyPhase::Release, 0.25);
        m.advance(0.35);
        assert!(close(m.keyboard().elevator, 0.2));
        m.advance(1.0);
        assert_eq!(m.keyboard().elevator, 0.0);
        // A tap: press and release 20 ms apart.
        m.key(Action::Pull, KeyPhase::Press, 2.0);
        m.key(Action::Pull, KeyPhase::Release, 2.02);
        assert!(close(m.keyboard().elevator, -0.04));
        assert!(m.controls(&LIMITS).elevator_rad < 0.0, "pull is nose up");
    }

    #[test]
    fn brakes_apply_while_held_and_release_and_the_lock_toggles_on_press_only() {
        let mut m = InputModel::default();
        m.set_release_events(true);
        m.advance(0.0);
        m.key(Action::BrakeLeft, KeyPhase::Press, 0.0);
        m.advance(0.25);
        let k = m.keyboard();
        assert!(close(k.brake_left, 0.5) && k.brake_right == 0.0, "{k:?}");
        m.key(Action::BrakeBoth, KeyPhase::Press, 0.25);
        m.advance(1.0);
        let c = m.controls(&LIMITS);
        assert_eq!((c.brake_left, c.brake_right), (1.0, 1.0));
        m.key(Action::BrakeBoth, KeyPhase::Release, 1.0);
        m.key(Action::BrakeLeft, KeyPhase::Release, 1.0);
        m.advance(1.1);
        assert!(close(m.keyboard().brake_left, 0.6));
        m.advance(2.0);
        assert_eq!(m.keyboard().brake_right, 0.0);
        assert!(!m.tail_wheel_locked());
        m.key(Action::ToggleTailWheelLock, KeyPhase::Press, 2.0);
        m.key(Action::ToggleTailWheelLock, KeyPhase::Repeat, 2.1);
        m.key(Action::ToggleTailWheelLock, KeyPhase::Release, 2.2);
        assert!(m.tail_wheel_locked() && m.controls(&LIMITS).tail_wheel_locked);
        m.key(Action::ToggleTailWheelLock, KeyPhase::Press, 3.0);
        assert!(!m.tail_wheel_locked());
    }

    #[test]
    fn opposite_keys_cancel_and_time_never_runs_backwards() {
        let mut m = InputModel::default();
        m.set_release_events(true);
        m.advance(0.0);
        m.key(Action::RollLeft, KeyPhase::Press, 0.0);
        m.key(Action::RollRight, KeyPhase::Press, 0.0);
        m.advance(1.0);
        assert_eq!(m.keyboard().aileron, 0.0);
        m.key(Action::RollLeft, KeyPhase::Release, 1.0);
        m.advance(1.1);
        assert!(close(m.keyboard().aileron, 0.2));
        m.advance(0.5);
        m.advance(f64::NAN);
        assert!(
            close(m.keyboard().aileron, 0.2),
            "earlier and NaN times change nothing"
        );
    }

    #[test]
    fn the_gamepad_adds_to_the_keys_within_the_limits_and_bad_values_are_centred() {
        let mut m = InputModel::default();
        m.set_release_events(true);
        m.advance(0.0);
        m.key(Action::PedalLeft, KeyPhase::Press, 0.0);
        m.advance(0.25);
        m.set_pad(PadAxes {
            pedals: 0.8,
            aileron: f64::NAN,
            elevator: -7.0,
            brake_left: 0.3,
            brake_right: f64::INFINITY,
        });
        let c = m.controls(&LIMITS);
        assert!(close(c.rudder_rad, 0.5), "0.5 + 0.8 clamped to full: {c:?}");
        assert_eq!(c.aileron_rad, 0.0);
        assert!(close(c.elevator_rad, -0.4));
        assert!(close(c.brake_left, 0.3));
        assert_eq!(c.brake_right, 0.0, "an infinite trigger counts as released");
        assert_eq!(c.nose_steer_rad, 0.0);
    }

    #[test]
    fn the_power_and_spoiler_levers_step_per_press_and_stay_where_they_are_left() {
        let mut m = InputModel::default();
        m.advance(0.0);
        // Three presses and an auto-repeat: four steps of a tenth, kept long after.
        for (i, phase) in [
            KeyPhase::Press,
            KeyPhase::Press,
            KeyPhase::Repeat,
            KeyPhase::Press,
        ]
        .into_iter()
        .enumerate()
        {
            m.key(Action::PowerUp, phase, 0.1 * i as f64);
        }
        m.key(Action::PowerUp, KeyPhase::Release, 0.5);
        m.advance(30.0);
        let c = m.controls(&LIMITS);
        assert_eq!(
            c.throttle, [0.4; MAX_ENGINES],
            "every engine's lever together"
        );
        m.key(Action::PowerDown, KeyPhase::Press, 31.0);
        assert_eq!(m.controls(&LIMITS).throttle[3], 0.3);
        // Never past the stops.
        for k in 0..20 {
            m.key(Action::PowerUp, KeyPhase::Press, 32.0 + f64::from(k));
        }
        assert_eq!(m.levers().throttle, 1.0);
        for k in 0..20 {
            m.key(Action::PowerDown, KeyPhase::Press, 60.0 + f64::from(k));
        }
        assert_eq!(m.levers().throttle, 0.0);
        // The spoiler lever in quarters, from down to up and back.
        let mut seen = vec![m.controls(&LIMITS).spoiler];
        for k in 0..5 {
            m.key(Action::SpoilerUp, KeyPhase::Press, 100.0 + f64::from(k));
            seen.push(m.controls(&LIMITS).spoiler);
        }
        assert_eq!(seen, [0.0, 0.25, 0.5, 0.75, 1.0, 1.0]);
        m.key(Action::SpoilerDown, KeyPhase::Press, 110.0);
        assert_eq!(m.controls(&LIMITS).spoiler, 0.75);
        // None of this touched the sprung controls.
        let c = m.controls(&LIMITS);
        assert_eq!(
            (c.rudder_rad, c.brake_left, c.elevator_rad),
            (0.0, 0.0, 0.0)
        );
    }

    #[test]
    fn reverse_and_arming_toggle_on_the_press_and_the_autobrake_cycles_through_its_levels() {
        let mut m = InputModel::default();
        m.set_release_events(true);
        m.advance(0.0);
        m.key(Action::PowerUp, KeyPhase::Press, 0.0);
        m.key(Action::PowerUp, KeyPhase::Press, 0.1);
        // Reverse up: the power levers to idle first; a repeat or release changes nothing.
        m.key(Action::ToggleReverse, KeyPhase::Press, 1.0);
        m.key(Action::ToggleReverse, KeyPhase::Repeat, 1.1);
        m.key(Action::ToggleReverse, KeyPhase::Release, 1.2);
        let c = m.controls(&LIMITS);
        assert_eq!((c.reverse, c.throttle[0]), ([true; MAX_ENGINES], 0.0));
        // Reverse power with the lever up, then the levers down again at idle.
        m.key(Action::PowerUp, KeyPhase::Press, 2.0);
        assert_eq!(m.controls(&LIMITS).throttle[0], 0.1);
        m.key(Action::ToggleReverse, KeyPhase::Press, 3.0);
        let c = m.controls(&LIMITS);
        assert_eq!((c.reverse, c.throttle[0]), ([false; MAX_ENGINES], 0.0));
        m.key(Action::ToggleSpoilersArmed, KeyPhase::Press, 4.0);
        m.key(Action::ToggleSpoilersArmed, KeyPhase::Release, 4.1);
        assert!(m.controls(&LIMITS).spoilers_armed);
        m.key(Action::ToggleSpoilersArmed, KeyPhase::Press, 5.0);
        assert!(!m.controls(&LIMITS).spoilers_armed);
        // No autobrake on the aircraft: the selector stays off.
        m.key(Action::CycleAutobrake, KeyPhase::Press, 6.0);
        assert_eq!(m.controls(&LIMITS).autobrake, 0);
        // Three levels: 1, 2, 3, then off again; a repeat does not move it.
        let three = ControlLimits {
            autobrake_levels: 3,
            ..LIMITS
        };
        m.set_autobrake_levels(3);
        let mut seen = Vec::new();
        for k in 0..5 {
            m.key(Action::CycleAutobrake, KeyPhase::Press, 7.0 + f64::from(k));
            m.key(Action::CycleAutobrake, KeyPhase::Repeat, 7.5 + f64::from(k));
            seen.push(m.controls(&three).autobrake);
        }
        assert_eq!(seen, [1, 2, 3, 0, 1]);
        // Fewer levels later: the selector within them.
        m.key(Action::CycleAutobrake, KeyPhase::Press, 20.0);
        m.set_autobrake_levels(1);
        assert_eq!(m.levers().autobrake, 1);
    }
}
