//! The time-series CSV (one row per recorded tick, the same columns in every mode) and the two
//! recorders: in memory for `rollout simulate`, and a writer thread the plant process hands
//! rows to without waiting on the disk.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use bridge::DeliveryMode;
use bridge::messages::{EngineState, MAX_ENGINES, MAX_WHEELS, NO_TICK, PlantState};

use crate::error::RuntimeError;
use crate::sink::Record;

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
    "nose_wheel_deg",
    "brake_left",
    "brake_right",
    "wind_y_fps",
    "command_tick",
    "wind_tick",
    "flags",
    "brake_center",
    "spoiler",
    "spoilers_armed",
    "spoiler_pos",
    "autobrake",
    "autobrake_pedal",
];

/// The per-wheel column suffixes (`w<k>_<suffix>`), every column of wheel `k` before those of
/// wheel `k + 1`.
pub const WHEEL_COLUMNS: &[&str] = &[
    "fz_lbf",
    "fy_lbf",
    "fx_lbf",
    "slip_deg",
    "steer_deg",
    "omega_radps",
    "slip_ratio",
    "brake_torque_lbf_ft",
];

/// The per-engine column suffixes (`e<i>_<suffix>`), after every wheel's, every column of
/// engine `i` before those of engine `i + 1`: the applied power lever, the applied reverse
/// lever (1 up), and the engine's net thrust, spool, reverser position and failure (1 failed).
pub const ENGINE_COLUMNS: &[&str] = &[
    "throttle",
    "reverse",
    "thrust_lbf",
    "spool",
    "reverser_pos",
    "failed",
];

/// The header line (with newline) for `wheels` wheels and `engines` engines.
pub fn header(wheels: usize, engines: usize) -> String {
    let mut s = COLUMNS.join(",");
    for k in 0..wheels {
        for c in WHEEL_COLUMNS {
            let _ = write!(s, ",w{k}_{c}");
        }
    }
    for i in 0..engines {
        for c in ENGINE_COLUMNS {
            let _ = write!(s, ",e{i}_{c}");
        }
    }
    s.push('\n');
    s
}

/// The most values one row holds (every wheel and engine slot filled).
pub const MAX_ROW_VALUES: usize =
    COLUMNS.len() + MAX_WHEELS * WHEEL_COLUMNS.len() + MAX_ENGINES * ENGINE_COLUMNS.len();

/// A tick as a row value: [`NO_TICK`] (none yet) is -1.
fn tick_value(t: u64) -> f64 {
    if t == NO_TICK { -1.0 } else { t as f64 }
}

/// The values of one row in column order (angles in degrees, a tick not yet seen -1), in the
/// first `n` slots of the array. [`push_row`] writes exactly these.
pub fn row_values(m: &PlantState) -> ([f64; MAX_ROW_VALUES], usize) {
    let d = f64::to_degrees;
    let mut v = [0.0; MAX_ROW_VALUES];
    let fixed = [
        m.time_s,
        m.tick as f64,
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
        d(m.nose_wheel_steer_rad),
        m.brake_left,
        m.brake_right,
        m.wind_y_fps,
        tick_value(m.command_tick),
        tick_value(m.wind_tick),
        f64::from(m.flags),
        m.brake_center,
        m.spoiler,
        f64::from(m.spoilers_armed),
        m.spoiler_pos,
        f64::from(m.autobrake),
        m.autobrake_pedal,
    ];
    v[..COLUMNS.len()].copy_from_slice(&fixed);
    let mut n = COLUMNS.len();
    let wheels = (m.wheel_count as usize).min(MAX_WHEELS);
    for w in &m.wheels[..wheels] {
        v[n..n + WHEEL_COLUMNS.len()].copy_from_slice(&[
            w.fz_lbf,
            w.fy_lbf,
            w.fx_lbf,
            d(w.slip_rad),
            d(w.steer_rad),
            w.omega_radps,
            w.slip_ratio,
            w.brake_torque_lbf_ft,
        ]);
        n += WHEEL_COLUMNS.len();
    }
    for (i, e) in m.active_engines().iter().enumerate() {
        v[n..n + ENGINE_COLUMNS.len()].copy_from_slice(&[
            m.throttle[i],
            f64::from(u8::from(m.reverse_lever_up(i))),
            e.thrust_lbf,
            e.spool,
            e.reverser_pos,
            f64::from(e.failed),
        ]);
        n += ENGINE_COLUMNS.len();
    }
    (v, n)
}

