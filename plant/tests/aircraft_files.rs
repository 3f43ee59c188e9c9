//! Strict parsing of aircraft files: every bad input names the file, the key and the range.

use std::path::{Path, PathBuf};

use plant::aircraft::{Aircraft, Crossflow, Mount};
use plant::controls::Controls;
use plant::dynamics::{Initial, Plant, PlantError};
use plant::surface::{Runway, Surface};

fn sgs_text() -> String {
    std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft/sgs_1_34.toml"),
    )
    .unwrap()
}

fn err_of(text: &str) -> String {
    Aircraft::from_toml_str(Path::new("bad.toml"), text)
        .unwrap_err()
        .to_string()
}

/// Every `*.toml` in `configs/aircraft`, sorted by name.
fn shipped_files() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

/// Whether the origin lies strictly inside the convex hull of `points`: seen from the origin,
/// no angular gap between consecutive points reaches half a turn (else a line through the
/// origin has every point on one side).
fn origin_strictly_inside(points: &[(f64, f64)]) -> bool {
    use std::f64::consts::{PI, TAU};
    let mut angles: Vec<f64> = points.iter().map(|&(x, y)| y.atan2(x)).collect();
    angles.sort_by(f64::total_cmp);
    let wrap = angles.first().unwrap() + TAU - angles.last().unwrap();
    let widest = angles.windows(2).map(|w| w[1] - w[0]).fold(wrap, f64::max);
    points.len() >= 3 && widest < PI - 1e-9
}

#[test]
fn origin_inside_the_hull_is_told_from_outside_and_on_the_edge() {
    let tricycle = [(4.0, 0.0), (-1.0, -3.0), (-1.0, 3.0)];
    assert!(origin_strictly_inside(&tricycle));
    // The c.g. behind the main gear of a tricycle: it would sit on its tail.
    assert!(!origin_strictly_inside(&[
        (6.0, 0.0),
        (1.0, -3.0),
        (1.0, 3.0)
    ]));
    // On the line of the mains: balanced on an edge, not inside.
    assert!(!origin_strictly_inside(&[
        (4.0, 0.0),
        (0.0, -3.0),
        (0.0, 3.0)
    ]));
    // A bicycle gear alone has no area.
    assert!(!origin_strictly_inside(&[(4.0, 0.0), (-4.0, 0.0)]));
}

/// Every shipped aircraft file (the directory's listing, not a list here) loads, and its data
/// describes an aircraft that can stand: physical inertias, the c.g. over its gear in plan
/// view, and, left standing with the brakes on, the plant comes to rest upright with the c.g.
/// above the runway and the gear carrying the weight.
#[test]
fn every_shipped_aircraft_loads_and_stands_on_its_gear() {
    // Standard gravity, ft/s^2.
    const G_FPS2: f64 = 32.174;
    let files = shipped_files();
    assert!(!files.is_empty(), "no aircraft files");
    for p in files {
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let ac = Aircraft::load(&p).unwrap_or_else(|e| panic!("{e}"));
        assert!(ac.main_xn_ft().is_some(), "{name}: no main gear");
        // A positive-definite inertia tensor (I_xy = I_yz = 0 by symmetry).
        let m = &ac.mass;
        assert!(
            m.ixx_slug_ft2 > 0.0 && m.iyy_slug_ft2 > 0.0 && m.izz_slug_ft2 > 0.0,
            "{name}: {m:?}"
        );
        assert!(
            m.ixz_slug_ft2.powi(2) < m.ixx_slug_ft2 * m.izz_slug_ft2,
            "{name}: I_xz^2 not below I_x I_z: {m:?}"
        );
        let plan: Vec<(f64, f64)> = ac.gear.iter().map(|g| (g.xn_ft, g.yn_ft)).collect();
        assert!(
            origin_strictly_inside(&plan),
            "{name}: the c.g. is not over the gear in plan view: {plan:?}"
        );
        // Settled in pitch on its gear, or, for gear with one station on the axis (the
        // sailplane's one main wheel), held level and let go.
        let standing = Initial::rolling(0.0);
        let runway = Runway::of(Surface::Dry);
        let mut plant = match Plant::new(&ac, &standing, &runway) {
            Ok(p) => p,
            Err(PlantError::NoPitchBalance { .. }) => Plant::new(
                &ac,
                &Initial {
                    settle_pitch: false,
                    ..standing
                },
                &runway,
            )
            .unwrap_or_else(|e| panic!("{name}: {e}")),
            Err(e) => panic!("{name}: {e}"),
        };
        plant.set_controls(Controls {
            brake_left: 1.0,
            brake_right: 1.0,
            ..Controls::default()
        });
        for _ in 0..10_000 {
            plant.step(0.001);
        }
        assert!(plant.at_rest(), "{name}: not at rest after 10 s");
        // z is down: the c.g. above the runway.
        assert!(
            plant.state.pos_ft.z < 0.0,
            "{name}: {:?}",
            plant.state.pos_ft
        );
        let (bank, pitch) = plant.bank_pitch_rad();
        assert!(
            bank.abs() < 1f64.to_radians() && pitch.abs() < 15f64.to_radians(),
            "{name}: rests at bank {:.2} deg, pitch {:.2} deg",
            bank.to_degrees(),
            pitch.to_degrees()
        );
        let loads = plant.wheel_outputs();
        assert!(loads.iter().all(|w| w.fz_lbf >= 0.0), "{name}: {loads:?}");
        let weight_lbf = m.mass_slug * G_FPS2;
        let carried_lbf: f64 = loads.iter().map(|w| w.fz_lbf).sum();
        assert!(
            (carried_lbf - weight_lbf).abs() < 1e-3 * weight_lbf,
            "{name}: the gear carries {carried_lbf} lbf of a {weight_lbf} lbf weight"
        );
    }
}

