//! The nonlinear 6-DOF airframe on its wheels: state, derivative and fixed-step RK4.
//!
//! Pure and deterministic: no I/O, no clock, no allocation in [`Plant::step`].
//! Axes: runway frame x along the centerline, y right, z down (ground at z = 0); body X
//! forward, Y right, Z down, origin at the c.g.

use glam::{DMat3, DQuat, DVec2, DVec3, EulerRot};

use crate::aero::{self, AeroExtras};
use crate::aircraft::{Aircraft, GearRole, MAX_GEAR, Mount};
use crate::autobrake::{AutobrakeInputs, AutobrakeState};
use crate::contact::{ContactInputs, GearData, WheelCommand};
use crate::controls::{ClampedFields, Controls};
use crate::engine::{self, EngineCommand, EngineState, MAX_ENGINES};
use crate::failures::{Failures, free_nose_mount};
use crate::fastmath;
use crate::spoilers::SpoilerInputs;
use crate::state::{State, WheelOutput, wrap_pi};
use crate::surface::Runway;
use crate::tire::V_REG_FPS;
use crate::touchdown::{Touchdown, TouchdownError};
use crate::units::G_FPS2;
use crate::wheel::{LOCK_DAMPING_RAMP_S, WheelBrake};

/// Contact-point ground speed below which a wheel counts as at rest, ft/s: well below the
/// speeds where static friction starts to act ([`crate::contact::STICK_FULL_FPS`]) and above
/// the tread's vibration under turbulence at a standstill (about 0.005 ft/s).
pub const REST_SPEED_FPS: f64 = 0.05;

/// Why a plant cannot be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PlantError {
    /// The aircraft has more wheels than the plant supports.
    #[error("{0} gear units; at most {MAX_GEAR} are supported")]
    TooManyGear(usize),
    /// No height puts the aircraft in vertical equilibrium on its wheels.
    #[error("no wheel reaches the runway at the initial attitude, or lift exceeds weight")]
    NoEquilibrium,
    /// No pitch attitude balances the pitching moment on the gear (e.g. one gear station only).
    #[error(
        "no pitch attitude balances the pitching moment on the gear (residual {residual_ft_lbf:.3e} ft lbf at pitch {pitch_deg:.2} deg); give a pitch and set initial.settle_pitch = false"
    )]
    NoPitchBalance {
        /// Pitching moment left at the last iterate, ft lbf.
        residual_ft_lbf: f64,
        /// Pitch of the last iterate, deg.
        pitch_deg: f64,
    },
    /// A non-finite initial condition.
    #[error("initial condition `{0}` is not finite")]
    NotFinite(&'static str),
    /// The touchdown cannot be flown.
    #[error(transparent)]
    Touchdown(#[from] TouchdownError),
    /// At the touchdown attitude a unit other than a main wheel is below the main wheels.
    #[error(
        "at the touchdown attitude gear unit `{unit}` is {below_ft:.2} ft below the lowest main wheel: it would touch first"
    )]
    NotOnMains {
        /// The unit's name.
        unit: String,
        /// How far below the lowest main-gear contact point it is, ft.
        below_ft: f64,
    },
    /// The aircraft has no main-gear unit to touch down on.
    #[error("the aircraft has no main-gear unit to touch down on")]
    NoMains,
    /// A failure names an engine or gear unit the aircraft does not have.
    #[error("failure of {what} {index}: the aircraft has {count}")]
    NoSuchUnit {
        /// `engine` or `gear unit`.
        what: &'static str,
        /// The slot named.
        index: usize,
        /// How many the aircraft has.
        count: usize,
    },
}

/// Initial condition of a run (radians inside).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Initial {
    /// Ground speed of the c.g., ft/s.
    pub speed_fps: f64,
    /// Direction of motion over the runway, rad (0 = along the centerline).
    pub track_rad: f64,
    /// Body heading, rad (heading minus track is the launch yaw angle).
    pub heading_rad: f64,
    /// Lateral offset from the centerline, ft (positive right).
    pub y_ft: f64,
    /// Bank, rad.
    pub bank_rad: f64,
    /// Pitch, rad: held when `settle_pitch` is false, else the first guess.
    pub pitch_rad: f64,
    /// Solve pitch and height together so that the gear carries weight minus lift with no
    /// pitching moment (the static balance); false keeps `pitch_rad` and balances the vertical
    /// force only (an attitude the pilot holds, as for the paper's sailplane runs).
    pub settle_pitch: bool,
}

impl Initial {
    /// Rolling at `speed_fps` along the centerline (on it, aligned with it, wings level), pitch
    /// and height settled on the gear: the start most runs use, changed field by field with
    /// `Initial { heading_rad: .., ..Initial::rolling(v) }`.
    pub fn rolling(speed_fps: f64) -> Initial {
        Initial {
            speed_fps,
            track_rad: 0.0,
            heading_rad: 0.0,
            y_ft: 0.0,
            bank_rad: 0.0,
            pitch_rad: 0.0,
            settle_pitch: true,
        }
    }
}

/// The RK4 step's working states, kept between steps: a step writes only the aircraft's own
/// units of their [`MAX_GEAR`]-long arrays (the rest stay zero), where fresh states would be
/// zeroed and copied whole four times a step.
#[derive(Debug, Clone)]
struct RkScratch {
    /// The four slopes.
    k: [State; 4],
    /// The state a slope is taken at.
    x: State,
    /// Each wheel's output at the step's start.
    wheels: [WheelOutput; MAX_GEAR],
}

impl RkScratch {
    fn new() -> Box<RkScratch> {
        Box::new(RkScratch {
            k: [State::ZERO; 4],
            x: State::ZERO,
            wheels: [WheelOutput::default(); MAX_GEAR],
        })
    }
}

