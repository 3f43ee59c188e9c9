//! The small-perturbation rollout model (paper, Eqs. 6, 8 and the A matrix).
//!
//! State `x = (v, r)`: side velocity (ft/s) and yaw rate (rad/s), bank held at zero.
//! `A = [[Yv + dYv, Yr + dYr - U0], [Nv + dNv, Nr + dNr]]`, the tire terms summed over
//! every loaded wheel. Assumptions: sea-level density, airspeed equal to ground speed,
//! `q = rho U0^2/2`, total tire load `m g - q S C_L`.

use nalgebra::{DMatrix, Matrix2};
use serde::Serialize;
use thiserror::Error;

use crate::aircraft::{Aircraft, Gear, GearRole, Mount};
use crate::tire::{self, SteeringDerivatives, TireDerivatives, WheelCondition};
use crate::units::{G_FPS2, dynamic_pressure_psf};

/// How the total tire load is shared between the gear units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadSplit {
    /// Everything on the main gear; nose (or tail) unloaded. The default.
    MainOnly,
    /// Nose (or tail) and main loads inversely to their lever arms (paper Eq. 10).
    Balanced,
    /// The given fraction of the load on the nose (or tail) gear, the rest on the main.
    NoseFraction(f64),
    /// Balanced loads (Eq. 10), the nose (or tail) tire carrying its load but adding no
    /// cornering terms: the assumption that reproduces the paper's Fig. 9 (docs/physics.md).
    BalancedNoAuxCornering,
    /// The loads of the nonlinear plant settled at the condition, wheel by wheel
    /// (see [`rollout_model_with_loads`]).
    Static,
}

impl std::str::FromStr for LoadSplit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "main-only" => Ok(LoadSplit::MainOnly),
            "balanced" => Ok(LoadSplit::Balanced),
            "balanced-no-aux-cornering" => Ok(LoadSplit::BalancedNoAuxCornering),
            _ => {
                let f = s
                    .strip_prefix("nose-fraction=")
                    .and_then(|f| f.parse::<f64>().ok())
                    .ok_or_else(|| {
                        format!(
                            "`{s}`: expected main-only, balanced, balanced-no-aux-cornering or nose-fraction=F"
                        )
                    })?;
                if (0.0..=1.0).contains(&f) {
                    Ok(LoadSplit::NoseFraction(f))
                } else {
                    Err(format!("nose-fraction={f}: F must be in [0, 1]"))
                }
            }
        }
    }
}

impl std::fmt::Display for LoadSplit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LoadSplit::MainOnly => write!(f, "main-only"),
            LoadSplit::Balanced => write!(f, "balanced"),
            LoadSplit::NoseFraction(x) => write!(f, "nose-fraction={x}"),
            LoadSplit::BalancedNoAuxCornering => write!(f, "balanced-no-aux-cornering"),
            LoadSplit::Static => write!(f, "static"),
        }
    }
}

/// Why the linear model cannot be built for a condition.
#[derive(Debug, Error, PartialEq)]
pub enum LinearError {
    /// The speed is not a positive finite number.
    #[error("speed must be a positive finite number of ft/s, got {0}")]
    BadSpeed(f64),
    /// Lift carries the whole weight: the aircraft is airborne.
    #[error(
        "at {speed_fps} ft/s lift ({lift_lbf:.1} lbf) exceeds the weight ({weight_lbf:.1} lbf): airborne, no tire load"
    )]
    Airborne {
        /// Speed, ft/s.
        speed_fps: f64,
        /// Lift, lbf.
        lift_lbf: f64,
        /// Weight, lbf.
        weight_lbf: f64,
    },
    /// The aircraft has no main gear.
    #[error("the aircraft has no main gear (role = \"main\")")]
    NoMainGear,
    /// The load split needs one nose or tail wheel group (skids excluded) that the aircraft
    /// lacks, or it has both and rests on neither or on both (see `resting_group`).
    #[error(
        "load split `{0}` needs one nose or tail gear group to rest on: none, or both and the side view does not tell which"
    )]
    NoAuxGear(LoadSplit),
    /// The static split takes its loads from the settled plant, not from a rule.
    #[error("the static load split needs the plant's loads (rollout_model_with_loads)")]
    NeedsPlantLoads,
    /// The given loads do not match the aircraft's gear.
    #[error("{given} wheel loads given for {gear} gear units")]
    LoadCount {
        /// Loads given.
        given: usize,
        /// Gear units of the aircraft.
        gear: usize,
    },
    /// The balanced split puts a negative load on a gear (c.g. not between the gears).
    #[error(
        "balanced loads need the c.g. between nose/tail and main gear (XN aux {aux_xn_ft} ft, main {main_xn_ft} ft)"
    )]
    Unbalanceable {
        /// XN of the nose or tail gear, ft.
        aux_xn_ft: f64,
        /// XN of the main gear, ft.
        main_xn_ft: f64,
    },
}

