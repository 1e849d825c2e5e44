//! The models of a scene: each checks its own parameters.

use super::*;

/// Density, equation of state, viscosity, forces, boundaries, integrator and shifting.
pub(super) fn check(scene: &Scene) -> Result<(), SceneError> {
    model_check("density".into(), &scene.density.0)?;
    model_check("equation_of_state".into(), &scene.equation_of_state.0)?;
    if let Some(v) = &scene.viscosity {
        model_check("viscosity".into(), &v.0)?;
    }
    for (i, f) in scene.forces.iter().enumerate() {
        model_check(format!("forces[{i}]"), &f.0)?;
    }
    for (i, b) in scene.boundaries.iter().enumerate() {
        model_check(format!("boundaries[{i}]"), &b.0)?;
    }
    model_check("integrator".into(), &scene.integrator.0)?;
    if let Some(s) = &scene.shifting {
        model_check("shifting".into(), &s.0)?;
    }
    Ok(())
}
