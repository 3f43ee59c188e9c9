//! Fixed-rate loop clock on `CLOCK_MONOTONIC` with absolute deadlines.
//!
//! [`FixedRateClock::wait_next`] sleeps with `clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)`
//! until the next deadline (no busy-waiting), so per-cycle work time does not accumulate as
//! drift. If the loop falls more than one period behind (a host stall or an overlong cycle), the
//! missed deadlines are skipped and the schedule is re-anchored at the wake time instead of
//! running a burst of catch-up cycles.

use core::time::Duration;

use thiserror::Error;

/// Nanoseconds since an arbitrary fixed point, from `CLOCK_MONOTONIC`.
pub fn now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    debug_assert_eq!(rc, 0);
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Sleeps until the absolute `CLOCK_MONOTONIC` time `deadline_ns`, resuming after signals.
pub fn sleep_until_ns(deadline_ns: u64) {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: `ts` is a valid timespec; with TIMER_ABSTIME the remainder pointer is unused.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                core::ptr::null_mut(),
            )
        };
        if rc != libc::EINTR {
            return;
        }
    }
}

/// Sets the calling thread's timer slack to 1 ns (`prctl(PR_SET_TIMERSLACK, 1)`), so the kernel
/// does not defer its wake-ups by the default 50 µs.
pub fn set_min_timer_slack() -> std::io::Result<()> {
    // SAFETY: PR_SET_TIMERSLACK takes one integer argument and touches no memory.
    let rc = unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong, 0, 0, 0) };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// Invalid clock period.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum ClockError {
    /// The period is zero or does not fit in `u64` nanoseconds.
    #[error("clock period {0:?} must be between 1 ns and u64::MAX ns")]
    InvalidPeriod(Duration),
}

/// Next step of the schedule, computed by [`advance`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Schedule {
    /// How long after its deadline the wake happened, ns.
    pub lateness_ns: u64,
    /// Deadlines that had already passed and are skipped (0 unless more than one period late).
    pub skipped: u64,
    /// Absolute time of the next deadline, ns.
    pub next_deadline_ns: u64,
}

/// Pure schedule arithmetic: given the `deadline_ns` just waited for, the `period_ns` and the
/// wake time `now_ns`, returns the lateness, the deadlines to skip and the next deadline.
///
/// Up to one period late the next deadline is `deadline + period` (the phase is kept and the
/// loop catches up). More than one period late, the `floor(lateness / period)` deadlines that
/// also passed are skipped and the schedule re-anchors at `now + period`.
pub fn advance(deadline_ns: u64, period_ns: u64, now_ns: u64) -> Schedule {
    let lateness_ns = now_ns.saturating_sub(deadline_ns);
    if lateness_ns <= period_ns {
        Schedule {
            lateness_ns,
            skipped: 0,
            next_deadline_ns: deadline_ns.saturating_add(period_ns),
        }
    } else {
        Schedule {
            lateness_ns,
            skipped: lateness_ns / period_ns,
            next_deadline_ns: now_ns.saturating_add(period_ns),
        }
    }
}

/// One wake of [`FixedRateClock::wait_next`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Wake {
    /// Index of the deadline just reached, counted from 0 at the first deadline and including
    /// skipped ones, so `tick * period` approximates elapsed wall time.
    pub tick: u64,
    /// How late the wake was relative to its deadline, ns.
    pub lateness_ns: u64,
    /// Deadlines skipped after this one because the loop fell behind (see [`advance`]).
    pub skipped: u64,
}

/// A fixed-rate loop clock; create it in the thread that runs the loop.
#[derive(Debug)]
pub struct FixedRateClock {
    period_ns: u64,
    next_deadline_ns: u64,
    next_tick: u64,
    overruns: u64,
    missed_ticks: u64,
}

impl FixedRateClock {
    /// Starts a clock whose first deadline is one `period` from now, and sets this thread's
    /// timer slack to 1 ns (failure to do so is logged and ignored).
    pub fn new(period: Duration) -> Result<Self, ClockError> {
        let period_ns = u64::try_from(period.as_nanos())
            .ok()
            .filter(|p| *p > 0)
            .ok_or(ClockError::InvalidPeriod(period))?;
        if let Err(e) = set_min_timer_slack() {
            tracing::warn!("prctl(PR_SET_TIMERSLACK, 1) failed: {e}");
        }
        Ok(Self {
            period_ns,
            next_deadline_ns: now_ns().saturating_add(period_ns),
            next_tick: 0,
            overruns: 0,
            missed_ticks: 0,
        })
    }

    /// Sleeps until the next deadline and reports the wake; see [`Wake`] and [`advance`].
    pub fn wait_next(&mut self) -> Wake {
        let deadline = self.next_deadline_ns;
        sleep_until_ns(deadline);
        let s = advance(deadline, self.period_ns, now_ns());
        let wake = Wake {
            tick: self.next_tick,
            lateness_ns: s.lateness_ns,
            skipped: s.skipped,
        };
        self.next_deadline_ns = s.next_deadline_ns;
        self.next_tick = self.next_tick.saturating_add(1 + s.skipped);
        if s.skipped > 0 {
            self.overruns += 1;
            self.missed_ticks += s.skipped;
        }
        wake
    }

    /// The loop period.
    pub fn period(&self) -> Duration {
        Duration::from_nanos(self.period_ns)
    }

    /// Absolute `CLOCK_MONOTONIC` time of the next deadline, ns.
    pub fn next_deadline_ns(&self) -> u64 {
        self.next_deadline_ns
    }