/// The aerodynamic dimensional derivatives (no tires).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AeroDerivatives {
    /// `Yv = q S Cyb/(m U0)`, 1/s.
    pub yv: f64,
    /// `Yr = q S b Cyr/(2 m U0)`, ft/s.
    pub yr: f64,
    /// `Nv = q S b Cnb/(Iz U0)`, 1/(ft s).
    pub nv: f64,
    /// `Nr = q S b^2 Cnr/(2 Iz U0)`, 1/s.
    pub nr: f64,
}

/// The aerodynamic dimensional derivatives at `speed_fps`.
pub fn aero_derivatives(ac: &Aircraft, speed_fps: f64) -> AeroDerivatives {
    let qs = dynamic_pressure_psf(speed_fps) * ac.aero.wing_area_ft2;
    let (m, iz, u, b) = (
        ac.mass.mass_slug,
        ac.mass.izz_slug_ft2,
        speed_fps,
        ac.aero.span_ft,
    );
    AeroDerivatives {
        yv: qs * ac.aero.cy_beta_per_rad / (m * u),
        yr: qs * b * ac.aero.cy_r_per_rad / (2.0 * m * u),
        nv: qs * b * ac.aero.cn_beta_per_rad / (iz * u),
        nr: qs * b * b * ac.aero.cn_r_per_rad / (2.0 * iz * u),
    }
}

/// Total tire load `m g - q S C_L`, lbf, with `C_L` the plant's lift coefficient at zero body
/// angle of attack, the rollout attitude ([`crate::aero::wing_coefficients`]: `cl`, or the
/// `[aero.alpha]` table's value at 0).
pub fn total_tire_load_lbf(ac: &Aircraft, speed_fps: f64) -> f64 {
    ac.mass.mass_slug * G_FPS2
        - dynamic_pressure_psf(speed_fps)
            * ac.aero.wing_area_ft2
            * crate::aero::wing_coefficients(&ac.aero, 0.0).cl
}

/// The vertical load on each wheel (lbf, in gear order) under a load split.
pub fn wheel_loads(
    ac: &Aircraft,
    speed_fps: f64,
    split: LoadSplit,
) -> Result<Vec<f64>, LinearError> {
    if !(speed_fps.is_finite() && speed_fps > 0.0) {
        return Err(LinearError::BadSpeed(speed_fps));
    }
    let total = total_tire_load_lbf(ac, speed_fps);
    if total <= 0.0 {
        return Err(LinearError::Airborne {
            speed_fps,
            lift_lbf: ac.mass.mass_slug * G_FPS2 - total,
            weight_lbf: ac.mass.mass_slug * G_FPS2,
        });
    }
    let main: Vec<usize> = ac.main_gear().collect();
    if main.is_empty() {
        return Err(LinearError::NoMainGear);
    }
    let aux_of = |role| -> Vec<usize> {
        ac.gear
            .iter()
            .enumerate()
            .filter(|(_, g)| g.role == role && g.mount != Mount::Skid)
            .map(|(i, _)| i)
            .collect()
    };
    let (nose, tail) = (aux_of(GearRole::Nose), aux_of(GearRole::Tail));
    let aux = || match (nose.is_empty(), tail.is_empty()) {
        (false, true) => Ok(nose.clone()),
        (true, false) => Ok(tail.clone()),
        (false, false) => {
            resting_group(ac, &main, &nose, &tail).ok_or(LinearError::NoAuxGear(split))
        }
        (true, true) => Err(LinearError::NoAuxGear(split)),
    };
    let aux_fraction = match split {
        LoadSplit::MainOnly => 0.0,
        LoadSplit::NoseFraction(f) => f,
        LoadSplit::Static => return Err(LinearError::NeedsPlantLoads),
        LoadSplit::Balanced | LoadSplit::BalancedNoAuxCornering => {
            let aux = aux()?;
            let xa = mean_xn(ac, &aux);
            let xm = mean_xn(ac, &main);
            // Eq. 10: Fa XNa + Fm XNm = 0 with Fa + Fm = total.
            let f = -xm / (xa - xm);
            if !(0.0..=1.0).contains(&f) || !f.is_finite() {
                return Err(LinearError::Unbalanceable {
                    aux_xn_ft: xa,
                    main_xn_ft: xm,
                });
            }
            f
        }
    };
    let mut loads = vec![0.0; ac.gear.len()];
    if aux_fraction > 0.0 {
        let aux = aux()?;
        for &i in &aux {
            loads[i] = total * aux_fraction / aux.len() as f64;
        }
    }
    for &i in &main {
        loads[i] = total * (1.0 - aux_fraction) / main.len() as f64;
    }
    Ok(loads)
}

