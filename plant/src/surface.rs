//! The runway surface: the friction coefficient that bounds every tire and skid force.
//!
//! Each tire's braking and cornering forces share one friction circle, `|(Fx, Fy)| <= mu_max Fz`
//! ([`crate::tire::TireModel::forces`]), `mu_max` the peak (static) coefficient; a locked wheel
//! or a sliding skid gets the lower sliding coefficient `mu_slide`. The named surfaces carry
//! representative peak tire-to-runway friction coefficients of aircraft tires at rollout speeds;
//! `docs/physics.md` lists them with their sources.

use serde::{Deserialize, Serialize};

/// A named runway surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Surface {
    /// Dry concrete or asphalt.
    Dry,
    /// Wet (water film under 3 mm), grooved or ungrooved pavement.
    Wet,
    /// Compacted snow.
    Snow,
    /// Ice.
    Ice,
}

impl Surface {
    /// Every named surface, in order of falling friction.
    pub const ALL: [Surface; 4] = [Surface::Dry, Surface::Wet, Surface::Snow, Surface::Ice];

    /// The surface's name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Surface::Dry => "dry",
            Surface::Wet => "wet",
            Surface::Snow => "snow",
            Surface::Ice => "ice",
        }
    }

    /// The surface of a scenario-file name.
    pub fn from_name(name: &str) -> Option<Surface> {
        Surface::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Representative peak friction coefficient of an aircraft tire on this surface.
    ///
    /// - dry 0.80: dry concrete, peak braking coefficient 0.7-0.9 at low speed
    ///   (NASA TN D-2770, Horne and Leland; ESDU 71025).
    /// - wet 0.50: wet pavement at rollout speeds; the speed-dependent wet curve of
    ///   ESDU 71026 and the FAA "good" braking action band (AC 25-32, AC 150/5200-30D
    ///   RCAM code 5, mu >= 0.40).
    /// - snow 0.25: compacted snow, "medium" braking action (RCAM code 3, ICAO Doc 9137
    ///   Part 2 measured mu 0.30-0.35 medium, 0.26-0.29 medium to poor).
    /// - ice 0.08: ice, "poor" to "nil" braking action (RCAM codes 1-0, mu <= 0.10;
    ///   wet ice 0.05).
    pub fn mu_max(self) -> f64 {
        match self {
            Surface::Dry => 0.80,
            Surface::Wet => 0.50,
            Surface::Snow => 0.25,
            Surface::Ice => 0.08,
        }
    }

    /// Sliding (locked-wheel, dynamic) friction coefficient on this surface: 0.75 of
    /// [`Surface::mu_max`] on dry, wet and snow, 0.05 on ice (the wet-ice value above).
    /// Assumed: a locked aircraft tire skids with roughly 0.6-0.8 of its peak braking
    /// coefficient; `docs/physics.md` says where the ratio comes from.
    pub fn mu_slide(self) -> f64 {
        match self {
            Surface::Dry => 0.60,
            Surface::Wet => 0.375,
            Surface::Snow => 0.1875,
            Surface::Ice => 0.05,
        }
    }
}

/// The runway the plant rolls on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Runway {
    /// Largest (peak, static) friction coefficient the surface gives any tire or skid.
    pub mu_max: f64,
    /// Sliding (dynamic) friction coefficient: a locked wheel or a sliding skid, `<= mu_max`.
    pub mu_slide: f64,
    /// Longitudinal slope, % (rise per 100 ft along the centerline, positive uphill toward
    /// +x). The runway frame lies in the runway's plane: gravity tilts in it.
    pub slope_pct: f64,
    /// Cross slope, % (a crown: the surface falls this much per 100 ft from the centerline to
    /// either edge; negative rises), its ridge rounded over [`CROWN_ROUNDING_FT`].
    pub cross_slope_pct: f64,
}

/// The largest longitudinal or cross slope a runway may have, % (the plant's small-slope
/// geometry holds well within it; FAA AC 150/5300-13 allows 1.5 % crowns and 1-2 %
/// longitudinal grades).
pub const MAX_SLOPE_PCT: f64 = 5.0;

/// Half-width of the rounded ridge of a crowned runway, ft: the surface's cross slope turns
/// smoothly through zero over it, so that a wheel on the centerline sees no step in its
/// ground normal.
pub const CROWN_ROUNDING_FT: f64 = 2.0;

impl Runway {
    /// This runway with the slopes `slope_pct` and `cross_slope_pct`.
    pub fn with_slopes(self, slope_pct: f64, cross_slope_pct: f64) -> Runway {
        Runway {
            slope_pct,
            cross_slope_pct,
            ..self
        }
    }

    /// How far below the runway frame's plane the surface lies `y_ft` right of the centerline,
    /// ft (z down), and its slope `dz/dy` there: `c (sqrt(y^2 + r^2) - r)`, `c` the cross slope,
    /// `r` [`CROWN_ROUNDING_FT`].
    #[inline]
    pub fn crown_ft(&self, y_ft: f64) -> (f64, f64) {
        if self.cross_slope_pct == 0.0 {
            return (0.0, 0.0);
        }
        let c = 0.01 * self.cross_slope_pct;
        let h = (y_ft * y_ft + CROWN_ROUNDING_FT * CROWN_ROUNDING_FT).sqrt();
        (c * (h - CROWN_ROUNDING_FT), c * y_ft / h)
    }

    /// Unit vector of gravity in the runway frame: straight down (z) on a level runway, tilted
    /// toward -x on an upslope.
    pub fn gravity_dir(&self) -> glam::DVec3 {
        let s = 0.01 * self.slope_pct;
        let k = 1.0 / (1.0 + s * s).sqrt();
        glam::DVec3::new(-s * k, 0.0, k)
    }

    /// JSBSim's `staticFFactor` of this runway for `tire_model = "jsbsim"`: its peak friction
    /// relative to dry, `mu_max / 0.80`, so that JSBSim's coefficients (written for its default
    /// ground, factor 1) apply unchanged on dry and scale with the surface's grip elsewhere.
    #[inline]
    pub fn static_f_factor(&self) -> f64 {
        self.mu_max / Surface::Dry.mu_max()
    }

    /// JSBSim's `rollingFFactor` of this runway: 1 on every paved surface (rolling resistance
    /// is the tire's hysteresis, which water, snow and ice on pavement hardly change).
    #[inline]
    pub fn rolling_f_factor(&self) -> f64 {
        1.0
    }

    /// A runway of a named surface.
    pub fn of(surface: Surface) -> Self {
        Runway {
            mu_max: surface.mu_max(),
            mu_slide: surface.mu_slide(),
            slope_pct: 0.0,
            cross_slope_pct: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_friction_falls_from_dry_to_ice() {
        for s in Surface::ALL {
            assert_eq!(Surface::from_name(s.name()), Some(s));
        }
        assert_eq!(Surface::from_name("gravel"), None);
        let mus: Vec<f64> = Surface::ALL.iter().map(|s| s.mu_max()).collect();
        assert!(mus.windows(2).all(|w| w[0] > w[1]), "{mus:?}");
        for s in Surface::ALL {
            assert!(s.mu_slide() < s.mu_max(), "{s:?}: sliding below static");
        }
    }
}
