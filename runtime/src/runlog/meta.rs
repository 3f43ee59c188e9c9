//! The run's metadata: what each file of the log carries in its metadata records (the log
//! format, the mode, the overrides, the fault policy, the three files as run, the real-time
//! settings), written by [`RunMeta::of`] and read back by [`parse_meta`].

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::error::RunLogError;
use super::format::FORMAT_VERSION;
use crate::faults::Fallback;

/// How a run was run, as the log's metadata keeps it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunMeta {
    /// `in-process`, `lockstep` or `realtime`.
    pub mode: String,
    /// The `--set` overrides, in order.
    pub overrides: Vec<String>,
    /// The scenario file and its text.
    pub scenario: (PathBuf, String),
    /// The aircraft file and its text.
    pub aircraft: (PathBuf, String),
    /// The pilot file and its text.
    pub pilot: (PathBuf, String),
    /// The fault policy's staleness limit, ticks.
    pub stale_ticks: u64,
    /// The fault policy's fallback.
    pub fallback: Fallback,
    /// The `[realtime]` table and the process options, as JSON.
    pub realtime: Value,
    /// The crate version that wrote the log.
    pub crate_version: String,
    /// Whether the state channels keep every tick (else the row rate).
    pub states_every_tick: bool,
    /// Ticks per file of the log ([`super::segment::segment_path`]).
    pub segment_ticks: u64,
    /// What every file of one run's log carries alike (the writer's pid and start time), so
    /// that a file of another run is never read as one of its segments.
    pub run_nonce: String,
}

impl RunMeta {
    /// The metadata of a run of `sc` with `overrides`: the three files read as they are now.
    pub fn of(
        sc: &crate::scenario::Scenario,
        overrides: &[String],
        mode: &str,
        stale_ticks: u64,
        fallback: Fallback,
        realtime: Value,
    ) -> Result<Self, RunLogError> {
        let read = |p: &Path| {
            std::fs::read_to_string(p)
                .map(|t| (p.to_path_buf(), t))
                .map_err(|source| RunLogError::Io {
                    path: p.to_path_buf(),
                    source,
                })
        };
        Ok(RunMeta {
            mode: mode.into(),
            overrides: overrides.to_vec(),
            scenario: read(&sc.path)?,
            aircraft: read(&sc.aircraft_path)?,
            pilot: read(&sc.pilot_path)?,
            stale_ticks,
            fallback,
            realtime,
            crate_version: env!("CARGO_PKG_VERSION").into(),
            states_every_tick: sc.run_log_states_every_tick,
            segment_ticks: ((sc.run_log_segment_s / sc.dt_s).round() as u64).max(1),
            run_nonce: format!(
                "{}-{}",
                std::process::id(),
                std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map(|d| d.as_nanos())
                    .unwrap_or(0)
            ),
        })
    }

    /// The metadata records of segment `segment`, whose first tick is `first_tick`.
    pub(super) fn records(
        &self,
        segment: u32,
        first_tick: u64,
    ) -> Vec<(String, BTreeMap<String, String>)> {
        let map = |kv: &[(&str, String)]| -> BTreeMap<String, String> {
            kv.iter().map(|(k, v)| (k.to_string(), v.clone())).collect()
        };
        let file = |(p, t): &(PathBuf, String)| {
            map(&[("path", p.display().to_string()), ("text", t.clone())])
        };
        vec![
            (
                "rollout".into(),
                map(&[
                    ("format_version", FORMAT_VERSION.to_string()),
                    ("crate_version", self.crate_version.clone()),
                    ("mode", self.mode.clone()),
                    (
                        "overrides",
                        serde_json::to_string(&self.overrides).unwrap_or_default(),
                    ),
                    ("stale_ticks", self.stale_ticks.to_string()),
                    ("fallback", self.fallback.as_str().into()),
                    (
                        "states",
                        if self.states_every_tick {
                            "ticks"
                        } else {
                            "rows"
                        }
                        .into(),
                    ),
                    ("segment_ticks", self.segment_ticks.to_string()),
                    ("run_nonce", self.run_nonce.clone()),
                    ("segment", segment.to_string()),
                    ("segment_first_tick", first_tick.to_string()),
                ]),
            ),
            ("scenario".into(), file(&self.scenario)),
            ("aircraft".into(), file(&self.aircraft)),
            ("pilot".into(), file(&self.pilot)),
            (
                "realtime".into(),
                map(&[("json", self.realtime.to_string())]),
            ),
        ]
    }
}

/// The run's metadata from a file's metadata records (`p` names the file in errors); refuses
/// another layout version and a record missing or malformed.
pub(super) fn parse_meta(
    p: &Path,
    meta: &BTreeMap<String, BTreeMap<String, String>>,
) -> Result<RunMeta, RunLogError> {
    let missing = |what: &str| RunLogError::Incomplete {
        path: p.to_path_buf(),
        problem: format!("the run log has no {what} metadata"),
    };
    let rollout = meta.get("rollout").ok_or_else(|| missing("`rollout`"))?;
    let get = |m: &BTreeMap<String, String>, k: &str, of: &str| {
        m.get(k)
            .cloned()
            .ok_or_else(|| missing(&format!("`{of}.{k}`")))
    };
    let version = get(rollout, "format_version", "rollout")?;
    let crate_version = rollout.get("crate_version").cloned().unwrap_or_default();
    if version != FORMAT_VERSION.to_string() {
        return Err(RunLogError::Version {
            path: p.to_path_buf(),
            found: version,
            crate_version,
        });
    }
    let bad = |what: &str, e: String| RunLogError::Incomplete {
        path: p.to_path_buf(),
        problem: format!("metadata `{what}`: {e}"),
    };
    let file = |name: &str| -> Result<(PathBuf, String), RunLogError> {
        let m = meta
            .get(name)
            .ok_or_else(|| missing(&format!("`{name}`")))?;
        Ok((PathBuf::from(get(m, "path", name)?), get(m, "text", name)?))
    };
    let overrides: Vec<String> = serde_json::from_str(&get(rollout, "overrides", "rollout")?)
        .map_err(|e| bad("rollout.overrides", e.to_string()))?;
    let stale_ticks = get(rollout, "stale_ticks", "rollout")?
        .parse()
        .map_err(|e: std::num::ParseIntError| bad("rollout.stale_ticks", e.to_string()))?;
    let fallback: Fallback = get(rollout, "fallback", "rollout")?
        .parse()
        .map_err(|e: crate::faults::UnknownFallback| bad("rollout.fallback", e.to_string()))?;
    let realtime = meta
        .get("realtime")
        .and_then(|m| m.get("json"))
        .and_then(|t| serde_json::from_str(t).ok())
        .unwrap_or(Value::Null);
    Ok(RunMeta {
        mode: get(rollout, "mode", "rollout")?,
        overrides,
        scenario: file("scenario")?,
        aircraft: file("aircraft")?,
        pilot: file("pilot")?,
        stale_ticks,
        fallback,
        realtime,
        crate_version,
        states_every_tick: rollout.get("states").is_some_and(|s| s == "ticks"),
        segment_ticks: get(rollout, "segment_ticks", "rollout")?
            .parse()
            .map_err(|e: std::num::ParseIntError| bad("rollout.segment_ticks", e.to_string()))?,
        run_nonce: get(rollout, "run_nonce", "rollout")?,
    })
}
