//! `rollout._rollout`: the simulator as a Python extension module, on top of the analysis library
//! (`rollout-analysis`) beside the CLI. Every function calls the same library function the
//! matching command does (`rollout simulate`, `roots`, `sweep`, `envelope`), so a result equals
//! the command's output for the same arguments. The `rollout` Python package wraps this module
//! (numpy arrays, dicts); errors raise `RolloutError` with the command's message, and the GIL is
//! released while a simulation or a linear model runs. It also exports the wire contract
//! (`bridge::contract`), the run names and the scenario loader to `rollout_pilot`, and `Sim`, a
//! scenario's plant stepped tick by tick from Python (the validation against JSBSim drives it).
#![deny(missing_docs)]

mod contract;
mod stepping;

use std::path::PathBuf;

use analysis::conditions::{SWEEP_COLUMNS, sweep_row};
use analysis::envelope::{self, Outcome, Row, Tally};
use analysis::parallel::{Serial, Threads};
use plant::linear::{LoadSplit, SweepVar};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyTuple};
use runtime::inproc;

pyo3::create_exception!(
    _rollout,
    RolloutError,
    PyValueError,
    "A bad scenario, override or argument, or a failed run: the `rollout` command's message."
);

/// A Python `RolloutError` carrying the message `rollout` prints after `rollout: error: `.
fn py_err(e: impl Into<anyhow::Error>) -> PyErr {
    RolloutError::new_err(format!("{:#}", e.into()))
}

fn load_split(load: &str) -> PyResult<LoadSplit> {
    load.parse()
        .map_err(|e: String| RolloutError::new_err(format!("load `{load}`: {e}")))
}

/// The run `rollout simulate SCENARIO --set ...` makes: the summary as JSON, the
/// `timeseries.csv` column names, and the rows' values (native-endian f64, row after row).
type SimulateResult = (String, Vec<String>, Py<PyBytes>);

/// Runs a scenario with `KEY=VALUE` overrides in this process.
#[pyfunction]
fn simulate(py: Python<'_>, scenario: PathBuf, overrides: Vec<String>) -> PyResult<SimulateResult> {
    let (summary, columns, values) = py
        .detach(|| -> anyhow::Result<_> {
            let (sc, pilot) = inproc::load(&scenario, &overrides)?;
            let r = inproc::run(&sc, &pilot)?;
            let header = runtime::record::header(sc.aircraft.gear.len(), sc.aircraft.engines.len());
            let columns: Vec<String> = header.trim_end().split(',').map(String::from).collect();
            let mut values = Vec::with_capacity(r.states.len() * columns.len() * 8);
            for s in &r.states {
                let (v, n) = runtime::record::row_values(s);
                anyhow::ensure!(
                    n == columns.len(),
                    "a row of {n} values, {} columns",
                    columns.len()
                );
                values.extend(v[..n].iter().flat_map(|x| x.to_ne_bytes()));
            }
            Ok((serde_json::to_string(&r.summary)?, columns, values))
        })
        .map_err(py_err)?;
    Ok((summary, columns, PyBytes::new(py, &values).unbind()))
}

/// `rollout roots --json`: the linear model of one condition, as JSON.
#[pyfunction]
#[pyo3(signature = (aircraft, speed_fps, xn_main_ft=None, load="main-only"))]
fn roots(
    py: Python<'_>,
    aircraft: PathBuf,
    speed_fps: f64,
    xn_main_ft: Option<f64>,
    load: &str,
) -> PyResult<String> {
    let load = load_split(load)?;
    py.detach(|| -> anyhow::Result<String> {
        let (_, m) = analysis::conditions::condition(&aircraft, speed_fps, xn_main_ft, load)?;
        Ok(serde_json::to_string(&m)?)
    })
    .map_err(py_err)
}

/// A sweep's columns (NaN where the model could not be built), `stable`, and the error of
/// each point (None where it was built).
type SweepResult = (Vec<String>, Vec<Vec<f64>>, Vec<bool>, Vec<Option<String>>);

