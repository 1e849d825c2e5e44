//! What a scene implies before it is built: the smoothing length, each material's speed of
//! sound, the fluid depth and the particle count.

use crate::error::SceneError;
use crate::schema::*;

/// Quantities derived from a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Derived {
    /// Smoothing length (m).
    pub h: f64,
    /// Speed of sound of each material, in the scene's order (m/s).
    pub sound_speeds: Vec<f64>,
    /// Fluid depth used for `SqrtGH` (m).
    pub depth: f64,
    /// Number of fluid particles.
    pub fluid_particles: usize,
}

/// Computes what the scene implies: `h`, `c0`, fluid depth, particle count.
pub fn derive(scene: &Scene) -> Result<Derived, SceneError> {
    let dim = scene.dimension as usize;
    let dx = scene.resolution.dx;
    let up = dim - 1;
    let (mut top, mut bottom) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut count = 0usize;
    for (block, seeds) in scene.blocks.iter().zip(crate::overlap::block_seeds(scene)?) {
        let (min, max) = block.bounds(dim, scene.base())?;
        top = top.max(max[up]);
        bottom = bottom.min(min[up]);
        count += seeds.len();
    }
    let depth = if top > bottom { top - bottom } else { 0.0 };
    let g = scene
        .gravity
        .as_deref()
        .map(|g| g.iter().map(|x| x * x).sum::<f64>().sqrt())
        .unwrap_or(0.0);
    let sound_speeds = scene
        .materials
        .iter()
        .map(|m| match m.sound_speed {
            SoundSpeed::Fixed(c) => c,
            SoundSpeed::SqrtGH(k) => k * (g * depth).sqrt(),
        })
        .collect();
    Ok(Derived {
        h: scene.resolution.h_factor * dx,
        sound_speeds,
        depth,
        fluid_particles: count,
    })
}
