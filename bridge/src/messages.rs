//! Message types exchanged over iceoryx2 shared memory.
//!
//! Every type is `#[repr(C)]`, 8-byte aligned, built from `f64`/`u64`/`u32` and fixed-size
//! arrays only, and carries a versioned iceoryx2 type name (its `TYPE_NAME`; with the `ipc`
//! feature the same string is its `ZeroCopySend` type name, a test checks that they agree). Angles are radians, distances
//! feet, velocities ft/s, rates rad/s. Byte layouts are documented in `docs/wire.md`;
//! [`crate::contract`] describes them as data and checks the document against them.

use core::mem::{align_of, size_of};

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

/// Maximum number of wheels (gear contact points) carried in [`PlantState::wheels`].
pub const MAX_WHEELS: usize = 20;

/// Maximum number of engines carried in [`PlantState::engines`] (and power and reverse levers
/// in [`PilotCommand`]); the plant's `plant::controls::MAX_ENGINES`.
pub const MAX_ENGINES: usize = 4;

/// Tick value meaning "none yet" in [`PlantState::command_tick`] and [`PlantState::wind_tick`].
pub const NO_TICK: u64 = u64::MAX;

/// Bit flags of [`PlantState::flags`].
pub mod state_flags {
    /// The aircraft has left the runway surface.
    pub const OFF_RUNWAY: u32 = 1 << 0;
    /// No fresh command was available and the plant applied its fallback controls this tick.
    pub const FALLBACK_ACTIVE: u32 = 1 << 1;
    /// The applied rudder was clamped to its deflection limit this tick.
    pub const RUDDER_SATURATED: u32 = 1 << 2;
    /// The run is over: the plant publishes no further state after this sample.
    pub const FINISHED: u32 = 1 << 3;
    /// A lockable tail (castering) wheel is locked straight this tick: the applied command
    /// asks for the lock and the aircraft has such a wheel.
    pub const TAIL_WHEEL_LOCKED: u32 = 1 << 4;
    /// The autobrake is engaged this tick: it sends its brake pedal
    /// ([`PlantState::autobrake_pedal`]).
    pub const AUTOBRAKE_ENGAGED: u32 = 1 << 5;
    /// The autobrake has been disarmed (by the pilot's pedals or a power lever) for the rest
    /// of the run.
    pub const AUTOBRAKE_DISARMED: u32 = 1 << 6;
    /// Every main-gear unit carried load at the start of the step that led to this tick.
    pub const MAINS_ON_GROUND: u32 = 1 << 7;
    /// The main wheels have touched down: set from the first main-wheel contact on (from
    /// tick 0 for a run that starts on its wheels).
    pub const TOUCHED_DOWN: u32 = 1 << 8;
    /// Union of every defined flag; other bits are reserved and zero.
    pub const ALL: u32 = OFF_RUNWAY
        | FALLBACK_ACTIVE
        | RUDDER_SATURATED
        | FINISHED
        | TAIL_WHEEL_LOCKED
        | AUTOBRAKE_ENGAGED
        | AUTOBRAKE_DISARMED
        | MAINS_ON_GROUND
        | TOUCHED_DOWN;
}

/// Forces, angles, spin and brake torque of one wheel in the plant's state sample.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("rollout::WheelState::v2")
)]
pub struct WheelState {
    /// Vertical (normal) tire force, positive pushing the aircraft up, lbf.
    pub fz_lbf: f64,
    /// Lateral tire force along the wheel axle, positive to the right, lbf.
    pub fy_lbf: f64,
    /// Longitudinal tire force along the wheel heading, positive forward, lbf.
    pub fx_lbf: f64,
    /// Tire slip angle, rad.
    pub slip_rad: f64,
    /// Steering (nose wheel) or castering angle of the wheel relative to the body x axis, rad.
    pub steer_rad: f64,
    /// Wheel angular speed, rad/s, positive rolling forward (0 for a tire law without a spin
    /// state).
    pub omega_radps: f64,
    /// Longitudinal slip ratio: forward speed less the tire's peripheral speed, over the
    /// forward speed; positive braking, 1 locked (0 without a spin state).
    pub slip_ratio: f64,
    /// Brake torque applied to the wheel, lbf ft (0 unbraked or without a spin state).
    pub brake_torque_lbf_ft: f64,
}

