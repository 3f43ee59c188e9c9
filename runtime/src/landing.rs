//! The summary of a landing: where and how hard it touched down, how long the nose took to come
//! down, where it stopped, how far it strayed and whether it left the runway, and the largest
//! strut and spin-up loads of the touchdown.

use plant::aircraft::GearRole;
use plant::dynamics::Plant;
use serde::Serialize;

/// How long after the first main-wheel contact the touchdown's strut loads are watched, s: the
/// impact is over well within it.
pub const TOUCHDOWN_WINDOW_S: f64 = 3.0;

/// How long after the first main-wheel contact the wheels' spin-up is watched, s: on ice a
/// lightly loaded wheel takes seconds to spin up.
pub const SPIN_UP_WINDOW_S: f64 = 30.0;

/// Fraction of the ground speed a main wheel's rim speed must reach to count as spun up.
pub const SPUN_UP_FRACTION: f64 = 0.98;

/// What a landing did (`summary.json`'s `landing`; runs that start at touchdown only).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct LandingSummary {
    /// The c.g.'s distance along the runway at the first main-wheel contact, ft.
    pub touchdown_x_ft: Option<f64>,
    /// Time of the first main-wheel contact, s.
    pub touchdown_time_s: Option<f64>,
    /// From the first main-wheel contact to the first load on a nose or tail unit, s.
    pub time_to_nose_down_s: Option<f64>,
    /// Distance along the runway from touchdown to where the aircraft came to rest, ft (`None`
    /// if it was still moving at the end).
    pub stop_distance_ft: Option<f64>,
    /// The c.g.'s distance along the runway where it came to rest, ft.
    pub stop_x_ft: Option<f64>,
    /// Largest |lateral offset| of the c.g. after touchdown, ft, with its sign.
    pub peak_offset_ft: f64,
    /// Where along the runway the c.g. first passed half the runway width, ft.
    pub veer_off_x_ft: Option<f64>,
    /// When it did, s.
    pub veer_off_time_s: Option<f64>,
    /// Largest load on one main-gear unit in the 3 s after the first contact
    /// ([`TOUCHDOWN_WINDOW_S`]), lbf.
    pub peak_strut_load_lbf: f64,
    /// The same over the aircraft's weight.
    pub peak_strut_load_per_weight: f64,
    /// Largest spin-up drag on one main-gear wheel (before it has spun up), lbf (`None` under a
    /// law whose wheels do not spin: `paper`, `jsbsim`).
    pub peak_spin_up_load_lbf: Option<f64>,
    /// Time from the first main-wheel contact until every main wheel had spun up (its rim speed
    /// at [`SPUN_UP_FRACTION`] of the ground speed), s; `None` if one had not within
    /// [`SPIN_UP_WINDOW_S`] or the wheels do not spin.
    pub spin_up_time_s: Option<f64>,
}

/// Follows a run that starts at touchdown and forms its [`LandingSummary`].
#[derive(Debug, Clone)]
pub struct LandingTracker {
    s: LandingSummary,
    half_width_ft: f64,
    weight_lbf: f64,
    mains: Vec<usize>,
    others: Vec<usize>,
    radius_ft: Vec<Option<f64>>,
    /// Whether any unit has a spinning wheel (the spin-up is watched at all).
    any_wheel: bool,
    /// The main units with a spinning wheel, whose spin-up ends the watch.
    spinning_mains: Vec<usize>,
    spun: Vec<bool>,
}

