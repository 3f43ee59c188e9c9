//! Property-based fuzzing of command validation: any bit pattern in any control field, and any
//! flag value, is either refused (non-finite, the field named; a flag neither 0 nor 1, the
//! field named) or clamped inside the limits.

use bridge::messages::PilotCommand;
use plant::controls::ControlLimits;
use proptest::prelude::*;
use runtime::sim::{CommandRejection, check_command};

const LIMITS: ControlLimits = ControlLimits {
    rudder_max_rad: 0.5,
    aileron_max_rad: 0.35,
    elevator_max_rad: 0.5,
    nose_steer_max_rad: 1.2,
    autobrake_levels: 3,
};

/// The continuous fields in wire order, as the refusal names them.
const NAMES: [&str; 12] = [
    "rudder_rad",
    "aileron_rad",
    "elevator_rad",
    "nose_steer_rad",
    "brake_left",
    "brake_right",
    "brake_center",
    "throttle[0]",
    "throttle[1]",
    "throttle[2]",
    "throttle[3]",
    "spoiler",
];

/// The flag fields in wire order.
const FLAGS: [&str; 6] = [
    "reverse[0]",
    "reverse[1]",
    "reverse[2]",
    "reverse[3]",
    "tail_wheel_locked",
    "spoilers_armed",
];

fn any_bits() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<u64>().prop_map(f64::from_bits),
        any::<f64>(),
        Just(f64::NAN),
        Just(f64::NEG_INFINITY)
    ]
}

fn any_flag() -> impl Strategy<Value = u32> {
    prop_oneof![Just(0u32), Just(1u32), any::<u32>()]
}

/// Cases per run: `ROLLOUT_FUZZ_CASES` for a long fuzz, else `default`.
fn fuzz_cases(default: u32) -> u32 {
    std::env::var("ROLLOUT_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: fuzz_cases(20_000), ..ProptestConfig::default() })]

    #[test]
    fn commands_are_refused_or_clamped(
        fields in proptest::array::uniform12(any_bits()),
        flags in proptest::array::uniform6(any_flag()),
        autobrake in any::<u32>(),
    ) {
        let cmd = PilotCommand {
            rudder_rad: fields[0],
            aileron_rad: fields[1],
            elevator_rad: fields[2],
            nose_steer_rad: fields[3],
            brake_left: fields[4],
            brake_right: fields[5],
            brake_center: fields[6],
            throttle: [fields[7], fields[8], fields[9], fields[10]],
            spoiler: fields[11],
            reverse: [flags[0], flags[1], flags[2], flags[3]],
            tail_wheel_locked: flags[4],
            spoilers_armed: flags[5],
            autobrake,
            ..PilotCommand::default()
        };
        match check_command(&cmd, &LIMITS) {
            Ok((c, clamped)) => {
                prop_assert!(fields.iter().all(|x| x.is_finite()));
                prop_assert!(flags.iter().all(|f| *f <= 1));
                prop_assert_eq!(c.tail_wheel_locked, flags[4] == 1);
                prop_assert_eq!(c.spoilers_armed, flags[5] == 1);
                prop_assert_eq!(c.reverse, [0, 1, 2, 3].map(|i| flags[i] == 1));
                prop_assert!(c.rudder_rad.abs() <= 0.5 && c.aileron_rad.abs() <= 0.35);
                prop_assert!(c.elevator_rad.abs() <= 0.5 && c.nose_steer_rad.abs() <= 1.2);
                let unit = [c.brake_left, c.brake_right, c.brake_center, c.throttle[0],
                    c.throttle[1], c.throttle[2], c.throttle[3], c.spoiler];
                prop_assert!(unit.iter().all(|x| (0.0..=1.0).contains(x)));
                prop_assert_eq!(c.autobrake, autobrake.min(3));
                let got = [c.rudder_rad, c.aileron_rad, c.elevator_rad, c.nose_steer_rad,
                    c.brake_left, c.brake_right, c.brake_center, c.throttle[0], c.throttle[1],
                    c.throttle[2], c.throttle[3], c.spoiler];
                prop_assert_eq!(clamped.is_empty(), got == fields && autobrake <= 3);
            }
            Err(CommandRejection::NonFinite { field, value }) => {
                prop_assert!(!value.is_finite());
                // The first non-finite field in wire order is the one named.
                let first = fields.iter().position(|x| !x.is_finite()).unwrap();
                prop_assert_eq!(field, NAMES[first]);
            }
            Err(CommandRejection::BadFlag { field, value, .. }) => {
                prop_assert!(fields.iter().all(|x| x.is_finite()), "a non-finite control is named first");
                let first = flags.iter().position(|f| *f > 1).unwrap();
                prop_assert_eq!(field, FLAGS[first]);
                prop_assert_eq!(value, flags[first]);
            }
        }
    }
}
