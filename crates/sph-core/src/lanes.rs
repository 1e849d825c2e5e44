//! Numbers in lanes: a pair term's formula written once over a [`Lane`] type runs on one
//! neighbour at a time (`f64`) or on two at once (`F64x2`, the two lanes of one SSE2 register on
//! baseline x86-64), lane by lane the same operations in the same order, so the same result to
//! the bit.
//!
//! A [`PairTerm`](crate::interaction::PairTerm) opts in with
//! [`PairTerm::TWO_AT_A_TIME`](crate::interaction::PairTerm::TWO_AT_A_TIME): its `both` and its
//! `both_x2` then call one generic formula, and the pass gives it neighbours two at a time
//! where it visits each pair once. It pays where a pair's arithmetic has a division (one
//! `divpd` for two pairs instead of two `divsd`) or a long dependent chain. The inputs of a lane come from one neighbour each
//! ([`Lane::from_fn`]); the outputs go back to one neighbour each ([`Lane::lane`]).
//!
//! ```
//! use sph_core::lanes::{F64x2, Lane};
//!
//! /// `x / (1 + x^2)`, written once.
//! fn f<S: Lane>(x: S) -> S {
//!     x / (S::splat(1.0) + x * x)
//! }
//!
//! let (x0, x1) = (0.3, -2.0);
//! let two = f(F64x2::from_fn(|i| [x0, x1][i]));
//! assert_eq!(two.lane(0).to_bits(), f(x0).to_bits());
//! assert_eq!(two.lane(1).to_bits(), f(x1).to_bits());
//! ```

use std::ops::{Add, Div, Mul, Neg, Sub};

/// Two `f64` in the lanes of one vector register.
pub type F64x2 = wide::f64x2;

/// `f64`, or several `f64` in the lanes of one vector, with the arithmetic of each lane.
pub trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Send
    + Sync
    + 'static
{
    /// Number of lanes.
    const N: usize;
    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// Lane `i` set to `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// Lane `i`.
    fn lane(self, i: usize) -> f64;
    /// The smaller of the two, lane by lane (neither is NaN).
    fn min(self, o: Self) -> Self;
    /// `|x|`, lane by lane.
    fn abs(self) -> Self;
    /// Each lane kept where `keep(i)`, else `+0.0` (a mask, not a branch).
    fn keep(self, keep: impl FnMut(usize) -> bool) -> Self;
    /// Whether every lane is below `x`.
    fn all_below(self, x: f64) -> bool;
}

impl Lane for f64 {
    const N: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        f64::min(self, o)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn keep(self, mut keep: impl FnMut(usize) -> bool) -> Self {
        if keep(0) { self } else { 0.0 }
    }
    #[inline(always)]
    fn all_below(self, x: f64) -> bool {
        self < x
    }
}

impl Lane for F64x2 {
    const N: usize = 2;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F64x2::splat(x)
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        F64x2::from([f(0), f(1)])
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.to_array()[i]
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        self.fast_min(o)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F64x2::abs(self)
    }
    #[inline(always)]
    fn keep(self, mut keep: impl FnMut(usize) -> bool) -> Self {
        let mask = |k: bool| f64::from_bits(u64::from(k).wrapping_neg());
        self & F64x2::from([mask(keep(0)), mask(keep(1))])
    }
    #[inline(always)]
    fn all_below(self, x: f64) -> bool {
        self.simd_lt(F64x2::splat(x)).all()
    }
}

#[cfg(test)]
mod tests {
    use super::{F64x2, Lane};

    /// Every operation of the trait gives in each of two lanes what it gives on one number.
    #[test]
    fn two_lanes_give_each_lane_what_one_number_gives() {
        let xs = [0.3, -2.0, 1e-300, -0.0, 7.5e10, 1.0 / 3.0];
        for &x in &xs {
            for &y in &xs {
                let two = |f: &dyn Fn(F64x2, F64x2) -> F64x2, g: &dyn Fn(f64, f64) -> f64| {
                    let v = f(F64x2::from_fn(|i| [x, y][i]), F64x2::from_fn(|i| [y, x][i]));
                    assert_eq!(v.lane(0).to_bits(), g(x, y).to_bits(), "{x} {y}");
                    assert_eq!(v.lane(1).to_bits(), g(y, x).to_bits(), "{y} {x}");
                };
                two(&|a, b| a + b, &|a, b| a + b);
                two(&|a, b| a - b, &|a, b| a - b);
                two(&|a, b| a * b, &|a, b| a * b);
                two(&|a, b| a / b, &|a, b| a / b);
                two(&|a, _| -a, &|a, _| -a);
                two(&|a, _| Lane::abs(a), &|a, _| Lane::abs(a));
                if x != 0.0 || y != 0.0 {
                    two(&|a, b| Lane::min(a, b), &|a, b| Lane::min(a, b));
                }
                let kept = F64x2::from_fn(|i| [x, y][i]).keep(|i| i == 1);
                assert_eq!(kept.lane(0).to_bits(), 0.0f64.to_bits());
                assert_eq!(kept.lane(1).to_bits(), y.to_bits());
                assert_eq!(
                    F64x2::from_fn(|i| [x, y][i]).all_below(1.0),
                    x < 1.0 && y < 1.0
                );
            }
        }
    }
}
