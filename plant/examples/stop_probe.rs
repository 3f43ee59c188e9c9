use plant::aircraft::Aircraft;
use plant::controls::Controls;
use plant::dynamics::{Initial, Plant};
use plant::surface::{Runway, Surface};
fn main() {
    let ac = Aircraft::load(std::path::Path::new("configs/aircraft/cessna_182.toml")).unwrap();
    let mut p = Plant::new(&ac, &Initial::rolling(85.0), &Runway::of(Surface::Wet)).unwrap();
    let mut last = p.wheel_outputs();
    for k in 0..13000 {
        let t = k as f64 * 0.001;
        p.set_controls(Controls {
            brake_left: (t / 0.25).min(1.0),
            brake_right: (t / 0.25).min(1.0),
            ..Controls::default()
        });
        p.step(0.001);
        let w = p.wheel_outputs();
        if p.time_s > 10.6 && p.time_s < 10.95 {
            let i = 2;
            let b = p.wheel_brakes()[i];
            println!(
                "{:.3} w2 fx {:8.2} fy {:7.2} fz {:6.1} om {:8.4} L {} ramp {:.2} z {:?} | w0 fx {:7.1} L {} u {:.4}",
                p.time_s,
                w[i].fx_lbf,
                w[i].fy_lbf,
                w[i].fz_lbf,
                w[i].omega_radps,
                b.locked,
                b.lock_ramp,
                p.state.stick_ft[i],
                w[0].fx_lbf,
                p.wheel_brakes()[0].locked,
                p.ground_velocity_fps().x
            );
        }
        last = w;
    }
    let _ = last;
}