/// The plant: aircraft model, state, clock and inputs.
#[derive(Debug, Clone)]
pub struct Plant {
    ac: Aircraft,
    pub(crate) gear: [Option<GearData>; MAX_GEAR],
    pub(crate) n_gear: usize,
    pub(crate) inertia: DMat3,
    pub(crate) inertia_inv: DMat3,
    /// `1 / mass`, 1/slug: a multiplication in each derivative instead of three divisions.
    pub(crate) inv_mass_per_slug: f64,
    /// The integrated state.
    pub state: State,
    /// Simulated time, s.
    pub time_s: f64,
    /// Steps taken.
    pub tick: u64,
    heading_unwrapped: f64,
    heading_wrapped: f64,
    pub(crate) camber: bool,
    pub(crate) controls: Controls,
    /// What `controls` ask of each gear unit, by slot (kept with `controls`).
    pub(crate) wheel_cmd: [WheelCommand; MAX_GEAR],
    pub(crate) wind_fps: DVec3,
    pub(crate) runway: Runway,
    /// Each brush-law wheel's brake, anti-skid and lock state, by slot.
    brakes: [WheelBrake; MAX_GEAR],
    /// Whether any unit has a spinning wheel (`tire_model = "brush"`).
    pub(crate) spinning: bool,
    /// Whether the aircraft has engines, spoilers, an autobrake or a failure set: the landing's
    /// systems then run each step. Without them the step is the former one, bit for bit.
    pub(crate) systems: bool,
    /// Each engine's spool, reverser and failure state, by engine.
    engines: [EngineState; MAX_ENGINES],
    /// Ground spoilers' deployment, 0..1.
    spoiler_pos: f64,
    /// Whether the spoilers' auto-deployment has fired.
    spoilers_deployed: bool,
    /// The autobrake's loop state.
    autobrake: AutobrakeState,
    /// The pedal the autobrake sends to every braked wheel, 0..1.
    autobrake_pedal: f64,
    /// Deceleration the brakes give at full pedal at the aircraft's weight, ft/s^2 (the
    /// autobrake loop's scale).
    full_decel_fps2: f64,
    /// The failures set.
    failures: Failures,
    /// Whether every main-gear unit carried load at the last step's start.
    mains_on_ground: bool,
    /// Whether any main-gear unit carried load at the last step's start.
    any_main_on_ground: bool,
    /// The tick of the first main-wheel contact (`None` before it, or for a start on the
    /// wheels, the first tick).
    touchdown_tick: Option<u64>,
    /// The step's working states: taken by [`Plant::step`] while it runs (so that the
    /// derivative can read the plant while writing them), `Some` between steps.
    rk: Option<Box<RkScratch>>,
    /// Names this plant's parameters as they stand (the aircraft, its gear units, the mass
    /// and the runway; not the controls or the wind): a new number from [`next_params_key`]
    /// whenever any of them changes, so that [`crate::batch`] may keep them gathered into
    /// lanes between steps. A clone has its original's parameters, and its key.
    pub(crate) params_key: u64,
    /// [`crate::batch::Shape::of`] this plant and the `params_key` it was worked out for.
    shape_memo: Option<(u64, Option<crate::batch::Shape>)>,
    /// What a state message reports of the state, as the batched step worked it out for
    /// every lane at once; read only while the state is still the one it was worked out for.
    pub(crate) reported: Option<Reported>,
    /// The first steerable unit of the aircraft, if any ([`Plant::nose_wheel_steer_rad`]).
    steer_unit: Option<usize>,
}

/// The angles and the ground velocity a state message reports of one state, each the bits
/// [`Plant::bank_pitch_rad`], [`Plant::ground_velocity_fps`] and the track of
/// [`Plant::ground_sideslip_rad`] give it, and the bits of the attitude and the velocity
/// they were worked out from (they depend on nothing else).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Reported {
    pub(crate) key: [u64; 7],
    pub(crate) bank_rad: f64,
    pub(crate) pitch_rad: f64,
    pub(crate) ground_velocity_fps: DVec3,
    /// `atan2` of the ground velocity's y over its x.
    pub(crate) track_rad: f64,
}

/// What a state message reports of a plant's state ([`Plant::state_report`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateReport {
    /// Bank, rad ([`Plant::bank_pitch_rad`]).
    pub bank_rad: f64,
    /// Pitch, rad.
    pub pitch_rad: f64,
    /// Velocity of the c.g. over the runway, ft/s ([`Plant::ground_velocity_fps`]).
    pub ground_velocity_fps: DVec3,
    /// Sideslip over the ground, rad ([`Plant::ground_sideslip_rad`]).
    pub ground_sideslip_rad: f64,
}

/// The bits of a state's attitude and velocity: a [`Reported`]'s key.
pub(crate) fn reported_key(s: &State) -> [u64; 7] {
    [
        s.att.x,
        s.att.y,
        s.att.z,
        s.att.w,
        s.vel_fps.x,
        s.vel_fps.y,
        s.vel_fps.z,
    ]
    .map(f64::to_bits)
}

/// A number no plant's [`Plant::params_key`] has had.
pub(crate) fn next_params_key() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

impl Plant {
    /// Builds a plant at an initial condition on `runway`, settling the c.g. height (and,
    /// with `settle_pitch`, the pitch) so that the struts carry weight minus lift, castering
    /// wheels aligned with their motion.
    pub fn new(ac: &Aircraft, ic: &Initial, runway: &Runway) -> Result<Self, PlantError> {
        if ac.gear.len() > MAX_GEAR {
            return Err(PlantError::TooManyGear(ac.gear.len()));
        }
        for (name, v) in [
            ("speed_fps", ic.speed_fps),
            ("track", ic.track_rad),
            ("heading", ic.heading_rad),
            ("y_ft", ic.y_ft),
            ("bank", ic.bank_rad),
            ("pitch", ic.pitch_rad),
        ] {
            if !v.is_finite() {
                return Err(PlantError::NotFinite(name));
            }
        }
        let att = DQuat::from_euler(EulerRot::ZYX, ic.heading_rad, ic.pitch_rad, ic.bank_rad);
        let v_runway = DVec3::new(ic.track_rad.cos(), ic.track_rad.sin(), 0.0) * ic.speed_fps;
        let vel = att.inverse() * v_runway;
        let mut plant = Self::assemble(ac, att, vel, ic.y_ft, ic.heading_rad);
        plant.runway = *runway;
        plant.update_wheel_commands();
        plant.roll_wheels();
        plant.settle()?;
        if ic.settle_pitch {
            plant.settle_pitch(ic, v_runway)?;
        }
        // On the wheels from the start: the mains are down at tick 0.
        plant.observe_ground(&plant.wheel_outputs());
        if plant.any_main_on_ground {
            plant.touchdown_tick = Some(0);
        }
        Ok(plant)
    }

    /// Builds a plant at a touchdown on `runway` in the runway-frame wind `wind_fps` of the
    /// first instant: the lowest main-gear contact point (strut extended) on the runway, the
    /// ground velocity that flies the airspeed along the track ([`Touchdown`]), no body rates,
    /// every brush-law wheel at rest, engines at idle, reversers stowed, spoilers retracted.
    pub fn touchdown(
        ac: &Aircraft,
        td: &Touchdown,
        runway: &Runway,
        wind_fps: DVec3,
    ) -> Result<Self, PlantError> {
        if ac.gear.len() > MAX_GEAR {
            return Err(PlantError::TooManyGear(ac.gear.len()));
        }
        let v_runway = td.ground_velocity_fps(wind_fps)?;
        let att = td.attitude();
        let vel = att.inverse() * v_runway;
        let mut plant = Self::assemble(ac, att, vel, td.y_ft, td.track_rad + td.crab_rad);
        plant.runway = *runway;
        plant.wind_fps = wind_fps;
        // How far below the c.g. each contact point is (the crown's depth under it taken off).
        let depth = |g: &GearData| {
            let p = att * g.pos;
            p.z - runway.crown_ft(td.y_ft + p.y).0
        };
        let main_depth = ac
            .gear
            .iter()
            .zip(&plant.gear)
            .filter(|(g, _)| g.role == GearRole::Main)
            .filter_map(|(_, d)| d.as_ref().map(depth))
            .fold(f64::NEG_INFINITY, f64::max);
        if !main_depth.is_finite() {
            return Err(PlantError::NoMains);
        }
        for (g, d) in ac.gear.iter().zip(&plant.gear) {
            let Some(d) = d else { continue };
            let below = depth(d) - main_depth;
            if g.role != GearRole::Main && below > 0.0 {
                return Err(PlantError::NotOnMains {
                    unit: g.name.clone(),
                    below_ft: below,
                });
            }
        }
        plant.state.pos_ft.x = td.x_ft;
        plant.state.pos_ft.z = -main_depth;
        plant.update_wheel_commands();
        plant.roll_wheels();
        plant.stop_wheels();
        Ok(plant)
    }

