//! The largest 90 deg crosswind the pilot keeps on the runway, from touchdown: against the
//! runway's friction with and without reverse thrust (beside Airbus's recommended maximum
//! crosswind by reported friction), and on a dry runway against what certification asks to be
//! demonstrated (CS 25.237 / 14 CFR 25.237, 14 CFR 23.233).
//!
//! Every crosswind tried starts from the scenario's `[touchdown]` with the crab that tracks the
//! centerline in that wind, `crab = -asin(crosswind / airspeed)` (the scenario's own crab is
//! ignored); its gusts and turbulence stay as written unless `--set` changes them. A run fails
//! when the c.g. leaves the runway, when it ground-loops (|heading| beyond 90 deg) or when it
//! has not come to rest by the end of its `duration_s` ([`Failure`]). Each row's limit is found
//! by a coarse pass from 0 kt (which also checks that the row is monotone) and then the bisection
//! of the envelope ([`crate::envelope::bisect`]).
//!
//! Friction: a reported runway friction coefficient is a ground tester's reading, the peak
//! friction of its measuring wheel slipping but still rolling (ICAO Annex 14 / Airport Services
//! Manual Part 2). The model takes the tire's peak coefficient equal to it ([`tire_mu_max`]),
//! with the sliding coefficient at 0.75 of it as the named surfaces have; docs/validation.md
//! ("The crosswind limit against runway friction") says what follows from that.

use std::path::{Path, PathBuf};

use plant::config::ConfigError;
use runtime::inproc;
use runtime::sim::Summary;
use serde::Serialize;

use crate::envelope::{bisect, first_leaving};
use crate::error::{AnalysisError, Result};
use crate::parallel::Parallel;
use crate::range::Range;

/// Feet per second in one knot.
pub const FPS_PER_KT: f64 = 1.687_809_857_101_2;

/// The named surfaces' sliding coefficient over their peak one (dry 0.60 / 0.80, wet, snow).
pub const MU_SLIDE_PER_MU_MAX: f64 = 0.75;

/// The largest crab a `[touchdown]` takes, deg ([`plant::touchdown::MAX_CRAB_DEG`]): it caps the
/// crosswind tried at `airspeed sin(30 deg)`.
pub const MAX_CRAB_DEG: f64 = plant::touchdown::MAX_CRAB_DEG;

/// The most friction values one sweep takes.
pub const MAX_MU_VALUES: usize = 200;

/// One band of Airbus's Table 1 (Flight Operations Briefing Note 8.7, "Crosswind Landings"):
/// the maximum recommended crosswind for a reported friction coefficient from `from` up to
/// (not including) the next band's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AirbusBand {
    /// The lowest reported coefficient of the band (two decimals, as reported); 0 for the last.
    pub reported_mu_from: f64,
    /// The reported braking action, as the table names it.
    pub braking_action: &'static str,
    /// The maximum recommended crosswind, kt.
    pub crosswind_kt: f64,
}

/// Airbus's Table 1, from the best band down: 0.40 and above 35 kt, 0.36-0.39 30 kt, 0.30-0.35
/// 25 kt, 0.26-0.29 20 kt, 0.25 and below 15 kt.
pub const AIRBUS_TABLE_1: [AirbusBand; 5] = [
    AirbusBand {
        reported_mu_from: 0.40,
        braking_action: "good",
        crosswind_kt: 35.0,
    },
    AirbusBand {
        reported_mu_from: 0.36,
        braking_action: "good/medium",
        crosswind_kt: 30.0,
    },
    AirbusBand {
        reported_mu_from: 0.30,
        braking_action: "medium",
        crosswind_kt: 25.0,
    },
    AirbusBand {
        reported_mu_from: 0.26,
        braking_action: "medium/poor",
        crosswind_kt: 20.0,
    },
    AirbusBand {
        reported_mu_from: 0.0,
        braking_action: "poor",
        crosswind_kt: 15.0,
    },
];

/// Airbus's recommended maximum crosswind at a reported friction coefficient, kt.
pub fn airbus_max_crosswind_kt(reported_mu: f64) -> f64 {
    AIRBUS_TABLE_1
        .iter()
        .find(|b| reported_mu >= b.reported_mu_from - 1e-9)
        .map_or(AIRBUS_TABLE_1[4].crosswind_kt, |b| b.crosswind_kt)
}

