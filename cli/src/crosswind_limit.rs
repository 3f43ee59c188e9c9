//! `rollout crosswind-limit`: the largest crosswind a touchdown scenario's pilot keeps on the
//! runway against the runway's friction, with and without reverse (`analysis::crosswind_limit`),
//! beside Airbus's table; `--certification`, each aircraft's dry limit against CS / 14 CFR
//! 25.237 and 23.233; `--braking`, the effective braking coefficient the anti-skid achieves
//! beside ESDU 71026's. Run on a rayon pool, written, printed and drawn.

use std::path::PathBuf;
use std::time::Instant;

use analysis::crosswind_limit::{self as xw, BrakingRow, CertificationRow, FrictionSweep, Search};
use anyhow::{Result, anyhow};
use clap::Args;

use crate::envelope::Pool;
use crate::plot;

/// The command line of `rollout crosswind-limit`.
#[derive(Args)]
pub struct CrosswindLimitArgs {
    /// Scenario file: one that starts at touchdown; with --certification one or more (one
    /// aircraft each); with --braking one rolling-start braking scenario.
    #[arg(required = true)]
    pub scenarios: Vec<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// The tire's peak friction coefficients: FROM:TO:STEP, each in (0, 2] (the runway is
    /// custom with mu_max = mu and mu_slide = 0.75 mu).
    #[arg(long, default_value = "0.1:0.6:0.05")]
    pub mu: String,
    /// The reverse modes (pilot.landing.reverse), comma separated.
    #[arg(long, value_delimiter = ',', default_value = "full,none")]
    pub reverse: Vec<String>,
    /// The largest crosswind tried, kt (less where the touchdown's 30 deg crab range ends).
    #[arg(long, default_value_t = 60.0)]
    pub max_kt: f64,
    /// The bisection's tolerance, kt.
    #[arg(long, default_value_t = 0.5)]
    pub tolerance_kt: f64,
    /// The coarse pass's step from 0 kt (it checks each row is monotone), kt.
    #[arg(long, default_value_t = 10.0)]
    pub coarse_step_kt: f64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Override a value in every run: KEY=VALUE (not the crosswind, crab or runway friction).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Each scenario's aircraft on a dry runway with its pilot file's reverse, against the
    /// crosswind certification asks to be demonstrated: certification.csv and .json.
    #[arg(long, conflicts_with_all = ["reverse", "mu", "braking"])]
    pub certification: bool,
    /// Straight braking runs at each --mu: the effective braking coefficient beside ESDU
    /// 71026's 0.2 mu + 0.7 mu^2: braking.csv and .json.
    #[arg(long, conflicts_with_all = ["reverse", "max_kt", "tolerance_kt", "coarse_step_kt"])]
    pub braking: bool,
}

/// `rollout crosswind-limit ...`.
pub fn crosswind_limit(a: &CrosswindLimitArgs) -> Result<()> {
    let pool = Pool::new(a.threads)?;
    let start = Instant::now();
    if a.braking {
        let scenario = one(a)?;
        let rows = xw::effective_braking(scenario, &a.set, &xw::parse_mu(&a.mu)?, &pool)?;
        xw::write(&a.out, "braking.csv", &xw::braking_csv(&rows))?;
        xw::write(
            &a.out,
            "braking.json",
            &serde_json::to_string_pretty(&rows)?,
        )?;
        print_braking(&rows);
    } else {
        let search = Search::new(a.max_kt, a.tolerance_kt, a.coarse_step_kt)?;
        if a.certification {
            let rows = xw::certification(&a.scenarios, &a.set, &search, &pool)?;
            xw::write(&a.out, "certification.csv", &xw::certification_csv(&rows))?;
            xw::write(
                &a.out,
                "certification.json",
                &serde_json::to_string_pretty(&rows)?,
            )?;
            print_certification(&rows);
        } else {
            let scenario = one(a)?;
            let mus = xw::parse_mu(&a.mu)?;
            let reverse = xw::parse_reverse(&a.reverse)?;
            let sweep = xw::friction_sweep(scenario, &a.set, &mus, &reverse, search, &pool)?;
            xw::write(&a.out, "crosswind_limit.csv", &sweep.csv())?;
            xw::write(
                &a.out,
                "summary.json",
                &serde_json::to_string_pretty(&sweep)?,
            )?;
            plot::save_crosswind_limit(&sweep.figure(), &a.out.join("crosswind_limit"))?;
            print_sweep(&sweep);
        }
    }
    eprintln!(
        "crosswind-limit: {:.1} s; written to {}",
        start.elapsed().as_secs_f64(),
        a.out.display()
    );
    Ok(())
}

/// The one scenario of a friction sweep or a braking run.
fn one(a: &CrosswindLimitArgs) -> Result<&std::path::Path> {
    match a.scenarios.as_slice() {
        [s] => Ok(s),
        _ => Err(anyhow!(analysis::AnalysisError::Usage(
            "one scenario (more than one only with --certification)"
        ))),
    }
}

fn kt(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.1}"))
}

fn print_sweep(s: &FrictionSweep) {
    println!(
        "{} ({}): largest crosswind kept on the runway, kt (search to {:.1} kt{}, tolerance {} kt)",
        s.base.aircraft,
        s.base.scenario.display(),
        s.base.top_kt(&s.search),
        if s.base.crab_cap_kt < s.search.max_kt {
            ", the 30 deg crab's"
        } else {
            ""
        },
        s.search.tolerance_kt
    );
    println!("mu    reverse  limit  fails at  by           monotone  Airbus (reported mu = mu)");
    for r in &s.rows {
        let mu = r.mu.unwrap_or(f64::NAN);
        println!(
            "{mu:<5} {:<8} {:>5}  {:>8}  {:<12} {:<9} {}",
            r.reverse.as_deref().unwrap_or("-"),
            kt(r.limit_kt),
            kt(r.bracket_high_kt),
            r.fails_by.map_or("-", |f| f.name()),
            if r.monotone { "yes" } else { "NO" },
            xw::airbus_max_crosswind_kt(mu)
        );
    }
}

fn print_certification(rows: &[CertificationRow]) {
    println!(
        "aircraft                         stall est. kt  required kt  dry limit kt  margin kt  monotone"
    );
    for r in rows {
        println!(
            "{:<32} {:>13.1}  {:>11.1}  {:>12}  {:>9}  {}",
            r.aircraft,
            r.stall_kt_estimate,
            r.required_kt,
            kt(r.limit.limit_kt),
            kt(r.margin_kt),
            if r.limit.monotone { "yes" } else { "NO" }
        );
    }
}

fn print_braking(rows: &[BrakingRow]) {
    println!("mu     mu_eff (model)  0.2 mu + 0.7 mu^2  decel ft/s^2");
    for r in rows {
        println!(
            "{:<6} {:>14.3}  {:>17.3}  {:>12.2}",
            r.mu, r.mu_eff, r.esdu_mu_eff, r.decel_fps2
        );
    }
}
