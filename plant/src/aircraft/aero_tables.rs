//! The optional aerodynamic tables of `[aero]`: static coefficients against sideslip
//! (`[aero.sideslip]`) and against body angle of attack (`[aero.alpha]`), as written (degrees)
//! and as the aerodynamics reads them (radians, checked, formed once at load).
//!
//! `[aero.sideslip]`: `beta_deg` strictly rising from exactly 0 to at most 90; `cd` a drag
//! increment over the polar (even in beta), `cy`, `cn`, `croll` replacing the lifting terms
//! `C_beta sin(beta) |cos(beta)|` (odd in beta); each column 0 at beta 0. `[aero.alpha]`:
//! `alpha_deg` strictly rising within [-90, 90]; `cl`, `cd`, `cm` replacing the linear lift,
//! the polar and the static pitching moment. Both interpolate linearly; how each is extended
//! beyond its breakpoints is [`SideslipCurves::at`] and [`AlphaCurves`]'s, and
//! `docs/physics.md, "Aerodynamic tables"` gives the equations.

use crate::config::{Kind, num_list};

use super::table::file_table;

/// The most breakpoints a table may have.
pub const MAX_TABLE_POINTS: usize = 256;

/// Breakpoints of a sideslip table, deg.
const BETA_DEG: Kind = num_list(0.0, 90.0, "deg", 2, MAX_TABLE_POINTS);
/// Breakpoints of an angle-of-attack table, deg.
const ALPHA_DEG: Kind = num_list(-90.0, 90.0, "deg", 2, MAX_TABLE_POINTS);

/// A column of `n` values in `[min, max]` (its length is checked against the breakpoints').
const fn column(min: f64, max: f64) -> Kind {
    num_list(min, max, "", 2, MAX_TABLE_POINTS)
}

file_table! {
    /// `[aero.sideslip]` as written: static coefficients against sideslip at the aircraft's
    /// ground attitude, each column optional. Build one with [`SideslipTable::new`] and give it
    /// to [`super::Aero::set_sideslip`], which checks it and forms [`SideslipCurves`].
    pub struct SideslipTable;
    /// Schema of `[aero.sideslip]`.
    pub static SIDESLIP_SCHEMA;
    {
        /// Breakpoints, deg: strictly rising, the first exactly 0, the last at most 90.
        pub beta_deg: Vec<f64> = BETA_DEG,
        /// Drag increment over the polar `cd0 + cd_k CL^2` (on the dynamic pressure and along
        /// the velocity of the plane of symmetry, as the polar's), even in beta, 0 at beta 0.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub cd: Option<Vec<f64>> = column(-1.0, 2.0),
        /// Side force coefficient, replacing `cy_beta sin(beta) |cos(beta)|`; odd, 0 at 0.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub cy: Option<Vec<f64>> = column(-10.0, 10.0),
        /// Yawing moment coefficient, replacing `cn_beta sin(beta) |cos(beta)|`; odd, 0 at 0.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub cn: Option<Vec<f64>> = column(-5.0, 5.0),
        /// Rolling moment coefficient, replacing `croll_beta sin(beta) |cos(beta)|`; odd, 0 at 0.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub croll: Option<Vec<f64>> = column(-5.0, 5.0),
    }
    derived {
        /// The checked table in radians, formed by [`super::Aero::set_sideslip`] or the loader.
        curves: SideslipCurves,
    }
}

file_table! {
    /// `[aero.alpha]` as written: longitudinal coefficients against body angle of attack (the
    /// plant's `atan2(w, |u|)`), each column optional. Build one with [`AlphaTable::new`] and
    /// give it to [`super::Aero::set_alpha`].
    pub struct AlphaTable;
    /// Schema of `[aero.alpha]`.
    pub static ALPHA_SCHEMA;
    {
        /// Breakpoints, deg: strictly rising, within [-90, 90].
        pub alpha_deg: Vec<f64> = ALPHA_DEG,
        /// Lift coefficient, replacing `cl + cl_alpha_per_rad alpha`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub cl: Option<Vec<f64>> = column(-4.0, 4.0),
        /// Drag coefficient, replacing `cd0 + cd_k CL^2`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub cd: Option<Vec<f64>> = column(0.0, 2.0),
        /// Static pitching moment, replacing `cm0 + cm_alpha_per_rad alpha` (the `cm_q` and
        /// `cm_de` terms stay).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub cm: Option<Vec<f64>> = column(-2.0, 2.0),
    }
    derived {
        /// The checked table in radians, formed by [`super::Aero::set_alpha`] or the loader.
        curves: AlphaCurves,
    }
}

