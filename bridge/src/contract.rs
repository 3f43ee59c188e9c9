//! The wire contract as data: every message layout (field names, offsets, sizes and types,
//! total size, alignment, iceoryx2 type name), the flags, the QoS, the event ids and the name
//! formats, read from the Rust definitions themselves (`offset_of!`, `size_of`, the field
//! types, each message's `TYPE_NAME` (its `#[type_name]`), the QoS consts).
//!
//! Clients in other languages check themselves against it: the Python extension
//! (`rollout._rollout.wire_contract()`) exports it, and `python/tests` asserts that
//! `rollout_pilot` equals it field by field; the tests below check `docs/wire.md` against it.

use core::mem::{align_of, offset_of, size_of};

use crate::messages::{
    EngineState, MAX_ENGINES, MAX_WHEELS, NO_TICK, PilotCommand, PlantState, WheelState, WindSample,
};
use crate::names::{Channel, PROJECT_PREFIX, RUN_ID_MAX_LEN, Role, RunNamespace};
use crate::qos::{
    ChannelQos, DeliveryMode, EVENT_ID_MAX_VALUE, LOCKSTEP_DELIVERY_TIMEOUT,
    NOTIFIER_DEAD_EVENT_ID, NOTIFIER_DROPPED_EVENT_ID, PUBLISHER_MAX_LOANED_SAMPLES,
    SAMPLE_EVENT_ID,
};

/// The iceoryx2 release every peer must run: iceoryx2 refuses a peer of another version
/// (`VersionMismatch`). A test checks it against `Cargo.lock`.
pub const ICEORYX2_VERSION: &str = "0.10.0";

/// The characters a run id may hold, as a regular-expression class.
pub const RUN_ID_CHARS: &str = "[A-Za-z0-9_-]";

/// The type of a field on the wire, as `docs/wire.md` writes it (`u32`, `u64`, `f64`,
/// `WheelState[8]`, `EngineState[4]`).
pub trait WireField {
    /// The type's name in the contract.
    fn wire_type() -> String;
}

impl WireField for u32 {
    fn wire_type() -> String {
        "u32".into()
    }
}
impl WireField for u64 {
    fn wire_type() -> String {
        "u64".into()
    }
}
impl WireField for f64 {
    fn wire_type() -> String {
        "f64".into()
    }
}
impl WireField for WheelState {
    fn wire_type() -> String {
        "WheelState".into()
    }
}
impl WireField for EngineState {
    fn wire_type() -> String {
        "EngineState".into()
    }
}
impl<T: WireField, const N: usize> WireField for [T; N] {
    fn wire_type() -> String {
        format!("{}[{N}]", T::wire_type())
    }
}

/// One field of a message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldLayout {
    /// The field's name.
    pub name: &'static str,
    /// Its byte offset from the start of the message.
    pub offset: usize,
    /// Its size, bytes.
    pub size: usize,
    /// Its type ([`WireField::wire_type`]).
    pub ty: String,
}

/// One message type.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MessageLayout {
    /// The Rust struct's name (the message's section title in `docs/wire.md`).
    pub name: &'static str,
    /// The iceoryx2 payload type name, with its version suffix (`rollout::PlantState::v5`).
    pub type_name: &'static str,
    /// Total size, bytes.
    pub size: usize,
    /// Alignment, bytes.
    pub align: usize,
    /// Every field, in declaration (and offset) order.
    pub fields: Vec<FieldLayout>,
}

impl MessageLayout {
    /// The version of the type name: `5` for `rollout::PlantState::v5`.
    pub fn version(&self) -> u32 {
        self.type_name
            .rsplit_once("::v")
            .and_then(|(_, v)| v.parse().ok())
            .unwrap_or(0)
    }
}

fn size_of_field<M, F>(_: fn(&M) -> &F) -> usize {
    size_of::<F>()
}

