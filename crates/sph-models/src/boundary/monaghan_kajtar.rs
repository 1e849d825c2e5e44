//! Repulsive boundary particles (Monaghan & Kajtar 2009, Comput. Phys. Commun. 180, 1811):
//! one layer of boundary particles on the wall surface, spaced `dx / beta`, that take no part
//! in the fluid's density and pressure sums and push each fluid particle `a` within the
//! kernel support away with (eq. 3.1 there)
//!
//! `dv_a/dt += sum_k (K / beta) (r_ak / |r_ak|^2) Phi(|r_ak| / h) 2 m_k / (m_a + m_k)`,
//!
//! with `r_ak = x_a - x_k` and the dimensionless Wendland C4 profile of section 4 there,
//! `Phi(q) = (1.77 / 32) (1 + 5 q / 2 + 2 q^2) (2 - q)^5` for `q < 2` (`Phi(0) = 1.77`).
//! Here `h` is half the fluid kernel's support, so the force reaches exactly as far as the
//! fluid's interactions. `K` has the units of a squared velocity; the paper takes `g D` (`D`
//! the fluid depth), the default here (`D` from the highest fluid particle above the tank
//! floor; `(c0 / 10)^2` without gravity). The boundary particles have the reference
//! material's fluid mass.
//!
//! The boundary line lies half a spacing beyond each wall surface, where the first layer of
//! the other wall methods lies: the first fluid row then starts a spacing from it, where
//! `K = g D` nearly balances the hydrostatic push of the fluid above (510 against
//! 430 m/s^2 at the floor of a 1 m column at dx = 0.02, h = 1.414 dx; on the surface itself
//! the repulsion would be 3.3 times too strong and throw the first row off the wall).
//!
//! With the scene's artificial viscosity, the fluid-boundary pairs also carry its term
//! (the `- m_k Pi_ak grad W_ak` of the paper's eq. 3.1, the wall at rest, `rho_k = rho_a`):
//! without it nothing damps the fluid bouncing on the repulsion. The force is normal to a
//! flat wall and does not shear the fluid (free slip). The walls do not move (a wall solid
//! with a `motion` is refused).

use crate::viscosity::Artificial;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sph_core::builder::{FluidProperties, SimBuilder, Tank, WallShape};
use sph_core::clock::SimClock;
use sph_core::kernel::{Kernel, KernelShape};
use sph_core::loads::{Share, WallLoads, sampled_end};
use sph_core::model::{BuildError, Model, ParamError, Slot};
use sph_core::neighbours::NeighbourGrid;
use sph_core::particles::Particles;
use sph_core::schedule::SphSet;
use sph_core::simulation::StageCount;
use sph_core::timestep::Landing;
use sph_core::vector::Vector;
use std::collections::HashSet;

/// Repulsive boundary particles (Monaghan & Kajtar 2009) on the tank and wall solids.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonaghanKajtar {
    /// `K`, the strength of the force (m^2/s^2); default `(c0 / 10)^2`.
    #[serde(default)]
    pub strength: Option<f64>,
    /// `beta`, the fluid spacing over the boundary particle spacing (default 2).
    #[serde(default)]
    pub beta: Option<u32>,
}

impl MonaghanKajtar {
    fn beta(&self) -> u32 {
        self.beta.unwrap_or(2)
    }
}