/// The model's tire peak friction coefficient for a reported runway friction coefficient: the
/// same number. Both are the peak of a braked wheel that still rolls (ICAO Annex 14 / Airport
/// Services Manual Part 2 for the tester's reading); the tester's small tire, its speed and
/// slip are not an aircraft tire's (docs/validation.md says what that leaves out).
pub fn tire_mu_max(reported_mu: f64) -> f64 {
    reported_mu
}

/// The effective braking coefficient an aircraft's anti-skid braking system achieves on a tire
/// peak coefficient `mu_max`, from the NASA/FAA B-727 and B-737 tests (Yager et al.) as the
/// ESDU 71026 model gives it: `0.2 mu_max + 0.7 mu_max^2`, for `mu_max <= 0.7`.
pub fn esdu_mu_eff(mu_max: f64) -> f64 {
    0.2 * mu_max + 0.7 * mu_max * mu_max
}

/// The tire peak coefficient whose ESDU 71026 effective braking coefficient is `mu_eff` (the
/// inverse of [`esdu_mu_eff`]): where Airbus's table would sit if a reported coefficient were
/// the aircraft's effective braking coefficient instead of a tester's peak.
pub fn esdu_mu_max_for_eff(mu_eff: f64) -> f64 {
    (-0.2 + (0.04 + 2.8 * mu_eff).sqrt()) / 1.4
}

/// Why a run counts as not kept on the runway.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Failure {
    /// The c.g. went farther than half the runway width from the centerline.
    LeftRunway,
    /// |heading| went beyond 90 deg.
    GroundLoop,
    /// It was still moving at the end of the scenario's `duration_s`.
    NotStopped,
}

impl Failure {
    /// The verdict of a run's summary: `None` when it stayed on, stopped and did not loop.
    pub fn of(s: &Summary) -> Option<Failure> {
        if s.left_runway {
            Some(Failure::LeftRunway)
        } else if s.peak_heading_deg.abs() > 90.0 {
            Some(Failure::GroundLoop)
        } else if s.rest_time_s.is_none() {
            Some(Failure::NotStopped)
        } else {
            None
        }
    }

    /// The name written in the CSV and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Failure::LeftRunway => "left_runway",
            Failure::GroundLoop => "ground_loop",
            Failure::NotStopped => "not_stopped",
        }
    }
}

/// How a sweep's crosswinds are tried.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Search {
    /// The largest crosswind tried, kt (`--max-kt`; capped by the crab range).
    pub max_kt: f64,
    /// The bisection's tolerance, kt.
    pub tolerance_kt: f64,
    /// The coarse pass's step from 0 kt, kt.
    pub coarse_step_kt: f64,
}

impl Search {
    /// Checks the numbers: each > 0, `max_kt` within the scenario's wind range (200 ft/s).
    pub fn new(max_kt: f64, tolerance_kt: f64, coarse_step_kt: f64) -> Result<Search> {
        let top = 200.0 / FPS_PER_KT;
        if !(max_kt.is_finite() && max_kt > 0.0 && max_kt <= top) {
            return Err(bad(
                format!("--max-kt {max_kt}"),
                format!("must be in (0, {top:.1}] kt (wind.crosswind_fps is at most 200 ft/s)"),
            ));
        }
        if !(tolerance_kt.is_finite() && tolerance_kt > 0.0 && tolerance_kt <= max_kt) {
            return Err(bad(
                format!("--tolerance-kt {tolerance_kt}"),
                format!("must be in (0, --max-kt = {max_kt}] kt"),
            ));
        }
        if !(coarse_step_kt.is_finite() && coarse_step_kt >= tolerance_kt) {
            return Err(bad(
                format!("--coarse-step-kt {coarse_step_kt}"),
                format!("must be a number of kt, at least --tolerance-kt = {tolerance_kt}"),
            ));
        }
        Ok(Search {
            max_kt,
            tolerance_kt,
            coarse_step_kt,
        })
    }
}

/// One scenario checked for a crosswind search: it starts at touchdown.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Base {
    /// The scenario file, as given.
    pub scenario: PathBuf,
    /// The fixed overrides, as given.
    pub set: Vec<String>,
    /// The aircraft's name.
    pub aircraft: String,
    /// The aircraft's weight, lbf.
    pub weight_lbf: f64,
    /// The touchdown's true airspeed, ft/s.
    pub airspeed_fps: f64,
    /// +1 for a crosswind from the left (air moving toward +y), -1 from the right: the
    /// scenario's own side (left when it has none).
    pub side: f64,
    /// The scenario's own crab, deg (replaced in every run).
    pub scenario_crab_deg: f64,
    /// The largest crosswind the crab range allows, kt: `airspeed sin(30 deg)`.
    pub crab_cap_kt: f64,
}

