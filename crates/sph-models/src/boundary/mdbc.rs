//! Modified dynamic boundary conditions, mDBC (English, Dominguez, Vacondio, Crespo, Stansby,
//! Lind, Chiapponi & Gomez-Gesteira 2022, Comp. Part. Mech. 9, 1): the layers of wall
//! particles of dynamic boundary particles, whose density is not integrated but, at every
//! evaluation, extrapolated from a ghost node `x_g` mirrored through the wall surface into
//! the fluid, with the first-order consistent (gradient-corrected Shepard) interpolation of
//! Liu & Liu 2006 (eq. 10-12 of the paper):
//!
//! ```text
//! | sum_f V_f W_gf        sum_f V_f x_fg^T W_gf      | | rho_g      |   | sum_f m_f W_gf      |
//! | sum_f V_f grad W_gf   sum_f V_f grad W_gf x_fg^T | | grad rho_g | = | sum_f m_f grad W_gf |
//! ```
//!
//! `x_fg = x_f - x_g`, over the fluid particles `f` within the kernel support of `x_g`, then
//! `rho_w = rho_g + grad rho_g . (x_w - x_g)` and `p_w` from the equation of state. Where
//! the determinant is below 1e-3 (too few fluid neighbours for a gradient), the Shepard sum
//! `rho_g = sum_f m_f W_gf / sum_f V_f W_gf` alone; with no fluid within the support the
//! rest density. As DualSPHysics' walls, a wall particle's density is kept at or above `rho0`
//! so that walls do not pull the fluid.
//!
//! The ghost node is the wall particle mirrored through the nearest point of the wall
//! surface: the tank's faces (through the edge or corner in an edge or corner of the tank),
//! the nearest face of a `Box` solid (through the edge or corner where two or three faces
//! are equally near), the plane of a `Plane` solid. The surface lies half a spacing beyond
//! the first layer, as it does for every wall method here. The velocity the walls show the
//! force pass is `2 v_wall - v_g` (no-slip: the ghost node's velocity reflected through the
//! wall's) or `v_g - 2 ((v_g - v_wall) . n) n` (free slip: only its normal part reflected,
//! `n` the unit vector from the wall particle to its ghost node), `v_g` the Shepard mean of
//! the fluid's velocity at the ghost node; it lives in the `ghost_velocity` field (the
//! density pass sees the walls' own velocities). A `Box` or `Plane` solid may move (its
//! motion is a translation, so its ghost nodes move with it: `x_g = mirror(x_w - d) + d`, `d`
//! the solid's displacement in the step under way, `mirror` through the solid's surface at
//! `t = 0`).
//!
//! A `Particles` solid has no surface to mirror through: its file gives each point's vector
//! to its ghost node, `x_g = x_w + n_w` (the `nx`, `ny` (, `nz`) of the points, DualSPHysics'
//! convention for mDBC's boundary normals: twice the distance to the surface, along the normal
//! into the fluid; a zero vector puts the ghost node on the particle itself). It may move too
//! (the vector moves with it).

use crate::boundary::dynamic_particles::add_wall_particles;
use crate::boundary::generalized_wall::{GhostVelocity, Slip, show_ghost_velocities};
use crate::eos::{TaitEos, TaitTable};
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sph_core::builder::{SimBuilder, Tank, WallShape, WallSolids};
use sph_core::clock::SimClock;
use sph_core::field::{Column, Field, FieldDecl};
use sph_core::kernel::{Kernel, KernelShape};
use sph_core::model::{BuildError, Model, ParamError, Slot};
use sph_core::motion::WallMotions;
use sph_core::neighbours::NeighbourGrid;
use sph_core::particles::Particles;
use sph_core::schedule::SphSet;
use sph_core::vector::Vector;

/// Modified dynamic boundary particles (English et al. 2022) around the tank and wall solids.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mdbc {
    /// Number of particle layers in each wall.
    #[serde(default = "default_layers")]
    pub layers: u32,
    /// The tangential condition (default no-slip).
    #[serde(default)]
    pub slip: Slip,
}

fn default_layers() -> u32 {
    3
}

