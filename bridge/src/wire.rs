//! The sealed [`WireMessage`] trait binding each payload type to the channel that carries it.

use core::fmt::Debug;

use iceoryx2::prelude::ZeroCopySend;

use crate::messages::{PilotCommand, PlantState, WindSample};
use crate::names::Channel;

mod sealed {
    pub trait Sealed {}
    impl Sealed for crate::messages::PlantState {}
    impl Sealed for crate::messages::PilotCommand {}
    impl Sealed for crate::messages::WindSample {}
}

/// A message type bound to its channel. Implemented for the three payload types only.
pub trait WireMessage: sealed::Sealed + Copy + Debug + ZeroCopySend + 'static {
    /// The channel carrying this type.
    const CHANNEL: Channel;
}
impl WireMessage for PlantState {
    const CHANNEL: Channel = Channel::State;
}
impl WireMessage for PilotCommand {
    const CHANNEL: Channel = Channel::Command;
}
impl WireMessage for WindSample {
    const CHANNEL: Channel = Channel::Wind;
}
