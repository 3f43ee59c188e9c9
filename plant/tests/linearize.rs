//! The numerically linearized 6-DOF plant against the analytic 2-DOF model (paper A matrix).

use std::path::PathBuf;

use plant::aircraft::Aircraft;
use plant::linear::{LoadSplit, rollout_model};
use plant::linearize::linearize;

fn sgs() -> Aircraft {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft/sgs_1_34.toml");
    Aircraft::load(&p).unwrap()
}

#[test]
fn sgs_1_34_at_40_fps_matches_the_analytic_roots_within_2_percent() {
    for xn in [-0.49, 0.49, 1.0] {
        let mut ac = sgs();
        ac.set_main_xn_ft(xn);
        let lin = linearize(&ac, 40.0, 0.0).unwrap();
        let ana = rollout_model(&ac, 40.0, LoadSplit::MainOnly).unwrap();
        for (n, a) in lin.roots.iter().zip(ana.roots.iter()) {
            assert_eq!(n.im, 0.0);
            let rel = (n.re - a.re).abs() / a.re.abs();
            assert!(
                rel < 0.02,
                "XN {xn}: nonlinear {} vs analytic {} ({:.3} %)",
                n.re,
                a.re,
                100.0 * rel
            );
        }
        // Same verdict: the sign of each root.
        assert_eq!(lin.roots[1].re > 0.0, !ana.stable, "XN {xn}");
    }
}