/// The keys a crosswind search sets itself, refused in `--set`.
const OWN_KEYS: [&str; 5] = [
    "wind.crosswind_fps",
    "touchdown.crab_deg",
    "runway.surface",
    "runway.mu_max",
    "runway.mu_slide",
];

impl Base {
    /// Loads `scenario` with `set` and checks that it starts at touchdown and that `set` leaves
    /// the crosswind, the crab and the runway's friction to the search.
    pub fn new(scenario: &Path, set: &[String]) -> Result<Base> {
        for s in set {
            let key = s.split_once('=').map_or(s.as_str(), |(k, _)| k).trim();
            if OWN_KEYS.contains(&key) {
                return Err(bad(
                    format!("--set {s}"),
                    "the crosswind limit sets wind.crosswind_fps, touchdown.crab_deg and the runway's friction itself (--mu, or a dry runway with --certification)",
                ));
            }
        }
        let (sc, _) = inproc::load(scenario, set)?;
        let td = sc.touchdown.ok_or_else(|| {
            AnalysisError::Config(ConfigError::key(
                scenario,
                "touchdown",
                "missing: the crosswind limit needs a scenario that starts at touchdown ([touchdown] instead of [initial]), whose crab it sets from the crosswind",
            ))
        })?;
        let side = if sc.wind.crosswind_fps < 0.0 {
            -1.0
        } else {
            1.0
        };
        let crab_cap_kt = td.airspeed_fps * MAX_CRAB_DEG.to_radians().sin() / FPS_PER_KT;
        Ok(Base {
            scenario: scenario.to_path_buf(),
            set: set.to_vec(),
            aircraft: sc.aircraft.name.clone(),
            weight_lbf: sc.aircraft.mass.mass_slug * plant::units::G_FPS2,
            airspeed_fps: td.airspeed_fps,
            side,
            scenario_crab_deg: td.crab_rad.to_degrees(),
            crab_cap_kt: (crab_cap_kt * 1e6).floor() / 1e6,
        })
    }

    /// The touchdown crab that tracks the centerline in a crosswind of `crosswind_kt` from the
    /// scenario's side, deg: `-asin(crosswind / airspeed)`.
    pub fn crab_deg(&self, crosswind_kt: f64) -> f64 {
        let w = self.side * crosswind_kt * FPS_PER_KT;
        -(w / self.airspeed_fps).clamp(-1.0, 1.0).asin().to_degrees()
    }

    /// The overrides of one run: `--set`, the runway (`mu`: a custom runway with
    /// `mu_slide = 0.75 mu`; `None`: `dry`), the reverse mode (`None`: the pilot file's), the
    /// crosswind and its crab. Exactly what `rollout simulate --set ...` takes for the same run.
    pub fn overrides(
        &self,
        mu: Option<f64>,
        reverse: Option<&str>,
        crosswind_kt: f64,
    ) -> Vec<String> {
        let mut o = self.set.clone();
        match mu {
            Some(mu) => {
                o.push("runway.surface=custom".into());
                o.push(format!("runway.mu_max={mu}"));
                o.push(format!("runway.mu_slide={}", MU_SLIDE_PER_MU_MAX * mu));
            }
            None => o.push("runway.surface=dry".into()),
        }
        if let Some(r) = reverse {
            o.push(format!("pilot.landing.reverse={r}"));
        }
        o.push(format!(
            "wind.crosswind_fps={}",
            self.side * crosswind_kt * FPS_PER_KT
        ));
        o.push(format!(
            "touchdown.crab_deg={}",
            self.crab_deg(crosswind_kt)
        ));
        o
    }

    /// Runs one crosswind and gives its verdict.
    pub fn try_one(
        &self,
        mu: Option<f64>,
        reverse: Option<&str>,
        crosswind_kt: f64,
    ) -> Result<Option<Failure>> {
        let o = self.overrides(mu, reverse, crosswind_kt);
        let (sc, pilot) = inproc::load(&self.scenario, &o)?;
        let s =
            inproc::run_summary(&sc.for_sweep(), &pilot).map_err(|source| AnalysisError::Case {
                overrides: o,
                source,
            })?;
        Ok(Failure::of(&s))
    }

    /// The largest crosswind tried: `search.max_kt`, or less where the crab range ends.
    pub fn top_kt(&self, search: &Search) -> f64 {
        search.max_kt.min(self.crab_cap_kt)
    }