    /// Wakes so far that fell more than one period behind.
    pub fn overruns(&self) -> u64 {
        self.overruns
    }

    /// Deadlines skipped so far.
    pub fn missed_ticks(&self) -> u64 {
        self.missed_ticks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: u64 = 1_000_000;

    #[test]
    fn on_time_and_slightly_late_wakes_keep_phase() {
        assert_eq!(
            advance(10 * P, P, 10 * P),
            Schedule {
                lateness_ns: 0,
                skipped: 0,
                next_deadline_ns: 11 * P
            }
        );
        // Woke early (cannot happen with TIMER_ABSTIME, but must not underflow).
        assert_eq!(advance(10 * P, P, 10 * P - 5).lateness_ns, 0);
        // Up to exactly one period late: catch up, no skip.
        assert_eq!(
            advance(10 * P, P, 11 * P),
            Schedule {
                lateness_ns: P,
                skipped: 0,
                next_deadline_ns: 11 * P
            }
        );
        assert_eq!(advance(10 * P, P, 10 * P + 300).next_deadline_ns, 11 * P);
    }

    #[test]
    fn stalls_skip_missed_deadlines_and_reanchor() {
        // 1.2 periods late: deadline 11P also passed -> skipped, re-anchor at now + P.
        let now = 11 * P + P / 5;
        assert_eq!(
            advance(10 * P, P, now),
            Schedule {
                lateness_ns: P + P / 5,
                skipped: 1,
                next_deadline_ns: now + P
            }
        );
        // 2.5 periods late: deadlines 11P and 12P passed.
        let now = 12 * P + P / 2;
        let s = advance(10 * P, P, now);
        assert_eq!((s.skipped, s.next_deadline_ns), (2, now + P));
        // A 1 s host stall at 1 kHz.
        let s = advance(10 * P, P, 10 * P + 1_000 * P + 7);
        assert_eq!(s.skipped, 1_000);
    }

    #[test]
    fn clock_counts_ticks_and_rejects_zero_period() {
        assert_eq!(
            FixedRateClock::new(Duration::ZERO).unwrap_err(),
            ClockError::InvalidPeriod(Duration::ZERO)
        );
        let mut clock = FixedRateClock::new(Duration::from_micros(100)).unwrap();
        let first = clock.wait_next();
        let second = clock.wait_next();
        assert_eq!(first.tick, 0);
        assert_eq!(second.tick, 1 + first.skipped);
        assert_eq!(clock.missed_ticks(), first.skipped + second.skipped);
    }

    /// The clock's promise is "never before the deadline" (absolute `CLOCK_MONOTONIC` sleeps):
    /// a wrong seconds/nanoseconds split, a relative sleep or a wake on the wrong clock would
    /// return early. Checked against `now_ns` read after each return. Lower bounds only: how
    /// late a wake is belongs to the host, not to the clock.
    #[test]
    fn sleeps_and_waits_never_return_before_their_deadline() {
        for k in 1..=20u64 {
            let deadline = now_ns() + k * 37_000;
            sleep_until_ns(deadline);
            let woke = now_ns();
            assert!(woke >= deadline, "woke {} ns early", deadline - woke);
        }

        let mut clock = FixedRateClock::new(Duration::from_micros(200)).unwrap();
        for _ in 0..20 {
            let deadline = clock.next_deadline_ns();
            let wake = clock.wait_next();
            let woke = now_ns();
            assert!(
                woke >= deadline,
                "tick {} woke {} ns early",
                wake.tick,
                deadline - woke
            );
            // The next deadline is in the future of the one just met, whatever the host did.
            assert!(clock.next_deadline_ns() > deadline);
        }
    }

    /// A stall of several periods between two waits must be accounted for: the overrun counted,
    /// the passed deadlines skipped and added to the tick index (so `tick * period` still
    /// tracks elapsed time), and the next deadline placed after the wake rather than in the
    /// past (no burst of catch-up ticks). The stall is a `thread::sleep`, which sleeps at least
    /// as long as asked, so only lower bounds follow from it.
    #[test]
    fn a_stall_of_several_periods_is_counted_skipped_and_not_caught_up_in_a_burst() {
        let period = Duration::from_millis(1);
        let mut clock = FixedRateClock::new(period).unwrap();
        let before = clock.wait_next();
        let missed_before = clock.missed_ticks();
        let overruns_before = clock.overruns();
        // The first wake is at or after its deadline d0 and sets the next one to at most the
        // wake + P. Stalling 5.5 P from there leaves the loop at least 4.5 periods behind that
        // deadline: at least 4 further deadlines passed.
        std::thread::sleep(period * 11 / 2);
        let stall_end = now_ns();
        let stalled = clock.wait_next();
        assert!(stalled.lateness_ns >= 4_500_000, "{stalled:?}");
        assert!(stalled.skipped >= 4, "{stalled:?}");
        assert_eq!(clock.overruns(), overruns_before + 1);
        assert_eq!(clock.missed_ticks(), missed_before + stalled.skipped);
        // Re-anchored after the wake: keeping the phase would leave it 3.5 periods in the past.
        assert!(
            clock.next_deadline_ns() > stall_end,
            "next deadline {} before the end of the stall {stall_end}",
            clock.next_deadline_ns()
        );
        // The tick index counts the skipped deadlines: the next wake carries the index of
        // the deadline after the skipped ones.
        let next = clock.wait_next();
        assert_eq!(stalled.tick, before.tick + 1 + before.skipped);
        assert_eq!(next.tick, stalled.tick + 1 + stalled.skipped);
    }
}