fn type_of_field<M, F: WireField>(_: fn(&M) -> &F) -> String {
    F::wire_type()
}

/// `FieldLayout`s of the named fields of `$t`, their size and type taken from the field.
macro_rules! fields {
    ($t:ty; $($f:ident),* $(,)?) => {
        vec![$(FieldLayout {
            name: stringify!($f),
            offset: offset_of!($t, $f),
            size: size_of_field(|m: &$t| &m.$f),
            ty: type_of_field(|m: &$t| &m.$f),
        }),*]
    };
}

fn layout<T>(
    name: &'static str,
    type_name: &'static str,
    fields: Vec<FieldLayout>,
) -> MessageLayout {
    MessageLayout {
        name,
        type_name,
        size: size_of::<T>(),
        align: align_of::<T>(),
        fields,
    }
}

/// Every message layout: `WheelState` (inside `PlantState`), `PlantState`, `PilotCommand`,
/// `WindSample`, then `EngineState` (inside `PlantState`). A test checks that the fields tile each struct exactly (no field left out).
pub fn message_layouts() -> Vec<MessageLayout> {
    vec![
        layout::<WheelState>(
            "WheelState",
            WheelState::TYPE_NAME,
            fields!(WheelState; fz_lbf, fy_lbf, fx_lbf, slip_rad, steer_rad, omega_radps,
                slip_ratio, brake_torque_lbf_ft),
        ),
        layout::<PlantState>(
            "PlantState",
            PlantState::TYPE_NAME,
            fields!(PlantState;
                tick, time_s, x_ft, y_ft, z_ft, u_fps, v_fps, w_fps, p_rps, q_rps, r_rps,
                quat_w, quat_x, quat_y, quat_z, bank_rad, pitch_rad, heading_rad,
                ground_speed_fps, airspeed_fps, sideslip_rad, rudder_rad, aileron_rad,
                elevator_rad, nose_steer_rad, nose_wheel_steer_rad, brake_left, brake_right,
                brake_center, throttle, spoiler, spoiler_pos, autobrake_pedal,
                wind_x_fps, wind_y_fps, wind_z_fps,
                command_tick, wind_tick, flags, wheel_count, reverse_bits, spoilers_armed,
                autobrake, engine_count, wheels, engines, rejected_commands, publish_ns),
        ),
        layout::<PilotCommand>(
            "PilotCommand",
            PilotCommand::TYPE_NAME,
            fields!(PilotCommand; tick, seq, rudder_rad, aileron_rad, elevator_rad,
                nose_steer_rad, brake_left, brake_right, brake_center, throttle, spoiler,
                reverse, tail_wheel_locked, spoilers_armed, autobrake, pilot_pid,
                state_publish_ns, sent_ns),
        ),
        layout::<WindSample>(
            "WindSample",
            WindSample::TYPE_NAME,
            fields!(WindSample; tick, seq, wind_x_fps, wind_y_fps, wind_z_fps,
                state_publish_ns, sent_ns),
        ),
        layout::<EngineState>(
            "EngineState",
            EngineState::TYPE_NAME,
            fields!(EngineState; thrust_lbf, spool, reverser_pos, failed, reverser_inop),
        ),
    ]
}

/// The bits of `PlantState.flags` by name, in bit order (`messages::state_flags`).
pub fn state_flags() -> Vec<(&'static str, u32)> {
    use crate::messages::state_flags::*;
    vec![
        ("OFF_RUNWAY", OFF_RUNWAY),
        ("FALLBACK_ACTIVE", FALLBACK_ACTIVE),
        ("RUDDER_SATURATED", RUDDER_SATURATED),
        ("FINISHED", FINISHED),
        ("TAIL_WHEEL_LOCKED", TAIL_WHEEL_LOCKED),
        ("AUTOBRAKE_ENGAGED", AUTOBRAKE_ENGAGED),
        ("AUTOBRAKE_DISARMED", AUTOBRAKE_DISARMED),
        ("MAINS_ON_GROUND", MAINS_ON_GROUND),
        ("TOUCHED_DOWN", TOUCHED_DOWN),
    ]
}

