//! Dynamic boundary particles (Crespo, Gomez-Gesteira & Dalrymple 2007, CMC 5, 173):
//! layers of wall particles that obey the same continuity and state equations as the fluid
//! but do not move; the pressure they build up as fluid approaches keeps it out.
//! As in DualSPHysics, a wall particle's density never falls below `rho0`, so walls do not
//! attract fluid.

use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sph_core::builder::{FluidProperties, ParticleInit, SimBuilder, Tank, WallShape};
use sph_core::model::{BuildError, Model, ParamError, Slot};
use sph_core::particles::Particles;
use sph_core::schedule::SphSet;
use sph_core::vector::Vector;

/// Dynamic boundary particles built around the scene's tank.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicParticles {
    /// Number of particle layers in each wall.
    #[serde(default = "default_layers")]
    pub layers: u32,
}

fn default_layers() -> u32 {
    3
}

impl Default for DynamicParticles {
    fn default() -> Self {
        DynamicParticles {
            layers: default_layers(),
        }
    }
}

impl Model for DynamicParticles {
    const NAME: &'static str = "DynamicParticles";
    const SLOT: Slot = Slot::Boundary;
    fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_range("layers", self.layers as f64, 1.0, 10.0)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        add_wall_particles(b, self.layers as usize, Self::NAME)?;
        b.add_systems(SphSet::Constraints, wall_density_floor::<V>);
        Ok(())
    }
}

/// Adds `layers` of wall particles around the tank and in every wall solid of the scene (with
/// the solid's motion, if it has one), one per lattice point where solids meet (the first
/// solid's, the tank before the others); `model` names the boundary model in errors.
pub fn add_wall_particles<V: Vector>(
    b: &mut SimBuilder<V>,
    layers: usize,
    model: &str,
) -> Result<(), BuildError> {
    let dx = b.config().dx;
    let tank = b.tank();
    let mut walls = Vec::new();
    if let Some(tank) = &tank {
        walls.extend(tank_walls(tank, dx, layers));
    }
    for (i, shape) in b.config().walls.clone().iter().enumerate() {
        let motion = b.wall_motion(i);
        let mut particles = shape_walls(shape, tank.as_ref(), dx, layers).ok_or_else(|| {
            BuildError::Unsupported {
                model: model.into(),
                reason: "a half-space wall needs a tank to bound it".into(),
            }
        })?;
        particles.iter_mut().for_each(|p| {
            p.motion = motion;
            p.solid = Some(i as u16);
        });
        walls.extend(particles);
    }
    // Solids that meet share lattice points: keep one particle per point.
    let origin = tank.map_or(V::ZERO, |t| t.min);
    let mut seen = std::collections::HashSet::new();
    walls.retain(|p| {
        let key: Vec<i64> = (0..V::DIM)
            .map(|a| ((p.pos.get(a) - origin.get(a)) / dx - 0.5).round() as i64)
            .collect();
        seen.insert(key)
    });
    b.add_walls(walls);
    Ok(())
}

/// Wall particles on the lattice `min + (i + 1/2) dx` that lie outside the tank's interior
/// and within `layers` spacings of it (above the top only when the tank is closed; never
/// across a periodic axis).
pub fn tank_walls<V: Vector>(tank: &Tank<V>, dx: f64, layers: usize) -> Vec<ParticleInit<V>> {
    let d = V::DIM;
    let (lo, hi) = padded(tank, layers as f64 * dx);
    lattice_in(tank.min, lo, hi, dx, |x| {
        let inside = (0..d).all(|a| {
            tank.periodic[a] || (x.get(a) > tank.min.get(a) && x.get(a) < tank.max.get(a))
        });
        let above = x.get(d - 1) > tank.max.get(d - 1);
        !(inside || (tank.open_top && above))
    })
}

/// The tank's box grown by `thick` on every side that is not periodic.
fn padded<V: Vector>(tank: &Tank<V>, thick: f64) -> (V, V) {
    let mut pad = V::ZERO;
    for a in 0..V::DIM {
        if !tank.periodic[a] {
            pad.set(a, thick);
        }
    }
    (tank.min - pad, tank.max + pad)
}

