//! The dimension of a simulation as a vector type.
//!
//! Every system is generic over [`Vector`], implemented for [`glam::DVec2`] (2D) and
//! [`glam::DVec3`] (3D), so one implementation of a model serves both dimensions and the
//! compiler specialises the pair loops for each.

use glam::{DVec2, DVec3};
use std::fmt::Debug;
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A position, velocity or acceleration in 2D or 3D (double precision).
pub trait Vector:
    Copy
    + Send
    + Sync
    + 'static
    + Debug
    + Default
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<f64, Output = Self>
    + AddAssign
    + SubAssign
    + Neg<Output = Self>
    + serde::Serialize
    + serde::de::DeserializeOwned
{
    /// Number of spatial dimensions.
    const DIM: usize;
    /// The zero vector.
    const ZERO: Self;
    /// Dot product.
    fn dot(self, other: Self) -> f64;
    /// Squared Euclidean length.
    fn length_squared(self) -> f64 {
        self.dot(self)
    }
    /// Euclidean length.
    fn length(self) -> f64 {
        self.length_squared().sqrt()
    }
    /// The vector over its length: a unit vector, or zero for the zero vector.
    fn unit_or_zero(self) -> Self {
        let len = self.length();
        if len > 0.0 {
            self * (1.0 / len)
        } else {
            Self::ZERO
        }
    }
    /// Component along `axis` (0 = x, 1 = y, 2 = z).
    fn get(self, axis: usize) -> f64;
    /// Sets the component along `axis`.
    fn set(&mut self, axis: usize, value: f64);
    /// Component-wise minimum.
    fn min(self, other: Self) -> Self;
    /// Component-wise maximum.
    fn max(self, other: Self) -> Self;
    /// Whether every component is finite.
    fn is_finite(self) -> bool;
    /// Builds a vector from the first `DIM` values of `values`; missing values are zero.
    fn from_slice(values: &[f64]) -> Self {
        let mut v = Self::ZERO;
        for (axis, x) in values.iter().take(Self::DIM).enumerate() {
            v.set(axis, *x);
        }
        v
    }
    /// The vector padded with zeros to three components (for output formats that are 3D).
    fn to_array3(self) -> [f64; 3] {
        let mut out = [0.0; 3];
        for (axis, x) in out.iter_mut().enumerate().take(Self::DIM) {
            *x = self.get(axis);
        }
        out
    }
}

impl Vector for DVec2 {
    const DIM: usize = 2;
    const ZERO: Self = DVec2::ZERO;
    #[inline(always)]
    fn dot(self, other: Self) -> f64 {
        DVec2::dot(self, other)
    }
    #[inline(always)]
    fn get(self, axis: usize) -> f64 {
        self[axis]
    }
    #[inline(always)]
    fn set(&mut self, axis: usize, value: f64) {
        self[axis] = value;
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        DVec2::min(self, other)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        DVec2::max(self, other)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        DVec2::is_finite(self)
    }
}

impl Vector for DVec3 {
    const DIM: usize = 3;
    const ZERO: Self = DVec3::ZERO;
    #[inline(always)]
    fn dot(self, other: Self) -> f64 {
        DVec3::dot(self, other)
    }
    #[inline(always)]
    fn get(self, axis: usize) -> f64 {
        self[axis]
    }
    #[inline(always)]
    fn set(&mut self, axis: usize, value: f64) {
        self[axis] = value;
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        DVec3::min(self, other)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        DVec3::max(self, other)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        DVec3::is_finite(self)
    }
}
