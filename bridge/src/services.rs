//! Service names, QoS and the port helpers every process uses to connect.
//!
//! # Names
//! A run lives in a [`RunNamespace`]. Its three data channels are publish-subscribe services
//! `rollout/<run_id>/plant/state`, `rollout/<run_id>/pilot/command` and
//! `rollout/<run_id>/gust/wind`; each is paired with an event service of the same name plus
//! `/event` that wakes readers. Node names are `rollout-<run_id>-<role>`.
//!
//! # QoS and overflow
//! All QoS lives in [`ChannelQos`] consts ([`STATE_QOS`], [`COMMAND_QOS`], [`WIND_QOS`]), applied
//! by every helper on create and required (as minimums) on open, so the first process to arrive
//! fixes them and a peer with different settings is refused.
//!
//! Safe overflow is **disabled** on every service. In iceoryx2 0.10 the per-publisher
//! [`BackpressureStrategy`] only takes effect when the service does not overflow; with safe
//! overflow on, a full subscriber buffer always silently drops its oldest sample, and the
//! choice would be service-wide. With it off, each sending process picks a [`DeliveryMode`]:
//! * [`DeliveryMode::RealTime`] — `DiscardData`: a sample for a subscriber whose buffer is full is
//!   dropped for that subscriber only; the sender never blocks (the plant's real-time loop).
//! * [`DeliveryMode::Lockstep`] — `RetryUntilDelivered`: the sender waits until the reader frees
//!   a slot, for at most [`LOCKSTEP_DELIVERY_TIMEOUT`], then fails with
//!   [`BridgeError::DeliveryTimeout`] instead of hanging on a stuck peer.
//!
//! A full buffer therefore keeps the *oldest* unread samples; readers should drain their buffer
//! every cycle (see [`Receiver::recv_latest`]). Buffers hold 512 samples, i.e. 512 ms at 1 kHz.
//!
//! Nodes and ports use the single-threaded `ipc::Service`: create a node and its ports in the
//! thread that uses them.

use core::fmt::Debug;
use core::time::Duration;

use iceoryx2::node::{NodeCreationFailure, NodeListFailure, NodeState, NodeView};
use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::port::notifier::{Notifier, NotifierNotifyError};
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::port::{BackpressureAction, BackpressureInfo, LoanError, ReceiveError, SendError};
use iceoryx2::prelude::*;
use iceoryx2::service::builder::event::{EventOpenError, EventOpenOrCreateError};
use iceoryx2::service::builder::publish_subscribe::{
    PublishSubscribeOpenError, PublishSubscribeOpenOrCreateError,
};
use iceoryx2::service::port_factory::{
    event as event_factory, publish_subscribe as pubsub_factory,
};
use thiserror::Error;

use crate::messages::{PilotCommand, PlantState, WindSample};

/// First component of every service name and node name of this project.
pub const PROJECT_PREFIX: &str = "rollout";
/// Maximum length of a run id.
pub const RUN_ID_MAX_LEN: usize = 32;

/// Samples a publisher may hold loaned (unsent) at once.
pub const PUBLISHER_MAX_LOANED_SAMPLES: usize = 2;
/// How long a [`DeliveryMode::Lockstep`] send waits for a full subscriber buffer to drain.
pub const LOCKSTEP_DELIVERY_TIMEOUT: Duration = Duration::from_secs(10);
/// Largest event id accepted by the paired event services.
pub const EVENT_ID_MAX_VALUE: usize = 15;
/// Event id a sender emits after each sample ("new data").
pub const SAMPLE_EVENT_ID: usize = 1;
/// Event id iceoryx2 emits when a peer's notifier is dropped (clean shutdown).
pub const NOTIFIER_DROPPED_EVENT_ID: usize = 2;
/// Event id iceoryx2 emits when a peer's notifier is found dead during dead-node cleanup.
pub const NOTIFIER_DEAD_EVENT_ID: usize = 3;