#[test]
fn missing_key_names_file_key_and_range() {
    let e = err_of(&sgs_text().replace("mass_slug = 26.0", ""));
    assert!(
        e.contains("bad.toml") && e.contains("mass.mass_slug") && e.contains("missing"),
        "{e}"
    );
    assert!(e.contains("[0.001, 10000000] slug"), "{e}");
}

#[test]
fn side_parts_are_range_checked_with_file_key_and_range() {
    let text = sgs_text();
    // The SGS 1-34 lists pod, tail_boom, fin; `line(k, i)` is the i-th line starting `k =`.
    let line = |key: &str, i: usize| {
        text.lines()
            .filter(|l| l.starts_with(&format!("{key} =")))
            .nth(i)
            .unwrap_or_else(|| panic!("no {key} line {i}"))
            .to_string()
    };
    let with = |key: &str, i: usize, new: &str| text.replacen(&line(key, i), new, 1);
    for (bad, key, got, range) in [
        // A part needs some area: negative and zero are refused.
        (
            with("area_ft2", 1, "area_ft2 = -18.0"),
            "aero.side_parts[1].area_ft2",
            "-18",
            "[0.001, 100000] ft^2",
        ),
        (
            with("area_ft2", 0, "area_ft2 = 0.0"),
            "aero.side_parts[0].area_ft2",
            "got 0",
            "[0.001, 100000] ft^2",
        ),
        (
            with("cd", 2, "cd = -1.2"),
            "aero.side_parts[2].cd",
            "-1.2",
            "[0, 3]",
        ),
        (
            with("cd", 2, "cd = 3.5"),
            "aero.side_parts[2].cd",
            "3.5",
            "[0, 3]",
        ),
        (
            with("xn_ft", 0, "xn_ft = nan"),
            "aero.side_parts[0].xn_ft",
            "NaN",
            "[-500, 500] ft",
        ),
    ] {
        let e = err_of(&bad);
        assert!(
            e.contains("bad.toml") && e.contains(&format!("`{key}`")) && e.contains(got),
            "{key}: {e}"
        );
        assert!(e.contains(range), "{key}: {e}");
    }
    // Every key of a part is required, and the error gives what it must be.
    for (gone, key, range) in [
        (
            line("xn_ft", 1),
            "aero.side_parts[1].xn_ft",
            "[-500, 500] ft",
        ),
        (line("cd", 0), "aero.side_parts[0].cd", "[0, 3]"),
        (
            line("area_ft2", 2),
            "aero.side_parts[2].area_ft2",
            "[0.001, 100000] ft^2",
        ),
        (
            "name = \"tail_boom\"".to_string(),
            "aero.side_parts[1].name",
            "a string",
        ),
    ] {
        let e = err_of(&text.replacen(&gone, "", 1));
        assert!(
            e.contains("bad.toml")
                && e.contains(&format!("`{key}`"))
                && e.contains("missing")
                && e.contains(range),
            "{key}: {e}"
        );
    }
    // An unknown key in a part, and the hand-summed keys the parts replace, are refused.
    let e = err_of(&text.replacen("name = \"fin\"", "name = \"fin\"\narea_m2 = 1.0", 1));
    assert!(
        e.contains("`aero.side_parts[2].area_m2`")
            && e.contains("unknown key")
            && e.contains("name, area_ft2, xn_ft, cd"),
        "{e}"
    );
    for old in [
        "side_area_ft2 = 60.0",
        "side_area_xn_ft = -3.6",
        "crossflow_cd = 0.89",
    ] {
        let e = err_of(&text.replacen("cy_dr_per_rad", &format!("{old}\ncy_dr_per_rad"), 1));
        let key = old.split(' ').next().unwrap();
        assert!(
            e.contains(&format!("`aero.{key}`"))
                && e.contains("unknown key")
                && e.contains("side_parts"),
            "{e}"
        );
    }
}

