//! Many in-process runs at once for their summaries alone (a sweep's cases): each run's tick is
//! the tick loop's ([`crate::tick`]: the pilot and gust linked in, the fault policy, the same
//! bookkeeping), and the plants of every run in flight are stepped together by
//! [`plant::batch::step_all`], several per SIMD instruction. Each summary is the one
//! [`crate::inproc::run_summary`] gives the same scenario, to the bit: a run's plant steps as
//! the scalar plant does, and no run reads another's.

use pilot_model::{PilotConfig, PilotContext};

use crate::arrival::Inbox;
use crate::error::RuntimeError;
use crate::faults::{DEFAULT_STALE_TICKS, Fallback, FaultPolicy};
use crate::inproc::InProcessPeers;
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
    inbox: Inbox,
}

impl Slot {
    fn start(index: usize, sc: &Scenario, pilot: &PilotConfig) -> Result<Slot, RuntimeError> {
        let sim = Sim::new(sc).map_err(|e| RuntimeError::plant_setup(sc, e))?;
        let mut policy = FaultPolicy::new(DEFAULT_STALE_TICKS, Fallback::NeutralBrake);
        let mut stats = TickStats::counting();
        policy.start_clock();
        stats.start_clock();
        Ok(Slot {
            index,
            sim,
            peers: InProcessPeers::of(sc, pilot, PilotContext::of(&sc.aircraft)),
            policy,
            stats,
            inbox: Inbox::new(),
        })
    }

    /// The summary of a run that has ended.
    fn finish(mut self) -> (usize, Summary) {
        self.stats.end_status();
        (self.index, self.sim.summary())
    }
}

/// How many runs [`run_summaries`] keeps in flight by default: four per lane, so that runs
/// of one shape fill the lanes while others start and end.
pub fn default_in_flight() -> usize {
    4 * plant::batch::lane_width().lanes()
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
    let mut stepping: Vec<usize> = Vec::with_capacity(slots.len());
    let mut exhausted = false;
    loop {
        stepping.clear();
        for (k, slot) in slots.iter_mut().enumerate() {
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
                    &mut s.inbox,
                ) {
                    Ok(Some(_)) => {
                        s.sim.observe();
                        stepping.push(k);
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
        if stepping.is_empty() {
            break;
        }
        // One call per time step (a sweep may vary `dt_s`), the plants in slot order.
        let mut plants: Vec<(u64, &mut plant::dynamics::Plant)> = slots
            .iter_mut()
            .enumerate()
            .filter(|(k, _)| stepping.contains(k))
            .filter_map(|(_, s)| s.as_mut())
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
