//! The centerline loop closed by the human operator, linearized: its crossover frequency,
//! phase margin and delay margin.
//!
//! Plant: the lateral model `(v, r)` (`x' = A x + b rudder`, from the plant's linearization)
//! with the heading `psi' = r` and the lateral offset `y' = U psi + v` (small heading). Pilot:
//! the rudder law's demand `e = k_y y + k_psi psi + k_r r` through
//! `H(s) = (T_L s + 1) / (T_I s + 1) / (T_N s + 1) e^(-tau s)`. Positive rudder yaws the nose
//! left, so the loop gain broken at the rudder is `L(s) = -H(s) c^T (sI - A)^(-1) b`.
//!
//! The delay enters only as the phase `-w tau` of `e^(-j w tau)` (no Pade approximant). The
//! margins are exact for the linear loop: with the delay-free loop stable (its closed-loop
//! eigenvalues, a rational system, are checked), a root reaches the imaginary axis first at a
//! crossover `|L(j w_c)| = 1` when the delay reaches `PM_0(w_c) / w_c` (`PM_0` the phase margin
//! without delay); the smallest of these over all crossovers is the critical delay.
//!
//! The tick: the law samples the state and its command is held over the next tick, an extra
//! delay of half a tick at low frequency; the effective delay is `n dt + dt / 2` with `n` the
//! delay line's ticks, and the critical `delay_s` reported is the critical effective delay
//! less `dt / 2`.

use nalgebra::{Complex, DMatrix};
use plant::linear::{Root, eigenvalues_n};
use serde::Serialize;

use crate::config::{HumanConfig, RudderLoop};
use crate::human::delay_ticks;

/// The linearized centerline loop.
#[derive(Debug, Clone, PartialEq)]
pub struct CenterlineLoop {
    /// `d(v_dot, r_dot)/d(v, r)`, row-major.
    pub a: [[f64; 2]; 2],
    /// `d(v_dot, r_dot)/d(rudder)`.
    pub b: [f64; 2],
    /// Speed, ft/s.
    pub speed_fps: f64,
    /// Rudder per lateral offset, rad/ft.
    pub k_offset_rad_per_ft: f64,
    /// Rudder per heading, rad/rad.
    pub k_heading_rad_per_rad: f64,
    /// Rudder per yaw rate, rad per rad/s.
    pub k_yaw_rate_rad_per_rps: f64,
    /// Lead `T_L`, s.
    pub lead_s: f64,
    /// Lag `T_I`, s.
    pub lag_s: f64,
    /// Neuromuscular lag `T_N`, s.
    pub neuromuscular_lag_s: f64,
    /// Effective delay (the delay line's ticks plus half a tick), s.
    pub delay_s: f64,
    /// Half a tick, s (the hold of the command over its tick).
    pub hold_s: f64,
}

/// One crossover of `|L(jw)| = 1`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Crossover {
    /// Frequency, rad/s.
    pub frequency_rad_per_s: f64,
    /// Phase margin with the pilot's delay, deg.
    pub phase_margin_deg: f64,
    /// Phase margin of the delay-free loop, deg, in (0, 360].
    pub phase_margin_no_delay_deg: f64,
    /// Effective delay at which this crossover becomes a root on the imaginary axis, s.
    pub critical_delay_s: f64,
}

/// The margins of the loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Margins {
    /// Every crossover, ascending in frequency.
    pub crossovers: Vec<Crossover>,
    /// Closed-loop eigenvalues of the delay-free loop (plant and pilot dynamics).
    pub roots_no_delay: Vec<Root>,
    /// Whether the delay-free loop is stable (every root in the open left half plane).
    pub stable_no_delay: bool,
    /// The crossover that sets the critical delay (the smallest one), if any.
    pub governing: Option<Crossover>,
    /// Effective delay of the pilot (`delay_s` on the tick plus half a tick), s.
    pub effective_delay_s: f64,
    /// Delay margin: critical effective delay less the pilot's effective delay, s.
    pub delay_margin_s: Option<f64>,
    /// The pilot-file `delay_s` at which the loop loses stability (critical effective delay
    /// less half a tick), s.
    pub critical_pilot_delay_s: Option<f64>,
}