#[test]
fn side_parts_absent_or_empty_mean_no_crossflow_and_elements_must_be_tables() {
    let weick = text_of("weick_tailwheel.toml");
    assert!(!weick.lines().any(|l| l.starts_with("[[aero.side_parts]]")));
    let absent = Aircraft::from_toml_str(Path::new("ok.toml"), &weick).unwrap();
    let empty_text = weick.replacen("[aero]", "[aero]\nside_parts = []", 1);
    let empty = Aircraft::from_toml_str(Path::new("ok.toml"), &empty_text).unwrap();
    assert_eq!(absent, empty);
    assert!(absent.aero.side_parts().is_empty());
    assert_eq!(*absent.aero.crossflow(), Crossflow::default());
    let e = err_of(&weick.replacen("[aero]", "[aero]\nside_parts = [1.0]", 1));
    assert!(
        e.contains("`aero.side_parts[0]`") && e.contains("must be a table"),
        "{e}"
    );
    let many: String = (0..65)
        .map(|i| {
            format!(
                "\n[[aero.side_parts]]\nname = \"p{i}\"\narea_ft2 = 1.0\nxn_ft = 0.0\ncd = 1.0\n"
            )
        })
        .collect();
    let e = err_of(&weick.replacen("\n[controls]", &format!("{many}\n[controls]"), 1));
    assert!(
        e.contains("`aero.side_parts`") && e.contains("0 to 64 tables") && e.contains("65"),
        "{e}"
    );
}

#[test]
fn side_part_overrides_reach_the_sums() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft/sgs_1_34.toml");
    let base = Aircraft::load(&p).unwrap();
    let ac = Aircraft::load_with(&p, &["aero.side_parts[2].cd=1.0".into()]).unwrap();
    assert_eq!(ac.aero.side_parts()[2].cd, 1.0);
    assert_eq!(ac.aero.side_parts()[..2], base.aero.side_parts()[..2]);
    // The fin (behind the c.g.) pulls less: the line of action moves forward, to the mean of
    // the stations weighted by the new drag areas (by hand: 25.296 x 3.2 - 14.688 x 8.3 -
    // 11.0 x 15.0 = -205.9632 ft^3 over 50.984 ft^2 = -4.0398 ft).
    let cf = ac.aero.crossflow();
    assert!((cf.xn_ft + 4.0398).abs() < 1e-4, "{cf:?}");
    assert!((cf.cd_area_ft2 - 50.984).abs() < 1e-9, "{cf:?}");
    assert!(cf.xn_ft > base.aero.crossflow().xn_ft);
    let ac = Aircraft::load_with(&p, &["aero.side_parts.0.area_ft2=40".into()]).unwrap();
    assert_eq!(ac.aero.crossflow().side_area_ft2, 69.0);
    let e = Aircraft::load_with(&p, &["aero.side_parts[3].cd=1".into()])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("3 elements") && e.contains("out of range"),
        "{e}"
    );
    let e = Aircraft::load_with(&p, &["aero.side_parts[0].cd=-1".into()])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sgs_1_34.toml")
            && e.contains("`aero.side_parts[0].cd`")
            && e.contains("[0, 3]"),
        "{e}"
    );
    let e = Aircraft::load_with(&p, &["aero.side_parts[0].drag=1".into()])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown key `drag`") && e.contains("area_ft2"),
        "{e}"
    );
    // A file without parts has none to override.
    let w =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft/weick_tricycle.toml");
    let e = Aircraft::load_with(&w, &["aero.side_parts[0].cd=1".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("`side_parts` is not present"), "{e}");
}

