use plant::aircraft::Aircraft;
use plant::dynamics::*;
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let f = &args[0];
    let ov: Vec<String> = args[1..].to_vec();
    let ac = Aircraft::load_with(format!("configs/aircraft/{f}.toml").as_ref(), &ov).unwrap();
    let mut p = Plant::new(&ac, &Initial { speed_fps: 20.0, track_rad: 0.0, heading_rad: 10f64.to_radians(), y_ft: 0.0, bank_rad: 0.0, pitch_rad: 0.0 }).unwrap();
    for k in 0..3001 {
        if k % 200 == 0 {
            let w = p.wheel_outputs();
            let (b, _th) = p.bank_pitch_rad();
            let v = p.ground_velocity_fps();
            println!("t {:.2} psi {:7.2} track {:7.2} r {:7.2} u {:6.2} V {:6.2} bank {:5.2} caster {:6.2} fz {:.2} {:.2} {:.2}", p.time_s, p.heading_rad().to_degrees(), v.y.atan2(v.x).to_degrees(), p.state.omega_rps.z.to_degrees(), p.state.vel_fps.x, v.length(), b.to_degrees(), w[0].steer_rad.to_degrees(), w[0].fz_lbf, w[1].fz_lbf, w[2].fz_lbf);
        }
        p.step(0.001);
    }
}