/// QoS of one channel: its publish-subscribe service and its paired event service.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChannelQos {
    /// Maximum publishers on the data service.
    pub max_publishers: usize,
    /// Maximum subscribers on the data service.
    pub max_subscribers: usize,
    /// Maximum nodes that may open the data service.
    pub max_nodes: usize,
    /// Samples each subscriber buffers before the publisher's [`DeliveryMode`] applies.
    pub subscriber_max_buffer_size: usize,
    /// Samples a subscriber may hold (received, not yet dropped) at once.
    pub subscriber_max_borrowed_samples: usize,
    /// Last samples a newly connected subscriber receives on connection.
    pub history_size: usize,
    /// iceoryx2 safe overflow (always `false`, see the module docs).
    pub enable_safe_overflow: bool,
    /// Maximum listeners on the event service.
    pub event_max_listeners: usize,
    /// Maximum notifiers on the event service.
    pub event_max_notifiers: usize,
    /// Maximum nodes that may open the event service.
    pub event_max_nodes: usize,
}

/// QoS of `plant/state`: one plant; pilot, gust and monitors read. History 1 lets a late
/// reader get the current state.
pub const STATE_QOS: ChannelQos = ChannelQos {
    max_publishers: 1,
    max_subscribers: 8,
    max_nodes: 16,
    subscriber_max_buffer_size: 512,
    subscriber_max_borrowed_samples: 2,
    history_size: 1,
    enable_safe_overflow: false,
    event_max_listeners: 8,
    event_max_notifiers: 1,
    event_max_nodes: 16,
};

/// QoS of `pilot/command`: up to two command sources; the plant and monitors read. No
/// history: a stale command is never replayed.
pub const COMMAND_QOS: ChannelQos = ChannelQos {
    max_publishers: 2,
    max_subscribers: 4,
    max_nodes: 16,
    subscriber_max_buffer_size: 512,
    subscriber_max_borrowed_samples: 2,
    history_size: 0,
    enable_safe_overflow: false,
    event_max_listeners: 4,
    event_max_notifiers: 2,
    event_max_nodes: 16,
};

/// QoS of `gust/wind`: one gust process; the plant and monitors read. No history.
pub const WIND_QOS: ChannelQos = ChannelQos {
    max_publishers: 1,
    max_subscribers: 4,
    max_nodes: 16,
    subscriber_max_buffer_size: 512,
    subscriber_max_borrowed_samples: 2,
    history_size: 0,
    enable_safe_overflow: false,
    event_max_listeners: 4,
    event_max_notifiers: 1,
    event_max_nodes: 16,
};

/// One of the three data channels of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// [`PlantState`] from the plant, once per tick.
    State,
    /// [`PilotCommand`] from the pilot, answering a state tick.
    Command,
    /// [`WindSample`] from the gust process, answering a state tick.
    Wind,
}

impl Channel {
    /// Every channel.
    pub const ALL: [Channel; 3] = [Channel::State, Channel::Command, Channel::Wind];

    /// Name suffix after `rollout/<run_id>/`.
    pub const fn path(self) -> &'static str {
        match self {
            Channel::State => "plant/state",
            Channel::Command => "pilot/command",
            Channel::Wind => "gust/wind",
        }
    }

    /// The channel's QoS.
    pub const fn qos(self) -> &'static ChannelQos {
        match self {
            Channel::State => &STATE_QOS,
            Channel::Command => &COMMAND_QOS,
            Channel::Wind => &WIND_QOS,
        }
    }

    /// iceoryx2 type name of the channel's payload.
    pub fn type_name(self) -> &'static str {
        // SAFETY: `type_name` only returns the static string set by `#[type_name]`.
        unsafe {
            match self {
                Channel::State => <PlantState as ZeroCopySend>::type_name(),
                Channel::Command => <PilotCommand as ZeroCopySend>::type_name(),
                Channel::Wind => <WindSample as ZeroCopySend>::type_name(),
            }
        }
    }
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for crate::messages::PlantState {}
    impl Sealed for crate::messages::PilotCommand {}
    impl Sealed for crate::messages::WindSample {}
}

/// A message type bound to its channel. Implemented for the three payload types only.
pub trait WireMessage: sealed::Sealed + Copy + Debug + ZeroCopySend + 'static {
    /// The channel carrying this type.
    const CHANNEL: Channel;
}
impl WireMessage for PlantState {
    const CHANNEL: Channel = Channel::State;
}
impl WireMessage for PilotCommand {
    const CHANNEL: Channel = Channel::Command;
}
impl WireMessage for WindSample {
    const CHANNEL: Channel = Channel::Wind;
}

