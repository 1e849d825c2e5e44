//! The pressure on a wall face at a gauge point, as a transducer set in the wall reads it.
//!
//! The gauge point is put on the nearest wall face that faces the fluid along `normal` (a
//! face of the tank, of a `Box` solid, the plane of a `Plane` solid or the surface of a
//! `Particles` solid whose file gives each point's vector to its ghost node, within two
//! spacings of `at`), so the reading does not depend on where within a spacing of the face
//! the user put it. The pressure there is the Shepard-normalised kernel sum over the fluid particles on
//! the fluid side of the face, each particle's pressure carried to the face with the
//! hydrostatic gradient (as Adami et al. 2012, eq. 27, carry it into their walls):
//!
//! `p(x_s) = sum_f (p_f + rho_f g . (x_s - x_f)) V_f W(x_s - x_f) / sum_f V_f W(x_s - x_f)`,
//! `V_f = m_f / rho_f`, over `f` with `(x_f - x_s) . n > 0`,
//!
//! and 0 (gauge pressure: air) when no fluid particle is within the kernel support. With a
//! `diameter`, the reading is the mean over the gauge's face (a disc in 3D, a segment in 2D)
//! sampled every quarter spacing, as a transducer averages over its membrane.
//!
//! A gauge on a face of a moving solid (one with a `motion`) moves with it: at a sampling time
//! `t` its points are where they were put plus the solid's displacement `d(t)` (the motions
//! are translations), and the hydrostatic carry uses the effective gravity of the accelerating
//! wall, `g - a_w(t)` in place of `g`, as the generalised walls carry the pressure into an
//! accelerating wall (Adami et al. 2012, eq. 27): in water moving with a shaken wall the
//! reading is then the pressure of that water at the face (without `a_w` it would be off by
//! up to `rho |a_w|` times the kernel's support radius).

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};
use sph_core::builder::{Gravity, SimBuilder, WallShape};
use sph_core::clock::SimClock;
use sph_core::kernel::{Kernel, KernelShape};
use sph_core::model::{BuildError, Model, ParamError, Slot};
use sph_core::motion::WallMotions;
use sph_core::neighbours::NeighbourGrid;
use sph_core::particles::Particles;
use sph_core::probes::{
    Cadence, ProbeLog, add_series, cadence, check_every, check_name, check_point, current_grid,
    point_in_dimension,
};
use sph_core::schedule::SphSet;
use sph_core::vector::Vector;

/// A wall-pressure transducer (`NAME.csv`: `t, p`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallPressure {
    /// File stem of the series.
    pub name: String,
    /// The gauge point, on a wall face (it is moved onto the nearest face within two
    /// spacings).
    pub at: Vec<f64>,
    /// The face's normal, pointing into the fluid.
    pub normal: Vec<f64>,
    /// The transducer's diameter (m); a point gauge without it.
    #[serde(default)]
    pub diameter: Option<f64>,
    /// Interval (s); default: the scene's output interval.
    #[serde(default)]
    pub every: Option<f64>,
}

/// One configured transducer.
#[derive(Debug, Clone)]
struct Transducer<V: Vector> {
    /// The points it averages over, on the face.
    points: Vec<V>,
    normal: V,
    /// The motion of the solid the gauge is set in, if it moves.
    motion: Option<u16>,
    series: usize,
    cadence: Cadence,
}

/// Every wall-pressure transducer and the grid they search.
#[derive(Resource, Debug)]
pub struct WallPressures<V: Vector> {
    transducers: Vec<Transducer<V>>,
    grid: Option<NeighbourGrid<V>>,
}

/// A plane wall face: a point of it, its normal towards the fluid, the box its points lie in
/// (`None`: unbounded), and the wall solid it belongs to (`None`: the tank).
struct Face<V: Vector> {
    point: V,
    normal: V,
    bounds: Option<(V, V)>,
    solid: Option<usize>,
}