impl Default for Mdbc {
    fn default() -> Self {
        Mdbc {
            layers: default_layers(),
            slip: Slip::NoSlip,
        }
    }
}

/// The determinant below which the ghost node's interpolation falls back to the Shepard sum
/// (DualSPHysics' default).
pub const DETERMINANT_LIMIT: f64 = 1e-3;

/// What [`mdbc_wall_state`] needs besides the arrays.
#[derive(Resource, Clone, Debug)]
pub struct MdbcWalls<V: Vector> {
    /// The reference material's equation of state (walls are made of it).
    pub eos: TaitEos,
    /// The tangential condition.
    pub slip: Slip,
    /// The [`GhostVelocity`] column.
    pub ghost: Column<V>,
    /// The tank the walls surround.
    pub tank: Option<Tank<V>>,
    /// The wall solids, where they were built.
    pub shapes: Vec<WallShape<V>>,
    /// The motion of each wall solid, if it moves.
    pub motions: Vec<Option<u16>>,
    /// Density and ghost velocity of each wall particle, before they are written.
    states: Vec<(f64, V)>,
    /// The least wall id, and the vector to its ghost node of each wall particle of a
    /// `Particles` solid by its id less that (found at the first evaluation, see
    /// [`point_ghosts`]).
    point_ghosts: (u32, Vec<V>),
    /// The particle spacing.
    dx: f64,
}

impl Model for Mdbc {
    const NAME: &'static str = "Mdbc";
    const SLOT: Slot = Slot::Boundary;
    const FIELDS: &'static [&'static str] = &[<GhostVelocity as Field>::NAME];
    fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_range("layers", self.layers as f64, 1.0, 10.0)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        let unsupported = |reason: &str| BuildError::Unsupported {
            model: Self::NAME.into(),
            reason: reason.into(),
        };
        let eos = b
            .world_mut()
            .get_resource::<TaitTable>()
            .map(|t| t.0[0])
            .ok_or_else(|| BuildError::Requires {
                model: Self::NAME.into(),
                needs: "the Tait equation of state".into(),
            })?;
        let shapes = b.config().walls.clone();
        let motions = (0..shapes.len()).map(|i| b.wall_motion(i)).collect();
        if let Some(i) = shapes
            .iter()
            .position(|s| matches!(s, WallShape::Points { ghosts: None, .. }))
        {
            return Err(unsupported(&format!(
                "the `Particles` wall `{}` has no surface to mirror the ghost nodes through and its file gives no vectors to them: mDBC needs the `nx`, `ny` (, `nz`) of each point (vertex properties of a PLY file, or columns of a CSV file whose header names them), the vector from the point to its mirror image through the wall's surface (DualSPHysics' boundary normals)",
                b.wall_name(i)
                    .map_or_else(|| format!("walls.{i}"), str::to_string)
            )));
        }
        let tank = b.tank();
        add_wall_particles(b, self.layers as usize, Self::NAME)?;
        let ghost =
            b.declare_field::<GhostVelocity>(FieldDecl::new(Self::NAME, V::ZERO).internal());
        b.insert_resource(MdbcWalls::<V> {
            eos,
            slip: self.slip,
            ghost,
            tank,
            shapes,
            motions,
            states: Vec::new(),
            point_ghosts: (0, Vec::new()),
            dx: b.config().dx,
        });
        b.declare_access(
            Self::NAME,
            SphSet::Boundaries,
            &["position", "velocity", "mass", "density"],
            &[<GhostVelocity as Field>::NAME, "density", "pressure"],
        );
        sph_core::with_kernel!(b.kernel(), K => b.add_systems(SphSet::Boundaries, mdbc_wall_state::<V, K>));
        b.add_systems(
            SphSet::Constraints,
            crate::boundary::generalized_wall::show_own_velocity::<V>,
        );
        Ok(())
    }
}

