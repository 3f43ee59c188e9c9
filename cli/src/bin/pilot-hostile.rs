//! `pilot-hostile`: a misbehaving pilot for the hostile-input tests. It answers every state it
//! wakes for, numbering its commands from 0 (`seq`), and command `seq` carries a NaN left brake
//! when `seq % 10 == 1`, a NaN rudder when `seq % 10 == 3`, an infinite aileron when
//! `seq % 10 == 7`, a tail-wheel lock of 2 when `seq % 10 == 9`, deflections and brakes far
//! beyond any limit when `seq % 10 == 5`, and neutral controls otherwise. Whatever the plant
//! receives, a prefix of that sequence, the test knows how many it must refuse and clamp.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use bridge::messages::PilotCommand;
use bridge::{DeliveryMode, Role};
use ipc::answer::{PeerOptions, answer_states};

fn arg(name: &str) -> Option<String> {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1).cloned())
}

fn main() -> ExitCode {
    let opts = PeerOptions {
        run_id: arg("--run-id").unwrap_or_default(),
        mode: if arg("--mode").as_deref() == Some("lockstep") {
            DeliveryMode::Lockstep
        } else {
            DeliveryMode::RealTime
        },
        timeout: Duration::from_secs(2),
        out: arg("--out").map(PathBuf::from),
        binary: "pilot-hostile".into(),
        rt: Default::default(),
        every: None,
    };
    let mut seq = 0;
    let r = answer_states::<PilotCommand, _>(Role::Pilot, &opts, |s| {
        let mut c = PilotCommand {
            tick: s.tick,
            seq,
            pilot_pid: std::process::id(),
            ..PilotCommand::default()
        };
        seq += 1;
        match c.seq % 10 {
            1 => c.brake_left = f64::NAN,
            3 => c.rudder_rad = f64::NAN,
            7 => c.aileron_rad = f64::INFINITY,
            9 => c.tail_wheel_locked = 2,
            5 => {
                c.rudder_rad = 50.0;
                c.elevator_rad = -50.0;
                c.brake_left = 7.0;
                c.brake_right = -3.0;
            }
            _ => {}
        }
        c
    });
    match r {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("pilot-hostile: error: {e}");
            ExitCode::FAILURE
        }
    }
}