    /// The limit along one row (`mu` and `reverse` fixed): the coarse pass from 0 kt by
    /// `search.coarse_step_kt` to the top, then the bisection between its last staying and
    /// first failing value.
    pub fn limit(
        &self,
        mu: Option<f64>,
        reverse: Option<&str>,
        search: &Search,
    ) -> Result<RowLimit> {
        let top = self.top_kt(search);
        let n = (top / search.coarse_step_kt).floor() as usize;
        let mut xs: Vec<f64> = (0..=n).map(|i| i as f64 * search.coarse_step_kt).collect();
        if top - xs[n] > 1e-9 {
            xs.push(top);
        }
        let verdicts: Vec<Option<Failure>> = xs
            .iter()
            .map(|&x| self.try_one(mu, reverse, x))
            .collect::<Result<_>>()?;
        let leaves: Vec<bool> = verdicts.iter().map(Option::is_some).collect();
        let (first, monotone) = first_leaving(&leaves);
        let mut row = RowLimit {
            mu,
            reverse: reverse.map(str::to_string),
            limit_kt: None,
            bracket_low_kt: None,
            bracket_high_kt: None,
            monotone,
            fails_by: None,
            coarse: xs
                .iter()
                .zip(&verdicts)
                .map(|(&x, v)| (x, v.map(Failure::name)))
                .collect(),
            runs: xs.len() as u32,
            capped_by_crab: top < search.max_kt,
        };
        match first {
            None => {
                row.limit_kt = Some(top);
                row.bracket_low_kt = Some(top);
            }
            Some(0) => row.fails_by = verdicts[0],
            Some(j) => {
                let mut fails_by = verdicts[j];
                let b = bisect(xs[j - 1], xs[j], search.tolerance_kt, |x| {
                    let v = self.try_one(mu, reverse, x)?;
                    if v.is_some() {
                        fails_by = v;
                    }
                    Ok(v.is_some())
                })?;
                row.limit_kt = Some(b.stays);
                row.bracket_low_kt = Some(b.stays);
                row.bracket_high_kt = Some(b.leaves);
                row.fails_by = fails_by;
                row.runs += b.runs;
            }
        }
        Ok(row)
    }
}

/// The limit of one row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RowLimit {
    /// The tire's peak friction coefficient (`None`: the dry runway of a certification row).
    pub mu: Option<f64>,
    /// The reverse mode (`None`: the pilot file's).
    pub reverse: Option<String>,
    /// The largest crosswind found to stay, kt (`None`: 0 kt already fails).
    pub limit_kt: Option<f64>,
    /// The bracket's staying end, kt.
    pub bracket_low_kt: Option<f64>,
    /// The bracket's failing end, kt (`None`: the whole row up to the top stays).
    pub bracket_high_kt: Option<f64>,
    /// Whether no coarse value stays above the first that fails.
    pub monotone: bool,
    /// Why the bracket's failing end failed.
    pub fails_by: Option<Failure>,
    /// The coarse pass: (crosswind kt, failure or none).
    pub coarse: Vec<(f64, Option<&'static str>)>,
    /// Runs taken (coarse pass and bisection).
    pub runs: u32,
    /// Whether the top of the search was the crab range's, below `--max-kt`.
    pub capped_by_crab: bool,
}

/// Parses `--mu FROM:TO:STEP`: every value in (0, 2], at most [`MAX_MU_VALUES`].
pub fn parse_mu(text: &str) -> Result<Vec<f64>> {
    let arg = || format!("--mu {text}");
    let r = Range::parse(text, MAX_MU_VALUES).map_err(|e| bad(arg(), e.to_string()))?;
    let values: Vec<f64> = r.points().map(|v| (v * 1e9).round() / 1e9).collect();
    if let Some(v) = values.iter().find(|&&v| !(v > 0.0 && v <= 2.0)) {
        return Err(bad(
            arg(),
            format!("the tire friction coefficient must be in (0, 2], got {v}"),
        ));
    }
    Ok(values)
}

/// Parses the reverse modes (`full`, `idle`, `none`).
pub fn parse_reverse(modes: &[String]) -> Result<Vec<String>> {
    if modes.is_empty() {
        return Err(bad("--reverse", "give at least one of full, idle, none"));
    }
    modes
        .iter()
        .map(|m| match m.trim() {
            m @ ("full" | "idle" | "none") => Ok(m.to_string()),
            other => Err(bad(
                format!("--reverse {other}"),
                "must be full, idle or none (the landing pilot's pilot.landing.reverse)",
            )),
        })
        .collect()
}