/// `x` mirrored through the nearest point of the surface of the tank (`solid` `None`) or of
/// wall solid `solid`: the ghost node of a wall particle at `x`.
pub fn ghost_node<V: Vector>(
    x: V,
    solid: Option<u16>,
    tank: Option<&Tank<V>>,
    shapes: &[WallShape<V>],
) -> V {
    match solid.and_then(|s| shapes.get(s as usize)) {
        None => {
            let Some(tank) = tank else { return x };
            // The nearest point of the tank's interior.
            let mut c = x;
            for a in (0..V::DIM).filter(|a| !tank.periodic[*a]) {
                c.set(a, x.get(a).clamp(tank.min.get(a), tank.max.get(a)));
            }
            c * 2.0 - x
        }
        Some(WallShape::Box { min, max }) => {
            // The faces nearest, within a hundredth of a spacing of each other.
            let d: Vec<(f64, usize, f64)> = (0..V::DIM)
                .flat_map(|a| {
                    [
                        (x.get(a) - min.get(a), a, min.get(a)),
                        (max.get(a) - x.get(a), a, max.get(a)),
                    ]
                })
                .collect();
            let nearest = d.iter().map(|e| e.0).fold(f64::INFINITY, f64::min);
            let tol = 1e-6 * (max.get(0) - min.get(0)).abs().max(1e-12);
            let mut g = x;
            for &(dist, a, plane) in &d {
                if dist <= nearest + tol {
                    g.set(a, 2.0 * plane - x.get(a));
                }
            }
            g
        }
        Some(WallShape::HalfSpace { point, normal }) => {
            let d = (x - *point).dot(*normal);
            x - *normal * (2.0 * d)
        }
        Some(WallShape::Points { .. }) => x,
    }
}

/// The least wall id, and the vector to its ghost node of each wall particle of a
/// `Particles` solid with ghost vectors by `id - first_id` (zero for the others): each
/// particle is matched to the nearest point of its solid where it was built (`x - d`),
/// among the points within `dx` of it (found on a [`NeighbourGrid`] of the solid's points).
fn point_ghosts<V: Vector>(
    p: &Particles<V>,
    solids: &WallSolids,
    shapes: &[WallShape<V>],
    (shift, dx): (&[V], f64),
) -> (u32, Vec<V>) {
    let nf = p.n_fluid;
    let first = p.id[nf..].iter().copied().min().unwrap_or(0);
    let mut out = vec![V::ZERO; p.len() - nf];
    // A grid over the points of each `Particles` solid that gives its ghost vectors.
    let grids: Vec<Option<NeighbourGrid<V>>> = shapes
        .iter()
        .map(|shape| match shape {
            WallShape::Points {
                points,
                ghosts: Some(_),
            } => {
                let mut grid = NeighbourGrid::new(dx, None);
                grid.build(points);
                Some(grid)
            }
            _ => None,
        })
        .collect();
    for w in nf..p.len() {
        let Some(s) = solids.solid_of(p.id[w]).map(usize::from) else {
            continue;
        };
        let (
            Some(WallShape::Points {
                points,
                ghosts: Some(ghosts),
            }),
            Some(Some(grid)),
        ) = (shapes.get(s), grids.get(s))
        else {
            continue;
        };
        // The nearest point (the first in the grid's order among equally near ones).
        let mut nearest: Option<(f64, usize)> = None;
        grid.for_each_near(points, usize::MAX, p.pos[w] - shift[s], |i, _, r2| {
            if nearest.is_none_or(|(best, _)| r2 < best) {
                nearest = Some((r2, i));
            }
        });
        if let Some((_, i)) = nearest {
            out[(p.id[w] - first) as usize] = ghosts[i];
        }
    }
    (first, out)
}

/// Solves `m y = r` for a system of up to 4 unknowns by Gaussian elimination with partial
/// pivoting; returns `y` and the determinant of `m` (`None` for `y` when it is singular).
pub fn solve<const N: usize>(mut m: [[f64; N]; N], mut r: [f64; N]) -> (Option<[f64; N]>, f64) {
    let mut det = 1.0;
    for col in 0..N {
        let pivot = (col..N)
            .max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))
            .unwrap_or(col);
        if m[pivot][col] == 0.0 {
            return (None, 0.0);
        }
        if pivot != col {
            m.swap(pivot, col);
            r.swap(pivot, col);
            det = -det;
        }
        det *= m[col][col];
        let (pivot_row, pivot_r) = (m[col], r[col]);
        for (row, r_row) in m.iter_mut().zip(r.iter_mut()).skip(col + 1) {
            let f = row[col] / pivot_row[col];
            for (x, p) in row.iter_mut().zip(pivot_row).skip(col) {
                *x -= f * p;
            }
            *r_row -= f * pivot_r;
        }
    }
    let mut y = [0.0; N];
    for row in (0..N).rev() {
        let s: f64 = (row + 1..N).map(|k| m[row][k] * y[k]).sum();
        y[row] = (r[row] - s) / m[row][row];
    }
    (Some(y), det)
}

