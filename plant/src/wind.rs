//! Wind profiles keyed to plant time: steady crosswind with a ramp, side-wind doublet,
//! 1-cosine discrete gust and seeded, reproducible turbulence (none, first-order
//! Gauss-Markov, or the MIL-F-8785C low-altitude Dryden lateral model). Runway frame, ft/s
//! (y right). Equations, conventions and sources: `docs/physics.md, "Wind"`.

use std::f64::consts::TAU;

use glam::DVec3;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

/// ft/s in one international knot (1852 m per hour).
pub const FPS_PER_KNOT: f64 = 1852.0 / 0.3048 / 3600.0;

/// Wind speed at 20 ft for light turbulence, MIL-F-8785C section 3.7 low-altitude model:
/// 15 kt = 25.32 ft/s.
pub const W20_LIGHT_FPS: f64 = 15.0 * FPS_PER_KNOT;

/// Wind speed at 20 ft for moderate turbulence (30 kt = 50.63 ft/s), MIL-F-8785C section 3.7.
pub const W20_MODERATE_FPS: f64 = 30.0 * FPS_PER_KNOT;

/// Wind speed at 20 ft for severe turbulence (45 kt = 75.95 ft/s), MIL-F-8785C section 3.7.
pub const W20_SEVERE_FPS: f64 = 45.0 * FPS_PER_KNOT;

/// Lowest height the low-altitude scale-length and intensity formulas are used at, ft (the
/// handbook's floor: a c.g. a few feet above the runway is treated as 10 ft).
pub const DRYDEN_MIN_HEIGHT_FT: f64 = 10.0;

/// Highest height of the low-altitude model, ft (above it MIL-F-8785C interpolates to the
/// medium/high-altitude model, which is not implemented).
pub const DRYDEN_MAX_HEIGHT_FT: f64 = 1000.0;

/// Which random turbulence is added to the lateral wind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TurbulenceModel {
    /// No turbulence.
    None,
    /// First-order Gauss-Markov with `turbulence_sigma_fps` and `turbulence_time_constant_s`.
    GaussMarkov,
    /// MIL-F-8785C low-altitude Dryden lateral turbulence from `dryden_w20_fps` and
    /// `dryden_height_ft`, frozen field carried past at the airspeed (floored at W20).
    Dryden,
}

impl TurbulenceModel {
    /// The name used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            TurbulenceModel::None => "none",
            TurbulenceModel::GaussMarkov => "gauss_markov",
            TurbulenceModel::Dryden => "dryden",
        }
    }
}

/// The wind of a scenario; components add.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct WindProfile {
    /// Steady crosswind toward +y (blowing from the left), ft/s.
    pub crosswind_fps: f64,
    /// Time over which the steady crosswind ramps up from zero, s (0 = at once).
    pub crosswind_ramp_s: f64,
    /// Side-wind doublet amplitude, ft/s: +A in the first half of the window, -A in the second.
    pub doublet_fps: f64,
    /// Doublet start, s.
    pub doublet_start_s: f64,
    /// Doublet end, s.
    pub doublet_end_s: f64,
    /// 1-cosine lateral gust peak `v_m`, ft/s.
    pub gust_fps: f64,
    /// Gust start, s.
    pub gust_start_s: f64,
    /// Gust length `T`, s: the whole 1-cosine, `T = 2 d_m / V` for a gust of half-length
    /// `d_m` (ft) met at speed `V` (ft/s). 0 = no gust.
    pub gust_length_s: f64,
    /// The random turbulence model.
    pub turbulence_model: TurbulenceModel,
    /// Gauss-Markov lateral turbulence standard deviation, ft/s (`gauss_markov` only).
    pub turbulence_sigma_fps: f64,
    /// Gauss-Markov correlation time, s (`gauss_markov` only).
    pub turbulence_time_constant_s: f64,
    /// Dryden: wind speed at 20 ft, W20, ft/s (`dryden` only). Sets the intensity
    /// `sigma_w = 0.1 W20` and floors the frozen-field speed.
    pub dryden_w20_fps: f64,
    /// Dryden: the aircraft's height for intensities and scale lengths, ft (`dryden` only;
    /// below 10 ft the formulas are evaluated at 10 ft).
    pub dryden_height_ft: f64,
    /// Turbulence seed; the same seed gives the same wind sequence.
    pub turbulence_seed: u64,
}