/// Thrust, spool, reverser and failure of one engine in the plant's state sample.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("rollout::EngineState::v1")
)]
pub struct EngineState {
    /// Net thrust along the engine's thrust line at this tick, lbf, positive forward
    /// (negative in reverse).
    pub thrust_lbf: f64,
    /// Spool (power fraction), 0 (idle) to 1 (maximum).
    pub spool: f64,
    /// Reverser position, 0 (stowed) to 1 (deployed).
    pub reverser_pos: f64,
    /// 1 if the engine has failed (no thrust, spooling down), else 0.
    pub failed: u32,
    /// 1 if the engine's reverser does not deploy (a failure), else 0.
    pub reverser_inop: u32,
}

/// Plant state at tick `tick`, i.e. at simulated time `tick * dt`. Published once per tick.
///
/// Runway frame: x along the centerline, y to the right, z down, all in ft.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("rollout::PlantState::v5")
)]
pub struct PlantState {
    /// Plant tick `k`; this sample is the state at time `k * dt`.
    pub tick: u64,
    /// Simulated time `k * dt`, s.
    pub time_s: f64,
    /// Runway-frame position along the centerline, ft.
    pub x_ft: f64,
    /// Runway-frame position to the right of the centerline, ft.
    pub y_ft: f64,
    /// Runway-frame position down (negative above the runway), ft.
    pub z_ft: f64,
    /// Body-axis forward velocity, ft/s.
    pub u_fps: f64,
    /// Body-axis rightward velocity, ft/s.
    pub v_fps: f64,
    /// Body-axis downward velocity, ft/s.
    pub w_fps: f64,
    /// Body roll rate, rad/s.
    pub p_rps: f64,
    /// Body pitch rate, rad/s.
    pub q_rps: f64,
    /// Body yaw rate, rad/s.
    pub r_rps: f64,
    /// Scalar part of the body-to-runway attitude quaternion.
    pub quat_w: f64,
    /// x part of the body-to-runway attitude quaternion.
    pub quat_x: f64,
    /// y part of the body-to-runway attitude quaternion.
    pub quat_y: f64,
    /// z part of the body-to-runway attitude quaternion.
    pub quat_z: f64,
    /// Bank (roll) Euler angle, rad.
    pub bank_rad: f64,
    /// Pitch Euler angle, rad.
    pub pitch_rad: f64,
    /// Heading relative to the runway centerline, unwrapped (continuous, not limited to ±π), rad.
    pub heading_rad: f64,
    /// Horizontal speed over the runway, ft/s.
    pub ground_speed_fps: f64,
    /// True airspeed, ft/s.
    pub airspeed_fps: f64,
    /// Sideslip over the ground, rad: the angle from the body heading to the horizontal direction
    /// of motion over the runway (`Plant::ground_sideslip_rad`; the aerodynamic sideslip follows
    /// from the body velocity, attitude and wind).
    pub sideslip_rad: f64,
    /// Rudder deflection actually applied this tick, rad.
    pub rudder_rad: f64,
    /// Aileron deflection actually applied this tick, rad.
    pub aileron_rad: f64,
    /// Elevator deflection actually applied this tick, rad.
    pub elevator_rad: f64,
    /// Nose-wheel tiller command actually applied this tick, rad, positive right.
    pub nose_steer_rad: f64,
    /// Angle of the steerable wheel to the body this tick, rad, positive right: tiller plus
    /// rudder-pedal interconnect within the wheel's limit (0 without a steerable wheel).
    pub nose_wheel_steer_rad: f64,
    /// Left brake actually applied this tick (wheels left of the centerline), 0 to 1.
    pub brake_left: f64,
    /// Right brake actually applied this tick (wheels right of the centerline), 0 to 1.
    pub brake_right: f64,
    /// Center brake (JSBSim's `fcs/center-brake-cmd-norm`) actually applied this tick, 0 to 1.
    pub brake_center: f64,
    /// Each engine's power lever actually applied this tick, 0 (idle) to 1 (maximum), in the
    /// aircraft file's engine order; entries at and after `engine_count` are as commanded but
    /// act on nothing.
    pub throttle: [f64; MAX_ENGINES],
    /// Spoiler (speed-brake) lever actually applied this tick, 0 (down) to 1 (up).
    pub spoiler: f64,
    /// Ground spoilers' deployment this tick, 0 (retracted) to 1 (0 without spoilers).
    pub spoiler_pos: f64,
    /// Brake pedal the autobrake sends this tick, 0 to 1 (0 when not engaged).
    pub autobrake_pedal: f64,
    /// Runway-frame wind applied this tick, x component, ft/s.
    pub wind_x_fps: f64,
    /// Runway-frame wind applied this tick, y component, ft/s.
    pub wind_y_fps: f64,
    /// Runway-frame wind applied this tick, z component, ft/s.
    pub wind_z_fps: f64,
    /// The tick of the state that the command whose controls this state reports answered
    /// (those controls acted on the step from `tick - 1` to `tick`: `tick - 1` in lockstep, at
    /// most `tick - 2` in real time), or [`NO_TICK`] if none yet. The CSV row of this tick
    /// carries the same value (`docs/wire.md`, *What `command_tick` means*).
    pub command_tick: u64,
    /// The same for the wind sample whose wind this state reports, or [`NO_TICK`] if none yet.
    pub wind_tick: u64,
    /// Bit set of [`state_flags`].
    pub flags: u32,
    /// Number of valid entries at the front of `wheels` (at most [`MAX_WHEELS`]).
    pub wheel_count: u32,
    /// The reverse levers actually applied this tick: bit `i` set when engine `i`'s lever is
    /// up (asking for reverse); bits at and after [`MAX_ENGINES`] are zero.
    pub reverse_bits: u32,
    /// The spoiler arming actually applied this tick: 1 armed, 0 not.
    pub spoilers_armed: u32,
    /// The autobrake selector actually applied this tick: 0 off, `n` the aircraft's `n`th
    /// level (clamped to its highest).
    pub autobrake: u32,
    /// Number of valid entries at the front of `engines` (at most [`MAX_ENGINES`]).
    pub engine_count: u32,
    /// Per-wheel forces, angles, spin and brake torque; entries at and after `wheel_count` are
    /// zero.
    pub wheels: [WheelState; MAX_WHEELS],
    /// Per-engine thrust, spool, reverser and failure; entries at and after `engine_count`
    /// are zero.
    pub engines: [EngineState; MAX_ENGINES],
    /// Count of commands refused so far because a control was not finite or a flag field
    /// (`reverse`, `tail_wheel_locked`, `spoilers_armed`) was neither 0 nor 1.
    pub rejected_commands: u64,
    /// `CLOCK_MONOTONIC` time of publication, ns (0 in the in-process batch mode).
    pub publish_ns: u64,
}