/// Why the margins cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MarginError {
    /// A pure lead without a neuromuscular lag is not proper.
    #[error("a pure lead (lag_s = 0, lead_s > 0) needs neuromuscular_lag_s > 0 for the loop")]
    ImproperPilot,
}

impl CenterlineLoop {
    /// The loop of the rudder law `r` flown by `h` at a tick of `dt_s`, about a plant `(a, b)`
    /// at `speed_fps`.
    pub fn new(
        a: [[f64; 2]; 2],
        b: [f64; 2],
        speed_fps: f64,
        r: &RudderLoop,
        h: &HumanConfig,
        dt_s: f64,
    ) -> Self {
        CenterlineLoop {
            a,
            b,
            speed_fps,
            k_offset_rad_per_ft: r.k_offset_rad_per_ft,
            k_heading_rad_per_rad: r.k_heading_rad_per_rad,
            k_yaw_rate_rad_per_rps: r.k_yaw_rate_rad_per_rps,
            lead_s: h.rudder_lead_s,
            lag_s: h.rudder_lag_s,
            neuromuscular_lag_s: h.neuromuscular_lag_s,
            delay_s: delay_ticks(h.delay_s, dt_s) as f64 * dt_s + 0.5 * dt_s,
            hold_s: 0.5 * dt_s,
        }
    }

    /// `c^T (jw - A)^(-1) b`: the law's demand per rudder, through the plant.
    fn plant_response(&self, w: f64) -> Complex<f64> {
        let s = Complex::new(0.0, w);
        let [[a00, a01], [a10, a11]] = self.a;
        let det = (s - a00) * (s - a11) - a01 * a10;
        // (sI - A)^(-1) b by the adjugate.
        let v = ((s - a11) * self.b[0] + a01 * self.b[1]) / det;
        let r = (a10 * self.b[0] + (s - a00) * self.b[1]) / det;
        let psi = r / s;
        let y = (psi * self.speed_fps + v) / s;
        y * self.k_offset_rad_per_ft
            + psi * self.k_heading_rad_per_rad
            + r * self.k_yaw_rate_rad_per_rps
    }

    /// The pilot's rational part `(T_L s + 1) / (T_I s + 1) / (T_N s + 1)`.
    fn pilot_rational(&self, w: f64) -> Complex<f64> {
        let s = Complex::new(0.0, w);
        (s * self.lead_s + 1.0) / ((s * self.lag_s + 1.0) * (s * self.neuromuscular_lag_s + 1.0))
    }

    /// The loop gain `L(jw)` with the delay as the phase `e^(-j w tau)`.
    pub fn loop_gain(&self, w: f64) -> Complex<f64> {
        self.loop_gain_no_delay(w) * Complex::from_polar(1.0, -w * self.delay_s)
    }

    /// The delay-free loop gain.
    pub fn loop_gain_no_delay(&self, w: f64) -> Complex<f64> {
        -self.pilot_rational(w) * self.plant_response(w)
    }