/// With both a nose and a tail wheel group (a tricycle with a tail-strike wheel, as JSBSim's
/// c182 and c172 declare one), the group the aircraft rests on with its mains: the c.g. lies
/// between the mains and it (XN), so the two carry the weight without tipping, and the other
/// group's every contact lies above the side-view line through the mains' mean contact and
/// this group's (ZN down). None if no group, or both, qualify.
fn resting_group(
    ac: &Aircraft,
    main: &[usize],
    nose: &[usize],
    tail: &[usize],
) -> Option<Vec<usize>> {
    let mean_zn =
        |idx: &[usize]| idx.iter().map(|&i| ac.gear[i].zn_ft).sum::<f64>() / idx.len() as f64;
    let (xm, zm) = (mean_xn(ac, main), mean_zn(main));
    let rests_on = |group: &[usize], other: &[usize]| {
        let (xa, za) = (mean_xn(ac, group), mean_zn(group));
        let cg_between = xa.min(xm) < 0.0 && 0.0 < xa.max(xm);
        cg_between
            && other.iter().all(|&i| {
                let g = &ac.gear[i];
                g.zn_ft < zm + (za - zm) * (g.xn_ft - xm) / (xa - xm)
            })
    };
    match (rests_on(nose, tail), rests_on(tail, nose)) {
        (true, false) => Some(nose.to_vec()),
        (false, true) => Some(tail.to_vec()),
        _ => None,
    }
}

fn mean_xn(ac: &Aircraft, idx: &[usize]) -> f64 {
    idx.iter().map(|&i| ac.gear[i].xn_ft).sum::<f64>() / idx.len() as f64
}

/// One wheel's share of the linear model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelContribution {
    /// The wheel's name.
    pub name: String,
    /// Which formula applied: `noncastering` (Eq. 6) or `castering` (Eq. 8).
    pub formula: &'static str,
    /// Vertical load, lbf.
    pub fz_lbf: f64,
    /// XN, ft.
    pub xn_ft: f64,
    /// Stability-derivative contributions.
    pub derivatives: TireDerivatives,
    /// Steering control derivatives (Eq. 9), for steerable wheels.
    pub steering: Option<SteeringDerivatives>,
}

/// A root of the characteristic equation. Serialized as the pair `[re, im]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    /// Real part, 1/s.
    pub re: f64,
    /// Imaginary part, rad/s.
    pub im: f64,
}

impl Serialize for Root {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        [self.re, self.im].serialize(s)
    }
}

impl Root {
    /// Whether the root is in the open left half plane.
    pub fn is_stable(&self) -> bool {
        self.re < 0.0
    }
}

/// The motion a root (or pair) describes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Mode {
    /// A real root: `time_constant_s = -1/re` (negative when divergent; then
    /// `time_to_double_s = ln 2 / re`).
    Real {
        /// The root, 1/s.
        root: f64,
        /// `-1/root`, s.
        time_constant_s: f64,
    },
    /// A complex pair.
    Oscillatory {
        /// Natural frequency, rad/s.
        natural_frequency_rad_s: f64,
        /// Damping ratio.
        damping_ratio: f64,
    },
}

