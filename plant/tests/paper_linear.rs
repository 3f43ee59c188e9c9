//! The paper's small-perturbation conclusions, computed from the shipped aircraft files.

use std::path::PathBuf;

use plant::aircraft::{Aircraft, Caster, Mount};
use plant::linear::{self, LoadSplit, SweepVar, rollout_model};
use plant::tire::TireSigns;

fn aircraft(name: &str) -> Aircraft {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/aircraft")
        .join(name);
    Aircraft::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn sgs_1_34_has_two_real_roots_over_the_gear_range_at_40_fps() {
    let ac = aircraft("sgs_1_34.toml");
    let xs: Vec<f64> = (0..=60).map(|i| -1.5 + f64::from(i) * 0.05).collect();
    for m in linear::sweep(&ac, SweepVar::Xn, &xs, 40.0, LoadSplit::MainOnly) {
        let m = m.unwrap();
        assert_eq!(m.roots[0].im, 0.0, "complex roots at XN {}", m.xn_main_ft);
        assert_eq!(m.roots[1].im, 0.0, "complex roots at XN {}", m.xn_main_ft);
    }
}

#[test]
fn sgs_1_34_diverges_only_with_the_main_wheel_well_ahead_of_the_cg() {
    let ac = aircraft("sgs_1_34.toml");
    // Every aft and slightly forward position is stable at 40 ft/s; well ahead, one real root
    // diverges and grows as the wheel moves forward.
    for xn in [-1.5, -0.49, 0.0, 0.49, 0.7] {
        let mut a = ac.clone();
        a.set_main_xn_ft(xn);
        assert!(
            rollout_model(&a, 40.0, LoadSplit::MainOnly).unwrap().stable,
            "XN {xn}"
        );
    }
    let root_at = |xn: f64| {
        let mut a = ac.clone();
        a.set_main_xn_ft(xn);
        let m = rollout_model(&a, 40.0, LoadSplit::MainOnly).unwrap();
        assert!(m.roots[0].re < 0.0 && m.roots[1].im == 0.0);
        m.roots[1].re
    };
    assert!(root_at(1.0) > 0.0 && root_at(1.5) > root_at(1.0));
}

/// The SGS 1-34 with the paper's Table 1 data only: no aligning torque (Table 1 gives none).
fn sgs_table_1() -> Aircraft {
    let mut ac = aircraft("sgs_1_34.toml");
    for g in &mut ac.gear {
        g.n_alpha_ft_per_rad = 0.0;
    }
    ac
}

#[test]
fn sgs_1_34_divergence_boundary_is_the_papers_0_7_ft() {
    // Paper: "divergence ... only when the wheel is more than 0.7 ft ahead", a figure whose
    // plot carries the label VEL = 20 fps. One significant digit: 0.7 +/- 0.05 ft.
    let x = linear::divergence_xn(&sgs_table_1(), 20.0, LoadSplit::MainOnly, 0.0, 1.5).unwrap();
    assert!((x - 0.7).abs() < 0.05, "boundary at {x} ft at 20 ft/s");
}

#[test]
fn the_aligning_torque_is_stabilizing_for_a_main_wheel_ahead_of_the_cg() {
    // With the pneumatic trail behind the wheel the cornering force acts n_alpha/y_alpha aft
    // of it, so the divergence boundary moves forward by about that trail (a closed form of
    // the force point, independent of the A matrix); the printed Eq. 5 moves it aft instead.
    let base = sgs_table_1();
    let x0 = linear::divergence_xn(&base, 40.0, LoadSplit::MainOnly, 0.0, 1.5).unwrap();
    for n_alpha in [0.07, 0.3] {
        let trail = n_alpha / 7.2;
        for (signs, dir) in [(TireSigns::Physical, 1.0), (TireSigns::PaperEq5, -1.0)] {
            let mut ac = base.clone();
            ac.tire_signs = signs;
            for g in &mut ac.gear {
                g.n_alpha_ft_per_rad = n_alpha;
            }
            let x = linear::divergence_xn(&ac, 40.0, LoadSplit::MainOnly, 0.0, 1.5).unwrap();
            let shift = x - x0;
            assert!(
                (shift - dir * trail).abs() < 0.1 * trail,
                "{signs:?} n_alpha {n_alpha}: boundary moved {shift} ft, trail {trail} ft"
            );
            // And at a divergent position the physical torque lowers the divergent root.
            let mut at = ac.clone();
            at.set_main_xn_ft(1.0);
            let mut without = base.clone();
            without.set_main_xn_ft(1.0);
            let r = rollout_model(&at, 40.0, LoadSplit::MainOnly).unwrap().roots[1].re;
            let r0 = rollout_model(&without, 40.0, LoadSplit::MainOnly)
                .unwrap()
                .roots[1]
                .re;
            assert_eq!(
                r < r0,
                signs == TireSigns::Physical,
                "{signs:?}: {r} vs {r0}"
            );
        }
    }
}

#[test]
fn sgs_1_34_tires_dominate_the_aero_terms_at_40_fps() {
    let m = rollout_model(&aircraft("sgs_1_34.toml"), 40.0, LoadSplit::MainOnly).unwrap();
    assert!(m.tire_total.dyv.abs() > 10.0 * m.aero.yv.abs());
}

#[test]
fn cessna_182_is_stable_complex_at_40_and_60_fps_with_the_actual_gear() {
    let ac = aircraft("cessna_182.toml");
    for u in [40.0, 60.0] {
        let m = rollout_model(&ac, u, LoadSplit::MainOnly).unwrap();
        assert!(m.stable, "{u} fps");
        assert!(m.roots[0].im != 0.0, "complex pair at {u} fps");
        assert!((m.roots[0].im + m.roots[1].im).abs() < 1e-12);
        for xn in [-2.5, -2.0, -1.5, -1.3, -1.0] {
            let mut a = ac.clone();
            a.set_main_xn_ft(xn);
            let m = rollout_model(&a, u, LoadSplit::MainOnly).unwrap();
            assert!(
                m.stable && m.roots[0].im != 0.0,
                "aft gear XN {xn} at {u} fps"
            );
        }
    }
}

#[test]
fn cessna_182_gets_a_real_unstable_root_with_the_gear_slightly_ahead() {
    let ac = aircraft("cessna_182.toml");
    for u in [20.0, 40.0, 60.0] {
        let x = linear::divergence_xn(&ac, u, LoadSplit::MainOnly, -1.3, 1.5).unwrap();
        assert!(
            x > 0.0 && x < 0.5,
            "divergence starts at XN {x} ft at {u} fps"
        );
        let mut a = ac.clone();
        a.set_main_xn_ft(x + 0.1);
        let m = rollout_model(&a, u, LoadSplit::MainOnly).unwrap();
        assert!(!m.stable && m.roots[1].im == 0.0 && m.roots[1].re > 0.0);
    }
}

#[test]
fn boeing_747_balanced_loads_cancel_the_cornering_part_of_the_tire_static_stability() {
    // Eq. 10 makes the y_alpha part of the tire dNv vanish whatever y_alpha is: doubling or
    // halving every tire's cornering slope leaves the tire dNv unchanged, and what is left is
    // the aligning torque's, stabilizing (dNv > 0) with the physical sign.
    let ac = aircraft("boeing_747_100.toml");
    for u in [20.0, 100.0, 250.0] {
        let base = rollout_model(&ac, u, LoadSplit::Balanced).unwrap();
        for k in [0.5, 2.0] {
            let mut a = ac.clone();
            for g in &mut a.gear {
                g.y_alpha_per_rad *= k;
            }
            let m = rollout_model(&a, u, LoadSplit::Balanced).unwrap();
            assert!(
                (m.tire_total.dnv - base.tire_total.dnv).abs() < 1e-9 * base.tire_total.dnv.abs(),
                "y_alpha x{k} at {u} ft/s: {} vs {}",
                m.tire_total.dnv,
                base.tire_total.dnv
            );
            // The cornering slope still sets the yaw damping.
            assert!(m.tire_total.dnr < 0.0);
        }
        assert!(base.tire_total.dnv > 0.0, "aligning torque stabilizes");
    }
}

#[test]
fn boeing_747_is_stable_from_20_to_250_fps_balanced_and_main_only() {
    let ac = aircraft("boeing_747_100.toml");
    let us: Vec<f64> = (0..=46).map(|i| 20.0 + f64::from(i) * 5.0).collect();
    for load in [LoadSplit::Balanced, LoadSplit::MainOnly] {
        for m in linear::sweep(&ac, SweepVar::Speed, &us, 0.0, load) {
            let m = m.unwrap();
            assert!(m.stable, "{load} at {} fps: {:?}", m.speed_fps, m.roots);
        }
    }
}

/// The Cessna 182 with its nose wheel castering freely, as this model had it before the pedal
/// steering (the real wheel casters past its 11 deg of pedal steering, with a brake).
fn cessna_182_castering_nose() -> Aircraft {
    let mut ac = aircraft("cessna_182.toml");
    let nose = ac.gear.iter_mut().find(|g| g.name == "nose").unwrap();
    assert!(matches!(nose.mount, Mount::Steerable { .. }));
    nose.mount = Mount::Castering(Caster {
        omega_rad_per_s: 20.0,
        zeta: 0.5,
        stop_rad: 30f64.to_radians(),
        lockable: false,
    });
    ac
}

#[test]
fn the_paper_s_cessna_182_results_do_not_depend_on_how_the_unloaded_nose_wheel_is_held() {
    // Main-only loads leave the nose wheel out of the linear model: steered or castering, the
    // same A matrix.
    let (steered, castering) = (aircraft("cessna_182.toml"), cessna_182_castering_nose());
    for u in [20.0, 40.0, 60.0] {
        let a = rollout_model(&steered, u, LoadSplit::MainOnly).unwrap();
        let b = rollout_model(&castering, u, LoadSplit::MainOnly).unwrap();
        assert_eq!(a.a, b.a, "{u} fps");
    }
}

#[test]
fn fig_9_unloading_the_nose_raises_the_trace_so_eq_6_cannot_give_the_figure() {
    // The trace of A is the sum of the roots. Shifting the whole load onto the main gear
    // removes the nose tire's long-arm `Fz XN^2` yaw damping: the trace rises (less negative)
    // at every speed, so the large root cannot move far more negative while the small root
    // stays put, the pattern of the paper's Fig. 9.
    let ac = aircraft("boeing_747_100.toml");
    for u in [20.0, 50.0, 100.0, 150.0, 200.0, 250.0] {
        let b = rollout_model(&ac, u, LoadSplit::Balanced).unwrap();
        let m = rollout_model(&ac, u, LoadSplit::MainOnly).unwrap();
        let tr = |r: &[linear::Root; 2]| r[0].re + r[1].re;
        assert!(tr(&m.roots) > tr(&b.roots), "{u} ft/s");
    }
}

#[test]
fn fig_9_is_reproduced_when_the_balanced_nose_tire_adds_no_cornering_terms() {
    // The variant: balanced loads, the nose tire carrying its share but contributing no
    // cornering terms. Against it, all the load on the main gear drives the large root more
    // negative (the paper: off scale) while the small root barely moves.
    let ac = aircraft("boeing_747_100.toml");
    for u in [20.0, 60.0, 100.0] {
        let v = rollout_model(&ac, u, LoadSplit::BalancedNoAuxCornering).unwrap();
        let m = rollout_model(&ac, u, LoadSplit::MainOnly).unwrap();
        assert!(v.stable && m.stable);
        assert!(
            v.roots.iter().chain(&m.roots).all(|r| r.im == 0.0),
            "real roots at {u}"
        );
        let large = m.roots[0].re / v.roots[0].re - 1.0;
        let small = (m.roots[1].re / v.roots[1].re - 1.0).abs();
        assert!(
            large > 0.05,
            "large root {:.1} % more negative at {u}",
            100.0 * large
        );
        assert!(
            small < 0.03,
            "small root moved {:.1} % at {u}",
            100.0 * small
        );
        // With Eq. 6 applied to the nose too the small root moves by far more than that.
        let full = rollout_model(&ac, u, LoadSplit::Balanced).unwrap();
        assert!((m.roots[1].re / full.roots[1].re - 1.0).abs() > 0.2);
    }
}

#[test]
fn airborne_speed_is_an_error_not_a_root() {
    let ac = aircraft("sgs_1_34.toml");
    assert!(matches!(
        rollout_model(&ac, 200.0, LoadSplit::MainOnly),
        Err(linear::LinearError::Airborne { .. })
    ));
    assert!(rollout_model(&ac, 0.0, LoadSplit::MainOnly).is_err());
    assert!(rollout_model(&ac, f64::NAN, LoadSplit::MainOnly).is_err());
}

/// The 747 with its nose wheel castering (Eq. 8 for the nose tire): the reading in which the
/// balanced nose carries load but, as the paper says of castering wheels, adds only `mu` terms.
fn boeing_747_castering_nose() -> Aircraft {
    let mut ac = aircraft("boeing_747_100.toml");
    let nose = ac.gear.iter_mut().find(|g| g.name == "nose").unwrap();
    nose.mount = Mount::Castering(Caster {
        omega_rad_per_s: 20.0,
        zeta: 0.5,
        stop_rad: 70f64.to_radians(),
        lockable: false,
    });
    ac
}

/// `(large, small)` root of the 747 at `u` under a load split, while both are real.
fn real_roots(ac: &Aircraft, u: f64, load: LoadSplit) -> (f64, f64) {
    let m = rollout_model(ac, u, load).unwrap();
    assert!(
        m.roots.iter().all(|r| r.im == 0.0),
        "{load} at {u}: {:?}",
        m.roots
    );
    (m.roots[0].re, m.roots[1].re)
}

#[test]
fn fig_9_a_castering_nose_reads_as_no_nose_cornering_and_the_printed_sign_reads_as_eq_6() {
    // Two more readings of Fig. 9 (docs/physics.md, "The paper's Fig. 9"): the balanced nose
    // tire castering (Eq. 8) gives the roots of the balanced nose tire adding no cornering at
    // all, within 7 %; the printed sign of the aligning torque (tire_signs = "paper_eq5")
    // moves the Eq. 6 roots by less than 0.5 %, so it changes none of the verdicts.
    let ac = aircraft("boeing_747_100.toml");
    let cast = boeing_747_castering_nose();
    let mut printed = ac.clone();
    printed.tire_signs = TireSigns::PaperEq5;
    for u in [20.0, 60.0, 100.0] {
        let none = real_roots(&ac, u, LoadSplit::BalancedNoAuxCornering);
        let c = real_roots(&cast, u, LoadSplit::Balanced);
        assert!((c.0 / none.0 - 1.0).abs() < 0.01 && (c.1 / none.1 - 1.0).abs() < 0.07);
        let eq6 = real_roots(&ac, u, LoadSplit::Balanced);
        let p = real_roots(&printed, u, LoadSplit::Balanced);
        assert!((p.0 / eq6.0 - 1.0).abs() < 0.005 && (p.1 / eq6.1 - 1.0).abs() < 0.005);
        // A castering nose leaves the main tire's static stability standing: dNv does not
        // vanish.
        let dnv = |a: &Aircraft, l| rollout_model(a, u, l).unwrap().tire_total.dnv;
        let main_only = dnv(&ac, LoadSplit::MainOnly);
        assert!(dnv(&cast, LoadSplit::Balanced) > 0.9 * main_only);
        assert!(dnv(&ac, LoadSplit::Balanced).abs() < 0.01 * main_only);
    }
}

#[test]
fn fig_9_no_reading_both_cancels_dnv_and_keeps_the_small_root_when_the_nose_unloads() {
    // "ΔNv vanishes" needs the nose tire's cornering at the main tire's y_alpha. Whatever that
    // common y_alpha is, the balanced small root is the nose tire's long-arm yaw damping, and
    // unloading the nose moves it by far more than "slightly" (the figure's other claim).
    let ac = aircraft("boeing_747_100.toml");
    for k in [0.5, 1.0, 2.0] {
        let mut a = ac.clone();
        for g in &mut a.gear {
            g.y_alpha_per_rad *= k;
            g.n_alpha_ft_per_rad = 0.0;
        }
        for u in [20.0, 60.0] {
            let b = rollout_model(&a, u, LoadSplit::Balanced).unwrap();
            assert!(b.tire_total.dnv.abs() < 1e-12, "y_alpha x{k} at {u}");
            let bal = real_roots(&a, u, LoadSplit::Balanced);
            let main = rollout_model(&a, u, LoadSplit::MainOnly).unwrap().roots;
            let slowest = main[1].re.max(main[0].re);
            assert!(
                slowest > 0.7 * bal.1,
                "y_alpha x{k} at {u}: small root {} -> {slowest}",
                bal.1
            );
        }
    }
}

#[test]
fn boeing_747_is_stable_from_20_to_250_fps_for_every_nose_share_up_to_balanced() {
    // Conclusion 6: "directionally stable over the landing rollout airspeed range, for a
    // range of relative loadings of main and nose gears", under either sign of the
    // aligning torque.
    let ac = aircraft("boeing_747_100.toml");
    let mut printed = ac.clone();
    printed.tire_signs = TireSigns::PaperEq5;
    let balanced = 5.3 / (76.8 + 5.3);
    let us: Vec<f64> = (0..=46).map(|i| 20.0 + 5.0 * i as f64).collect();
    for a in [&ac, &printed] {
        for i in 0..=10 {
            let f = balanced * i as f64 / 10.0;
            for m in linear::sweep(a, SweepVar::Speed, &us, 0.0, LoadSplit::NoseFraction(f)) {
                let m = m.unwrap();
                assert!(
                    m.stable,
                    "nose share {f} at {} fps: {:?}",
                    m.speed_fps, m.roots
                );
            }
        }
    }
}
