//! Wind profiles keyed to plant time: steady crosswind with a ramp, side-wind doublet,
//! 1-cosine gust and seeded, reproducible turbulence. Runway frame, ft/s (y right).

use glam::DVec3;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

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
    /// 1-cosine lateral gust peak, ft/s.
    pub gust_fps: f64,
    /// Gust start, s.
    pub gust_start_s: f64,
    /// Gust length, s.
    pub gust_length_s: f64,
    /// Lateral turbulence standard deviation, ft/s (0 = none).
    pub turbulence_sigma_fps: f64,
    /// Turbulence correlation time, s (first-order Gauss-Markov).
    pub turbulence_time_constant_s: f64,
    /// Turbulence seed; the same seed gives the same wind sequence.
    pub turbulence_seed: u64,
}

impl WindProfile {
    /// The deterministic part (everything but turbulence) at time `t_s`.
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
            y += 0.5 * self.gust_fps * (1.0 - (std::f64::consts::TAU * phase).cos());
        }
        y
    }
}

/// A wind generator advanced tick by tick: wind at tick `k` is a pure function of the
/// profile, `dt_s` and `k`, provided ticks are asked for in increasing order.
#[derive(Debug, Clone)]
pub struct WindGenerator {
    profile: WindProfile,
    dt_s: f64,
    rng: ChaCha8Rng,
    next_tick: u64,
    turb: f64,
    spare: Option<f64>,
}

impl WindGenerator {
    /// A generator for `profile` at step `dt_s`.
    pub fn new(profile: WindProfile, dt_s: f64) -> Self {
        WindGenerator {
            rng: ChaCha8Rng::seed_from_u64(profile.turbulence_seed),
            profile,
            dt_s,
            next_tick: 0,
            turb: 0.0,
            spare: None,
        }
    }

    fn normal(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        // Box-Muller on two uniforms in (0, 1].
        let u1 = ((self.rng.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
        let u2 = (self.rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }

    /// The wind at tick `k` (runway frame, ft/s). Asking for an earlier tick than the
    /// last returns the turbulence state of the latest one.
    pub fn at_tick(&mut self, k: u64) -> DVec3 {
        let p = self.profile;
        if p.turbulence_sigma_fps > 0.0 && p.turbulence_time_constant_s > 0.0 {
            let a = (-self.dt_s / p.turbulence_time_constant_s).exp();
            let b = p.turbulence_sigma_fps * (1.0 - a * a).sqrt();
            while self.next_tick <= k {
                let n = self.normal();
                self.turb = if self.next_tick == 0 {
                    p.turbulence_sigma_fps * n
                } else {
                    a * self.turb + b * n
                };
                self.next_tick += 1;
            }
        }
        DVec3::new(
            0.0,
            p.deterministic_at(k as f64 * self.dt_s) + self.turb,
            0.0,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn calm() -> WindProfile {
        WindProfile {
            crosswind_fps: 0.0,
            crosswind_ramp_s: 0.0,
            doublet_fps: 0.0,
            doublet_start_s: 0.0,
            doublet_end_s: 0.0,
            gust_fps: 0.0,
            gust_start_s: 0.0,
            gust_length_s: 0.0,
            turbulence_sigma_fps: 0.0,
            turbulence_time_constant_s: 0.0,
            turbulence_seed: 0,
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

    #[test]
    fn turbulence_is_reproducible_and_has_the_set_sigma() {
        let p = WindProfile {
            turbulence_sigma_fps: 3.0,
            turbulence_time_constant_s: 0.5,
            turbulence_seed: 42,
            ..calm()
        };
        let run = || {
            let mut g = WindGenerator::new(p, 0.01);
            (0..200_000).map(|k| g.at_tick(k).y).collect::<Vec<_>>()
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
        assert_ne!(other.at_tick(10).y, a[10]);
    }
}
