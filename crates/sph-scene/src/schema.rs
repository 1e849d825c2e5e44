//! The scene format: typed, with `deny_unknown_fields` everywhere so that a misspelt key is
//! an error, not a silently ignored setting. `docs/scene-format.md` documents every field.

use crate::slots::*;
use serde::{Deserialize, Serialize};
use sph_models::prelude::*;
use std::collections::BTreeMap;

/// A complete scene.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Spatial dimension, 2 or 3.
    pub dimension: u8,
    /// Particle spacing and smoothing length.
    pub resolution: Resolution,
    /// Smoothing kernel.
    #[serde(default)]
    pub kernel: KernelKind,
    /// Fluid materials, at least one; blocks name theirs, and walls are made of the first.
    pub materials: Vec<MaterialSpec>,
    /// Gravitational acceleration (m/s^2), one component per dimension.
    #[serde(default)]
    pub gravity: Option<Vec<f64>>,
    /// The tank: fluid region and the box walls are built around.
    pub tank: TankSpec,
    /// Fluid blocks filled with particles on a lattice of spacing `dx`.
    pub blocks: Vec<Block>,
    /// Solids besides the tank that the boundary models build walls from.
    #[serde(default)]
    pub walls: Vec<WallSolid>,
    /// Density model.
    pub density: DensityModel,
    /// Equation of state.
    #[serde(default = "default_eos")]
    pub equation_of_state: EosModel,
    /// Viscosity model; none by default.
    #[serde(default)]
    pub viscosity: Option<ViscosityModel>,
    /// Further forces (the pressure gradient and gravity are always there).
    #[serde(default)]
    pub forces: Vec<ForceModel>,
    /// Wall treatments; none by default (fluid then only meets the tank's nominal domain).
    #[serde(default)]
    pub boundaries: Vec<BoundaryModel>,
    /// Particle shifting; none by default.
    #[serde(default)]
    pub shifting: Option<ShiftingModel>,
    /// Time integrator.
    pub integrator: IntegratorModel,
    /// Time-step control.
    #[serde(default)]
    pub time_step: TimeStepControl,
    /// Simulated time to run to (s).
    pub end_time: f64,
    /// Where and how often to write.
    #[serde(default)]
    pub output: OutputSettings,
    /// Probes sampled during the run.
    #[serde(default)]
    pub probes: Vec<ProbeModel>,
    /// Output writers.
    #[serde(default)]
    pub outputs: Vec<OutputModel>,
    /// Limits that protect the machine.
    #[serde(default)]
    pub limits: Limits,
    /// What happens to fluid particles that leave the domain (default: kept and counted).
    #[serde(default)]
    pub leaving: LeavingPolicy,
    /// Seed of every random number drawn while building (by `Jitter`, say); default 0.
    #[serde(default)]
    pub seed: u64,
    /// Folder that relative file names in the scene are taken from (the scene file's
    /// folder when read from a file; the working directory when `None`).
    #[serde(skip)]
    pub base_dir: Option<std::path::PathBuf>,
}

impl Scene {
    /// The folder relative file names are taken from.
    pub fn base(&self) -> &std::path::Path {
        self.base_dir
            .as_deref()
            .unwrap_or(std::path::Path::new("."))
    }
}

fn default_eos() -> EosModel {
    Tait::default().into()
}

/// Limits checked before anything is allocated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Most fluid particles a scene may create; by default the machine's available memory
    /// over [`BYTES_PER_PARTICLE_2D`] or [`BYTES_PER_PARTICLE_3D`].
    #[serde(default)]
    pub max_particles: Option<u64>,
    /// Most steps a run may take: `sph run` stops there (exit 1, status `step-limit`), so a
    /// scene whose time step collapses cannot run unbounded. None by default.
    #[serde(default)]
    pub max_steps: Option<u64>,
}

/// Memory a 2D particle needs at run time, components, arrays and about 30 neighbours in the
/// neighbour list included (bytes; a generous estimate).
pub const BYTES_PER_PARTICLE_2D: u64 = 1024;
/// The same in 3D (about 200 neighbours).
pub const BYTES_PER_PARTICLE_3D: u64 = 4096;

impl Limits {
    /// The particle cap for a scene of dimension `dim`: `max_particles`, or the available
    /// memory (`MemAvailable` of `/proc/meminfo`, 8 GiB where that cannot be read) over the
    /// memory per particle.
    pub fn particle_cap(&self, dim: usize) -> (u64, String) {
        if let Some(n) = self.max_particles {
            return (n, "limits.max_particles".into());
        }
        let available = available_memory().unwrap_or(8 << 30);
        let per = if dim == 3 {
            BYTES_PER_PARTICLE_3D
        } else {
            BYTES_PER_PARTICLE_2D
        };
        (
            available / per,
            format!(
                "the default: {:.1} GiB available memory at {per} bytes per particle; set limits.max_particles to change it",
                available as f64 / (1u64 << 30) as f64
            ),
        )
    }
}