impl Default for PlantState {
    /// All zero except identity attitude and [`NO_TICK`] echoes.
    fn default() -> Self {
        Self {
            tick: 0,
            time_s: 0.0,
            x_ft: 0.0,
            y_ft: 0.0,
            z_ft: 0.0,
            u_fps: 0.0,
            v_fps: 0.0,
            w_fps: 0.0,
            p_rps: 0.0,
            q_rps: 0.0,
            r_rps: 0.0,
            quat_w: 1.0,
            quat_x: 0.0,
            quat_y: 0.0,
            quat_z: 0.0,
            bank_rad: 0.0,
            pitch_rad: 0.0,
            heading_rad: 0.0,
            ground_speed_fps: 0.0,
            airspeed_fps: 0.0,
            sideslip_rad: 0.0,
            rudder_rad: 0.0,
            aileron_rad: 0.0,
            elevator_rad: 0.0,
            nose_steer_rad: 0.0,
            nose_wheel_steer_rad: 0.0,
            brake_left: 0.0,
            brake_right: 0.0,
            brake_center: 0.0,
            throttle: [0.0; MAX_ENGINES],
            spoiler: 0.0,
            spoiler_pos: 0.0,
            autobrake_pedal: 0.0,
            wind_x_fps: 0.0,
            wind_y_fps: 0.0,
            wind_z_fps: 0.0,
            command_tick: NO_TICK,
            wind_tick: NO_TICK,
            flags: 0,
            wheel_count: 0,
            reverse_bits: 0,
            spoilers_armed: 0,
            autobrake: 0,
            engine_count: 0,
            wheels: [WheelState::default(); MAX_WHEELS],
            engines: [EngineState::default(); MAX_ENGINES],
            rejected_commands: 0,
            publish_ns: 0,
        }
    }
}