/// Process role; fixes the node name `rollout-<run_id>-<role>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Role {
    /// The physics plant (publishes state).
    Plant,
    /// The pilot model (publishes commands).
    Pilot,
    /// The gust/wind generator (publishes wind).
    Gust,
    /// An observer such as the CLI recorder (reads only).
    Monitor,
}

impl Role {
    /// Lower-case role name used in node names.
    pub const fn as_str(self) -> &'static str {
        match self {
            Role::Plant => "plant",
            Role::Pilot => "pilot",
            Role::Gust => "gust",
            Role::Monitor => "monitor",
        }
    }
}

/// Invalid run id.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum NamespaceError {
    /// The run id is empty.
    #[error("run id is empty; expected 1..=32 characters from [A-Za-z0-9_-]")]
    Empty,
    /// The run id is longer than [`RUN_ID_MAX_LEN`].
    #[error("run id {run_id:?} has {len} characters; at most 32 are allowed")]
    TooLong {
        /// The rejected run id.
        run_id: String,
        /// Its length in characters.
        len: usize,
    },
    /// The run id contains a character outside `[A-Za-z0-9_-]`.
    #[error("run id {run_id:?} contains {ch:?} at index {index}; only [A-Za-z0-9_-] is allowed")]
    InvalidChar {
        /// The rejected run id.
        run_id: String,
        /// The first offending character.
        ch: char,
        /// Its character index.
        index: usize,
    },
}

/// A validated run id: 1..=32 characters from `[A-Za-z0-9_-]`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct RunNamespace {
    run_id: String,
}

impl RunNamespace {
    /// Validates `run_id`.
    pub fn new(run_id: &str) -> Result<Self, NamespaceError> {
        let len = run_id.chars().count();
        if len == 0 {
            return Err(NamespaceError::Empty);
        }
        if let Some((index, ch)) = run_id
            .chars()
            .enumerate()
            .find(|(_, c)| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '-'))
        {
            return Err(NamespaceError::InvalidChar {
                run_id: run_id.to_string(),
                ch,
                index,
            });
        }
        if len > RUN_ID_MAX_LEN {
            return Err(NamespaceError::TooLong {
                run_id: run_id.to_string(),
                len,
            });
        }
        Ok(Self {
            run_id: run_id.to_string(),
        })
    }

    /// The run id.
    pub fn run_id(&self) -> &str {
        &self.run_id
    }

    /// Data service name, `rollout/<run_id>/<channel path>`.
    pub fn service_name(&self, channel: Channel) -> String {
        format!("{PROJECT_PREFIX}/{}/{}", self.run_id, channel.path())
    }

    /// Paired event service name, `rollout/<run_id>/<channel path>/event`.
    pub fn event_name(&self, channel: Channel) -> String {
        format!("{}/event", self.service_name(channel))
    }

    /// Node name, `rollout-<run_id>-<role>`.
    pub fn node_name(&self, role: Role) -> String {
        format!("{PROJECT_PREFIX}-{}-{}", self.run_id, role.as_str())
    }
}

/// How a sender behaves when a subscriber's buffer is full.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeliveryMode {
    /// Wait until the subscriber frees a slot (up to [`LOCKSTEP_DELIVERY_TIMEOUT`]).
    Lockstep,
    /// Drop the sample for that subscriber; never block.
    RealTime,
}

impl DeliveryMode {
    /// The iceoryx2 strategy implementing this mode.
    pub const fn backpressure_strategy(self) -> BackpressureStrategy {
        match self {
            DeliveryMode::Lockstep => BackpressureStrategy::RetryUntilDelivered,
            DeliveryMode::RealTime => BackpressureStrategy::DiscardData,
        }
    }
}

