//! The time-series CSV (one row per recorded tick, the same columns in every mode) and the two
//! recorders: in memory for `rollout simulate`, and a writer thread the plant process hands
//! rows to without waiting on the disk.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use bridge::messages::PlantState;

use crate::error::RuntimeError;
use crate::tick::Record;

/// The fixed leading columns.
pub const COLUMNS: &[&str] = &[
    "time_s",
    "tick",
    "x_ft",
    "y_ft",
    "heading_deg",
    "yaw_rate_dps",
    "bank_deg",
    "pitch_deg",
    "u_fps",
    "v_fps",
    "sideslip_deg",
    "ground_speed_fps",
    "airspeed_fps",
    "rudder_deg",
    "aileron_deg",
    "elevator_deg",
    "nose_steer_deg",
    "brake",
    "wind_y_fps",
    "command_tick",
    "wind_tick",
    "flags",
];

/// The per-wheel column suffixes (`w<k>_<suffix>`).
pub const WHEEL_COLUMNS: &[&str] = &["fz_lbf", "fy_lbf", "fx_lbf", "slip_deg", "steer_deg"];

/// The header line (with newline) for `wheels` wheels.
pub fn header(wheels: usize) -> String {
    let mut s = COLUMNS.join(",");
    for k in 0..wheels {
        for c in WHEEL_COLUMNS {
            let _ = write!(s, ",w{k}_{c}");
        }
    }
    s.push('\n');
    s
}

fn tick_text(t: u64) -> String {
    if t == u64::MAX {
        "-1".into()
    } else {
        t.to_string()
    }
}

/// Appends one row (with newline) for a state message.
pub fn push_row(out: &mut String, m: &PlantState) {
    let d = f64::to_degrees;
    let _ = write!(
        out,
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        m.time_s,
        m.tick,
        m.x_ft,
        m.y_ft,
        d(m.heading_rad),
        d(m.r_rps),
        d(m.bank_rad),
        d(m.pitch_rad),
        m.u_fps,
        m.v_fps,
        d(m.sideslip_rad),
        m.ground_speed_fps,
        m.airspeed_fps,
        d(m.rudder_rad),
        d(m.aileron_rad),
        d(m.elevator_rad),
        d(m.nose_steer_rad),
        m.brake,
        m.wind_y_fps,
        tick_text(m.command_tick),
        tick_text(m.wind_tick),
        m.flags
    );
    for w in m.wheels.iter().take(m.wheel_count as usize) {
        let _ = write!(
            out,
            ",{},{},{},{},{}",
            w.fz_lbf,
            w.fy_lbf,
            w.fx_lbf,
            d(w.slip_rad),
            d(w.steer_rad)
        );
    }
    out.push('\n');
}

/// Keeps every recorded state and the CSV text in memory.
#[derive(Debug, Clone, Default)]
pub struct MemoryRecorder {
    /// The CSV text, header included.
    pub csv: String,
    /// Every recorded state, in order.
    pub states: Vec<PlantState>,
}

impl MemoryRecorder {
    /// An empty recording of a plant with `wheels` wheels.
    pub fn new(wheels: usize) -> Self {
        MemoryRecorder {
            csv: header(wheels),
            states: Vec::new(),
        }
    }
}

impl Record for MemoryRecorder {
    fn record(&mut self, state: &PlantState) -> bool {
        push_row(&mut self.csv, state);
        self.states.push(*state);
        true
    }
}

/// Rows the writer thread's queue holds.
pub const RECORDER_QUEUE: usize = 1 << 16;

/// Writes `timeseries.csv` on its own thread. A blocking recorder (lockstep) waits for room in
/// its queue; a non-blocking one (real time) drops the row and says so.
#[derive(Debug)]
pub struct CsvRecorder {
    tx: crossbeam_channel::Sender<PlantState>,
    thread: std::thread::JoinHandle<std::io::Result<()>>,
    path: PathBuf,
    block: bool,
}

impl CsvRecorder {
    /// Creates `path` and starts the writer thread.
    pub fn start(path: &Path, wheels: usize, block: bool) -> Result<Self, RuntimeError> {
        let io_err = |source| RuntimeError::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = std::fs::File::create(path).map_err(io_err)?;
        let (tx, rx) = crossbeam_channel::bounded::<PlantState>(RECORDER_QUEUE);
        let thread = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || {
                let mut w = std::io::BufWriter::new(file);
                w.write_all(header(wheels).as_bytes())?;
                let mut line = String::new();
                for m in rx {
                    line.clear();
                    push_row(&mut line, &m);
                    w.write_all(line.as_bytes())?;
                }
                w.flush()
            })
            .map_err(|source| RuntimeError::Thread {
                name: "recorder",
                source,
            })?;
        Ok(CsvRecorder {
            tx,
            thread,
            path: path.to_path_buf(),
            block,
        })
    }

    /// Writes what is queued and closes the file.
    pub fn finish(self) -> Result<(), RuntimeError> {
        drop(self.tx);
        let path = self.path;
        match self.thread.join() {
            Ok(r) => r.map_err(|source| RuntimeError::Io { path, source }),
            Err(_) => Err(RuntimeError::RecorderPanicked),
        }
    }
}

impl Record for CsvRecorder {
    fn record(&mut self, state: &PlantState) -> bool {
        if self.block {
            self.tx.send(*state).is_ok()
        } else {
            self.tx.try_send(*state).is_ok()
        }
    }
}