/// The crosswind limit against friction for one scenario (`rollout crosswind-limit`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrictionSweep {
    /// The scenario and what the search keeps of it.
    pub base: Base,
    /// How the crosswinds were tried.
    pub search: Search,
    /// How a reported friction coefficient maps onto the tire's.
    pub mapping: &'static str,
    /// Airbus's Table 1.
    pub airbus: [AirbusBand; 5],
    /// One row per friction value and reverse mode (friction slowest).
    pub rows: Vec<RowLimit>,
}

/// What [`FrictionSweep::mapping`] says.
pub const MAPPING: &str = "tire mu_max = reported friction coefficient (both the peak of a braked wheel still rolling: ICAO Annex 14 / Airport Services Manual Part 2); tire mu_slide = 0.75 mu_max";

/// Runs the friction sweep: every `mu` with every `reverse` mode, in parallel over the rows.
pub fn friction_sweep(
    scenario: &Path,
    set: &[String],
    mus: &[f64],
    reverse: &[String],
    search: Search,
    par: &impl Parallel,
) -> Result<FrictionSweep> {
    let base = Base::new(scenario, set)?;
    // Every reverse mode and the friction range's ends load (a pilot without [landing], an
    // unknown mode, a friction the runway refuses), before any run.
    for r in reverse {
        for mu in [mus[0], mus[mus.len() - 1]] {
            inproc::load(scenario, &base.overrides(Some(mu), Some(r), 0.0))?;
        }
    }
    let rows = par.try_map(mus.len() * reverse.len(), |i| {
        let (mu, r) = (mus[i / reverse.len()], &reverse[i % reverse.len()]);
        base.limit(Some(mu), Some(r), &search)
    })?;
    Ok(FrictionSweep {
        base,
        search,
        mapping: MAPPING,
        airbus: AIRBUS_TABLE_1,
        rows,
    })
}

/// Formats an optional number for a CSV cell (empty when absent).
fn cell(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| format!("{v:.3}"))
}

impl FrictionSweep {
    /// crosswind_limit.csv: `mu,reverse,limit_kt,bracket_low_kt,bracket_high_kt,monotone,
    /// fails_by,runs,airbus_kt` (Airbus's kt at a reported coefficient equal to `mu`).
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "mu,reverse,limit_kt,bracket_low_kt,bracket_high_kt,monotone,fails_by,runs,airbus_kt\n",
        );
        for r in &self.rows {
            let mu = r.mu.unwrap_or(f64::NAN);
            s.push_str(&format!(
                "{mu},{},{},{},{},{},{},{},{}\n",
                r.reverse.as_deref().unwrap_or(""),
                cell(r.limit_kt),
                cell(r.bracket_low_kt),
                cell(r.bracket_high_kt),
                u8::from(r.monotone),
                r.fails_by.map_or("", Failure::name),
                r.runs,
                airbus_max_crosswind_kt(mu),
            ));
        }
        s
    }

    /// The data of the plot: the model's limit against the tire's mu for each reverse mode and
    /// Airbus's table mapped onto the same axis.
    pub fn figure(&self) -> crate::figure::CrosswindLimitFigure {
        let mut modes: Vec<&str> = Vec::new();
        for r in &self.rows {
            let m = r.reverse.as_deref().unwrap_or("");
            if !modes.contains(&m) {
                modes.push(m);
            }
        }
        let series = modes
            .iter()
            .map(|m| {
                let pts = self
                    .rows
                    .iter()
                    .filter(|r| r.reverse.as_deref().unwrap_or("") == *m)
                    .filter_map(|r| Some((r.mu?, r.limit_kt.unwrap_or(0.0))))
                    .collect();
                (format!("model, reverse {m}"), pts)
            })
            .collect();
        let mus: Vec<f64> = self.rows.iter().filter_map(|r| r.mu).collect();
        let hi = mus.iter().copied().fold(0.45f64, f64::max);
        crate::figure::CrosswindLimitFigure {
            title: format!(
                "{}: largest crosswind kept on the runway from touchdown, by runway friction",
                self.base.aircraft
            ),
            x_label: "runway friction: tire mu_max = reported friction coefficient".into(),
            y_label: "90 deg crosswind, kt".into(),
            series,
            steps: vec![
                (
                    "Airbus FOBN 8.7 Table 1 (reported mu = tire mu_max)".into(),
                    airbus_steps(tire_mu_max, hi),
                ),
                (
                    "the same if reported mu were ESDU 71026 mu_eff".into(),
                    airbus_steps(esdu_mu_max_for_eff, hi),
                ),
            ],
            top_kt: self.base.top_kt(&self.search),
        }
    }
}

