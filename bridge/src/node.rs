//! The process's iceoryx2 node: creating it, finding live and dead peer nodes, cleaning up after
//! dead ones, and the errors of doing so.

use iceoryx2::node::{NodeCreationFailure, NodeListFailure, NodeState, NodeView};
use iceoryx2::prelude::*;
use thiserror::Error;

use crate::names::{PROJECT_PREFIX, Role, RunNamespace};

/// Errors of creating and listing nodes.
#[derive(Debug, Error)]
pub enum NodeError {
    /// The generated node name was refused by iceoryx2.
    #[error("invalid iceoryx2 name {name:?}: {reason}")]
    InvalidName {
        /// The refused name.
        name: String,
        /// iceoryx2's reason.
        reason: String,
    },
    /// A live node with this name already exists (second launch of the same namespace).
    #[error("node {name:?} is already running (pid {pid}); refusing to start a second one")]
    AlreadyRunning {
        /// The node name.
        name: String,
        /// The live node's process id.
        pid: i32,
    },
    /// Node creation failed.
    #[error("cannot create node {name:?}")]
    CreateNode {
        /// The node name.
        name: String,
        /// iceoryx2's error.
        #[source]
        source: NodeCreationFailure,
    },
    /// Listing nodes failed.
    #[error("cannot list iceoryx2 nodes")]
    ListNodes(#[source] NodeListFailure),
}

/// Creates the node `rollout-<run_id>-<role>`, refusing with [`NodeError::AlreadyRunning`] if a
/// live node of that name exists. iceoryx2 cleans up stale resources of dead nodes on creation.
/// The check is not atomic; the single-publisher QoS of state and wind backs it up.
///
/// Nodes and ports use the single-threaded `ipc::Service`: create a node and its ports in the
/// thread that uses them.
pub fn create_node(ns: &RunNamespace, role: Role) -> Result<Node<ipc::Service>, NodeError> {
    create_named_node(ns.node_name(role))
}

/// As [`create_node`], for a node named `name` that is not one of a run's roles (the Zenoh
/// bridge's `rollout-<run_id>-zenoh`, say).
pub fn create_named_node(name: String) -> Result<Node<ipc::Service>, NodeError> {
    quiet_transport_logs();
    if let Some(pid) = find_live_node(&name)? {
        return Err(NodeError::AlreadyRunning { name, pid });
    }
    let node_name = NodeName::new(&name).map_err(|e| NodeError::InvalidName {
        name: name.clone(),
        reason: format!("{e:?}"),
    })?;
    let node = NodeBuilder::new()
        .name(&node_name)
        .create::<ipc::Service>()
        .map_err(|source| NodeError::CreateNode { name, source })?;
    tighten_shared_memory();
    crate::termination::catch_termination(&node);
    Ok(node)
}

/// iceoryx2 0.10 creates its machine-wide node-id segment (`/dev/shm/iox2_*.global_mgmt`)
/// readable and writable by everyone (0666); every other file it makes is owner-only. This
/// takes the group and other bits off every `iox2_*` segment this user owns, so the run's
/// shared memory is the owner's alone.
pub fn tighten_shared_memory() {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    // SAFETY: geteuid has no preconditions.
    let me = unsafe { libc::geteuid() };
    let Ok(dir) = std::fs::read_dir("/dev/shm") else {
        return;
    };
    for e in dir.flatten() {
        if !e.file_name().to_string_lossy().starts_with("iox2_") {
            continue;
        }
        if let Ok(md) = e.metadata()
            && md.uid() == me
            && md.mode() & 0o077 != 0
        {
            let mode = md.mode() & 0o700;
            if let Err(err) =
                std::fs::set_permissions(e.path(), std::fs::Permissions::from_mode(mode))
            {
                tracing::warn!("could not restrict {}: {err}", e.path().display());
            }
        }
    }
}

/// Process id of a live node named `name`, if any.
pub fn find_live_node(name: &str) -> Result<Option<i32>, NodeError> {
    quiet_transport_logs();
    let mut found = None;
    Node::<ipc::Service>::list(Config::global_config(), |state| {
        if let NodeState::Alive(view) = &state
            && let Some(details) = view.details()
            && details.name().as_str() == name
        {
            found = Some(details.process_id().value());
            return CallbackProgression::Stop;
        }
        CallbackProgression::Continue
    })
    .map_err(NodeError::ListNodes)?;
    Ok(found)
}

/// True if the node of `role` in `ns` is alive (used to detect a dead or exited peer).
pub fn peer_alive(ns: &RunNamespace, role: Role) -> Result<bool, NodeError> {
    Ok(find_live_node(&ns.node_name(role))?.is_some())
}

/// One node found by [`list_nodes`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeInfo {
    /// Node name.
    pub name: String,
    /// Process id that created it.
    pub pid: i32,
    /// False if the process died without removing its resources.
    pub alive: bool,
}