    /// Closed-loop matrix of the delay-free loop over `(v, r, psi, y, pilot states)`.
    pub fn closed_loop_no_delay(&self) -> Result<DMatrix<f64>, MarginError> {
        let (tl, ti, tn) = (self.lead_s, self.lag_s, self.neuromuscular_lag_s);
        // Pilot from the demand e to the rudder: p' = Ap p + Bp e, u = Cp p + Dp e.
        let (ap, bp, cp, dp): (Vec<Vec<f64>>, Vec<f64>, Vec<f64>, f64) =
            match (ti > 0.0, tl > 0.0, tn > 0.0) {
                (true, _, true) => {
                    let rho = tl / ti;
                    (
                        vec![vec![-1.0 / ti, 0.0], vec![(1.0 - rho) / tn, -1.0 / tn]],
                        vec![1.0 / ti, rho / tn],
                        vec![0.0, 1.0],
                        0.0,
                    )
                }
                (true, _, false) => {
                    let rho = tl / ti;
                    (vec![vec![-1.0 / ti]], vec![1.0 / ti], vec![1.0 - rho], rho)
                }
                // (T_L s + 1) / (T_N s + 1) = T_L / T_N + (1 - T_L / T_N) / (T_N s + 1).
                (false, _, true) => (
                    vec![vec![-1.0 / tn]],
                    vec![(1.0 - tl / tn) / tn],
                    vec![1.0],
                    tl / tn,
                ),
                (false, false, false) => (vec![], vec![], vec![], 1.0),
                (false, true, false) => return Err(MarginError::ImproperPilot),
            };
        let k = ap.len();
        let n = 4 + k;
        let c = [
            0.0,
            self.k_yaw_rate_rad_per_rps,
            self.k_heading_rad_per_rad,
            self.k_offset_rad_per_ft,
        ];
        let mut m = DMatrix::<f64>::zeros(n, n);
        let [[a00, a01], [a10, a11]] = self.a;
        m[(0, 0)] = a00;
        m[(0, 1)] = a01;
        m[(1, 0)] = a10;
        m[(1, 1)] = a11;
        m[(2, 1)] = 1.0;
        m[(3, 0)] = 1.0;
        m[(3, 2)] = self.speed_fps;
        for row in 0..2 {
            for (col, cj) in c.iter().enumerate() {
                m[(row, col)] += self.b[row] * dp * cj;
            }
            for j in 0..k {
                m[(row, 4 + j)] += self.b[row] * cp[j];
            }
        }
        for i in 0..k {
            for (col, cj) in c.iter().enumerate() {
                m[(4 + i, col)] = bp[i] * cj;
            }
            for j in 0..k {
                m[(4 + i, 4 + j)] = ap[i][j];
            }
        }
        Ok(m)
    }

