//! A model written outside the framework that needs a quantity of its own: heat conduction
//! with a `temperature` field, registered under the name `HeatConduction` and used by
//! `scenes/heat_slab.ron`. `docs/writing-models.md` walks through it.
//!
//! ```
//! let mut registry = sph_cli::default_registry();
//! sph_example_heat::register(&mut registry);
//! assert!(registry.names(sph_core::model::Slot::Force).contains(&"HeatConduction"));
//! assert_eq!(registry.providers("temperature"), ["HeatConduction (force)"]);
//! ```

mod heat_conduction;

pub use heat_conduction::{
    ConductionRate, HeatConduction, Temperature, TemperatureRate, advance_temperature,
};

/// Registers [`HeatConduction`].
pub fn register(registry: &mut sph_core::model::Registry) {
    registry.register::<HeatConduction>();
}
