//! An answer (a pilot command, a wind sample) as the plant took it, and a tick's answers
//! together ([`Inbox`]): what the tick loop, its statistics and the run log share. A leaf: it
//! depends on no other module of the crate.

use bridge::messages::{PilotCommand, WindSample};

/// An answer and when the plant took it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrived<T> {
    /// The answer.
    pub msg: T,
    /// The plant's `CLOCK_MONOTONIC` when it took the answer, ns (0: not timed, in process).
    pub received_ns: u64,
}

/// The answers collected in one tick, in arrival order.
#[derive(Debug, Default)]
pub struct Inbox {
    /// Pilot commands.
    pub commands: Vec<Arrived<PilotCommand>>,
    /// Wind samples.
    pub winds: Vec<Arrived<WindSample>>,
}

impl Inbox {
    /// An inbox that holds a tick's worth of answers without allocating.
    pub fn new() -> Self {
        Inbox {
            commands: Vec::with_capacity(64),
            winds: Vec::with_capacity(64),
        }
    }

    /// Adds a command taken at `received_ns`.
    pub fn push_command(&mut self, msg: PilotCommand, received_ns: u64) {
        self.commands.push(Arrived { msg, received_ns });
    }

    /// Adds a wind sample taken at `received_ns`.
    pub fn push_wind(&mut self, msg: WindSample, received_ns: u64) {
        self.winds.push(Arrived { msg, received_ns });
    }

    /// Empties the inbox for the next tick (keeping its room).
    pub fn clear(&mut self) {
        self.commands.clear();
        self.winds.clear();
    }
}
