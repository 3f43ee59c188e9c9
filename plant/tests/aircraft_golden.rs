//! Golden snapshots of the aircraft loader: every shipped `configs/aircraft/*.toml` loads to the
//! same values (its `Debug` form, which prints every `f64` exactly), and a fixed set of damaged
//! files is refused with the same messages (file, key, allowed range), so a restructuring of
//! `plant::aircraft` cannot change what is loaded or what a user is told.
//!
//! The snapshots live in `plant/tests/golden/`; after a deliberate change, write them again
//! with `ROLLOUT_BLESS=1 cargo test --release -p plant --test aircraft_golden` and review the
//! diff.

use std::path::{Path, PathBuf};

use plant::aircraft::Aircraft;

fn configs() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft")
}

fn golden() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Every `*.toml` in `configs/aircraft`, sorted by name.
fn shipped() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(configs())
        .expect("configs/aircraft is readable")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no aircraft files in {:?}", configs());
    files
}

/// Compares `got` with the snapshot `name`, or writes it when `ROLLOUT_BLESS` is set.
fn check_snapshot(name: &str, got: &str) {
    let path = golden().join(name);
    if std::env::var_os("ROLLOUT_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, got).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (write it with ROLLOUT_BLESS=1)", path.display()));
    if want != got {
        let line = want
            .lines()
            .zip(got.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(want.lines().count().min(got.lines().count()));
        panic!(
            "{} differs at line {}:\n want: {:?}\n  got: {:?}",
            path.display(),
            line + 1,
            want.lines().nth(line),
            got.lines().nth(line)
        );
    }
}

#[test]
fn shipped_files_load_to_their_snapshots() {
    for p in shipped() {
        let ac = Aircraft::load(&p).unwrap_or_else(|e| panic!("{e}"));
        let stem = p.file_stem().unwrap().to_string_lossy();
        check_snapshot(&format!("aircraft/{stem}.txt"), &format!("{ac:#?}\n"));
    }
}

/// Every gear key of either tire law (the test's own list, not the loader's).
const ALL_GEAR_KEYS: &[&str] = &[
    "name",
    "role",
    "kind",
    "xn_ft",
    "yn_ft",
    "zn_ft",
    "y_alpha_per_rad",
    "alpha_max_deg",
    "mu",
    "n_alpha_ft_per_rad",
    "y_gamma_per_rad",
    "strut_stiffness_lbf_per_ft",
    "strut_damping_lbf_s_per_ft",
    "strut_damping_lbf_s2_per_ft2",
    "strut_rebound_damping_lbf_s_per_ft",
    "strut_rebound_damping_lbf_s2_per_ft2",
    "static_friction",
    "dynamic_friction",
    "rolling_friction",
    "brake_group",
    "caster_omega_rad_per_s",
    "caster_zeta",
    "caster_stop_deg",
    "steer_max_deg",
    "steer_deg_per_rudder_deg",
    "lockable",
    "brake_mu_max",
    "anti_skid",
    "wobble",
];

fn message(name: &str, table: &toml::Table) -> String {
    let text = toml::to_string(table).expect("a table serializes");
    match Aircraft::from_toml_str(Path::new(name), &text) {
        Ok(_) => "loads".to_string(),
        Err(e) => e.to_string(),
    }
}

/// Damages one unit of every (law, kind) pair in the shipped files, and the top-level and
/// sub-table keys of one file per law, and records each message.
#[test]
fn damaged_files_are_refused_with_their_snapshot_messages() {
    let mut out = String::new();
    let mut seen: Vec<(String, String)> = Vec::new();
    let mut per_law_done: Vec<String> = Vec::new();
    // Out of range, zero, a friction above the others, a boolean: each reaches a different
    // check (a value of the wrong type reaches the same one as 1e12).
    let values: [(&str, toml::Value); 4] = [
        ("1e12", toml::Value::Float(1e12)),
        ("0", toml::Value::Float(0.0)),
        ("1.5", toml::Value::Float(1.5)),
        ("true", toml::Value::Boolean(true)),
    ];
    for p in shipped() {
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let base: toml::Table = std::fs::read_to_string(&p).unwrap().parse().unwrap();
        let law = base["tire_model"].as_str().unwrap().to_string();
        let units = base["gear"].as_array().unwrap().clone();
        for (i, unit) in units.iter().enumerate() {
            let unit = unit.as_table().unwrap();
            let kind = unit["kind"].as_str().unwrap().to_string();
            if seen.contains(&(law.clone(), kind.clone())) {
                continue;
            }
            seen.push((law.clone(), kind.clone()));
            let with_unit = |edit: &dyn Fn(&mut toml::Table)| {
                let mut t = base.clone();
                let gear = t.get_mut("gear").unwrap().as_array_mut().unwrap();
                edit(gear[i].as_table_mut().unwrap());
                message(&name, &t)
            };
            for key in ALL_GEAR_KEYS {
                if unit.contains_key(*key) {
                    let m = with_unit(&|u| {
                        u.remove(*key);
                    });
                    out += &format!("{name} gear[{i}] ({law} {kind}) -{key}: {m}\n");
                }
                for (label, v) in &values {
                    let m = with_unit(&|u| {
                        u.insert(key.to_string(), v.clone());
                    });
                    out += &format!("{name} gear[{i}] ({law} {kind}) {key}={label}: {m}\n");
                }
            }
            // The overrides go through the schema of the file's law.
            for key in ALL_GEAR_KEYS {
                let m = match Aircraft::load_with(&p, &[format!("gear[{i}].{key}=1e12")]) {
                    Ok(_) => "loads".to_string(),
                    Err(e) => e.to_string().replace(&*p.to_string_lossy(), &name),
                };
                out += &format!("{name} --set gear[{i}].{key}=1e12: {m}\n");
            }
        }
        if per_law_done.contains(&law) {
            continue;
        }
        per_law_done.push(law.clone());
        // Top-level keys and the keys of each sub-table.
        let mut paths: Vec<(Option<String>, String)> = Vec::new();
        for (k, v) in &base {
            match v {
                toml::Value::Table(sub) => {
                    paths.extend(sub.keys().map(|sk| (Some(k.clone()), sk.clone())))
                }
                _ => paths.push((None, k.clone())),
            }
        }
        paths.push((None, "tire_signs".into()));
        paths.push((None, "wobble".into()));
        paths.push((Some("mass".into()), "mass_kg".into()));
        for (table, key) in paths {
            let at = |t: &mut toml::Table, edit: &dyn Fn(&mut toml::Table)| match &table {
                Some(s) => edit(t.get_mut(s).unwrap().as_table_mut().unwrap()),
                None => edit(t),
            };
            let label = match &table {
                Some(s) => format!("{s}.{key}"),
                None => key.clone(),
            };
            let mut t = base.clone();
            at(&mut t, &|x| {
                x.remove(&key);
            });
            out += &format!("{name} -{label}: {}\n", message(&name, &t));
            for (vlabel, v) in &values {
                let mut t = base.clone();
                at(&mut t, &|x| {
                    x.insert(key.clone(), v.clone());
                });
                out += &format!("{name} {label}={vlabel}: {}\n", message(&name, &t));
            }
        }
        for model in ["paper", "jsbsim"] {
            let mut t = base.clone();
            t.insert("tire_model".into(), toml::Value::String(model.into()));
            out += &format!("{name} tire_model={model}: {}\n", message(&name, &t));
        }
    }
    check_snapshot("aircraft_rejections.txt", &out);
}
