//! The wire messages as Zenoh payloads: the very bytes of the `#[repr(C)]` struct
//! (`docs/wire.md`: native byte order, no padding), unchanged, and the tick each answers.

use bridge::WireMessage;
use bridge::messages::{PilotCommand, PlantState, WindSample};

/// The bytes of `msg`, exactly as iceoryx2 carries them in shared memory.
pub fn to_bytes<T: WireMessage>(msg: &T) -> Vec<u8> {
    // SAFETY: every wire message is `#[repr(C)]`, 8-byte aligned and has no implicit padding
    // (checked field by field by `bridge::contract`), so all its bytes are initialised.
    unsafe { std::slice::from_raw_parts((msg as *const T).cast::<u8>(), size_of::<T>()) }.to_vec()
}

/// The message whose bytes are `bytes`, or `None` if the length is not the message's size.
pub fn from_bytes<T: WireMessage>(bytes: &[u8]) -> Option<T> {
    if bytes.len() != size_of::<T>() {
        return None;
    }
    // SAFETY: the length is checked; the wire messages hold only u64, u32 and f64 fields (and
    // arrays of structs of them), for which every bit pattern is a valid value.
    Some(unsafe { std::ptr::read_unaligned(bytes.as_ptr().cast::<T>()) })
}

/// A wire message that answers a state tick (or is one).
pub trait Ticked: WireMessage {
    /// The plant tick the message is, or answers.
    fn tick(&self) -> u64;
}
impl Ticked for PlantState {
    fn tick(&self) -> u64 {
        self.tick
    }
}
impl Ticked for PilotCommand {
    fn tick(&self) -> u64 {
        self.tick
    }
}
impl Ticked for WindSample {
    fn tick(&self) -> u64 {
        self.tick
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_command_comes_back_bit_for_bit_and_a_wrong_length_is_refused() {
        let c = PilotCommand {
            tick: 41,
            seq: 7,
            rudder_rad: -0.125,
            brake_left: f64::NAN,
            pilot_pid: 1234,
            ..PilotCommand::default()
        };
        let b = to_bytes(&c);
        assert_eq!(b.len(), size_of::<PilotCommand>());
        let back: PilotCommand = from_bytes(&b).unwrap();
        assert_eq!(to_bytes(&back), b);
        assert_eq!(back.tick, 41);
        assert!(back.brake_left.is_nan());
        assert!(from_bytes::<PilotCommand>(&b[1..]).is_none());
        assert!(from_bytes::<PlantState>(&b).is_none());
    }
}
