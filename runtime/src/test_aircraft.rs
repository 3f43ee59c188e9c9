//! A test aircraft with all the landing's systems: the Cessna 182 of `configs/aircraft` with its
//! propeller replaced by one reversible turbofan on its centerline, ground spoilers and a
//! two-level autobrake, written beside a test's outputs.

use std::path::{Path, PathBuf};

use crate::scenario::Scenario;

/// The systems appended to the Cessna 182's file (the cross-process tests' own aircraft too).
pub(crate) const SYSTEMS: &str = include_str!("../../tests/fixtures/engine_systems.toml");

/// Writes the aircraft into `dir` and returns its path.
pub(crate) fn write(dir: &Path) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let file = std::fs::read_to_string(root.join("configs/aircraft/cessna_182.toml")).unwrap();
    // The file's own [[engines]] (its propeller) come last: everything before them.
    let base = file.split("\n[[engines]]").next().unwrap_or(&file);
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join("cessna_182_engine.toml");
    std::fs::write(&p, format!("{base}\n{SYSTEMS}")).unwrap();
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