impl Model for MonaghanKajtar {
    const NAME: &'static str = "MonaghanKajtar";
    const SLOT: Slot = Slot::Boundary;
    fn validate(&self) -> Result<(), ParamError> {
        if let Some(k) = self.strength {
            ParamError::check_range("strength", k, 1e-12, 1e12)?;
        }
        ParamError::check_range("beta", self.beta() as f64, 1.0, 8.0)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        let unsupported = |reason: &str| BuildError::Unsupported {
            model: Self::NAME.into(),
            reason: reason.into(),
        };
        let walls = b.config().walls.clone();
        if (0..walls.len()).any(|i| b.wall_motion(i).is_some()) {
            return Err(unsupported(
                "its walls cannot move; use GeneralizedWall or DynamicParticles for a moving wall",
            ));
        }
        let props = *b.world_mut().resource::<FluidProperties>();
        let spacing = props.dx / self.beta() as f64;
        let offset = 0.5 * props.dx;
        let tank = b.tank();
        let mut points = Vec::new();
        if let Some(tank) = &tank {
            points.extend(
                tank_surface(tank, spacing, offset)
                    .into_iter()
                    .map(|x| (x, None)),
            );
        }
        for (i, shape) in walls.iter().enumerate() {
            points.extend(
                shape_surface(shape, tank.as_ref(), spacing, offset)
                    .ok_or_else(|| unsupported("a half-space wall needs a tank to bound it"))?
                    .into_iter()
                    .map(|x| (x, Some(i as u16))),
            );
        }
        let (points, solid): (Vec<V>, Vec<Option<u16>>) =
            deduplicate(points, spacing).into_iter().unzip();
        let radius = b.config().kernel.support() * props.h;
        let mut grid = NeighbourGrid::<V>::new(radius, None);
        if let Some(tank) = tank.filter(|t| t.periodic.iter().any(|p| *p)) {
            for a in (0..V::DIM).filter(|a| tank.periodic[*a]) {
                grid.set_periodic(a, tank.min.get(a), tank.max.get(a));
            }
        }
        grid.build(&points);
        let strength = self.strength.unwrap_or_else(|| default_strength(b, &props));
        let alpha_c0 = b
            .world_mut()
            .get_resource::<Artificial>()
            .map_or(0.0, |v| v.alpha * props.sound_speed);
        b.insert_resource(RepulsiveWall {
            points,
            grid,
            k_over_beta: strength / self.beta() as f64,
            inv_h: 2.0 / radius,
            mass: props.rest_density * props.dx.powi(V::DIM as i32),
            alpha_c0,
            solid,
        });
        sph_core::with_kernel!(b.kernel(), K => b.add_systems(SphSet::Forces, repulsive_wall_force::<V, K>));
        Ok(())
    }
}

/// `K = g D`, with `D` the height of the highest fluid particle above the tank floor (or
/// above the lowest fluid particle without a tank); `(c0 / 10)^2` without gravity or fluid.
fn default_strength<V: Vector>(b: &SimBuilder<V>, props: &FluidProperties) -> f64 {
    let g = b.config().gravity.length();
    let up = V::DIM - 1;
    let (lo, hi) = b
        .fluid_positions()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x.get(up)), hi.max(x.get(up)))
        });
    let floor = b.tank().map_or(lo, |t| t.min.get(up));
    let depth = hi - floor;
    if g > 0.0 && depth > 0.0 {
        g * depth
    } else {
        (props.max_sound_speed / 10.0).powi(2)
    }
}

/// The boundary particles of [`MonaghanKajtar`] and what their force needs.
#[derive(Resource, Clone, Debug)]
pub struct RepulsiveWall<V: Vector> {
    /// Boundary particle positions (fixed).
    pub points: Vec<V>,
    /// A cell grid over `points`, built once.
    pub grid: NeighbourGrid<V>,
    /// `K / beta`.
    pub k_over_beta: f64,
    /// `1 / h` of the profile (twice the inverse support radius).
    pub inv_h: f64,
    /// Mass of a boundary particle.
    pub mass: f64,
    /// `alpha c0` of the scene's artificial viscosity (0 without it).
    pub alpha_c0: f64,
    /// The wall solid of each boundary particle (`None`: the tank's), for wall loads.
    pub solid: Vec<Option<u16>>,
}

/// The profile `Phi(q)` of Monaghan & Kajtar 2009, section 4.
///
/// ```
/// use sph_models::boundary::monaghan_kajtar::profile;
/// assert!((profile(0.0) - 1.77).abs() < 1e-12);
/// assert_eq!(profile(2.0), 0.0);
/// ```
pub fn profile(q: f64) -> f64 {
    if q >= 2.0 {
        return 0.0;
    }
    let t = 2.0 - q;
    let t2 = t * t;
    1.77 / 32.0 * (1.0 + 2.5 * q + 2.0 * q * q) * t2 * t2 * t
}

