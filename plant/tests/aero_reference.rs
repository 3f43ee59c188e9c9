//! The aerodynamic reference point off the c.g. (`[aero] ref_yn_ft`): the forces are those of
//! the aircraft without it and the moments about the reference point itself are too (a
//! reference point is where the coefficients are taken), and at zero sideslip the drag acting
//! behind a point left of the c.g. yaws the nose left (to the side of the point), the lift
//! above a point to the right rolls the aircraft left.

use glam::DVec3;
use plant::aero;
use plant::aircraft::Aircraft;
use plant::controls::Controls;
use std::path::PathBuf;

/// JSBSim's c172x with its reference point moved onto the c.g. (the file has it 0.352 ft left).
fn c172x() -> Aircraft {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft/jsbsim_c172x.toml");
    let mut ac = Aircraft::load(&p).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        ac.aero.ref_yn_ft.is_some(),
        "the import writes the c172x's offset"
    );
    ac.aero.ref_yn_ft = None;
    ac
}

#[test]
fn the_moments_about_the_reference_point_are_the_aircraft_s_without_it() {
    let base = c172x();
    for y in [-0.352, 0.5, 3.0] {
        let mut ac = base.clone();
        ac.aero.ref_yn_ft = Some(y);
        let r = DVec3::new(0.0, y, 0.0);
        for (u, v, w, p, rr) in [
            (50.0, 0.0, 1.0, 0.0, 0.0),
            (50.0, 9.0, 2.0, 0.1, -0.05),
            (20.0, -15.0, -1.0, -0.2, 0.3),
            (-10.0, 4.0, 0.5, 0.0, 0.1),
        ] {
            let (va, om) = (DVec3::new(u, v, w), DVec3::new(p, 0.02, rr));
            let c = Controls {
                rudder_rad: 0.05,
                aileron_rad: -0.03,
                ..Controls::default()
            };
            let a = aero::loads(&base, va, om, &c);
            let b = aero::loads(&ac, va, om, &c);
            assert_eq!(a.force_lbf, b.force_lbf);
            let about_ref = b.moment_ft_lbf - r.cross(b.force_lbf);
            assert!(
                (about_ref - a.moment_ft_lbf).length() <= 1e-9 * (1.0 + a.moment_ft_lbf.length()),
                "y {y}: {about_ref} vs {}",
                a.moment_ft_lbf
            );
        }
    }
}

#[test]
fn drag_behind_a_point_left_of_the_cg_yaws_the_nose_left_and_lift_right_of_it_rolls_left() {
    let mut ac = c172x();
    let straight = DVec3::new(50.0, 0.0, 0.0);
    let none = aero::loads(&ac, straight, DVec3::ZERO, &Controls::default());
    assert_eq!(
        none.moment_ft_lbf.z, 0.0,
        "no yawing moment at zero sideslip on the c.g."
    );
    ac.aero.ref_yn_ft = Some(-0.352);
    let left = aero::loads(&ac, straight, DVec3::ZERO, &Controls::default());
    assert!(left.force_lbf.x < 0.0, "drag");
    assert!(
        left.moment_ft_lbf.z < 0.0,
        "yaws left: {}",
        left.moment_ft_lbf.z
    );
    ac.aero.ref_yn_ft = Some(0.352);
    let right = aero::loads(&ac, straight, DVec3::ZERO, &Controls::default());
    assert!(right.force_lbf.z < 0.0, "lift up");
    assert!(
        right.moment_ft_lbf.x < 0.0,
        "rolls left: {}",
        right.moment_ft_lbf.x
    );
    assert_eq!(right.moment_ft_lbf.z, -left.moment_ft_lbf.z, "mirror");
}