/// Errors of the connection helpers and ports.
#[derive(Debug, Error)]
pub enum BridgeError {
    /// Invalid run id.
    #[error(transparent)]
    Namespace(#[from] NamespaceError),
    /// A generated name was refused by iceoryx2.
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
    /// The service exists with another payload type, type version or layout.
    #[error(
        "service {service:?} carries {found}, but this process expects {expected:?} ({expected_size} bytes); version mismatch between processes"
    )]
    IncompatibleType {
        /// The service name.
        service: String,
        /// The type name this process uses.
        expected: &'static str,
        /// Size in bytes of this process's type.
        expected_size: usize,
        /// What the existing service carries, as far as it can be read.
        found: String,
    },
    /// The service exists with QoS incompatible with this crate's [`ChannelQos`].
    #[error(
        "service {service:?} exists with incompatible QoS ({reason}); every process must use bridge's QoS"
    )]
    IncompatibleQos {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        reason: String,
    },
    /// Opening or creating the service failed for another reason.
    #[error("cannot open or create service {service:?}: {reason}")]
    OpenService {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        reason: String,
    },
    /// Creating a publisher, subscriber, notifier or listener failed (e.g. too many ports).
    #[error("cannot create {port} on service {service:?}: {reason}")]
    CreatePort {
        /// The service name.
        service: String,
        /// Port kind.
        port: &'static str,
        /// iceoryx2's reason.
        reason: String,
    },
    /// Loaning a sample failed.
    #[error("cannot loan a sample on {service:?}")]
    Loan {
        /// The service name.
        service: String,
        /// iceoryx2's error.
        #[source]
        source: LoanError,
    },
    /// Sending failed.
    #[error("send on {service:?} failed")]
    Send {
        /// The service name.
        service: String,
        /// iceoryx2's error.
        #[source]
        source: SendError,
    },
    /// A lockstep send found a subscriber buffer full for longer than the timeout.
    #[error("lockstep send on {service:?}: a subscriber buffer stayed full for {timeout:?}")]
    DeliveryTimeout {
        /// The service name.
        service: String,
        /// The timeout that expired.
        timeout: Duration,
    },
    /// Receiving failed.
    #[error("receive on {service:?} failed")]
    Receive {
        /// The service name.
        service: String,
        /// iceoryx2's error.
        #[source]
        source: ReceiveError,
    },
    /// Notifying failed.
    #[error("notify on {service:?} failed")]
    Notify {
        /// The event service name.
        service: String,
        /// iceoryx2's error.
        #[source]
        source: NotifierNotifyError,
    },
    /// Waiting on the listener failed (e.g. interrupted by a signal).
    #[error("wait on {service:?} failed")]
    Wait {
        /// The event service name.
        service: String,
        /// iceoryx2's error.
        #[source]
        source: ListenerWaitError,
    },
}

