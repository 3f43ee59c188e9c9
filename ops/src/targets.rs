//! The timing targets the bench and soak reports check (one place, so both quote the same).

/// Tick lateness p99 of the plant within this factor of the bare loop's.
pub const TARGET_LATENESS_RATIO: f64 = 1.2;
/// Real-time loop latency p50 within this factor of the bare iceoryx2 ping-pong's.
pub const TARGET_LOOP_LATENCY_RATIO: f64 = 1.5;
/// The real-time publish phase's p50 over the bare publish to the same subscribers (`rollout
/// clockprobe`'s `publish_floor_us`) in the same pass, at most.
pub const TARGET_PUBLISH_RATIO: f64 = 1.2;
/// Per-tick cost p50 at most the tick's step phase p50 plus the bare publish's p50 plus this
/// margin, us (the rest of the tick: the state, the receive and the record).
pub const TARGET_COMPUTE_MARGIN_US: f64 = 5.0;
/// Per-tick cost p50 within this factor of one in-process RK4 step.
pub const TARGET_COMPUTE_RATIO: f64 = 20.0;
/// CPU share of the pilot and of the gust below this fraction.
pub const TARGET_PEER_CPU_SHARE: f64 = 0.05;
/// Lockstep steps/s at least this fraction of the lockstep chain's rounds/s.
pub const TARGET_LOCKSTEP_RATIO: f64 = 0.8;
