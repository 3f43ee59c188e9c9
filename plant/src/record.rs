//! The time-series CSV: one row per recorded tick, the same columns in every mode.
//! Formatting only; callers write the text where they like.

use std::fmt::Write as _;

use bridge::messages::PlantState;

/// The fixed leading columns.
pub const COLUMNS: &[&str] = &[
    "time_s",
    "tick",
    "x_ft",
    "y_ft",
    "heading_deg",
    "yaw_rate_dps",
    "bank_deg",
    "pitch_deg",
    "u_fps",
    "v_fps",
    "sideslip_deg",
    "ground_speed_fps",
    "airspeed_fps",
    "rudder_deg",
    "aileron_deg",
    "elevator_deg",
    "nose_steer_deg",
    "brake",
    "wind_y_fps",
    "command_tick",
    "wind_tick",
    "flags",
];

/// The per-wheel column suffixes (`w<k>_<suffix>`).
pub const WHEEL_COLUMNS: &[&str] = &["fz_lbf", "fy_lbf", "fx_lbf", "slip_deg", "steer_deg"];

/// The header line (with newline) for `wheels` wheels.
pub fn header(wheels: usize) -> String {
    let mut s = COLUMNS.join(",");
    for k in 0..wheels {
        for c in WHEEL_COLUMNS {
            let _ = write!(s, ",w{k}_{c}");
        }
    }
    s.push('\n');
    s
}

fn tick_text(t: u64) -> String {
    if t == u64::MAX {
        "-1".into()
    } else {
        t.to_string()
    }
}

/// Appends one row (with newline) for a state message.
pub fn push_row(out: &mut String, m: &PlantState) {
    let d = f64::to_degrees;
    let _ = write!(
        out,
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        m.time_s,
        m.tick,
        m.x_ft,
        m.y_ft,
        d(m.heading_rad),
        d(m.r_rps),
        d(m.bank_rad),
        d(m.pitch_rad),
        m.u_fps,
        m.v_fps,
        d(m.sideslip_rad),
        m.ground_speed_fps,
        m.airspeed_fps,
        d(m.rudder_rad),
        d(m.aileron_rad),
        d(m.elevator_rad),
        d(m.nose_steer_rad),
        m.brake,
        m.wind_y_fps,
        tick_text(m.command_tick),
        tick_text(m.wind_tick),
        m.flags
    );
    for w in m.wheels.iter().take(m.wheel_count as usize) {
        let _ = write!(
            out,
            ",{},{},{},{},{}",
            w.fz_lbf,
            w.fy_lbf,
            w.fx_lbf,
            d(w.slip_rad),
            d(w.steer_rad)
        );
    }
    out.push('\n');
}