/// Creates the node `rollout-<run_id>-<role>`, refusing with [`BridgeError::AlreadyRunning`] if a
/// live node of that name exists. iceoryx2 cleans up stale resources of dead nodes on creation.
/// The check is not atomic; the single-publisher QoS of state and wind backs it up.
pub fn create_node(ns: &RunNamespace, role: Role) -> Result<Node<ipc::Service>, BridgeError> {
    let name = ns.node_name(role);
    if let Some(pid) = find_live_node(&name)? {
        return Err(BridgeError::AlreadyRunning { name, pid });
    }
    let node_name = NodeName::new(&name).map_err(|e| BridgeError::InvalidName {
        name: name.clone(),
        reason: format!("{e:?}"),
    })?;
    let node = NodeBuilder::new()
        .name(&node_name)
        .create::<ipc::Service>()
        .map_err(|source| BridgeError::CreateNode { name, source })?;
    tighten_shared_memory();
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
pub fn find_live_node(name: &str) -> Result<Option<i32>, BridgeError> {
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
    .map_err(BridgeError::ListNodes)?;
    Ok(found)
}

/// True if the node of `role` in `ns` is alive (used to detect a dead or exited peer).
pub fn peer_alive(ns: &RunNamespace, role: Role) -> Result<bool, BridgeError> {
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
pub fn list_nodes(ns: &RunNamespace) -> Result<Vec<NodeInfo>, BridgeError> {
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
    .map_err(BridgeError::ListNodes)?;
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
pub fn cleanup_dead_nodes() -> Result<DeadNodeCleanup, BridgeError> {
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
    .map_err(BridgeError::ListNodes)?;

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

fn service_name(name: &str) -> Result<ServiceName, BridgeError> {
    ServiceName::new(name).map_err(|e| BridgeError::InvalidName {
        name: name.to_string(),
        reason: format!("{e:?}"),
    })
}

/// Describes the payload type of an existing publish-subscribe service, for error messages.
fn existing_payload(name: &ServiceName, config: &Config) -> String {
    match <ipc::Service as iceoryx2::service::Service>::details(
        name,
        config,
        MessagingPattern::PublishSubscribe,
    ) {
        Ok(Some(details)) => {
            let payload = &details
                .static_details
                .publish_subscribe()
                .message_type_details()
                .payload;
            format!(
                "type {:?} ({} bytes, alignment {})",
                payload.type_name().to_string(),
                payload.size(),
                payload.alignment()
            )
        }
        _ => "a different payload type".to_string(),
    }
}

fn open_pubsub<T: WireMessage>(
    node: &Node<ipc::Service>,
    name: &str,
) -> Result<pubsub_factory::PortFactory<ipc::Service, T, ()>, BridgeError> {
    let sn = service_name(name)?;
    let q = T::CHANNEL.qos();
    node.service_builder(&sn)
        .publish_subscribe::<T>()
        .max_publishers(q.max_publishers)
        .max_subscribers(q.max_subscribers)
        .max_nodes(q.max_nodes)
        .subscriber_max_buffer_size(q.subscriber_max_buffer_size)
        .subscriber_max_borrowed_samples(q.subscriber_max_borrowed_samples)
        .history_size(q.history_size)
        .enable_safe_overflow(q.enable_safe_overflow)
        .open_or_create()
        .map_err(|e| {
            use PublishSubscribeOpenError as O;
            let service = name.to_string();
            match e {
                PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(
                    O::IncompatibleTypes,
                ) => BridgeError::IncompatibleType {
                    service,
                    expected: T::CHANNEL.type_name(),
                    expected_size: size_of::<T>(),
                    found: existing_payload(&sn, node.config()),
                },
                PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(
                    o @ (O::IncompatibleOverflowBehavior
                    | O::IncompatibleAttributes
                    | O::IncompatibleMessagingPattern
                    | O::DoesNotSupportRequestedMinBufferSize
                    | O::DoesNotSupportRequestedMinHistorySize
                    | O::DoesNotSupportRequestedMinSubscriberBorrowedSamples
                    | O::DoesNotSupportRequestedAmountOfPublishers
                    | O::DoesNotSupportRequestedAmountOfSubscribers
                    | O::DoesNotSupportRequestedAmountOfNodes),
                ) => BridgeError::IncompatibleQos {
                    service,
                    reason: format!("{o:?}"),
                },
                other => BridgeError::OpenService {
                    service,
                    reason: format!("{other:?}"),
                },
            }
        })
}

fn open_event(
    node: &Node<ipc::Service>,
    name: &str,
    q: &ChannelQos,
) -> Result<event_factory::PortFactory<ipc::Service>, BridgeError> {
    node.service_builder(&service_name(name)?)
        .event()
        .max_listeners(q.event_max_listeners)
        .max_notifiers(q.event_max_notifiers)
        .max_nodes(q.event_max_nodes)
        .event_id_max_value(EVENT_ID_MAX_VALUE)
        .disable_notifier_created_event()
        .notifier_dropped_event(EventId::new(NOTIFIER_DROPPED_EVENT_ID))
        .notifier_dead_event(EventId::new(NOTIFIER_DEAD_EVENT_ID))
        .disable_deadline()
        .open_or_create()
        .map_err(|e| {
            use EventOpenError as O;
            let service = name.to_string();
            match e {
                EventOpenOrCreateError::EventOpenError(
                    o @ (O::IncompatibleAttributes
                    | O::IncompatibleMessagingPattern
                    | O::IncompatibleDeadline
                    | O::IncompatibleNotifierCreatedEvent
                    | O::IncompatibleNotifierDroppedEvent
                    | O::IncompatibleNotifierDeadEvent
                    | O::DoesNotSupportRequestedAmountOfListeners
                    | O::DoesNotSupportRequestedAmountOfNotifiers
                    | O::DoesNotSupportRequestedMaxEventId
                    | O::DoesNotSupportRequestedAmountOfNodes),
                ) => BridgeError::IncompatibleQos {
                    service,
                    reason: format!("{o:?}"),
                },
                other => BridgeError::OpenService {
                    service,
                    reason: format!("{other:?}"),
                },
            }
        })
}

fn port_error(service: &str, port: &'static str, e: impl Debug) -> BridgeError {
    BridgeError::CreatePort {
        service: service.to_string(),
        port,
        reason: format!("{e:?}"),
    }
}

/// Publisher of one channel bundled with the notifier of its event service.
///
/// [`Sender::send`] publishes and then notifies: a send alone wakes nobody.
pub struct Sender<T: WireMessage> {
    // Ports are declared (and dropped) before the service factories.
    publisher: Publisher<ipc::Service, T, ()>,
    notifier: Notifier<ipc::Service>,
    service: pubsub_factory::PortFactory<ipc::Service, T, ()>,
    event: event_factory::PortFactory<ipc::Service>,
    service_name: String,
    event_name: String,
    mode: DeliveryMode,
}

impl<T: WireMessage> Debug for Sender<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Sender")
            .field("service", &self.service_name)
            .field("mode", &self.mode)
            .finish_non_exhaustive()
    }
}

impl<T: WireMessage> Sender<T> {
    /// Opens or creates `T`'s channel in `ns` with bridge QoS and creates the publisher and
    /// notifier.
    pub fn open(
        node: &Node<ipc::Service>,
        ns: &RunNamespace,
        mode: DeliveryMode,
    ) -> Result<Self, BridgeError> {
        let channel = T::CHANNEL;
        let service_name = ns.service_name(channel);
        let event_name = ns.event_name(channel);
        let service = open_pubsub::<T>(node, &service_name)?;
        let event = open_event(node, &event_name, channel.qos())?;
        let builder = service
            .publisher_builder()
            .max_loaned_samples(PUBLISHER_MAX_LOANED_SAMPLES)
            .backpressure_strategy(mode.backpressure_strategy());
        let builder = match mode {
            DeliveryMode::Lockstep => {
                builder.set_backpressure_handler(|info: &BackpressureInfo| {
                    if info.elapsed_time < LOCKSTEP_DELIVERY_TIMEOUT {
                        BackpressureAction::Retry
                    } else {
                        BackpressureAction::DiscardDataAndFail
                    }
                })
            }
            DeliveryMode::RealTime => builder,
        };
        let publisher = builder
            .create()
            .map_err(|e| port_error(&service_name, "publisher", e))?;
        let notifier = event
            .notifier_builder()
            .default_event_id(EventId::new(SAMPLE_EVENT_ID))
            .create()
            .map_err(|e| port_error(&event_name, "notifier", e))?;
        Ok(Self {
            publisher,
            notifier,
            service,
            event,
            service_name,
            event_name,
            mode,
        })
    }

    /// Publishes `msg` (zero-copy loan, write, send) and then notifies the event service.
    /// Returns the number of subscribers the sample was delivered to.
    pub fn send(&self, msg: &T) -> Result<usize, BridgeError> {
        let sample = self
            .publisher
            .loan_uninit()
            .map_err(|source| BridgeError::Loan {
                service: self.service_name.clone(),
                source,
            })?;
        let delivered = sample
            .write_payload(*msg)
            .send()
            .map_err(|source| match source {
                SendError::UnableToDeliver => BridgeError::DeliveryTimeout {
                    service: self.service_name.clone(),
                    timeout: LOCKSTEP_DELIVERY_TIMEOUT,
                },
                source => BridgeError::Send {
                    service: self.service_name.clone(),
                    source,
                },
            })?;
        self.notifier
            .notify()
            .map_err(|source| BridgeError::Notify {
                service: self.event_name.clone(),
                source,
            })?;
        Ok(delivered)
    }

    /// Connects subscribers that appeared since the last send and delivers history to them.
    pub fn update_connections(&self) -> Result<(), BridgeError> {
        self.publisher
            .update_connections()
            .map_err(|e| BridgeError::Send {
                service: self.service_name.clone(),
                source: SendError::ConnectionError(e),
            })
    }

    /// Subscribers currently registered on the data service.
    pub fn subscriber_count(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }

    /// Listeners currently registered on the event service.
    pub fn listener_count(&self) -> usize {
        self.event.dynamic_config().number_of_listeners()
    }

    /// The delivery mode chosen at open.
    pub fn mode(&self) -> DeliveryMode {
        self.mode
    }

    /// Data service name.
    pub fn service_name(&self) -> &str {
        &self.service_name
    }
}

/// Counts of events drained from a [`Receiver`]'s listener.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EventCounts {
    /// "New sample" notifications.
    pub samples: u64,
    /// Peers whose notifier was dropped (clean exit).
    pub peers_left: u64,
    /// Peers detected dead during dead-node cleanup.
    pub peers_dead: u64,
    /// Notifications with any other event id.
    pub other: u64,
}

impl EventCounts {
    fn add(&mut self, id: EventId, count: u64) {
        match id.as_value() {
            SAMPLE_EVENT_ID => self.samples += count,
            NOTIFIER_DROPPED_EVENT_ID => self.peers_left += count,
            NOTIFIER_DEAD_EVENT_ID => self.peers_dead += count,
            _ => self.other += count,
        }
    }
}

/// The newest sample of a drained buffer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Latest<T> {
    /// The newest sample.
    pub sample: T,
    /// How many samples were drained, including `sample`.
    pub drained: usize,
}

