//! Symmetric pressure gradient (Monaghan 1992, eq. 3.1):
//! `dv_a/dt = - sum_b m_b (P_a / rho_a^2 + P_b / rho_b^2) grad_a W_ab`.
//!
//! Antisymmetric in a and b, so it conserves linear momentum exactly (to round-off).

use crate::builder::SimBuilder;
use crate::model::{BuildError, Model, Slot};
use crate::neighbours::NeighbourList;
use crate::particles::Particles;
use crate::schedule::SphSet;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The pressure force of the momentum equation; every scene has it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PressureGradient;

impl Model for PressureGradient {
    const NAME: &'static str = "PressureGradient";
    const SLOT: Slot = Slot::Force;
    const HAS_PARAMS: bool = false;
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        b.add_systems(SphSet::Forces, pressure_gradient::<V>);
        Ok(())
    }
}

/// Adds the pressure acceleration to every fluid particle.
pub fn pressure_gradient<V: Vector>(mut parts: ResMut<Particles<V>>, list: Res<NeighbourList>) {
    let p = &mut *parts;
    let (pos, mass, rho, pr) = (&p.pos, &p.mass, &p.rho, &p.p);
    p.acc
        .par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(a, acc)| {
            let pa = pr[a] / (rho[a] * rho[a]);
            let mut s = V::ZERO;
            list.for_each(pos, a, |b, r_ab, f| {
                s -= r_ab * (f * mass[b] * (pa + pr[b] / (rho[b] * rho[b])));
            });
            *acc += s;
        });
}
