//! What a bridge counted and noticed, written at its end to `OUT/zenoh_<side>.json`.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use serde::Serialize;

use crate::RemoteError;

/// Counters shared by a bridge's threads.
#[derive(Debug, Default)]
pub struct Counters {
    /// States carried (plant side: iceoryx2 to Zenoh; remote side: Zenoh to iceoryx2).
    pub states: AtomicU64,
    /// Commands carried.
    pub commands: AtomicU64,
    /// Wind samples carried.
    pub winds: AtomicU64,
    /// Messages from Zenoh dropped because their session token was missing or wrong (from a
    /// bridge whose hello was not accepted).
    pub unauthenticated: AtomicU64,
    /// Messages from Zenoh dropped because their length was not the message's size.
    pub malformed: AtomicU64,
    /// Answers that arrived at the plant's bridge more than the slow limit behind the newest
    /// state it had carried.
    pub late_answers: AtomicU64,
    /// Hellos accepted.
    pub hellos_accepted: AtomicU64,
    /// Hellos refused (something differed).
    pub hellos_refused: AtomicU64,
    /// Times the link was cut (the other bridge's liveliness token went away).
    pub link_cuts: AtomicU64,
    /// Times the link came back.
    pub link_restored: AtomicU64,
    /// Times a remote peer process died (its token went away, its bridge's stayed).
    pub peer_deaths: AtomicU64,
}

impl Counters {
    /// Adds one to a counter.
    pub fn bump(c: &AtomicU64) {
        c.fetch_add(1, Ordering::Relaxed);
    }
}

/// One thing the bridge noticed.
#[derive(Debug, Clone, Serialize)]
pub struct Event {
    /// Seconds since the bridge started.
    pub t_s: f64,
    /// `link_cut`, `link_restored`, `peer_up`, `peer_died`, `hello_accepted`, `hello_refused`,
    /// `slow`.
    pub kind: String,
    /// What exactly.
    pub detail: String,
}

/// The events of a bridge, with its start time.
#[derive(Debug)]
pub struct EventLog {
    start: Instant,
    events: Mutex<Vec<Event>>,
}

impl Default for EventLog {
    fn default() -> Self {
        EventLog {
            start: Instant::now(),
            events: Mutex::new(Vec::new()),
        }
    }
}

impl EventLog {
    /// Logs (a warning) and keeps an event.
    pub fn note(&self, kind: &str, detail: String) {
        tracing::warn!("{kind}: {detail}");
        let t_s = self.start.elapsed().as_secs_f64();
        if let Ok(mut e) = self.events.lock() {
            e.push(Event {
                t_s,
                kind: kind.to_string(),
                detail,
            });
        }
    }

    /// The events so far.
    pub fn events(&self) -> Vec<Event> {
        self.events.lock().map(|e| e.clone()).unwrap_or_default()
    }
}

/// Percentiles of a lag, in ticks.
#[derive(Debug, Clone, Default, Serialize)]
pub struct LagTicks {
    /// Samples.
    pub count: u64,
    /// Median.
    pub p50: u64,
    /// 99th percentile.
    pub p99: u64,
    /// Largest.
    pub max: u64,
}

impl LagTicks {
    /// From a histogram.
    pub fn of(h: &hdrhistogram::Histogram<u64>) -> Self {
        LagTicks {
            count: h.len(),
            p50: h.value_at_quantile(0.5),
            p99: h.value_at_quantile(0.99),
            max: h.max(),
        }
    }
}

/// The report of one bridge.
#[derive(Debug, Clone, Serialize)]
pub struct BridgeReport {
    /// `plant` or `remote`.
    pub side: String,
    /// The run id.
    pub run_id: String,
    /// The endpoint.
    pub endpoint: String,
    /// `loopback`, `mutual_tls` or `insecure`.
    pub security: String,
    /// States carried.
    pub states: u64,
    /// Commands carried.
    pub commands: u64,
    /// Wind samples carried.
    pub winds: u64,
    /// Messages dropped for a missing or wrong session token.
    pub unauthenticated: u64,
    /// Messages dropped for a wrong length.
    pub malformed: u64,
    /// Answers behind the slow limit at the plant's bridge.
    pub late_answers: u64,
    /// Lag of the answers at the plant's bridge, ticks behind the newest state carried.
    pub answer_lag_ticks: LagTicks,
    /// Hellos accepted.
    pub hellos_accepted: u64,
    /// Hellos refused.
    pub hellos_refused: u64,
    /// TLS connections refused by the listener.
    pub tls_refused: u64,
    /// Link cuts.
    pub link_cuts: u64,
    /// Link recoveries.
    pub link_restored: u64,
    /// Remote peer deaths.
    pub peer_deaths: u64,
    /// Everything noticed, in order.
    pub events: Vec<Event>,
}

impl BridgeReport {
    /// The report of the counters and events now.
    pub fn new(
        side: &str,
        run_id: &str,
        endpoint: &str,
        security: crate::link::Security,
        c: &Counters,
        events: &EventLog,
        lag: LagTicks,
    ) -> Self {
        let g = |a: &AtomicU64| a.load(Ordering::Relaxed);
        BridgeReport {
            side: side.into(),
            run_id: run_id.into(),
            endpoint: endpoint.into(),
            security: match security {
                crate::link::Security::Loopback => "loopback",
                crate::link::Security::MutualTls => "mutual_tls",
                crate::link::Security::Insecure => "insecure",
            }
            .into(),
            states: g(&c.states),
            commands: g(&c.commands),
            winds: g(&c.winds),
            unauthenticated: g(&c.unauthenticated),
            malformed: g(&c.malformed),
            late_answers: g(&c.late_answers),
            answer_lag_ticks: lag,
            hellos_accepted: g(&c.hellos_accepted),
            hellos_refused: g(&c.hellos_refused),
            tls_refused: crate::link::TLS_REFUSED.load(Ordering::Relaxed),
            link_cuts: g(&c.link_cuts),
            link_restored: g(&c.link_restored),
            peer_deaths: g(&c.peer_deaths),
            events: events.events(),
        }
    }

    /// Writes the report to `dir/zenoh_<side>.json`.
    pub fn write(&self, dir: &Path) -> Result<(), RemoteError> {
        let path = dir.join(format!("zenoh_{}.json", self.side));
        let text = serde_json::to_string_pretty(self)? + "\n";
        std::fs::write(&path, text).map_err(|source| RemoteError::Io { path, source })
    }
}
