//! One case of the grid: one in-process run, or all its Monte Carlo seeds.

use std::path::Path;

use runtime::inproc;

use super::{Grid, Outcome, Row, Tally, mc_seed};
use crate::error::{AnalysisError, Result};

impl Grid {
    /// Runs grid case `case` (all its seeds under Monte Carlo).
    pub fn run_case(&self, case: usize) -> Result<Row> {
        let o = self.overrides(case);
        if self.monte_carlo == 0 {
            return run_one(&self.scenario, &o).map(Row::Single);
        }
        let mut t = Tally {
            runs: 0,
            left_runway_count: 0,
            ground_loop_count: 0,
        };
        for rep in 0..self.monte_carlo {
            let mut o = o.clone();
            o.push(format!(
                "wind.turbulence_seed={}",
                mc_seed(self.seed, case, rep)
            ));
            let r = run_one(&self.scenario, &o)?;
            t.runs += 1;
            t.left_runway_count += u32::from(r.left_runway);
            t.ground_loop_count += u32::from(r.ground_loop);
        }
        Ok(Row::Monte(t))
    }
}

/// Runs one scenario with overrides in process and takes its outcome; the case ends
/// `end_after_rest_s` after the aircraft came to rest (2 s unless the scenario or an override
/// says otherwise, 0 for the whole duration: [`runtime::scenario::Scenario::for_sweep`]).
pub fn run_one(scenario: &Path, overrides: &[String]) -> Result<Outcome> {
    let (sc, pilot) = inproc::load(scenario, overrides)?;
    let sc = sc.for_sweep();
    let s = &inproc::run_summary(&sc, &pilot).map_err(|source| AnalysisError::Case {
        overrides: overrides.to_vec(),
        source,
    })?;
    Ok(Outcome {
        left_runway: s.left_runway,
        left_runway_time_s: s.left_runway_time_s,
        peak_lateral_offset_ft: s.peak_lateral_offset_ft,
        peak_heading_deg: s.peak_heading_deg,
        rudder_saturation_time_s: s.rudder_saturation_time_s,
        ground_loop: s.peak_heading_deg.abs() > 90.0,
    })
}
