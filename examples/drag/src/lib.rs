//! A model written outside the framework: linear drag `dv/dt = -k v`, registered under the
//! name `Drag` with its serde parameter type, and used by `scenes/falling_with_drag.ron`.
//!
//! ```
//! let mut registry = sph_cli::default_registry();
//! sph_example_drag::register(&mut registry);
//! assert!(registry.names(sph_core::model::Slot::Force).contains(&"Drag"));
//! ```

use serde::{Deserialize, Serialize};
use sph_core::prelude::*;

/// Linear drag `dv/dt = -k v` on every fluid particle; a body falling under gravity `g`
/// reaches the terminal speed `|g| / k`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drag {
    /// Drag rate `k` (1/s).
    pub k: f64,
}

impl Model for Drag {
    const NAME: &'static str = "Drag";
    const SLOT: Slot = Slot::Force;
    fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_range("k", self.k, 0.0, 1e6)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        b.add_body_force(DragForce { k: self.k });
        Ok(())
    }
}

/// The acceleration of [`Drag`].
#[derive(Clone, Copy, Debug)]
pub struct DragForce {
    k: f64,
}

impl<V: Vector> BodyForce<V> for DragForce {
    #[inline(always)]
    fn acceleration(&self, _x: V, v: V) -> V {
        v * -self.k
    }
}

/// Registers [`Drag`].
pub fn register(registry: &mut Registry) {
    registry.register::<Drag>();
}
