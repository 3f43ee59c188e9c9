//! The numerically linearized 6-DOF plant against the analytic 2-DOF model (paper A matrix),
//! built with the plant's own static wheel loads, and, for castering wheels, against the
//! 2-DOF model extended by each caster's angle and rate.

use std::path::PathBuf;

use plant::aircraft::Aircraft;
use plant::linear::{Root, caster_model, rollout_model_with_loads};
use plant::linearize::{Linearized, Trim, linearize};
use plant::surface::{Runway, Surface};

fn aircraft(name: &str) -> Aircraft {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/aircraft")
        .join(name);
    Aircraft::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn dry() -> Runway {
    Runway::of(Surface::Dry)
}

/// The largest relative distance between paired roots.
fn worst(plant: &[Root], model: &[Root]) -> f64 {
    assert_eq!(plant.len(), model.len());
    plant
        .iter()
        .zip(model)
        .map(|(n, a)| (n.re - a.re).hypot(n.im - a.im) / a.re.hypot(a.im))
        .fold(0.0, f64::max)
}

fn check_2dof(ac: &Aircraft, lin: &Linearized, what: &str) {
    let ana = rollout_model_with_loads(ac, lin.speed_fps, &lin.wheel_loads_lbf).unwrap();
    let rel = worst(&lin.roots, &ana.roots);
    assert!(
        rel < 0.02,
        "{what}: plant {:?} vs 2-DOF {:?} ({:.3} %)",
        lin.roots,
        ana.roots,
        100.0 * rel
    );
    assert_eq!(
        lin.roots.iter().all(Root::is_stable),
        ana.stable,
        "{what}: same verdict"
    );
}

#[test]
fn sgs_1_34_at_40_fps_matches_the_analytic_roots_within_2_percent() {
    for xn in [-0.49, 0.49, 1.0] {
        let mut ac = aircraft("sgs_1_34.toml");
        ac.set_main_xn_ft(xn);
        // The paper's sailplane runs hold a level attitude: only the main wheel is loaded.
        let lin = linearize(&ac, &dry(), &Trim::rolling(40.0)).unwrap();
        check_2dof(&ac, &lin, &format!("SGS XN {xn}"));
    }
}

#[test]
fn cessna_182_at_its_static_loads_matches_the_analytic_roots_within_2_percent() {
    let ac = aircraft("cessna_182.toml");
    for u in [20.0, 40.0, 60.0] {
        let lin = linearize(
            &ac,
            &dry(),
            &Trim {
                settle_pitch: true,
                ..Trim::rolling(u)
            },
        )
        .unwrap();
        let nose = ac
            .gear
            .iter()
            .position(|g| g.role == plant::aircraft::GearRole::Nose);
        assert!(
            lin.wheel_loads_lbf[nose.unwrap()] > 0.0,
            "the nose wheel carries load"
        );
        check_2dof(&ac, &lin, &format!("Cessna at {u} ft/s"));
        if !lin.casters.is_empty() {
            let ext = caster_model(&ac, u, &lin.wheel_loads_lbf).unwrap();
            let rel = worst(&lin.roots_full, &ext.roots);
            assert!(rel < 0.02, "Cessna caster model {:.3} %", 100.0 * rel);
        }
    }
}

#[test]
fn weick_tricycle_matches_the_caster_model_and_the_quasi_static_eq8() {
    let ac = aircraft("weick_tricycle.toml");
    for u in [10.0, 20.0] {
        let lin = linearize(
            &ac,
            &dry(),
            &Trim {
                settle_pitch: true,
                ..Trim::rolling(u)
            },
        )
        .unwrap();
        assert_eq!(lin.casters.len(), 1);
        // Casters held at equilibrium: Eq. 8 with the plant's loads.
        check_2dof(&ac, &lin, &format!("Weick tricycle at {u} ft/s"));
        // Casters with their own dynamics: the extended model, every root.
        let ext = caster_model(&ac, u, &lin.wheel_loads_lbf).unwrap();
        let rel = worst(&lin.roots_full, &ext.roots);
        assert!(
            rel < 0.02,
            "at {u} ft/s: plant {:?} vs caster model {:?} ({:.3} %)",
            lin.roots_full,
            ext.roots,
            100.0 * rel
        );
        assert!(ext.stable, "the tricycle is stable");
    }
}
