//! Body forces: accelerations `a(x, v)` that act on each fluid particle alone.

use crate::particles::Particles;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use rayon::prelude::*;

/// An acceleration that depends only on a particle's own position and velocity (gravity,
/// drag, a frame acceleration). The framework runs the parallel loop; the model gives the
/// formula. Add one with [`SimBuilder::add_body_force`](crate::builder::SimBuilder::add_body_force).
pub trait BodyForce<V: Vector>: Send + Sync + 'static {
    /// Acceleration of a fluid particle at `x` moving with `v`.
    fn acceleration(&self, x: V, v: V) -> V;
}

/// The resource that holds a body force of type `F`.
#[derive(Resource)]
pub struct BodyForceModel<F>(pub F);

/// Adds `F`'s acceleration to every fluid particle.
pub fn body_force<V: Vector, F: BodyForce<V>>(
    mut parts: ResMut<Particles<V>>,
    force: Res<BodyForceModel<F>>,
) {
    let p = &mut *parts;
    let nf = p.n_fluid;
    let f = &force.0;
    p.acc
        .par_iter_mut()
        .zip(p.pos[..nf].par_iter().zip(p.vel[..nf].par_iter()))
        .with_min_len(1024)
        .for_each(|(a, (x, v))| *a += f.acceleration(*x, *v));
}