/// The density at `x_w` extrapolated from the ghost node `x_g` (see the [module](self)),
/// with the Shepard mean of the fluid's velocity there; `None` without fluid near `x_g`.
fn extrapolate<V: Vector, K: KernelShape, const N: usize>(
    p: &Particles<V>,
    grid: &NeighbourGrid<V>,
    kernel: &Kernel<K>,
    (x_w, x_g): (V, V),
) -> Option<(f64, V)> {
    let d = V::DIM;
    let mut m = [[0.0; N]; N];
    let mut r = [0.0; N];
    let mut v = V::ZERO;
    let nf = p.n_fluid;
    grid.for_each_near(&p.pos, usize::MAX, x_g, |f, r_gf, r2| {
        if f >= nf {
            return;
        }
        let dist = r2.sqrt();
        let w = kernel.w(dist);
        // grad_g W(x_g - x_f), and x_f - x_g.
        let gw = kernel.grad_w(r_gf, dist);
        let x_fg = -r_gf;
        let vol = p.mass[f] / p.rho[f];
        m[0][0] += vol * w;
        r[0] += p.mass[f] * w;
        v += p.vel[f] * (vol * w);
        for j in 0..d {
            m[0][1 + j] += vol * x_fg.get(j) * w;
        }
        for i in 0..d {
            m[1 + i][0] += vol * gw.get(i);
            r[1 + i] += p.mass[f] * gw.get(i);
            for j in 0..d {
                m[1 + i][1 + j] += vol * gw.get(i) * x_fg.get(j);
            }
        }
    });
    if m[0][0] <= 0.0 {
        return None;
    }
    let shepard = r[0] / m[0][0];
    let velocity = v * (1.0 / m[0][0]);
    let rho = match solve(m, r) {
        (Some(y), det) if det.abs() >= DETERMINANT_LIMIT => {
            let mut rho = y[0];
            for a in 0..d {
                rho += y[1 + a] * (x_w.get(a) - x_g.get(a));
            }
            rho
        }
        _ => shepard,
    };
    Some((rho, velocity))
}