impl LandingTracker {
    /// A tracker for `plant`, at its touchdown, on a runway `width_ft` wide.
    pub fn new(plant: &Plant, width_ft: f64) -> Self {
        let ac = plant.aircraft();
        let role = |want: bool| -> Vec<usize> {
            ac.gear
                .iter()
                .enumerate()
                .filter(|(_, g)| (g.role == GearRole::Main) == want)
                .map(|(i, _)| i)
                .collect()
        };
        let radius_ft: Vec<Option<f64>> = ac
            .gear
            .iter()
            .map(|g| g.wheel.map(|w| w.radius_ft))
            .collect();
        let mains = role(true);
        let spinning_mains = mains
            .iter()
            .copied()
            .filter(|&i| radius_ft[i].is_some())
            .collect();
        LandingTracker {
            s: LandingSummary::default(),
            half_width_ft: 0.5 * width_ft,
            weight_lbf: ac.mass.mass_slug * plant::units::G_FPS2,
            mains,
            others: role(false),
            any_wheel: radius_ft.iter().any(|r| r.is_some()),
            spinning_mains,
            radius_ft,
            spun: vec![false; ac.gear.len()],
        }
    }

    /// Takes in the state at the start of a step (time `t_s`). Evaluates the wheels' loads only
    /// while the touchdown's loads or the nose's lowering are still being watched.
    pub fn observe(&mut self, plant: &Plant, t_s: f64) {
        let x = plant.state.pos_ft.x;
        let y = plant.state.pos_ft.y;
        let down = self.s.touchdown_time_s;
        let spinning = self.s.spin_up_time_s.is_none()
            && self.any_wheel
            && down.is_none_or(|t0| t_s - t0 <= SPIN_UP_WINDOW_S);
        let in_window = down.is_none_or(|t0| t_s - t0 <= TOUCHDOWN_WINDOW_S);
        if in_window || spinning || self.s.time_to_nose_down_s.is_none() {
            let out = plant.wheel_outputs();
            if down.is_none() && self.mains.iter().any(|&i| out[i].fz_lbf > 0.0) {
                self.s.touchdown_time_s = Some(t_s);
                self.s.touchdown_x_ft = Some(x);
            }
            if let Some(t0) = self.s.touchdown_time_s {
                if self.s.time_to_nose_down_s.is_none()
                    && self.others.iter().any(|&i| out[i].fz_lbf > 0.0)
                {
                    self.s.time_to_nose_down_s = Some(t_s - t0);
                }
                if t_s - t0 <= SPIN_UP_WINDOW_S {
                    let u = plant.ground_velocity_fps().truncate().length();
                    for &i in &self.mains {
                        let o = &out[i];
                        if t_s - t0 <= TOUCHDOWN_WINDOW_S {
                            self.s.peak_strut_load_lbf = self.s.peak_strut_load_lbf.max(o.fz_lbf);
                        }
                        if let Some(r) = self.radius_ft[i]
                            && !self.spun[i]
                        {
                            if o.fz_lbf > 0.0 {
                                let peak = self.s.peak_spin_up_load_lbf.get_or_insert(0.0);
                                *peak = peak.max(o.fx_lbf.abs());
                            }
                            if o.omega_radps * r >= SPUN_UP_FRACTION * u {
                                self.spun[i] = true;
                            }
                        }
                    }
                    if self.s.spin_up_time_s.is_none()
                        && !self.spinning_mains.is_empty()
                        && self.spinning_mains.iter().all(|&i| self.spun[i])
                    {
                        self.s.spin_up_time_s = Some(t_s - t0);
                    }
                }
            }
        }
        if self.s.touchdown_time_s.is_some() {
            if y.abs() > self.s.peak_offset_ft.abs() {
                self.s.peak_offset_ft = y;
            }
            if y.abs() > self.half_width_ft && self.s.veer_off_x_ft.is_none() {
                self.s.veer_off_x_ft = Some(x);
                self.s.veer_off_time_s = Some(t_s);
            }
        }
    }

    /// The summary so far; `at_rest` whether the aircraft has come to rest for good.
    pub fn summary(&self, plant: &Plant, at_rest: bool) -> LandingSummary {
        let mut s = self.s.clone();
        s.peak_strut_load_per_weight = s.peak_strut_load_lbf / self.weight_lbf;
        if at_rest && let Some(x0) = s.touchdown_x_ft {
            let x = plant.state.pos_ft.x;
            s.stop_x_ft = Some(x);
            s.stop_distance_ft = Some(x - x0);
        }
        s
    }
}
