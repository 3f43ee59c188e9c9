//! An answer (a pilot command, a wind sample) as the plant took it: what the tick loop and its
//! statistics share.

/// An answer and when the plant took it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrived<T> {
    /// The answer.
    pub msg: T,
    /// The plant's `CLOCK_MONOTONIC` when it took the answer, ns (0: not timed, in process).
    pub received_ns: u64,
}