/// Appends one row (with newline) for a state message: the [`row_values`], each printed in
/// Rust's shortest round-trip form (an integer-valued one without a decimal point).
pub fn push_row(out: &mut String, m: &PlantState) {
    let (v, n) = row_values(m);
    for (i, x) in v[..n].iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        let _ = write!(out, "{x}");
    }
    out.push('\n');
}

/// Why a time-series CSV could not be read back.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("timeseries.csv line {line}: {problem}")]
pub struct CsvError {
    /// 1-based line number.
    pub line: usize,
    /// What is wrong.
    pub problem: String,
}

/// Reads a time-series CSV back into state messages (the fields its columns carry; degrees back
/// to radians). The inverse of [`header`] and [`push_row`].
pub fn parse_csv(text: &str) -> Result<Vec<PlantState>, CsvError> {
    let mut lines = text.lines();
    let head = lines.next().ok_or_else(|| CsvError {
        line: 1,
        problem: "empty file".into(),
    })?;
    let names: Vec<&str> = head.split(',').collect();
    let count = |first: &dyn Fn(usize) -> String| {
        (0..)
            .take_while(|k| names.contains(&first(*k).as_str()))
            .count()
    };
    let wheels = count(&|k| format!("w{k}_{}", WHEEL_COLUMNS[0])).min(MAX_WHEELS);
    let engines = count(&|i| format!("e{i}_{}", ENGINE_COLUMNS[0])).min(MAX_ENGINES);
    // Every name, the wheels' and engines' too: a file of another layout with as many columns
    // (an older rollout's five per wheel, or one without the landing's columns) is refused,
    // not read into the wrong fields.
    if header(wheels, engines).trim_end() != head {
        return Err(CsvError {
            line: 1,
            problem: format!("not the rollout header: {head}"),
        });
    }
    lines
        .enumerate()
        .map(|(i, l)| {
            parse_row(l, wheels, engines).map_err(|problem| CsvError {
                line: i + 2,
                problem,
            })
        })
        .collect()
}