impl PlantState {
    /// The valid wheels, `wheels[..wheel_count]` (clamped to [`MAX_WHEELS`]).
    pub fn active_wheels(&self) -> &[WheelState] {
        &self.wheels[..(self.wheel_count as usize).min(MAX_WHEELS)]
    }

    /// The valid engines, `engines[..engine_count]` (clamped to [`MAX_ENGINES`]).
    pub fn active_engines(&self) -> &[EngineState] {
        &self.engines[..(self.engine_count as usize).min(MAX_ENGINES)]
    }

    /// Whether engine `i`'s reverse lever is up in the applied controls (bit `i` of
    /// `reverse_bits`; false for `i` at or past [`MAX_ENGINES`]).
    pub fn reverse_lever_up(&self, i: usize) -> bool {
        i < MAX_ENGINES && self.reverse_bits >> i & 1 == 1
    }

    /// True if every bit of `flag` (see [`state_flags`]) is set.
    pub fn has_flag(&self, flag: u32) -> bool {
        self.flags & flag == flag
    }
}

/// Pilot controls answering one plant state sample.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("rollout::PilotCommand::v3")
)]
pub struct PilotCommand {
    /// The [`PlantState::tick`] this command answers.
    pub tick: u64,
    /// The pilot's own message counter, starting at 0 and incremented by 1 per command sent.
    pub seq: u64,
    /// Rudder deflection command, rad.
    pub rudder_rad: f64,
    /// Aileron deflection command, rad.
    pub aileron_rad: f64,
    /// Elevator deflection command, rad.
    pub elevator_rad: f64,
    /// Nose-wheel tiller command, rad, positive right (the rudder pedals add their
    /// interconnect in the plant).
    pub nose_steer_rad: f64,
    /// Left brake command (wheels left of the centerline), 0 (released) to 1 (full).
    pub brake_left: f64,
    /// Right brake command (wheels right of the centerline), 0 (released) to 1 (full).
    pub brake_right: f64,
    /// Center brake command (JSBSim's `fcs/center-brake-cmd-norm`, read by the `jsbsim` tire
    /// law's CENTER, NOSE and TAIL brake groups), 0 (released) to 1 (full).
    pub brake_center: f64,
    /// Each engine's power lever, 0 (idle) to 1 (maximum), in the aircraft file's engine
    /// order: forward thrust with its reverse lever down, reverse thrust with it up.
    pub throttle: [f64; MAX_ENGINES],
    /// Spoiler (speed-brake) lever, 0 (down) to 1 (up).
    pub spoiler: f64,
    /// Each engine's reverse lever: 0 down, 1 up (reverse); any other value refuses the
    /// command.
    pub reverse: [u32; MAX_ENGINES],
    /// Tail-wheel lock: 0 free, 1 locked; any other value refuses the command.
    pub tail_wheel_locked: u32,
    /// Spoiler arming: 0 not armed, 1 armed (the ground spoilers deploy at touchdown); any
    /// other value refuses the command.
    pub spoilers_armed: u32,
    /// Autobrake selector: 0 off, `n` the aircraft's `n`th level (a higher one is clamped to
    /// its highest).
    pub autobrake: u32,
    /// OS process id of the sending pilot.
    pub pilot_pid: u32,
    /// The answered state's [`PlantState::publish_ns`], echoed, ns.
    pub state_publish_ns: u64,
    /// `CLOCK_MONOTONIC` time at which the pilot sent this command, ns.
    pub sent_ns: u64,
}

