//! envelope.csv: written from the rows of some cases, and read back.

use anyhow::{Context, Result, anyhow, bail};

use super::{Header, Outcome, Row, Tally, wilson95};

/// The first line of every `envelope.csv` starts with this, followed by the grid as JSON.
pub const HEADER_PREFIX: &str = "# rollout-envelope ";

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

/// The CSV text of rows (header line, column line, one line per row).
pub fn csv_text(header: &Header, cases: &[usize], rows: &[Row]) -> Result<String> {
    let g = &header.grid;
    let mut s = format!("{HEADER_PREFIX}{}\n", serde_json::to_string(header)?);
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
    s += &cols.join(",");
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
    Ok(s)
}

/// A parsed row: the varied keys' values and the outcome.
pub type KeyedRow = (Vec<f64>, Row);

/// Parses one envelope.csv back into its header and rows.
/// The varied keys' values are returned with each row.
pub fn parse_csv(text: &str, what: &str) -> Result<(Header, Vec<KeyedRow>)> {
    let mut lines = text.lines();
    let first = lines.next().unwrap_or("");
    let json = first
        .strip_prefix(HEADER_PREFIX)
        .ok_or_else(|| anyhow!("{what}: not an envelope.csv (no `{HEADER_PREFIX}` line)"))?;
    let header: Header = serde_json::from_str(json).with_context(|| format!("{what}: header"))?;
    let nk = header.grid.vary.len();
    lines.next();
    let mut rows = Vec::new();
    for (n, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != nk + 6 {
            bail!(
                "{what}: row {} has {} fields, expected {}",
                n + 1,
                f.len(),
                nk + 6
            );
        }
        let bad = |col: &str| anyhow!("{what}: row {}: bad {col}", n + 1);
        let num = |s: &str, col: &str| s.parse::<f64>().map_err(|_| bad(col));
        let int = |s: &str, col: &str| s.parse::<u32>().map_err(|_| bad(col));
        let optn = |s: &str, col: &str| -> Result<Option<f64>> {
            if s.is_empty() {
                Ok(None)
            } else {
                num(s, col).map(Some)
            }
        };
        let keys = f[..nk]
            .iter()
            .map(|s| num(s, "key value"))
            .collect::<Result<Vec<f64>>>()?;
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
    Ok((header, rows))
}
