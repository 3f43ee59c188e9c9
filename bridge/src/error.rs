//! [`BridgeError`]: every error of this crate in one type, for callers that propagate with `?`.

use thiserror::Error;

use crate::names::NamespaceError;
use crate::node::NodeError;
use crate::open::OpenError;
use crate::receiver::ReceiverError;
use crate::sender::SenderError;

/// Any error of the connection helpers and ports. Displays, and reports its source, exactly as
/// the wrapped error does.
#[derive(Debug, Error)]
pub enum BridgeError {
    /// Invalid run id.
    #[error(transparent)]
    Namespace(#[from] NamespaceError),
    /// Creating or listing nodes failed.
    #[error(transparent)]
    Node(#[from] NodeError),
    /// Opening a channel's services or creating its ports failed.
    #[error(transparent)]
    Open(#[from] OpenError),
    /// Sending on a channel failed.
    #[error(transparent)]
    Send(#[from] SenderError),
    /// Receiving or waiting on a channel failed.
    #[error(transparent)]
    Receive(#[from] ReceiverError),
}
