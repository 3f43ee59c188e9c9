//! The landing's systems as written in the aircraft file: engines (`[[engines]]`), ground
//! spoilers (`[spoilers]`) and the autobrake (`[autobrake]`), each optional, each key with its
//! unit and range. Checked and converted by [`crate::engine`], [`crate::spoilers`] and
//! [`crate::autobrake`].

use crate::config::{Kind, num};

use super::table::file_table;

pub use crate::controls::MAX_ENGINES;

/// The most autobrake levels an aircraft may have.
pub const MAX_AUTOBRAKE_LEVELS: usize = 8;

file_table! {
    /// One engine as written (`[[engines]]`): where its thrust acts, along which line, how much
    /// from idle to maximum, how fast it spools, and its reverser.
    pub struct EngineFile;
    /// Schema of one `[[engines]]` entry.
    pub static ENGINE_SCHEMA;
    {
        /// A short name, used by reports and by the scenario's `[failures]` (`left`, `2`, ...).
        pub name: String = Kind::Str { choices: &[] },
        /// `turbofan` (net thrust falls linearly with airspeed, ram drag) or `propeller`
        /// (thrust from the static value toward `efficiency power / V`).
        pub kind: String = Kind::Str { choices: &["turbofan", "propeller"] },
        /// Station of the thrust's point of action ahead of the c.g., ft.
        pub xn_ft: f64 = num(-500.0, 500.0, "ft"),
        /// Station right of the c.g., ft.
        pub yn_ft: f64 = num(-500.0, 500.0, "ft"),
        /// Station below the c.g., ft.
        pub zn_ft: f64 = num(-50.0, 50.0, "ft"),
        /// Thrust line's inclination above the body X axis, deg (positive: thrust tilted up).
        pub thrust_pitch_deg: f64 = num(-20.0, 20.0, "deg"),
        /// Thrust line's angle toward the right of the body X axis, deg (toe-out positive on a
        /// right engine).
        pub thrust_yaw_deg: f64 = num(-20.0, 20.0, "deg"),
        /// Static sea-level thrust at the maximum power lever, lbf.
        pub thrust_max_lbf: f64 = num(1.0, 2e5, "lbf"),
        /// Static sea-level thrust at idle, lbf.
        pub thrust_idle_lbf: f64 = num(0.0, 2e5, "lbf"),
        /// Turbofan: the fraction of net thrust lost per ft/s of airspeed (ram drag,
        /// `T = G (1 - k V)`); 0 for a propeller.
        pub thrust_lapse_per_fps: f64 = num(0.0, 0.01, "per ft/s"),
        /// Propeller: shaft power at the maximum power lever, hp (0 for a turbofan).
        pub power_max_hp: f64 = num(0.0, 2e4, "hp"),
        /// Propeller: propulsive efficiency at speed (0 for a turbofan).
        pub propeller_efficiency: f64 = num(0.0, 1.0, ""),
        /// Time for the spool to run from idle to maximum at its acceleration limit, s (the
        /// spool speed moves at a constant rate; the thrust above idle goes as its square).
        pub spool_up_s: f64 = num(0.01, 60.0, "s"),
        /// Time for the spool to run down from maximum to idle, s.
        pub spool_down_s: f64 = num(0.01, 60.0, "s"),
        /// Whether the engine has a reverser (a thrust reverser or a reversing propeller).
        pub reverser: bool = Kind::Bool,
        /// Reverser: the fraction of the gross thrust turned forward, 0..1 (0 without one).
        pub reverse_efficiency: f64 = num(0.0, 1.0, ""),
        /// Reverser: time to deploy or stow, s (0 without one).
        pub reverse_deploy_s: f64 = num(0.0, 30.0, "s"),
        /// Reverser: the fraction of the rudder's effectiveness this engine's efflux takes away
        /// at full reverse, 0..1 (0 without one); the engines' losses add, at most 1.
        pub reverse_rudder_loss: f64 = num(0.0, 1.0, ""),
    }
}

file_table! {
    /// Ground spoilers as written (`[spoilers]`): their aerodynamic increments at full
    /// deployment and their travel time.
    pub struct SpoilersFile;
    /// Schema of the `[spoilers]` table.
    pub static SPOILERS_SCHEMA;
    {
        /// Lift coefficient change at full deployment (negative: the spoilers dump lift).
        pub cl_full: f64 = num(-3.0, 0.0, ""),
        /// Drag coefficient change at full deployment.
        pub cd_full: f64 = num(0.0, 1.0, ""),
        /// Pitching-moment coefficient change at full deployment.
        pub cm_full: f64 = num(-1.0, 1.0, ""),
        /// Time from retracted to fully deployed, s.
        pub deploy_s: f64 = num(0.01, 30.0, "s"),
    }
}

file_table! {
    /// One autobrake level as written (`[[autobrake.levels]]`).
    pub struct AutobrakeLevelFile;
    /// Schema of one `[[autobrake.levels]]` entry.
    pub static AUTOBRAKE_LEVEL_SCHEMA;
    {
        /// The selector's label (`1`, `2`, `3`, `max`).
        pub name: String = Kind::Str { choices: &[] },
        /// Deceleration the autobrake holds, ft/s^2.
        pub decel_fps2: f64 = num(0.1, 32.0, "ft/s^2"),
    }
}

file_table! {
    /// The autobrake as written (`[autobrake]`): its levels, selected by number (1 the first)
    /// in the pilot's command, and its control loop's time constant.
    pub struct AutobrakeFile;
    /// Schema of the `[autobrake]` table.
    pub static AUTOBRAKE_SCHEMA;
    {
        /// Integral time of the deceleration loop, s.
        pub integral_time_s: f64 = num(0.05, 10.0, "s"),
        /// A pilot's pedal above this fraction disarms the autobrake.
        pub disarm_pedal: f64 = num(0.0, 1.0, ""),
        /// The levels, in selector order.
        pub levels: Vec<AutobrakeLevelFile> = Kind::TableArray {
            schema: &AUTOBRAKE_LEVEL_SCHEMA,
            min_len: 1,
            max_len: MAX_AUTOBRAKE_LEVELS,
        },
    }
}