    /// Crossovers, phase margins and the delay margin.
    pub fn margins(&self) -> Result<Margins, MarginError> {
        let roots = eigenvalues_n(&self.closed_loop_no_delay()?);
        let stable = roots.iter().all(|r| r.re < 0.0);
        // |L| - 1 on a log grid from 1e-3 to 1e4 rad/s, crossings refined by bisection.
        let g = |w: f64| self.loop_gain_no_delay(w).norm().ln();
        let (lo, hi, n) = (1e-3f64.ln(), 1e4f64.ln(), 20_000);
        let w_at = |i: usize| (lo + (hi - lo) * i as f64 / n as f64).exp();
        let mut crossovers = Vec::new();
        let mut prev = g(w_at(0));
        for i in 1..=n {
            let cur = g(w_at(i));
            if (prev > 0.0) != (cur > 0.0) {
                let (mut a, mut b) = (w_at(i - 1), w_at(i));
                let sa = prev > 0.0;
                for _ in 0..100 {
                    let mid = (a * b).sqrt();
                    if (g(mid) > 0.0) == sa {
                        a = mid;
                    } else {
                        b = mid;
                    }
                }
                let wc = (a * b).sqrt();
                let pm0 = std::f64::consts::PI + self.loop_gain_no_delay(wc).arg();
                // Into (0, 2 pi]: the delay only takes phase away.
                let pm0 = pm0.rem_euclid(std::f64::consts::TAU);
                let pm0 = if pm0 == 0.0 {
                    std::f64::consts::TAU
                } else {
                    pm0
                };
                crossovers.push(Crossover {
                    frequency_rad_per_s: wc,
                    phase_margin_deg: (pm0 - wc * self.delay_s).to_degrees(),
                    phase_margin_no_delay_deg: pm0.to_degrees(),
                    critical_delay_s: pm0 / wc,
                });
            }
            prev = cur;
        }
        let governing = if stable {
            crossovers
                .iter()
                .copied()
                .min_by(|a, b| a.critical_delay_s.total_cmp(&b.critical_delay_s))
        } else {
            None
        };
        Ok(Margins {
            roots_no_delay: roots,
            stable_no_delay: stable,
            effective_delay_s: self.delay_s,
            delay_margin_s: governing.map(|c| c.critical_delay_s - self.delay_s),
            critical_pilot_delay_s: governing.map(|c| c.critical_delay_s - self.hold_s),
            governing,
            crossovers,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const B: f64 = 3.0;
    const U: f64 = 50.0;
    const K: (f64, f64, f64) = (0.02, 4.0, 2.0);

    /// A plant whose rudder only drives the yaw rate, `r' = -B u` (a damped `v` that the
    /// rudder does not reach), so with `y' = U psi` the loop is, by hand,
    /// `L(s) = B (k_r s^2 + k_psi s + k_y U) / s^3`.
    fn triple_integrator(h: &HumanConfig) -> CenterlineLoop {
        let rudder = RudderLoop {
            centerline: true,
            locked_deg: 0.0,
            k_offset_rad_per_ft: K.0,
            k_heading_rad_per_rad: K.1,
            k_yaw_rate_rad_per_rps: K.2,
        };
        CenterlineLoop::new([[-1.0, 0.0], [0.0, 0.0]], [0.0, -B], U, &rudder, h, 0.001)
    }

    /// `(|L|, PM_0 in deg)` of the hand-written loop at `w`, times the pilot's `1/(T_N jw + 1)`.
    fn by_hand(w: f64, tn: f64) -> (f64, f64) {
        let (ky, kpsi, kr) = K;
        let (re, im) = (ky * U - kr * w * w, kpsi * w);
        let mag = B * re.hypot(im) / w.powi(3) / (1.0 + (w * tn).powi(2)).sqrt();
        // arg L = arg N + 90 deg - atan(w T_N); PM_0 = 180 deg + arg L.
        let pm =
            (im.atan2(re).to_degrees() + 270.0 - (w * tn).atan().to_degrees()).rem_euclid(360.0);
        (mag, pm)
    }

    #[test]
    fn the_crossover_and_margins_are_the_hand_derived_loop_s() {
        for tn in [0.0, 0.1] {
            let h = HumanConfig {
                delay_s: 0.1,
                neuromuscular_lag_s: tn,
                ..HumanConfig::default()
            };
            let m = triple_integrator(&h).margins().unwrap();
            // Routh on s^3 + B k_r s^2 + B k_psi s + B k_y U (no lag): 6 * 12 > 3, stable.
            assert!(m.stable_no_delay, "{m:?}");
            assert_eq!(m.crossovers.len(), 1, "{m:?}");
            let c = m.crossovers[0];
            let w = c.frequency_rad_per_s;
            let (mag, pm) = by_hand(w, tn);
            assert!((mag - 1.0).abs() < 1e-9, "|L| = {mag}");
            assert!(
                (c.phase_margin_no_delay_deg - pm).abs() < 1e-7,
                "{c:?} vs {pm}"
            );
            // 100 ticks plus half a tick.
            let tau = 0.1005;
            assert!((c.phase_margin_deg - (pm - (w * tau).to_degrees())).abs() < 1e-7);
            assert!((c.critical_delay_s - pm.to_radians() / w).abs() < 1e-12);
            assert!((m.delay_margin_s.unwrap() - (pm.to_radians() / w - tau)).abs() < 1e-12);
            assert!(
                (m.critical_pilot_delay_s.unwrap() - (pm.to_radians() / w - 0.0005)).abs() < 1e-12
            );
        }
    }

    #[test]
    fn a_lead_matching_the_neuromuscular_lag_gives_its_phase_back() {
        let plain = triple_integrator(&HumanConfig::default())
            .margins()
            .unwrap();
        let cancelled = triple_integrator(&HumanConfig {
            neuromuscular_lag_s: 0.1,
            rudder_lead_s: 0.1,
            ..HumanConfig::default()
        })
        .margins()
        .unwrap();
        let (a, b) = (plain.crossovers[0], cancelled.crossovers[0]);
        assert!((a.frequency_rad_per_s - b.frequency_rad_per_s).abs() < 1e-9);
        assert!((a.phase_margin_no_delay_deg - b.phase_margin_no_delay_deg).abs() < 1e-7);
        // One more closed-loop root: the pilot's own (cancelled) pole at -1/T_N.
        assert_eq!(
            cancelled.roots_no_delay.len(),
            plain.roots_no_delay.len() + 1
        );
        assert!(
            cancelled
                .roots_no_delay
                .iter()
                .any(|r| (r.re + 10.0).abs() < 1e-6 && r.im.abs() < 1e-6)
        );
    }

    #[test]
    fn a_pure_lead_without_a_neuromuscular_lag_is_refused() {
        let l = triple_integrator(&HumanConfig {
            rudder_lead_s: 0.2,
            ..HumanConfig::default()
        });
        assert_eq!(l.margins(), Err(MarginError::ImproperPilot));
    }
}
