//! Many in-process runs at once for their summaries alone (a sweep's cases): each run's tick is
//! the tick loop's ([`crate::tick`]: the pilot and gust linked in, the fault policy, the same
//! bookkeeping), and the plants of every run in flight are stepped together by
//! [`plant::batch::step_all`], several per SIMD instruction. Each summary is the one
//! [`crate::inproc::run_summary`] gives the same scenario, to the bit: a run's plant steps as
//! the scalar plant does, and no run reads another's.

use pilot_model::{PilotConfig, PilotContext};

use crate::error::RuntimeError;
use crate::faults::FaultPolicy;
use crate::inproc::{self, InProcessPeers};
use crate::record::DiscardRecorder;
use crate::scenario::Scenario;
use crate::sim::{Sim, Summary};
use crate::tick::{self, Pace};
use crate::tick_stats::TickStats;

/// One run in flight: what [`crate::inproc::run_summary`] keeps on its stack.
struct Slot {
    /// Its place in the caller's order.
    index: usize,
    sim: Sim,
    peers: InProcessPeers,
    policy: FaultPolicy,
    stats: TickStats,
    kept: tick::Kept,
}

impl Slot {
    fn start(index: usize, sc: &Scenario, pilot: &PilotConfig) -> Result<Slot, RuntimeError> {
        let (sim, mut policy, mut stats) = inproc::setup(sc)?;
        tick::start(&mut policy, &mut stats);
        Ok(Slot {
            index,
            sim,
            peers: InProcessPeers::of(sc, pilot, PilotContext::of(&sc.aircraft)),
            policy,
            stats,
            kept: tick::Kept::new(),
        })
    }

    /// The summary of a run that has ended.
    fn finish(mut self) -> (usize, Summary) {
        tick::end(&mut self.stats);
        (self.index, self.sim.summary())
    }
}

/// Runs [`default_in_flight`] keeps in flight per lane, so that runs of one shape fill the
/// lanes while others start and end.
pub const IN_FLIGHT_PER_LANE: usize = 4;

/// How many runs [`run_summaries`] keeps in flight by default: [`IN_FLIGHT_PER_LANE`] per lane.
pub fn default_in_flight() -> usize {
    IN_FLIGHT_PER_LANE * plant::batch::lane_width().lanes()
}

/// Why a case of [`run_summaries`] gave no summary.
#[derive(Debug)]
pub enum CaseFailed<E> {
    /// It could not be loaded: the caller's error.
    Load(E),
    /// It could not start or failed while running.
    Run(RuntimeError),
}

/// Runs every case (a scenario and its pilot, each as [`crate::inproc::load`] gives them, or
/// the error loading it gave) to its end, `in_flight` at a time, a case starting as soon as
/// another ends, and calls `ended` with each case's index as it ends; the summaries in the
/// cases' order, each the one [`crate::inproc::run_summary`] gives (a case that cannot be
/// loaded, cannot start or fails gives its error and the others go on).
pub fn run_summaries<I, E>(
    cases: I,
    in_flight: usize,
    ended: &mut dyn FnMut(usize),
) -> Vec<Result<Summary, CaseFailed<E>>>
where
    I: IntoIterator<Item = Result<(Scenario, PilotConfig), E>>,
{
    let mut cases = cases.into_iter().enumerate();
    let mut out: Vec<Option<Result<Summary, CaseFailed<E>>>> = Vec::new();
    let mut put = |out: &mut Vec<Option<Result<Summary, CaseFailed<E>>>>, i: usize, r| {
        if out.len() <= i {
            out.resize_with(i + 1, || None);
        }
        out[i] = Some(r);
        ended(i);
    };
    let mut slots: Vec<Option<Slot>> = (0..in_flight.max(1)).map(|_| None).collect();
    let mut pace = Pace::Free;
    let mut exhausted = false;
    loop {
        // Each slot ends this pass with a run whose tick is due for its step, or empty.
        for slot in slots.iter_mut() {
            loop {
                if slot.is_none() {
                    if exhausted {
                        break;
                    }
                    match cases.next() {
                        None => {
                            exhausted = true;
                            break;
                        }
                        Some((i, Err(e))) => {
                            put(&mut out, i, Err(CaseFailed::Load(e)));
                            continue;
                        }
                        Some((i, Ok((sc, pilot)))) => match Slot::start(i, &sc, &pilot) {
                            Ok(s) => *slot = Some(s),
                            Err(e) => {
                                put(&mut out, i, Err(CaseFailed::Run(e)));
                                continue;
                            }
                        },
                    }
                }
                let s = slot.as_mut().expect("a run in flight");
                if s.sim.done() {
                    let (i, summary) = slot.take().expect("a run in flight").finish();
                    put(&mut out, i, Ok(summary));
                    continue;
                }
                match tick::until_step(
                    &mut s.sim,
                    &mut s.peers,
                    &mut DiscardRecorder,
                    &mut s.policy,
                    &mut s.stats,
                    &mut pace,
                    &mut s.kept,
                ) {
                    Ok(Some(t)) => {
                        s.sim.observe_with_bank(t.bank_rad);
                        break;
                    }
                    Ok(None) => {
                        let (i, summary) = slot.take().expect("a run in flight").finish();
                        put(&mut out, i, Ok(summary));
                    }
                    Err(e) => {
                        let i = slot.take().expect("a run in flight").index;
                        put(&mut out, i, Err(CaseFailed::Run(e)));
                    }
                }
            }
        }
        if slots.iter().all(Option::is_none) {
            break;
        }
        // One call per time step (a sweep may vary `dt_s`), the plants in slot order.
        let mut plants: Vec<(u64, &mut plant::dynamics::Plant)> = slots
            .iter_mut()
            .flatten()
            .map(|s| (s.sim.dt_s().to_bits(), &mut s.sim.plant))
            .collect();
        plants.sort_by_key(|p| p.0);
        let mut rest = plants.as_mut_slice();
        while let Some(dt) = rest.first().map(|p| p.0) {
            let n = rest.iter().take_while(|p| p.0 == dt).count();
            let (group, tail) = rest.split_at_mut(n);
            let mut group: Vec<&mut plant::dynamics::Plant> =
                group.iter_mut().map(|p| &mut *p.1).collect();
            plant::batch::step_all(&mut group, f64::from_bits(dt));
            rest = tail;
        }
    }
    out.into_iter()
        .map(|r| r.expect("every case ends with a summary or an error"))
        .collect()
}

/// The batched runs against the scalar ones: every shipped scenario, as it is and with Dryden
/// turbulence of random seeds, run through `runtime::batched::run_summaries` all together (runs
/// of different aircraft and lengths in flight side by side, lanes emptied and refilled as
/// runs end) gives each run the summary `inproc::run_summary` gives it alone, every field to
/// the bit.
#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use crate::batched::{self, CaseFailed};
    use crate::inproc;
    use crate::scenario::Scenario;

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
            in_lanes += usize::from(crate::sim::Sim::new(&sc).unwrap().plant.steps_in_lanes());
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
        let cases: Vec<Result<_, &str>> =
            vec![Ok(good.clone()), Err("not loaded"), Ok(good.clone())];
        let out = batched::run_summaries(cases, 4, &mut |_| {});
        assert!(out[0].is_ok() && out[2].is_ok());
        assert!(matches!(out[1], Err(CaseFailed::Load("not loaded"))));
        assert_eq!(
            format!("{:?}", out[0].as_ref().unwrap()),
            format!("{:?}", inproc::run_summary(&good.0, &good.1).unwrap())
        );
    }
}
