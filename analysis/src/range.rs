//! A range of values `FROM, FROM + STEP, ...` up to `TO`: the one parser and point generator of
//! `rollout sweep` (`--from --to --step`) and `rollout envelope` (`--vary KEY=FROM:TO:STEP`).

use thiserror::Error;

/// The points never pass `to` by more than this fraction of a step, so that a step that divides
/// the range in decimal (0 to 1 by 0.1) still reaches `to` despite binary rounding, and one that
/// does not (0 to 1 by 0.4) stops below it.
pub const STEP_EPSILON: f64 = 1e-9;

/// Why a range was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RangeError {
    /// Not `FROM:TO:STEP`.
    #[error("expected FROM:TO:STEP, got `{0}`")]
    Syntax(String),
    /// A part of `FROM:TO:STEP` that is not a finite number.
    #[error("{what} `{text}` is not a finite number")]
    NotANumber {
        /// FROM, TO or STEP.
        what: &'static str,
        /// The text given.
        text: String,
    },
    /// A value that is infinite or NaN.
    #[error("{what} must be finite, got {value}")]
    NotFinite {
        /// FROM, TO or STEP.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A step of zero or below.
    #[error("STEP must be > 0, got {0}")]
    Step(f64),
    /// TO below FROM.
    #[error("TO ({to}) is below FROM ({from})")]
    Reversed {
        /// FROM.
        from: f64,
        /// TO.
        to: f64,
    },
    /// More points than the user of the range allows.
    #[error("{count} values, more than {max}")]
    TooMany {
        /// The points the range has (may be infinite).
        count: f64,
        /// The limit.
        max: usize,
    },
}

/// `from, from + step, ...` up to `to`: finite, `step > 0`, `from <= to`, at most the limit
/// it was built with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    from: f64,
    step: f64,
    count: usize,
}

impl Range {
    /// The range from `from` to `to` by `step`, of at most `max_points` points.
    pub fn new(from: f64, to: f64, step: f64, max_points: usize) -> Result<Range, RangeError> {
        for (what, value) in [("FROM", from), ("TO", to), ("STEP", step)] {
            if !value.is_finite() {
                return Err(RangeError::NotFinite { what, value });
            }
        }
        if step <= 0.0 {
            return Err(RangeError::Step(step));
        }
        if to < from {
            return Err(RangeError::Reversed { from, to });
        }
        // (to - from) may overflow to infinity (never NaN: both finite, step > 0): then the
        // count is infinite, and too many.
        let count = ((to - from) / step + STEP_EPSILON).floor() + 1.0;
        if count > max_points as f64 {
            return Err(RangeError::TooMany {
                count,
                max: max_points,
            });
        }
        Ok(Range {
            from,
            step,
            count: count as usize,
        })
    }

