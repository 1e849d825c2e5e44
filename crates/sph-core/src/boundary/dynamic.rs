//! Dynamic boundary particles (Crespo, Gomez-Gesteira & Dalrymple 2007, CMC 5, 173):
//! layers of wall particles that obey the same continuity and state equations as the fluid
//! but do not move; the pressure they build up as fluid approaches keeps it out.
//! As in DualSPHysics, a wall particle's density never falls below `rho0`, so walls do not
//! attract fluid.

use crate::builder::{FluidProperties, ParticleInit, SimBuilder, Tank};
use crate::model::{BuildError, Model, ParamError, Slot};
use crate::particles::Particles;
use crate::schedule::SphSet;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Dynamic boundary particles built around the scene's tank.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicBoundary {
    /// Number of particle layers in each wall.
    #[serde(default = "default_layers")]
    pub layers: u32,
}

fn default_layers() -> u32 {
    3
}

impl Default for DynamicBoundary {
    fn default() -> Self {
        DynamicBoundary {
            layers: default_layers(),
        }
    }
}

impl Model for DynamicBoundary {
    const NAME: &'static str = "DynamicParticles";
    const SLOT: Slot = Slot::Boundary;
    fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_range("layers", self.layers as f64, 1.0, 10.0)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        if let Some(tank) = b.tank() {
            let walls = tank_walls(&tank, b.config().dx, self.layers as usize);
            b.add_walls(walls);
        }
        b.add_systems(SphSet::Constraints, wall_density_floor::<V>);
        Ok(())
    }
}

/// Wall particles on the lattice `min + (i + 1/2) dx` that lie outside the tank's interior
/// and within `layers` spacings of it (above the top only when the tank is closed).
pub fn tank_walls<V: Vector>(tank: &Tank<V>, dx: f64, layers: usize) -> Vec<ParticleInit<V>> {
    let d = V::DIM;
    let pad = layers as f64 * dx;
    let mut lo = [0i64; 3];
    let mut hi = [0i64; 3];
    for a in 0..d {
        lo[a] = -(layers as i64);
        hi[a] = ((tank.max.get(a) - tank.min.get(a) + pad) / dx - 0.5).floor() as i64;
    }
    let mut out = Vec::new();
    let mut idx = lo;
    loop {
        let mut x = V::ZERO;
        for (a, i) in idx.iter().enumerate().take(d) {
            x.set(a, tank.min.get(a) + (*i as f64 + 0.5) * dx);
        }
        let inside = (0..d).all(|a| x.get(a) > tank.min.get(a) && x.get(a) < tank.max.get(a));
        let above = x.get(d - 1) > tank.max.get(d - 1);
        if !(inside || (tank.open_top && above)) {
            out.push(ParticleInit {
                pos: x,
                vel: V::ZERO,
            });
        }
        // Next lattice index (x fastest).
        let mut a = 0;
        loop {
            idx[a] += 1;
            if idx[a] <= hi[a] {
                break;
            }
            idx[a] = lo[a];
            a += 1;
            if a == d {
                return out;
            }
        }
    }
}

/// Keeps wall densities at or above `rho0`.
pub fn wall_density_floor<V: Vector>(mut parts: ResMut<Particles<V>>, props: Res<FluidProperties>) {
    let nf = parts.n_fluid;
    let rho0 = props.rest_density;
    parts.rho[nf..]
        .par_iter_mut()
        .for_each(|r| *r = r.max(rho0));
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn tank_walls_surround_the_interior_with_the_given_layers() {
        let tank = Tank {
            min: DVec2::ZERO,
            max: DVec2::new(1.0, 0.5),
            open_top: true,
        };
        let walls = tank_walls(&tank, 0.1, 2);
        // Bottom: 14 columns x 2 layers; sides: 2 x 2 columns x 5 rows.
        assert_eq!(walls.len(), 14 * 2 + 2 * 2 * 5);
        assert!(walls.iter().all(|p| p.pos.y < 0.5));
        let closed = Tank {
            open_top: false,
            ..tank
        };
        assert_eq!(tank_walls(&closed, 0.1, 2).len(), 14 * 2 * 2 + 2 * 2 * 5);
    }
}