/// Lattice points `origin + (i + 1/2) dx` inside the box `lo..hi`.
fn lattice_in<V: Vector>(
    origin: V,
    lo: V,
    hi: V,
    dx: f64,
    mut keep: impl FnMut(V) -> bool,
) -> Vec<ParticleInit<V>> {
    let d = V::DIM;
    let mut first = [0i64; 3];
    let mut last = [0i64; 3];
    for a in 0..d {
        first[a] = ((lo.get(a) - origin.get(a)) / dx - 0.5).ceil() as i64;
        last[a] = ((hi.get(a) - origin.get(a)) / dx - 0.5).floor() as i64;
        if last[a] < first[a] {
            return Vec::new();
        }
    }
    let mut out = Vec::new();
    let mut idx = first;
    loop {
        let mut x = V::ZERO;
        for (a, i) in idx.iter().enumerate().take(d) {
            x.set(a, origin.get(a) + (*i as f64 + 0.5) * dx);
        }
        if keep(x) {
            out.push(ParticleInit::new(x, V::ZERO));
        }
        let mut a = 0;
        loop {
            idx[a] += 1;
            if idx[a] <= last[a] {
                break;
            }
            idx[a] = first[a];
            a += 1;
            if a == d {
                return out;
            }
        }
    }
}

/// Wall particles of a [`WallShape`], on the tank's lattice when there is a tank; `None`
/// for a half-space without a tank to bound it.
pub fn shape_walls<V: Vector>(
    shape: &WallShape<V>,
    tank: Option<&Tank<V>>,
    dx: f64,
    layers: usize,
) -> Option<Vec<ParticleInit<V>>> {
    let origin = tank.map_or(V::ZERO, |t| t.min);
    let thick = layers as f64 * dx;
    Some(match shape {
        WallShape::Box { min, max } => lattice_in(origin, *min, *max, dx, |x| {
            (0..V::DIM).any(|a| x.get(a) - min.get(a) < thick || max.get(a) - x.get(a) < thick)
        }),
        WallShape::HalfSpace { point, normal } => {
            let (lo, hi) = padded(tank?, thick);
            lattice_in(origin, lo, hi, dx, |x| {
                let depth = (x - *point).dot(*normal);
                (-thick..0.0).contains(&depth)
            })
        }
        WallShape::Points { points, .. } => points
            .iter()
            .map(|p| ParticleInit::new(*p, V::ZERO))
            .collect(),
    })
}

/// Keeps wall densities at or above `rho0`.
pub fn wall_density_floor<V: Vector>(mut parts: ResMut<Particles<V>>, props: Res<FluidProperties>) {
    let nf = parts.n_fluid;
    let rho0 = props.rest_density;
    parts.rho[nf..]
        .par_iter_mut()
        .with_min_len(1024)
        .for_each(|r| *r = r.max(rho0));
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn obstacles_and_half_spaces_become_wall_layers() {
        let tank = Tank {
            min: DVec2::ZERO,
            max: DVec2::new(1.0, 1.0),
            open_top: true,
            periodic: [false; 3],
        };
        let b = WallShape::Box {
            min: DVec2::new(0.4, 0.0),
            max: DVec2::new(0.6, 0.3),
        };
        // A 2 x 3 block of lattice cells, all within two layers of its surface.
        assert_eq!(shape_walls(&b, Some(&tank), 0.1, 2).unwrap().len(), 6);
        let big = WallShape::Box {
            min: DVec2::ZERO,
            max: DVec2::new(1.0, 1.0),
        };
        // 10 x 10 cells less the 6 x 6 interior farther than two layers from the surface.
        assert_eq!(
            shape_walls(&big, Some(&tank), 0.1, 2).unwrap().len(),
            100 - 36
        );
        let slope = WallShape::HalfSpace {
            point: DVec2::new(0.0, 0.5),
            normal: DVec2::new(0.0, 1.0),
        };
        let walls = shape_walls(&slope, Some(&tank), 0.1, 2).unwrap();
        assert!(walls.iter().all(|p| p.pos.y > 0.29 && p.pos.y < 0.5));
        assert_eq!(walls.len(), 14 * 2);
        assert!(shape_walls(&slope, None, 0.1, 2).is_none());
    }

    #[test]
    fn tank_walls_surround_the_interior_with_the_given_layers() {
        let tank = Tank {
            min: DVec2::ZERO,
            max: DVec2::new(1.0, 0.5),
            open_top: true,
            periodic: [false; 3],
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
        // Periodic along x: the bottom only, no wider than the period, no side walls.
        let periodic = Tank {
            periodic: [true, false, false],
            ..tank
        };
        let walls = tank_walls(&periodic, 0.1, 2);
        assert_eq!(walls.len(), 10 * 2);
        assert!(
            walls
                .iter()
                .all(|p| p.pos.y < 0.0 && (0.0..1.0).contains(&p.pos.x))
        );
    }
}