/// `rollout sweep xn|speed`: the linear model at each of `values` (main-gear XN, ft, or
/// ground speed, ft/s).
#[pyfunction]
#[pyo3(signature = (aircraft, var, values, speed_fps=None, xn_main_ft=None, load="main-only"))]
fn sweep(
    py: Python<'_>,
    aircraft: PathBuf,
    var: &str,
    values: Vec<f64>,
    speed_fps: Option<f64>,
    xn_main_ft: Option<f64>,
    load: &str,
) -> PyResult<SweepResult> {
    let var = match var {
        "xn" => SweepVar::Xn,
        "speed" => SweepVar::Speed,
        _ => {
            return Err(RolloutError::new_err(format!(
                "sweep variable `{var}`: must be xn or speed"
            )));
        }
    };
    let load = load_split(load)?;
    let (_, _, results) = py
        .detach(|| {
            analysis::conditions::sweep_models(&aircraft, var, &values, speed_fps, xn_main_ft, load)
        })
        .map_err(py_err)?;
    let mut columns = vec![Vec::with_capacity(values.len()); SWEEP_COLUMNS.len()];
    let mut stable = Vec::with_capacity(values.len());
    let mut errors = Vec::with_capacity(values.len());
    for r in &results {
        let row = r.as_ref().map_or([f64::NAN; 10], sweep_row);
        for (c, x) in columns.iter_mut().zip(row) {
            c.push(x);
        }
        stable.push(r.as_ref().is_ok_and(|m| m.stable));
        errors.push(r.as_ref().err().map(|e| e.to_string()));
    }
    let names = SWEEP_COLUMNS.iter().map(|s| s.to_string()).collect();
    Ok((names, columns, stable, errors))
}

/// One row's outcome as a dict keyed by the envelope.csv columns (a flag as a bool, an empty
/// field as None).
fn row_dict<'py>(py: Python<'py>, row: &Row) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match row {
        Row::Single(o) => {
            d.set_item("left_runway", o.left_runway)?;
            d.set_item("left_runway_time_s", o.left_runway_time_s)?;
            d.set_item("peak_lateral_offset_ft", o.peak_lateral_offset_ft)?;
            d.set_item("peak_heading_deg", o.peak_heading_deg)?;
            d.set_item("rudder_saturation_time_s", o.rudder_saturation_time_s)?;
            d.set_item("ground_loop", o.ground_loop)?;
        }
        Row::Monte(t) => {
            let (lo, hi) = envelope::wilson95(t.left_runway_count, t.runs);
            d.set_item("runs", t.runs)?;
            d.set_item("left_runway_count", t.left_runway_count)?;
            d.set_item(
                "p_left_runway",
                f64::from(t.left_runway_count) / f64::from(t.runs),
            )?;
            d.set_item("p_low", lo)?;
            d.set_item("p_high", hi)?;
            d.set_item("ground_loop_count", t.ground_loop_count)?;
        }
    }
    Ok(d)
}

/// The row a [`row_dict`] holds back; a missing or mistyped key is an error naming it.
fn dict_row(d: &Bound<'_, PyDict>) -> PyResult<Row> {
    fn get<'py, T>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<T>
    where
        T: for<'a> FromPyObject<'a, 'py, Error = PyErr>,
    {
        d.get_item(key)?
            .ok_or_else(|| RolloutError::new_err(format!("envelope row: no `{key}`")))?
            .extract::<T>()
            .map_err(|e| RolloutError::new_err(format!("envelope row: `{key}`: {e}")))
    }
    if d.contains("runs")? {
        return Ok(Row::Monte(Tally {
            runs: get(d, "runs")?,
            left_runway_count: get(d, "left_runway_count")?,
            ground_loop_count: get(d, "ground_loop_count")?,
        }));
    }
    Ok(Row::Single(Outcome {
        left_runway: get(d, "left_runway")?,
        left_runway_time_s: get(d, "left_runway_time_s")?,
        peak_lateral_offset_ft: get(d, "peak_lateral_offset_ft")?,
        peak_heading_deg: get(d, "peak_heading_deg")?,
        rudder_saturation_time_s: get(d, "rudder_saturation_time_s")?,
        ground_loop: get(d, "ground_loop")?,
    }))
}

/// One envelope case: the outcome `rollout envelope` tabulates for a run of `scenario` with
/// these overrides.
#[pyfunction]
fn envelope_case<'py>(
    py: Python<'py>,
    scenario: PathBuf,
    overrides: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let o = py
        .detach(|| envelope::run_one(&scenario, &overrides))
        .map_err(py_err)?;
    row_dict(py, &Row::Single(o))
}

/// The plant named `"batched"` or `"scalar"`.
fn plant_mode(name: &str) -> PyResult<envelope::PlantMode> {
    envelope::PlantMode::from_name(name).ok_or_else(|| {
        RolloutError::new_err(format!("plant `{name}`: it is \"batched\" or \"scalar\""))
    })
}

/// The arguments a grid was built from (what pickling it carries).
#[derive(Clone)]
struct GridArgs {
    scenario: PathBuf,
    vary: Vec<String>,
    set: Vec<String>,
    monte_carlo: Option<u32>,
    seed: u64,
    refine: Option<f64>,
}

