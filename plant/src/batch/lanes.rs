//! `N` f64 lanes and their per-lane conditions: each operation is the scalar one applied lane
//! by lane in a loop the compiler turns into SIMD instructions, so that each lane's result is
//! the scalar expression's to the bit (IEEE add, sub, mul, div, sqrt, min and max are
//! exact per lane; nothing is fused or reassociated).

use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// `[f(0), .., f(N - 1)]` by a plain loop over a fixed array (the form the compiler's
/// vectorizer reads best).
#[inline(always)]
fn each<T: Copy + Default, const N: usize>(f: impl Fn(usize) -> T) -> [T; N] {
    let mut r = [T::default(); N];
    for (i, x) in r.iter_mut().enumerate() {
        *x = f(i);
    }
    r
}

/// `N` f64 lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct L<const N: usize>(pub [f64; N]);

/// A per-lane condition: all ones where it holds, zero where not (the form SIMD compares give
/// and blends read).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct B<const N: usize>(pub [u64; N]);

/// The mask of `b`.
#[inline(always)]
fn mask(b: bool) -> u64 {
    (b as u64).wrapping_neg()
}

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt, $tra:ident, $fa:ident) => {
        impl<const N: usize> $tr for L<N> {
            type Output = L<N>;
            #[inline(always)]
            fn $f(self, o: L<N>) -> L<N> {
                L(each(|i| self.0[i] $op o.0[i]))
            }
        }
        impl<const N: usize> $tr<f64> for L<N> {
            type Output = L<N>;
            #[inline(always)]
            fn $f(self, o: f64) -> L<N> {
                L(each(|i| self.0[i] $op o))
            }
        }
        impl<const N: usize> $tr<L<N>> for f64 {
            type Output = L<N>;
            #[inline(always)]
            fn $f(self, o: L<N>) -> L<N> {
                L(each(|i| self $op o.0[i]))
            }
        }
        impl<const N: usize> $tra for L<N> {
            #[inline(always)]
            fn $fa(&mut self, o: L<N>) {
                *self = *self $op o;
            }
        }
    };
}
lanewise!(Add, add, +, AddAssign, add_assign);
lanewise!(Sub, sub, -, SubAssign, sub_assign);
lanewise!(Mul, mul, *, MulAssign, mul_assign);

impl<const N: usize> Div for L<N> {
    type Output = L<N>;
    #[inline(always)]
    fn div(self, o: L<N>) -> L<N> {
        L(each(|i| self.0[i] / o.0[i]))
    }
}

impl<const N: usize> Div<f64> for L<N> {
    type Output = L<N>;
    #[inline(always)]
    fn div(self, o: f64) -> L<N> {
        L(each(|i| self.0[i] / o))
    }
}

impl<const N: usize> Div<L<N>> for f64 {
    type Output = L<N>;
    #[inline(always)]
    fn div(self, o: L<N>) -> L<N> {
        L(each(|i| self / o.0[i]))
    }
}

impl<const N: usize> Neg for L<N> {
    type Output = L<N>;
    #[inline(always)]
    fn neg(self) -> L<N> {
        L(each(|i| -self.0[i]))
    }
}

impl<const N: usize> L<N> {
    /// Every lane `x`.
    #[inline(always)]
    pub fn splat(x: f64) -> L<N> {
        L([x; N])
    }

    /// Every lane zero.
    pub const ZERO: L<N> = L([0.0; N]);

    /// `f` of each lane (for what has no lane-wise form, e.g. a libm call).
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> L<N> {
        L(each(|i| f(self.0[i])))
    }

    /// `f` of each pair of lanes.
    #[inline(always)]
    pub fn zip(self, o: L<N>, f: impl Fn(f64, f64) -> f64) -> L<N> {
        L(each(|i| f(self.0[i], o.0[i])))
    }

    /// `f64::abs` lane by lane.
    #[inline(always)]
    pub fn abs(self) -> L<N> {
        L(each(|i| self.0[i].abs()))
    }

    /// `f64::sqrt` lane by lane.
    #[inline(always)]
    pub fn sqrt(self) -> L<N> {
        L(each(|i| self.0[i].sqrt()))
    }

    /// `f64::min` lane by lane.
    #[inline(always)]
    pub fn min(self, o: L<N>) -> L<N> {
        L(each(|i| self.0[i].min(o.0[i])))
    }

    /// `f64::max` lane by lane.
    #[inline(always)]
    pub fn max(self, o: L<N>) -> L<N> {
        L(each(|i| self.0[i].max(o.0[i])))
    }

    /// `f64::min` of each lane and `o`.
    #[inline(always)]
    pub fn min_s(self, o: f64) -> L<N> {
        L(each(|i| self.0[i].min(o)))
    }