/// Airbus's table as a step curve over the tire's mu, each band's lower edge mapped by `map`,
/// from 0 to `hi`.
fn airbus_steps(map: fn(f64) -> f64, hi: f64) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = Vec::new();
    let mut x = 0.0f64;
    for b in AIRBUS_TABLE_1.iter().rev() {
        let from = map(b.reported_mu_from);
        if !pts.is_empty() {
            pts.push((from, pts.last().map_or(0.0, |p| p.1)));
        }
        x = x.max(from);
        pts.push((x, b.crosswind_kt));
    }
    pts.push((hi.max(x), AIRBUS_TABLE_1[0].crosswind_kt));
    pts
}

/// Which certification basis an aircraft's demonstrated crosswind falls under.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Basis {
    /// CS 25.237(a)(3) / 14 CFR 25.237: at least 20 kt or 0.2 VSR0, whichever is greater, need
    /// not exceed 25 kt.
    Transport,
    /// 14 CFR 23.233(a) before amendment 23-64 / CS 23.233(a) before CS-23 amendment 5: not
    /// less than 0.2 VSO.
    Light,
}

/// The heaviest aircraft taken as a light one (14 CFR 23 / CS 23 before their rewrites covered
/// aeroplanes up to 19,000 lb in the commuter category), lbf.
pub const LIGHT_MAX_WEIGHT_LBF: f64 = 19_000.0;

/// The touchdown airspeed over the stall speed the estimate takes: VREF >= 1.23 VSR0 (CS / 14
/// CFR 25.125) for a transport, VREF >= 1.3 VSO (14 CFR 23.73) for a light aircraft.
pub fn vref_over_stall(basis: Basis) -> f64 {
    match basis {
        Basis::Transport => 1.23,
        Basis::Light => 1.3,
    }
}

/// The demonstrated crosswind certification asks for at a stall speed of `stall_kt`, kt.
pub fn required_kt(basis: Basis, stall_kt: f64) -> f64 {
    match basis {
        Basis::Transport => (0.2 * stall_kt).clamp(20.0, 25.0),
        Basis::Light => 0.2 * stall_kt,
    }
}

/// One aircraft's dry crosswind against certification.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CertificationRow {
    /// The aircraft's name.
    pub aircraft: String,
    /// The scenario it landed in.
    pub scenario: PathBuf,
    /// The rule it is measured against.
    pub basis: Basis,
    /// The rule's text, short.
    pub rule: &'static str,
    /// The touchdown airspeed, kt.
    pub touchdown_kt: f64,
    /// The stall speed estimated from it (VSR0 or VSO), kt: an estimate, not a published value.
    pub stall_kt_estimate: f64,
    /// How it was estimated.
    pub stall_estimate: &'static str,
    /// The crosswind to demonstrate, kt.
    pub required_kt: f64,
    /// The model's dry limit.
    pub limit: RowLimit,
    /// The model's limit less the required crosswind, kt (`None`: no limit found).
    pub margin_kt: Option<f64>,
}

/// The dry crosswind of each scenario's aircraft against certification, in parallel.
pub fn certification(
    scenarios: &[PathBuf],
    set: &[String],
    search: &Search,
    par: &impl Parallel,
) -> Result<Vec<CertificationRow>> {
    let bases: Vec<Base> = scenarios
        .iter()
        .map(|s| Base::new(s, set))
        .collect::<Result<_>>()?;
    par.try_map(bases.len(), |i| {
        let b = &bases[i];
        let basis = if b.weight_lbf <= LIGHT_MAX_WEIGHT_LBF {
            Basis::Light
        } else {
            Basis::Transport
        };
        let touchdown_kt = b.airspeed_fps / FPS_PER_KT;
        let stall = touchdown_kt / vref_over_stall(basis);
        let req = required_kt(basis, stall);
        let limit = b.limit(None, None, search)?;
        Ok(CertificationRow {
            aircraft: b.aircraft.clone(),
            scenario: b.scenario.clone(),
            basis,
            rule: match basis {
                Basis::Transport => {
                    "CS 25.237(a)(3) / 14 CFR 25.237: max(20 kt, 0.2 VSR0), need not exceed 25 kt"
                }
                Basis::Light => {
                    "14 CFR 23.233(a) (before amendment 23-64) / CS 23.233(a): at least 0.2 VSO"
                }
            },
            touchdown_kt,
            stall_kt_estimate: stall,
            stall_estimate: match basis {
                Basis::Transport => "touchdown airspeed / 1.23 (VREF >= 1.23 VSR0, CS 25.125)",
                Basis::Light => "touchdown airspeed / 1.3 (VREF >= 1.3 VSO, 14 CFR 23.73)",
            },
            required_kt: req,
            margin_kt: limit.limit_kt.map(|l| l - req),
            limit,
        })
    })
}

