//! Gravity, the constant body force `dv/dt = g`, added by the scene's `gravity` field.

use super::body::BodyForce;
use crate::vector::Vector;

/// Uniform gravitational acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GravityForce<V>(pub V);

impl<V: Vector> BodyForce<V> for GravityForce<V> {
    #[inline(always)]
    fn acceleration(&self, _x: V, _v: V) -> V {
        self.0
    }
}