impl SideslipTable {
    /// A table as written (not yet checked: [`super::Aero::set_sideslip`] checks it).
    pub fn new(
        beta_deg: Vec<f64>,
        cd: Option<Vec<f64>>,
        cy: Option<Vec<f64>>,
        cn: Option<Vec<f64>>,
        croll: Option<Vec<f64>>,
    ) -> Self {
        SideslipTable {
            beta_deg,
            cd,
            cy,
            cn,
            croll,
            curves: SideslipCurves::default(),
        }
    }

    /// The checked table the aerodynamics reads.
    #[inline]
    pub fn curves(&self) -> &SideslipCurves {
        &self.curves
    }

    /// Checks the table and forms its curves; the error names the key under `[aero]`.
    pub(super) fn form(&mut self) -> Result<(), AeroTableError> {
        let b = &self.beta_deg;
        check_breakpoints("sideslip.beta_deg", b, 0.0, 90.0)?;
        if b[0] != 0.0 {
            return Err(AeroTableError::new(
                "sideslip.beta_deg",
                format!(
                    "must start at exactly 0 (the tables are read in |beta|), got {}",
                    b[0]
                ),
            ));
        }
        let cols = [
            ("cd", &self.cd, (-1.0, 2.0)),
            ("cy", &self.cy, (-10.0, 10.0)),
            ("cn", &self.cn, (-5.0, 5.0)),
            ("croll", &self.croll, (-5.0, 5.0)),
        ];
        if cols.iter().all(|(_, c, _)| c.is_none()) {
            return Err(AeroTableError::new(
                "sideslip",
                "has no column: give at least one of cd, cy, cn, croll",
            ));
        }
        for (name, col, range) in cols {
            if let Some(y) = col {
                let key = format!("sideslip.{name}");
                check_column(&key, y, b.len(), "beta_deg", range)?;
                if y[0] != 0.0 {
                    let why = if name == "cd" {
                        "an increment over the polar, even in beta"
                    } else {
                        "odd in beta"
                    };
                    return Err(AeroTableError::new(
                        key,
                        format!("must be 0 at beta_deg = 0 ({why}), got {}", y[0]),
                    ));
                }
            }
        }
        let beta_rad: Vec<f64> = b.iter().map(|d| d.to_radians()).collect();
        let end = *beta_rad.last().expect("at least 2 breakpoints");
        // The lifting shape meets the table at its last breakpoint; a table that reaches 90
        // deg has no beyond.
        let (lifting_from_rad, sc) = if *b.last().expect("at least 2 breakpoints") < 90.0 {
            (end, end.sin() * end.cos())
        } else {
            (f64::INFINITY, 1.0)
        };
        let lifting = |y: &Option<Vec<f64>>| {
            y.as_ref().map(|y| OddColumn {
                beyond_per_lifting: y[y.len() - 1] / sc,
                values: y.clone(),
            })
        };
        self.curves = SideslipCurves {
            beta: Breakpoints { rad: beta_rad },
            cd: self.cd.clone(),
            cy: lifting(&self.cy),
            cn: lifting(&self.cn),
            croll: lifting(&self.croll),
            lifting_from_rad,
        };
        Ok(())
    }
}

impl AlphaTable {
    /// A table as written (not yet checked: [`super::Aero::set_alpha`] checks it).
    pub fn new(
        alpha_deg: Vec<f64>,
        cl: Option<Vec<f64>>,
        cd: Option<Vec<f64>>,
        cm: Option<Vec<f64>>,
    ) -> Self {
        AlphaTable {
            alpha_deg,
            cl,
            cd,
            cm,
            curves: AlphaCurves::default(),
        }
    }

    /// The checked table the aerodynamics reads.
    #[inline]
    pub fn curves(&self) -> &AlphaCurves {
        &self.curves
    }

    /// Checks the table and forms its curves; the error names the key under `[aero]`.
    pub(super) fn form(&mut self) -> Result<(), AeroTableError> {
        let a = &self.alpha_deg;
        check_breakpoints("alpha.alpha_deg", a, -90.0, 90.0)?;
        let cols = [
            ("cl", &self.cl, (-4.0, 4.0)),
            ("cd", &self.cd, (0.0, 2.0)),
            ("cm", &self.cm, (-2.0, 2.0)),
        ];
        if cols.iter().all(|(_, c, _)| c.is_none()) {
            return Err(AeroTableError::new(
                "alpha",
                "has no column: give at least one of cl, cd, cm",
            ));
        }
        for (name, col, range) in cols {
            if let Some(y) = col {
                check_column(&format!("alpha.{name}"), y, a.len(), "alpha_deg", range)?;
            }
        }
        let rad: Vec<f64> = a.iter().map(|d| d.to_radians()).collect();
        let (lo, hi) = (rad[0], rad[rad.len() - 1]);
        self.curves = AlphaCurves {
            alpha: Breakpoints { rad },
            cl: self.cl.clone(),
            cd: self.cd.clone(),
            cm: self.cm.clone(),
            first: (lo, lo.sin(), lo.cos()),
            last: (hi, hi.sin(), hi.cos()),
        };
        Ok(())
    }
}