/// The linear rollout model at one condition: derivatives, A matrix and roots.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RolloutModel {
    /// Ground speed = airspeed, ft/s.
    pub speed_fps: f64,
    /// Main-gear XN, ft.
    pub xn_main_ft: f64,
    /// The load split used.
    pub load: LoadSplit,
    /// Dynamic pressure, lbf/ft^2.
    pub dynamic_pressure_psf: f64,
    /// Total tire load, lbf.
    pub total_tire_load_lbf: f64,
    /// Aerodynamic derivatives.
    pub aero: AeroDerivatives,
    /// Per-wheel tire contributions (loaded wheels only).
    pub wheels: Vec<WheelContribution>,
    /// Sum of the tire contributions.
    pub tire_total: TireDerivatives,
    /// The state matrix, row-major, for `x = (v, r)`.
    pub a: [[f64; 2]; 2],
    /// The two roots, ascending by real part.
    pub roots: [Root; 2],
    /// The modes the roots describe (one for a complex pair, two for real roots).
    pub modes: Vec<Mode>,
    /// Whether both roots have negative real parts.
    pub stable: bool,
}

/// Builds the linear model of `ac` at `speed_fps` with the given load split.
pub fn rollout_model(
    ac: &Aircraft,
    speed_fps: f64,
    load: LoadSplit,
) -> Result<RolloutModel, LinearError> {
    let loads = wheel_loads(ac, speed_fps, load)?;
    build(ac, speed_fps, load, &loads)
}

/// Builds the linear model of `ac` at `speed_fps` with the vertical load of each wheel given
/// (lbf, in gear order), e.g. the static loads of the settled nonlinear plant.
pub fn rollout_model_with_loads(
    ac: &Aircraft,
    speed_fps: f64,
    loads_lbf: &[f64],
) -> Result<RolloutModel, LinearError> {
    if !(speed_fps.is_finite() && speed_fps > 0.0) {
        return Err(LinearError::BadSpeed(speed_fps));
    }
    if loads_lbf.len() != ac.gear.len() {
        return Err(LinearError::LoadCount {
            given: loads_lbf.len(),
            gear: ac.gear.len(),
        });
    }
    build(ac, speed_fps, LoadSplit::Static, loads_lbf)
}

/// The tire terms of one loaded wheel: Eq. 6 for a wheel fixed or steered in yaw, Eq. 8 for
/// a castering wheel or a sliding skid.
fn wheel_contribution(ac: &Aircraft, g: &Gear, fz: f64, speed_fps: f64) -> WheelContribution {
    let c = WheelCondition {
        fz_lbf: fz,
        xn_ft: g.xn_ft,
        speed_fps,
        mass_slug: ac.mass.mass_slug,
        izz_slug_ft2: ac.mass.izz_slug_ft2,
    };
    let (formula, derivatives) = match g.mount {
        Mount::Fixed | Mount::Steerable { .. } => (
            "noncastering",
            tire::noncastering(&c, g.y_alpha_per_rad, g.n_alpha_ft_per_rad, ac.tire_signs),
        ),
        // A wheel aligned with its motion (JSBSim's castered wheel) is the ideal, massless
        // caster of Eq. 8: its rolling friction along the motion is its only force.
        Mount::Castering(_) | Mount::Aligned | Mount::Skid => {
            ("castering", tire::castering(&c, g.mu))
        }
    };
    let steering = matches!(g.mount, Mount::Steerable { .. }).then(|| {
        tire::steering(
            &c,
            g.y_alpha_per_rad,
            g.mu,
            g.n_alpha_ft_per_rad,
            ac.tire_signs,
        )
    });
    WheelContribution {
        name: g.name.clone(),
        formula,
        fz_lbf: fz,
        xn_ft: g.xn_ft,
        derivatives,
        steering,
    }
}

