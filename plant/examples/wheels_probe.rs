use plant::aircraft::Aircraft;
use plant::controls::Controls;
use plant::dynamics::{Initial, Plant};
use plant::surface::{Runway, Surface};
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let file = &args[1];
    let surface = Surface::from_name(&args[2]).unwrap();
    let speed: f64 = args[3].parse().unwrap();
    let brake: f64 = args[4].parse().unwrap();
    let wind: f64 = args.get(5).map_or(0.0, |s| s.parse().unwrap());
    let ac = Aircraft::load_with(Path::new(file), &["tire_model=brush".to_string()]).unwrap();
    let mut p = Plant::new(&ac, &Initial::rolling(speed), &Runway::of(surface)).unwrap();
    p.set_controls(Controls {
        brake_left: brake,
        brake_right: brake,
        ..Controls::default()
    });
    p.set_wind(glam::DVec3::new(0.0, wind, 0.0));
    let dt = 0.001;
    let mut last = p.wheel_outputs();
    let mut worst = 0.0f64;
    let mut worst_t = 0.0;
    for k in 0..400_000 {
        p.step(dt);
        let w = p.wheel_outputs();
        for i in 0..p.gear_count() {
            if w[i].fz_lbf > 1.0 {
                let d = (w[i].fx_lbf - last[i].fx_lbf).hypot(w[i].fy_lbf - last[i].fy_lbf)
                    / w[i].fz_lbf;
                if d > worst {
                    worst = d;
                    worst_t = p.time_s;
                }
                if d > 0.005 {
                    println!(
                        "  step {d:.4} at {:.3} wheel {i} fx {:.3} S {:.3}",
                        p.time_s,
                        w[i].fx_lbf / w[i].fz_lbf,
                        w[i].slip_ratio
                    );
                }
            }
        }
        if std::env::var("TRACE").is_ok() && k < 25 {
            println!(
                "k {k} T0 {:.2} T1 {:.2} om0 {:.4} om1 {:.4} fx0 {:.2} fx1 {:.2} z0 {:?} z1 {:?}",
                w[0].brake_torque_lbf_ft,
                w[1].brake_torque_lbf_ft,
                w[0].omega_radps,
                w[1].omega_radps,
                w[0].fx_lbf,
                w[1].fx_lbf,
                p.state.stick_ft[0],
                p.state.stick_ft[1]
            );
        }
        last = w;
        if k % std::env::var("EVERY").map_or(250, |s| s.parse().unwrap()) == 0 {
            let v = p.ground_velocity_fps();
            let b = p.wheel_brakes();
            let mut line = format!(
                "t {:6.2} x {:8.1} y {:6.2} u {:7.2} hdg {:6.2}",
                p.time_s,
                p.state.pos_ft.x,
                p.state.pos_ft.y,
                v.x,
                p.heading_rad().to_degrees()
            );
            for i in 0..p.gear_count() {
                line += &format!(
                    " | w{} S {:.3} fx {:.3} fy {:.3} T {:.0}{}",
                    i,
                    w[i].slip_ratio,
                    w[i].fx_lbf / w[i].fz_lbf.max(1e-9),
                    w[i].fy_lbf / w[i].fz_lbf.max(1e-9),
                    w[i].brake_torque_lbf_ft,
                    if b[i].locked { " L" } else { "" }
                );
            }
            println!("{line}");
        }
        if p.at_rest() && p.time_s > 1.0 {
            println!("rest at t {} x {}", p.time_s, p.state.pos_ft.x);
            break;
        }
    }
    println!("worst step {worst:.4} Fz at t {worst_t}");
}