/// Wind (gust) sample answering one plant state sample.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("rollout::WindSample::v1")
)]
pub struct WindSample {
    /// The [`PlantState::tick`] this sample answers.
    pub tick: u64,
    /// The gust process's own message counter, starting at 0.
    pub seq: u64,
    /// Runway-frame wind, x component, ft/s.
    pub wind_x_fps: f64,
    /// Runway-frame wind, y component, ft/s.
    pub wind_y_fps: f64,
    /// Runway-frame wind, z component, ft/s.
    pub wind_z_fps: f64,
    /// The answered state's [`PlantState::publish_ns`], echoed, ns.
    pub state_publish_ns: u64,
    /// `CLOCK_MONOTONIC` time at which the gust process sent this sample, ns.
    pub sent_ns: u64,
}

impl WheelState {
    /// The versioned type name (`rollout::WheelState::v2`).
    pub const TYPE_NAME: &'static str = "rollout::WheelState::v2";
}

impl EngineState {
    /// The versioned type name (`rollout::EngineState::v1`).
    pub const TYPE_NAME: &'static str = "rollout::EngineState::v1";
}

impl PlantState {
    /// The versioned type name (`rollout::PlantState::v5`).
    pub const TYPE_NAME: &'static str = "rollout::PlantState::v5";
}

impl PilotCommand {
    /// The versioned type name (`rollout::PilotCommand::v3`).
    pub const TYPE_NAME: &'static str = "rollout::PilotCommand::v3";
}

impl WindSample {
    /// The versioned type name (`rollout::WindSample::v1`).
    pub const TYPE_NAME: &'static str = "rollout::WindSample::v1";
}

const _: () = assert!(size_of::<WheelState>() == 64 && align_of::<WheelState>() == 8);
const _: () = assert!(size_of::<EngineState>() == 32 && align_of::<EngineState>() == 8);
const _: () = assert!(size_of::<PlantState>() == 1776 && align_of::<PlantState>() == 8);
const _: () = assert!(size_of::<PilotCommand>() == 160 && align_of::<PilotCommand>() == 8);
const _: () = assert!(size_of::<WindSample>() == 56 && align_of::<WindSample>() == 8);

#[cfg(test)]
mod tests {
    // The layouts, type names and docs/wire.md tables are checked in `crate::contract`.
    use super::*;

    #[test]
    fn a_state_shows_exactly_its_wheels_in_order_and_never_more_than_max_wheels() {
        for count in [
            0,
            1,
            MAX_WHEELS as u32 - 1,
            MAX_WHEELS as u32,
            MAX_WHEELS as u32 + 1,
            u32::MAX,
        ] {
            let mut s = PlantState {
                wheel_count: count,
                ..Default::default()
            };
            for (i, w) in s.wheels.iter_mut().enumerate() {
                w.fz_lbf = i as f64 + 1.0;
            }
            let shown: Vec<f64> = s.active_wheels().iter().map(|w| w.fz_lbf).collect();
            let want: Vec<f64> = (0..(count as usize).min(MAX_WHEELS))
                .map(|i| i as f64 + 1.0)
                .collect();
            assert_eq!(shown, want, "wheel_count {count}");
        }
    }

    #[test]
    fn every_state_flag_is_its_own_bit_and_has_flag_asks_for_all_bits_of_a_mask() {
        use state_flags::*;
        let each = [
            OFF_RUNWAY,
            FALLBACK_ACTIVE,
            RUDDER_SATURATED,
            FINISHED,
            TAIL_WHEEL_LOCKED,
            AUTOBRAKE_ENGAGED,
            AUTOBRAKE_DISARMED,
            MAINS_ON_GROUND,
            TOUCHED_DOWN,
        ];
        let n = each.len();
        // One bit each, no two alike, and ALL is their union: a reader can tell every flag
        // apart and a reserved bit is never one of them.
        assert!(each.iter().all(|f| f.count_ones() == 1));
        assert_eq!(each.iter().fold(0, |u, f| u | f).count_ones() as usize, n);
        assert_eq!(each.iter().fold(0, |u, f| u | f), ALL);
        // Every set of flags against every mask of two: the mask holds iff both its flags are
        // among those set (counted, not by bit arithmetic).
        for set in 0u32..1 << n {
            let flags: Vec<u32> = (0..n)
                .filter(|i| set >> i & 1 == 1)
                .map(|i| each[i])
                .collect();
            let s = PlantState {
                flags: flags.iter().sum(),
                ..Default::default()
            };
            for (a, b) in [(0, 1), (0, 3), (2, 4), (1, 3), (5, 6), (7, 8), (4, 8)] {
                let holds = flags.contains(&each[a]) && flags.contains(&each[b]);
                assert_eq!(s.has_flag(each[a] | each[b]), holds, "{flags:?}");
                assert_eq!(s.has_flag(each[a]), flags.contains(&each[a]));
            }
        }
    }