/// `MemAvailable` of `/proc/meminfo` in bytes, where there is one.
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Particle spacing and smoothing length.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resolution {
    /// Particle spacing `dx` (m).
    pub dx: f64,
    /// Smoothing length over spacing, `h = h_factor dx`.
    #[serde(default = "default_h_factor")]
    pub h_factor: f64,
    /// How the particle mass follows from the rest density (default `Spacing`).
    #[serde(default)]
    pub mass: ParticleMass,
}

/// The particle mass `m = rho0 V`: how the volume `V` is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ParticleMass {
    /// `V = dx^D`.
    #[default]
    Spacing,
    /// `V = 1 / sum_b W_ab` on the lattice of spacing `dx`, so that the summation density
    /// of the initial lattice is `rho0` exactly (with `V = dx^D` it is 0.64 % above with
    /// Wendland C2 at `h = 1.414 dx`, a pressure of 0.0064 rho0 c0^2 in a fluid at rest).
    Lattice,
}

fn default_h_factor() -> f64 {
    1.414
}

/// Accepted range of `resolution.h_factor`.
pub const H_FACTOR_RANGE: (f64, f64) = (1.0, 3.0);

/// A fluid material.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Name blocks refer to it by.
    pub name: String,
    /// Rest density `rho0` (kg/m^3).
    pub density: f64,
    /// Reference speed of sound.
    pub sound_speed: SoundSpeed,
    /// Kinematic viscosity `nu` (m^2/s) for the `Laminar` viscosity model; that model's
    /// `nu` when not set.
    #[serde(default)]
    pub viscosity: Option<f64>,
}

/// The speed of sound `c0`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum SoundSpeed {
    /// `c0` in m/s.
    Fixed(f64),
    /// `c0 = k sqrt(|g| H)` with `H` the fluid depth: highest block top above the lowest block
    /// bottom, along gravity.
    SqrtGH(f64),
}

/// The tank.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TankSpec {
    /// Inner lower corner (m).
    pub min: Vec<f64>,
    /// Inner upper corner (m).
    pub max: Vec<f64>,
    /// No wall at the top (last axis).
    #[serde(default = "default_true")]
    pub open_top: bool,
    /// Axes along which the tank is periodic (no walls there; neighbours across the seam).
    #[serde(default)]
    pub periodic: Vec<Axis>,
}

/// A coordinate axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Axis {
    /// The first axis.
    X,
    /// The second axis.
    Y,
    /// The third axis (3D only).
    Z,
}

impl Axis {
    /// The axis index (0, 1, 2).
    pub fn index(self) -> usize {
        self as usize
    }
}

fn default_true() -> bool {
    true
}

/// A region filled with fluid particles.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Block {
    /// An axis-aligned box, filled on the lattice `min + (i + 1/2) dx`.
    Box {
        /// Lower corner (m).
        min: Vec<f64>,
        /// Upper corner (m).
        max: Vec<f64>,
        /// Name of the block's material; the first material by default.
        #[serde(default)]
        material: Option<String>,
        /// Initial-condition models applied in order; none (the fluid at rest) by default.
        #[serde(default)]
        initial: Vec<InitialConditionModel>,
        /// What the block does where it overlaps a block listed before it: refused by
        /// default; `Replace` takes the overlap, `Keep` leaves it to the earlier block.
        #[serde(default, skip_serializing_if = "Overlap::is_refuse")]
        overlap: Overlap,
        /// Initial values of model-owned fields on this block (`{"temperature": 350.0}`);
        /// each field declared by a model of the scene, unset ones at its declared value.
        #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
        fields: BTreeMap<String, FieldInit>,
    },
    /// A circle (2D) or sphere (3D): the lattice points of its bounding box inside it.
    Sphere {
        /// Centre (m).
        center: Vec<f64>,
        /// Radius (m).
        radius: f64,
        /// Name of the block's material; the first material by default.
        #[serde(default)]
        material: Option<String>,
        /// Initial-condition models applied in order.
        #[serde(default)]
        initial: Vec<InitialConditionModel>,
        /// What the block does where it overlaps a block listed before it: refused by
        /// default; `Replace` takes the overlap, `Keep` leaves it to the earlier block.
        #[serde(default, skip_serializing_if = "Overlap::is_refuse")]
        overlap: Overlap,
        /// Initial values of model-owned fields on this block.
        #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
        fields: BTreeMap<String, FieldInit>,
    },
    /// An upright cylinder (3D only; its axis is the last axis).
    Cylinder {
        /// Centre of the bottom face (m).
        base: Vec<f64>,
        /// Radius (m).
        radius: f64,
        /// Height (m).
        height: f64,
        /// Name of the block's material; the first material by default.
        #[serde(default)]
        material: Option<String>,
        /// Initial-condition models applied in order.
        #[serde(default)]
        initial: Vec<InitialConditionModel>,
        /// What the block does where it overlaps a block listed before it: refused by
        /// default; `Replace` takes the overlap, `Keep` leaves it to the earlier block.
        #[serde(default, skip_serializing_if = "Overlap::is_refuse")]
        overlap: Overlap,
        /// Initial values of model-owned fields on this block.
        #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
        fields: BTreeMap<String, FieldInit>,
    },
    /// Particles at the positions in a file: a PLY file (`.ply`, the `x`, `y`, `z` of its
    /// vertices) or CSV, one particle per line, `x,y` or `x,y,z` (a first line that is not
    /// numbers is a header); relative paths are taken from the scene file's folder.
    Particles {
        /// The file.
        file: String,
        /// Name of the block's material; the first material by default.
        #[serde(default)]
        material: Option<String>,
        /// Initial-condition models applied in order.
        #[serde(default)]
        initial: Vec<InitialConditionModel>,
        /// What the block does where it overlaps a block listed before it: refused by
        /// default; `Replace` takes the overlap, `Keep` leaves it to the earlier block.
        #[serde(default, skip_serializing_if = "Overlap::is_refuse")]
        overlap: Overlap,
        /// Initial values of model-owned fields on this block.
        #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
        fields: BTreeMap<String, FieldInit>,
    },
}