/// A table that does not hold together: the key under `[aero]` (`sideslip.beta_deg`, ...)
/// and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`aero.{key}`: {problem}")]
pub struct AeroTableError {
    /// The key under `[aero]`, e.g. `sideslip.beta_deg`.
    pub key: String,
    /// What is wrong and what is allowed.
    pub problem: String,
}

impl AeroTableError {
    fn new(key: impl Into<String>, problem: impl Into<String>) -> Self {
        AeroTableError {
            key: key.into(),
            problem: problem.into(),
        }
    }
}

/// The checks the schema makes of a file, for a table built in code; then strictly rising.
fn check_breakpoints(key: &str, x: &[f64], min: f64, max: f64) -> Result<(), AeroTableError> {
    if x.len() < 2 || x.len() > MAX_TABLE_POINTS {
        return Err(AeroTableError::new(
            key,
            format!(
                "has {} breakpoints, must have 2 to {MAX_TABLE_POINTS}",
                x.len()
            ),
        ));
    }
    check_values(key, x, (min, max))?;
    if let Some(i) = (1..x.len()).find(|&i| x[i] <= x[i - 1]) {
        return Err(AeroTableError::new(
            key,
            format!(
                "must be strictly rising: element {i} ({}) is not above element {} ({})",
                x[i],
                i - 1,
                x[i - 1]
            ),
        ));
    }
    Ok(())
}

/// A column: as many values as breakpoints, each finite and in range.
fn check_column(
    key: &str,
    y: &[f64],
    n: usize,
    breakpoints: &str,
    range: (f64, f64),
) -> Result<(), AeroTableError> {
    if y.len() != n {
        return Err(AeroTableError::new(
            key,
            format!(
                "has {} values but {breakpoints} has {n}: the lengths must be equal",
                y.len()
            ),
        ));
    }
    check_values(key, y, range)
}

fn check_values(key: &str, y: &[f64], (min, max): (f64, f64)) -> Result<(), AeroTableError> {
    match y
        .iter()
        .position(|v| !(v.is_finite() && (min..=max).contains(v)))
    {
        Some(i) => Err(AeroTableError::new(
            key,
            format!(
                "element {i} is {}, must be a finite number in [{min}, {max}]",
                y[i]
            ),
        )),
        None => Ok(()),
    }
}

/// Strictly rising breakpoints, rad, at least 2.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Breakpoints {
    rad: Vec<f64>,
}

/// Where a value falls among [`Breakpoints`]: segment `i` (between breakpoints `i` and
/// `i + 1`) at fraction `t` in `[0, 1]`; below the first `(0, 0)`, above the last
/// `(n - 2, 1)`, so the end values hold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Place {
    i: usize,
    t: f64,
}

impl Breakpoints {
    /// The breakpoints, rad.
    pub fn rad(&self) -> &[f64] {
        &self.rad
    }

    /// Where `x` (rad) falls, the ends held (NaN falls on the first breakpoint).
    #[inline]
    pub fn place(&self, x: f64) -> Place {
        let b = &self.rad;
        let n = b.len();
        if x.is_nan() || x <= b[0] {
            return Place { i: 0, t: 0.0 };
        }
        if x >= b[n - 1] {
            return Place { i: n - 2, t: 1.0 };
        }
        // The first breakpoint above x is at j in 1..n (b[0] < x < b[n-1]).
        let i = b.partition_point(|&v| v <= x) - 1;
        Place {
            i,
            t: (x - b[i]) / (b[i + 1] - b[i]),
        }
    }
}

/// Linear interpolation of the column `y` at `p`: exactly `y[i]` at `t = 0` and `y[i + 1]`
/// at `t = 1`, so it is continuous through every breakpoint.
#[inline]
pub fn interpolate(y: &[f64], p: Place) -> f64 {
    (1.0 - p.t) * y[p.i] + p.t * y[p.i + 1]
}

/// An odd column of the sideslip table and the factor of its lifting-shape extension.
#[derive(Debug, Clone, PartialEq)]
pub struct OddColumn {
    /// The values at the breakpoints, at positive beta.
    values: Vec<f64>,
    /// `T(b_e) / (sin b_e cos b_e)`: beyond the last breakpoint `b_e` the column is this times
    /// `sin(beta) |cos(beta)|`.
    beyond_per_lifting: f64,
}

/// The sideslip table as the aerodynamics reads it (radians).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SideslipCurves {
    beta: Breakpoints,
    cd: Option<Vec<f64>>,
    cy: Option<OddColumn>,
    cn: Option<OddColumn>,
    croll: Option<OddColumn>,
    /// The last breakpoint `b_e`, rad, beyond which the odd columns take the lifting shape
    /// (infinite when `b_e` is 90 deg: no beyond).
    lifting_from_rad: f64,
}

