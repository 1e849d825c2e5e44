//! Velocity Verlet (kick-drift-kick leapfrog), one force evaluation per step:
//! `v' = v + dt/2 a(t)`, `x(t+dt) = x + dt v'`, evaluate at `(x(t+dt), v')`,
//! `v(t+dt) = v' + dt/2 a(t+dt)`. Density is kicked like velocity:
//! `rho' = rho + dt/2 D(t)`, evaluated at `rho' + dt/2 D(t)`, `rho(t+dt) = rho' + dt/2 D(t+dt)`.
//! Exact for constant acceleration; second order and time-reversible for conservative forces.

use crate::builder::SimBuilder;
use crate::model::{BuildError, Model, Slot};
use crate::particles::Particles;
use crate::schedule::SphSet;
use crate::simulation::SimClock;
use crate::vector::Vector;
use crate::workers::per_worker;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Velocity Verlet.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Leapfrog;

/// Densities after the first half kick.
#[derive(Resource, Debug, Default)]
pub struct LeapfrogState {
    rho_half: Vec<f64>,
}

impl Model for Leapfrog {
    const NAME: &'static str = "Leapfrog";
    const SLOT: Slot = Slot::Integrator;
    const HAS_PARAMS: bool = false;
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        b.set_stages(1);
        b.insert_resource(LeapfrogState::default());
        b.add_systems(SphSet::PreStep, kick_drift::<V>);
        b.add_systems(SphSet::Integrate, kick::<V>);
        Ok(())
    }
}

/// First half kick and the drift, with the rates of the previous step.
pub fn kick_drift<V: Vector>(
    mut parts: ResMut<Particles<V>>,
    mut state: ResMut<LeapfrogState>,
    clock: Res<SimClock>,
) {
    let half = 0.5 * clock.dt;
    let dt = clock.dt;
    let p = &mut *parts;
    let nf = p.n_fluid;
    p.pos[..nf]
        .par_iter_mut()
        .zip(p.vel[..nf].par_iter_mut())
        .zip(p.acc.par_iter())
        .with_min_len(per_worker(nf, 1024))
        .for_each(|((x, v), a)| {
            *v += *a * half;
            *x += *v * dt;
        });
    state.rho_half.resize(p.drho.len(), 0.0);
    state
        .rho_half
        .par_iter_mut()
        .zip(p.rho.par_iter_mut().zip(p.drho.par_iter()))
        .with_min_len(per_worker(p.drho.len(), 1024))
        .for_each(|(rh, (r, d))| {
            *rh = *r + half * d;
            *r = *rh + half * d;
        });
}

/// Second half kick with the new rates.
pub fn kick<V: Vector>(
    mut parts: ResMut<Particles<V>>,
    state: Res<LeapfrogState>,
    clock: Res<SimClock>,
) {
    let half = 0.5 * clock.dt;
    let p = &mut *parts;
    let nf = p.n_fluid;
    p.vel[..nf]
        .par_iter_mut()
        .zip(p.acc.par_iter())
        .with_min_len(per_worker(nf, 1024))
        .for_each(|(v, a)| *v += *a * half);
    p.rho
        .par_iter_mut()
        .zip(state.rho_half.par_iter().zip(p.drho.par_iter()))
        .with_min_len(per_worker(p.drho.len(), 1024))
        .for_each(|(r, (rh, d))| *r = rh + half * d);
}