/// certification.csv: `aircraft,scenario,basis,touchdown_kt,stall_kt_estimate,required_kt,
/// limit_kt,bracket_high_kt,monotone,fails_by,margin_kt`.
pub fn certification_csv(rows: &[CertificationRow]) -> String {
    let mut s = String::from(
        "aircraft,scenario,basis,touchdown_kt,stall_kt_estimate,required_kt,limit_kt,bracket_high_kt,monotone,fails_by,margin_kt\n",
    );
    for r in rows {
        s.push_str(&format!(
            "\"{}\",{},{},{:.1},{:.1},{:.1},{},{},{},{},{}\n",
            r.aircraft.replace('"', "'"),
            r.scenario.display(),
            match r.basis {
                Basis::Transport => "transport",
                Basis::Light => "light",
            },
            r.touchdown_kt,
            r.stall_kt_estimate,
            r.required_kt,
            cell(r.limit.limit_kt),
            cell(r.limit.bracket_high_kt),
            u8::from(r.limit.monotone),
            r.limit.fails_by.map_or("", Failure::name),
            cell(r.margin_kt),
        ));
    }
    s
}

/// The ground-speed window of a braking run's measurement, ft/s: from 200 ft/s (the brakes and
/// the anti-skid settled after the first second of a 230 ft/s start) down to 40 ft/s.
pub const BRAKING_WINDOW_FPS: (f64, f64) = (40.0, 200.0);

/// What the anti-skid achieved in one straight braking run at one friction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BrakingRow {
    /// The tire's peak friction coefficient (custom runway, `mu_slide = 0.75 mu`).
    pub mu: f64,
    /// The effective braking coefficient: the mean over the window of each braked, loaded
    /// wheel's braking force over its load, `-fx / fz`.
    pub mu_eff: f64,
    /// ESDU 71026's `0.2 mu + 0.7 mu^2` at the same peak.
    pub esdu_mu_eff: f64,
    /// The mean deceleration over the window, ft/s^2 (aerodynamic drag and unbraked wheels
    /// included).
    pub decel_fps2: f64,
    /// Samples (rows times braked wheels) the mean is over.
    pub samples: usize,
}

/// Straight braking runs of `scenario` (a rolling start; `set` brakes it: e.g. the pilot's
/// `brake=1`, no crosswind) on a custom runway at each `mu`: the effective braking coefficient
/// its wheels achieved beside ESDU 71026's.
pub fn effective_braking(
    scenario: &Path,
    set: &[String],
    mus: &[f64],
    par: &impl Parallel,
) -> Result<Vec<BrakingRow>> {
    par.try_map(mus.len(), |i| {
        let mu = mus[i];
        let mut o = set.to_vec();
        o.push("runway.surface=custom".into());
        o.push(format!("runway.mu_max={mu}"));
        o.push(format!("runway.mu_slide={}", MU_SLIDE_PER_MU_MAX * mu));
        let (sc, pilot) = inproc::load(scenario, &o)?;
        let r = inproc::run(&sc, &pilot).map_err(|source| AnalysisError::Case {
            overrides: o.clone(),
            source,
        })?;
        let (lo, hi) = BRAKING_WINDOW_FPS;
        let window: Vec<_> = r
            .states
            .iter()
            .filter(|s| (lo..=hi).contains(&s.ground_speed_fps))
            .collect();
        let (mut sum, mut n) = (0.0, 0usize);
        for s in &window {
            for w in s.wheels[..s.wheel_count as usize]
                .iter()
                .filter(|w| w.fz_lbf > 0.0 && w.brake_torque_lbf_ft > 0.0)
            {
                sum += -w.fx_lbf / w.fz_lbf;
                n += 1;
            }
        }
        let decel = match (window.first(), window.last()) {
            (Some(a), Some(b)) if b.time_s > a.time_s => {
                (a.ground_speed_fps - b.ground_speed_fps) / (b.time_s - a.time_s)
            }
            _ => f64::NAN,
        };
        if n == 0 {
            return Err(bad(
                scenario.display().to_string(),
                format!("no braked wheel carried load between {lo} and {hi} ft/s at mu {mu}: set the pilot's brake"),
            ));
        }
        Ok(BrakingRow {
            mu,
            mu_eff: sum / n as f64,
            esdu_mu_eff: esdu_mu_eff(mu),
            decel_fps2: decel,
            samples: n,
        })
    })
}

