//! Property-based fuzzing of the config parser: random damage to a valid aircraft file never
//! panics; it loads, or fails with a message naming the file.

use std::path::{Path, PathBuf};

use plant::aircraft::Aircraft;
use proptest::prelude::*;

fn sgs() -> String {
    std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft/sgs_1_34.toml"),
    )
    .unwrap()
}

fn weird_number() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|x| format!("{x:?}")),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        Just("1e400".to_string()),
        any::<i64>().prop_map(|x| x.to_string()),
        "[a-z\"]{0,6}",
        Just("[]".to_string()),
        Just("{}".to_string()),
    ]
}

#[derive(Debug, Clone)]
enum Damage {
    DropLine(usize),
    ReplaceValue(usize, String),
    InsertLine(usize, String),
    Truncate(usize),
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        any::<usize>().prop_map(Damage::DropLine),
        (any::<usize>(), weird_number()).prop_map(|(i, v)| Damage::ReplaceValue(i, v)),
        (any::<usize>(), "[ -~]{0,30}").prop_map(|(i, l)| Damage::InsertLine(i, l)),
        any::<usize>().prop_map(Damage::Truncate),
    ]
}

fn apply(text: &str, ds: &[Damage]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for d in ds {
        let n = lines.len().max(1);
        match d {
            Damage::DropLine(i) => {
                if !lines.is_empty() {
                    lines.remove(i % n);
                }
            }
            Damage::ReplaceValue(i, v) => {
                if let Some(l) = lines.get_mut(i % n)
                    && let Some((k, _)) = l.split_once('=')
                {
                    *l = format!("{k}= {v}");
                }
            }
            Damage::InsertLine(i, l) => lines.insert(i % (lines.len() + 1), l.clone()),
            Damage::Truncate(i) => {
                let joined = lines.join("\n");
                let cut = i % (joined.len() + 1);
                let cut = (0..=cut)
                    .rev()
                    .find(|c| joined.is_char_boundary(*c))
                    .unwrap_or(0);
                lines = joined[..cut].lines().map(str::to_string).collect();
            }
        }
    }
    lines.join("\n")
}

/// Cases per run: `ROLLOUT_FUZZ_CASES` for a long fuzz, else `default`.
fn fuzz_cases(default: u32) -> u32 {
    std::env::var("ROLLOUT_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: fuzz_cases(20_000), ..ProptestConfig::default() })]

    #[test]
    fn damaged_aircraft_files_never_panic(ds in proptest::collection::vec(damage(), 1..4)) {
        let text = apply(&sgs(), &ds);
        match Aircraft::from_toml_str(Path::new("fuzz.toml"), &text) {
            Ok(ac) => {
                prop_assert!(ac.mass.mass_slug.is_finite() && ac.mass.mass_slug > 0.0);
                prop_assert!(!ac.gear.is_empty());
            }
            Err(e) => prop_assert!(e.to_string().contains("fuzz.toml"), "{}", e),
        }
    }
}