fn build(
    ac: &Aircraft,
    speed_fps: f64,
    load: LoadSplit,
    loads: &[f64],
) -> Result<RolloutModel, LinearError> {
    let aero = aero_derivatives(ac, speed_fps);
    let mut wheels = Vec::new();
    let mut tire_total = TireDerivatives::default();
    for (g, &fz) in ac.gear.iter().zip(loads) {
        if fz == 0.0 {
            continue;
        }
        if load == LoadSplit::BalancedNoAuxCornering && g.role != GearRole::Main {
            continue;
        }
        let w = wheel_contribution(ac, g, fz, speed_fps);
        tire_total = tire_total + w.derivatives;
        wheels.push(w);
    }
    let a = [
        [
            aero.yv + tire_total.dyv,
            aero.yr + tire_total.dyr - speed_fps,
        ],
        [aero.nv + tire_total.dnv, aero.nr + tire_total.dnr],
    ];
    let roots = eigenvalues(&a);
    Ok(RolloutModel {
        speed_fps,
        xn_main_ft: ac.main_xn_ft().unwrap_or(f64::NAN),
        load,
        dynamic_pressure_psf: dynamic_pressure_psf(speed_fps),
        total_tire_load_lbf: loads.iter().sum(),
        aero,
        wheels,
        tire_total,
        a,
        modes: modes(&roots),
        stable: roots.iter().all(Root::is_stable),
        roots,
    })
}

/// The 2-DOF model extended by each castering wheel's angle and rate: state
/// `(v, r, psi_1, psi_1_dot, ...)`. A castering wheel at `XN` with load `Fz`, angle `psi`
/// to the body and slip `alpha = (v + XN r)/U0 - psi` adds the side force
/// `-y_a Fz alpha - mu Fz psi` at `XN` (no aligning moment: a free pivot), and turns as
/// `psi'' = s w^2 ((v + XN r)/U0 - psi) - 2 zeta w psi'`, `s = U0/(U0 + V_REG)` being the
/// plant's fade of the caster spring toward standstill. With `psi` at its equilibrium this
/// is Eq. 8. Fixed and steered wheels and skids enter as in [`rollout_model_with_loads`].
pub fn caster_model(
    ac: &Aircraft,
    speed_fps: f64,
    loads_lbf: &[f64],
) -> Result<CasterModel, LinearError> {
    let base = rollout_model_with_loads(ac, speed_fps, loads_lbf)?;
    let casters: Vec<usize> = ac
        .gear
        .iter()
        .enumerate()
        .filter(|(_, g)| matches!(g.mount, Mount::Castering(_)))
        .map(|(i, _)| i)
        .collect();
    let n = 2 + 2 * casters.len();
    let mut a = DMatrix::<f64>::zeros(n, n);
    let (m, iz, u0) = (ac.mass.mass_slug, ac.mass.izz_slug_ft2, speed_fps);
    // Start from Eq. 6/8 for every wheel, then swap each caster's Eq. 8 terms for its state.
    let mut a2 = base.a;
    let s = u0 / (u0 + crate::tire::V_REG_FPS);
    for (k, &i) in casters.iter().enumerate() {
        let g = &ac.gear[i];
        let Mount::Castering(cs) = g.mount else {
            continue;
        };
        let fz = loads_lbf[i];
        let c = WheelCondition {
            fz_lbf: fz,
            xn_ft: g.xn_ft,
            speed_fps,
            mass_slug: m,
            izz_slug_ft2: iz,
        };
        let eq8 = tire::castering(&c, g.mu);
        let rolling = tire::noncastering(&c, g.y_alpha_per_rad, 0.0, ac.tire_signs);
        a2[0][0] += rolling.dyv - eq8.dyv;
        a2[0][1] += rolling.dyr - eq8.dyr;
        a2[1][0] += rolling.dnv - eq8.dnv;
        a2[1][1] += rolling.dnr - eq8.dnr;
        let (p, pd) = (2 + 2 * k, 3 + 2 * k);
        let k_psi = (g.y_alpha_per_rad - g.mu) * fz;
        a[(0, p)] = k_psi / m;
        a[(1, p)] = k_psi * g.xn_ft / iz;
        a[(p, pd)] = 1.0;
        let w2 = s * cs.omega_rad_per_s.powi(2);
        a[(pd, 0)] = w2 / u0;
        a[(pd, 1)] = w2 * g.xn_ft / u0;
        a[(pd, p)] = -w2;
        a[(pd, pd)] = -2.0 * cs.zeta * cs.omega_rad_per_s;
    }
    for (r, row) in a2.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            a[(r, c)] = *v;
        }
    }
    let roots = eigenvalues_n(&a);
    Ok(CasterModel {
        speed_fps,
        casters: casters.iter().map(|&i| ac.gear[i].name.clone()).collect(),
        stable: roots.iter().all(Root::is_stable),
        a: (0..n)
            .map(|r| (0..n).map(|c| a[(r, c)]).collect())
            .collect(),
        roots,
    })
}