    /// Parses `FROM:TO:STEP` (spaces around each part allowed), of at most `max_points` points.
    pub fn parse(text: &str, max_points: usize) -> Result<Range, RangeError> {
        let parts: Vec<&str> = text.split(':').map(str::trim).collect();
        let [from, to, step] = parts[..] else {
            return Err(RangeError::Syntax(text.to_string()));
        };
        let num = |what: &'static str, text: &str| {
            text.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| RangeError::NotANumber {
                    what,
                    text: text.to_string(),
                })
        };
        Range::new(
            num("FROM", from)?,
            num("TO", to)?,
            num("STEP", step)?,
            max_points,
        )
    }

    /// The number of points (at least 1).
    pub fn len(&self) -> usize {
        self.count
    }

    /// Always false: a range has at least its first point.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The points, `from + i * step` for `i` in `0..len()`.
    pub fn points(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        (0..self.count).map(|i| self.from + i as f64 * self.step)
    }

    /// The points as a vector.
    pub fn values(&self) -> Vec<f64> {
        self.points().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MAX: usize = 1_000_000;

    fn values(from: f64, to: f64, step: f64) -> Vec<f64> {
        Range::new(from, to, step, MAX).unwrap().values()
    }

    #[test]
    fn a_step_that_does_not_divide_the_range_stops_below_to() {
        assert_eq!(values(0.0, 1.0, 0.4), vec![0.0, 0.4, 0.8]);
        let v = values(0.0, 1.0, 0.3);
        assert_eq!(v.len(), 4, "{v:?}");
        assert!((v[3] - 0.9).abs() < 1e-12, "{v:?}");
        assert!(v.iter().all(|&x| x <= 1.0), "{v:?}");
        // Just short of a whole number of steps: the last step does not fit.
        assert_eq!(values(0.0, 0.999, 0.5), vec![0.0, 0.5]);
    }

    #[test]
    fn a_step_that_divides_the_range_in_decimal_reaches_to() {
        let v = values(0.0, 1.0, 0.1);
        assert_eq!(v.len(), 11, "{v:?}");
        assert_eq!(v[10], 1.0);
        // (0.3 - 0.1) / 0.1 is 1.9999999999999998 in binary: still three points.
        assert_eq!(values(0.1, 0.3, 0.1).len(), 3);
        assert_eq!(values(-1.5, 1.5, 0.05).len(), 61);
        assert_eq!(values(20.0, 250.0, 10.0).len(), 24);
    }

    #[test]
    fn negative_ranges_count_the_same_way() {
        assert_eq!(
            values(-1.0, -0.2, 0.4),
            vec![-1.0, -0.6, -0.19999999999999996]
        );
        let v = values(-1.0, 0.0, 0.3);
        assert_eq!(v.len(), 4, "{v:?}");
        assert!(v.iter().all(|&x| x <= 0.0), "{v:?}");
        assert_eq!(
            values(-2.0, -1.0, 0.25),
            vec![-2.0, -1.75, -1.5, -1.25, -1.0]
        );
    }

    #[test]
    fn from_equal_to_is_one_point() {
        assert_eq!(values(0.7, 0.7, 0.1), vec![0.7]);
        assert_eq!(values(-3.0, -3.0, 100.0), vec![-3.0]);
        let r = Range::new(5.0, 5.0, 1.0, 1).unwrap();
        assert_eq!((r.len(), r.is_empty()), (1, false));
    }

    #[test]
    fn bad_ranges_are_typed_errors() {
        assert_eq!(Range::new(0.0, 1.0, 0.0, MAX), Err(RangeError::Step(0.0)));
        assert_eq!(Range::new(0.0, 1.0, -0.1, MAX), Err(RangeError::Step(-0.1)));
        assert_eq!(
            Range::new(1.0, 0.0, 0.1, MAX),
            Err(RangeError::Reversed { from: 1.0, to: 0.0 })
        );
        assert!(matches!(
            Range::new(f64::NAN, 1.0, 0.1, MAX),
            Err(RangeError::NotFinite { what: "FROM", .. })
        ));
        assert!(matches!(
            Range::new(0.0, f64::INFINITY, 0.1, MAX),
            Err(RangeError::NotFinite { what: "TO", .. })
        ));
        assert!(matches!(
            Range::new(0.0, 1.0, f64::INFINITY, MAX),
            Err(RangeError::NotFinite { what: "STEP", .. })
        ));
        assert_eq!(
            Range::new(0.0, 10.0, 1.0, 10),
            Err(RangeError::TooMany {
                count: 11.0,
                max: 10
            })
        );
        assert_eq!(Range::new(0.0, 10.0, 1.0, 11).unwrap().len(), 11);
        // A span that overflows: infinitely many points, refused.
        assert!(matches!(
            Range::new(-f64::MAX, f64::MAX, 1.0, MAX),
            Err(RangeError::TooMany { .. })
        ));
        assert!(matches!(
            Range::new(0.0, 1.0, 1e-300, MAX),
            Err(RangeError::TooMany { .. })
        ));
    }

    #[test]
    fn parse_reads_from_to_step() {
        assert_eq!(
            Range::parse("0:1:0.4", MAX).unwrap().values(),
            vec![0.0, 0.4, 0.8]
        );
        assert_eq!(Range::parse(" -1 : 1 : 1 ", MAX).unwrap().len(), 3);
        assert_eq!(
            Range::parse("0:1", MAX),
            Err(RangeError::Syntax("0:1".into()))
        );
        assert_eq!(
            Range::parse("0:1:0.1:2", MAX),
            Err(RangeError::Syntax("0:1:0.1:2".into()))
        );
        assert_eq!(
            Range::parse("0:x:0.1", MAX),
            Err(RangeError::NotANumber {
                what: "TO",
                text: "x".into()
            })
        );
        assert_eq!(
            Range::parse("0:inf:0.1", MAX),
            Err(RangeError::NotANumber {
                what: "TO",
                text: "inf".into()
            })
        );
        assert_eq!(Range::parse("0:1:0", MAX), Err(RangeError::Step(0.0)));
    }
}
