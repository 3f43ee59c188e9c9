//! A recorder that also keeps the run log: what the tick loop records into when the scenario
//! keeps one.

use bridge::messages::PlantState;

use super::writer::RunLogWriter;
use crate::arrival::Inbox;
use crate::sim::StepInputs;
use crate::sink::{Record, Row};

/// A recorder that also keeps the run log: rows to `rows`, every tick to `log` (if any).
#[derive(Debug)]
pub struct Logged<R> {
    /// The row recorder.
    pub rows: R,
    /// The run log (`None`: the scenario turned it off).
    pub log: Option<RunLogWriter>,
}

impl<R: Record> Record for Logged<R> {
    fn record(&mut self, state: &PlantState) -> bool {
        self.rows.record(state)
    }

    fn logs(&self) -> bool {
        self.log.is_some()
    }

    fn log_tick(
        &mut self,
        state: &PlantState,
        row: Row,
        inbox: &Inbox,
        inputs: &StepInputs,
    ) -> bool {
        self.log
            .as_mut()
            .is_none_or(|l| l.log_tick(state, row, inbox, inputs))
    }
}