/// Subscriber of one channel bundled with the listener of its event service.
///
/// Attach [`Receiver::listener`] to a [`WaitSet`] (or use [`Receiver::wait_events`]), then
/// drain events and samples.
pub struct Receiver<T: WireMessage> {
    subscriber: Subscriber<ipc::Service, T, ()>,
    listener: Listener<ipc::Service>,
    service: pubsub_factory::PortFactory<ipc::Service, T, ()>,
    event: event_factory::PortFactory<ipc::Service>,
    service_name: String,
    event_name: String,
}

impl<T: WireMessage> Debug for Receiver<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Receiver")
            .field("service", &self.service_name)
            .finish_non_exhaustive()
    }
}

impl<T: WireMessage> Receiver<T> {
    /// Opens or creates `T`'s channel in `ns` with bridge QoS and creates the subscriber and
    /// listener.
    pub fn open(node: &Node<ipc::Service>, ns: &RunNamespace) -> Result<Self, BridgeError> {
        let channel = T::CHANNEL;
        let service_name = ns.service_name(channel);
        let event_name = ns.event_name(channel);
        let service = open_pubsub::<T>(node, &service_name)?;
        let event = open_event(node, &event_name, channel.qos())?;
        let subscriber = service
            .subscriber_builder()
            .buffer_size(channel.qos().subscriber_max_buffer_size)
            .create()
            .map_err(|e| port_error(&service_name, "subscriber", e))?;
        let listener = event
            .listener_builder()
            .create()
            .map_err(|e| port_error(&event_name, "listener", e))?;
        Ok(Self {
            subscriber,
            listener,
            service,
            event,
            service_name,
            event_name,
        })
    }

