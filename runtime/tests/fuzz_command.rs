//! Property-based fuzzing of command validation: any bit pattern in any control field, and any
//! lock value, is either refused (non-finite, the field named; a lock neither 0 nor 1) or
//! clamped inside the limits.

use bridge::messages::PilotCommand;
use plant::controls::ControlLimits;
use proptest::prelude::*;
use runtime::sim::{CommandRejection, check_command};

const LIMITS: ControlLimits = ControlLimits {
    rudder_max_rad: 0.5,
    aileron_max_rad: 0.35,
    elevator_max_rad: 0.5,
    nose_steer_max_rad: 1.2,
    autobrake_levels: 0,
};

fn any_bits() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<u64>().prop_map(f64::from_bits),
        any::<f64>(),
        Just(f64::NAN),
        Just(f64::NEG_INFINITY)
    ]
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
        r in any_bits(),
        a in any_bits(),
        e in any_bits(),
        n in any_bits(),
        bl in any_bits(),
        br in any_bits(),
        lock in prop_oneof![Just(0u32), Just(1u32), any::<u32>()],
    ) {
        let cmd = PilotCommand {
            rudder_rad: r,
            aileron_rad: a,
            elevator_rad: e,
            nose_steer_rad: n,
            brake_left: bl,
            brake_right: br,
            tail_wheel_locked: lock,
            ..PilotCommand::default()
        };
        let fields = [r, a, e, n, bl, br];
        match check_command(&cmd, &LIMITS) {
            Ok((c, clamped)) => {
                prop_assert!(fields.iter().all(|x| x.is_finite()));
                prop_assert!(lock <= 1);
                prop_assert_eq!(c.tail_wheel_locked, lock == 1);
                prop_assert!(c.rudder_rad.abs() <= 0.5 && c.aileron_rad.abs() <= 0.35);
                prop_assert!(c.elevator_rad.abs() <= 0.5 && c.nose_steer_rad.abs() <= 1.2);
                prop_assert!((0.0..=1.0).contains(&c.brake_left));
                prop_assert!((0.0..=1.0).contains(&c.brake_right));
                let got = [c.rudder_rad, c.aileron_rad, c.elevator_rad, c.nose_steer_rad, c.brake_left, c.brake_right];
                prop_assert_eq!(clamped.is_empty(), got == fields);
            }
            Err(CommandRejection::NonFinite { field, value }) => {
                prop_assert!(!value.is_finite());
                prop_assert!(["rudder_rad", "aileron_rad", "elevator_rad", "nose_steer_rad", "brake_left", "brake_right"].contains(&field));
            }
            Err(CommandRejection::BadLock { value }) => {
                prop_assert!(fields.iter().all(|x| x.is_finite()), "a non-finite control is named first");
                prop_assert!(value > 1);
                prop_assert_eq!(value, lock);
            }
        }
    }
}
