//! Building a [`Simulation`] from a validated scene: derived quantities are computed here,
//! once (spacing, smoothing length, mass, sound speed, the hydrostatic initial state), then
//! every model the scene names adds its systems.

use crate::derive::derive;
use crate::error::SceneError;
use crate::schema::*;
use crate::validate::validate;
use glam::{DVec2, DVec3};
use sph_core::builder::{RunDirectory, WallShape};
use sph_models::prelude::*;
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
    /// The models the scene was read with: when a model reads a field that nothing in the
    /// scene provides, the error names the registered models that declare it.
    pub registry: Option<Registry>,
}

fn wall_shapes<V: Vector>(scene: &Scene) -> Result<Vec<WallShape<V>>, SceneError> {
    let dim = scene.dimension as usize;
    scene
        .walls
        .iter()
        .map(|w| {
            Ok(match w {
                WallSolid::Box { min, max, .. } => WallShape::Box {
                    min: V::from_slice(min),
                    max: V::from_slice(max),
                },
                WallSolid::Plane { point, normal, .. } => {
                    let n = V::from_slice(normal);
                    WallShape::HalfSpace {
                        point: V::from_slice(point),
                        normal: n * (1.0 / n.length()),
                    }
                }
                WallSolid::Particles { file, .. } => {
                    let path = scene.base().join(file);
                    let (pts, normals) = crate::geometry::read_points_with_normals(&path, dim)?;
                    let vectors = |v: &[Vec<f64>]| v.iter().map(|p| V::from_slice(p)).collect();
                    WallShape::Points {
                        points: vectors(&pts),
                        ghosts: normals.as_deref().map(vectors),
                    }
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
    let mut materials = Vec::with_capacity(scene.materials.len());
    for (i, (m, &c0)) in scene
        .materials
        .iter()
        .zip(&derived.sound_speeds)
        .enumerate()
    {
        if c0 <= 0.0 || !c0.is_finite() {
            return Err(SceneError::invalid(
                format!("materials[{i}].sound_speed"),
                format!("{:?} (c0 = {c0})", m.sound_speed),
                "a speed of sound > 0: SqrtGH needs fluid blocks with depth and gravity",
            ));
        }
        materials.push(Material {
            name: m.name.clone(),
            rest_density: m.density,
            sound_speed: c0,
            viscosity: m.viscosity,
        });
    }
    let gravity = scene
        .gravity
        .as_deref()
        .map(V::from_slice)
        .unwrap_or(V::ZERO);
    let mut periodic = [false; 3];
    for axis in &scene.tank.periodic {
        periodic[axis.index()] = true;
    }
    let tank = Tank {
        min: V::from_slice(&scene.tank.min),
        max: V::from_slice(&scene.tank.max),
        open_top: scene.tank.open_top,
        periodic,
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
        materials,
        gravity,
        time_step: scene.time_step,
        domain: Some((tank.min - pad, top)),
        tank: Some(tank),
        walls: wall_shapes::<V>(scene)?,
        output_interval: scene.output.interval,
    };
    let lattice = match scene.resolution.mass {
        ParticleMass::Spacing => None,
        ParticleMass::Lattice => Some(sph_core::with_kernel!(scene.kernel, K => {
            sph_core::kernel::Kernel::<K>::new(derived.h, dim).lattice_sum(dx, dim)
        })),
    };
    let mut b = SimBuilder::<V>::new(config);
    if let Some(sum) = lattice {
        b.set_particle_volume(1.0 / sum);
    }
    if let Some(dir) = &opts.run_dir {
        b.insert_resource(RunDirectory(dir.clone()));
    }
    b.set_seed(scene.seed);
    b.set_leaving_policy(scene.leaving);
    for (i, wall) in scene.walls.iter().enumerate() {
        if let Some(name) = wall.name() {
            b.name_wall(i, name);
        }
        if let Some(motion) = wall.motion() {
            b.begin_wall_motion(i);
            motion.0.build(&mut b)?;
        }
    }
    let mut columns: Vec<Column> = Vec::with_capacity(scene.blocks.len());
    for (block, seeds) in scene.blocks.iter().zip(crate::overlap::block_seeds(scene)?) {
        let material = material_index(scene, block);
        b.add_block(seeds.into_iter().map(|x| ParticleInit {
            pos: V::from_slice(&x),
            vel: V::ZERO,
            material: material as u16,
            pressure: None,
            motion: None,
            solid: None,
        }));
        for (name, value) in block.fields() {
            b.set_block_field(name, &value.components());
        }
        for model in block.initial() {
            model.0.build(&mut b)?;
        }
        columns.push((
            block.bounds(dim, scene.base())?,
            scene.materials[material].density,
        ));
    }
    // Hydrostatic start when gravity points down the last axis.
    let up = dim - 1;
    let down = (0..dim).all(|a| {
        if a == up {
            gravity.get(a) < 0.0
        } else {
            gravity.get(a) == 0.0
        }
    });
    if down {
        let (reach, g) = (4.0 * derived.h, -gravity.get(up));
        b.set_initial_pressure(move |x: V| hydrostatic_pressure(&columns, x, reach, g));
    }
    let mut entries: Vec<&ModelEntry> = vec![&scene.equation_of_state.0, &scene.density.0];
    let pressure = ModelEntry::new(PressureGradient);
    entries.push(&pressure);
    entries.extend(scene.viscosity.iter().map(|v| &v.0));
    entries.extend(scene.forces.iter().map(|f| &f.0));
    entries.extend(scene.boundaries.iter().map(|b| &b.0));
    entries.push(&scene.integrator.0);
    entries.extend(scene.shifting.iter().map(|s| &s.0));
    entries.extend(scene.probes.iter().map(|p| &p.0));
    entries.extend(scene.outputs.iter().map(|o| &o.0));
    for entry in entries {
        entry.build(&mut b).map_err(|e| naming_providers(e, opts))?;
    }
    check_block_fields(scene, &b)?;
    b.try_finish().map_err(|e| naming_providers(e, opts))
}

/// The error of a build, where a field is missing with the registered models that declare
/// it.
fn naming_providers(e: BuildError, opts: &BuildOptions) -> SceneError {
    match e {
        BuildError::MissingField { field, reader } => {
            let providers = opts
                .registry
                .as_ref()
                .map(|r| r.providers(&field))
                .unwrap_or_default();
            let hint = if providers.is_empty() {
                "no registered model declares it".to_string()
            } else {
                format!("models that declare it: {}", providers.join(", "))
            };
            SceneError::Build(BuildError::DataFlow(format!(
                "{reader} reads the field `{field}`, which no model of this scene provides ({hint})"
            )))
        }
        other => SceneError::Build(other),
    }
}

/// Every field a block sets must be declared by a model of the scene, with as many
/// components as the field has.
fn check_block_fields<V: Vector>(scene: &Scene, b: &SimBuilder<V>) -> Result<(), SceneError> {
    let fields = b.fields();
    let declared: Vec<&str> = fields.specs().iter().map(|s| s.name).collect();
    for (i, block) in scene.blocks.iter().enumerate() {
        for (name, value) in block.fields() {
            let at = format!("blocks[{i}].fields.{name}");
            let Some(spec) = fields.get(name) else {
                return Err(SceneError::invalid(
                    at,
                    name,
                    if declared.is_empty() {
                        "a field declared by a model of the scene; this scene's models declare none"
                            .to_string()
                    } else {
                        format!(
                            "a field declared by a model of the scene: {}",
                            declared.join(", ")
                        )
                    },
                ));
            };
            let n = value.components().len();
            if n != spec.initial.len() {
                return Err(SceneError::invalid(
                    at,
                    format!("{:?}", value.components()),
                    format!(
                        "{} number(s): `{name}` is a {} field",
                        spec.initial.len(),
                        spec.kind.label()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Index of the block's material in `scene.materials` (the scene must be valid).
pub fn material_index(scene: &Scene, block: &Block) -> usize {
    block.material().map_or(0, |name| {
        scene
            .materials
            .iter()
            .position(|m| m.name == name)
            .expect("validated: every block names a known material")
    })
}

/// A fluid block for the hydrostatic start: its bounds (min, max) and rest density.
type Column = ((Vec<f64>, Vec<f64>), f64);

/// The hydrostatic pressure at `x`, `P = g integral rho0(z) dz` over the fluid above it:
/// the blocks (bounds and rest density) whose horizontal extent, widened by `reach` (so that
/// walls beside a block count), covers `x`. Where blocks overlap the first one counts; below
/// the lowest block (inside a wall) its density continues. `None` when no block covers `x`.
fn hydrostatic_pressure<V: Vector>(columns: &[Column], x: V, reach: f64, g: f64) -> Option<f64> {
    let up = V::DIM - 1;
    let height = x.get(up);
    let above: Vec<(f64, f64, f64)> = columns
        .iter()
        .filter(|((min, max), _)| {
            (0..up).all(|a| x.get(a) >= min[a] - reach && x.get(a) <= max[a] + reach)
        })
        .map(|((min, max), rho0)| (min[up], max[up], *rho0))
        .collect();
    let lowest = above.iter().min_by(|a, b| a.0.total_cmp(&b.0)).copied()?;
    let mut levels: Vec<f64> = above
        .iter()
        .flat_map(|(lo, hi, _)| [*lo, *hi])
        .chain([height])
        .filter(|z| *z >= height)
        .collect();
    levels.sort_by(f64::total_cmp);
    let mut p = g * lowest.2 * (lowest.0 - height).max(0.0);
    for w in levels.windows(2) {
        let mid = 0.5 * (w[0] + w[1]);
        if let Some((_, _, rho0)) = above.iter().find(|(lo, hi, _)| *lo <= mid && mid <= *hi) {
            p += g * rho0 * (w[1] - w[0]);
        }
    }
    Some(p)
}