/// The 2-DOF model extended by the castering wheels' states.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CasterModel {
    /// Ground speed = airspeed, ft/s.
    pub speed_fps: f64,
    /// The castering wheels, in state order after `(v, r)`.
    pub casters: Vec<String>,
    /// The state matrix, row-major, for `(v, r, psi_1, psi_1_dot, ...)`.
    pub a: Vec<Vec<f64>>,
    /// Its eigenvalues, ascending by real part, then imaginary part.
    pub roots: Vec<Root>,
    /// Whether every root has a negative real part.
    pub stable: bool,
}

/// The eigenvalues of a square matrix (nalgebra), ascending by real part, then imaginary part.
pub fn eigenvalues_n(a: &DMatrix<f64>) -> Vec<Root> {
    let mut roots: Vec<Root> = a
        .complex_eigenvalues()
        .iter()
        .map(|e| Root { re: e.re, im: e.im })
        .collect();
    roots.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    roots
}

/// The eigenvalues of a 2x2 matrix (nalgebra), ascending by real part, then imaginary part.
pub fn eigenvalues(a: &[[f64; 2]; 2]) -> [Root; 2] {
    let m = Matrix2::new(a[0][0], a[0][1], a[1][0], a[1][1]);
    let ev = m.complex_eigenvalues();
    let mut roots = [
        Root {
            re: ev[0].re,
            im: ev[0].im,
        },
        Root {
            re: ev[1].re,
            im: ev[1].im,
        },
    ];
    roots.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    roots
}

/// Describes the roots as modes: one oscillatory pair, or two real roots.
pub fn modes(roots: &[Root; 2]) -> Vec<Mode> {
    if roots[0].im != 0.0 {
        let wn = roots[0].re.hypot(roots[0].im);
        vec![Mode::Oscillatory {
            natural_frequency_rad_s: wn,
            damping_ratio: -roots[0].re / wn,
        }]
    } else {
        roots
            .iter()
            .map(|r| Mode::Real {
                root: r.re,
                time_constant_s: -1.0 / r.re,
            })
            .collect()
    }
}

/// What a sweep varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepVar {
    /// Main-gear XN, ft.
    Xn,
    /// Ground speed, ft/s.
    Speed,
}

/// Runs the model at each value of `var`, the other parameter held at its value in `ac`
/// (XN) or at `speed_fps` (speed). Conditions where the model cannot be built are
/// returned as errors in place.
pub fn sweep(
    ac: &Aircraft,
    var: SweepVar,
    values: &[f64],
    speed_fps: f64,
    load: LoadSplit,
) -> Vec<Result<RolloutModel, LinearError>> {
    let mut ac = ac.clone();
    values
        .iter()
        .map(|&x| match var {
            SweepVar::Xn => {
                ac.set_main_xn_ft(x);
                rollout_model(&ac, speed_fps, load)
            }
            SweepVar::Speed => rollout_model(&ac, x, load),
        })
        .collect()
}

/// Finds the main-gear XN in `[lo, hi]` where the model changes between stable and
/// unstable, by bisection on the sign of `det A` (a real root crossing zero), or `None`
/// if the ends do not bracket a crossing.
pub fn divergence_xn(
    ac: &Aircraft,
    speed_fps: f64,
    load: LoadSplit,
    lo: f64,
    hi: f64,
) -> Option<f64> {
    let mut ac = ac.clone();
    let mut det = |x: f64| {
        ac.set_main_xn_ft(x);
        rollout_model(&ac, speed_fps, load).ok().map(|m| {
            let a = m.a;
            a[0][0] * a[1][1] - a[0][1] * a[1][0]
        })
    };
    let (mut a, mut b) = (lo, hi);
    let (fa, fb) = (det(a)?, det(b)?);
    if fa.signum() == fb.signum() {
        return None;
    }
    for _ in 0..100 {
        let mid = 0.5 * (a + b);
        let fm = det(mid)?;
        if fm.signum() == fa.signum() {
            a = mid;
        } else {
            b = mid;
        }
    }
    Some(0.5 * (a + b))
}