/// Union of every defined flag.
pub const STATE_FLAGS_ALL: u32 = crate::messages::state_flags::ALL;

/// Constants of the messages: `MAX_WHEELS`, `MAX_ENGINES`, `NO_TICK`.
pub const MESSAGE_CONSTANTS: [(&str, u64); 3] = [
    ("MAX_WHEELS", MAX_WHEELS as u64),
    ("MAX_ENGINES", MAX_ENGINES as u64),
    ("NO_TICK", NO_TICK),
];

/// Event ids and port settings shared by every channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EventIds {
    /// Sent by a sender after every sample.
    pub sample: usize,
    /// Emitted by iceoryx2 when a peer's notifier is dropped.
    pub notifier_dropped: usize,
    /// Emitted by iceoryx2 when a peer's notifier is found dead.
    pub notifier_dead: usize,
    /// Largest event id of the event services.
    pub max_value: usize,
}

/// The event ids.
pub const EVENT_IDS: EventIds = EventIds {
    sample: SAMPLE_EVENT_ID,
    notifier_dropped: NOTIFIER_DROPPED_EVENT_ID,
    notifier_dead: NOTIFIER_DEAD_EVENT_ID,
    max_value: EVENT_ID_MAX_VALUE,
};

/// Samples a publisher may hold loaned (the publisher port's `max_loaned_samples`).
pub const PUBLISHER_LOANED_SAMPLES: usize = PUBLISHER_MAX_LOANED_SAMPLES;

/// How long a lockstep send waits for a full buffer, s.
pub fn lockstep_delivery_timeout_s() -> f64 {
    LOCKSTEP_DELIVERY_TIMEOUT.as_secs_f64()
}

/// The iceoryx2 backpressure strategy of each run mode, by the mode's `--mode` name.
pub fn backpressure() -> [(&'static str, String); 2] {
    [
        (
            "lockstep",
            DeliveryMode::Lockstep.backpressure_name().to_owned(),
        ),
        (
            "realtime",
            DeliveryMode::RealTime.backpressure_name().to_owned(),
        ),
    ]
}

/// One channel of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelContract {
    /// The channel's short name (`state`, `command`, `wind`).
    pub name: &'static str,
    /// Its name suffix after `rollout/<run_id>/`.
    pub path: &'static str,
    /// The payload's iceoryx2 type name.
    pub type_name: &'static str,
    /// The data service's name with the run id written `<run_id>`.
    pub service: String,
    /// The event service's name with the run id written `<run_id>`.
    pub event: String,
    /// Its QoS.
    pub qos: ChannelQos,
}

/// A run id no real run uses, replaced by `<run_id>` in the name templates.
const TEMPLATE_RUN_ID: &str = "RUN_ID_PLACEHOLDER";

fn template(name: String) -> String {
    name.replace(TEMPLATE_RUN_ID, "<run_id>")
}

fn template_ns() -> RunNamespace {
    RunNamespace::new(TEMPLATE_RUN_ID).expect("the placeholder is a valid run id")
}

/// The three channels, with their names (built by [`RunNamespace`]) and QoS.
pub fn channels() -> Vec<ChannelContract> {
    let ns = template_ns();
    Channel::ALL
        .into_iter()
        .map(|c| ChannelContract {
            name: match c {
                Channel::State => "state",
                Channel::Command => "command",
                Channel::Wind => "wind",
            },
            path: c.path(),
            type_name: c.type_name(),
            service: template(ns.service_name(c)),
            event: template(ns.event_name(c)),
            qos: *c.qos(),
        })
        .collect()
}

