//! The linear model at one condition and along a sweep: what `rollout roots` and `rollout sweep`
//! print and the Python module's `roots` and `sweep` return.

use std::fmt::Write as _;
use std::path::Path;

use plant::aircraft::Aircraft;
use plant::linear::{self, LoadSplit, Mode, RolloutModel, SweepVar};

use crate::error::{AnalysisError, Result};
use crate::range::Range;

/// The most points a sweep takes.
pub const MAX_SWEEP_POINTS: usize = 10_000_000;

/// Loads an aircraft and optionally moves its main gear.
pub fn load_aircraft(path: &Path, xn_main_ft: Option<f64>) -> Result<Aircraft> {
    let mut ac = Aircraft::load(path)?;
    if let Some(x) = xn_main_ft {
        if !(x.is_finite() && x.abs() <= 500.0) {
            return Err(AnalysisError::OutOfRange {
                option: "--xn-main-ft",
                allowed: "finite, within +/-500 ft",
                value: x,
            });
        }
        ac.set_main_xn_ft(x);
    }
    Ok(ac)
}

/// The human-readable report of one condition.
pub fn report(ac: &Aircraft, m: &RolloutModel) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} at {:.2} ft/s, main gear XN {:+.3} ft, load {}",
        ac.name, m.speed_fps, m.xn_main_ft, m.load
    );
    let _ = writeln!(
        s,
        "dynamic pressure {:.4} lbf/ft^2, total tire load {:.1} lbf",
        m.dynamic_pressure_psf, m.total_tire_load_lbf
    );
    let a = &m.aero;
    let _ = writeln!(
        s,
        "aero:        Yv {:+.5e} 1/s   Yr {:+.5e} ft/s   Nv {:+.5e} 1/(ft s)   Nr {:+.5e} 1/s",
        a.yv, a.yr, a.nv, a.nr
    );
    for w in &m.wheels {
        let d = &w.derivatives;
        let _ = writeln!(
            s,
            "tire {:<8} ({}, Fz {:.1} lbf, XN {:+.2} ft): dYv {:+.5e}  dYr {:+.5e}  dNv {:+.5e}  dNr {:+.5e}",
            w.name, w.formula, w.fz_lbf, w.xn_ft, d.dyv, d.dyr, d.dnv, d.dnr
        );
        if let Some(st) = &w.steering {
            let _ = writeln!(
                s,
                "     steering (Eq. 9): dY/dPS {:+.5e} ft/s^2/rad  dN/dPS {:+.5e} 1/s^2/rad",
                st.dy_delta, st.dn_delta
            );
        }
    }
    let _ = writeln!(s, "A = [{:+.6e} {:+.6e}]", m.a[0][0], m.a[0][1]);
    let _ = writeln!(s, "    [{:+.6e} {:+.6e}]", m.a[1][0], m.a[1][1]);
    for r in &m.roots {
        let _ = writeln!(s, "root {:+.6} {:+.6}i", r.re, r.im);
    }
    for mode in &m.modes {
        let _ = match mode {
            Mode::Real {
                root,
                time_constant_s,
            } if *root < 0.0 => {
                writeln!(
                    s,
                    "real root {root:+.5} 1/s: subsides, time constant {time_constant_s:.4} s"
                )
            }
            Mode::Real { root, .. } => writeln!(
                s,
                "real root {root:+.5} 1/s: DIVERGES, time to double {:.4} s",
                std::f64::consts::LN_2 / root
            ),
            Mode::Oscillatory {
                natural_frequency_rad_s,
                damping_ratio,
            } => writeln!(
                s,
                "oscillatory pair: natural frequency {natural_frequency_rad_s:.5} rad/s, damping ratio {damping_ratio:.5}"
            ),
        };
    }
    let _ = writeln!(s, "{}", if m.stable { "STABLE" } else { "UNSTABLE" });
    s
}

/// The aircraft of `rollout roots` (its main gear moved to `xn`, if given) and its linear model
/// at one condition.
pub fn condition(
    aircraft: &Path,
    speed_fps: f64,
    xn: Option<f64>,
    load: LoadSplit,
) -> Result<(Aircraft, RolloutModel)> {
    let ac = load_aircraft(aircraft, xn)?;
    let m = linear::rollout_model(&ac, speed_fps, load)?;
    Ok((ac, m))
}

/// The values of `rollout sweep --from --to --step` (at most [`MAX_SWEEP_POINTS`]); a bad
/// range is an error naming the three options as given.
pub fn sweep_range(from: f64, to: f64, step: f64) -> Result<Range> {
    Range::new(from, to, step, MAX_SWEEP_POINTS).map_err(|source| AnalysisError::Range {
        what: format!("--from {from} --to {to} --step {step}"),
        source,
    })
}

/// The numeric columns of `rollout sweep --csv`, in order (`stable` follows them).
pub const SWEEP_COLUMNS: [&str; 10] = [
    "speed_fps",
    "xn_main_ft",
    "a11",
    "a12",
    "a21",
    "a22",
    "root1_re",
    "root1_im",
    "root2_re",
    "root2_im",
];

/// The values of the [`SWEEP_COLUMNS`] of one model.
pub fn sweep_row(m: &RolloutModel) -> [f64; 10] {
    [
        m.speed_fps,
        m.xn_main_ft,
        m.a[0][0],
        m.a[0][1],
        m.a[1][0],
        m.a[1][1],
        m.roots[0].re,
        m.roots[0].im,
        m.roots[1].re,
        m.roots[1].im,
    ]
}

/// The model at each point of a sweep, or why there is none.
pub type SweepModels = Vec<Result<RolloutModel, linear::LinearError>>;

/// The models of a sweep of `var` over `values` (one error in place of each condition the
/// model cannot be built at) and the speed an XN sweep runs at: an XN sweep needs `speed_fps`
/// and takes no `xn_main_ft`; a speed sweep takes no `speed_fps`.
pub fn sweep_models(
    aircraft: &Path,
    var: SweepVar,
    values: &[f64],
    speed_fps: Option<f64>,
    xn_main_ft: Option<f64>,
    load: LoadSplit,
) -> Result<(Aircraft, f64, SweepModels)> {
    let speed = match var {
        SweepVar::Xn => speed_fps.ok_or(AnalysisError::Usage("an XN sweep needs --speed-fps"))?,
        SweepVar::Speed if speed_fps.is_some() => {
            return Err(AnalysisError::Usage("a speed sweep takes no --speed-fps"));
        }
        SweepVar::Speed => 0.0,
    };
    if var == SweepVar::Xn && xn_main_ft.is_some() {
        return Err(AnalysisError::Usage("an XN sweep takes no --xn-main-ft"));
    }
    let ac = load_aircraft(aircraft, xn_main_ft)?;
    let results = linear::sweep(&ac, var, values, speed, load);
    Ok((ac, speed, results))
}