    /// The event listener, for `WaitSet::attach_notification` / `attach_deadline`.
    pub fn listener(&self) -> &Listener<ipc::Service> {
        &self.listener
    }

    /// Takes the oldest buffered sample, if any.
    pub fn try_recv(&self) -> Result<Option<T>, BridgeError> {
        self.subscriber
            .receive()
            .map(|s| s.map(|s| *s.payload()))
            .map_err(|source| BridgeError::Receive {
                service: self.service_name.clone(),
                source,
            })
    }

    /// Drains the buffer and returns the newest sample with the number drained.
    pub fn recv_latest(&self) -> Result<Option<Latest<T>>, BridgeError> {
        let mut latest: Option<Latest<T>> = None;
        while let Some(sample) = self.try_recv()? {
            let drained = latest.map_or(0, |l| l.drained) + 1;
            latest = Some(Latest { sample, drained });
        }
        Ok(latest)
    }

    /// Drains pending events without blocking.
    pub fn drain_events(&self) -> Result<EventCounts, BridgeError> {
        let mut counts = EventCounts::default();
        self.listener
            .try_wait(|a| counts.add(a.id, a.count))
            .map_err(|source| BridgeError::Wait {
                service: self.event_name.clone(),
                source,
            })?;
        Ok(counts)
    }

