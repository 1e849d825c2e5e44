//! Building a [`Simulation`] from a validated scene: derived quantities are computed here,
//! once (spacing, smoothing length, mass, sound speed, the hydrostatic initial state), then
//! every model the scene names adds its systems.

use crate::error::SceneError;
use crate::schema::*;
use crate::validate::validate;
use glam::{DVec2, DVec3};
use sph_core::builder::{RunDirectory, WallShape};
use sph_core::prelude::*;
use std::path::PathBuf;

/// A simulation of either dimension.
pub enum AnySimulation {
    /// A 2D simulation.
    Two(Simulation<DVec2>),
    /// A 3D simulation.
    Three(Simulation<DVec3>),
}

/// Calls `$body` with `$sim` bound to the simulation inside an [`AnySimulation`], whatever
/// its dimension.
///
/// ```no_run
/// # fn f(sim: &mut sph_scene::AnySimulation) {
/// let t = sph_scene::with_sim!(sim, s => s.time());
/// # }
/// ```
#[macro_export]
macro_rules! with_sim {
    ($any:expr, $sim:ident => $body:expr) => {
        match $any {
            $crate::AnySimulation::Two($sim) => $body,
            $crate::AnySimulation::Three($sim) => $body,
        }
    };
}

/// Options of a build that are not part of the scene.
#[derive(Clone, Debug, Default)]
pub struct BuildOptions {
    /// Folder the outputs write into; outputs that write files need it.
    pub run_dir: Option<PathBuf>,
}

/// Quantities derived from a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Derived {
    /// Smoothing length (m).
    pub h: f64,
    /// Speed of sound (m/s).
    pub sound_speed: f64,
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
    for block in &scene.blocks {
        let (min, max) = block.bounds(dim, scene.base())?;
        top = top.max(max[up]);
        bottom = bottom.min(min[up]);
        count += block.seeds(dx, dim, scene.base())?.len();
    }
    let depth = if top > bottom { top - bottom } else { 0.0 };
    let g = scene
        .gravity
        .as_deref()
        .map(|g| g.iter().map(|x| x * x).sum::<f64>().sqrt())
        .unwrap_or(0.0);
    let sound_speed = match scene.fluid.sound_speed {
        SoundSpeed::Fixed(c) => c,
        SoundSpeed::SqrtGH(k) => k * (g * depth).sqrt(),
    };
    Ok(Derived {
        h: scene.resolution.h_factor * dx,
        sound_speed,
        depth,
        fluid_particles: count,
    })
}

fn wall_shapes<V: Vector>(scene: &Scene) -> Result<Vec<WallShape<V>>, SceneError> {
    let dim = scene.dimension as usize;
    scene
        .walls
        .iter()
        .map(|w| {
            Ok(match w {
                WallSolid::Box { min, max } => WallShape::Box {
                    min: V::from_slice(min),
                    max: V::from_slice(max),
                },
                WallSolid::Plane { point, normal } => {
                    let n = V::from_slice(normal);
                    WallShape::HalfSpace {
                        point: V::from_slice(point),
                        normal: n * (1.0 / n.length()),
                    }
                }
                WallSolid::Particles { file } => {
                    let path = scene.base().join(file);
                    let pts = crate::geometry::read_particle_file(&path, dim)?;
                    WallShape::Points(pts.iter().map(|p| V::from_slice(p)).collect())
                }
            })
        })
        .collect()
}

/// Validates and builds `scene`.
pub fn build(scene: &Scene, opts: &BuildOptions) -> Result<AnySimulation, SceneError> {
    validate(scene)?;
    if scene.dimension == 2 {
        Ok(AnySimulation::Two(build_dim::<DVec2>(scene, opts)?))
    } else {
        Ok(AnySimulation::Three(build_dim::<DVec3>(scene, opts)?))
    }
}

/// Builds `scene` in dimension `V` (the scene must already be valid).
pub fn build_dim<V: Vector>(
    scene: &Scene,
    opts: &BuildOptions,
) -> Result<Simulation<V>, SceneError> {
    let dim = V::DIM;
    let dx = scene.resolution.dx;
    let derived = derive(scene)?;
    if derived.sound_speed <= 0.0 || !derived.sound_speed.is_finite() {
        return Err(SceneError::invalid(
            "fluid.sound_speed",
            format!(
                "{:?} (c0 = {})",
                scene.fluid.sound_speed, derived.sound_speed
            ),
            "a speed of sound > 0: SqrtGH needs fluid blocks with depth and gravity",
        ));
    }
    let gravity = scene
        .gravity
        .as_deref()
        .map(V::from_slice)
        .unwrap_or(V::ZERO);
    let tank = Tank {
        min: V::from_slice(&scene.tank.min),
        max: V::from_slice(&scene.tank.max),
        open_top: scene.tank.open_top,
    };
    let support = scene.kernel.support() * derived.h;
    let margin = 10.0 * dx + 2.0 * support;
    let mut pad = V::ZERO;
    for a in 0..dim {
        pad.set(a, margin);
    }
    let mut top = tank.max + pad;
    if tank.open_top {
        top.set(
            dim - 1,
            top.get(dim - 1) + (tank.max.get(dim - 1) - tank.min.get(dim - 1)),
        );
    }
    let config = SimConfig {
        dx,
        h: derived.h,
        kernel: scene.kernel,
        rest_density: scene.fluid.density,
        sound_speed: derived.sound_speed,
        gravity,
        time_step: scene.time_step,
        domain: Some((tank.min - pad, top)),
        tank: Some(tank),
        walls: wall_shapes::<V>(scene)?,
        output_interval: scene.output.interval,
    };
    let mut b = SimBuilder::<V>::new(config);
    if let Some(dir) = &opts.run_dir {
        b.insert_resource(RunDirectory(dir.clone()));
    }
    let mut boxes = Vec::with_capacity(scene.blocks.len());
    for block in &scene.blocks {
        let seeds = block.seeds(dx, dim, scene.base())?;
        b.add_fluid(seeds.into_iter().map(|(x, v)| ParticleInit {
            pos: V::from_slice(&x),
            vel: V::from_slice(&v),
        }));
        boxes.push(block.bounds(dim, scene.base())?);
    }
    // Hydrostatic start when gravity points down the last axis: each particle is under the
    // highest block that covers it horizontally (within 4h, so walls beside a block count).
    let up = dim - 1;
    let down = (0..dim).all(|a| {
        if a == up {
            gravity.get(a) < 0.0
        } else {
            gravity.get(a) == 0.0
        }
    });
    if down {
        let reach = 4.0 * derived.h;
        b.set_hydrostatic_surface(move |x: V| {
            boxes
                .iter()
                .filter(|(min, max)| {
                    (0..up).all(|a| x.get(a) >= min[a] - reach && x.get(a) <= max[a] + reach)
                })
                .map(|(_, max)| max[up])
                .reduce(f64::max)
        });
    }
    let mut entries: Vec<&ModelEntry> = vec![&scene.equation_of_state.0, &scene.density.0];
    let pressure = ModelEntry::new(PressureGradient);
    entries.push(&pressure);
    entries.extend(scene.viscosity.iter().map(|v| &v.0));
    entries.extend(scene.forces.iter().map(|f| &f.0));
    entries.extend(scene.boundaries.iter().map(|b| &b.0));
    entries.push(&scene.integrator.0);
    entries.extend(scene.probes.iter().map(|p| &p.0));
    entries.extend(scene.outputs.iter().map(|o| &o.0));
    for entry in entries {
        entry.build(&mut b)?;
    }
    Ok(b.finish())
}
