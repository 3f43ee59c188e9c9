//! The rollout runtime's transport-free core: everything between the physics ([`plant`]), the
//! control laws ([`pilot_model`]) and the wire contract ([`bridge`], without its transport).
//!
//! - [`scenario`]: the scenario file (aircraft, pilot file, step, wind, process table);
//! - [`sim`]: one scenario's plant and its bookkeeping, and the state message of a tick;
//! - [`tick`]: the one tick loop, over [`tick::Peers`]: in process ([`inproc`]) here, other
//!   processes over iceoryx2 in the `ipc` crate above this one; [`tasks`]: the pilot and gust
//!   that answer it;
//! - [`faults`]: the fault policy and its bounded records, [`episodes`] each outage,
//!   handover and clock stall one by one; [`tick_stats`] what the loop
//!   measures, with [`latency`] histograms, [`seq`] loss accounting and [`seen`] each peer's
//!   timing as the plant measures it; [`timing`] the reports, [`rt`] the real-time settings
//!   they name;
//!   [`record`]: the time-series CSV and its recorders, [`sink`] the trait they share;
//!   [`runlog`] the run log (MCAP) and [`replay`] a run stepped again from it;
//! - [`view`]: the scenario's `[view]` table (the runway on the Earth, the live view's rates);
//! - [`arrival`]: an answer as the plant took it and a tick's [`arrival::Inbox`].
//!
//! No transport, no logging setup and no command line live here (the `ipc` crate has the
//! iceoryx2 peers, the peer loop, the programs and their clap arguments), so the analysis
//! library and the Python extension link neither iceoryx2 nor tracing-subscriber nor clap.
#![deny(missing_docs)]

pub mod arrival;
pub mod batched;
pub mod episodes;
pub mod error;
pub mod faults;
pub mod inproc;
pub mod jsonl;
pub mod landing;
pub mod latency;
pub mod record;
pub mod replay;
pub mod rt;
pub mod runlog;
pub mod scenario;
pub mod seen;
pub mod seq;
pub mod sim;
pub mod sink;
pub mod tasks;
#[cfg(test)]
mod test_aircraft;
pub mod tick;
pub mod tick_stats;
pub mod timing;
pub mod view;

pub use error::RuntimeError;

/// How the plant runs against its peer processes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Fixed rate at absolute deadlines; never blocks on a peer.
    Realtime,
    /// Waits for every answer before stepping.
    Lockstep,
}

impl Mode {
    /// What a sender does when a reader's buffer is full in this mode.
    pub fn delivery(self) -> bridge::DeliveryMode {
        match self {
            Mode::Realtime => bridge::DeliveryMode::RealTime,
            Mode::Lockstep => bridge::DeliveryMode::Lockstep,
        }
    }

    /// How the plant's receivers learn of answers: lockstep waits on listeners, real time
    /// polls at each tick and has none.
    pub fn wake(self) -> bridge::Wake {
        match self {
            Mode::Realtime => bridge::Wake::Poll,
            Mode::Lockstep => bridge::Wake::Listen,
        }
    }

    /// The mode's name in reports (`realtime`, `lockstep`).
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Realtime => "realtime",
            Mode::Lockstep => "lockstep",
        }
    }
}