/// A wind profile whose keys contradict each other.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("key `{key}`: {problem}")]
pub struct WindProfileError {
    /// The offending key of the `[wind]` table.
    pub key: &'static str,
    /// What is wrong and what is allowed.
    pub problem: String,
}

impl WindProfile {
    /// No wind at all: every component zero, no turbulence (the base of a profile written with
    /// struct update syntax, `WindProfile { crosswind_fps: 10.0, ..WindProfile::CALM }`).
    pub const CALM: WindProfile = WindProfile {
        crosswind_fps: 0.0,
        crosswind_ramp_s: 0.0,
        doublet_fps: 0.0,
        doublet_start_s: 0.0,
        doublet_end_s: 0.0,
        gust_fps: 0.0,
        gust_start_s: 0.0,
        gust_length_s: 0.0,
        turbulence_model: TurbulenceModel::None,
        turbulence_sigma_fps: 0.0,
        turbulence_time_constant_s: 0.0,
        dryden_w20_fps: 0.0,
        dryden_height_ft: 0.0,
        turbulence_seed: 0,
    };

    /// Checks that the turbulence keys fit the chosen model: the chosen model's parameters
    /// are set (positive), and every other model's parameters are 0, so that nothing written
    /// in a file is silently ignored. The seed must be 0 with `none`.
    pub fn check(&self) -> Result<(), WindProfileError> {
        let model = self.turbulence_model;
        let unused = |key: &'static str, value: f64| {
            if value == 0.0 {
                Ok(())
            } else {
                Err(WindProfileError {
                    key,
                    problem: format!(
                        "must be 0 with turbulence_model = \"{}\" (got {value}; it would be \
                         ignored)",
                        model.name()
                    ),
                })
            }
        };
        let needed = |key: &'static str, value: f64, why: &str| {
            if value > 0.0 {
                Ok(())
            } else {
                Err(WindProfileError {
                    key,
                    problem: format!(
                        "must be positive with turbulence_model = \"{}\" ({why}); got {value}",
                        model.name()
                    ),
                })
            }
        };
        match model {
            TurbulenceModel::None => {
                unused("turbulence_sigma_fps", self.turbulence_sigma_fps)?;
                unused(
                    "turbulence_time_constant_s",
                    self.turbulence_time_constant_s,
                )?;
                unused("dryden_w20_fps", self.dryden_w20_fps)?;
                unused("dryden_height_ft", self.dryden_height_ft)?;
                if self.turbulence_seed != 0 {
                    return Err(WindProfileError {
                        key: "turbulence_seed",
                        problem: format!(
                            "must be 0 with turbulence_model = \"none\" (got {}; it would be \
                             ignored)",
                            self.turbulence_seed
                        ),
                    });
                }
            }
            TurbulenceModel::GaussMarkov => {
                needed(
                    "turbulence_sigma_fps",
                    self.turbulence_sigma_fps,
                    "the standard deviation",
                )?;
                needed(
                    "turbulence_time_constant_s",
                    self.turbulence_time_constant_s,
                    "the correlation time",
                )?;
                unused("dryden_w20_fps", self.dryden_w20_fps)?;
                unused("dryden_height_ft", self.dryden_height_ft)?;
            }
            TurbulenceModel::Dryden => {
                needed(
                    "dryden_w20_fps",
                    self.dryden_w20_fps,
                    "the wind at 20 ft sets the intensity; light 25.3, moderate 50.6, \
                     severe 76.0 ft/s",
                )?;
                unused("turbulence_sigma_fps", self.turbulence_sigma_fps)?;
                unused(
                    "turbulence_time_constant_s",
                    self.turbulence_time_constant_s,
                )?;
            }
        }
        Ok(())
    }

    /// The deterministic part (everything but turbulence) at time `t_s`.
    ///
    /// The discrete gust is MIL-F-8785C's 1-cosine shape, written in time: with the gust
    /// starting at `t0` and lasting `T`, `v(t) = (v_m / 2) (1 - cos(2 pi (t - t0) / T))` for
    /// `t0 <= t < t0 + T`. The handbook writes it in distance, `v(x) = (v_m / 2)
    /// (1 - cos(pi x / d_m))` for `0 <= x <= 2 d_m`; at a constant speed `V`, `x = V (t - t0)`
    /// and `T = 2 d_m / V` make the two the same. At a varying speed the time form keeps the
    /// set duration (the gust is a scripted event, not a frozen field).
    pub fn deterministic_at(&self, t_s: f64) -> f64 {
        let mut y = if self.crosswind_ramp_s > 0.0 {
            self.crosswind_fps * (t_s / self.crosswind_ramp_s).clamp(0.0, 1.0)
        } else {
            self.crosswind_fps
        };
        if t_s >= self.doublet_start_s && t_s < self.doublet_end_s {
            let mid = 0.5 * (self.doublet_start_s + self.doublet_end_s);
            y += if t_s < mid {
                self.doublet_fps
            } else {
                -self.doublet_fps
            };
        }
        if self.gust_length_s > 0.0
            && t_s >= self.gust_start_s
            && t_s < self.gust_start_s + self.gust_length_s
        {
            let phase = (t_s - self.gust_start_s) / self.gust_length_s;
            y += 0.5 * self.gust_fps * (1.0 - (TAU * phase).cos());
        }
        y
    }
}

