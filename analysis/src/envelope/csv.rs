//! envelope.csv and its sidecar envelope.json: written from the rows of some cases, and read
//! back. The CSV is plain (a column line, then one line per row); the grid it belongs to and
//! which shard of it the file holds ([`Header`]) are in `envelope.json` in the same directory.

use std::path::{Path, PathBuf};

use thiserror::Error;

use super::{Header, Outcome, Row, Tally, wilson95};
use crate::error::AnalysisError;

/// The file name of the rows.
pub const CSV_FILE: &str = "envelope.csv";
/// The file name of the sidecar: the [`Header`] of the `envelope.csv` beside it, as JSON.
pub const SIDECAR_FILE: &str = "envelope.json";

/// Why an envelope directory (its envelope.csv and envelope.json) could not be read.
#[derive(Debug, Error)]
pub enum ReadError {
    /// The sidecar is not there (a CSV alone does not say which grid its rows are of).
    #[error(
        "{sidecar}: no such file: the grid of {csv} is read from it (`rollout envelope` writes \
         both into its --out directory)"
    )]
    MissingSidecar {
        /// The envelope.json looked for.
        sidecar: PathBuf,
        /// The envelope.csv it belongs to.
        csv: PathBuf,
    },
    /// A file could not be read.
    #[error("reading {path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What failed.
        #[source]
        source: std::io::Error,
    },
    /// The sidecar is not the JSON of a [`Header`].
    #[error("{path}: not an envelope grid")]
    Sidecar {
        /// The envelope.json.
        path: PathBuf,
        /// What failed.
        #[source]
        source: serde_json::Error,
    },
    /// The CSV's column line is not the one its grid gives.
    #[error("{path}: columns `{found}`, the grid in {SIDECAR_FILE} gives `{expected}`")]
    Columns {
        /// The envelope.csv.
        path: PathBuf,
        /// Its column line.
        found: String,
        /// The column line of the grid.
        expected: String,
    },
    /// A row that does not parse.
    #[error("{path}: row {row}: {what}")]
    Row {
        /// The envelope.csv.
        path: PathBuf,
        /// The row, 1-based after the column line.
        row: usize,
        /// What is wrong with it.
        what: String,
    },
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

/// The columns of the envelope.csv of a grid with `header`: the varied keys, then the outcome
/// (one run) or the tally (Monte Carlo).
pub fn columns(header: &Header) -> Vec<String> {
    let g = &header.grid;
    let mut cols: Vec<String> = g.vary.iter().map(|v| v.key.clone()).collect();
    if g.monte_carlo == 0 {
        cols.extend(
            [
                "left_runway",
                "left_runway_time_s",
                "peak_lateral_offset_ft",
                "peak_heading_deg",
                "rudder_saturation_time_s",
                "ground_loop",
            ]
            .map(String::from),
        );
    } else {
        cols.extend(
            [
                "runs",
                "left_runway_count",
                "p_left_runway",
                "p_low",
                "p_high",
                "ground_loop_count",
            ]
            .map(String::from),
        );
    }
    cols
}

/// The CSV text of rows (column line, one line per row).
pub fn csv_text(header: &Header, cases: &[usize], rows: &[Row]) -> String {
    let g = &header.grid;
    let mut s = columns(header).join(",");
    s.push('\n');
    for (&c, r) in cases.iter().zip(rows) {
        let mut f: Vec<String> = g.values(c).iter().map(|x| format!("{x}")).collect();
        match r {
            Row::Single(o) => f.extend([
                u8::from(o.left_runway).to_string(),
                opt(o.left_runway_time_s),
                format!("{}", o.peak_lateral_offset_ft),
                format!("{}", o.peak_heading_deg),
                opt(o.rudder_saturation_time_s),
                u8::from(o.ground_loop).to_string(),
            ]),
            Row::Monte(t) => {
                let (lo, hi) = wilson95(t.left_runway_count, t.runs);
                f.extend([
                    t.runs.to_string(),
                    t.left_runway_count.to_string(),
                    format!("{}", f64::from(t.left_runway_count) / f64::from(t.runs)),
                    format!("{lo}"),
                    format!("{hi}"),
                    t.ground_loop_count.to_string(),
                ]);
            }
        }
        s += &f.join(",");
        s.push('\n');
    }
    s
}

