//! The runs of the grid: one in-process run per case, or all its Monte Carlo seeds, on the
//! scalar plant one run at a time or on the batched plant ([`PlantMode`]), several runs per
//! SIMD instruction ([`runtime::batched`]). Either gives the same rows, to the bit.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use runtime::batched::CaseFailed;
use runtime::inproc;
use runtime::sim::Summary;

use super::{Grid, Outcome, Row, Tally, mc_seed};
use crate::error::{AnalysisError, Result};
use crate::parallel::Parallel;

/// Which plant steps a sweep's runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlantMode {
    /// One run at a time, [`plant::dynamics::Plant::step`].
    Scalar,
    /// Several runs per instruction, [`plant::batch::step_all`] (the default).
    #[default]
    Batched,
}

impl PlantMode {
    /// The mode named `scalar` or `batched`.
    pub fn from_name(name: &str) -> Option<PlantMode> {
        match name {
            "scalar" => Some(PlantMode::Scalar),
            "batched" => Some(PlantMode::Batched),
            _ => None,
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            PlantMode::Scalar => "scalar",
            PlantMode::Batched => "batched",
        }
    }
}

impl Grid {
    /// The overrides of every run of case `case`: the case's own, or one list per Monte Carlo
    /// seed (the seed last).
    pub fn runs(&self, case: usize) -> Vec<Vec<String>> {
        let o = self.overrides(case);
        if self.monte_carlo == 0 {
            return vec![o];
        }
        (0..self.monte_carlo)
            .map(|rep| {
                let mut o = o.clone();
                o.push(format!(
                    "wind.turbulence_seed={}",
                    mc_seed(self.seed, case, rep)
                ));
                o
            })
            .collect()
    }

    /// The row of case `case` from the outcomes of its runs ([`Grid::runs`]).
    pub fn row_of(&self, outcomes: &[Outcome]) -> Row {
        if self.monte_carlo == 0 {
            return Row::Single(outcomes[0]);
        }
        let mut t = Tally {
            runs: 0,
            left_runway_count: 0,
            ground_loop_count: 0,
        };
        for r in outcomes {
            t.runs += 1;
            t.left_runway_count += u32::from(r.left_runway);
            t.ground_loop_count += u32::from(r.ground_loop);
        }
        Row::Monte(t)
    }

    /// Runs `cases` on `plant`, side by side as `par` runs them, calling `done` as each run
    /// ends; the rows in the order of `cases`.
    pub fn run_cases(
        &self,
        cases: &[usize],
        plant: PlantMode,
        par: &impl Parallel,
        done: &(dyn Fn() + Sync),
    ) -> Result<Vec<Row>> {
        let runs: Vec<Vec<Vec<String>>> = cases.iter().map(|&c| self.runs(c)).collect();
        let flat: Vec<Vec<String>> = runs.iter().flatten().cloned().collect();
        let outcomes = run_many(&self.scenario, &flat, plant, par, done)?;
        let mut at = 0;
        Ok(runs
            .iter()
            .map(|r| {
                let row = self.row_of(&outcomes[at..at + r.len()]);
                at += r.len();
                row
            })
            .collect())
    }
}

/// Runs one scenario with overrides in process and takes its outcome; the case ends
/// `end_after_rest_s` after the aircraft came to rest (2 s unless the scenario or an override
/// says otherwise, 0 for the whole duration: [`runtime::scenario::Scenario::for_sweep`]).
pub fn run_one(scenario: &Path, overrides: &[String]) -> Result<Outcome> {
    let (sc, pilot) = load(scenario, overrides)?;
    let s = inproc::run_summary(&sc, &pilot).map_err(|source| AnalysisError::Case {
        overrides: overrides.to_vec(),
        source,
    })?;
    Ok(outcome(&s))
}

/// A sweep's case as [`run_one`] runs it.
fn load(
    scenario: &Path,
    overrides: &[String],
) -> Result<(runtime::scenario::Scenario, pilot_model::PilotConfig)> {
    let (sc, pilot) = inproc::load(scenario, overrides)?;
    Ok((sc.for_sweep(), pilot))
}

/// The envelope's outcome of a run's summary.
fn outcome(s: &Summary) -> Outcome {
    Outcome {
        left_runway: s.left_runway,
        left_runway_time_s: s.left_runway_time_s,
        peak_lateral_offset_ft: s.peak_lateral_offset_ft,
        peak_heading_deg: s.peak_heading_deg,
        rudder_saturation_time_s: s.rudder_saturation_time_s,
        ground_loop: s.peak_heading_deg.abs() > 90.0,
    }
}