/// MIL-F-8785C low-altitude (below 1000 ft) Dryden intensities and scale lengths, in the
/// 8785C convention (`L_v` as in `Phi_v = sigma_v^2 (L_v / (pi V)) ...`; MIL-HDBK-1797 writes
/// the same spectrum with its own `L_v` equal to half of this one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrydenLowAltitude {
    /// The height the formulas were evaluated at, ft: the asked height kept within
    /// [`DRYDEN_MIN_HEIGHT_FT`], [`DRYDEN_MAX_HEIGHT_FT`].
    pub height_ft: f64,
    /// Longitudinal intensity `sigma_u`, ft/s.
    pub sigma_u_fps: f64,
    /// Lateral intensity `sigma_v`, ft/s.
    pub sigma_v_fps: f64,
    /// Vertical intensity `sigma_w = 0.1 W20`, ft/s.
    pub sigma_w_fps: f64,
    /// Longitudinal scale length `L_u`, ft.
    pub scale_u_ft: f64,
    /// Lateral scale length `L_v` (8785C convention), ft.
    pub scale_v_ft: f64,
    /// Vertical scale length `L_w = h`, ft.
    pub scale_w_ft: f64,
}

impl DrydenLowAltitude {
    /// The intensities and scale lengths for the wind at 20 ft `w20_fps` at height
    /// `height_ft`: `sigma_w = 0.1 W20`, `sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4`,
    /// `L_u = L_v = h / (0.177 + 0.000823 h)^1.2`, `L_w = h`, with `h` in ft kept within
    /// 10..1000 ft (a height that is not a number is taken as 10 ft).
    pub fn new(w20_fps: f64, height_ft: f64) -> Self {
        let h = if height_ft.is_nan() {
            DRYDEN_MIN_HEIGHT_FT
        } else {
            height_ft.clamp(DRYDEN_MIN_HEIGHT_FT, DRYDEN_MAX_HEIGHT_FT)
        };
        let d = 0.177 + 0.000823 * h;
        let sigma_w_fps = 0.1 * w20_fps;
        let sigma_uv_fps = sigma_w_fps / d.powf(0.4);
        let scale_uv_ft = h / d.powf(1.2);
        DrydenLowAltitude {
            height_ft: h,
            sigma_u_fps: sigma_uv_fps,
            sigma_v_fps: sigma_uv_fps,
            sigma_w_fps,
            scale_u_ft: scale_uv_ft,
            scale_v_ft: scale_uv_ft,
            scale_w_ft: h,
        }
    }
}