    #[test]
    fn a_state_shows_exactly_its_engines_and_each_reverse_lever_by_its_own_bit() {
        for count in [
            0,
            1,
            2,
            MAX_ENGINES as u32,
            MAX_ENGINES as u32 + 1,
            u32::MAX,
        ] {
            let mut s = PlantState {
                engine_count: count,
                ..Default::default()
            };
            for (i, e) in s.engines.iter_mut().enumerate() {
                e.thrust_lbf = 1000.0 * (i as f64 + 1.0);
            }
            let shown: Vec<f64> = s.active_engines().iter().map(|e| e.thrust_lbf).collect();
            let want: Vec<f64> = (0..(count as usize).min(MAX_ENGINES))
                .map(|i| 1000.0 * (i as f64 + 1.0))
                .collect();
            assert_eq!(shown, want, "engine_count {count}");
        }
        // Every combination of levers: engine i reads up exactly when its lever was set,
        // whatever the others; no engine past MAX_ENGINES is ever up.
        for set in 0u32..1 << MAX_ENGINES {
            let up: Vec<usize> = (0..MAX_ENGINES).filter(|i| set & (1 << i) != 0).collect();
            let s = PlantState {
                reverse_bits: up.iter().map(|i| 1u32 << i).sum(),
                ..Default::default()
            };
            for i in 0..MAX_ENGINES + 2 {
                assert_eq!(s.reverse_lever_up(i), up.contains(&i), "{up:?} engine {i}");
            }
        }
    }

    #[test]
    fn the_default_state_is_at_rest_unrotated_and_answers_no_tick() {
        let s = PlantState::default();
        // Its attitude quaternion is a unit one, and the Euler angles computed from it (the
        // aerospace Z-Y-X convention, independently of the plant's own conversion) are the
        // ones it states.
        let (w, x, y, z) = (s.quat_w, s.quat_x, s.quat_y, s.quat_z);
        assert!((w * w + x * x + y * y + z * z - 1.0).abs() < 1e-15);
        let bank = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
        let pitch = (2.0 * (w * y - z * x)).asin();
        let heading = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
        assert_eq!(
            (bank, pitch, heading),
            (s.bank_rad, s.pitch_rad, s.heading_rad)
        );
        // It echoes no command or wind: NO_TICK is a tick no run reaches (a run at 1 kHz
        // would need 584 million years to count there).
        assert_eq!((s.command_tick, s.wind_tick), (NO_TICK, NO_TICK));
        const { assert!(NO_TICK / 1000 / 3600 / 24 / 365 > 500_000_000) };
        assert!(s.active_wheels().is_empty() && s.flags == 0);
        assert!(s.active_engines().is_empty() && s.reverse_bits == 0);
    }

    /// The name each type declares is the one iceoryx2 sees (the `#[type_name]` of its
    /// derive), so a peer checked against the contract is checked against the transport.
    #[test]
    #[cfg(feature = "ipc")]
    fn declared_type_names_are_the_transport_type_names() {
        // SAFETY: `type_name` only returns the static string set by `#[type_name]`.
        let names = unsafe {
            [
                (
                    WheelState::TYPE_NAME,
                    <WheelState as ZeroCopySend>::type_name(),
                ),
                (
                    EngineState::TYPE_NAME,
                    <EngineState as ZeroCopySend>::type_name(),
                ),
                (
                    PlantState::TYPE_NAME,
                    <PlantState as ZeroCopySend>::type_name(),
                ),
                (
                    PilotCommand::TYPE_NAME,
                    <PilotCommand as ZeroCopySend>::type_name(),
                ),
                (
                    WindSample::TYPE_NAME,
                    <WindSample as ZeroCopySend>::type_name(),
                ),
            ]
        };
        for (declared, transport) in names {
            assert_eq!(declared, transport);
        }
    }
}