/// Every process role with its node name template (`rollout-<run_id>-<role>`).
pub fn roles() -> Vec<(&'static str, String)> {
    let ns = template_ns();
    [Role::Plant, Role::Pilot, Role::Gust, Role::Monitor]
        .into_iter()
        .map(|r| (r.as_str(), template(ns.node_name(r))))
        .collect()
}

/// The run-id rules: the project prefix, the maximum length and the allowed characters.
pub const RUN_ID_RULES: (&str, usize, &str) = (PROJECT_PREFIX, RUN_ID_MAX_LEN, RUN_ID_CHARS);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_tile_every_struct_exactly() {
        for m in message_layouts() {
            let mut end = 0;
            for f in &m.fields {
                assert_eq!(f.offset, end, "{}: gap before {}", m.name, f.name);
                end = f.offset + f.size;
            }
            assert_eq!(end, m.size, "{}: fields end before the struct", m.name);
            assert_eq!(m.align, 8, "{}", m.name);
            assert!(m.version() >= 1, "{}: unversioned {}", m.name, m.type_name);
            assert_eq!(
                m.type_name,
                format!("rollout::{}::v{}", m.name, m.version())
            );
        }
    }

    #[test]
    fn field_types_come_from_the_fields() {
        let state = &message_layouts()[1];
        let ty = |n: &str| {
            state
                .fields
                .iter()
                .find(|f| f.name == n)
                .unwrap()
                .ty
                .clone()
        };
        assert_eq!(ty("tick"), "u64");
        assert_eq!(ty("flags"), "u32");
        assert_eq!(ty("x_ft"), "f64");
        assert_eq!(ty("wheels"), format!("WheelState[{MAX_WHEELS}]"));
        assert_eq!(ty("engines"), format!("EngineState[{MAX_ENGINES}]"));
        assert_eq!(ty("throttle"), format!("f64[{MAX_ENGINES}]"));
        assert_eq!(ty("reverse_bits"), "u32");
        let command = &message_layouts()[2];
        let cty = |n: &str| {
            command
                .fields
                .iter()
                .find(|f| f.name == n)
                .unwrap()
                .ty
                .clone()
        };
        assert_eq!(cty("reverse"), format!("u32[{MAX_ENGINES}]"));
        assert_eq!(cty("throttle"), format!("f64[{MAX_ENGINES}]"));
    }

    #[test]
    fn flags_are_distinct_bits_whose_union_is_all() {
        let mut union = 0;
        for (i, (name, bit)) in state_flags().into_iter().enumerate() {
            assert_eq!(bit, 1 << i, "{name}");
            union |= bit;
        }
        assert_eq!(union, STATE_FLAGS_ALL);
    }

    #[test]
    fn templates_name_the_run_id() {
        let c = &channels()[0];
        assert_eq!(c.service, "rollout/<run_id>/plant/state");
        assert_eq!(c.event, "rollout/<run_id>/plant/state/event");
        assert_eq!(roles()[1], ("pilot", "rollout-<run_id>-pilot".to_string()));
    }

    #[test]
    fn iceoryx2_version_is_the_locked_one() {
        let lock = include_str!("../../Cargo.lock");
        let entry = lock
            .split("[[package]]")
            .find(|p| p.contains("\nname = \"iceoryx2\"\n"))
            .expect("iceoryx2 in Cargo.lock");
        assert!(
            entry.contains(&format!("\nversion = \"{ICEORYX2_VERSION}\"\n")),
            "Cargo.lock has iceoryx2 {entry}"
        );
    }

    /// Rows `(offset, size, type, field)` of the table under `### <title>` of docs/wire.md.
    fn doc_table(doc: &str, title: &str) -> Vec<(usize, usize, String, String)> {
        let start = doc
            .find(&format!("### {title}"))
            .unwrap_or_else(|| panic!("docs/wire.md has no section {title}"));
        let section = &doc[start + 4..];
        let section = &section[..section.find("\n### ").unwrap_or(section.len())];
        section
            .lines()
            .filter_map(|line| {
                let cells: Vec<&str> = line.split('|').map(str::trim).collect();
                let offset = cells.get(1)?.parse().ok()?;
                let size = cells.get(2)?.parse().ok()?;
                let ty = cells.get(3)?.to_string();
                let field = cells.get(4)?.trim_matches('`').to_string();
                Some((offset, size, ty, field))
            })
            .collect()
    }

    /// The bytes of `s` as a peer in another language reads them.
    fn bytes_of(s: &PlantState) -> &[u8] {
        // SAFETY: `PlantState` is `#[repr(C)]` of `f64`, `u64` and `u32` fields that tile it
        // without padding (`fields_tile_every_struct_exactly`), so every byte is initialised;
        // the slice borrows `s`.
        unsafe {
            core::slice::from_raw_parts(
                (s as *const PlantState).cast::<u8>(),
                size_of::<PlantState>(),
            )
        }
    }

    #[test]
    fn every_wheel_field_sits_at_the_byte_docs_wire_md_gives_it() {
        // Read by a peer's arithmetic: the documented offset of `wheels`, the stride (its size
        // over MAX_WHEELS) and each documented field offset, not `offset_of!`.
        let doc = include_str!("../../docs/wire.md");
        let mut s = PlantState {
            wheel_count: MAX_WHEELS as u32,
            rejected_commands: 0x0102_0304_0506_0708,
            publish_ns: 0x1112_1314_1516_1718,
            ..PlantState::default()
        };
        for (i, w) in s.wheels.iter_mut().enumerate() {
            let v = |j: usize| (8 * i + j) as f64 + 0.5;
            *w = WheelState {
                fz_lbf: v(0),
                fy_lbf: v(1),
                fx_lbf: v(2),
                slip_rad: v(3),
                steer_rad: v(4),
                omega_radps: v(5),
                slip_ratio: v(6),
                brake_torque_lbf_ft: v(7),
            };
        }
        let b = bytes_of(&s);
        let at = |o: usize| -> [u8; 8] { b[o..o + 8].try_into().unwrap() };
        let state = doc_table(doc, "PlantState");
        let row = |n: &str| state.iter().find(|r| r.3 == n).unwrap().clone();
        let (wheels_at, wheels_size, _, _) = row("wheels");
        let stride = wheels_size / MAX_WHEELS;
        let wheel = doc_table(doc, "WheelState");
        assert_eq!(wheel.len(), 8, "eight documented WheelState fields");
        let (last_at, last_size, _, _) = wheel.last().unwrap().clone();
        assert_eq!(last_at + last_size, stride, "the fields fill the element");
        for (i, w) in s.wheels.iter().enumerate() {
            for (off, size, ty, name) in &wheel {
                assert_eq!((*size, ty.as_str()), (8, "f64"), "{name}");
                let want = match name.as_str() {
                    "fz_lbf" => w.fz_lbf,
                    "fy_lbf" => w.fy_lbf,
                    "fx_lbf" => w.fx_lbf,
                    "slip_rad" => w.slip_rad,
                    "steer_rad" => w.steer_rad,
                    "omega_radps" => w.omega_radps,
                    "slip_ratio" => w.slip_ratio,
                    "brake_torque_lbf_ft" => w.brake_torque_lbf_ft,
                    other => panic!("docs/wire.md documents a WheelState field `{other}`"),
                };
                let o = wheels_at + stride * i + off;
                assert_eq!(f64::from_ne_bytes(at(o)), want, "wheel {i} `{name}` at {o}");
            }
        }
        // The fields after the array moved with it.
        for (name, want) in [
            ("rejected_commands", s.rejected_commands),
            ("publish_ns", s.publish_ns),
        ] {
            let (o, ..) = row(name);
            assert_eq!(u64::from_ne_bytes(at(o)), want, "`{name}` at {o}");
        }
    }

    /// The bytes of any wire message, as a peer in another language reads them.
    fn raw<T>(m: &T) -> &[u8] {
        // SAFETY: every wire message is `#[repr(C)]` of `f64`, `u64`, `u32` and arrays of
        // them (or of such structs) that tile it without padding
        // (`fields_tile_every_struct_exactly`), so every byte is initialised; the slice
        // borrows `m`.
        unsafe { core::slice::from_raw_parts((m as *const T).cast::<u8>(), size_of::<T>()) }
    }

    /// Each scalar of a documented row read from `b` at `base + offset` by its documented
    /// type (`f64`, `u32`, `u64` and arrays of them), as f64 (exact for the test's values).
    fn read_row(
        b: &[u8],
        base: usize,
        (off, size, ty, _): &(usize, usize, String, String),
    ) -> Vec<f64> {
        let scalar = ty.split('[').next().unwrap();
        let width = if scalar == "u32" { 4 } else { 8 };
        (0..size / width)
            .map(|i| {
                let o = base + off + i * width;
                match scalar {
                    "f64" => f64::from_ne_bytes(b[o..o + 8].try_into().unwrap()),
                    "u64" => u64::from_ne_bytes(b[o..o + 8].try_into().unwrap()) as f64,
                    "u32" => f64::from(u32::from_ne_bytes(b[o..o + 4].try_into().unwrap())),
                    other => panic!("no scalar type {other}"),
                }
            })
            .collect()
    }

    #[test]
    fn every_new_control_and_engine_field_sits_at_the_byte_docs_wire_md_gives_it() {
        // Distinct values in every field (no two alike), read back by a peer's arithmetic
        // from the documented offsets and types: a field missing from the table, misplaced or
        // of another width reads another field's value.
        let doc = include_str!("../../docs/wire.md");
        let c = PilotCommand {
            tick: 1,
            seq: 2,
            rudder_rad: 3.5,
            aileron_rad: 4.5,
            elevator_rad: 5.5,
            nose_steer_rad: 6.5,
            brake_left: 0.125,
            brake_right: 0.25,
            brake_center: 0.375,
            throttle: [0.7, 0.71, 0.72, 0.73],
            spoiler: 0.875,
            reverse: [1, 0, 1, 7],
            tail_wheel_locked: 9,
            spoilers_armed: 10,
            autobrake: 11,
            pilot_pid: 12,
            state_publish_ns: 13,
            sent_ns: 14,
        };
        let want_c = |n: &str| -> Vec<f64> {
            match n {
                "tick" => vec![1.0],
                "seq" => vec![2.0],
                "rudder_rad" => vec![3.5],
                "aileron_rad" => vec![4.5],
                "elevator_rad" => vec![5.5],
                "nose_steer_rad" => vec![6.5],
                "brake_left" => vec![0.125],
                "brake_right" => vec![0.25],
                "brake_center" => vec![0.375],
                "throttle" => c.throttle.to_vec(),
                "spoiler" => vec![0.875],
                "reverse" => vec![1.0, 0.0, 1.0, 7.0],
                "tail_wheel_locked" => vec![9.0],
                "spoilers_armed" => vec![10.0],
                "autobrake" => vec![11.0],
                "pilot_pid" => vec![12.0],
                "state_publish_ns" => vec![13.0],
                "sent_ns" => vec![14.0],
                other => panic!("docs/wire.md documents a PilotCommand field `{other}`"),
            }
        };
        let rows = doc_table(doc, "PilotCommand");
        assert_eq!(rows.len(), 18, "eighteen documented PilotCommand fields");
        for r in &rows {
            assert_eq!(
                read_row(raw(&c), 0, r),
                want_c(&r.3),
                "`{}` at {}",
                r.3,
                r.0
            );
        }

        let mut s = PlantState {
            brake_center: 0.0625,
            throttle: [0.7, 0.6, 0.5, 0.4],
            spoiler: 0.3,
            spoiler_pos: 0.2,
            autobrake_pedal: 0.1,
            wind_x_fps: -1.5,
            wind_z_fps: -2.5,
            flags: 0x1ff,
            reverse_bits: 0b1010,
            spoilers_armed: 1,
            autobrake: 3,
            engine_count: MAX_ENGINES as u32,
            rejected_commands: 77,
            publish_ns: 88,
            ..PlantState::default()
        };
        for (i, e) in s.engines.iter_mut().enumerate() {
            let v = |j: usize| (5 * i + j) as f64 + 0.5;
            *e = EngineState {
                thrust_lbf: v(0) * -1000.0,
                spool: v(1),
                reverser_pos: v(2),
                failed: (2 * i) as u32 + 100,
                reverser_inop: (2 * i) as u32 + 101,
            };
        }
        let b = raw(&s);
        let state = doc_table(doc, "PlantState");
        let row = |n: &str| state.iter().find(|r| r.3 == n).unwrap().clone();
        for (name, want) in [
            ("brake_center", vec![0.0625]),
            ("throttle", s.throttle.to_vec()),
            ("spoiler", vec![0.3]),
            ("spoiler_pos", vec![0.2]),
            ("autobrake_pedal", vec![0.1]),
            ("wind_x_fps", vec![-1.5]),
            ("wind_z_fps", vec![-2.5]),
            ("flags", vec![f64::from(0x1ffu32)]),
            ("reverse_bits", vec![10.0]),
            ("spoilers_armed", vec![1.0]),
            ("autobrake", vec![3.0]),
            ("engine_count", vec![MAX_ENGINES as f64]),
            ("rejected_commands", vec![77.0]),
            ("publish_ns", vec![88.0]),
        ] {
            assert_eq!(read_row(b, 0, &row(name)), want, "`{name}`");
        }
        let (engines_at, engines_size, _, _) = row("engines");
        let stride = engines_size / MAX_ENGINES;
        let engine = doc_table(doc, "EngineState");
        assert_eq!(engine.len(), 5, "five documented EngineState fields");
        let (last_at, last_size, _, _) = engine.last().unwrap().clone();
        assert_eq!(last_at + last_size, stride, "the fields fill the element");
        for (i, e) in s.engines.iter().enumerate() {
            for r in &engine {
                let want = match r.3.as_str() {
                    "thrust_lbf" => e.thrust_lbf,
                    "spool" => e.spool,
                    "reverser_pos" => e.reverser_pos,
                    "failed" => f64::from(e.failed),
                    "reverser_inop" => f64::from(e.reverser_inop),
                    other => panic!("docs/wire.md documents an EngineState field `{other}`"),
                };
                let base = engines_at + stride * i;
                assert_eq!(read_row(b, base, r), vec![want], "engine {i} `{}`", r.3);
            }
        }
    }

    #[test]
    fn wire_doc_tables_match_the_contract() {
        let doc = include_str!("../../docs/wire.md");
        for m in message_layouts() {
            let rust: Vec<_> = m
                .fields
                .iter()
                .map(|f| (f.offset, f.size, f.ty.clone(), f.name.to_string()))
                .collect();
            assert_eq!(
                doc_table(doc, m.name),
                rust,
                "docs/wire.md table for {}",
                m.name
            );
            let header = format!("`{}`, {} bytes, alignment {}", m.type_name, m.size, m.align);
            assert!(doc.contains(&header), "docs/wire.md lacks {header:?}");
        }
        for (name, bit) in state_flags() {
            let row = format!("| {} | `{bit:#x}` | `{name}` |", bit.trailing_zeros());
            assert!(
                doc.contains(&row),
                "docs/wire.md lacks the flag row {row:?}"
            );
        }
        assert!(doc.contains(&format!("iceoryx2 **{}**", &ICEORYX2_VERSION[..4])));
    }
}