    /// Blocks until an event arrives or `timeout` passes, then drains pending events.
    pub fn wait_events(&self, timeout: Duration) -> Result<EventCounts, BridgeError> {
        let mut counts = EventCounts::default();
        self.listener
            .timed_wait(|a| counts.add(a.id, a.count), timeout)
            .map_err(|source| BridgeError::Wait {
                service: self.event_name.clone(),
                source,
            })?;
        Ok(counts)
    }

    /// Publishers currently registered on the data service.
    pub fn publisher_count(&self) -> usize {
        self.service.dynamic_config().number_of_publishers()
    }

    /// Notifiers currently registered on the event service.
    pub fn notifier_count(&self) -> usize {
        self.event.dynamic_config().number_of_notifiers()
    }

    /// Data service name.
    pub fn service_name(&self) -> &str {
        &self.service_name
    }
}

/// Sender of [`PlantState`].
pub type StateSender = Sender<PlantState>;
/// Receiver of [`PlantState`].
pub type StateReceiver = Receiver<PlantState>;
/// Sender of [`PilotCommand`].
pub type CommandSender = Sender<PilotCommand>;
/// Receiver of [`PilotCommand`].
pub type CommandReceiver = Receiver<PilotCommand>;
/// Sender of [`WindSample`].
pub type WindSender = Sender<WindSample>;
/// Receiver of [`WindSample`].
pub type WindReceiver = Receiver<WindSample>;

/// Sets iceoryx2's own log level to errors only, unless `IOX2_LOG_LEVEL` says otherwise
/// (its "no config file, using defaults" warning is expected here: the defaults are used).
pub fn quiet_transport_logs() {
    set_log_level_from_env_or(LogLevel::Error);
}

/// True once SIGINT or SIGTERM has reached this process. iceoryx2 catches both for nodes
/// created with its default signal handling, so loops must poll this to stop cleanly.
pub fn termination_requested(node: &Node<ipc::Service>) -> bool {
    node.wait(Duration::ZERO).is_err()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn valid_run_ids_produce_names() {
        let ns = RunNamespace::new("run_01-A").unwrap();
        assert_eq!(ns.run_id(), "run_01-A");
        assert_eq!(
            ns.service_name(Channel::State),
            "rollout/run_01-A/plant/state"
        );
        assert_eq!(
            ns.event_name(Channel::State),
            "rollout/run_01-A/plant/state/event"
        );
        assert_eq!(
            ns.service_name(Channel::Command),
            "rollout/run_01-A/pilot/command"
        );
        assert_eq!(
            ns.event_name(Channel::Wind),
            "rollout/run_01-A/gust/wind/event"
        );
        assert_eq!(ns.node_name(Role::Plant), "rollout-run_01-A-plant");
        assert!(RunNamespace::new(&"x".repeat(32)).is_ok());
    }

    #[test]
    fn invalid_run_ids_are_refused_clearly() {
        assert_eq!(RunNamespace::new(""), Err(NamespaceError::Empty));
        let long = "a".repeat(33);
        assert_eq!(
            RunNamespace::new(&long),
            Err(NamespaceError::TooLong {
                run_id: long.clone(),
                len: 33
            })
        );
        for (id, ch, index) in [
            ("a/b", '/', 1),
            ("run 1", ' ', 3),
            ("é", 'é', 0),
            ("a.b", '.', 1),
        ] {
            let err = RunNamespace::new(id).unwrap_err();
            assert_eq!(
                err,
                NamespaceError::InvalidChar {
                    run_id: id.to_string(),
                    ch,
                    index
                }
            );
            assert!(err.to_string().contains("[A-Za-z0-9_-]"), "{err}");
        }
    }

    #[test]
    fn qos_is_consistent() {
        for c in Channel::ALL {
            let q = c.qos();
            assert!(
                !q.enable_safe_overflow,
                "{c:?}: per-process backpressure needs no overflow"
            );
            assert!(q.subscriber_max_buffer_size >= q.history_size);
            assert!(
                q.subscriber_max_buffer_size >= 256,
                "{c:?}: a few hundred ms at 1 kHz"
            );
        }
        assert_eq!(Channel::State.type_name(), "rollout::PlantState::v1");
        assert_eq!(
            DeliveryMode::RealTime.backpressure_strategy(),
            BackpressureStrategy::DiscardData
        );
    }
}
