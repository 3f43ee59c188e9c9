use glam::DVec3;
use plant::aircraft::Aircraft;
use plant::controls::Controls;
use plant::dynamics::{Initial, Plant};
use plant::surface::{Runway, Surface};
fn main() {
    let ac = Aircraft::load(std::path::Path::new("configs/aircraft/cessna_182.toml")).unwrap();
    let mut p = Plant::new(&ac, &Initial::rolling(0.0), &Runway::of(Surface::Dry)).unwrap();
    p.set_controls(Controls {
        brake_left: 1.0,
        brake_right: 1.0,
        ..Controls::default()
    });
    let mut locks = [0u32; 8];
    let mut prev = [true; 8];
    for k in 0..120_000 {
        let t = k as f64 * 0.001;
        let w = 20.0 * (t / 2.0).min(1.0) * (1.0 + 0.3 * (std::f64::consts::TAU * 0.7 * t).sin());
        p.set_wind(DVec3::new(0.0, w, 0.0));
        p.step(0.001);
        for i in 0..3 {
            let l = p.wheel_brakes()[i].locked;
            if l != prev[i] {
                locks[i] += 1;
                prev[i] = l;
            }
        }
        if k % 10000 == 0 {
            println!(
                "t {t:.1} x {:.3e} y {:.3e} hdg {:.3e} om {:?} z {:?}",
                p.state.pos_ft.x,
                p.state.pos_ft.y,
                p.heading_rad(),
                &p.state.wheel_omega_radps[..3],
                &p.state.stick_ft[..3]
            );
        }
    }
    println!("latch changes {:?}", &locks[..3]);
}
