//! What a file of the run log is: its MCAP profile, its layout version, the size of its chunks
//! and its topics.

/// The MCAP profile of a rollout run log.
pub const PROFILE: &str = "rollout";

/// The version of the log's layout; a reader refuses any other. 2: each `/plant/state` wheel
/// carries `omega_radps`, `slip_ratio` and `brake_torque_lbf_ft` (`rollout::WheelState::v2`).
/// 3: `/inputs` and `/pilot/command` carry the center brake, the power and reverse levers, the
/// spoiler lever and arming and the autobrake selector (`rollout::PilotCommand::v3`), and
/// `/plant/state` the landing's systems and each engine (`rollout::PlantState::v4`). Still 3 for
/// `rollout::PlantState::v5` (20 wheel slots instead of 8): `/plant/state` holds the
/// `wheel_count` valid wheels, not the slots, so its records are unchanged.
pub const FORMAT_VERSION: u32 = 3;

/// Uncompressed bytes per chunk: what a killed plant loses at most (besides the file buffer).
pub const CHUNK_BYTES: u64 = 256 * 1024;

/// Topic of the per-tick inputs.
pub const TOPIC_INPUTS: &str = "/inputs";

/// Topic of the commands as they arrived.
pub const TOPIC_COMMAND: &str = "/pilot/command";

/// Topic of the wind samples as they arrived.
pub const TOPIC_WIND: &str = "/gust/wind";

/// Topic of the plant state.
pub const TOPIC_STATE: &str = "/plant/state";

/// Topic of the aircraft pose (`foxglove.PoseInFrame`).
pub const TOPIC_POSE: &str = "/plant/pose";

/// Topic of the fault records and episodes.
pub const TOPIC_EVENTS: &str = "/events";

/// Topic of the end-of-run record.
pub const TOPIC_END: &str = "/run/end";
