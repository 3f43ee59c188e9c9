//! How the library runs independent cases side by side: the caller chooses (the `rollout`
//! command its rayon pool, the Python extension [`Threads`], a test [`Serial`]).

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::error::{AnalysisError, Result};

/// Maps a fallible function over `0..n`, the results in index order.
pub trait Parallel: Sync {
    /// `f(0), ..., f(n - 1)` in order, or an error one of them returned.
    fn try_map<T, F>(&self, n: usize, f: F) -> Result<Vec<T>>
    where
        T: Send,
        F: Fn(usize) -> Result<T> + Sync + Send;

    /// How many maps it runs at once (what a caller splits its work by).
    fn threads(&self) -> usize {
        1
    }
}

/// One case after the other on the calling thread.
#[derive(Debug, Clone, Copy, Default)]
pub struct Serial;

impl Parallel for Serial {
    fn try_map<T, F>(&self, n: usize, f: F) -> Result<Vec<T>>
    where
        T: Send,
        F: Fn(usize) -> Result<T> + Sync + Send,
    {
        (0..n).map(f).collect()
    }
}

/// Scoped standard-library threads taking the next index in turn (`None`: one per core); after
/// an error no new index is started.
#[derive(Debug, Clone, Copy, Default)]
pub struct Threads(pub Option<usize>);

impl Threads {
    /// The threads it starts: the number given, else one per core.
    fn count(&self) -> usize {
        self.0
            .filter(|&t| t > 0)
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |p| p.get()))
    }
}

impl Parallel for Threads {
    fn threads(&self) -> usize {
        self.count()
    }

    fn try_map<T, F>(&self, n: usize, f: F) -> Result<Vec<T>>
    where
        T: Send,
        F: Fn(usize) -> Result<T> + Sync + Send,
    {
        let threads = self.count().min(n.max(1));
        let next = AtomicUsize::new(0);
        let slots: Mutex<Vec<Option<Result<T>>>> = Mutex::new((0..n).map(|_| None).collect());
        let failed = std::sync::atomic::AtomicBool::new(false);
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| {
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        if i >= n || failed.load(Ordering::Relaxed) {
                            break;
                        }
                        let r = f(i);
                        if r.is_err() {
                            failed.store(true, Ordering::Relaxed);
                        }
                        slots.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(r);
                    }
                });
            }
        });
        let slots = slots.into_inner().unwrap_or_else(|e| e.into_inner());
        let mut out = Vec::with_capacity(n);
        let mut missing = false;
        for r in slots {
            match r {
                Some(Ok(v)) => out.push(v),
                Some(Err(e)) => return Err(e),
                None => missing = true,
            }
        }
        if missing {
            return Err(AnalysisError::CaseLost);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn squares(p: &impl Parallel, n: usize) -> Result<Vec<usize>> {
        p.try_map(n, |i| Ok(i * i))
    }

    #[test]
    fn every_map_returns_the_results_in_index_order() {
        let want: Vec<usize> = (0..100).map(|i| i * i).collect();
        assert_eq!(squares(&Serial, 100).unwrap(), want);
        for t in [None, Some(1), Some(3), Some(64)] {
            assert_eq!(squares(&Threads(t), 100).unwrap(), want, "{t:?}");
        }
        assert!(squares(&Threads(Some(4)), 0).unwrap().is_empty());
    }

    #[test]
    fn an_error_is_returned_and_names_its_case() {
        let f = |i: usize| {
            if i == 17 {
                return Err(AnalysisError::Argument {
                    arg: format!("case {i}"),
                    problem: "failed".into(),
                });
            }
            Ok(i)
        };
        for e in [
            Serial.try_map(50, f).unwrap_err(),
            Threads(Some(4)).try_map(50, f).unwrap_err(),
        ] {
            assert_eq!(e.to_string(), "`case 17`: failed");
        }
    }
}