/// Standard normal draws from a seeded ChaCha8 stream (Box-Muller, in pairs): the same seed
/// gives the same sequence on every platform.
#[derive(Debug, Clone)]
pub struct Normal {
    rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl Normal {
    /// The stream of `seed`.
    pub fn new(seed: u64) -> Self {
        Normal {
            rng: ChaCha8Rng::seed_from_u64(seed),
            spare: None,
        }
    }

    /// The next standard normal draw.
    pub fn sample(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        // Box-Muller on two uniforms in (0, 1].
        let u1 = ((self.rng.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
        let u2 = (self.rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// `g_n(x) = 1 - e^-x sum_{k<=n} x^k/k! = e^-x sum_{k>n} x^k/k!` for n = 0, 1, 2 (`x >= 0`),
/// by the tail series for small `x` (no cancellation) and directly otherwise.
fn exp_tails(x: f64) -> [f64; 3] {
    let e = (-x).exp();
    if x < 0.5 {
        let mut term = x * x * x / 6.0;
        let mut tail = 0.0;
        let mut k = 3.0;
        while term > 1e-18 * tail || tail == 0.0 {
            tail += term;
            k += 1.0;
            term *= x / k;
            if term == 0.0 || k > 40.0 {
                break;
            }
        }
        [
            e * (tail + 0.5 * x * x + x),
            e * (tail + 0.5 * x * x),
            e * tail,
        ]
    } else {
        [
            1.0 - e,
            1.0 - e * (1.0 + x),
            1.0 - e * (1.0 + x + 0.5 * x * x),
        ]
    }
}

/// One exact discrete step of the normalized Dryden lateral filter over `r = dt V / L_v`.
///
/// The filter `(1 + sqrt(3) T s) / (1 + T s)^2` (`T = L_v / V`) is the cascade
/// `z1 = w / (1 + T s)`, `z2 = z1 / (1 + T s)`, output `sqrt(3) z1 + (1 - sqrt(3)) z2`. The
/// states are scaled by `sqrt(T / pi)` so that their stationary covariance,
/// `[[1/2, 1/4], [1/4, 1/4]]`, does not depend on `T`: a change of speed changes the
/// correlation, never the variance. Over a step, `s' = Phi s + L n` with
/// `Phi = e^-r [[1, 0], [r, 1]]` and `L L^T = [[g0/2, g1/4], [g1/4, g2/4]]` at `x = 2 r`
/// (the exact integral of the white-noise covariance, see [`exp_tails`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct DrydenStep {
    /// The frozen-field speed this step was made for, ft/s.
    speed_fps: f64,
    /// `e^-r`.
    decay: f64,
    /// `r e^-r`.
    couple: f64,
    /// Cholesky factor of the step's noise covariance.
    l11: f64,
    l21: f64,
    l22: f64,
}

impl DrydenStep {
    /// The step over `r = dt V / L_v` (clamped to 1000, beyond which the step forgets
    /// everything anyway).
    fn new(speed_fps: f64, r: f64) -> Self {
        let r = if r.is_nan() { 0.0 } else { r.clamp(0.0, 1e3) };
        let decay = (-r).exp();
        let [g0, g1, g2] = exp_tails(2.0 * r);
        let l11 = (0.5 * g0).sqrt();
        let l21 = if l11 > 0.0 { 0.25 * g1 / l11 } else { 0.0 };
        let l22 = (0.25 * g2 - l21 * l21).max(0.0).sqrt();
        DrydenStep {
            speed_fps,
            decay,
            couple: r * decay,
            l11,
            l21,
            l22,
        }
    }
}

/// The random part of the lateral wind and its state.
#[derive(Debug, Clone)]
enum Turbulence {
    None,
    GaussMarkov {
        /// `e^(-dt/tau)`.
        decay: f64,
        /// `sigma sqrt(1 - decay^2)`, ft/s.
        drive_fps: f64,
        sigma_fps: f64,
        value_fps: f64,
    },
    Dryden {
        sigma_v_fps: f64,
        scale_v_ft: f64,
        /// Lowest frozen-field speed (W20), ft/s.
        floor_fps: f64,
        /// Normalized filter states.
        state: [f64; 2],
        /// The step for the last speed seen.
        step: Option<DrydenStep>,
    },
}

/// A wind generator advanced tick by tick: wind at tick `k` is a pure function of the
/// profile, `dt_s`, the seed and the speeds passed with the ticks, provided ticks are asked
/// for in increasing order.
#[derive(Debug, Clone)]
pub struct WindGenerator {
    profile: WindProfile,
    dt_s: f64,
    normal: Normal,
    next_tick: u64,
    turbulence: Turbulence,
}

impl WindGenerator {
    /// A generator for `profile` at step `dt_s`. A model whose parameters are not positive
    /// (which [`WindProfile::check`] refuses) generates no turbulence rather than failing.
    pub fn new(profile: WindProfile, dt_s: f64) -> Self {
        let p = profile;
        let turbulence = match p.turbulence_model {
            TurbulenceModel::GaussMarkov
                if p.turbulence_sigma_fps > 0.0 && p.turbulence_time_constant_s > 0.0 =>
            {
                let decay = (-dt_s / p.turbulence_time_constant_s).exp();
                Turbulence::GaussMarkov {
                    decay,
                    drive_fps: p.turbulence_sigma_fps * (1.0 - decay * decay).sqrt(),
                    sigma_fps: p.turbulence_sigma_fps,
                    value_fps: 0.0,
                }
            }
            TurbulenceModel::Dryden if p.dryden_w20_fps > 0.0 => {
                let d = DrydenLowAltitude::new(p.dryden_w20_fps, p.dryden_height_ft);
                Turbulence::Dryden {
                    sigma_v_fps: d.sigma_v_fps,
                    scale_v_ft: d.scale_v_ft,
                    floor_fps: p.dryden_w20_fps,
                    state: [0.0; 2],
                    step: None,
                }
            }
            _ => Turbulence::None,
        };
        WindGenerator {
            normal: Normal::new(profile.turbulence_seed),
            profile,
            dt_s,
            next_tick: 0,
            turbulence,
        }
    }

    /// The wind at tick `k` (runway frame, ft/s) for an aircraft moving through the air at
    /// `speed_fps`. Only the Dryden model uses the speed: the frozen turbulence field is
    /// carried past at `max(speed_fps, W20)` (a stopped aircraft still has the field blown
    /// past it by the mean wind; a speed that is not finite counts as W20). Ticks skipped
    /// since the last call are stepped at this speed. Asking for an earlier tick than the
    /// last returns the turbulence of the latest one.
    pub fn at_tick(&mut self, k: u64, speed_fps: f64) -> DVec3 {
        let dt_s = self.dt_s;
        let turb_fps = match &mut self.turbulence {
            Turbulence::None => 0.0,
            Turbulence::GaussMarkov {
                decay,
                drive_fps,
                sigma_fps,
                value_fps,
            } => {
                while self.next_tick <= k {
                    let n = self.normal.sample();
                    *value_fps = if self.next_tick == 0 {
                        *sigma_fps * n
                    } else {
                        *decay * *value_fps + *drive_fps * n
                    };
                    self.next_tick += 1;
                }
                *value_fps
            }
            Turbulence::Dryden {
                sigma_v_fps,
                scale_v_ft,
                floor_fps,
                state,
                step,
            } => {
                let v_fps = if speed_fps.is_finite() {
                    speed_fps.max(*floor_fps)
                } else {
                    *floor_fps
                };
                let st = match *step {
                    Some(s) if s.speed_fps == v_fps => s,
                    _ => {
                        let s = DrydenStep::new(v_fps, dt_s * v_fps / *scale_v_ft);
                        *step = Some(s);
                        s
                    }
                };
                while self.next_tick <= k {
                    let (n1, n2) = (self.normal.sample(), self.normal.sample());
                    *state = if self.next_tick == 0 {
                        // A draw from the stationary covariance [[1/2, 1/4], [1/4, 1/4]].
                        [
                            std::f64::consts::FRAC_1_SQRT_2 * n1,
                            0.25 * std::f64::consts::SQRT_2 * n1 + (0.125f64).sqrt() * n2,
                        ]
                    } else {
                        let [s1, s2] = *state;
                        [
                            st.decay * s1 + st.l11 * n1,
                            st.couple * s1 + st.decay * s2 + st.l21 * n1 + st.l22 * n2,
                        ]
                    };
                    self.next_tick += 1;
                }
                let sqrt3 = 3f64.sqrt();
                *sigma_v_fps * (sqrt3 * state[0] + (1.0 - sqrt3) * state[1])
            }
        };
        DVec3::new(
            0.0,
            self.profile.deterministic_at(k as f64 * dt_s) + turb_fps,
            0.0,
        )
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;

    fn calm() -> WindProfile {
        WindProfile::CALM
    }

    fn dryden(seed: u64) -> WindProfile {
        WindProfile {
            turbulence_model: TurbulenceModel::Dryden,
            dryden_w20_fps: W20_MODERATE_FPS,
            dryden_height_ft: 3.0,
            turbulence_seed: seed,
            ..calm()
        }
    }

    #[test]
    fn doublet_is_plus_then_minus() {
        let p = WindProfile {
            doublet_fps: 10.0,
            doublet_start_s: 1.0,
            doublet_end_s: 5.0,
            ..calm()
        };
        assert_eq!(p.deterministic_at(0.5), 0.0);
        assert_eq!(p.deterministic_at(2.0), 10.0);
        assert_eq!(p.deterministic_at(4.0), -10.0);
        assert_eq!(p.deterministic_at(5.0), 0.0);
    }

    #[test]
    fn ramp_and_gust_shapes() {
        let p = WindProfile {
            crosswind_fps: 8.0,
            crosswind_ramp_s: 4.0,
            gust_fps: 6.0,
            gust_start_s: 10.0,
            gust_length_s: 2.0,
            ..calm()
        };
        assert_eq!(p.deterministic_at(2.0), 4.0);
        assert_eq!(p.deterministic_at(8.0), 8.0);
        assert!((p.deterministic_at(11.0) - 14.0).abs() < 1e-12);
    }

    /// The discrete gust: zero before and after, peak `v_m` at mid-length, `T` long, and the
    /// same as the handbook's spatial form `(v_m/2)(1 - cos(pi x / d_m))` over `0..2 d_m`
    /// for an aircraft at constant speed (`x = V t`, `d_m = V T / 2`).
    #[test]
    fn one_cosine_gust_peak_duration_and_spatial_form() {
        let (v_m, t0, t_len) = (12.0, 3.0, 1.6);
        let p = WindProfile {
            gust_fps: v_m,
            gust_start_s: t0,
            gust_length_s: t_len,
            ..calm()
        };
        // Sampled at 1 ms: the largest value, where it occurs, and the nonzero span.
        let samples: Vec<(f64, f64)> = (0..8000)
            .map(|i| {
                let t = i as f64 * 1e-3;
                (t, p.deterministic_at(t))
            })
            .collect();
        let (t_peak, peak) = samples
            .iter()
            .copied()
            .fold((0.0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
        assert!((peak - v_m).abs() < 1e-9, "peak {peak}");
        assert!(
            (t_peak - (t0 + t_len / 2.0)).abs() < 1e-9,
            "peak at {t_peak}"
        );
        let on: Vec<f64> = samples
            .iter()
            .filter(|s| s.1 > 1e-12)
            .map(|s| s.0)
            .collect();
        let span = on.last().unwrap() - on.first().unwrap();
        assert!((span - t_len).abs() < 2.1e-3, "span {span}");
        assert_eq!(p.deterministic_at(t0 - 1e-9), 0.0);
        assert_eq!(p.deterministic_at(t0 + t_len), 0.0);
        let speed_fps = 70.0;
        let d_m = speed_fps * t_len / 2.0;
        for i in 0..=100 {
            let x = 2.0 * d_m * i as f64 / 100.0;
            let spatial = 0.5 * v_m * (1.0 - (PI * x / d_m).cos());
            let t = t0 + x / speed_fps;
            let timed = if i == 100 { 0.0 } else { p.deterministic_at(t) };
            assert!(
                (timed - spatial).abs() < 1e-9,
                "x {x}: {timed} vs {spatial}"
            );
        }
    }

    #[test]
    fn turbulence_is_reproducible_and_has_the_set_sigma() {
        let p = WindProfile {
            turbulence_model: TurbulenceModel::GaussMarkov,
            turbulence_sigma_fps: 3.0,
            turbulence_time_constant_s: 0.5,
            turbulence_seed: 42,
            ..calm()
        };
        let run = || {
            let mut g = WindGenerator::new(p, 0.01);
            (0..200_000)
                .map(|k| g.at_tick(k, 0.0).y)
                .collect::<Vec<_>>()
        };
        let (a, b) = (run(), run());
        assert_eq!(a, b);
        let var = a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64;
        assert!((var.sqrt() - 3.0).abs() < 0.3, "sigma {}", var.sqrt());
        let mut other = WindGenerator::new(
            WindProfile {
                turbulence_seed: 43,
                ..p
            },
            0.01,
        );
        assert_ne!(other.at_tick(10, 0.0).y, a[10]);
        // The Gauss-Markov model ignores the speed.
        let mut g = WindGenerator::new(p, 0.01);
        let fast: Vec<f64> = (0..1000).map(|k| g.at_tick(k, 300.0).y).collect();
        assert_eq!(fast[..], a[..1000]);
    }

    /// Intensities and scale lengths against the handbook formula worked by hand (calculator)
    /// for W20 = 30 kt = 50.6343 ft/s, so `sigma_w = 5.06343` ft/s:
    ///
    /// - h = 10 ft: `0.177 + 0.000823 * 10 = 0.18523`; `0.18523^0.4 = 0.509430`,
    ///   `0.18523^1.2 = 0.132207`; `sigma_v = 5.06343 / 0.509430 = 9.9394` ft/s,
    ///   `L_v = 10 / 0.132207 = 75.639` ft.
    /// - h = 100 ft: `0.177 + 0.0823 = 0.2593`; `0.2593^0.4 = 0.582802`,
    ///   `0.2593^1.2 = 0.197953`; `sigma_v = 8.6881` ft/s, `L_v = 505.17` ft.
    /// - h = 3 ft is floored to 10 ft; h = 1000 ft gives `0.177 + 0.823 = 1`, so
    ///   `sigma_v = sigma_w` and `L_v = 1000` ft.
    #[test]
    fn dryden_intensity_and_scale_length_match_the_handbook_at_10_and_100_ft() {
        let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * b.abs();
        assert!(close(W20_MODERATE_FPS, 50.6343, 1e-5));
        assert!(close(W20_LIGHT_FPS, 25.3171, 1e-5));
        assert!(close(W20_SEVERE_FPS, 75.9514, 1e-5));
        for (h, sigma_v, l_v) in [
            (10.0, 9.9394, 75.639),
            (100.0, 8.6881, 505.17),
            (3.0, 9.9394, 75.639),
            (1000.0, 5.06343, 1000.0),
        ] {
            let d = DrydenLowAltitude::new(W20_MODERATE_FPS, h);
            assert!(close(d.sigma_w_fps, 5.06343, 1e-5), "h {h}: {d:?}");
            assert!(close(d.sigma_v_fps, sigma_v, 1e-4), "h {h}: {d:?}");
            assert!(close(d.sigma_u_fps, sigma_v, 1e-4), "h {h}: {d:?}");
            assert!(close(d.scale_v_ft, l_v, 1e-4), "h {h}: {d:?}");
            assert!(close(d.scale_u_ft, l_v, 1e-4), "h {h}: {d:?}");
            assert_eq!(d.scale_w_ft, h.max(10.0));
        }
        assert_eq!(DrydenLowAltitude::new(50.0, f64::NAN).height_ft, 10.0);
    }

    /// Same seed and speeds: the same series; another seed: another series.
    #[test]
    fn dryden_is_reproducible_and_the_seed_matters() {
        let run = |seed| {
            let mut g = WindGenerator::new(dryden(seed), 0.001);
            (0..20_000)
                .map(|k| g.at_tick(k, 40.0 + 0.002 * k as f64).y)
                .collect::<Vec<_>>()
        };
        let (a, b, c) = (run(7), run(7), run(8));
        assert_eq!(a, b);
        assert!(a.iter().all(|x| x.is_finite()));
        let differ = a.iter().zip(&c).filter(|(x, y)| x != y).count();
        assert_eq!(differ, a.len());
    }

    /// Below W20 (and for a speed that is not a number) the frozen field moves at W20.
    #[test]
    fn dryden_speed_is_floored_at_w20() {
        let run = |speed: f64| {
            let mut g = WindGenerator::new(dryden(3), 0.001);
            (0..5000).map(|k| g.at_tick(k, speed).y).collect::<Vec<_>>()
        };
        let at_w20 = run(W20_MODERATE_FPS);
        assert_eq!(run(0.0), at_w20);
        assert_eq!(run(f64::NAN), at_w20);
        assert_eq!(run(f64::INFINITY), at_w20);
        assert_ne!(run(W20_MODERATE_FPS + 20.0), at_w20);
    }

    /// The exact step keeps the stationary covariance `P = [[1/2, 1/4], [1/4, 1/4]]`:
    /// `Phi P Phi^T + L L^T = P` for steps from far below to far above the correlation time.
    #[test]
    fn dryden_step_preserves_the_stationary_covariance() {
        for r in [1e-7, 1e-5, 1.3e-3, 0.1, 0.249, 0.251, 1.0, 7.0, 1e4] {
            let s = DrydenStep::new(1.0, r);
            let phi = [[s.decay, 0.0], [s.couple, s.decay]];
            let l = [[s.l11, 0.0], [s.l21, s.l22]];
            let p = [[0.5, 0.25], [0.25, 0.25]];
            for i in 0..2 {
                for j in 0..2 {
                    let mut x = 0.0;
                    for a in 0..2 {
                        for b in 0..2 {
                            x += phi[i][a] * p[a][b] * phi[j][b];
                        }
                        x += l[i][a] * l[j][a];
                    }
                    assert!((x - p[i][j]).abs() < 1e-14, "r {r} [{i}][{j}]: {x}");
                }
            }
            // The noise enters a step in proportion to its length: l22^2 ~ (2r)^3/96.
            if r <= 1e-3 {
                let want = (2.0 * r).powi(3) / 96.0;
                assert!((s.l22 * s.l22 - want).abs() < 4.0 * r * want, "r {r}");
            }
        }
    }

    /// The tail series (small x) and the direct form agree where they meet, and the limits hold.
    #[test]
    fn exp_tails_series_meets_the_direct_form() {
        for x in [0.3, 0.45, 0.4999] {
            let e = f64::exp(-x);
            let direct = [
                1.0 - e,
                1.0 - e * (1.0 + x),
                1.0 - e * (1.0 + x + 0.5 * x * x),
            ];
            let series = exp_tails(x);
            for n in 0..3 {
                let rel = (series[n] - direct[n]).abs() / direct[n];
                assert!(rel < 1e-12, "x {x} g{n}: {} vs {}", series[n], direct[n]);
            }
        }
        assert_eq!(exp_tails(0.0), [0.0; 3]);
        assert_eq!(exp_tails(2e3), [1.0; 3]);
    }

    /// The variance is `sigma_v^2` whatever the speed does (the handbook's intensity does not
    /// depend on V), here with the speed sweeping 55..115 ft/s every 20 s.
    #[test]
    fn dryden_variance_holds_at_a_varying_speed() {
        let p = dryden(11);
        let sigma = DrydenLowAltitude::new(p.dryden_w20_fps, 10.0).sigma_v_fps;
        let mut g = WindGenerator::new(p, 0.001);
        let n = 4_000_000u64;
        let mut sum2 = 0.0;
        for k in 0..n {
            let v = 85.0 + 30.0 * (TAU * k as f64 * 1e-3 / 20.0).sin();
            sum2 += g.at_tick(k, v).y.powi(2);
        }
        let ratio = sum2 / n as f64 / (sigma * sigma);
        eprintln!("variance / sigma_v^2 at a sweeping speed: {ratio:.4}");
        assert!((ratio - 1.0).abs() < 0.05, "variance / sigma_v^2 = {ratio}");
    }

    #[test]
    fn check_refuses_parameters_of_the_wrong_model() {
        assert_eq!(calm().check(), Ok(()));
        assert_eq!(dryden(1).check(), Ok(()));
        let gm = WindProfile {
            turbulence_model: TurbulenceModel::GaussMarkov,
            turbulence_sigma_fps: 2.0,
            turbulence_time_constant_s: 0.4,
            turbulence_seed: 5,
            ..calm()
        };
        assert_eq!(gm.check(), Ok(()));
        let key = |p: WindProfile| p.check().unwrap_err().key;
        assert_eq!(
            key(WindProfile {
                dryden_w20_fps: 0.0,
                ..dryden(1)
            }),
            "dryden_w20_fps"
        );
        assert_eq!(
            key(WindProfile {
                turbulence_sigma_fps: 1.0,
                ..dryden(1)
            }),
            "turbulence_sigma_fps"
        );
        assert_eq!(
            key(WindProfile {
                turbulence_time_constant_s: 0.0,
                ..gm
            }),
            "turbulence_time_constant_s"
        );
        assert_eq!(
            key(WindProfile {
                dryden_height_ft: 50.0,
                ..gm
            }),
            "dryden_height_ft"
        );
        assert_eq!(
            key(WindProfile {
                turbulence_seed: 9,
                ..calm()
            }),
            "turbulence_seed"
        );
        assert_eq!(
            key(WindProfile {
                turbulence_sigma_fps: 2.0,
                ..calm()
            }),
            "turbulence_sigma_fps"
        );
        let e = WindProfile {
            dryden_w20_fps: 0.0,
            ..dryden(1)
        }
        .check()
        .unwrap_err();
        assert!(
            e.problem.contains("positive") && e.problem.contains("dryden"),
            "{e}"
        );
    }
}
