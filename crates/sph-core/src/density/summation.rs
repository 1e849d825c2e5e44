//! Summation density `rho_a = sum_b m_b W_ab` (Monaghan 1992, eq. 2.1), self term included.

use crate::builder::SimBuilder;
use crate::kernel::{Kernel, KernelShape};
use crate::model::{BuildError, Model, Slot};
use crate::neighbours::NeighbourGrid;
use crate::particles::Particles;
use crate::schedule::SphSet;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Density from the kernel sum over neighbours, every evaluation. Carries no density rate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SummationDensity;

impl Model for SummationDensity {
    const NAME: &'static str = "Summation";
    const SLOT: Slot = Slot::Density;
    const HAS_PARAMS: bool = false;
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        crate::with_kernel!(b.kernel(), K => b.add_systems(SphSet::Density, summation_density::<V, K>));
        Ok(())
    }
}

/// `rho_a = sum_b m_b W_ab` for every particle.
pub fn summation_density<V: Vector, K: KernelShape>(
    mut parts: ResMut<Particles<V>>,
    grid: Res<NeighbourGrid<V>>,
    kernel: Res<Kernel<K>>,
) {
    let p = &mut *parts;
    let (pos, mass) = (&p.pos, &p.mass);
    let w0 = kernel.w(0.0);
    p.rho
        .par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(a, rho_a)| {
            let mut s = mass[a] * w0;
            grid.for_each_neighbour(pos, a, |b, _, r2| s += mass[b] * kernel.w(r2.sqrt()));
            *rho_a = s;
        });
}