/// Sets every wall particle's density and pressure from its ghost node, and its ghost
/// velocity; shows the ghost velocities to the pair terms.
pub fn mdbc_wall_state<V: Vector, K: KernelShape>(
    mut parts: ResMut<Particles<V>>,
    grid: Res<NeighbourGrid<V>>,
    kernel: Res<Kernel<K>>,
    solids: Res<WallSolids>,
    mut walls: ResMut<MdbcWalls<V>>,
    (moved, clock): (Option<Res<WallMotions<V>>>, Res<SimClock>),
) {
    let p = &mut *parts;
    let nf = p.n_fluid;
    let MdbcWalls {
        eos,
        slip,
        ghost,
        tank,
        shapes,
        motions,
        states,
        point_ghosts: by_id,
        dx,
    } = &mut *walls;
    let (eos, slip, ghost) = (*eos, *slip, *ghost);
    // Each solid's displacement from where it was built.
    let shift: Vec<V> = motions
        .iter()
        .map(|m| match (m, &moved) {
            (Some(m), Some(moved)) => moved.displacement(*m, &clock),
            _ => V::ZERO,
        })
        .collect();
    let any_points = shapes.iter().any(|s| matches!(s, WallShape::Points { .. }));
    if any_points && by_id.1.is_empty() {
        *by_id = point_ghosts(p, &solids, shapes, (&shift, *dx));
    }
    let (first_id, by_id) = (by_id.0, &by_id.1);
    {
        let p = &*p;
        states.resize(p.len() - nf, (0.0, V::ZERO));
        states
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(i, out)| {
                let w = nf + i;
                let x_w = p.pos[w];
                let solid = solids.solid_of(p.id[w]);
                let d = solid.and_then(|s| shift.get(usize::from(s))).copied();
                let d = d.unwrap_or(V::ZERO);
                let on_points = solid.and_then(|s| shapes.get(usize::from(s)));
                let x_g = if let Some(WallShape::Points { .. }) = on_points {
                    x_w + by_id[(p.id[w] - first_id) as usize]
                } else {
                    ghost_node(x_w - d, solid, tank.as_ref(), shapes) + d
                };
                let found = if V::DIM == 2 {
                    extrapolate::<V, K, 3>(p, &grid, &kernel, (x_w, x_g))
                } else {
                    extrapolate::<V, K, 4>(p, &grid, &kernel, (x_w, x_g))
                };
                *out = match found {
                    Some((rho, v_g)) => {
                        let v = match slip {
                            Slip::NoSlip => p.vel[w] * 2.0 - v_g,
                            Slip::FreeSlip => {
                                // The normal part reflected, the tangential kept.
                                let n = x_g - x_w;
                                let n = n * (1.0 / n.length().max(f64::MIN_POSITIVE));
                                v_g - n * (2.0 * (v_g - p.vel[w]).dot(n))
                            }
                        };
                        (rho.max(eos.rho0), v)
                    }
                    None => (eos.rho0, V::ZERO),
                };
            });
    }
    for (i, (rho, _)) in states.iter().enumerate() {
        p.rho[nf + i] = *rho;
        p.p[nf + i] = eos.pressure(*rho);
    }
    show_ghost_velocities(p, ghost, states.iter().map(|s| s.1));
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn a_wall_particle_is_mirrored_through_the_nearest_point_of_its_wall() {
        let tank = Tank {
            min: DVec2::ZERO,
            max: DVec2::new(1.0, 1.0),
            open_top: true,
            periodic: [false; 3],
        };
        let ghost = |x: DVec2, solid: Option<u16>, shapes: &[WallShape<DVec2>]| {
            ghost_node(x, solid, Some(&tank), shapes)
        };
        // Below the floor, and in the corner (through the corner point).
        assert_eq!(
            ghost(DVec2::new(0.5, -0.05), None, &[]),
            DVec2::new(0.5, 0.05)
        );
        assert_eq!(
            ghost(DVec2::new(-0.01, -0.03), None, &[]),
            DVec2::new(0.01, 0.03)
        );
        let boxed = [WallShape::Box {
            min: DVec2::new(0.4, 0.0),
            max: DVec2::new(0.6, 0.2),
        }];
        // Inside the box near its top face; near its top-left corner on the diagonal.
        let g = ghost(DVec2::new(0.5, 0.19), Some(0), &boxed);
        assert!((g - DVec2::new(0.5, 0.21)).length() < 1e-12, "{g}");
        let g = ghost(DVec2::new(0.41, 0.19), Some(0), &boxed);
        assert!((g - DVec2::new(0.39, 0.21)).length() < 1e-12, "{g}");
        let plane = [WallShape::HalfSpace {
            point: DVec2::new(0.0, 0.1),
            normal: DVec2::new(0.0, 1.0),
        }];
        let g = ghost(DVec2::new(0.3, 0.07), Some(0), &plane);
        assert!((g - DVec2::new(0.3, 0.13)).length() < 1e-12, "{g}");
    }

    #[test]
    fn the_linear_system_is_solved_with_its_determinant() {
        let (y, det) = solve(
            [[2.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 4.0]],
            [3.0, 5.0, 5.0],
        );
        let y = y.unwrap();
        for (a, b) in y.iter().zip([1.0, 1.0, 1.0]) {
            assert!((a - b).abs() < 1e-12);
        }
        assert!((det - 18.0).abs() < 1e-12);
        // A pivot swap changes the sign of the product of pivots back.
        let (y, det) = solve([[0.0, 1.0], [1.0, 0.0]], [2.0, 3.0]);
        assert_eq!(y.unwrap(), [3.0, 2.0]);
        assert_eq!(det, -1.0);
        assert_eq!(solve([[1.0, 2.0], [2.0, 4.0]], [1.0, 1.0]).0, None);
    }
}
