//! The batched runs against the scalar ones: every shipped scenario, as it is and with Dryden
//! turbulence of random seeds, run through `runtime::batched::run_summaries` all together (runs
//! of different aircraft and lengths in flight side by side, lanes emptied and refilled as
//! runs end) gives each run the summary `inproc::run_summary` gives it alone, every field to
//! the bit.

use std::path::PathBuf;

use runtime::batched::{self, CaseFailed};
use runtime::inproc;
use runtime::scenario::Scenario;

fn scenarios() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/scenarios");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    assert!(v.len() >= 10, "{v:?}");
    v
}

/// A seed of this run of the test, printed so that a failure can be run again
/// (`ROLLOUT_TEST_SEED=S`).
fn base_seed() -> u64 {
    let s = std::env::var("ROLLOUT_TEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(1, |d| d.as_nanos() as u64)
                % 1_000_000
                + 1
        });
    eprintln!("ROLLOUT_TEST_SEED={s}");
    s
}

#[test]
fn every_batched_summary_is_the_scalar_runs_to_the_bit() {
    let seed = base_seed();
    let mut cases: Vec<(PathBuf, Vec<String>)> = vec![];
    for p in scenarios() {
        cases.push((p.clone(), vec!["duration_s=8".into()]));
        for k in 0..3 {
            cases.push((
                p.clone(),
                vec![
                    "duration_s=8".into(),
                    "wind.turbulence_model=dryden".into(),
                    "wind.dryden_w20_fps=25.3".into(),
                    "wind.dryden_height_ft=4".into(),
                    format!("wind.turbulence_seed={}", seed * 10 + k),
                ],
            ));
        }
    }
    let load = |(p, o): &(PathBuf, Vec<String>)| -> (Scenario, pilot_model::PilotConfig) {
        let (sc, pilot) = inproc::load(p, o).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        (sc.for_sweep(), pilot)
    };
    let scalar: Vec<String> = cases
        .iter()
        .map(|c| {
            let (sc, pilot) = load(c);
            format!("{:?}", inproc::run_summary(&sc, &pilot).unwrap())
        })
        .collect();
    let mut ended = vec![];
    let batched = batched::run_summaries(
        cases.iter().map(|c| Ok::<_, ()>(load(c))),
        batched::default_in_flight(),
        &mut |i| ended.push(i),
    );
    assert_eq!(batched.len(), cases.len());
    let mut in_lanes = 0;
    for (i, (want, got)) in scalar.iter().zip(&batched).enumerate() {
        let got = match got {
            Ok(s) => format!("{s:?}"),
            Err(CaseFailed::Run(e)) => panic!("case {i}: {e}"),
            Err(CaseFailed::Load(())) => unreachable!(),
        };
        assert_eq!(&got, want, "{:?}: the batched summary differs", cases[i]);
        let (sc, _) = load(&cases[i]);
        in_lanes += usize::from(runtime::sim::Sim::new(&sc).unwrap().plant.steps_in_lanes());
    }
    // Every run ended once, and not all in order: the runs' lengths differ.
    let mut sorted = ended.clone();
    sorted.sort();
    assert_eq!(sorted, (0..cases.len()).collect::<Vec<_>>());
    assert_ne!(
        ended, sorted,
        "every run ended in its order: none was overtaken"
    );
    assert!(in_lanes >= 16, "only {in_lanes} runs stepped in lanes");
}

#[test]
fn a_case_that_cannot_load_or_start_gives_its_error_and_the_others_run() {
    let p = scenarios()[0].clone();
    let (sc, pilot) = inproc::load(&p, &[]).unwrap();
    let good = (sc.clone().for_sweep(), pilot.clone());
    let cases: Vec<Result<_, &str>> = vec![Ok(good.clone()), Err("not loaded"), Ok(good.clone())];
    let out = batched::run_summaries(cases, 4, &mut |_| {});
    assert!(out[0].is_ok() && out[2].is_ok());
    assert!(matches!(out[1], Err(CaseFailed::Load("not loaded"))));
    assert_eq!(
        format!("{:?}", out[0].as_ref().unwrap()),
        format!("{:?}", inproc::run_summary(&good.0, &good.1).unwrap())
    );
}
