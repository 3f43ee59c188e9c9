//! Where the tick loop hands what it records: the [`Record`] trait every recorder implements
//! (the CSV's, the run log's, the in-memory one) and what became of a tick's row ([`Row`]).
//! It depends only on [`crate::sim`] (for [`StepInputs`]), so the run log can implement it
//! without depending on the tick loop.

use bridge::messages::PlantState;

use crate::arrival::Inbox;
use crate::sim::StepInputs;

/// What became of a tick's CSV row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Row {
    /// No row was due at this tick.
    NotDue,
    /// The recorder took it.
    Kept,
    /// The recorder dropped it (real time, not keeping up).
    Dropped,
}

/// Where recorded states go.
pub trait Record {
    /// Takes one row; false if it had to be dropped (a recorder that is not keeping up).
    fn record(&mut self, state: &PlantState) -> bool;
    /// Whether this recorder keeps the rows it is handed. One that does not (a run for its
    /// summary alone) is handed none, and no tick works out the wheels for a row.
    fn keeps_rows(&self) -> bool {
        true
    }
    /// Whether this recorder keeps the run log ([`Record::log_tick`] every tick).
    fn logs(&self) -> bool {
        false
    }
    /// Takes one tick for the run log: its state, what became of its row, the answers that
    /// arrived and the inputs acting on its step; false if some of it had to be dropped.
    fn log_tick(
        &mut self,
        _state: &PlantState,
        _row: Row,
        _inbox: &Inbox,
        _inputs: &StepInputs,
    ) -> bool {
        true
    }
}
