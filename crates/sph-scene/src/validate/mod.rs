//! Checks of a parsed scene before anything is built: every value in range, geometry
//! consistent, every model's parameters valid. One module per part of the scene, each check
//! beside the part it checks: [`materials`], [`geometry`] (tank, blocks, walls and the work
//! they cost), [`run`] (end time, steps, time step), [`models`] and [`outputs`] (intervals,
//! probes, outputs). A new check goes into the module of the part of the scene it reads.

mod geometry;
mod materials;
mod models;
mod outputs;
mod run;

use crate::error::SceneError;
use crate::schema::*;
use sph_models::prelude::*;

fn finite_vec(field: &str, v: &[f64], dim: usize) -> Result<(), SceneError> {
    if v.len() != dim || v.iter().any(|x| !x.is_finite()) {
        return Err(SceneError::invalid(
            field,
            format!("{v:?}"),
            format!("{dim} finite coordinates"),
        ));
    }
    Ok(())
}

fn positive(field: &str, x: f64) -> Result<(), SceneError> {
    if !(x.is_finite() && x > 0.0) {
        return Err(SceneError::invalid(
            field,
            x,
            format!("a finite {field} > 0"),
        ));
    }
    Ok(())
}

/// `prefix.min` and `prefix.max`: finite points with `max > min` in every coordinate.
fn ordered_box(prefix: &str, min: &[f64], max: &[f64], dim: usize) -> Result<(), SceneError> {
    finite_vec(&format!("{prefix}.min"), min, dim)?;
    finite_vec(&format!("{prefix}.max"), max, dim)?;
    if (0..dim).any(|a| max[a] <= min[a]) {
        return Err(SceneError::invalid(
            format!("{prefix}.max"),
            format!("{max:?}"),
            format!("greater than {prefix}.min = {min:?} in every coordinate"),
        ));
    }
    Ok(())
}

fn model_check(prefix: String, entry: &ModelEntry) -> Result<(), SceneError> {
    entry.validate().map_err(|e| SceneError::from((prefix, e)))
}

/// Checks every field of `scene`, part by part; the first error found is returned.
pub fn validate(scene: &Scene) -> Result<(), SceneError> {
    let dim = scene.dimension as usize;
    if dim != 2 && dim != 3 {
        return Err(SceneError::invalid("dimension", scene.dimension, "2 or 3"));
    }
    positive("resolution.dx", scene.resolution.dx)?;
    let (lo, hi) = H_FACTOR_RANGE;
    let hf = scene.resolution.h_factor;
    if !(lo..=hi).contains(&hf) {
        return Err(SceneError::invalid(
            "resolution.h_factor",
            hf,
            format!("{lo} <= h_factor <= {hi}"),
        ));
    }
    materials::check(scene, dim)?;
    geometry::tank(scene, dim)?;
    geometry::blocks(scene, dim)?;
    geometry::walls(scene, dim)?;
    geometry::budget(scene, dim)?;
    run::check(scene)?;
    outputs::intervals(scene)?;
    models::check(scene)?;
    outputs::probes_and_outputs(scene, dim)?;
    Ok(())
}