/// The sideslip table's coefficients at one sideslip (see [`SideslipCurves::at`]); a column
/// the table lacks is `None` (the plant's lifting term then stays), a missing `cd` is 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SideslipCoefficients {
    /// Drag increment over the polar.
    pub cd: f64,
    /// Side force coefficient.
    pub cy: Option<f64>,
    /// Yawing moment coefficient.
    pub cn: Option<f64>,
    /// Rolling moment coefficient.
    pub croll: Option<f64>,
}

impl SideslipCurves {
    /// The breakpoints, rad.
    pub fn breakpoints(&self) -> &Breakpoints {
        &self.beta
    }

    /// The coefficients at the sideslip whose mirror into `[0, pi/2]` is `b_rad` (`|beta|`
    /// ahead of broadside, `pi - |beta|` tail first: the table is read in that angle, so
    /// tail-first flow sees the mirror image), whose sine is `sin_beta` (for its sign) and
    /// whose lifting shape `sin(beta) |cos(beta)| = sign(beta) sin(b) cos(b)` is `lifting`.
    ///
    /// Up to the last breakpoint `b_e`: `cd = T_cd(b)` and, for each odd column,
    /// `sign(beta) T(b)`. Beyond it: `cd = T_cd(b_e)` (held) and
    /// `T(b_e) sin(beta) |cos(beta)| / (sin b_e cos b_e)`, which meets the table at `b_e`
    /// and vanishes broadside.
    #[inline]
    pub fn at(&self, b_rad: f64, sin_beta: f64, lifting: f64) -> SideslipCoefficients {
        if b_rad > self.lifting_from_rad {
            let beyond = |c: &Option<OddColumn>| c.as_ref().map(|c| c.beyond_per_lifting * lifting);
            return SideslipCoefficients {
                cd: self.cd.as_ref().map_or(0.0, |y| y[y.len() - 1]),
                cy: beyond(&self.cy),
                cn: beyond(&self.cn),
                croll: beyond(&self.croll),
            };
        }
        let p = self.beta.place(b_rad);
        let sign = if sin_beta < 0.0 { -1.0 } else { 1.0 };
        let odd = |c: &Option<OddColumn>| c.as_ref().map(|c| sign * interpolate(&c.values, p));
        SideslipCoefficients {
            cd: self.cd.as_ref().map_or(0.0, |y| interpolate(y, p)),
            cy: odd(&self.cy),
            cn: odd(&self.cn),
            croll: odd(&self.croll),
        }
    }
}

/// The angle-of-attack table as the aerodynamics reads it (radians).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AlphaCurves {
    alpha: Breakpoints,
    cl: Option<Vec<f64>>,
    cd: Option<Vec<f64>>,
    cm: Option<Vec<f64>>,
    /// The first breakpoint, rad, its sine and cosine.
    first: (f64, f64, f64),
    /// The last breakpoint, rad, its sine and cosine.
    last: (f64, f64, f64),
}

impl AlphaCurves {
    /// The breakpoints, rad.
    pub fn breakpoints(&self) -> &Breakpoints {
        &self.alpha
    }

    /// Where `alpha_rad` falls among the breakpoints (the ends held).
    #[inline]
    pub fn place(&self, alpha_rad: f64) -> Place {
        self.alpha.place(alpha_rad)
    }

    /// The lift coefficient at `p`, if the table has a `cl` column.
    #[inline]
    pub fn cl(&self, p: Place) -> Option<f64> {
        self.cl.as_ref().map(|y| interpolate(y, p))
    }

    /// The drag coefficient at `p`, if the table has a `cd` column.
    #[inline]
    pub fn cd(&self, p: Place) -> Option<f64> {
        self.cd.as_ref().map(|y| interpolate(y, p))
    }

    /// The static pitching moment at `p`, if the table has a `cm` column.
    #[inline]
    pub fn cm(&self, p: Place) -> Option<f64> {
        self.cm.as_ref().map(|y| interpolate(y, p))
    }

    /// The sine and cosine of the angle of attack the lift is normal to: that of the air,
    /// `(sin_air, cos_air)`, within the breakpoints, that of the end breakpoint beyond them
    /// (where the lift coefficient is held, as the linear lift holds its direction beyond
    /// [`crate::aero::ALPHA_LIMIT_RAD`]).
    #[inline]
    pub fn lift_direction(&self, alpha_rad: f64, sin_air: f64, cos_air: f64) -> (f64, f64) {
        if alpha_rad < self.first.0 {
            (self.first.1, self.first.2)
        } else if alpha_rad > self.last.0 {
            (self.last.1, self.last.2)
        } else {
            (sin_air, cos_air)
        }
    }
}