#[test]
fn unknown_key_is_refused() {
    let e = err_of(&sgs_text().replace("mass_slug = 26.0", "mass_slug = 26.0\nmass_kg = 12.0"));
    assert!(
        e.contains("mass.mass_kg") && e.contains("unknown key"),
        "{e}"
    );
}

#[test]
fn out_of_range_and_non_finite_values_are_refused() {
    let e = err_of(&sgs_text().replace("mass_slug = 26.0", "mass_slug = -26.0"));
    assert!(
        e.contains("mass.mass_slug") && e.contains("-26") && e.contains("[0.001"),
        "{e}"
    );
    let e = err_of(&sgs_text().replace("izz_slug_ft2 = 2600.0", "izz_slug_ft2 = nan"));
    assert!(e.contains("mass.izz_slug_ft2") && e.contains("NaN"), "{e}");
    let e = err_of(&sgs_text().replace("span_ft = 49.17", "span_ft = inf"));
    assert!(e.contains("aero.span_ft") && e.contains("inf"), "{e}");
    let e = err_of(&sgs_text().replacen("xn_ft = -0.49", "xn_ft = \"forward\"", 1));
    assert!(
        e.contains("gear[0].xn_ft") && e.contains("finite number"),
        "{e}"
    );
}

#[test]
fn gear_kind_fields_are_cross_checked() {
    let castering = sgs_text().replacen("kind = \"fixed\"", "kind = \"castering\"", 1);
    let e = err_of(&castering);
    assert!(
        e.contains("gear[0].brake_mu_max") && e.contains("not allowed"),
        "{e}"
    );
    let unbraked = castering.replacen("brake_mu_max = 0.3", "", 1);
    let e = err_of(&unbraked);
    assert!(
        e.contains("gear[0].anti_skid") && e.contains("not allowed without brake_mu_max"),
        "{e}"
    );
    let e = err_of(&unbraked.replacen("anti_skid = false", "", 1));
    assert!(
        e.contains("gear[0].caster_omega_rad_per_s") && e.contains("missing"),
        "{e}"
    );
    // A braked unit says whether its brake has anti-skid: no default.
    let e = err_of(&sgs_text().replacen("anti_skid = false", "", 1));
    assert!(
        e.contains("bad.toml")
            && e.contains("gear[0].anti_skid")
            && e.contains("missing; required with brake_mu_max")
            && e.contains("true or false"),
        "{e}"
    );
    let e = err_of(&sgs_text().replacen("anti_skid = false", "anti_skid = 1", 1));
    assert!(e.contains("gear[0].anti_skid"), "{e}");
    let e = err_of(&sgs_text().replacen("kind = \"fixed\"", "kind = \"wobbly\"", 1));
    assert!(
        e.contains("gear[0].kind") && e.contains("fixed, castering, steerable, skid"),
        "{e}"
    );
    let e = err_of(&sgs_text().replacen(
        "strut_damping_lbf_s_per_ft = 300.0",
        "strut_damping_lbf_s_per_ft = 300.0\nsteer_max_deg = 5.0",
        1,
    ));
    assert!(
        e.contains("gear[0].steer_max_deg") && e.contains("not allowed"),
        "{e}"
    );
}

fn text_of(name: &str) -> String {
    std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../configs/aircraft")
            .join(name),
    )
    .unwrap()
}