fn parse_row(line: &str, wheels: usize, engines: usize) -> Result<PlantState, String> {
    let v: Vec<f64> = line
        .split(',')
        .map(|x| x.parse::<f64>().map_err(|e| format!("`{x}`: {e}")))
        .collect::<Result<_, _>>()?;
    let want = COLUMNS.len() + wheels * WHEEL_COLUMNS.len() + engines * ENGINE_COLUMNS.len();
    if v.len() != want {
        return Err(format!("{} fields, expected {want}", v.len()));
    }
    let r = f64::to_radians;
    let tick = |x: f64| if x < 0.0 { u64::MAX } else { x as u64 };
    let mut m = PlantState {
        time_s: v[0],
        tick: v[1] as u64,
        x_ft: v[2],
        y_ft: v[3],
        heading_rad: r(v[4]),
        r_rps: r(v[5]),
        bank_rad: r(v[6]),
        pitch_rad: r(v[7]),
        u_fps: v[8],
        v_fps: v[9],
        sideslip_rad: r(v[10]),
        ground_speed_fps: v[11],
        airspeed_fps: v[12],
        rudder_rad: r(v[13]),
        aileron_rad: r(v[14]),
        elevator_rad: r(v[15]),
        nose_steer_rad: r(v[16]),
        nose_wheel_steer_rad: r(v[17]),
        brake_left: v[18],
        brake_right: v[19],
        wind_y_fps: v[20],
        command_tick: tick(v[21]),
        wind_tick: tick(v[22]),
        flags: v[23] as u32,
        brake_center: v[24],
        spoiler: v[25],
        spoilers_armed: v[26] as u32,
        spoiler_pos: v[27],
        autobrake: v[28] as u32,
        autobrake_pedal: v[29],
        wheel_count: wheels as u32,
        engine_count: engines as u32,
        ..PlantState::default()
    };
    for (k, w) in m.wheels.iter_mut().take(wheels).enumerate() {
        let c = &v[COLUMNS.len() + k * WHEEL_COLUMNS.len()..];
        (w.fz_lbf, w.fy_lbf, w.fx_lbf, w.slip_rad, w.steer_rad) =
            (c[0], c[1], c[2], r(c[3]), r(c[4]));
        (w.omega_radps, w.slip_ratio, w.brake_torque_lbf_ft) = (c[5], c[6], c[7]);
    }
    let first_engine = COLUMNS.len() + wheels * WHEEL_COLUMNS.len();
    for i in 0..engines {
        let c = &v[first_engine + i * ENGINE_COLUMNS.len()..];
        m.throttle[i] = c[0];
        if c[1] != 0.0 {
            m.reverse_bits |= 1 << i;
        }
        m.engines[i] = EngineState {
            thrust_lbf: c[2],
            spool: c[3],
            reverser_pos: c[4],
            failed: c[5] as u32,
            reverser_inop: 0,
        };
    }
    Ok(m)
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
    /// An empty recording of a plant with `wheels` wheels and `engines` engines.
    pub fn new(wheels: usize, engines: usize) -> Self {
        MemoryRecorder {
            csv: header(wheels, engines),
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

/// Keeps no row (and is handed none, [`Record::keeps_rows`]): a run wanted for its summary alone
/// ([`crate::inproc::run_summary`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct DiscardRecorder;

impl Record for DiscardRecorder {
    fn record(&mut self, _state: &PlantState) -> bool {
        true
    }
    fn keeps_rows(&self) -> bool {
        false
    }
}

/// Rows the writer thread's queue holds.
pub const RECORDER_QUEUE: usize = 1 << 16;

/// Writes `timeseries.csv` on its own thread. In [`DeliveryMode::Lockstep`] the recorder waits
/// for room in its queue; in [`DeliveryMode::RealTime`] it drops the row and says so.
#[derive(Debug)]
pub struct CsvRecorder {
    tx: crossbeam_channel::Sender<PlantState>,
    thread: std::thread::JoinHandle<std::io::Result<()>>,
    path: PathBuf,
    delivery: DeliveryMode,
}

impl CsvRecorder {
    /// Creates `path` and starts the writer thread, on `cpus` (empty: the caller's), for a
    /// plant with `wheels` wheels and `engines` engines.
    pub fn start(
        path: &Path,
        wheels: usize,
        engines: usize,
        delivery: DeliveryMode,
        cpus: &[usize],
    ) -> Result<Self, RuntimeError> {
        let io_err = |source| RuntimeError::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = std::fs::File::create(path).map_err(io_err)?;
        let (tx, rx) = crossbeam_channel::bounded::<PlantState>(RECORDER_QUEUE);
        let cpus = cpus.to_vec();
        let thread = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || {
                if !cpus.is_empty()
                    && let Err(e) = crate::rt::pin_to(&cpus)
                {
                    tracing::debug!("recorder: cpus {cpus:?} refused: {e}");
                }
                let mut w = std::io::BufWriter::new(file);
                w.write_all(header(wheels, engines).as_bytes())?;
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
            delivery,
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
        if self.delivery == DeliveryMode::Lockstep {
            self.tx.send(*state).is_ok()
        } else {
            self.tx.try_send(*state).is_ok()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_read_back_writes_the_same_text() {
        let mut m = PlantState {
            time_s: 1.25,
            tick: 1250,
            y_ft: -3.5,
            heading_rad: 0.1,
            rudder_rad: -0.2,
            nose_wheel_steer_rad: 0.08,
            brake_left: 0.5,
            brake_right: 0.25,
            command_tick: u64::MAX,
            wind_tick: 1249,
            flags: 5 | bridge::messages::state_flags::TAIL_WHEEL_LOCKED,
            wheel_count: 2,
            ..PlantState::default()
        };
        m.wheels[1].fz_lbf = 300.0;
        m.wheels[1].steer_rad = 0.3;
        for (k, w) in m.wheels[..2].iter_mut().enumerate() {
            let k = k as f64;
            w.omega_radps = 90.5 + k;
            w.slip_ratio = 0.125 + k / 2.0;
            w.brake_torque_lbf_ft = 4096.0 * (k + 1.0);
        }
        let mut csv = header(2, 0);
        push_row(&mut csv, &m);
        let back = parse_csv(&csv).unwrap();
        assert_eq!(back.len(), 1);
        let mut again = header(2, 0);
        push_row(&mut again, &back[0]);
        assert_eq!(again, csv);
        // The wheel's spin, slip ratio and brake torque: each in the column its name gives
        // (found by name, as any CSV reader finds it), and back into its own field.
        let names: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let values: Vec<f64> = csv
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        let at = |n: &str| values[names.iter().position(|h| *h == n).unwrap()];
        for k in 0..2 {
            let (w, b) = (&m.wheels[k], &back[0].wheels[k]);
            assert_eq!(at(&format!("w{k}_omega_radps")), w.omega_radps);
            assert_eq!(at(&format!("w{k}_slip_ratio")), w.slip_ratio);
            assert_eq!(
                at(&format!("w{k}_brake_torque_lbf_ft")),
                w.brake_torque_lbf_ft
            );
            assert_eq!(
                (b.omega_radps, b.slip_ratio, b.brake_torque_lbf_ft),
                (w.omega_radps, w.slip_ratio, w.brake_torque_lbf_ft)
            );
        }
        assert_eq!(
            (back[0].tick, back[0].command_tick, back[0].flags),
            (1250, u64::MAX, 21)
        );
        assert_eq!(
            (back[0].brake_left, back[0].brake_right),
            (0.5, 0.25),
            "each brake in its own column"
        );
        assert!((back[0].nose_wheel_steer_rad - 0.08).abs() < 1e-15);
    }

    #[test]
    fn a_wheels_columns_are_together_the_three_spin_columns_after_the_force_and_angle_ones() {
        let h = header(2, 0);
        let names: Vec<&str> = h.trim_end().split(',').collect();
        let per_wheel = [
            "fz_lbf",
            "fy_lbf",
            "fx_lbf",
            "slip_deg",
            "steer_deg",
            "omega_radps",
            "slip_ratio",
            "brake_torque_lbf_ft",
        ];
        let want: Vec<String> = (0..2)
            .flat_map(|k| per_wheel.iter().map(move |c| format!("w{k}_{c}")))
            .collect();
        assert_eq!(names[..COLUMNS.len()], *COLUMNS);
        assert_eq!(names[COLUMNS.len()..], want);
    }

    #[test]
    fn a_file_of_the_older_five_columns_per_wheel_is_refused_not_misread() {
        // Eight wheels of five columns are as many as five wheels of eight: only the names
        // tell the layouts apart.
        let mut old = COLUMNS.join(",");
        for k in 0..8 {
            for c in ["fz_lbf", "fy_lbf", "fx_lbf", "slip_deg", "steer_deg"] {
                old.push_str(&format!(",w{k}_{c}"));
            }
        }
        assert_eq!(
            old.split(',').count(),
            COLUMNS.len() + 5 * WHEEL_COLUMNS.len()
        );
        let row = vec!["0"; old.split(',').count()].join(",");
        let e = parse_csv(&format!("{old}\n{row}\n")).unwrap_err();
        assert_eq!(e.line, 1, "{e}");
        assert!(e.problem.contains("not the rollout header"), "{e}");
    }

    #[test]
    fn a_foreign_or_damaged_file_is_refused_with_its_line() {
        assert_eq!(parse_csv("a,b\n1,2\n").unwrap_err().line, 1);
        let mut csv = header(1, 1);
        csv.push_str("1,2,3\n");
        let e = parse_csv(&csv).unwrap_err();
        assert_eq!(e.line, 2, "{e}");
    }

    #[test]
    fn the_landings_columns_each_carry_their_own_field_and_read_back_into_it() {
        // Distinct values in every new field, two engines of three wheels: each found in the
        // column its name gives (by name, as any CSV reader finds it), read back to the bit.
        let mut m = PlantState {
            tick: 7,
            brake_center: 0.125,
            throttle: [0.7, 0.35, 0.9, 0.8],
            spoiler: 0.25,
            spoilers_armed: 1,
            spoiler_pos: 0.625,
            autobrake: 2,
            autobrake_pedal: 0.4375,
            reverse_bits: 0b10,
            wheel_count: 3,
            engine_count: 2,
            ..PlantState::default()
        };
        m.wheels[2].fz_lbf = 1234.5;
        m.engines[0] = EngineState {
            thrust_lbf: 5123.25,
            spool: 0.6875,
            reverser_pos: 0.0,
            failed: 0,
            reverser_inop: 0,
        };
        m.engines[1] = EngineState {
            thrust_lbf: -812.5,
            spool: 0.03125,
            reverser_pos: 0.75,
            failed: 1,
            reverser_inop: 0,
        };
        let mut csv = header(3, 2);
        push_row(&mut csv, &m);
        let names: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let values: Vec<f64> = csv
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(names.len(), values.len());
        let at = |n: &str| {
            values[names
                .iter()
                .position(|h| *h == n)
                .unwrap_or_else(|| panic!("no column {n}"))]
        };
        for (name, want) in [
            ("brake_center", 0.125),
            ("spoiler", 0.25),
            ("spoilers_armed", 1.0),
            ("spoiler_pos", 0.625),
            ("autobrake", 2.0),
            ("autobrake_pedal", 0.4375),
            ("w2_fz_lbf", 1234.5),
            ("e0_throttle", 0.7),
            ("e0_reverse", 0.0),
            ("e0_thrust_lbf", 5123.25),
            ("e0_spool", 0.6875),
            ("e0_reverser_pos", 0.0),
            ("e0_failed", 0.0),
            ("e1_throttle", 0.35),
            ("e1_reverse", 1.0),
            ("e1_thrust_lbf", -812.5),
            ("e1_spool", 0.03125),
            ("e1_reverser_pos", 0.75),
            ("e1_failed", 1.0),
        ] {
            assert_eq!(at(name), want, "{name}");
        }
        // Only the aircraft's engines: no third engine's columns (its lever is on the wire).
        assert!(!names.iter().any(|n| n.starts_with("e2_")));
        let back = &parse_csv(&csv).unwrap()[0];
        assert_eq!((back.wheel_count, back.engine_count), (3, 2));
        assert_eq!(back.active_engines(), &m.engines[..2]);
        assert_eq!(&back.throttle[..2], &m.throttle[..2]);
        assert_eq!(back.reverse_bits, m.reverse_bits);
        assert_eq!(
            (back.brake_center, back.spoiler, back.spoilers_armed),
            (0.125, 0.25, 1)
        );
        assert_eq!(
            (back.spoiler_pos, back.autobrake, back.autobrake_pedal),
            (0.625, 2, 0.4375)
        );
        let mut again = header(3, 2);
        push_row(&mut again, back);
        assert_eq!(again, csv);
        // Engine columns without the landing's fixed ones (a layout of none) are refused.
        let foreign = csv.replacen(",autobrake_pedal", ",x", 1);
        assert_eq!(parse_csv(&foreign).unwrap_err().line, 1);
    }
}