/// Every live or dead node of `ns` (nodes whose details cannot be read are skipped).
pub fn list_nodes(ns: &RunNamespace) -> Result<Vec<NodeInfo>, NodeError> {
    quiet_transport_logs();
    let prefix = format!("{PROJECT_PREFIX}-{}-", ns.run_id());
    let mut out = Vec::new();
    Node::<ipc::Service>::list(Config::global_config(), |state| {
        let (details, alive) = match &state {
            NodeState::Alive(v) => (v.details(), true),
            NodeState::Dead(v) => (v.details(), false),
            NodeState::Inaccessible(_) | NodeState::Undefined(_) => (&None, false),
        };
        if let Some(d) = details
            && d.name().as_str().starts_with(&prefix)
        {
            out.push(NodeInfo {
                name: d.name().as_str().to_string(),
                pid: d.process_id().value(),
                alive,
            });
        }
        CallbackProgression::Continue
    })
    .map_err(NodeError::ListNodes)?;
    Ok(out)
}

/// Outcome of [`cleanup_dead_nodes`].
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct DeadNodeCleanup {
    /// Names of dead nodes whose stale resources were removed.
    pub removed: Vec<String>,
    /// Dead nodes that could not be cleaned, with iceoryx2's reason.
    pub failed: Vec<(String, String)>,
}

/// Removes the stale shared-memory and file resources of every dead `rollout-*` node (a process
/// that crashed or was killed), and removes it from the services it had opened.
pub fn cleanup_dead_nodes() -> Result<DeadNodeCleanup, NodeError> {
    quiet_transport_logs();
    let mut dead = Vec::new();
    Node::<ipc::Service>::list(Config::global_config(), |state| {
        if let NodeState::Dead(view) = state {
            let name = view
                .details()
                .as_ref()
                .map(|d| d.name().as_str().to_string());
            if let Some(name) = name
                && name.starts_with(&format!("{PROJECT_PREFIX}-"))
            {
                dead.push((name, view));
            }
        }
        CallbackProgression::Continue
    })
    .map_err(NodeError::ListNodes)?;

    let mut report = DeadNodeCleanup::default();
    for (name, view) in dead {
        match view.try_remove_stale_resources() {
            Ok(()) => report.removed.push(name),
            // Another process (a launcher, a starting plant) is cleaning it right now.
            Err(e) if format!("{e:?}").contains("AnotherInstanceIsCleaningUpTheNode") => {}
            Err(e) => report.failed.push((name, format!("{e:?}"))),
        }
    }
    Ok(report)
}

/// Sets iceoryx2's own log level to errors only, unless `IOX2_LOG_LEVEL` says otherwise
/// (its "no config file, using defaults" warning is expected here: the defaults are used).
/// Once per process: every function of this module that reaches iceoryx2 calls it first, so
/// no program needs to (a pilot built on `ipc::answer` alone prints no warning either).
pub fn quiet_transport_logs() {
    static QUIET: std::sync::Once = std::sync::Once::new();
    QUIET.call_once(|| set_log_level_from_env_or(LogLevel::Error));
}
