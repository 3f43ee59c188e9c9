//! Pilot control laws as pure code, with no transport and no scenario: the same structs run
//! inside the in-process simulation and inside the pilot process. A pilot sees an
//! [`Observation`] and answers with the plant's [`plant::controls::Controls`]; which loops are
//! closed comes from the pilot file ([`PilotConfig`]).
//!
//! - elevator holds a pitch attitude,
//! - aileron holds a bank command (wings level by default),
//! - rudder is locked or closed on the runway centerline (offset, heading, yaw rate),
//! - bank-into-swerve: once the rudder has saturated and the aircraft swerves, bank into
//!   the swerve when the main gear is ahead of the c.g. and away from it when behind,
//!   limited by the ground-clearance bank angle,
//! - brakes: a symmetric brake from the file, plus differential braking of the side to turn
//!   toward when the centerline loop asks for more rudder than the stop gives (aircraft with
//!   split brakes only); the tail-wheel lock as set in the file. No tiller: a steerable nose
//!   wheel follows the rudder pedals through the aircraft's interconnect.
//!
//! - the human operator ([`human`], the pilot file's optional `[human]` table): effective
//!   delay, neuromuscular lag, lead/lag equalization, rate limits, remnant and the reaction
//!   time of the swerve decision, all inside the pilot's own state, ticked with the laws.
//!
//! Sign conventions are the plant's: positive rudder yaws the nose left, positive aileron
//! rolls right, positive elevator pitches the nose down; heading positive nose right,
//! lateral offset positive right of the centerline.
#![deny(missing_docs)]

pub mod config;
pub mod human;
pub mod laws;
pub mod margin;

pub use config::{HumanConfig, PilotConfig};
pub use laws::{Observation, Pilot, PilotContext};