/// What boundary particle `k` gives fluid particle `a` (velocity `v_a`, density `rho_a`),
/// `r_ak = x_a - x_k`: the repulsion `r_ak Phi(|r_ak| / h) / |r_ak|^2` (before the factor
/// `(K / beta) 2 m_k / (m_a + m_k)`) and the artificial viscosity `-m_k Pi_ak grad W_ak`.
#[inline(always)]
fn push<V: Vector, K: KernelShape>(
    w: &RepulsiveWall<V>,
    kernel: &Kernel<K>,
    (v_a, rho_a): (V, f64),
    r_ak: V,
    r2: f64,
) -> (V, V) {
    if r2 <= 0.0 {
        return (V::ZERO, V::ZERO);
    }
    let h = kernel.h();
    let eta2 = 0.01 * h * h;
    let r = r2.sqrt();
    let repulsion = r_ak * (profile(r * w.inv_h) / r2);
    let vr = v_a.dot(r_ak);
    let mut viscous = V::ZERO;
    if vr < 0.0 && w.alpha_c0 > 0.0 {
        let pi = -w.alpha_c0 * h * vr / ((r2 + eta2) * rho_a);
        viscous -= kernel.grad_w(r_ak, r) * (w.mass * pi);
    }
    (repulsion, viscous)
}

/// `(K / beta) 2 m_k / (m_a + m_k)` for a fluid particle of mass `m_a`.
#[inline(always)]
fn scale<V: Vector>(w: &RepulsiveWall<V>, m_a: f64) -> f64 {
    w.k_over_beta * 2.0 * w.mass / (m_a + w.mass)
}

/// Adds the repulsion of the boundary particles, and their artificial viscosity, to every
/// fluid particle; in an evaluation that a wall-load gauge measures, adds the opposite of
/// what each boundary particle gives the fluid to the gauges it counts to
/// ([`sph_core::loads`]).
pub fn repulsive_wall_force<V: Vector, K: KernelShape>(
    mut parts: ResMut<Particles<V>>,
    wall: Res<RepulsiveWall<V>>,
    kernel: Res<Kernel<K>>,
    loads: Option<ResMut<WallLoads<V>>>,
    (grid, clock, landing, stages): (
        Res<NeighbourGrid<V>>,
        Res<SimClock>,
        Res<Landing>,
        Res<StageCount>,
    ),
) {
    let p = &mut *parts;
    let (pos, vel, mass, rho) = (&p.pos, &p.vel, &p.mass, &p.rho);
    let w = &*wall;
    p.acc
        .par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(a, acc)| {
            let (mut repulsion, mut viscous) = (V::ZERO, V::ZERO);
            w.grid
                .for_each_near(&w.points, usize::MAX, pos[a], |_, r_ak, r2| {
                    let (rep, visc) = push(w, &kernel, (vel[a], rho[a]), r_ak, r2);
                    repulsion += rep;
                    viscous += visc;
                });
            *acc += repulsion * scale(w, mass[a]) + viscous;
        });
    let Some(mut loads) = loads else {
        return;
    };
    let end = sampled_end(&clock, &landing, stages.0);
    let due: Vec<usize> = (0..loads.len())
        .filter(|&g| loads.measuring(g, end.as_ref()))
        .collect();
    let Some(end) = end.filter(|_| !due.is_empty()) else {
        return;
    };
    let n_fluid = p.n_fluid;
    let forces: Vec<V> = w
        .points
        .par_iter()
        .with_min_len(256)
        .map(|&x_k| {
            let mut f = V::ZERO;
            grid.for_each_near(pos, usize::MAX, x_k, |a, r_ka, r2| {
                if a < n_fluid {
                    let (rep, visc) = push(w, &kernel, (vel[a], rho[a]), -r_ka, r2);
                    f -= (rep * scale(w, mass[a]) + visc) * mass[a];
                }
            });
            f
        })
        .collect();
    for g in due {
        for ((x, f), solid) in w.points.iter().zip(&forces).zip(&w.solid) {
            let share = loads.share_of(g, *solid, *x);
            if share != Share::None {
                loads.add(g, end.time, *x, share.of(*f));
            }
        }
    }
}

