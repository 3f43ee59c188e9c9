//! What the pilot sees: the screen as lines of text, built from the newest plant state and
//! the commanded controls (a pure function, so it is tested without a terminal).

use bridge::messages::{PlantState, state_flags};
use plant::controls::{ControlLimits, Controls};

/// ft/s in a knot.
const FPS_PER_KT: f64 = 1.687_809_857;

/// Everything one frame shows.
#[derive(Debug, Clone)]
pub struct View<'a> {
    /// Scenario name.
    pub scenario: &'a str,
    /// Aircraft name.
    pub aircraft: &'a str,
    /// `realtime` or `lockstep`.
    pub mode: &'a str,
    /// Runway width, ft.
    pub runway_width_ft: f64,
    /// The aircraft's control limits.
    pub limits: ControlLimits,
    /// The newest plant state, if one arrived.
    pub state: Option<PlantState>,
    /// The controls being sent.
    pub commanded: Controls,
    /// Simulated seconds per wall second over the last second, if known.
    pub sim_per_wall: Option<f64>,
    /// `gamepad: NAME`, `gamepad: none`, ...
    pub gamepad: String,
    /// Whether key releases are reported (kitty protocol) or inferred from auto-repeat.
    pub release_events: bool,
    /// How long a key counts as held after its first press without a release report, s.
    pub first_hold_s: f64,
    /// Set once quitting was asked for.
    pub stopping: bool,
}

/// Width of a control bar, cells (odd: a centre cell).
const BAR_CELLS: usize = 21;

/// Width of the lateral-offset strip, cells (odd).
const STRIP_CELLS: usize = 61;

/// A bar for `v` in `-1..1`: `[####|     ]`, filled from the centre towards the value.
pub fn centred_bar(v: f64) -> String {
    let v = if v.is_finite() {
        v.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let half = (BAR_CELLS / 2) as f64;
    let mid = BAR_CELLS / 2;
    let end = (half + v * half).round() as usize;
    let (lo, hi) = if end < mid { (end, mid) } else { (mid, end) };
    let cells: String = (0..BAR_CELLS)
        .map(|i| {
            if i == mid {
                '|'
            } else if (lo..=hi).contains(&i) {
                '#'
            } else {
                ' '
            }
        })
        .collect();
    format!("[{cells}]")
}

/// A bar for `v` in `0..1`, filled from the left.
pub fn fill_bar(v: f64, cells: usize) -> String {
    let v = if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let n = (v * cells as f64).round() as usize;
    format!("[{}{}]", "#".repeat(n), " ".repeat(cells - n))
}

/// The runway seen from above across its width: `|` its edges, `:` the centreline, `A` the
/// aircraft's c.g. (`<` or `>` at the end when it is farther out than the strip shows), over
/// 1.5 runway widths.
pub fn runway_strip(y_ft: f64, width_ft: f64) -> String {
    let w = if width_ft.is_finite() && width_ft > 0.0 {
        width_ft
    } else {
        1.0
    };
    let span = 1.5 * w;
    let last = (STRIP_CELLS - 1) as f64;
    let cell = |y: f64| ((y + span / 2.0) / span * last).round();
    let (left, right, centre) = (cell(-w / 2.0), cell(w / 2.0), cell(0.0));
    let mut cells: Vec<char> = (0..STRIP_CELLS)
        .map(|i| {
            let i = i as f64;
            if i == left || i == right {
                '|'
            } else if i == centre {
                ':'
            } else if i > left && i < right {
                '.'
            } else {
                ' '
            }
        })
        .collect();
    if y_ft.is_finite() {
        let c = cell(y_ft);
        if c < 0.0 {
            cells[0] = '<';
        } else if c > last {
            cells[STRIP_CELLS - 1] = '>';
        } else {
            cells[c as usize] = 'A';
        }
    }
    cells.into_iter().collect()
}

fn side(v: f64, neg: &'static str, pos: &'static str) -> &'static str {
    if v > 0.0 {
        pos
    } else if v < 0.0 {
        neg
    } else {
        ""
    }
}

