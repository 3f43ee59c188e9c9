//! A test aircraft with all the landing's systems: the Cessna 182 of `configs/aircraft` with its
//! propeller replaced by one reversible turbofan on its centerline, ground spoilers and a
//! two-level autobrake, written beside a test's outputs.

use std::path::{Path, PathBuf};

use crate::scenario::Scenario;

/// The systems appended to the Cessna 182's file.
pub(crate) const SYSTEMS: &str = r#"
[[engines]]
name = "center"
kind = "turbofan"
xn_ft = 2.0
yn_ft = 0.0
zn_ft = 0.0
thrust_pitch_deg = 0.0
thrust_yaw_deg = 0.0
thrust_max_lbf = 900.0
thrust_idle_lbf = 60.0
thrust_lapse_per_fps = 0.001
power_max_hp = 0.0
propeller_efficiency = 0.0
spool_up_s = 1.0
spool_down_s = 1.0
reverser = true
reverse_efficiency = 0.5
reverse_deploy_s = 0.3
reverse_rudder_loss = 0.2

[spoilers]
cl_full = -0.4
cd_full = 0.08
cm_full = 0.0
deploy_s = 0.5

[autobrake]
integral_time_s = 1.0
disarm_pedal = 0.9

[[autobrake.levels]]
name = "1"
decel_fps2 = 4.0

[[autobrake.levels]]
name = "2"
decel_fps2 = 7.0
"#;

/// Writes the aircraft into `dir` and returns its path.
pub(crate) fn write(dir: &Path) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let file = std::fs::read_to_string(root.join("configs/aircraft/cessna_182.toml")).unwrap();
    // The file's own [[engines]] (its propeller) come last: everything before them.
    let base = file.split("\n[[engines]]").next().unwrap_or(&file);
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join("cessna_182_engine.toml");
    std::fs::write(&p, format!("{base}{SYSTEMS}")).unwrap();
    p
}

/// A fresh directory for test `name` under the temp dir.
pub(crate) fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rollout-engine-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `configs/scenarios/sgs_1_34_centerline.toml` flown by the aircraft written into `dir`, with
/// `overrides` after it.
pub(crate) fn scenario(dir: &Path, overrides: &[&str]) -> (Scenario, Vec<String>) {
    let ac = write(dir);
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/scenarios/sgs_1_34_centerline.toml");
    let mut o = vec![
        format!("aircraft={}", ac.display()),
        "wind.doublet_fps=0".into(),
    ];
    o.extend(overrides.iter().map(|s| s.to_string()));
    (Scenario::load(&path, &o).unwrap(), o)
}