/// Points every `spacing` on the faces of the box `min..max` (a face is skipped where
/// `skip(axis, side)`; a periodic axis has no faces and its far end is left out).
fn box_surface<V: Vector>(
    min: V,
    max: V,
    spacing: f64,
    periodic: [bool; 3],
    skip: impl Fn(usize, bool) -> bool,
) -> Vec<V> {
    let d = V::DIM;
    let steps: Vec<usize> = (0..d)
        .map(|a| ((max.get(a) - min.get(a)) / spacing).round().max(1.0) as usize)
        .collect();
    let mut out = Vec::new();
    for axis in (0..d).filter(|a| !periodic[*a]) {
        for side in [false, true] {
            if skip(axis, side) {
                continue;
            }
            // Odometer over the face's other axes.
            let mut idx = [0usize; 3];
            loop {
                let mut x = V::ZERO;
                for b in 0..d {
                    let v = if b == axis {
                        if side { max.get(b) } else { min.get(b) }
                    } else {
                        min.get(b) + (max.get(b) - min.get(b)) * idx[b] as f64 / steps[b] as f64
                    };
                    x.set(b, v);
                }
                out.push(x);
                let mut b = 0;
                loop {
                    if b == d {
                        break;
                    }
                    if b != axis {
                        idx[b] += 1;
                        let last = if periodic[b] { steps[b] - 1 } else { steps[b] };
                        if idx[b] <= last {
                            break;
                        }
                        idx[b] = 0;
                    }
                    b += 1;
                }
                if b == d {
                    break;
                }
            }
        }
    }
    out
}

/// The boundary particles of the tank: its faces moved `offset` outwards, without the top of
/// an open tank and without faces across a periodic axis.
pub fn tank_surface<V: Vector>(tank: &Tank<V>, spacing: f64, offset: f64) -> Vec<V> {
    let up = V::DIM - 1;
    let mut pad = V::ZERO;
    for a in (0..V::DIM).filter(|a| !tank.periodic[*a]) {
        pad.set(a, offset);
    }
    box_surface(
        tank.min - pad,
        tank.max + pad,
        spacing,
        tank.periodic,
        |axis, side| tank.open_top && axis == up && side,
    )
}

/// The boundary particles of a wall solid, `offset` inside its surface: the faces of a box,
/// the plane of a half-space within the tank (a staircase within `spacing / 2` of a slanted
/// plane), or the given points as they are; `None` for a half-space without a tank.
pub fn shape_surface<V: Vector>(
    shape: &WallShape<V>,
    tank: Option<&Tank<V>>,
    spacing: f64,
    offset: f64,
) -> Option<Vec<V>> {
    Some(match shape {
        WallShape::Box { min, max } => {
            let mut pad = V::ZERO;
            for a in 0..V::DIM {
                pad.set(a, offset);
            }
            box_surface(*min + pad, *max - pad, spacing, [false; 3], |_, _| false)
        }
        WallShape::HalfSpace { point, normal } => {
            let tank = tank?;
            let point = *point - *normal * offset;
            let d = V::DIM;
            let n: Vec<usize> = (0..d)
                .map(|a| ((tank.max.get(a) - tank.min.get(a)) / spacing).round() as usize)
                .collect();
            let mut out = Vec::new();
            let mut idx = [0usize; 3];
            loop {
                let mut x = V::ZERO;
                for (a, i) in idx.iter().enumerate().take(d) {
                    x.set(a, tank.min.get(a) + *i as f64 * spacing);
                }
                let depth = (x - point).dot(*normal);
                if (-0.5 * spacing..0.5 * spacing).contains(&depth) {
                    out.push(x);
                }
                let mut a = 0;
                while a < d {
                    idx[a] += 1;
                    if idx[a] <= n[a] {
                        break;
                    }
                    idx[a] = 0;
                    a += 1;
                }
                if a == d {
                    return Some(out);
                }
            }
        }
        WallShape::Points { points, .. } => points.clone(),
    })
}

