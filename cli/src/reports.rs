//! `rollout bench-report`, `soak-report` and `chaos-report`: the reports of the `ops` crate,
//! printed and drawn; a failed soak is an error after its report is out.

use std::path::Path;

use anyhow::{Result, bail};

use crate::plot;

/// `rollout bench-report`: prints the tables `ops::bench::report` wrote to `out/bench.md`.
pub fn bench(out: &Path, criterion: &Path) -> Result<()> {
    print!("{}", ops::bench::report(out, criterion)?);
    Ok(())
}

/// `rollout soak-report`: prints the report, draws `soak.svg/png`, fails if the soak did.
pub fn soak(out: &Path, scenario: &Path, launch_status: i32) -> Result<()> {
    let r = ops::soak::report(out, scenario, launch_status)?;
    print!("{}", r.markdown);
    plot::save_time_history(&r.figure, &out.join("soak"))?;
    if !r.verdict.failures.is_empty() {
        bail!("soak failed: {}", r.verdict.failures.join("; "));
    }
    Ok(())
}

/// `rollout chaos-report`: prints the report, draws `chaos.svg/png`, fails if the soak did.
pub fn chaos(out: &Path, scenario: &Path, set: &[String], launch_status: i32) -> Result<()> {
    let r = ops::chaos::report(out, scenario, set, launch_status)?;
    print!("{}", r.markdown);
    plot::save_time_history(&r.figure, &out.join("chaos"))?;
    if !r.verdict.failures.is_empty() {
        bail!("chaos soak failed: {}", r.verdict.failures.join("; "));
    }
    Ok(())
}
