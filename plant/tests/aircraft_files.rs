//! Strict parsing of aircraft files: every bad input names the file, the key and the range.

use std::path::{Path, PathBuf};

use plant::aircraft::{Aircraft, Mount};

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

#[test]
fn shipped_files_load() {
    for f in [
        "sgs_1_34.toml",
        "cessna_182.toml",
        "boeing_747_100.toml",
        "weick_tailwheel.toml",
        "weick_tricycle.toml",
    ] {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../configs/aircraft")
            .join(f);
        Aircraft::load(&p).unwrap_or_else(|e| panic!("{e}"));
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
fn cross_flow_keys_are_required_and_range_checked() {
    let text = sgs_text();
    let line = |key: &str| {
        text.lines()
            .find(|l| l.starts_with(key))
            .unwrap_or_else(|| panic!("no {key} line"))
            .to_string()
    };
    for (key, range) in [
        ("side_area_ft2", "[0, 100000] ft^2"),
        ("side_area_xn_ft", "[-500, 500] ft"),
        ("crossflow_cd", "[0, 3]"),
    ] {
        let e = err_of(&text.replace(&line(key), ""));
        assert!(
            e.contains("bad.toml")
                && e.contains(&format!("aero.{key}"))
                && e.contains("missing")
                && e.contains(range),
            "{e}"
        );
    }
    let e = err_of(&text.replace(&line("crossflow_cd"), "crossflow_cd = 3.5"));
    assert!(
        e.contains("aero.crossflow_cd") && e.contains("3.5") && e.contains("[0, 3]"),
        "{e}"
    );
    let e = err_of(&text.replace(&line("side_area_ft2"), "side_area_ft2 = -60.0"));
    assert!(
        e.contains("aero.side_area_ft2") && e.contains("-60") && e.contains("[0, 100000]"),
        "{e}"
    );
    let e = err_of(&text.replace(&line("side_area_xn_ft"), "side_area_xn_ft = nan"));
    assert!(
        e.contains("aero.side_area_xn_ft") && e.contains("NaN"),
        "{e}"
    );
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
    assert!(e.contains("gear") && e.contains("1 to 8"), "{e}");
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
