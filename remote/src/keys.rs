//! The Zenoh key expressions of a run, all derived from its run id as the iceoryx2 service
//! names are: the data of a channel travels on the channel's service name itself.

use bridge::{Channel, Role, RunNamespace};

/// The key a channel's samples travel on: its iceoryx2 service name,
/// `rollout/<run_id>/plant/state`, `.../pilot/command`, `.../gust/wind`.
pub fn data(ns: &RunNamespace, channel: Channel) -> String {
    ns.service_name(channel)
}

/// The hello's queryable: `rollout/<run_id>/hello`.
pub fn hello(ns: &RunNamespace) -> String {
    format!("{}/{}/hello", bridge::PROJECT_PREFIX, ns.run_id())
}

/// What the plant's bridge answers hellos on, whatever the run id (so that a remote bridge
/// of another run id is told so, rather than left unanswered): `rollout/*/hello`.
pub const HELLO_ANY_RUN: &str = "rollout/*/hello";

/// Everything alive in a run: `rollout/<run_id>/alive/**`.
pub fn alive_all(ns: &RunNamespace) -> String {
    format!("{}/{}/alive/**", bridge::PROJECT_PREFIX, ns.run_id())
}

/// The liveliness token of a bridge, declared while its session is up:
/// `rollout/<run_id>/alive/bridge/<side>` (side `plant` or `remote`).
pub fn alive_bridge(ns: &RunNamespace, side: &str) -> String {
    format!(
        "{}/{}/alive/bridge/{side}",
        bridge::PROJECT_PREFIX,
        ns.run_id()
    )
}

/// The liveliness token of a remote peer process, declared by its host's bridge while the
/// process's iceoryx2 node is alive: `rollout/<run_id>/alive/peer/<role>`.
pub fn alive_peer(ns: &RunNamespace, role: Role) -> String {
    format!(
        "{}/{}/alive/peer/{}",
        bridge::PROJECT_PREFIX,
        ns.run_id(),
        role.as_str()
    )
}

/// What a liveliness key of the run names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Alive {
    /// A bridge of the given side (`true`: the remote side).
    Bridge {
        /// Whether it is the remote side's bridge.
        remote: bool,
    },
    /// A remote peer process.
    Peer(Role),
}

/// Parses a liveliness key of `ns` (`None` for any other key).
pub fn parse_alive(ns: &RunNamespace, key: &str) -> Option<Alive> {
    let prefix = format!("{}/{}/alive/", bridge::PROJECT_PREFIX, ns.run_id());
    match key.strip_prefix(&prefix)? {
        "bridge/remote" => Some(Alive::Bridge { remote: true }),
        "bridge/plant" => Some(Alive::Bridge { remote: false }),
        "peer/pilot" => Some(Alive::Peer(Role::Pilot)),
        "peer/gust" => Some(Alive::Peer(Role::Gust)),
        _ => None,
    }
}

/// The channel a remote peer of `role` publishes on.
pub fn channel_of(role: Role) -> Option<Channel> {
    match role {
        Role::Pilot => Some(Channel::Command),
        Role::Gust => Some(Channel::Wind),
        Role::Plant | Role::Monitor => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_follow_the_run_id_and_parse_back() {
        let ns = RunNamespace::new("r1").unwrap();
        assert_eq!(data(&ns, Channel::Command), "rollout/r1/pilot/command");
        assert_eq!(hello(&ns), "rollout/r1/hello");
        for (k, a) in [
            (alive_bridge(&ns, "remote"), Alive::Bridge { remote: true }),
            (alive_bridge(&ns, "plant"), Alive::Bridge { remote: false }),
            (alive_peer(&ns, Role::Pilot), Alive::Peer(Role::Pilot)),
            (alive_peer(&ns, Role::Gust), Alive::Peer(Role::Gust)),
        ] {
            assert_eq!(parse_alive(&ns, &k), Some(a), "{k}");
        }
        let other = RunNamespace::new("r2").unwrap();
        assert_eq!(parse_alive(&other, &alive_peer(&ns, Role::Pilot)), None);
    }
}