    /// `f64::max` of each lane and `o`.
    #[inline(always)]
    pub fn max_s(self, o: f64) -> L<N> {
        L(each(|i| self.0[i].max(o)))
    }

    /// `f64::clamp` lane by lane (`lo <= hi` in every lane, as the scalar call asserts).
    #[inline(always)]
    pub fn clamp(self, lo: L<N>, hi: L<N>) -> L<N> {
        L(each(|i| {
            let mut x = self.0[i];
            if x < lo.0[i] {
                x = lo.0[i];
            }
            if x > hi.0[i] {
                x = hi.0[i];
            }
            x
        }))
    }

    /// `f64::signum` lane by lane.
    #[inline(always)]
    pub fn signum(self) -> L<N> {
        L(each(|i| self.0[i].signum()))
    }

    /// Lanes where `self < o`.
    #[inline(always)]
    pub fn lt(self, o: L<N>) -> B<N> {
        B(each(|i| mask(self.0[i] < o.0[i])))
    }

    /// Lanes where `self <= o`.
    #[inline(always)]
    pub fn le(self, o: L<N>) -> B<N> {
        B(each(|i| mask(self.0[i] <= o.0[i])))
    }

    /// Lanes where `self > o`.
    #[inline(always)]
    pub fn gt(self, o: L<N>) -> B<N> {
        B(each(|i| mask(self.0[i] > o.0[i])))
    }

    /// Lanes where `self >= o`.
    #[inline(always)]
    pub fn ge(self, o: L<N>) -> B<N> {
        B(each(|i| mask(self.0[i] >= o.0[i])))
    }

    /// Lanes where `self == o`.
    #[inline(always)]
    pub fn eq(self, o: L<N>) -> B<N> {
        B(each(|i| mask(self.0[i] == o.0[i])))
    }

    /// Lanes where `self < o`.
    #[inline(always)]
    pub fn lt_s(self, o: f64) -> B<N> {
        B(each(|i| mask(self.0[i] < o)))
    }

    /// Lanes where `self <= o`.
    #[inline(always)]
    pub fn le_s(self, o: f64) -> B<N> {
        B(each(|i| mask(self.0[i] <= o)))
    }

    /// Lanes where `self > o`.
    #[inline(always)]
    pub fn gt_s(self, o: f64) -> B<N> {
        B(each(|i| mask(self.0[i] > o)))
    }

    /// Lanes where `self >= o`.
    #[inline(always)]
    pub fn ge_s(self, o: f64) -> B<N> {
        B(each(|i| mask(self.0[i] >= o)))
    }

    /// Lanes where `self == o`.
    #[inline(always)]
    pub fn eq_s(self, o: f64) -> B<N> {
        B(each(|i| mask(self.0[i] == o)))
    }
}

impl<const N: usize> B<N> {
    /// Every lane `b`.
    #[inline(always)]
    pub fn splat(b: bool) -> B<N> {
        B([mask(b); N])
    }

    /// The condition `f(i)` in lane `i`.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> bool) -> B<N> {
        B(each(|i| mask(f(i))))
    }

    /// Whether the condition holds in lane `i`.
    #[inline(always)]
    pub fn lane(self, i: usize) -> bool {
        self.0[i] != 0
    }

    /// `a` in the lanes where the condition holds, `b` in the others (bit for bit).
    #[inline(always)]
    pub fn select(self, a: L<N>, b: L<N>) -> L<N> {
        L(each(|i| {
            f64::from_bits((a.0[i].to_bits() & self.0[i]) | (b.0[i].to_bits() & !self.0[i]))
        }))
    }

    /// Whether the condition holds in any lane.
    #[inline(always)]
    pub fn any(self) -> bool {
        self.0.iter().fold(0, |a, &m| a | m) != 0
    }

    /// Whether the condition holds in every lane.
    #[inline(always)]
    pub fn all(self) -> bool {
        self.0.iter().fold(!0, |a, &m| a & m) != 0
    }

    /// Both conditions.
    #[inline(always)]
    pub fn and(self, o: B<N>) -> B<N> {
        B(each(|i| self.0[i] & o.0[i]))
    }

    /// Either condition.
    #[inline(always)]
    pub fn or(self, o: B<N>) -> B<N> {
        B(each(|i| self.0[i] | o.0[i]))
    }
}

impl<const N: usize> std::ops::Not for B<N> {
    type Output = B<N>;
    /// The opposite condition.
    #[inline(always)]
    fn not(self) -> B<N> {
        B(each(|i| !self.0[i]))
    }
}

impl<const N: usize> L<N> {
    /// Lanes whose sign bit is set (`f64::is_sign_negative`).
    #[inline(always)]
    pub fn sign_negative(self) -> B<N> {
        B(each(|i| ((self.0[i].to_bits() as i64) >> 63) as u64))
    }
}