/// The faces of the tank and of the wall solids that face the fluid.
fn faces<V: Vector>(b: &SimBuilder<V>) -> Vec<Face<V>> {
    let mut out = Vec::new();
    let unit = |axis: usize, sign: f64| {
        let mut n = V::ZERO;
        n.set(axis, sign);
        n
    };
    if let Some(tank) = b.tank() {
        for axis in (0..V::DIM).filter(|a| !tank.periodic[*a]) {
            let bounds = Some((tank.min, tank.max));
            out.push(Face {
                point: tank.min,
                normal: unit(axis, 1.0),
                bounds,
                solid: None,
            });
            if !(tank.open_top && axis == V::DIM - 1) {
                out.push(Face {
                    point: tank.max,
                    normal: unit(axis, -1.0),
                    bounds,
                    solid: None,
                });
            }
        }
    }
    for (i, shape) in b.config().walls.iter().enumerate() {
        let solid = Some(i);
        match shape {
            WallShape::Box { min, max } => {
                for axis in 0..V::DIM {
                    let bounds = Some((*min, *max));
                    out.push(Face {
                        point: *min,
                        normal: unit(axis, -1.0),
                        bounds,
                        solid,
                    });
                    out.push(Face {
                        point: *max,
                        normal: unit(axis, 1.0),
                        bounds,
                        solid,
                    });
                }
            }
            WallShape::HalfSpace { point, normal } => out.push(Face {
                point: *point,
                normal: *normal,
                bounds: None,
                solid,
            }),
            // A point cloud with its vectors to the ghost nodes (mDBC's): the wall's surface
            // lies half-way to each point's ghost node, normal to its vector, so each point
            // gives a patch of the face a spacing across.
            WallShape::Points {
                points,
                ghosts: Some(ghosts),
            } => {
                let half = V::from_slice(&[0.5 * b.config().dx; 3]);
                for (x, g) in points.iter().zip(ghosts) {
                    let length = g.length();
                    if length > 0.0 {
                        let point = *x + *g * 0.5;
                        out.push(Face {
                            point,
                            normal: *g * (1.0 / length),
                            bounds: Some((point - half, point + half)),
                            solid,
                        });
                    }
                }
            }
            WallShape::Points { ghosts: None, .. } => {}
        }
    }
    out
}

impl WallPressure {
    fn unsupported(&self, reason: String) -> BuildError {
        BuildError::Unsupported {
            model: format!("WallPressure sensor `{}`", self.name),
            reason,
        }
    }

    /// `at` moved onto the nearest face that faces the fluid along `normal`, the face's unit
    /// normal, and the wall solid the face belongs to (`None`: the tank).
    fn on_face<V: Vector>(&self, b: &SimBuilder<V>) -> Result<(V, V, Option<usize>), BuildError> {
        let at = V::from_slice(&self.at);
        let n = V::from_slice(&self.normal);
        let n = n * (1.0 / n.length());
        let reach = 2.0 * b.config().dx;
        let mut best: Option<(f64, V, V, Option<usize>)> = None;
        for face in faces(b) {
            if face.normal.dot(n) < 0.999 {
                continue;
            }
            let d = (at - face.point).dot(face.normal);
            let x = at - face.normal * d;
            let inside = face.bounds.is_none_or(|(lo, hi)| {
                (0..V::DIM).all(|a| x.get(a) >= lo.get(a) - reach && x.get(a) <= hi.get(a) + reach)
            });
            if inside && d.abs() <= reach && best.is_none_or(|(e, ..)| d.abs() < e) {
                best = Some((d.abs(), x, face.normal, face.solid));
            }
        }
        best.map(|(_, x, n, solid)| (x, n, solid)).ok_or_else(|| {
            self.unsupported(format!(
                "no wall face facing the fluid along `normal` {:?} lies within two spacings ({reach} m) of `at` {:?}; faces are those of the tank, of Box walls, of Plane walls and of Particles walls whose file gives each point's vector to its ghost node (`nx`, `ny`, `nz`)",
                self.normal, self.at
            ))
        })
    }
}

/// Points every `step` on the face through `x` normal to `n` within `radius` of `x`.
fn membrane<V: Vector>(x: V, n: V, radius: f64, step: f64) -> Vec<V> {
    // Two unit tangents (one in 2D).
    let helper = if n.get(0).abs() < 0.9 {
        V::from_slice(&[1.0, 0.0, 0.0])
    } else {
        V::from_slice(&[0.0, 1.0, 0.0])
    };
    let t1 = {
        let t = helper - n * helper.dot(n);
        t * (1.0 / t.length())
    };
    let t2 = if V::DIM == 3 {
        let (a, b) = (n.to_array3(), t1.to_array3());
        V::from_slice(&[
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ])
    } else {
        V::ZERO
    };
    let k = (radius / step).floor() as i64;
    let mut out = Vec::new();
    for i in -k..=k {
        let js = if V::DIM == 3 { -k..=k } else { 0..=0 };
        for j in js {
            let (u, v) = (i as f64 * step, j as f64 * step);
            if u * u + v * v <= radius * radius * (1.0 + 1e-12) {
                out.push(x + t1 * u + t2 * v);
            }
        }
    }
    out
}