/// What a fluid block does where it overlaps a block listed before it (a point of the block
/// strictly inside the earlier block's shape, or within half a spacing of a particle of an
/// earlier particle file).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Overlap {
    /// The scene is refused, naming both blocks and the extent of the overlap (the default):
    /// two blocks filled over one region put two particle masses where the lattice holds one.
    #[default]
    Refuse,
    /// The block takes the overlap: the particles of earlier blocks inside it are removed (a
    /// second fluid carved out of a tank of the first, a block of other initial velocity).
    Replace,
    /// The earlier blocks keep the overlap: the block's own particles inside them are left
    /// out (a tank composed of boxes that overlap).
    Keep,
}

impl Overlap {
    /// Whether this is the default, [`Overlap::Refuse`].
    pub fn is_refuse(&self) -> bool {
        *self == Overlap::Refuse
    }
}

/// The initial value of a model-owned field: a number for a scalar field, one number per
/// dimension for a vector field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum FieldInit {
    /// A scalar field's value.
    Scalar(f64),
    /// A vector field's components.
    Vector(Vec<f64>),
}

impl FieldInit {
    /// The value's components (one for a scalar).
    pub fn components(&self) -> Vec<f64> {
        match self {
            FieldInit::Scalar(x) => vec![*x],
            FieldInit::Vector(v) => v.clone(),
        }
    }
}

/// A solid the walls are built from (besides the tank).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum WallSolid {
    /// An obstacle box.
    Box {
        /// Lower corner (m).
        min: Vec<f64>,
        /// Upper corner (m).
        max: Vec<f64>,
        /// Prescribed motion; fixed by default.
        #[serde(default)]
        motion: Option<WallMotionModel>,
        /// A name sensors refer to it by (`WallForce(wall: NAME)`); `walls.N` always works.
        #[serde(default)]
        name: Option<String>,
    },
    /// The half-space behind a plane (a floor, a slope), within the tank.
    Plane {
        /// A point of the plane (m).
        point: Vec<f64>,
        /// Normal pointing into the fluid (normalised when read).
        normal: Vec<f64>,
        /// Prescribed motion; fixed by default.
        #[serde(default)]
        motion: Option<WallMotionModel>,
        /// A name sensors refer to it by (`WallForce(wall: NAME)`); `walls.N` always works.
        #[serde(default)]
        name: Option<String>,
    },
    /// Wall particles at the positions of a CSV or PLY file (as for fluid `Particles` blocks);
    /// the file may give each point a vector `nx`, `ny` (, `nz`), which mDBC takes as the
    /// vector from the point to its ghost node.
    Particles {
        /// The file, relative to the scene file.
        file: String,
        /// Prescribed motion; fixed by default.
        #[serde(default)]
        motion: Option<WallMotionModel>,
        /// A name sensors refer to it by (`WallForce(wall: NAME)`); `walls.N` always works.
        #[serde(default)]
        name: Option<String>,
    },
}

impl WallSolid {
    /// The solid's motion model, if it moves.
    pub fn motion(&self) -> Option<&WallMotionModel> {
        match self {
            WallSolid::Box { motion, .. }
            | WallSolid::Plane { motion, .. }
            | WallSolid::Particles { motion, .. } => motion.as_ref(),
        }
    }

    /// The solid's name, if it has one.
    pub fn name(&self) -> Option<&str> {
        match self {
            WallSolid::Box { name, .. }
            | WallSolid::Plane { name, .. }
            | WallSolid::Particles { name, .. } => name.as_deref(),
        }
    }
}

/// Output location and cadence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSettings {
    /// Output directory; default `out/<scene file stem>`. `sph run --out` overrides it.
    #[serde(default)]
    pub dir: Option<String>,
    /// Interval of probes and outputs that set none of their own (s).
    #[serde(default = "default_interval")]
    pub interval: f64,
    /// Interval of checkpoints (s), from which `sph resume` continues the run; none when
    /// unset. The last checkpoint is kept in `checkpoint.bin` of the output folder, and one
    /// is written at the end of a completed run.
    #[serde(default)]
    pub checkpoint: Option<f64>,
}

fn default_interval() -> f64 {
    0.02
}

impl Default for OutputSettings {
    fn default() -> Self {
        OutputSettings {
            dir: None,
            interval: default_interval(),
            checkpoint: None,
        }
    }
}