/// Runs `scenario` once per override list in `runs` on `plant`, side by side as `par` runs
/// them, calling `done` as each run ends; the outcomes in the order of `runs`, each what
/// [`run_one`] gives. Batched, each of `par`'s threads keeps
/// [`runtime::batched::default_in_flight`] runs in flight, taking the next run as one ends.
pub fn run_many(
    scenario: &Path,
    runs: &[Vec<String>],
    plant: PlantMode,
    par: &impl Parallel,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<Outcome>> {
    if plant == PlantMode::Scalar {
        return par.try_map(runs.len(), |i| {
            let o = run_one(scenario, &runs[i]);
            done();
            o
        });
    }
    let next = AtomicUsize::new(0);
    let threads = par.threads().min(runs.len()).max(1);
    let parts = par.try_map(threads, |_| {
        // This thread's runs, in the order it took them.
        let taken = Mutex::new(Vec::new());
        let cases = std::iter::from_fn(|| {
            let i = next.fetch_add(1, Ordering::Relaxed);
            (i < runs.len()).then(|| {
                taken.lock().unwrap_or_else(|e| e.into_inner()).push(i);
                load(scenario, &runs[i])
            })
        });
        let results = runtime::batched::run_summaries(
            cases,
            runtime::batched::default_in_flight(),
            &mut |_| done(),
        );
        let taken = taken.into_inner().unwrap_or_else(|e| e.into_inner());
        Ok(taken.into_iter().zip(results).collect::<Vec<_>>())
    })?;
    let mut out: Vec<Option<Result<Outcome>>> = (0..runs.len()).map(|_| None).collect();
    for (i, r) in parts.into_iter().flatten() {
        out[i] = Some(match r {
            Ok(s) => Ok(outcome(&s)),
            Err(CaseFailed::Load(e)) => Err(e),
            Err(CaseFailed::Run(source)) => Err(AnalysisError::Case {
                overrides: runs[i].clone(),
                source,
            }),
        });
    }
    // The first error in the runs' order, as the scalar plant's map returns it.
    out.into_iter()
        .map(|o| o.unwrap_or(Err(AnalysisError::CaseLost)))
        .collect()
}

/// `rollout envelope`'s rows and limits on the batched plant against the scalar plant: the
/// README's grid (81 cases, its bisection) and a Monte Carlo grid of random seeds give the
/// same rows and limits, every value to the bit, and so the same envelope.csv.
#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use crate::envelope::{Grid, PlantMode, limits};
    use crate::parallel::Threads;

    fn scenario() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../configs/scenarios/sgs_1_34_bank_into_swerve.toml")
    }

    fn both(grid: &Grid) {
        let cases: Vec<usize> = (0..grid.cases).collect();
        let par = Threads(None);
        let scalar = grid
            .run_cases(&cases, PlantMode::Scalar, &par, &|| {})
            .unwrap();
        let batched = grid
            .run_cases(&cases, PlantMode::Batched, &par, &|| {})
            .unwrap();
        assert_eq!(format!("{scalar:?}"), format!("{batched:?}"));
        let ls = limits(grid, &scalar, PlantMode::Scalar, &par).unwrap();
        let lb = limits(grid, &batched, PlantMode::Batched, &par).unwrap();
        assert_eq!(format!("{ls:?}"), format!("{lb:?}"));
    }

    #[test]
    fn the_readme_grid_and_its_bisection_are_the_scalar_plant_s_to_the_bit() {
        let grid = Grid::new(
            &scenario(),
            &[
                "aircraft.gear[0].xn_ft=-0.5:1.5:0.25".into(),
                "wind.crosswind_fps=5:25:2.5".into(),
            ],
            &[],
            None,
            1,
            Some(0.25),
        )
        .unwrap();
        assert_eq!(grid.cases, 81);
        both(&grid);
    }

    #[test]
    fn a_monte_carlo_grid_of_random_seeds_is_the_scalar_plant_s_to_the_bit() {
        let seed = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(7, |d| d.as_nanos() as u64 % 1_000_000);
        eprintln!("Monte Carlo base seed {seed}");
        let grid = Grid::new(
            &scenario(),
            &["wind.crosswind_fps=10:20:5".into()],
            &[
                "wind.turbulence_model=dryden".into(),
                "wind.dryden_w20_fps=25.3".into(),
                "wind.dryden_height_ft=4".into(),
            ],
            Some(12),
            seed,
            None,
        )
        .unwrap();
        both(&grid);
    }
}
