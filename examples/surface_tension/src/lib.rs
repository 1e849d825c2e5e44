//! A model written outside the framework whose force needs two quantities of its own,
//! computed one after the other: the continuum surface force of Morris (2000), with a
//! colour-gradient `normal` field and a `curvature` field computed from it in a later pass.
//! Registered under the name `SurfaceTension`, used by `scenes/square_drop.ron` and
//! `scenes/oscillating_drop.ron` (with the initial condition [`DeformedDrop`]).
//!
//! ```
//! let mut registry = sph_cli::default_registry();
//! sph_example_surface_tension::register(&mut registry);
//! assert_eq!(registry.providers("curvature"), ["SurfaceTension (force)"]);
//! ```

mod deformed_drop;
mod surface_tension;

pub use deformed_drop::DeformedDrop;

pub use surface_tension::{
    Capillary, ColourGradient, Curvature, CurvatureOf, Normal, SurfaceForce, SurfaceTension,
    capillary_limit,
};

/// Registers [`SurfaceTension`] and the initial condition [`DeformedDrop`].
pub fn register(registry: &mut sph_core::model::Registry) {
    registry
        .register::<SurfaceTension>()
        .register::<DeformedDrop>();
}

/// The index of the material called `name` among the scene's, or the error of `model`
/// listing them.
fn material_index<V: sph_core::vector::Vector>(
    b: &sph_core::builder::SimBuilder<V>,
    model: &str,
    name: &str,
) -> Result<usize, sph_core::model::BuildError> {
    let materials = &b.config().materials;
    materials
        .iter()
        .position(|m| m.name == name)
        .ok_or_else(|| {
            let names: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
            sph_core::model::BuildError::Unsupported {
                model: model.into(),
                reason: format!(
                    "material {name:?} is not one of the scene's materials: {}",
                    names.join(", ")
                ),
            }
        })
}
