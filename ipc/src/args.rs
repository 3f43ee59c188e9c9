//! The clap forms of the core's option values: the core ([`runtime`]) links no clap, so the
//! programs' command lines parse its enums through these (the same names, the same help).
//!
//! A field keeps the core's type: `#[arg(long, value_parser = ipc::args::mode(),
//! default_value = "realtime")] mode: runtime::Mode`.

use clap::builder::{EnumValueParser, TypedValueParser};
use runtime::Mode;
use runtime::faults::Fallback;
use runtime::rt::RtMode;

/// How the plant runs against its peer processes ([`Mode`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModeArg {
    /// Fixed rate at absolute deadlines; never blocks on a peer.
    Realtime,
    /// Waits for every answer before stepping.
    Lockstep,
}

impl From<ModeArg> for Mode {
    fn from(m: ModeArg) -> Self {
        match m {
            ModeArg::Realtime => Mode::Realtime,
            ModeArg::Lockstep => Mode::Lockstep,
        }
    }
}

/// How hard to insist on the real-time settings ([`RtMode`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RtModeArg {
    /// Touch nothing.
    Off,
    /// Apply each part; a refusal is a warning and the process goes on.
    Try,
    /// Apply each part; a refusal is an error.
    Require,
}

impl From<RtModeArg> for RtMode {
    fn from(m: RtModeArg) -> Self {
        match m {
            RtModeArg::Off => RtMode::Off,
            RtModeArg::Try => RtMode::Try,
            RtModeArg::Require => RtMode::Require,
        }
    }
}

/// Controls applied while no fresh command arrives ([`Fallback`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FallbackArg {
    /// Keep the last applied controls.
    Hold,
    /// Neutral surfaces and full brake on both sides (the tail-wheel lock released).
    NeutralBrake,
}

impl From<FallbackArg> for Fallback {
    fn from(f: FallbackArg) -> Self {
        match f {
            FallbackArg::Hold => Fallback::Hold,
            FallbackArg::NeutralBrake => Fallback::NeutralBrake,
        }
    }
}

/// The parser of a [`Mode`] option (`realtime`, `lockstep`).
pub fn mode() -> impl TypedValueParser<Value = Mode> {
    EnumValueParser::<ModeArg>::new().map(Mode::from)
}

/// The parser of an [`RtMode`] option (`off`, `try`, `require`).
pub fn rt_mode() -> impl TypedValueParser<Value = RtMode> {
    EnumValueParser::<RtModeArg>::new().map(RtMode::from)
}

/// The parser of a [`Fallback`] option (`hold`, `neutral-brake`).
pub fn fallback() -> impl TypedValueParser<Value = Fallback> {
    EnumValueParser::<FallbackArg>::new().map(Fallback::from)
}

#[cfg(test)]
mod tests {
    use clap::ValueEnum;

    use super::*;

    /// Every value clap takes parses to the core's value of the same name (the core's own
    /// `as_str`), and the core has no value clap would not take.
    #[test]
    fn each_value_parses_to_the_core_value_of_its_name() {
        let cmd = clap::Command::new("t")
            .arg(clap::Arg::new("mode").long("mode").value_parser(mode()))
            .arg(clap::Arg::new("rt").long("rt").value_parser(rt_mode()));
        for m in ModeArg::value_variants() {
            let name = m.to_possible_value().unwrap().get_name().to_owned();
            let got = cmd
                .clone()
                .get_matches_from(["t", "--mode", &name])
                .get_one::<Mode>("mode")
                .copied();
            assert_eq!(got.map(Mode::as_str), Some(name.as_str()));
        }
        for m in RtModeArg::value_variants() {
            let name = m.to_possible_value().unwrap().get_name().to_owned();
            let got = cmd
                .clone()
                .get_matches_from(["t", "--rt", &name])
                .get_one::<RtMode>("rt")
                .copied();
            assert_eq!(got.map(RtMode::as_str), Some(name.as_str()));
        }
        let f = clap::Command::new("t").arg(clap::Arg::new("f").long("f").value_parser(fallback()));
        let got = |v: &str| {
            f.clone()
                .try_get_matches_from(["t", "--f", v])
                .ok()
                .and_then(|m| m.get_one::<Fallback>("f").copied())
        };
        for v in FallbackArg::value_variants() {
            let name = v.to_possible_value().unwrap().get_name().to_owned();
            assert_eq!(got(&name).map(Fallback::as_str), Some(name.as_str()));
        }
        // Every fallback the core knows is one clap takes (the run log reads the same names).
        for f in Fallback::ALL {
            assert_eq!(got(f.as_str()), Some(f));
        }
        assert_eq!(got("neutral_brake"), None);
    }
}