    /// Records which main-gear units carry load in `out` (the wheel outputs at a step's
    /// start), and the tick of the first main-wheel contact.
    fn observe_ground(&mut self, out: &[WheelOutput; MAX_GEAR]) {
        let mut all = true;
        let mut any = false;
        for (g, o) in self.ac.gear.iter().zip(out) {
            if g.role == GearRole::Main {
                all &= o.fz_lbf > 0.0;
                any |= o.fz_lbf > 0.0;
            }
        }
        self.mains_on_ground = all && any;
        self.any_main_on_ground = any;
        if any && self.touchdown_tick.is_none() {
            self.touchdown_tick = Some(self.tick);
        }
    }

    /// The plant at attitude `att` and body velocity `vel` (the c.g. at height 0, `y_ft` right
    /// of the centerline), castering wheels aligned with their motion; everything else at rest.
    fn assemble(ac: &Aircraft, att: DQuat, vel: DVec3, y_ft: f64, heading_rad: f64) -> Plant {
        let mut gear = [None; MAX_GEAR];
        for (slot, g) in gear.iter_mut().zip(&ac.gear) {
            *slot = Some(GearData::new(g, ac.tire_signs));
        }
        let inertia = DMat3::from_cols(
            DVec3::new(ac.mass.ixx_slug_ft2, 0.0, -ac.mass.ixz_slug_ft2),
            DVec3::new(0.0, ac.mass.iyy_slug_ft2, 0.0),
            DVec3::new(-ac.mass.ixz_slug_ft2, 0.0, ac.mass.izz_slug_ft2),
        );
        let mut plant = Plant {
            ac: ac.clone(),
            steer_unit: ac
                .gear
                .iter()
                .position(|g| matches!(g.mount, Mount::Steerable { .. })),
            gear,
            n_gear: ac.gear.len(),
            inertia,
            inertia_inv: inertia.inverse(),
            inv_mass_per_slug: 1.0 / ac.mass.mass_slug,
            state: State {
                pos_ft: DVec3::new(0.0, y_ft, 0.0),
                att,
                vel_fps: vel,
                omega_rps: DVec3::ZERO,
                caster_rad: [0.0; MAX_GEAR],
                caster_rate_rps: [0.0; MAX_GEAR],
                stick_ft: [DVec2::ZERO; MAX_GEAR],
                wheel_omega_radps: [0.0; MAX_GEAR],
            },
            time_s: 0.0,
            tick: 0,
            heading_unwrapped: heading_rad,
            heading_wrapped: wrap_pi(heading_rad),
            camber: ac.gear.iter().any(|g| g.y_gamma_per_rad != 0.0),
            controls: Controls::default(),
            wheel_cmd: [WheelCommand::default(); MAX_GEAR],
            wind_fps: DVec3::ZERO,
            runway: Runway::of(crate::surface::Surface::Dry),
            brakes: [WheelBrake::default(); MAX_GEAR],
            spinning: ac.gear.iter().any(|g| g.wheel.is_some()),
            systems: !ac.engines.is_empty() || ac.spoilers.is_some() || ac.autobrake.is_some(),
            engines: [EngineState::default(); MAX_ENGINES],
            spoiler_pos: 0.0,
            spoilers_deployed: false,
            autobrake: AutobrakeState {
                last_speed_fps: f64::NAN,
                ..AutobrakeState::default()
            },
            autobrake_pedal: 0.0,
            full_decel_fps2: full_brake_decel_fps2(ac),
            failures: Failures::default(),
            mains_on_ground: false,
            any_main_on_ground: false,
            touchdown_tick: None,
            rk: Some(RkScratch::new()),
            params_key: next_params_key(),
            shape_memo: None,
            reported: None,
        };
        for i in 0..plant.n_gear {
            if let Some(GearData {
                pos,
                mount: Mount::Castering(c),
                ..
            }) = plant.gear[i]
            {
                let vp = vel + DVec3::ZERO.cross(pos);
                plant.state.caster_rad[i] = vp.y.atan2(vp.x).clamp(-c.stop_rad, c.stop_rad);
            }
        }
        plant
    }

    /// Puts every brush-law wheel in steady free rolling for the state's motion: spin and tread
    /// as they are after a long roll ([`Plant::with_steady_treads`]), unbraked; a wheel at rest
    /// is locked by its rolling resistance.
    fn roll_wheels(&mut self) {
        self.state = self.with_steady_treads(&self.state);
        let m = DMat3::from_quat(self.state.att);
        for i in 0..self.n_gear {
            let Some(w) = self.gear[i].as_ref().and_then(|g| g.wheel.as_ref()) else {
                continue;
            };
            let (u, _) = self.wheel_ground_velocity(&self.state, &m, i);
            let cap = w.brake.map_or(0.0, |b| b.torque_max_lbf_ft);
            let locked = u.abs() < V_REG_FPS;
            self.brakes[i] = WheelBrake {
                locked,
                lock_ramp: if locked { 1.0 } else { 0.0 },
                spin_sign: if u < 0.0 { -1.0 } else { 1.0 },
                torque_lbf_ft: 0.0,
                limit_lbf_ft: cap,
                onset_lbf_ft: cap,
                ..WheelBrake::default()
            };
            if locked {
                self.state.wheel_omega_radps[i] = 0.0;
            }
        }
    }

    /// The contact point's ground velocity along and across unit `i`'s heading at `x` (body to
    /// runway rotation `m`), ft/s, the heading as the contact takes it
    /// ([`GearData::ground_axes`]) with its caster angle or its steering command (the strut's
    /// compression left out).
    fn wheel_ground_velocity(&self, x: &State, m: &DMat3, i: usize) -> (f64, f64) {
        let Some(g) = &self.gear[i] else {
            return (0.0, 0.0);
        };
        let cmd = &self.wheel_cmd[i];
        let steer = match g.mount {
            Mount::Castering(_) => x.caster_rad[i],
            _ => cmd.steer_rad,
        };
        let Some((fwd, right)) = g.ground_axes(m, cmd, steer) else {
            return (0.0, 0.0);
        };
        let vp = *m * (x.vel_fps + x.omega_rps.cross(g.pos));
        (vp.dot(fwd), vp.dot(right))
    }

    /// Each brush-law wheel's brake, anti-skid and lock state, by slot (default for the other
    /// units).
    pub fn wheel_brakes(&self) -> &[WheelBrake; MAX_GEAR] {
        &self.brakes
    }

