//! The built-in wall motions (slot `WallMotion`; see [`sph_core::motion`]): [`Sliding`] (a
//! wall moving in its own plane, such as a lid: velocity without displacement),
//! [`Translating`] (constant velocity) and [`Sinusoidal`] (a piston or wave paddle).

use sph_core::model::{BuildError, ParamError};
use sph_core::motion::WallMotionFn;
use sph_core::vector::Vector;

pub mod sinusoidal;
pub mod sliding;
pub mod translating;

pub use sinusoidal::Sinusoidal;
pub use sliding::Sliding;
pub use translating::Translating;

pub(crate) fn vector<V: Vector>(name: &str, v: &[f64]) -> Result<V, BuildError> {
    if v.len() != V::DIM {
        return Err(BuildError::Unsupported {
            model: name.into(),
            reason: format!("{v:?} needs {} components in a {}D scene", V::DIM, V::DIM),
        });
    }
    Ok(V::from_slice(v))
}

pub(crate) fn finite(field: &str, v: &[f64]) -> Result<(), ParamError> {
    for (i, x) in v.iter().enumerate() {
        ParamError::check_finite(&format!("{field}[{i}]"), *x)?;
    }
    Ok(())
}

pub(crate) struct Steady<V>(pub(crate) V, pub(crate) bool);

impl<V: Vector> WallMotionFn<V> for Steady<V> {
    fn displacement(&self, t: f64) -> V {
        if self.1 { self.0 * t } else { V::ZERO }
    }
    fn velocity(&self, _t: f64) -> V {
        self.0
    }
    fn acceleration(&self, _t: f64) -> V {
        V::ZERO
    }
}