/// One control's line: name, the left end's label, bar of the commanded position (drawn
/// `bar_sign` times the deflection, so that the left pedal fills to the left), the right
/// end's label, commanded and applied degrees.
struct Surface<'a> {
    name: &'a str,
    cmd_rad: f64,
    applied_rad: Option<f64>,
    max_rad: f64,
    bar_sign: f64,
    ends: (&'a str, &'a str),
    note: &'a str,
}

fn surface_line(s: &Surface) -> String {
    let frac = if s.max_rad.abs() > 0.0 {
        s.bar_sign * s.cmd_rad / s.max_rad.abs()
    } else {
        0.0
    };
    let applied = s
        .applied_rad
        .map(|a| format!("{:+6.1}", a.to_degrees()))
        .unwrap_or_else(|| "     -".into());
    format!(
        "{:<9}{:>5} {} {:<5} {:+6.1} deg  applied {applied} deg  {}",
        s.name,
        s.ends.0,
        centred_bar(frac),
        s.ends.1,
        s.cmd_rad.to_degrees(),
        s.note
    )
}

/// The frame's lines, top to bottom.
pub fn render(v: &View) -> Vec<String> {
    let mut l = Vec::new();
    let s = v.state;
    let rate = v
        .sim_per_wall
        .map(|r| format!("  sim/wall x{r:.2}"))
        .unwrap_or_default();
    l.push(format!(
        "rollout pilot-human: {} ({})  mode {}{}",
        v.scenario, v.aircraft, v.mode, rate
    ));
    match &s {
        Some(s) => l.push(format!("tick {}   time {:.2} s", s.tick, s.time_s)),
        None => l.push("waiting for the first plant state".into()),
    }
    l.push(String::new());
    let flags = s.map(|s| s.flags).unwrap_or(0);
    if let Some(s) = &s {
        let hdg = s.heading_rad.to_degrees();
        l.push(format!(
            "heading  {hdg:+7.2} deg {:<11}  yaw rate {:+6.2} deg/s   bank {:+6.2} deg",
            side(hdg, "(nose left)", "(nose right)"),
            s.r_rps.to_degrees(),
            s.bank_rad.to_degrees()
        ));
        l.push(format!(
            "lateral  {:+7.2} ft  {:<9}  runway {:.0} ft wide (edges at +/-{:.1} ft)",
            s.y_ft,
            side(s.y_ft, "(left)", "(right)"),
            v.runway_width_ft,
            v.runway_width_ft / 2.0
        ));
        l.push(format!("   {}", runway_strip(s.y_ft, v.runway_width_ft)));
        l.push(format!(
            "ground speed {:6.1} ft/s ({:5.1} kt)   airspeed {:6.1} ft/s ({:5.1} kt)",
            s.ground_speed_fps,
            s.ground_speed_fps / FPS_PER_KT,
            s.airspeed_fps,
            s.airspeed_fps / FPS_PER_KT
        ));
        l.push(format!(
            "wind  along {:+6.1} ft/s  across {:+6.1} ft/s {}",
            s.wind_x_fps,
            s.wind_y_fps,
            side(s.wind_y_fps, "(from the right)", "(from the left)")
        ));
    } else {
        l.extend(std::iter::repeat_n(String::new(), 5));
    }
    let mut names: Vec<&str> = Vec::new();
    for (bit, name) in [
        (
            state_flags::FALLBACK_ACTIVE,
            "FALLBACK (the plant is not flying your commands)",
        ),
        (state_flags::OFF_RUNWAY, "OFF RUNWAY"),
        (state_flags::RUDDER_SATURATED, "RUDDER AT STOP"),
        (state_flags::FINISHED, "FINISHED"),
    ] {
        if flags & bit != 0 {
            names.push(name);
        }
    }
    l.push(format!(
        "flags    {}",
        if names.is_empty() {
            "FALLBACK off".to_string()
        } else {
            names.join("  ")
        }
    ));
    l.push(String::new());
    let c = &v.commanded;
    let lim = &v.limits;
    for line in [
        Surface {
            name: "rudder",
            cmd_rad: c.rudder_rad,
            applied_rad: s.map(|s| s.rudder_rad),
            max_rad: lim.rudder_max_rad,
            bar_sign: -1.0,
            ends: ("L ped", "R ped"),
            note: side(
                c.rudder_rad,
                "(right pedal: nose right)",
                "(left pedal: nose left)",
            ),
        },
        Surface {
            name: "aileron",
            cmd_rad: c.aileron_rad,
            applied_rad: s.map(|s| s.aileron_rad),
            max_rad: lim.aileron_max_rad,
            bar_sign: 1.0,
            ends: ("left", "right"),
            note: side(c.aileron_rad, "(roll left)", "(roll right)"),
        },
        Surface {
            name: "elevator",
            cmd_rad: c.elevator_rad,
            applied_rad: s.map(|s| s.elevator_rad),
            max_rad: lim.elevator_max_rad,
            bar_sign: 1.0,
            ends: ("pull", "push"),
            note: side(c.elevator_rad, "(pull: nose up)", "(push: nose down)"),
        },
    ] {
        l.push(surface_line(&line));
    }
    l.push(format!(
        "brakes        L {} {:.2}   R {} {:.2}",
        fill_bar(c.brake_left, 10),
        c.brake_left,
        fill_bar(c.brake_right, 10),
        c.brake_right
    ));
    let wheel = s
        .map(|s| {
            let d = s.nose_wheel_steer_rad.to_degrees();
            format!("{d:+6.1} deg {}", side(d, "(left)", "(right)"))
        })
        .unwrap_or_else(|| "-".into());
    let locked_now = flags & state_flags::TAIL_WHEEL_LOCKED != 0;
    l.push(format!(
        "nose wheel {wheel}   tail-wheel lock: {} (aircraft: {})",
        if c.tail_wheel_locked { "ON" } else { "off" },
        if locked_now { "locked" } else { "not locked" }
    ));
    let applied = s
        .map(|s| format!("applied {:.2}", s.throttle[0]))
        .unwrap_or_else(|| "applied -".into());
    l.push(format!(
        "power         {} {:.2} {}  {applied}   (R reverse levers {})",
        fill_bar(c.throttle[0], 10),
        c.throttle[0],
        if c.reverse[0] { "REVERSE" } else { "forward" },
        if c.reverse[0] { "up" } else { "down" },
    ));
    if let Some(s) = &s {
        let engines: Vec<String> = s
            .active_engines()
            .iter()
            .enumerate()
            .map(|(i, e)| {
                format!(
                    "e{i} {:+7.0} lbf spool {:.2} reverser {:.2}{}",
                    e.thrust_lbf,
                    e.spool,
                    e.reverser_pos,
                    if e.failed != 0 { " FAILED" } else { "" }
                )
            })
            .collect();
        l.push(if engines.is_empty() {
            "engines  none".to_string()
        } else {
            format!("engines  {}", engines.join("   "))
        });
    } else {
        l.push("engines  -".into());
    }
    let deployed = s
        .map(|s| format!("{:.2}", s.spoiler_pos))
        .unwrap_or_else(|| "-".into());
    l.push(format!(
        "spoilers lever {} {:.2}   armed: {}   deployed {deployed}",
        fill_bar(c.spoiler, 8),
        c.spoiler,
        if c.spoilers_armed { "ON" } else { "off" },
    ));
    let autobrake_now = if flags & state_flags::AUTOBRAKE_DISARMED != 0 {
        "disarmed".to_string()
    } else if flags & state_flags::AUTOBRAKE_ENGAGED != 0 {
        format!(
            "engaged, pedal {:.2}",
            s.map(|s| s.autobrake_pedal).unwrap_or(0.0)
        )
    } else {
        "not engaged".to_string()
    };
    l.push(format!(
        "autobrake {} of {} ({})   {}",
        if c.autobrake == 0 {
            "off".to_string()
        } else {
            c.autobrake.to_string()
        },
        lim.autobrake_levels,
        if lim.autobrake_levels == 0 {
            "none on this aircraft"
        } else {
            "B cycles"
        },
        autobrake_now
    ));
    l.push(String::new());
    l.push(v.gamepad.clone());
    l.push(if v.release_events {
        "keys: releases reported by the terminal".to_string()
    } else {
        format!(
            "keys: held while auto-repeat arrives (first repeat within {:.2} s)",
            v.first_hold_s
        )
    });
    l.push(
        "Left/Right pedals (Left = left pedal, nose left)   Up/Down push/pull   A/D roll".into(),
    );
    l.push("Space both brakes   Z left brake   C right brake   L tail-wheel lock   Q quit".into());
    l.push(
        "+/- power levers   R reverse levers   ]/[ spoiler lever up/down   S arm spoilers   B autobrake"
            .into(),
    );
    if v.stopping {
        l.push("stopping the run...".into());
    }
    l
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bars_and_strip_put_things_where_they_belong() {
        assert_eq!(centred_bar(0.0), "[          |          ]");
        assert_eq!(centred_bar(1.0), "[          |##########]");
        assert_eq!(centred_bar(-0.2), "[        ##|          ]");
        assert_eq!(centred_bar(f64::NAN), centred_bar(0.0));
        assert_eq!(fill_bar(0.5, 4), "[##  ]");
        assert_eq!(fill_bar(9.0, 2), "[##]");
        let s = runway_strip(0.0, 75.0);
        assert_eq!(s.chars().count(), STRIP_CELLS);
        assert_eq!(s.find('A'), Some(30));
        assert_eq!(s.matches('|').count(), 2);
        let right = runway_strip(30.0, 75.0);
        assert!(right.find('A').unwrap() > 30 && right.find('A') < right.rfind('|'));
        assert!(runway_strip(-500.0, 75.0).starts_with('<'));
        assert!(runway_strip(500.0, 75.0).ends_with('>'));
        assert_eq!(
            runway_strip(f64::NAN, f64::NAN).chars().count(),
            STRIP_CELLS
        );
    }

    #[test]
    fn the_frame_names_every_control_and_the_fallback_flag() {
        let mut state = PlantState {
            flags: state_flags::FALLBACK_ACTIVE | state_flags::AUTOBRAKE_ENGAGED,
            throttle: [0.6; 4],
            spoiler_pos: 0.75,
            autobrake_pedal: 0.4,
            engine_count: 2,
            ..PlantState::default()
        };
        state.engines[0].thrust_lbf = 1234.0;
        state.engines[1].thrust_lbf = -567.0;
        state.engines[1].failed = 1;
        let v = View {
            scenario: "s",
            aircraft: "a",
            mode: "lockstep",
            runway_width_ft: 75.0,
            limits: ControlLimits {
                rudder_max_rad: 0.5,
                aileron_max_rad: 0.3,
                elevator_max_rad: 0.4,
                nose_steer_max_rad: 0.0,
                autobrake_levels: 3,
            },
            state: Some(state),
            commanded: Controls {
                rudder_rad: 0.25,
                throttle: [0.6; 4],
                reverse: [true; 4],
                spoiler: 0.5,
                spoilers_armed: true,
                autobrake: 2,
                ..Controls::default()
            },
            sim_per_wall: Some(1.0),
            gamepad: "gamepad: none".into(),
            release_events: false,
            first_hold_s: 0.7,
            stopping: false,
        };
        let lines = render(&v);
        let rudder = lines.iter().find(|l| l.starts_with("rudder")).unwrap();
        let (hash, bar) = (rudder.find('#').unwrap(), rudder.find('|').unwrap());
        assert!(hash < bar, "the left pedal fills to the left: {rudder}");
        let text = lines.join("\n");
        for word in [
            "heading",
            "lateral",
            "ground speed",
            "airspeed",
            "wind",
            "rudder",
            "aileron",
            "elevator",
            "brakes",
            "nose wheel",
            "tail-wheel lock",
            "FALLBACK (",
            "gamepad: none",
            "tick 0",
            "left pedal: nose left",
            "power         [######    ] 0.60 REVERSE  applied 0.60",
            "e0   +1234 lbf",
            "e1    -567 lbf",
            "FAILED",
            "spoilers lever [####    ] 0.50   armed: ON   deployed 0.75",
            "autobrake 2 of 3 (B cycles)   engaged, pedal 0.40",
            "+/- power levers",
        ] {
            assert!(text.contains(word), "{word} missing from\n{text}");
        }
    }
}