impl Model for WallPressure {
    const NAME: &'static str = "WallPressure";
    const SLOT: Slot = Slot::Probe;
    fn validate(&self) -> Result<(), ParamError> {
        check_every(self.every)?;
        check_name(&self.name)?;
        check_point("at", &self.at)?;
        check_point("normal", &self.normal)?;
        if self.normal.iter().all(|x| *x == 0.0) {
            return Err(ParamError {
                field: "normal".into(),
                value: format!("{:?}", self.normal),
                expected: "a non-zero vector, pointing from the wall into the fluid".into(),
            });
        }
        match self.diameter {
            Some(d) => ParamError::check_range("diameter", d, 1e-6, 10.0),
            None => Ok(()),
        }
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        point_in_dimension::<V>("WallPressure", &self.name, &self.at)?;
        if self.normal.len() != V::DIM {
            return Err(self.unsupported(format!(
                "`normal` has {} coordinates in a {}D scene",
                self.normal.len(),
                V::DIM
            )));
        }
        let (x, normal, solid) = self.on_face(b)?;
        let points = match self.diameter {
            Some(d) => membrane(x, normal, d / 2.0, b.config().dx / 4.0),
            None => vec![x],
        };
        let series = add_series(b, &self.name, &["t", "p"]);
        let cadence = cadence(b, self.every);
        let transducer = Transducer {
            points,
            normal,
            motion: solid.and_then(|s| b.wall_motion(s)),
            series,
            cadence,
        };
        let world = b.world_mut();
        if let Some(mut all) = world.get_resource_mut::<WallPressures<V>>() {
            all.transducers.push(transducer);
        } else {
            world.insert_resource(WallPressures {
                transducers: vec![transducer],
                grid: None,
            });
            sph_core::with_kernel!(b.kernel(), K => b.add_systems(SphSet::Output, sample_wall_pressure::<V, K>));
        }
        Ok(())
    }
}

/// The pressure on the face through `x` with normal `n` (see the [module](self)).
fn face_pressure<V: Vector, K: KernelShape>(
    parts: &Particles<V>,
    grid: &NeighbourGrid<V>,
    kernel: &Kernel<K>,
    g: V,
    (x, n): (V, V),
) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    grid.for_each_near(&parts.pos, usize::MAX, x, |f, r_xf, r2| {
        // r_xf = x - x_f: the fluid side has (x_f - x) . n > 0.
        if f < parts.n_fluid && r_xf.dot(n) < 0.0 {
            let vw = parts.mass[f] / parts.rho[f] * kernel.w(r2.sqrt());
            num += (parts.p[f] + parts.rho[f] * g.dot(r_xf)) * vw;
            den += vw;
        }
    });
    if den > 0.0 { num / den } else { 0.0 }
}

/// Samples every wall-pressure transducer that is due.
pub fn sample_wall_pressure<V: Vector, K: KernelShape>(
    parts: Res<Particles<V>>,
    shared: Res<NeighbourGrid<V>>,
    kernel: Res<Kernel<K>>,
    gravity: Res<Gravity<V>>,
    (clock, motions): (Res<SimClock>, Option<Res<WallMotions<V>>>),
    mut all: ResMut<WallPressures<V>>,
    mut log: ResMut<ProbeLog>,
) {
    let WallPressures { transducers, grid } = &mut *all;
    let mut built = false;
    for t in transducers.iter() {
        if !t.cadence.due(&clock) {
            continue;
        }
        let grid = current_grid(grid, &mut built, &shared, &parts.pos);
        // Where the solid the gauge is set in has moved it to, and the effective gravity
        // `g - a_w` of its accelerating face.
        let (shift, g) = match (t.motion, &motions) {
            (Some(m), Some(motions)) => {
                let motion = &motions.0[usize::from(m)];
                let a_w = motion.acceleration(clock.time);
                (motion.displacement(clock.time), gravity.0 - a_w)
            }
            _ => (V::ZERO, gravity.0),
        };
        let sum: f64 = t
            .points
            .iter()
            .map(|&x| face_pressure(&parts, grid, &kernel, g, (x + shift, t.normal)))
            .sum();
        let p = sum / t.points.len() as f64;
        log.series[t.series].rows.push(vec![clock.time, p]);
    }
}

#[cfg(test)]
mod tests {
    use super::membrane;
    use glam::{DVec2, DVec3};

    #[test]
    fn a_membrane_is_sampled_within_its_radius_on_its_face() {
        let pts = membrane(DVec2::new(1.0, 0.0), DVec2::new(0.0, 1.0), 0.1, 0.025);
        assert_eq!(pts.len(), 9);
        assert!(
            pts.iter()
                .all(|p| p.y == 0.0 && (p.x - 1.0).abs() <= 0.1 + 1e-12)
        );
        let pts = membrane(DVec3::ZERO, DVec3::new(1.0, 0.0, 0.0), 0.1, 0.025);
        assert!(
            pts.iter()
                .all(|p| p.x.abs() < 1e-15 && p.length() <= 0.1 + 1e-12)
        );
        // The lattice points of a disc of radius 4 steps: 49 of the 81 in its square.
        assert_eq!(pts.len(), 49);
    }
}