    /// Stops every brush-law wheel's spin and relaxes its tread: wheels that meet the runway
    /// at rest (a touchdown), unlocked so that the ground can spin them up.
    pub fn stop_wheels(&mut self) {
        for i in 0..self.n_gear {
            if self.gear[i].as_ref().is_some_and(|g| g.wheel.is_some()) {
                self.state.wheel_omega_radps[i] = 0.0;
                self.state.stick_ft[i] = DVec2::ZERO;
                self.brakes[i].locked = false;
                self.brakes[i].lock_ramp = 0.0;
                self.brakes[i].spin_sign = 1.0;
                // The slip the anti-skid saw last: a wheel at rest under a moving aircraft.
                self.brakes[i].slip_prev = 1.0;
                self.brakes[i].touchdown_protected = true;
                self.brakes[i].spun_up_s = 0.0;
            }
        }
    }

    /// `x` with every brush-law wheel's tread at its steady deflection for the motion at `x`
    /// (transient slip settled): the quasi-steady tire of the linear model.
    pub fn with_steady_treads(&self, x: &State) -> State {
        let mut y = *x;
        let m = DMat3::from_quat(x.att);
        for i in 0..self.n_gear {
            if let Some(w) = self.gear[i].as_ref().and_then(|g| g.wheel.as_ref()) {
                let (u, v) = self.wheel_ground_velocity(x, &m, i);
                y.stick_ft[i] = w.steady_tread(u, v, self.camber_bank_rad(x));
                y.wheel_omega_radps[i] = w.steady_spin(u);
            }
        }
        y
    }

    /// Each wheel's lock latch from the ground's torque at the step's start (its wheel outputs
    /// in `out`, from the step's first derivative). Returns whether a latch or a spin sign
    /// changed (the step's first derivative must then be taken again).
    fn latch_wheels(&mut self, out: &[WheelOutput; MAX_GEAR], dt_s: f64) -> bool {
        let mut changed = false;
        for (i, o) in out.iter().enumerate().take(self.n_gear) {
            let Some(w) = self.gear[i].as_ref().and_then(|g| g.wheel.as_ref()) else {
                continue;
            };
            let b = &mut self.brakes[i];
            let hold = b.torque_lbf_ft + w.mu_roll * o.fz_lbf * w.radius_ft;
            let ground = -w.radius_ft * o.fx_lbf;
            let omega = self.state.wheel_omega_radps[i];
            if b.locked {
                if ground.abs() > hold {
                    b.locked = false;
                    b.lock_ramp = 0.0;
                    b.spin_sign = ground.signum();
                    changed = true;
                } else if b.lock_ramp < 1.0 {
                    b.lock_ramp = (b.lock_ramp + dt_s / LOCK_DAMPING_RAMP_S).min(1.0);
                    changed = true;
                }
            } else if omega * b.spin_sign <= 0.0 {
                // The spin reached or passed zero during the last step: it restarts from rest,
                // held by the latch if the friction can hold what the ground asks, else turning
                // the way the ground drives it.
                self.state.wheel_omega_radps[i] = 0.0;
                if ground.abs() <= hold {
                    b.locked = true;
                } else {
                    b.spin_sign = ground.signum();
                }
                changed = true;
            }
        }
        changed
    }

    /// Each brake's anti-skid and actuator over a step of `dt_s`, from the slip ratio at the
    /// step's start.
    fn run_brakes(&mut self, dt_s: f64) {
        let m = DMat3::from_quat(self.state.att);
        for i in 0..self.n_gear {
            let Some(w) = self.gear[i].as_ref().and_then(|g| g.wheel.as_ref()) else {
                continue;
            };
            let Some(brake) = w.brake else { continue };
            let (u, _) = self.wheel_ground_velocity(&self.state, &m, i);
            let omega = self.state.wheel_omega_radps[i];
            let slip = if u.abs() > V_REG_FPS {
                (u - omega * w.radius_ft) / u
            } else {
                0.0
            };
            brake.step(&mut self.brakes[i], self.wheel_cmd[i].pedal, slip, u, dt_s);
        }
    }

    /// Newton iteration on (height, pitch) until the runway-vertical force and the pitching
    /// moment of gravity, aerodynamics and the gear vanish at the initial velocity.
    fn settle_pitch(&mut self, ic: &Initial, v_runway: DVec3) -> Result<(), PlantError> {
        let at = |z: f64, pitch: f64| -> State {
            let mut x = self.state;
            x.pos_ft.z = z;
            x.att = DQuat::from_euler(EulerRot::ZYX, ic.heading_rad, pitch, ic.bank_rad);
            x.vel_fps = x.att.inverse() * v_runway;
            x
        };
        let residual = |x: &State| -> [f64; 2] {
            let d = self.derivative(x, None);
            let f_runway = x.att * (d.vel_fps * self.ac.mass.mass_slug);
            [f_runway.z, d.omega_rps.y * self.ac.mass.iyy_slug_ft2]
        };
        let (mut z, mut pitch) = (self.state.pos_ft.z, ic.pitch_rad);
        let mut r = residual(&at(z, pitch));
        let norm = |r: &[f64; 2], w: f64| r[0].abs() + r[1].abs() / w;
        // Moments are compared with forces over a length of the gear's size.
        let arm = self.gear[..self.n_gear]
            .iter()
            .flatten()
            .map(|g| g.pos.x.abs())
            .fold(1.0, f64::max);
        let weight = self.ac.mass.mass_slug * G_FPS2;
        for _ in 0..200 {
            if norm(&r, arm) < 1e-9 * weight {
                self.state = at(z, pitch);
                return Ok(());
            }
            let (hz, hp) = (1e-7 * arm, 1e-8);
            let rz = residual(&at(z + hz, pitch));
            let rp = residual(&at(z, pitch + hp));
            let j = [
                [(rz[0] - r[0]) / hz, (rp[0] - r[0]) / hp],
                [(rz[1] - r[1]) / hz, (rp[1] - r[1]) / hp],
            ];
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if det == 0.0 || !det.is_finite() {
                break;
            }
            let dz = -(j[1][1] * r[0] - j[0][1] * r[1]) / det;
            let dp = -(-j[1][0] * r[0] + j[0][0] * r[1]) / det;
            // Damped: halve the step until the residual falls (contacts switch on and off).
            let mut k = 1.0;
            loop {
                let (zn, pn) = (z + k * dz, pitch + k * dp.clamp(-0.1, 0.1));
                let rn = residual(&at(zn, pn));
                if norm(&rn, arm) < norm(&r, arm) || k < 1e-6 {
                    (z, pitch, r) = (zn, pn, rn);
                    break;
                }
                k *= 0.5;
            }
        }
        Err(PlantError::NoPitchBalance {
            residual_ft_lbf: r[1],
            pitch_deg: pitch.to_degrees(),
        })
    }