#[test]
fn steering_and_lock_keys_are_cross_checked() {
    let cessna = text_of("cessna_182.toml");
    // A steerable wheel needs its pedal interconnect; the error gives the range.
    let e = err_of(&cessna.replacen("steer_deg_per_rudder_deg = 0.46", "", 1));
    assert!(
        e.contains("gear[2].steer_deg_per_rudder_deg")
            && e.contains("missing")
            && e.contains("steerable")
            && e.contains("[0, 10] deg per deg"),
        "{e}"
    );
    let e = err_of(&cessna.replacen(
        "steer_deg_per_rudder_deg = 0.46",
        "steer_deg_per_rudder_deg = -0.46",
        1,
    ));
    assert!(
        e.contains("gear[2].steer_deg_per_rudder_deg") && e.contains("-0.46"),
        "{e}"
    );
    // Only a castering wheel may be lockable, and the interconnect is for steerable ones.
    let e = err_of(&cessna.replacen(
        "steer_deg_per_rudder_deg = 0.46",
        "steer_deg_per_rudder_deg = 0.46\nlockable = true",
        1,
    ));
    assert!(
        e.contains("gear[2].lockable") && e.contains("not allowed for kind = \"steerable\""),
        "{e}"
    );
    let with_line =
        |after: &str, line: &str| sgs_text().replacen(after, &format!("{after}\n{line}"), 1);
    let e = err_of(&with_line("brake_mu_max = 0.3", "lockable = false"));
    assert!(
        e.contains("gear[0].lockable") && e.contains("not allowed for kind = \"fixed\""),
        "{e}"
    );
    let e = err_of(&with_line(
        "brake_mu_max = 0.3",
        "steer_deg_per_rudder_deg = 0.5",
    ));
    assert!(
        e.contains("gear[0].steer_deg_per_rudder_deg") && e.contains("not allowed"),
        "{e}"
    );
    let weick = text_of("weick_tailwheel.toml");
    let e = err_of(&weick.replacen(
        "caster_stop_deg = 30.0",
        "caster_stop_deg = 30.0\nlockable = \"yes\"",
        1,
    ));
    assert!(
        e.contains("gear[0].lockable") && e.contains("true or false"),
        "{e}"
    );
    let e = err_of(&weick.replacen(
        "caster_stop_deg = 30.0",
        "caster_stop_deg = 30.0\nsteer_deg_per_rudder_deg = 0.5",
        1,
    ));
    assert!(
        e.contains("gear[0].steer_deg_per_rudder_deg") && e.contains("castering"),
        "{e}"
    );
    let ac = Aircraft::from_toml_str(
        Path::new("ok.toml"),
        &weick.replacen(
            "caster_stop_deg = 30.0",
            "caster_stop_deg = 30.0\nlockable = true",
            1,
        ),
    )
    .unwrap();
    assert!(matches!(ac.gear[0].mount, Mount::Castering(c) if c.lockable));
    // Absent means not lockable.
    let ac = Aircraft::from_toml_str(Path::new("ok.toml"), &weick).unwrap();
    assert!(matches!(ac.gear[0].mount, Mount::Castering(c) if !c.lockable));
}

#[test]
fn zero_wheels_and_syntax_errors_are_refused() {
    let text = sgs_text();
    let head = &text[..text.find("[[gear]]").unwrap()];
    let e = err_of(&format!("gear = []\n{head}"));
    assert!(e.contains("gear") && e.contains("1 to 20"), "{e}");
    let e = err_of(head);
    assert!(e.contains("`gear`") && e.contains("missing"), "{e}");
    let e = err_of("name = ");
    assert!(
        e.contains("bad.toml") && e.contains("not valid TOML"),
        "{e}"
    );
}

#[test]
fn overrides_change_values_and_refuse_unknown_keys() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft/sgs_1_34.toml");
    let ac = Aircraft::load_with(
        &p,
        &["gear[0].xn_ft=1.5".into(), "mass.mass_slug=30".into()],
    )
    .unwrap();
    assert_eq!(ac.gear[0].xn_ft, 1.5);
    assert_eq!(ac.mass.mass_slug, 30.0);
    let ac = Aircraft::load_with(&p, &["gear.0.xn_ft=-1".into()]).unwrap();
    assert_eq!(ac.gear[0].xn_ft, -1.0);
    let e = Aircraft::load_with(&p, &["mass.weight=3".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown key `weight`"), "{e}");
    let e = Aircraft::load_with(&p, &["gear[9].xn_ft=1".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("out of range"), "{e}");
    let e = Aircraft::load_with(&p, &["gear[0].xn_ft=999".into()])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("gear[0].xn_ft") && e.contains("[-500, 500]"),
        "{e}"
    );
}