/// Writes `out/envelope.csv` (the rows of `cases`) and its sidecar `out/envelope.json`
/// (`header`, pretty-printed).
pub fn write_envelope(
    out: &Path,
    header: &Header,
    cases: &[usize],
    rows: &[Row],
) -> Result<(), AnalysisError> {
    let sidecar = out.join(SIDECAR_FILE);
    std::fs::write(&sidecar, serde_json::to_string_pretty(header)? + "\n")
        .map_err(|e| AnalysisError::write(sidecar, e))?;
    let csv = out.join(CSV_FILE);
    std::fs::write(&csv, csv_text(header, cases, rows)).map_err(|e| AnalysisError::write(csv, e))
}

/// A parsed row: the varied keys' values and the outcome.
pub type KeyedRow = (Vec<f64>, Row);

/// Reads the envelope in directory `dir`: the header from its envelope.json, the rows from its
/// envelope.csv (the varied keys' values with each row). A CSV without its sidecar is an error
/// naming the missing file.
pub fn read_envelope(dir: &Path) -> Result<(Header, Vec<KeyedRow>), ReadError> {
    let csv = dir.join(CSV_FILE);
    let sidecar = dir.join(SIDECAR_FILE);
    let read = |path: &Path| {
        std::fs::read_to_string(path).map_err(|source| ReadError::Io {
            path: path.to_path_buf(),
            source,
        })
    };
    let text = read(&csv)?;
    let json = match std::fs::read_to_string(&sidecar) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(ReadError::MissingSidecar { sidecar, csv });
        }
        r => r.map_err(|source| ReadError::Io {
            path: sidecar.clone(),
            source,
        })?,
    };
    let header: Header = serde_json::from_str(&json).map_err(|source| ReadError::Sidecar {
        path: sidecar.clone(),
        source,
    })?;
    let rows = parse_csv(&text, &header, &csv)?;
    Ok((header, rows))
}

/// Parses the text of the envelope.csv at `path` (named in errors) of a grid with `header`: its
/// column line must be the grid's; the varied keys' values are returned with each row.
pub fn parse_csv(text: &str, header: &Header, path: &Path) -> Result<Vec<KeyedRow>, ReadError> {
    let mut lines = text.lines();
    let found = lines.next().unwrap_or("");
    let expected = columns(header).join(",");
    if found != expected {
        return Err(ReadError::Columns {
            path: path.to_path_buf(),
            found: found.to_string(),
            expected,
        });
    }
    let nk = header.grid.vary.len();
    let mut rows = Vec::new();
    for (n, line) in lines.enumerate() {
        let bad = |what: String| ReadError::Row {
            path: path.to_path_buf(),
            row: n + 1,
            what,
        };
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != nk + 6 {
            return Err(bad(format!("{} fields, expected {}", f.len(), nk + 6)));
        }
        let num = |s: &str, col: &str| s.parse::<f64>().map_err(|_| bad(format!("bad {col}")));
        let int = |s: &str, col: &str| s.parse::<u32>().map_err(|_| bad(format!("bad {col}")));
        let optn = |s: &str, col: &str| -> Result<Option<f64>, ReadError> {
            if s.is_empty() {
                Ok(None)
            } else {
                num(s, col).map(Some)
            }
        };
        let keys = f[..nk]
            .iter()
            .map(|s| num(s, "key value"))
            .collect::<Result<Vec<f64>, ReadError>>()?;
        let f = &f[nk..];
        rows.push((
            keys,
            if header.grid.monte_carlo == 0 {
                Row::Single(Outcome {
                    left_runway: f[0] == "1",
                    left_runway_time_s: optn(f[1], "left_runway_time_s")?,
                    peak_lateral_offset_ft: num(f[2], "peak_lateral_offset_ft")?,
                    peak_heading_deg: num(f[3], "peak_heading_deg")?,
                    rudder_saturation_time_s: optn(f[4], "rudder_saturation_time_s")?,
                    ground_loop: f[5] == "1",
                })
            } else {
                Row::Monte(Tally {
                    runs: int(f[0], "runs")?,
                    left_runway_count: int(f[1], "left_runway_count")?,
                    ground_loop_count: int(f[5], "ground_loop_count")?,
                })
            },
        ));
    }
    Ok(rows)
}