    /// Finds the c.g. height where the static strut forces carry weight minus lift.
    fn settle(&mut self) -> Result<(), PlantError> {
        let lift = {
            let v_air = self.state.vel_fps;
            -aero::loads(&self.ac, v_air, DVec3::ZERO, &self.controls)
                .force_lbf
                .z
        };
        // The weight's share normal to the runway (all of it on a level one).
        let need = self.ac.mass.mass_slug * G_FPS2 * self.runway.gravity_dir().z - lift;
        let rot = self.state.att;
        let y_cg = self.state.pos_ft.y;
        let runway = self.runway;
        // How far each contact point lies above the ground at c.g. height 0 (the crown's depth
        // under it added).
        let depth = |g: &GearData| {
            let p = rot * g.pos;
            p.z - runway.crown_ft(y_cg + p.y).0
        };
        let support = |z: f64| -> f64 {
            self.gear[..self.n_gear]
                .iter()
                .flatten()
                .map(|g| g.k * (z + depth(g)).max(0.0))
                .sum()
        };
        let deepest = self.gear[..self.n_gear]
            .iter()
            .flatten()
            .map(depth)
            .fold(f64::NEG_INFINITY, f64::max);
        if need.is_nan() || need <= 0.0 || !deepest.is_finite() {
            return Err(PlantError::NoEquilibrium);
        }
        let (mut lo, mut hi) = (-deepest, -deepest + 1.0);
        while support(hi) < need {
            hi = -deepest + 2.0 * (hi + deepest);
            if hi > 1e6 {
                return Err(PlantError::NoEquilibrium);
            }
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if support(mid) < need {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        self.state.pos_ft.z = 0.5 * (lo + hi);
        Ok(())
    }

    /// The aircraft the plant flies.
    pub fn aircraft(&self) -> &Aircraft {
        &self.ac
    }

    /// Sets the failures of the run (before its first step): reversers that stay stowed,
    /// engines that fail at the first main-wheel contact, brakes that give no torque, and a
    /// steerable wheel that casters freely ([`free_nose_mount`]). A failure of an engine or a
    /// gear unit the aircraft does not have is refused.
    pub fn set_failures(&mut self, f: Failures) -> Result<(), PlantError> {
        let ne = self.ac.engines.len();
        for i in 0..MAX_ENGINES {
            if (f.reverser_inop[i] || f.engine_fails_at_touchdown[i]) && i >= ne {
                return Err(PlantError::NoSuchUnit {
                    what: "engine",
                    index: i,
                    count: ne,
                });
            }
        }
        for i in self.n_gear..MAX_GEAR {
            if f.brake_inop[i] {
                return Err(PlantError::NoSuchUnit {
                    what: "gear unit",
                    index: i,
                    count: self.n_gear,
                });
            }
        }
        self.failures = f;
        for (e, s) in self.engines.iter_mut().zip(f.reverser_inop) {
            e.reverser_inop = s;
        }
        if f.nose_steering_inop {
            for i in 0..self.n_gear {
                if let Some(g) = self.gear[i].as_mut()
                    && matches!(g.mount, Mount::Steerable { .. })
                {
                    g.mount = free_nose_mount(g.mount);
                }
            }
        }
        self.systems |= !f.is_none();
        self.params_key = next_params_key();
        self.update_wheel_commands();
        Ok(())
    }

    /// The failures set.
    pub fn failures(&self) -> Failures {
        self.failures
    }

    /// Each engine's spool, reverser and failure state, in the aircraft's engine order.
    pub fn engine_states(&self) -> &[EngineState] {
        &self.engines[..self.ac.engines.len()]
    }

    /// Each engine's net thrust along its axis at the current state, lbf (negative in reverse).
    pub fn engine_thrust_lbf(&self) -> [f64; MAX_ENGINES] {
        let u_air = self.air_velocity_body_fps().x;
        let mut t = [0.0; MAX_ENGINES];
        for (i, e) in self.ac.engines.iter().enumerate() {
            t[i] = e.thrust_lbf(&self.engines[i], u_air);
        }
        t
    }

    /// The ground spoilers' deployment, 0 (retracted) to 1.
    pub fn spoiler_position(&self) -> f64 {
        self.spoiler_pos
    }

    /// The autobrake's state (engaged, disarmed, the pedal it sends).
    pub fn autobrake_state(&self) -> AutobrakeState {
        self.autobrake
    }

    /// Whether every main-gear unit carried load at the last step's start.
    pub fn mains_on_ground(&self) -> bool {
        self.mains_on_ground
    }

    /// The tick of the first main-wheel contact: 0 for a start on the wheels, `None` before a
    /// touchdown's first contact.
    pub fn touchdown_tick(&self) -> Option<u64> {
        self.touchdown_tick
    }

    /// The landing's systems over a step of `dt_s`: the engines' reversers and spools (an
    /// engine set to fail at touchdown fails at the first main-wheel contact), the spoilers'
    /// logic and travel, and the autobrake, whose pedal, when it moves, is written into each
    /// unit's wheel command.
    fn run_systems(&mut self, dt_s: f64) {
        let c = self.controls;
        let ne = self.ac.engines.len();
        let down = self.touchdown_tick.is_some();
        for i in 0..ne {
            if down && self.failures.engine_fails_at_touchdown[i] {
                self.engines[i].failed = true;
            }
            let cmd = EngineCommand {
                lever: c.throttle[i],
                reverse: c.reverse[i],
            };
            self.ac.engines[i].advance(&mut self.engines[i], cmd, dt_s);
        }
        let levers_idle = c.levers_idle(ne);
        if let Some(sp) = self.ac.spoilers {
            let inp = SpoilerInputs {
                lever: c.spoiler,
                armed: c.spoilers_armed,
                mains_on_ground: self.mains_on_ground,
                levers_idle,
                reverse_asked: c.reverse[..ne].iter().any(|&r| r),
            };
            let target = sp.target(&inp, &mut self.spoilers_deployed);
            self.spoiler_pos = sp.travel(self.spoiler_pos, target, dt_s);
        }
        if let Some(ab) = &self.ac.autobrake {
            let inp = AutobrakeInputs {
                level: c.autobrake,
                pilot_pedal: c.brake_left.max(c.brake_right),
                mains_on_ground: self.mains_on_ground,
                levers_idle,
                speed_fps: self.ground_velocity_fps().truncate().length(),
                full_decel_fps2: self.full_decel_fps2,
            };
            let pedal = ab.step(&mut self.autobrake, &inp, dt_s);
            // The wheel commands follow the controls (set_controls) and the failures
            // (set_failures) already: only a moved autobrake pedal changes them here.
            if pedal != self.autobrake_pedal {
                self.autobrake_pedal = pedal;
                self.update_wheel_commands();
            }
        }
    }

    /// Sets the controls applied from now on, clamped to the aircraft's limits; returns
    /// which fields had to be clamped. A lock puts every lockable castering wheel straight at
    /// once: its castering angle and rate are set to zero (and held there while locked).
    pub fn set_controls(&mut self, c: Controls) -> ClampedFields {
        let (applied, clamped) = self.ac.limits.clamp(&c);
        self.put_controls(applied);
        clamped
    }

    /// [`Plant::set_controls`] of controls already clamped to the aircraft's limits (a
    /// command checked with them, as the tick loop checks every command): the same, without
    /// clamping them a second time.
    pub fn set_clamped_controls(&mut self, c: Controls) {
        debug_assert_eq!(
            self.ac.limits.clamp(&c).0,
            c,
            "controls outside the aircraft's limits"
        );
        self.put_controls(c);
    }

    fn put_controls(&mut self, applied: Controls) {
        self.controls = applied;
        self.update_wheel_commands();
        for i in 0..self.n_gear {
            if self.wheel_cmd[i].locked {
                self.state.caster_rad[i] = 0.0;
                self.state.caster_rate_rps[i] = 0.0;
            }
        }
    }

    /// Works out what the applied controls ask of each gear unit, in place (`set_controls`
    /// runs twice a tick).
    fn update_wheel_commands(&mut self) {
        for (i, (slot, g)) in self
            .wheel_cmd
            .iter_mut()
            .zip(&self.gear[..self.n_gear])
            .enumerate()
        {
            if let Some(g) = g {
                *slot = g.command(&self.controls);
                if self.systems {
                    *slot = g.with_brake_systems(
                        *slot,
                        self.autobrake_pedal,
                        self.failures.brake_inop[i],
                    );
                }
            }
        }
    }

    /// Angle of the (first) steerable wheel to the body under the applied controls, rad,
    /// positive right: tiller plus pedal interconnect within its limit; 0 without one.
    pub fn nose_wheel_steer_rad(&self) -> f64 {
        self.steer_unit.map_or(0.0, |i| self.wheel_cmd[i].steer_rad)
    }

    /// Whether the applied controls hold a lockable castering wheel locked straight (false
    /// when the aircraft has none, whatever the command).
    pub fn tail_wheel_locked(&self) -> bool {
        self.wheel_cmd[..self.n_gear].iter().any(|w| w.locked)
    }

    /// The controls being applied.
    pub fn controls(&self) -> Controls {
        self.controls
    }

    /// Sets the runway-frame wind (ft/s, z down) applied from now on.
    pub fn set_wind(&mut self, wind_fps: DVec3) {
        self.wind_fps = wind_fps;
    }

    /// The runway surface the plant rolls on.
    pub fn runway(&self) -> Runway {
        self.runway
    }

    /// The wind being applied, runway frame, ft/s.
    pub fn wind(&self) -> DVec3 {
        self.wind_fps
    }

    /// Advances one fixed RK4 step of `dt_s`.
    pub fn step(&mut self, dt_s: f64) {
        if self.systems {
            self.run_systems(dt_s);
        }
        let mut rk = self.rk.take().unwrap_or_else(RkScratch::new);
        let RkScratch { k, x, wheels } = &mut *rk;
        let [k1, k2, k3, k4] = k;
        if self.spinning || self.systems {
            if self.spinning {
                self.run_brakes(dt_s);
            }
            self.derivative_into(&self.state, Some(wheels), k1);
            if self.systems {
                self.observe_ground(wheels);
            }
            if self.spinning && self.latch_wheels(wheels, dt_s) {
                self.derivative_into(&self.state, None, k1);
            }
        } else {
            self.derivative_into(&self.state, None, k1);
        }
        let n = self.n_gear;
        self.state.axpy_into(0.5 * dt_s, k1, n, x);
        self.derivative_into(x, None, k2);
        self.state.axpy_into(0.5 * dt_s, k2, n, x);
        self.derivative_into(x, None, k3);
        self.state.axpy_into(dt_s, k3, n, x);
        self.derivative_into(x, None, k4);
        let s = &mut self.state;
        s.pos_ft += dt_s / 6.0 * (k1.pos_ft + 2.0 * k2.pos_ft + 2.0 * k3.pos_ft + k4.pos_ft);
        s.att =
            (s.att + (k1.att + k2.att * 2.0 + k3.att * 2.0 + k4.att) * (dt_s / 6.0)).normalize();
        s.vel_fps += dt_s / 6.0 * (k1.vel_fps + 2.0 * k2.vel_fps + 2.0 * k3.vel_fps + k4.vel_fps);
        s.omega_rps +=
            dt_s / 6.0 * (k1.omega_rps + 2.0 * k2.omega_rps + 2.0 * k3.omega_rps + k4.omega_rps);
        for i in 0..n {
            s.caster_rad[i] += dt_s / 6.0
                * (k1.caster_rad[i]
                    + 2.0 * k2.caster_rad[i]
                    + 2.0 * k3.caster_rad[i]
                    + k4.caster_rad[i]);
            s.caster_rate_rps[i] += dt_s / 6.0
                * (k1.caster_rate_rps[i]
                    + 2.0 * k2.caster_rate_rps[i]
                    + 2.0 * k3.caster_rate_rps[i]
                    + k4.caster_rate_rps[i]);
            s.stick_ft[i] += dt_s / 6.0
                * (k1.stick_ft[i] + 2.0 * k2.stick_ft[i] + 2.0 * k3.stick_ft[i] + k4.stick_ft[i]);
            s.wheel_omega_radps[i] += dt_s / 6.0
                * (k1.wheel_omega_radps[i]
                    + 2.0 * k2.wheel_omega_radps[i]
                    + 2.0 * k3.wheel_omega_radps[i]
                    + k4.wheel_omega_radps[i]);
            if let Some(GearData {
                mount: Mount::Castering(c),
                ..
            }) = self.gear[i]
            {
                // Hard stop: the wheel stays at the stop and loses its outward rate.
                if s.caster_rad[i] > c.stop_rad {
                    s.caster_rad[i] = c.stop_rad;
                    s.caster_rate_rps[i] = s.caster_rate_rps[i].min(0.0);
                } else if s.caster_rad[i] < -c.stop_rad {
                    s.caster_rad[i] = -c.stop_rad;
                    s.caster_rate_rps[i] = s.caster_rate_rps[i].max(0.0);
                }
            }
        }
        self.rk = Some(rk);
        self.end_step(dt_s);
    }

    /// The end of a step of `dt_s` whose state is integrated: the clock, the tick and the
    /// unwrapped heading.
    pub(crate) fn end_step(&mut self, dt_s: f64) {
        let q = self.state.att;
        let yaw = fastmath::atan2(
            2.0 * (q.w * q.z + q.x * q.y),
            1.0 - 2.0 * (q.y * q.y + q.z * q.z),
        );
        self.end_step_at(dt_s, yaw);
    }

    /// [`Plant::end_step`] with the new attitude's yaw worked out (the batched step works out
    /// every lane's at once).
    pub(crate) fn end_step_at(&mut self, dt_s: f64, yaw: f64) {
        self.time_s = (self.tick + 1) as f64 * dt_s;
        self.tick += 1;
        self.heading_unwrapped += wrap_pi(yaw - self.heading_wrapped);
        self.heading_wrapped = yaw;
    }

    /// [`crate::batch::Shape::of`] this plant, worked out once for its parameters as they
    /// stand (the shape follows from them alone).
    pub(crate) fn lane_shape(&mut self) -> Option<crate::batch::Shape> {
        match self.shape_memo {
            Some((key, shape)) if key == self.params_key => {
                #[cfg(any(test, debug_assertions))]
                assert_eq!(
                    shape,
                    crate::batch::Shape::of(self),
                    "a plant's shape changed under its params_key"
                );
                shape
            }
            _ => {
                let shape = crate::batch::Shape::of(self);
                self.shape_memo = Some((self.params_key, shape));
                shape
            }
        }
    }

    /// Whether [`crate::batch::step_all`] steps this plant in lanes with others of its shape
    /// (the paper's tire law on every unit, no aero table, none of the landing's systems);
    /// else it steps alone, through [`Plant::step`]. Either way the result is the same.
    pub fn steps_in_lanes(&self) -> bool {
        crate::batch::Shape::of(self).is_some()
    }

    /// The state derivative at `x`; also fills `out` with each wheel's forces when given.
    pub fn derivative(&self, x: &State, out: Option<&mut [WheelOutput; MAX_GEAR]>) -> State {
        let mut d = State::ZERO;
        self.derivative_into(x, out, &mut d);
        d
    }

    /// [`Plant::derivative`] written into `d`: every field but the per-unit slots past the
    /// aircraft's units, which are left as they are (zero in every state the plant builds).
    fn derivative_into(
        &self,
        x: &State,
        mut out: Option<&mut [WheelOutput; MAX_GEAR]>,
        d: &mut State,
    ) {
        let ac = &self.ac;
        // One rotation matrix per evaluation: cheaper than rotating by the quaternion
        // a dozen times.
        let m = DMat3::from_quat(x.att);
        let mt = m.transpose();
        let c = &self.controls;
        // The gear first: its chain (strut load, slip, tire force) is the longest, and the
        // aerodynamics, independent of it, then fills the processor's wait.
        let mut force = DVec3::ZERO;
        let mut moment = DVec3::ZERO;
        let inputs = ContactInputs {
            x,
            m,
            mt,
            bank_rad: self.camber_bank_rad(x),
            cmd: &self.wheel_cmd,
            runway: self.runway,
            brakes: &self.brakes,
        };
        d.pos_ft = m * x.vel_fps;
        d.att = x.att * DQuat::from_xyzw(x.omega_rps.x, x.omega_rps.y, x.omega_rps.z, 0.0) * 0.5;
        // Sum the units in gear order; a unit off the ground adds nothing. Every slot of the
        // aircraft's units is written (`d` may hold an earlier derivative).
        for (i, g) in self.gear[..self.n_gear].iter().enumerate() {
            let Some(g) = g else {
                d.stick_ft[i] = DVec2::ZERO;
                d.wheel_omega_radps[i] = 0.0;
                d.caster_rad[i] = 0.0;
                d.caster_rate_rps[i] = 0.0;
                continue;
            };
            let contact = g.contact(&inputs, i);
            if let Some(load) = contact.load {
                force += load.force_lbf;
                moment += load.moment_ft_lbf;
            }
            d.stick_ft[i] = contact.stick_fps;
            d.wheel_omega_radps[i] = contact.spin_radps2;
            (d.caster_rad[i], d.caster_rate_rps[i]) = contact
                .caster
                .map_or((0.0, 0.0), |cd| (cd.angle_rps, cd.rate_rps2));
            if let Some(o) = out.as_deref_mut() {
                o[i] = contact.wheel;
            }
        }
        let v_air = x.vel_fps - mt * self.wind_fps;
        let air = if self.systems {
            let ne = ac.engines.len();
            let p = engine::propulsion(&ac.engines, &self.engines[..ne], v_air.x);
            force += p.force_lbf;
            moment += p.moment_ft_lbf;
            let extras = AeroExtras {
                spoiler: self.spoiler_pos,
                spoilers: ac.spoilers,
                rudder_factor: p.rudder_factor,
            };
            aero::loads_with(ac, v_air, x.omega_rps, c, &extras)
        } else {
            aero::loads(ac, v_air, x.omega_rps, c)
        };
        // Weight along the runway vertical, in body axes (the third column of `mt`); tilted in
        // the runway's plane on a slope.
        let weight = if self.runway.slope_pct == 0.0 {
            mt.z_axis * (ac.mass.mass_slug * G_FPS2)
        } else {
            mt * (self.runway.gravity_dir() * (ac.mass.mass_slug * G_FPS2))
        };
        force += air.force_lbf + weight;
        moment += air.moment_ft_lbf;
        d.vel_fps = force * self.inv_mass_per_slug - x.omega_rps.cross(x.vel_fps);
        d.omega_rps = self.inertia_inv * (moment - x.omega_rps.cross(self.inertia * x.omega_rps));
    }

    /// Bank at `x` for the tires' camber thrust; skipped (0) when no tire has any, to save
    /// the `atan2`.
    fn camber_bank_rad(&self, x: &State) -> f64 {
        let q = x.att;
        if self.camber {
            fastmath::atan2(
                2.0 * (q.w * q.x + q.y * q.z),
                1.0 - 2.0 * (q.x * q.x + q.y * q.y),
            )
        } else {
            0.0
        }
    }

    /// Each wheel's forces at the current state (one derivative evaluation).
    pub fn wheel_outputs(&self) -> [WheelOutput; MAX_GEAR] {
        let mut out = [WheelOutput::default(); MAX_GEAR];
        self.derivative(&self.state, Some(&mut out));
        out
    }

    /// Number of wheels and skids.
    pub fn gear_count(&self) -> usize {
        self.n_gear
    }

    /// Heading, unwrapped (continuous through +/-180 deg), rad.
    pub fn heading_rad(&self) -> f64 {
        self.heading_unwrapped
    }

    /// (bank, pitch) in rad: the roll and pitch of the ZYX Euler angles, as
    /// `DQuat::to_euler(EulerRot::ZYX)` works them out but with the plant's
    /// [`fastmath::atan2`] (within 1.5 ulp of its libm ones), without the heading.
    pub fn bank_pitch_rad(&self) -> (f64, f64) {
        match self.reported_now() {
            Some(r) => (r.bank_rad, r.pitch_rad),
            None => self.bank_pitch_now(),
        }
    }

    /// [`Plant::bank_pitch_rad`] worked out from the attitude.
    fn bank_pitch_now(&self) -> (f64, f64) {
        let (m, bank, cos_pitch) = self.bank_parts();
        (bank, fastmath::atan2(-m.x_axis.z, cos_pitch))
    }

    /// Bank, rad: [`Plant::bank_pitch_rad`]'s first half, one `atan2` less.
    pub fn bank_rad(&self) -> f64 {
        if let Some(r) = self.reported_now() {
            return r.bank_rad;
        }
        self.bank_parts().1
    }

    /// What a state message reports of the current state: [`Plant::bank_pitch_rad`],
    /// [`Plant::ground_velocity_fps`] and [`Plant::ground_sideslip_rad`] together, each the
    /// same bits (the batched step's report looked up once).
    pub fn state_report(&self) -> StateReport {
        let r = self.reported_now();
        let (bank_rad, pitch_rad) =
            r.map_or_else(|| self.bank_pitch_now(), |r| (r.bank_rad, r.pitch_rad));
        let (v, track) = self.velocity_and_track(r);
        StateReport {
            bank_rad,
            pitch_rad,
            ground_velocity_fps: v,
            ground_sideslip_rad: self.sideslip_of(v, track),
        }
    }

    /// The ground velocity and its track as the batched step reported them (`r`), or the
    /// velocity worked out from the state and no track.
    fn velocity_and_track(&self, r: Option<&Reported>) -> (DVec3, Option<f64>) {
        match r {
            Some(r) => (r.ground_velocity_fps, Some(r.track_rad)),
            None => (self.state.att * self.state.vel_fps, None),
        }
    }

    /// What the batched step reported of the current state, if it is still the state it
    /// stepped to.
    #[inline]
    pub(crate) fn reported_now(&self) -> Option<&Reported> {
        let key = reported_key(&self.state);
        // Every bit compared, without the call to `memcmp` that `==` on arrays makes.
        self.reported
            .as_ref()
            .filter(|r| r.key.iter().zip(&key).fold(0, |d, (a, b)| d | (a ^ b)) == 0)
    }

    /// The rotation matrix, the bank and the cosine of the pitch, as glam's matrix-to-Euler
    /// conversion (`glam::euler`, order Z, odd parity, static frame) works them out: the bank
    /// is 0 at gimbal lock.
    fn bank_parts(&self) -> (DMat3, f64, f64) {
        let m = DMat3::from_quat(self.state.att);
        let cos_pitch = (m.z_axis.z * m.z_axis.z + m.y_axis.z * m.y_axis.z).sqrt();
        let bank = if cos_pitch > 16.0 * f64::EPSILON {
            fastmath::atan2(m.y_axis.z, m.z_axis.z)
        } else {
            0.0
        };
        (m, bank, cos_pitch)
    }

    /// Whether the aircraft is at rest: at least one wheel or skid on the runway, and every
    /// one, on it or not, with a contact point moving slower than [`REST_SPEED_FPS`] over the
    /// ground (an aircraft pivoting on its one loaded wheel is not at rest: its other wheels
    /// move).
    pub fn at_rest(&self) -> bool {
        let x = &self.state;
        let m = DMat3::from_quat(x.att);
        let mut loaded = false;
        for g in self.gear[..self.n_gear].iter().flatten() {
            let y = x.pos_ft.y + m.row(1).dot(g.pos);
            loaded |= x.pos_ft.z + m.row(2).dot(g.pos) - self.runway.crown_ft(y).0 > 0.0;
            let vp = m * (x.vel_fps + x.omega_rps.cross(g.pos));
            if vp.truncate().length_squared() >= REST_SPEED_FPS * REST_SPEED_FPS {
                return false;
            }
        }
        loaded
    }

    /// Velocity of the c.g. over the runway, ft/s.
    pub fn ground_velocity_fps(&self) -> DVec3 {
        self.velocity_and_track(self.reported_now()).0
    }

    /// Air velocity in body axes, ft/s.
    pub fn air_velocity_body_fps(&self) -> DVec3 {
        self.state.vel_fps - self.state.att.inverse() * self.wind_fps
    }

    /// Sideslip of the body over the ground, rad: the angle from the body heading to the
    /// horizontal direction of motion (zero when stopped).
    pub fn ground_sideslip_rad(&self) -> f64 {
        let (v, track) = self.velocity_and_track(self.reported_now());
        self.sideslip_of(v, track)
    }

    /// [`Plant::ground_sideslip_rad`] of the ground velocity `v`, its track given or not.
    fn sideslip_of(&self, v: DVec3, track: Option<f64>) -> f64 {
        let sp = v.truncate().length();
        if sp < V_REG_FPS {
            return 0.0;
        }
        let track = track.unwrap_or_else(|| fastmath::atan2(v.y, v.x));
        wrap_pi(track - self.heading_unwrapped)
    }
}

/// Deceleration the brakes give at full pedal at the aircraft's weight on a level runway,
/// ft/s^2: the brush law's torques at their wheels' radii over the mass, or the other laws'
/// brake friction on the weight (0 without brakes). The autobrake loop's scale only.
fn full_brake_decel_fps2(ac: &Aircraft) -> f64 {
    let brush: f64 = ac
        .gear
        .iter()
        .filter_map(|g| g.wheel.as_ref())
        .filter_map(|w| w.brake.map(|b| b.torque_max_lbf_ft / w.radius_ft))
        .sum();
    if brush > 0.0 {
        return brush / ac.mass.mass_slug;
    }
    let mu = ac.gear.iter().map(|g| g.brake_mu_max).fold(0.0, f64::max);
    mu * G_FPS2
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::{Runway, Surface};

    /// `bank_pitch_rad` and `bank_rad` skip the heading of glam's Euler conversion and take
    /// the plant's `atan2`: they must give its bank and pitch within that `atan2`'s 1.5 ulp
    /// (bit for bit at gimbal lock, where the bank is 0), over the sphere of attitudes, and
    /// `bank_rad` exactly `bank_pitch_rad`'s bank.
    #[test]
    fn bank_and_pitch_are_those_of_the_full_euler_conversion() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../configs/aircraft/sgs_1_34.toml");
        let ac = Aircraft::load(&path).unwrap();
        let ic = Initial {
            settle_pitch: false,
            ..Initial::rolling(70.0)
        };
        let mut plant = Plant::new(&ac, &ic, &Runway::of(Surface::Dry)).unwrap();
        let half_pi = std::f64::consts::FRAC_PI_2;
        let mut attitudes = Vec::new();
        // A grid over heading, pitch (through +/-90 deg) and bank, plus raw unnormalized-then-
        // normalized quaternions from a fixed sequence.
        for i in 0..24 {
            for j in -12..=12 {
                for k in 0..24 {
                    let (h, p, b) = (
                        i as f64 * 0.27,
                        j as f64 * half_pi / 12.0,
                        k as f64 * 0.27 - 3.2,
                    );
                    attitudes.push(DQuat::from_euler(EulerRot::ZYX, h, p, b));
                }
            }
        }
        let mut s = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..20_000 {
            let mut next = || {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
            };
            let q = DQuat::from_xyzw(next(), next(), next(), next());
            attitudes.push(q.normalize());
        }
        let mut gimbal = 0;
        for q in attitudes {
            plant.state.att = q;
            let (_, pitch, bank) = q.to_euler(EulerRot::ZYX);
            let (b, p) = plant.bank_pitch_rad();
            assert!(
                fastmath::ulps(b, bank) <= 1.5 && fastmath::ulps(p, pitch) <= 1.5,
                "{q:?}: bank {b} against {bank}, pitch {p} against {pitch}"
            );
            if bank == 0.0 {
                assert_eq!(b.to_bits(), bank.to_bits(), "{q:?}");
            }
            assert_eq!(plant.bank_rad().to_bits(), b.to_bits(), "{q:?}");
            gimbal += usize::from(pitch.abs() > half_pi - 1e-9);
        }
        assert!(gimbal > 0, "no attitude reached gimbal lock");
    }
}
