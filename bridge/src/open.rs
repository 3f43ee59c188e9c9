//! Opening (or creating) a channel's publish-subscribe and event services with the bridge QoS,
//! and the errors of opening them and of creating their ports.

use core::fmt::Debug;

use iceoryx2::prelude::*;
use iceoryx2::service::builder::event::{EventOpenError, EventOpenOrCreateError};
use iceoryx2::service::builder::publish_subscribe::{
    PublishSubscribeOpenError, PublishSubscribeOpenOrCreateError,
};
use iceoryx2::service::port_factory::{
    event as event_factory, publish_subscribe as pubsub_factory,
};
use thiserror::Error;

use crate::qos::{
    ChannelQos, EVENT_ID_MAX_VALUE, NOTIFIER_DEAD_EVENT_ID, NOTIFIER_DROPPED_EVENT_ID,
};
use crate::wire::WireMessage;

/// Errors of opening a channel's services and creating its ports.
#[derive(Debug, Error)]
pub enum OpenError {
    /// A generated service name was refused by iceoryx2.
    #[error("invalid iceoryx2 name {name:?}: {reason}")]
    InvalidName {
        /// The refused name.
        name: String,
        /// iceoryx2's reason.
        reason: String,
    },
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
}

fn service_name(name: &str) -> Result<ServiceName, OpenError> {
    ServiceName::new(name).map_err(|e| OpenError::InvalidName {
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

/// Opens or creates `T`'s data service `name` with its channel's QoS.
pub(crate) fn open_pubsub<T: WireMessage>(
    node: &Node<ipc::Service>,
    name: &str,
) -> Result<pubsub_factory::PortFactory<ipc::Service, T, ()>, OpenError> {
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
                ) => OpenError::IncompatibleType {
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
                ) => OpenError::IncompatibleQos {
                    service,
                    reason: format!("{o:?}"),
                },
                other => OpenError::OpenService {
                    service,
                    reason: format!("{other:?}"),
                },
            }
        })
}

/// Opens or creates the event service `name` with the event side of `q`.
pub(crate) fn open_event(
    node: &Node<ipc::Service>,
    name: &str,
    q: &ChannelQos,
) -> Result<event_factory::PortFactory<ipc::Service>, OpenError> {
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
                ) => OpenError::IncompatibleQos {
                    service,
                    reason: format!("{o:?}"),
                },
                other => OpenError::OpenService {
                    service,
                    reason: format!("{other:?}"),
                },
            }
        })
}

/// [`OpenError::CreatePort`] for a `port` that could not be created on `service`.
pub(crate) fn port_error(service: &str, port: &'static str, e: impl Debug) -> OpenError {
    OpenError::CreatePort {
        service: service.to_string(),
        port,
        reason: format!("{e:?}"),
    }
}
