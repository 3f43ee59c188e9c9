//! The hello the two bridges exchange on connect: what must be the same on both hosts for the
//! run to mean one thing (scenario with its overrides, wire contract, run id, mode, the roles
//! carried), and the differences named when it is not.

use std::path::{Path, PathBuf};

use bridge::Channel;
use serde::{Deserialize, Serialize};

use crate::RemoteError;

/// Version of the hello itself (the layout of [`Hello`] and [`HelloReply`]).
pub const HELLO_VERSION: u32 = 1;

/// One side's account of the run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Hello {
    /// [`HELLO_VERSION`].
    pub hello_version: u32,
    /// The run id.
    pub run_id: String,
    /// The wire contract: each channel's type name and size ([`wire_version`]).
    pub wire: String,
    /// Digest of the loaded scenario with its overrides ([`scenario_digest`]).
    pub scenario_digest: String,
    /// The scenario's name, for the messages.
    pub scenario: String,
    /// `realtime` or `lockstep`.
    pub mode: String,
    /// The roles the remote host runs (`pilot`, `gust`), sorted.
    pub roles: Vec<String>,
    /// The bridge's crate version.
    pub version: String,
}

/// The plant side's answer to a hello.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct HelloReply {
    /// Whether the remote side may carry the run.
    pub accepted: bool,
    /// What differs (empty when accepted).
    pub differences: Vec<String>,
    /// The session token the remote side attaches to every message it sends (0 if refused).
    pub token: u64,
    /// The plant side's own hello.
    pub plant: Hello,
}

/// The wire contract as one string: every channel's type name and size in bytes.
pub fn wire_version() -> String {
    Channel::ALL
        .iter()
        .map(|c| {
            let size = match c {
                Channel::State => size_of::<bridge::messages::PlantState>(),
                Channel::Command => size_of::<bridge::messages::PilotCommand>(),
                Channel::Wind => size_of::<bridge::messages::WindSample>(),
            };
            format!("{}/{size}", c.type_name())
        })
        .collect::<Vec<_>>()
        .join(",")
}

/// FNV-1a, 64 bits: a digest to tell two loaded scenarios apart (not a security measure).
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Whether an override is one host's own business, left out of the digest: its supervision
/// (`processes.*`: which program, restart policies) and its scheduling (`realtime.*`).
pub fn host_local(set: &str) -> bool {
    set.starts_with("processes.") || set.starts_with("realtime.")
}

/// Digest of the scenario at `path` loaded with the overrides `sets` as every process of the
/// run loads it (`Scenario::load`, then the pilot file with its `pilot.` overrides): the values,
/// not the files' paths, so the same scenario in another checkout digests the same. The
/// [`host_local`] overrides are left out (both hosts still load the same file).
pub fn scenario_digest(path: &Path, sets: &[String]) -> Result<(String, String), RemoteError> {
    let run_sets: Vec<String> = sets.iter().filter(|s| !host_local(s)).cloned().collect();
    // Loaded with every override first, so a bad one is still refused.
    runtime::scenario::Scenario::load(path, sets)?;
    let mut sc = runtime::scenario::Scenario::load(path, &run_sets)?;
    let pilot = pilot_model::PilotConfig::load(&sc.pilot_path, &sc.pilot_overrides)?;
    let name = sc.name.clone();
    sc.path = PathBuf::new();
    sc.aircraft_path = PathBuf::new();
    sc.pilot_path = PathBuf::new();
    let text = format!("{sc:?}\n{pilot:?}");
    Ok((format!("{:016x}", fnv1a64(text.as_bytes())), name))
}

impl Hello {
    /// This side's hello for a run.
    pub fn new(
        run_id: &str,
        (scenario_digest, scenario): (String, String),
        mode: &str,
        roles: &[bridge::Role],
    ) -> Self {
        let mut roles: Vec<String> = roles.iter().map(|r| r.as_str().to_string()).collect();
        roles.sort();
        roles.dedup();
        Hello {
            hello_version: HELLO_VERSION,
            run_id: run_id.to_string(),
            wire: wire_version(),
            scenario_digest,
            scenario,
            mode: mode.to_string(),
            roles,
            version: env!("CARGO_PKG_VERSION").to_string(),
        }
    }

    /// What differs between the plant side's hello (`self`) and the remote side's, each named
    /// with both values; empty if they agree.
    pub fn differences(&self, remote: &Hello) -> Vec<String> {
        let mut d = Vec::new();
        let mut cmp = |what: &str, plant: &str, here: &str| {
            if plant != here {
                d.push(format!(
                    "{what} differs (plant side {plant:?}, remote side {here:?})"
                ));
            }
        };
        cmp(
            "hello version",
            &self.hello_version.to_string(),
            &remote.hello_version.to_string(),
        );
        cmp("run id", &self.run_id, &remote.run_id);
        cmp("wire contract version", &self.wire, &remote.wire);
        cmp(
            "scenario digest (the scenario with its overrides)",
            &format!("{} of {}", self.scenario_digest, self.scenario),
            &format!("{} of {}", remote.scenario_digest, remote.scenario),
        );
        cmp("mode", &self.mode, &remote.mode);
        cmp(
            "remote roles",
            &self.roles.join(","),
            &remote.roles.join(","),
        );
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../configs/scenarios/sgs_1_34_bank_into_swerve.toml")
    }

    #[test]
    fn the_digest_follows_the_overrides_and_not_the_path() {
        let a = scenario_digest(&scenario(), &[]).unwrap();
        let same = scenario_digest(&scenario().canonicalize().unwrap(), &[]).unwrap();
        let b = scenario_digest(&scenario(), &["pilot.swerve.enabled=false".into()]).unwrap();
        let c = scenario_digest(&scenario(), &["wind.crosswind_fps=10".into()]).unwrap();
        assert_eq!(a, same);
        assert_ne!(a.0, b.0);
        assert_ne!(a.0, c.0);
        assert_ne!(b.0, c.0);
        let restart =
            scenario_digest(&scenario(), &["processes.pilot_restart=on-failure".into()]).unwrap();
        assert_eq!(a, restart, "a host's restart policy is its own");
    }

    #[test]
    fn every_difference_is_named_with_both_values() {
        let plant = Hello::new(
            "r1",
            ("aa".into(), "s".into()),
            "lockstep",
            &[bridge::Role::Pilot],
        );
        assert!(plant.differences(&plant.clone()).is_empty());
        let mut remote = plant.clone();
        remote.run_id = "r2".into();
        remote.scenario_digest = "bb".into();
        remote.wire = "other".into();
        let d = plant.differences(&remote);
        assert_eq!(d.len(), 3, "{d:?}");
        assert!(d[0].contains("run id") && d[0].contains("\"r1\"") && d[0].contains("\"r2\""));
        assert!(d[1].contains("wire contract"));
        assert!(d[2].contains("scenario digest") && d[2].contains("bb"));
    }
}
