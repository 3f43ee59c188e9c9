//! `rollout-zenoh`: one run's services carried between a host's iceoryx2 and Zenoh, so that a
//! pilot (or gust) runs on another host, unchanged, over its own local iceoryx2.
//!
//! On the plant's host ([`plant_side`]) the bridge subscribes to `PlantState` and puts every
//! sample on Zenoh; it takes `PilotCommand` (and `WindSample`) from Zenoh and publishes them on
//! the local services with their event notify, under a proxy node named as the remote peer
//! (`rollout-<run_id>-pilot`), exactly as a local pilot would. On the remote host
//! ([`remote_side`]) it does the reverse. The plant's tick stays shared memory only.
//!
//! Before anything is carried the two sides exchange a [`hello`] (scenario digest, wire
//! version, run id, mode, roles); a mismatch is refused with what differs. Liveliness tokens
//! ([`keys`]) tell a cut link from a dead remote peer from a slow link. [`link`] builds the
//! Zenoh configuration: loopback by default, TLS with client certificates (mTLS) for any
//! other address unless `--insecure`. [`ping`] is the bare Zenoh ping-pong of the same link.
#![deny(missing_docs)]

pub mod codec;
mod error;
pub mod hello;
pub mod keys;
pub mod link;
pub mod ping;
pub mod plant_side;
pub mod remote_side;
pub mod report;

pub use error::RemoteError;
