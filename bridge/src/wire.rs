//! The sealed [`WireMessage`] trait binding each payload type to the channel that carries it.

use core::fmt::Debug;

use crate::messages::{PilotCommand, PlantState, WindSample};
use crate::names::Channel;

mod sealed {
    pub trait Sealed {}
    impl Sealed for crate::messages::PlantState {}
    impl Sealed for crate::messages::PilotCommand {}
    impl Sealed for crate::messages::WindSample {}

    /// What the transport needs of a payload: iceoryx2's `ZeroCopySend` with the `ipc`
    /// feature, nothing without it.
    #[cfg(feature = "ipc")]
    pub use iceoryx2::prelude::ZeroCopySend as Payload;
    /// What the transport needs of a payload: nothing without the `ipc` feature.
    #[cfg(not(feature = "ipc"))]
    pub trait Payload {}
    #[cfg(not(feature = "ipc"))]
    impl<T> Payload for T {}
}

/// A message type bound to its channel. Implemented for the three payload types only (with
/// the `ipc` feature each is also iceoryx2's `ZeroCopySend`).
pub trait WireMessage: sealed::Sealed + sealed::Payload + Copy + Debug + 'static {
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
