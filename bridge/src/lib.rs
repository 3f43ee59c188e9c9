//! The wire contract of the rollout simulator, and nothing else (no physics).
//!
//! Processes (plant, pilot, gust, monitors) exchange the `#[repr(C)]` messages of
//! [`messages`] over iceoryx2 zero-copy shared memory, on the services named and configured in
//! [`services`]. [`clock`] paces fixed-rate loops; [`stats`] measures latency and loss.
//! The byte-level contract for non-Rust clients is `docs/wire.md`.
//!
//! ```no_run
//! use bridge::services::{self, DeliveryMode, Role, RunNamespace};
//! use bridge::messages::PlantState;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let ns = RunNamespace::new("demo")?;
//! let node = services::create_node(&ns, Role::Plant)?;
//! let state = services::StateSender::open(&node, &ns, DeliveryMode::RealTime)?;
//! let commands = services::CommandReceiver::open(&node, &ns)?;
//! state.send(&PlantState::default())?; // publishes, then notifies the state event service
//! if let Some(latest) = commands.recv_latest()? {
//!     println!("newest command answers tick {}", latest.sample.tick);
//! }
//! # Ok(())
//! # }
//! ```

#![deny(missing_docs)]

pub mod clock;
pub mod messages;
pub mod services;
pub mod stats;

/// The iceoryx2 crate this contract is built on, re-exported so every process uses one version.
pub use iceoryx2;
