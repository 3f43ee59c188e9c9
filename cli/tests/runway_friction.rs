//! The runway surface bounds every tire and skid force: one friction circle per tire.

use std::path::PathBuf;

use rollout_tests::Guarded;
use runtime::inproc;

fn run(name: &str, set: &[&str]) -> inproc::BatchResult {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/scenarios")
        .join(format!("{name}.toml"));
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let (sc, pilot) = inproc::load(&path, &set).unwrap_or_else(|e| panic!("{e:#}"));
    inproc::run(&sc, &pilot).unwrap_or_else(|e| panic!("{e:#}"))
}

#[test]
fn no_wheel_ever_exceeds_the_surface_friction_limit() {
    // Runs that slide: a ground loop, a braked swerve, on every surface.
    for surface in ["dry", "wet", "snow", "ice"] {
        for (name, extra) in [
            ("weick_tailwheel", vec![]),
            (
                "sgs_1_34_bank_into_swerve",
                vec!["pilot.brake=1.0", "duration_s=20"],
            ),
        ] {
            let s = format!("runway.surface={surface}");
            let mut set = vec![s.as_str()];
            set.extend(extra);
            let r = run(name, &set);
            let mu = r.summary.runway_mu_max;
            assert_eq!(r.summary.runway_surface, surface);
            let mut worst: f64 = 0.0;
            for st in &r.states {
                for w in st.active_wheels().iter().filter(|w| w.fz_lbf > 0.0) {
                    let used = w.fx_lbf.hypot(w.fy_lbf) / (mu * w.fz_lbf);
                    assert!(
                        used <= 1.0 + 1e-9,
                        "{name} on {surface} at {} s: {:.4} of the limit",
                        st.time_s,
                        used
                    );
                    worst = worst.max(used);
                }
            }
            if surface == "ice" {
                // The Weick model's tires saturate at the peak; the sailplane's brake asks
                // 0.32 of its load with no anti-skid, so its main wheel locks and slides at the
                // sliding coefficient, 0.05 / 0.08 of the peak.
                let want = if name == "weick_tailwheel" {
                    1.0
                } else {
                    r.summary.runway_mu_slide / mu
                };
                assert!(
                    (worst - want).abs() < 1e-3,
                    "{name}: the most used on ice is {worst} of the peak, not {want}"
                );
            }
        }
    }
}

#[test]
fn a_custom_surface_takes_its_mu_max_and_a_named_one_its_table_value() {
    let r = run(
        "weick_tricycle",
        &[
            "runway.surface=custom",
            "runway.mu_max=0.3",
            "runway.mu_slide=0.2",
            "duration_s=0.1",
        ],
    );
    assert_eq!(
        (r.summary.runway_mu_max, r.summary.runway_mu_slide),
        (0.3, 0.2)
    );
    let r = run("weick_tricycle", &["runway.surface=ice", "duration_s=0.1"]);
    assert_eq!(
        (r.summary.runway_mu_max, r.summary.runway_mu_slide),
        (0.08, 0.05)
    );
}

/// `rollout simulate weick_tricycle --set ...`: its exit code and standard error.
fn simulate(set: &[&str]) -> (Option<i32>, String) {
    let sc =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/scenarios/weick_tricycle.toml");
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_rollout"));
    cmd.arg("simulate").arg(&sc);
    for s in set {
        cmd.args(["--set", s]);
    }
    let out = std::env::temp_dir().join(format!("runway_friction_{}", std::process::id()));
    let o = cmd
        .arg("--out")
        .arg(&out)
        .output_within(std::time::Duration::from_secs(120));
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn a_custom_surface_needs_both_coefficients_and_static_friction_at_least_the_sliding() {
    for (set, key, says) in [
        (
            vec!["runway.surface=custom", "runway.mu_max=0.3"],
            "runway.mu_slide",
            "missing",
        ),
        (
            vec![
                "runway.surface=custom",
                "runway.mu_max=0.3",
                "runway.mu_slide=0.4",
            ],
            "runway.mu_slide",
            "above the static friction runway.mu_max = 0.3; must be in [0.01, mu_max]",
        ),
        (
            vec!["runway.mu_slide=0.4"],
            "runway.mu_slide",
            "not allowed with surface = \"dry\"",
        ),
    ] {
        let (code, err) = simulate(&set);
        assert_eq!(code, Some(2), "{set:?}: {err}");
        assert!(
            err.contains("weick_tricycle.toml") && err.contains(key) && err.contains(says),
            "{set:?}: {err}"
        );
    }
}