/// One point per `spacing / 4` cell (edges shared by two faces appear once).
fn deduplicate<V: Vector, T>(mut points: Vec<(V, T)>, spacing: f64) -> Vec<(V, T)> {
    let mut seen = HashSet::new();
    let cell = spacing / 4.0;
    points.retain(|(x, _)| {
        let key: Vec<i64> = (0..V::DIM)
            .map(|a| (x.get(a) / cell).round() as i64)
            .collect();
        seen.insert(key)
    });
    points
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DVec2, DVec3};

    /// The points of a surface sampled every 0.1 m, without their duplicates.
    fn untagged<V: Vector>(points: Vec<V>) -> Vec<V> {
        let tagged = points.into_iter().map(|x| (x, ())).collect();
        deduplicate(tagged, 0.1)
            .into_iter()
            .map(|(x, _)| x)
            .collect()
    }

    #[test]
    fn the_tank_surface_is_sampled_every_spacing() {
        let tank = Tank {
            min: DVec2::ZERO,
            max: DVec2::new(1.0, 0.5),
            open_top: true,
            periodic: [false; 3],
        };
        let pts = untagged(tank_surface(&tank, 0.1, 0.0));
        // Floor 11 points, two sides of 6 sharing the corners.
        assert_eq!(pts.len(), 11 + 2 * 5);
        assert!(pts.iter().all(|p| p.y < 0.5 + 1e-12));
        let closed = Tank {
            open_top: false,
            ..tank
        };
        assert_eq!(
            untagged(tank_surface(&closed, 0.1, 0.0)).len(),
            2 * 11 + 2 * 4
        );
        // Moved half a spacing out: a floor of 12 points, sides of 6 above it.
        let out = untagged(tank_surface(&tank, 0.1, 0.05));
        assert_eq!(out.len(), 12 + 2 * 6);
        assert!(out.iter().all(|p| p.y >= -0.05 - 1e-12
            && (p.x <= -0.05 + 1e-12 || p.x >= 1.05 - 1e-12 || p.y <= -0.05 + 1e-12)));
        let periodic = Tank {
            periodic: [true, false, false],
            ..tank
        };
        let pts = tank_surface(&periodic, 0.1, 0.05);
        assert_eq!(pts.len(), 10);
        assert!(pts.iter().all(|p| p.y == -0.05 && p.x < 1.0 - 1e-12));
        let cube = Tank {
            min: DVec3::ZERO,
            max: DVec3::ONE,
            open_top: false,
            periodic: [false; 3],
        };
        // The surface of an 11 x 11 x 11 lattice cube.
        assert_eq!(
            untagged(tank_surface(&cube, 0.1, 0.0)).len(),
            11 * 11 * 11 - 9 * 9 * 9
        );
    }

    #[test]
    fn a_half_space_becomes_its_plane() {
        let tank = Tank {
            min: DVec2::ZERO,
            max: DVec2::new(1.0, 1.0),
            open_top: true,
            periodic: [false; 3],
        };
        let floor = WallShape::HalfSpace {
            point: DVec2::new(0.0, 0.3),
            normal: DVec2::new(0.0, 1.0),
        };
        let pts = shape_surface(&floor, Some(&tank), 0.1, 0.0).unwrap();
        assert_eq!(pts.len(), 11);
        assert!(pts.iter().all(|p| (p.y - 0.3).abs() < 1e-9));
        // Moved half a spacing into the solid: the plane y = 0.2.
        let pts = shape_surface(&floor, Some(&tank), 0.1, 0.1).unwrap();
        assert!(pts.len() == 11 && pts.iter().all(|p| (p.y - 0.2).abs() < 1e-9));
        assert!(shape_surface(&floor, None, 0.1, 0.0).is_none());
    }

    #[test]
    fn the_force_pushes_away_and_vanishes_at_the_support() {
        assert!(profile(1.999) > 0.0 && profile(1.999) < 1e-10);
        for q in [0.1, 0.5, 1.0, 1.5] {
            assert!(profile(q) > profile(q + 0.1), "Phi decreases at q = {q}");
        }
    }
}