/// The grid of `rollout envelope SCENARIO --vary ... [--set ...] [--monte-carlo N --seed S]
/// [--refine T]`, checked as the command checks it; cases are numbered in its row order.
#[pyclass(frozen, module = "rollout._rollout")]
struct Grid {
    grid: envelope::Grid,
    args: GridArgs,
}

#[pymethods]
impl Grid {
    #[new]
    #[pyo3(signature = (scenario, vary, set=Vec::new(), monte_carlo=None, seed=1, refine=None))]
    fn new(
        py: Python<'_>,
        scenario: PathBuf,
        vary: Vec<String>,
        set: Vec<String>,
        monte_carlo: Option<u32>,
        seed: u64,
        refine: Option<f64>,
    ) -> PyResult<Self> {
        let args = GridArgs {
            scenario,
            vary,
            set,
            monte_carlo,
            seed,
            refine,
        };
        let a = args.clone();
        let grid = py
            .detach(move || {
                envelope::Grid::new(
                    &a.scenario,
                    &a.vary,
                    &a.set,
                    a.monte_carlo,
                    a.seed,
                    a.refine,
                )
            })
            .map_err(py_err)?;
        Ok(Grid { grid, args })
    }

    /// Number of cases.
    #[getter]
    fn cases(&self) -> usize {
        self.grid.cases
    }

    /// The varied keys, first (slowest) first.
    #[getter]
    fn keys(&self) -> Vec<String> {
        self.grid.vary.iter().map(|v| v.key.clone()).collect()
    }

    /// The `KEY=VALUE` overrides of case `case` (what `rollout simulate --set` takes).
    fn overrides(&self, case: usize) -> PyResult<Vec<String>> {
        self.check(case)?;
        Ok(self.grid.overrides(case))
    }

    /// Runs `cases` on this thread, the GIL released, on `plant` (`"batched"`: several runs
    /// per SIMD instruction; `"scalar"`: one at a time; the rows are the same to the bit); one
    /// row dict per case.
    #[pyo3(signature = (cases, plant="batched"))]
    fn run_cases<'py>(
        &self,
        py: Python<'py>,
        cases: Vec<usize>,
        plant: &str,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        for &c in &cases {
            self.check(c)?;
        }
        let mode = plant_mode(plant)?;
        let rows = py
            .detach(|| self.grid.run_cases(&cases, mode, &Serial, &|| {}))
            .map_err(py_err)?;
        rows.iter().map(|r| row_dict(py, r)).collect()
    }

    /// Writes the envelope.csv, envelope.json and summary.json `rollout envelope` writes into
    /// `out` from the rows of every case, in case order (the plots are the command's: this module
    /// links no plotting); a `--refine` bisection runs on `plant`.
    #[pyo3(signature = (rows, out, plant="batched"))]
    fn write(
        &self,
        py: Python<'_>,
        rows: Vec<Bound<'_, PyDict>>,
        out: PathBuf,
        plant: &str,
    ) -> PyResult<()> {
        let mode = plant_mode(plant)?;
        if rows.len() != self.grid.cases {
            return Err(RolloutError::new_err(format!(
                "{} rows for a grid of {} cases",
                rows.len(),
                self.grid.cases
            )));
        }
        let rows = rows.iter().map(dict_row).collect::<PyResult<Vec<Row>>>()?;
        py.detach(|| envelope::finish(&self.grid, &rows, &out, mode, &Threads(None)).map(|_| ()))
            .map_err(py_err)
    }

    /// Pickles as the arguments it was built from (a Dask worker rebuilds and re-checks it).
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let a = &self.args;
        let args = (
            a.scenario.clone(),
            a.vary.clone(),
            a.set.clone(),
            a.monte_carlo,
            a.seed,
            a.refine,
        )
            .into_pyobject(py)?;
        Ok((py.get_type::<Grid>().into_any(), args))
    }
}

impl Grid {
    fn check(&self, case: usize) -> PyResult<()> {
        if case < self.grid.cases {
            Ok(())
        } else {
            Err(RolloutError::new_err(format!(
                "case {case}: the grid has {} cases",
                self.grid.cases
            )))
        }
    }
}

/// The module.
#[pymodule]
fn _rollout(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("RolloutError", m.py().get_type::<RolloutError>())?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(roots, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(envelope_case, m)?)?;
    m.add_class::<Grid>()?;
    m.add_class::<stepping::Sim>()?;
    m.add_function(wrap_pyfunction!(contract::wire_contract, m)?)?;
    m.add_function(wrap_pyfunction!(contract::run_names, m)?)?;
    m.add_function(wrap_pyfunction!(contract::load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(contract::fgnetfdm_decode, m)?)?;
    m.add_function(wrap_pyfunction!(contract::fgnetfdm_of_state, m)?)?;
    Ok(())
}