/// braking.csv: `mu,mu_eff,esdu_mu_eff,decel_fps2,samples`.
pub fn braking_csv(rows: &[BrakingRow]) -> String {
    let mut s = String::from("mu,mu_eff,esdu_mu_eff,decel_fps2,samples\n");
    for r in rows {
        s.push_str(&format!(
            "{},{:.4},{:.4},{:.3},{}\n",
            r.mu, r.mu_eff, r.esdu_mu_eff, r.decel_fps2, r.samples
        ));
    }
    s
}

/// Writes `text` to `dir/name`, creating `dir`.
pub fn write(dir: &Path, name: &str, text: &str) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| AnalysisError::create_dir(dir, e))?;
    let path = dir.join(name);
    std::fs::write(&path, text).map_err(|e| AnalysisError::write(path, e))
}

/// A bad argument, named as given.
fn bad(arg: impl Into<String>, problem: impl Into<String>) -> AnalysisError {
    AnalysisError::Argument {
        arg: arg.into(),
        problem: problem.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn airbus_table_reads_by_band_edges_as_reported() {
        for (mu, kt) in [
            (0.50, 35.0),
            (0.40, 35.0),
            (0.39, 30.0),
            (0.36, 30.0),
            (0.35, 25.0),
            (0.30, 25.0),
            (0.29, 20.0),
            (0.26, 20.0),
            (0.25, 15.0),
            (0.05, 15.0),
        ] {
            assert_eq!(airbus_max_crosswind_kt(mu), kt, "{mu}");
        }
    }

    #[test]
    fn the_esdu_inverse_undoes_the_esdu_relation() {
        for mu in [0.05, 0.2, 0.4, 0.7] {
            let back = esdu_mu_max_for_eff(esdu_mu_eff(mu));
            assert!((back - mu).abs() < 1e-12, "{mu} -> {back}");
        }
        // ESDU's effective coefficient is below the peak below mu_max = 8/7 (0.2 + 0.7 mu < 1).
        assert!(esdu_mu_eff(0.5) < 0.5 && esdu_mu_eff(0.1) < 0.1);
    }

    #[test]
    fn certification_asks_the_rule_numbers() {
        // 20 kt floor, 0.2 VSR0 between, 25 kt cap.
        assert_eq!(required_kt(Basis::Transport, 80.0), 20.0);
        assert!((required_kt(Basis::Transport, 113.0) - 22.6).abs() < 1e-12);
        assert_eq!(required_kt(Basis::Transport, 150.0), 25.0);
        assert!((required_kt(Basis::Light, 45.0) - 9.0).abs() < 1e-12);
    }

    #[test]
    fn bad_friction_and_search_numbers_name_their_argument() {
        for bad in ["0:0.5:0.1", "0.1:2.5:0.5", "0.5:0.1:0.1", "x"] {
            let e = parse_mu(bad).unwrap_err().to_string();
            assert!(e.contains("--mu"), "{e}");
        }
        assert_eq!(parse_mu("0.1:0.3:0.1").unwrap(), vec![0.1, 0.2, 0.3]);
        assert!(
            Search::new(0.0, 0.5, 5.0)
                .unwrap_err()
                .to_string()
                .contains("--max-kt")
        );
        assert!(
            Search::new(60.0, 0.0, 5.0)
                .unwrap_err()
                .to_string()
                .contains("--tolerance-kt")
        );
        assert!(
            parse_reverse(&["sideways".into()])
                .unwrap_err()
                .to_string()
                .contains("--reverse")
        );
    }

    #[test]
    fn airbus_steps_climb_by_band_over_the_axis() {
        let s = airbus_steps(tire_mu_max, 0.6);
        assert_eq!(s.first(), Some(&(0.0, 15.0)));
        assert_eq!(s.last(), Some(&(0.6, 35.0)));
        // Every step is vertical at a band's lower edge, horizontal between.
        for w in s.windows(2) {
            assert!(w[0].0 == w[1].0 || w[0].1 == w[1].1, "{w:?}");
        }
    }
}
