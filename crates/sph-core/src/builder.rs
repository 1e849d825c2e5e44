//! Assembling a simulation: particles, resources and the systems every model adds.

use crate::components::ComponentRecord;
use crate::components::*;
pub use crate::config::{FluidProperties, OutputInterval, RunDirectory};
use crate::diagnostics::{RunStatus, check_divergence, stop_on_crowding};
use crate::error::BuildError;
use crate::forces::body::{BodyForce, BodyForceModel, body_force};
use crate::interaction::{PairStage, PairTerm, PairTerms, pair_pass};
use crate::kernel::{Kernel, KernelKind};
use crate::material::{Material, MaterialId, Materials};
use crate::motion::{WallMotion, WallMotionFn, WallMotions, move_walls};
use crate::neighbours::{NeighbourGrid, NeighbourList};
use crate::particles::{
    Particles, build_neighbour_list, build_neighbours, gather, scatter, wrap_periodic,
};
use crate::schedule::{PhaseSchedules, SphSet};
use crate::timestep::{
    DtLimits, DtStats, Landing, Landmarks, TimeStepControl, acoustic_limit, choose_dt, force_limit,
};
use crate::vector::Vector;
use crate::{clock::SimClock, simulation::Simulation};
use bevy_ecs::prelude::*;
use bevy_ecs::system::ScheduleSystem;

/// Entity numbers the builder keeps free below the particles' for resources inserted after
/// the particles are spawned (the simulation's own, the outputs', a user's).
///
/// bevy keeps each resource on an entity of its own, its value in a sparse set indexed by
/// entity number: a resource on an entity numbered after N particles holds 4 N bytes (92 kB
/// at 23,018 particles; the five the `sph` command inserts held 20 bytes a particle, by
/// massif). The builder takes this many entity numbers from bevy's allocator before the
/// particles and gives them back after, so that later resources reuse them. (bevy keeps up
/// to 128 numbers given back one at a time in a local list its allocator does not read; a
/// batch larger than that goes straight to the list it reads, hence 256.)
pub const SPARE_ENTITIES: usize = 256;

/// Gravitational acceleration `g` (m/s^2).
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Gravity<V: Vector>(pub V);

/// An axis-aligned tank: the fluid region `min..max`; walls are built outside it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tank<V: Vector> {
    /// Inner lower corner.
    pub min: V,
    /// Inner upper corner.
    pub max: V,
    /// Whether the top (the last axis) has no wall.
    pub open_top: bool,
    /// Axes along which the tank is periodic: no walls there, neighbours across the seam,
    /// particles leaving one side re-enter at the other.
    pub periodic: [bool; 3],
}

/// A solid that boundary models turn into wall particles, besides the tank.
#[derive(Clone, Debug, PartialEq)]
pub enum WallShape<V: Vector> {
    /// An obstacle box: wall particles fill its outer `layers` lattice layers.
    Box {
        /// Lower corner.
        min: V,
        /// Upper corner.
        max: V,
    },
    /// The half-space behind the plane through `point` whose unit `normal` points into the
    /// fluid, `layers` thick, within the tank and its walls.
    HalfSpace {
        /// A point of the plane.
        point: V,
        /// Unit normal, towards the fluid.
        normal: V,
    },
    /// Wall particles at these positions.
    Points {
        /// The positions.
        points: Vec<V>,
        /// For each point, where the file gives it, the vector from the point to its mirror
        /// image through the wall's surface (its ghost node, as DualSPHysics' boundary
        /// normals): twice the distance to the surface along the normal into the fluid.
        ghosts: Option<Vec<V>>,
    },
}

/// Everything fixed before models are built.
#[derive(Clone, Debug)]
pub struct SimConfig<V: Vector> {
    /// Particle spacing.
    pub dx: f64,
    /// Smoothing length.
    pub h: f64,
    /// Kernel.
    pub kernel: KernelKind,
    /// Fluid materials, at least one; the first is the reference material walls are made of.
    pub materials: Vec<Material>,
    /// Gravity.
    pub gravity: V,
    /// Time-step rule.
    pub time_step: TimeStepControl,
    /// Nominal domain (min, max) for the neighbour grid, if known.
    pub domain: Option<(V, V)>,
    /// Tank the walls are built from, if any.
    pub tank: Option<Tank<V>>,
    /// Further solids walls are built from.
    pub walls: Vec<WallShape<V>>,
    /// Default interval of probes and outputs (s).
    pub output_interval: f64,
}

/// The wall solid of every wall particle, by particle id (see [`ParticleInit::solid`]).
#[derive(Resource, Clone, Debug, Default)]
pub struct WallSolids {
    /// Id of the first wall particle (walls are numbered after the fluid).
    first_wall: u32,
    /// The solid of each wall particle from `first_wall` on (`u16::MAX`: the tank's).
    solid: Vec<u16>,
}

impl WallSolids {
    /// The solid of [`SimConfig::walls`] the particle with id `id` was built from; `None` for
    /// the tank's walls and for fluid.
    pub fn solid_of(&self, id: u32) -> Option<u16> {
        let i = id.checked_sub(self.first_wall)? as usize;
        self.solid.get(i).copied().filter(|s| *s != u16::MAX)
    }
}

/// A particle to spawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleInit<V: Vector> {
    /// Position.
    pub pos: V,
    /// Velocity.
    pub vel: V,
    /// Index of its material in [`SimConfig::materials`] (0 for walls).
    pub material: u16,
    /// Initial (gauge) pressure, if an initial condition sets one; the particle then starts
    /// at the density its equation of state gives for it.
    pub pressure: Option<f64>,
    /// For a wall particle, the index of its prescribed motion (see
    /// [`SimBuilder::set_wall_motion`]); `None` for a fixed wall and for fluid.
    pub motion: Option<u16>,
    /// For a wall particle built from a solid of [`SimConfig::walls`], that solid's index
    /// (wall loads are measured per solid, [`loads`](crate::loads)); `None` for fluid and for
    /// the tank's walls.
    pub solid: Option<u16>,
}

impl<V: Vector> ParticleInit<V> {
    /// A particle of the reference material at `pos` moving at `vel`.
    pub fn new(pos: V, vel: V) -> Self {
        ParticleInit {
            pos,
            vel,
            material: 0,
            pressure: None,
            motion: None,
            solid: None,
        }
    }
}

type Inserter = Box<dyn Fn(&mut EntityWorldMut) + Send + Sync>;

/// Systems to add once the pair passes are in their sets.
type LateSystems = Box<dyn FnOnce(&mut PhaseSchedules)>;

/// Inserts a field's components into the spawned particles: the world, the fluid and the
/// wall entities (in spawn order), and the value a fluid particle's block sets for a field
/// (by name and particle index), if any.
type FieldInserter =
    Box<dyn FnOnce(&mut World, &[Entity], &[Entity], &dyn Fn(&str, usize) -> Option<Vec<f64>>)>;

/// Collects what the models of a scene contribute, then [`finish`](Self::finish)es into a
/// [`Simulation`].
pub struct SimBuilder<V: Vector> {
    world: World,
    schedules: PhaseSchedules,
    config: SimConfig<V>,
    fluid: Vec<ParticleInit<V>>,
    walls: Vec<ParticleInit<V>>,
    fluid_extra: Vec<Inserter>,
    wall_extra: Vec<Inserter>,
    components: Vec<ComponentRecord>,
    stages: usize,
    pressure_to_density: Option<Box<dyn Fn(f64, usize) -> f64>>,
    hydrostatic_pressure: Option<Box<dyn Fn(V) -> Option<f64>>>,
    block_start: usize,
    blocks: usize,
    seed: u64,
    motions: Vec<Box<dyn WallMotionFn<V>>>,
    shape_motion: Vec<Option<u16>>,
    wall_names: Vec<Option<String>>,
    after_pair_passes: Vec<LateSystems>,
    current_shape: usize,
    neighbour_list: bool,
    /// The volume `m / rho0` of every particle; `dx^D` when not set.
    particle_volume: Option<f64>,
    /// The fluid particles of each block (start, end).
    block_ranges: Vec<(usize, usize)>,
    block_fields: Vec<crate::field::BlockField>,
    field_inserters: Vec<FieldInserter>,
    errors: Vec<String>,
}

fn record<C>(fluid: bool, wall: bool) -> ComponentRecord {
    ComponentRecord {
        name: crate::type_name::short_type_name(std::any::type_name::<C>()),
        bytes: std::mem::size_of::<C>(),
        fluid,
        wall,
    }
}

impl<V: Vector> SimBuilder<V> {
    /// Declares what the systems `model` adds to `set` read and write, by field name
    /// (built-in or declared): checked by [`Self::try_finish`] (every field read must be
    /// provided; no two models may write one field in one set) and shown by `sph inspect`.
    pub fn declare_access(
        &mut self,
        model: &str,
        set: SphSet,
        reads: &[&str],
        writes: &[&str],
    ) -> &mut Self {
        let owned = |v: &[&str]| v.iter().map(|s| s.to_string()).collect();
        self.world_mut()
            .get_resource_or_insert_with(crate::data_flow::DataFlow::default)
            .0
            .push(crate::data_flow::Access {
                model: model.to_string(),
                set,
                reads: owned(reads),
                writes: owned(writes),
            });
        self
    }

    /// The fields declared so far.
    pub fn fields(&self) -> crate::field::Fields {
        self.world()
            .get_resource::<crate::field::Fields>()
            .cloned()
            .unwrap_or_default()
    }

    /// Declares field `F` for model `decl.by` and returns its column. Declaring a field
    /// again (another model that needs it too) returns the same column; the first
    /// declaration's initial value holds, and frames show the field if any declaration asks.
    pub fn declare_field<F: crate::field::Field>(
        &mut self,
        decl: crate::field::FieldDecl<F::Value<V>>,
    ) -> crate::field::Column<F::Value<V>> {
        let kind = <F::Value<V> as crate::field::FieldType<V>>::KIND;
        let type_name = std::any::type_name::<F>();
        let fields = self
            .world_mut()
            .get_resource_or_insert_with(crate::field::Fields::default);
        if let Some(spec) = fields.get(F::NAME).cloned() {
            if spec.type_name != type_name || spec.kind != kind {
                self.field_conflict(format!(
                    "two fields are called `{}`: {} ({}, declared by {}) and {type_name} ({}, declared by {})",
                    F::NAME,
                    spec.type_name,
                    spec.kind.label(),
                    spec.declared_by.join(", "),
                    kind.label(),
                    decl.by
                ));
            } else {
                let mut fields = self.world_mut().resource_mut::<crate::field::Fields>();
                let s = fields
                    .specs
                    .iter_mut()
                    .find(|s| s.name == F::NAME)
                    .expect("found above");
                s.output |= decl.output;
                if !s.declared_by.iter().any(|b| b == decl.by) {
                    s.declared_by.push(decl.by.to_string());
                }
            }
            return crate::field::Column::new(spec.column);
        }
        let column = {
            let mut parts = self.world_mut().resource_mut::<Particles<V>>();
            let cols = <F::Value<V> as crate::field::FieldType<V>>::columns_mut(&mut parts.fields);
            cols.push(Vec::new());
            cols.len() - 1
        };
        let world = self.world_mut();
        let component = world.register_component::<crate::field::FieldValue<F, V>>();
        world
            .resource_mut::<crate::field::Fields>()
            .specs
            .push(crate::field::FieldSpec {
                name: F::NAME,
                kind,
                column,
                output: decl.output,
                declared_by: vec![decl.by.to_string()],
                initial: crate::field::FieldType::<V>::components(decl.initial),
                component,
                type_name,
            });
        world.insert_resource(crate::field::ColumnOf::<F>(
            column,
            std::marker::PhantomData,
        ));
        world
            .get_resource_or_insert_with(crate::field_sync::FieldGathers::default)
            .0
            .push(crate::field_sync::run_gather::<F, V>);
        self.persist_component::<crate::field::FieldValue<F, V>>();
        self.record_component::<crate::field::FieldValue<F, V>>(true, true);
        self.add_field_inserter::<F>(decl.initial);
        self.add_systems(SphSet::Gather, crate::field_sync::gather_field::<F, V>);
        self.add_systems(SphSet::Scatter, crate::field_sync::scatter_field::<F, V>);
        crate::field::Column::new(column)
    }

    /// Adds a [`FieldTerm`](crate::field_pass::FieldTerm); the framework puts it in a pass when the simulation is
    /// finished (see [`field_pass`](crate::field_pass)).
    pub fn add_field_term(&mut self, term: impl crate::field_pass::FieldTerm<V>) -> &mut Self {
        crate::field_pass::push_term(self.world_mut(), term);
        self
    }

    /// Sorts the field terms into passes from what they read and write, checks that the
    /// data flow holds together, and adds the passes' system.
    /// Sorts the field terms into passes from what they read and write, checks that the
    /// data flow holds together, and adds the passes' system.
    pub(crate) fn add_field_passes(&mut self) -> Result<(), BuildError> {
        let (density, forces) = crate::field_pass::build_passes::<V>(self.world_mut())?;
        if density {
            crate::with_kernel!(self.kernel(), K => self.add_systems(SphSet::Density, crate::field_pass::field_passes::<V, K, true>));
        }
        if forces {
            crate::with_kernel!(self.kernel(), K => self.add_systems(SphSet::Forces, crate::field_pass::field_passes::<V, K, false>));
        }
        Ok(())
    }

    /// Saves component `C` of every particle that has it in checkpoints.
    pub fn persist_component<
        C: Component + Clone + serde::Serialize + serde::de::DeserializeOwned,
    >(
        &mut self,
    ) -> &mut Self {
        crate::checkpoint::persist_component::<C>(self.world_mut());
        self
    }

    /// Saves the carried state of resource `R` in checkpoints.
    pub fn persist_resource<R: crate::persist::PersistResource>(&mut self) -> &mut Self {
        crate::checkpoint::persist_resource::<R>(self.world_mut());
        self
    }

    /// Sets what happens to fluid particles that leave the domain (default: kept).
    pub fn set_leaving_policy(&mut self, policy: crate::domain::LeavingPolicy) -> &mut Self {
        self.insert_resource(crate::domain::RemovedParticles(0));
        match policy {
            crate::domain::LeavingPolicy::Keep => self,
            crate::domain::LeavingPolicy::Remove => {
                self.add_systems(SphSet::Scatter, crate::domain::remove_leaving::<V>)
            }
            crate::domain::LeavingPolicy::Stop => {
                self.add_systems(SphSet::Diagnostics, crate::domain::stop_on_leaving::<V>)
            }
        }
    }
    /// A builder with the core systems (gather, neighbours, time step, diagnostics, scatter).
    pub fn new(config: SimConfig<V>) -> Self {
        assert!(
            !config.materials.is_empty() && config.materials.len() <= usize::from(u16::MAX),
            "a simulation needs between 1 and 65535 materials"
        );
        let mut world = World::new();
        let schedules = PhaseSchedules::new();
        let materials = Materials(config.materials.clone());
        world.insert_resource(FluidProperties {
            rest_density: materials.0[0].rest_density,
            sound_speed: materials.0[0].sound_speed,
            max_sound_speed: materials.max_sound_speed(),
            dx: config.dx,
            h: config.h,
            dim: V::DIM,
        });
        world.insert_resource(Gravity(config.gravity));
        world.insert_resource(config.time_step);
        world.insert_resource(OutputInterval(config.output_interval));
        let several = materials.several();
        let mut particles = Particles::<V>::default();
        particles.several_materials = several;
        world.insert_resource(particles);
        world.insert_resource(materials);
        world.insert_resource(NeighbourGrid::<V>::new(
            config.kernel.support() * config.h,
            config.domain,
        ));
        world.insert_resource(PairTerms::<V>::default());
        world.insert_resource(SimClock::default());
        world.insert_resource(DtLimits::default());
        world.insert_resource(DtStats::default());
        world.insert_resource(Landmarks::default());
        world.insert_resource(Landing::default());
        world.insert_resource(RunStatus::default());
        world.insert_resource(crate::particles::ComponentSync::default());
        crate::with_kernel!(config.kernel, K => world.insert_resource(Kernel::<K>::new(config.h, V::DIM)));
        let periodic = config.tank.filter(|t| t.periodic.iter().any(|p| *p));
        if let Some(tank) = periodic {
            let mut grid = world.resource_mut::<NeighbourGrid<V>>();
            for a in (0..V::DIM).filter(|a| tank.periodic[*a]) {
                grid.set_periodic(a, tank.min.get(a), tank.max.get(a));
            }
        }
        let mut components = vec![
            record::<Position<V>>(true, true),
            record::<Velocity<V>>(true, true),
            record::<Mass>(true, true),
            record::<Density>(true, true),
            record::<Pressure>(true, true),
            record::<ParticleId>(true, true),
            record::<ArrayIndex>(true, true),
        ];
        if several {
            components.push(record::<MaterialId>(true, false));
        }
        let mut b = SimBuilder {
            world,
            schedules,
            config,
            fluid: Vec::new(),
            walls: Vec::new(),
            fluid_extra: Vec::new(),
            wall_extra: Vec::new(),
            components,
            stages: 1,
            pressure_to_density: None,
            hydrostatic_pressure: None,
            block_start: 0,
            blocks: 0,
            seed: 0,
            motions: Vec::new(),
            shape_motion: Vec::new(),
            wall_names: Vec::new(),
            after_pair_passes: Vec::new(),
            current_shape: 0,
            neighbour_list: false,
            particle_volume: None,
            block_ranges: Vec::new(),
            block_fields: Vec::new(),
            field_inserters: Vec::new(),
            errors: Vec::new(),
        };
        b.persist_component::<Position<V>>()
            .persist_component::<Velocity<V>>()
            .persist_component::<Mass>()
            .persist_component::<Density>()
            .persist_component::<Pressure>()
            .persist_component::<ArrayIndex>()
            .persist_resource::<Particles<V>>()
            .persist_resource::<SimClock>()
            .persist_resource::<DtStats>()
            .persist_resource::<crate::domain::RemovedParticles>()
            .persist_resource::<crate::diagnostics::Compressibility>();
        b.add_systems(SphSet::Gather, gather::<V>);
        b.add_systems(SphSet::TimeStep, (acoustic_limit::<V>, force_limit::<V>));
        b.add_systems(SphSet::ChooseDt, choose_dt);
        b.add_systems(
            SphSet::Neighbours,
            (build_neighbours::<V>, stop_on_crowding::<V>).chain(),
        );
        if periodic.is_some() {
            b.add_systems(SphSet::Constraints, wrap_periodic::<V>);
        }
        b.insert_resource(crate::diagnostics::Compressibility::default());
        b.add_systems(SphSet::Diagnostics, check_divergence::<V>);
        b.add_systems(SphSet::Scatter, scatter::<V>);
        if b.config.gravity != V::ZERO {
            let g = b.config.gravity;
            b.add_body_force(crate::forces::gravity::GravityForce(g));
        }
        b
    }

    /// The configuration the builder was made with.
    pub fn config(&self) -> &SimConfig<V> {
        &self.config
    }

    /// The kernel every pair system must use; dispatch on it with
    /// [`with_kernel!`](crate::with_kernel).
    pub fn kernel(&self) -> KernelKind {
        self.config.kernel
    }

    /// The world as built so far.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The world, for resources a model needs at build time.
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// Inserts a resource.
    pub fn insert_resource<R: Resource>(&mut self, r: R) -> &mut Self {
        self.world.insert_resource(r);
        self
    }

    /// Adds systems to `set`; they run after every system added to `set` before them.
    pub fn add_systems<M>(
        &mut self,
        set: SphSet,
        systems: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> &mut Self {
        self.schedules.add(set, systems);
        self
    }

    /// Adds a sum over neighbours to the [pair pass](crate::interaction) of `stage`, after
    /// the terms already there.
    pub fn add_pair_term(&mut self, stage: PairStage, term: impl PairTerm<V>) -> &mut Self {
        self.world.resource_mut::<PairTerms<V>>().push(stage, term);
        self
    }

    /// Has the [`NeighbourList`] rebuilt at every evaluation, for systems that read it (the
    /// pair terms of the [pair pass](crate::interaction) do not need it).
    pub fn use_neighbour_list(&mut self) -> &mut Self {
        if !self.neighbour_list {
            self.neighbour_list = true;
            self.world.insert_resource(NeighbourList::default());
            crate::with_kernel!(self.config.kernel, K => self.add_systems(SphSet::Neighbours, build_neighbour_list::<V, K>));
        }
        self
    }

    /// Adds systems to `set` after the pair passes, which [`Self::try_finish`] adds after every
    /// model's systems: for a system that reads what a pass computed in the same evaluation
    /// (the wall loads of [`loads`](crate::loads) read the force pass's terms).
    pub fn add_systems_after_pair_passes<M: 'static>(
        &mut self,
        set: SphSet,
        systems: impl IntoScheduleConfigs<ScheduleSystem, M> + 'static,
    ) -> &mut Self {
        self.after_pair_passes
            .push(Box::new(move |s: &mut PhaseSchedules| s.add(set, systems)));
        self
    }

    /// Adds the pair passes: the density terms join the force pass unless a wall model
    /// sits between them (see [`PairTerms`]).
    fn add_pair_passes(&mut self) {
        let mut terms = self.world.resource_mut::<PairTerms<V>>();
        let separate = self.schedules.has_systems(SphSet::Boundaries);
        if !separate {
            terms.merge();
        }
        let (density, forces) = (
            terms.count(PairStage::Density) > 0,
            terms.count(PairStage::Forces) > 0,
        );
        crate::with_kernel!(self.config.kernel, K => {
            if density {
                self.add_systems(SphSet::Density, pair_pass::<V, K, 0>);
            }
            if forces {
                self.add_systems(SphSet::Forces, pair_pass::<V, K, 1>);
            }
        });
    }

    /// Adds a body force `a(x, v)` acting on every fluid particle.
    pub fn add_body_force<F: BodyForce<V>>(&mut self, force: F) -> &mut Self {
        self.world.insert_resource(BodyForceModel(force));
        self.add_systems(SphSet::Forces, body_force::<V, F>)
    }

    /// Records that fluid and/or wall particles carry component `C` (for `sph inspect` and
    /// the bytes per particle).
    pub(crate) fn record_component<C>(&mut self, fluid: bool, wall: bool) {
        let r = record::<C>(fluid, wall);
        match self.components.iter_mut().find(|c| c.name == r.name) {
            Some(c) => {
                c.fluid |= fluid;
                c.wall |= wall;
            }
            None => self.components.push(r),
        }
    }

    /// Attaches component `c` to every fluid particle.
    pub fn fluid_component<C: Component + Clone>(&mut self, c: C) -> &mut Self {
        self.record_component::<C>(true, false);
        self.fluid_extra.push(Box::new(move |e| {
            e.insert(c.clone());
        }));
        self
    }

    /// Attaches component `c` to every wall particle.
    pub fn wall_component<C: Component + Clone>(&mut self, c: C) -> &mut Self {
        self.record_component::<C>(false, true);
        self.wall_extra.push(Box::new(move |e| {
            e.insert(c.clone());
        }));
        self
    }

    /// Gives the arrays a `drho` column: a density rate for every particle.
    pub fn use_density_rate(&mut self) -> &mut Self {
        self.world.resource_mut::<Particles<V>>().density_rate = true;
        self
    }

    /// Number of force evaluations per step the integrator needs.
    pub fn set_stages(&mut self, stages: usize) -> &mut Self {
        self.stages = stages.max(1);
        self
    }

    /// The tank walls are built from.
    pub fn tank(&self) -> Option<Tank<V>> {
        self.config.tank
    }

    /// Adds fluid particles.
    pub fn add_fluid(&mut self, particles: impl IntoIterator<Item = ParticleInit<V>>) -> &mut Self {
        self.fluid.extend(particles);
        self
    }

    /// Adds the fluid particles of one block; until the next block, [`Self::block_mut`]
    /// returns them (initial-condition models use it).
    pub fn add_block(&mut self, particles: impl IntoIterator<Item = ParticleInit<V>>) -> &mut Self {
        self.block_start = self.fluid.len();
        self.blocks += 1;
        self.add_fluid(particles);
        self.block_ranges.push((self.block_start, self.fluid.len()));
        self
    }

    /// Sets the initial value of field `name` (its components: one for a scalar field, one
    /// per dimension for a vector field) on the fluid particles of the block added last by
    /// [`Self::add_block`]. The field must be declared by some model of the simulation by
    /// the time it is finished ([`Self::try_finish`] refuses a value for a field nobody
    /// declares).
    pub fn set_block_field(&mut self, name: &str, value: &[f64]) -> &mut Self {
        let block = self.block_index();
        self.block_fields
            .retain(|f| !(f.block == block && f.name == name));
        self.block_fields.push(crate::field::BlockField {
            block,
            name: name.to_string(),
            value: value.to_vec(),
        });
        self
    }

    /// Records a problem found while models were built, reported by [`Self::try_finish`].
    pub(crate) fn field_conflict(&mut self, message: String) {
        self.errors.push(message);
    }

    /// Has field `F`'s components inserted into every particle at [`Self::finish`].
    pub(crate) fn add_field_inserter<F: crate::field::Field>(&mut self, initial: F::Value<V>) {
        use crate::field::{FieldType, FieldValue};
        self.field_inserters
            .push(Box::new(move |world, fluid, walls, block_value| {
                let batch: Vec<(Entity, FieldValue<F, V>)> = fluid
                    .iter()
                    .enumerate()
                    .map(|(i, &e)| {
                        let v = block_value(F::NAME, i).map_or(initial, |c| {
                            <F::Value<V> as FieldType<V>>::from_components(&c)
                        });
                        (e, FieldValue(v))
                    })
                    .chain(walls.iter().map(|&e| (e, FieldValue(initial))))
                    .collect();
                world.insert_batch(batch);
            }));
    }

    /// Index (0-based) of the block added last by [`Self::add_block`].
    pub fn block_index(&self) -> usize {
        self.blocks.saturating_sub(1)
    }

    /// Makes `shape` (an index into [`SimConfig::walls`]) the wall solid that the next
    /// [`Self::set_wall_motion`] applies to; the scene builder calls it before it builds a
    /// solid's motion model.
    pub fn begin_wall_motion(&mut self, shape: usize) -> &mut Self {
        self.current_shape = shape;
        self
    }

    /// Gives the wall solid chosen by [`Self::begin_wall_motion`] a prescribed motion: its
    /// wall particles are at `origin + motion.displacement(t)` and move at
    /// `motion.velocity(t)` (set once a step, at mid-step).
    pub fn set_wall_motion(&mut self, motion: impl WallMotionFn<V>) -> &mut Self {
        let shape = self.current_shape;
        if self.shape_motion.len() <= shape {
            self.shape_motion.resize(shape + 1, None);
        }
        self.shape_motion[shape] = Some(self.motions.len() as u16);
        self.motions.push(Box::new(motion));
        self
    }

    /// The motion index of wall solid `shape`, if it moves.
    pub fn wall_motion(&self, shape: usize) -> Option<u16> {
        self.shape_motion.get(shape).copied().flatten()
    }

    /// Names wall solid `shape` (an index into [`SimConfig::walls`]) for the models that refer
    /// to a wall by name (the wall-force sensor); the scene builder calls it for every solid
    /// the scene names.
    pub fn name_wall(&mut self, shape: usize, name: &str) -> &mut Self {
        if self.wall_names.len() <= shape {
            self.wall_names.resize(shape + 1, None);
        }
        self.wall_names[shape] = Some(name.to_string());
        self
    }

    /// The name of wall solid `shape`, if it has one ([`Self::name_wall`]).
    pub fn wall_name(&self, shape: usize) -> Option<&str> {
        self.wall_names.get(shape).and_then(|n| n.as_deref())
    }

    /// Has the steps land on every multiple of `every` seconds (a frame writer's or a probe's
    /// interval; ignored unless > 0), shortening the step that would pass one, so that samples
    /// are taken at the times asked for (see [`Landmarks`]).
    pub fn land_on_multiples_of(&mut self, every: f64) -> &mut Self {
        self.world.resource_mut::<Landmarks>().add_interval(every);
        self
    }

    /// Sets the volume `V` of every particle, whose mass is then `rho0 V` of its material
    /// (default `dx^D`): `1 / sum_b W_ab` of the initial lattice
    /// ([`Kernel::lattice_sum`](crate::kernel::Kernel::lattice_sum)) makes the summation
    /// density of that lattice exactly `rho0`.
    pub fn set_particle_volume(&mut self, volume: f64) -> &mut Self {
        self.particle_volume = Some(volume);
        self
    }

    /// Sets the seed of every random number a model draws (default 0).
    pub fn set_seed(&mut self, seed: u64) -> &mut Self {
        self.seed = seed;
        self
    }

    /// The seed models draw random numbers from.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The positions of the fluid particles added so far.
    pub fn fluid_positions(&self) -> impl Iterator<Item = V> + '_ {
        self.fluid.iter().map(|p| p.pos)
    }

    /// The fluid particles of the block added last by [`Self::add_block`].
    pub fn block_mut(&mut self) -> &mut [ParticleInit<V>] {
        &mut self.fluid[self.block_start..]
    }

    /// Adds wall particles.
    pub fn add_walls(&mut self, particles: impl IntoIterator<Item = ParticleInit<V>>) -> &mut Self {
        self.walls.extend(particles);
        self
    }

    /// The equation of state, inverted: density for a pressure and a material index. Used
    /// for the hydrostatic initial state.
    pub fn set_pressure_to_density(
        &mut self,
        f: impl Fn(f64, usize) -> f64 + 'static,
    ) -> &mut Self {
        self.pressure_to_density = Some(Box::new(f));
        self
    }

    /// Starts particles at the density of a given initial pressure: `pressure(x)` is the
    /// pressure at `x` (the hydrostatic `P = integral of rho0 |g| dz` over the fluid above,
    /// say) or `None` where the particle starts at rest density; then
    /// `rho = EOS^-1(P)` of the particle's material.
    pub fn set_initial_pressure(
        &mut self,
        pressure: impl Fn(V) -> Option<f64> + 'static,
    ) -> &mut Self {
        self.hydrostatic_pressure = Some(Box::new(pressure));
        self
    }

    /// Spawns the particles and returns the simulation.
    ///
    /// # Panics
    /// When [`Self::try_finish`] finds a problem; scene loaders call that instead.
    pub fn finish(self) -> Simulation<V> {
        self.try_finish()
            .unwrap_or_else(|e| panic!("the simulation cannot be built: {e}"))
    }

    /// Checks what the models declared (the fields they read and write, the values blocks
    /// give fields) and, if it holds together, spawns the particles and returns the
    /// simulation.
    pub fn try_finish(mut self) -> Result<Simulation<V>, BuildError> {
        self.check_block_fields();
        if let Some(e) = self.errors.first() {
            return Err(BuildError::DataFlow(e.clone()));
        }
        if let Some(flow) = self.world.get_resource::<crate::data_flow::DataFlow>() {
            flow.check(&self.fields())?;
        }
        self.check_pair_term_reads()?;
        crate::spacing::check_separation(
            &self.fluid.iter().map(|p| p.pos).collect::<Vec<_>>(),
            &self.walls.iter().map(|p| p.pos).collect::<Vec<_>>(),
            self.config.dx,
        )?;
        self.add_field_passes()?;
        self.add_pair_passes();
        for add in std::mem::take(&mut self.after_pair_passes) {
            add(&mut self.schedules);
        }
        let volume = self
            .particle_volume
            .unwrap_or(self.config.dx.powi(V::DIM as i32));
        let materials = std::mem::take(&mut self.config.materials);
        let several = materials.len() > 1;
        let density = |p: &ParticleInit<V>| -> f64 {
            let m = usize::from(p.material);
            let rho0 = materials[m].rest_density;
            let Some(inv) = &self.pressure_to_density else {
                return rho0;
            };
            match (p.pressure, &self.hydrostatic_pressure) {
                (Some(p0), _) => inv(p0, m),
                (None, Some(pressure)) => pressure(p.pos).map_or(rho0, |p0| inv(p0, m)),
                (None, None) => rho0,
            }
        };
        // Spawned in batches, one per set of components, each particle with all of its
        // components at once: every batch fills one table reserved to its exact size.
        // (Spawned one at a time with the marker inserted after, each particle would move
        // between tables, and the tables, which never shrink, would keep up to twice the
        // room they need: 216 bytes a particle more at 23k particles, by massif.)
        let fluid = std::mem::take(&mut self.fluid);
        let walls = std::mem::take(&mut self.walls);
        let n_fluid = fluid.len() as u32;
        let wall_solids = WallSolids {
            first_wall: n_fluid,
            solid: walls.iter().map(|p| p.solid.unwrap_or(u16::MAX)).collect(),
        };
        // Entity numbers below the particles' for the resources inserted after them (bevy
        // keeps each resource on an entity of its own; see [`SPARE_ENTITIES`]).
        let spare: Vec<Entity> = (0..SPARE_ENTITIES)
            .map(|_| self.world.entity_allocator().alloc())
            .collect();
        let base = |p: &ParticleInit<V>, id: u32| {
            let m = usize::from(p.material);
            (
                Position(p.pos),
                Velocity(p.vel),
                Mass(materials[m].rest_density * volume),
                Density(density(p)),
                Pressure(0.0),
                ParticleId(id),
                ArrayIndex(u32::MAX),
            )
        };
        let fluid_entities: Vec<Entity> = if several {
            let batch: Vec<_> = (0u32..)
                .zip(fluid.iter().copied())
                .map(|(id, p)| (base(&p, id), Fluid, MaterialId(p.material)))
                .collect();
            self.world.spawn_batch(batch).collect()
        } else {
            let batch: Vec<_> = (0u32..)
                .zip(fluid.iter().copied())
                .map(|(id, p)| (base(&p, id), Fluid))
                .collect();
            self.world.spawn_batch(batch).collect()
        };
        let still: Vec<_> = (n_fluid..)
            .zip(walls.iter().copied())
            .filter(|(_, p)| p.motion.is_none())
            .map(|(id, p)| (base(&p, id), Wall))
            .collect();
        let moving: Vec<_> = (n_fluid..)
            .zip(walls.iter().copied())
            .filter_map(|(id, p)| {
                let motion = p.motion?;
                let origin = p.pos;
                Some((base(&p, id), Wall, WallMotion { motion, origin }))
            })
            .collect();
        let mut wall_entities: Vec<Entity> = self.world.spawn_batch(still).collect();
        wall_entities.extend(self.world.spawn_batch(moving));
        self.world.entity_allocator_mut().free_many(&spare);
        // After the particles, on one of the spare entity numbers, as the resources a run
        // inserts later.
        self.world.insert_resource(wall_solids);
        let (ranges, block_fields) = (&self.block_ranges, &self.block_fields);
        let block_value = |name: &str, i: usize| -> Option<Vec<f64>> {
            let block = ranges.iter().position(|&(s, e)| s <= i && i < e)?;
            block_fields
                .iter()
                .find(|f| f.block == block && f.name == name)
                .map(|f| f.value.clone())
        };
        for insert in std::mem::take(&mut self.field_inserters) {
            insert(
                &mut self.world,
                &fluid_entities,
                &wall_entities,
                &block_value,
            );
        }
        for (entities, extra) in [
            (fluid_entities, &self.fluid_extra),
            (wall_entities, &self.wall_extra),
        ] {
            if extra.is_empty() {
                continue;
            }
            for e in entities {
                let mut e = self.world.entity_mut(e);
                for f in extra {
                    f(&mut e);
                }
            }
        }
        if !self.motions.is_empty() {
            self.record_component::<WallMotion<V>>(false, true);
            let motions = std::mem::take(&mut self.motions);
            self.world.insert_resource(WallMotions(motions));
            self.schedules.add(SphSet::PreStep, move_walls::<V>);
        }
        Ok(Simulation::new(
            self.world,
            self.schedules,
            self.stages,
            self.components,
        ))
    }

    /// Every field a pair term reads must be provided; a density-pass term cannot read what
    /// a field term of the force stage computes (its pass runs later, in the force set).
    fn check_pair_term_reads(&self) -> Result<(), BuildError> {
        let fields = self.fields();
        let computed: Vec<&'static str> = self
            .world
            .get_resource::<crate::field_pass::FieldTerms<V>>()
            .map(|t| t.pending_force_writes())
            .unwrap_or_default();
        let terms = self.world.resource::<PairTerms<V>>();
        for pass in 0..2 {
            for (name, reads, _) in terms.access(pass) {
                if let Some(r) = reads.iter().find(|r| !fields.provides(r)) {
                    return Err(BuildError::MissingField {
                        field: r.to_string(),
                        reader: name,
                    });
                }
                if let Some(r) = reads.iter().find(|r| pass == 0 && computed.contains(r)) {
                    return Err(BuildError::DataFlow(format!(
                        "the density pair term {name} reads `{r}`, which a field term computes later in the step (in the Forces set); add the pair term to the Forces stage, or give the field term the Density stage (`FieldTerm::stage`)"
                    )));
                }
            }
        }
        Ok(())
    }

    /// Records an error for every block value of a field that no model declares, and for one
    /// with the wrong number of components.
    fn check_block_fields(&mut self) {
        let fields = self
            .world
            .get_resource::<crate::field::Fields>()
            .cloned()
            .unwrap_or_default();
        let declared: Vec<&str> = fields.specs().iter().map(|s| s.name).collect();
        for f in &self.block_fields {
            let block = f.block;
            match fields.get(&f.name) {
                None => self.errors.push(format!(
                    "blocks[{block}].fields: no model of this scene declares a field `{}`; declared fields: {}",
                    f.name,
                    if declared.is_empty() { "none".to_string() } else { declared.join(", ") }
                )),
                Some(spec) => {
                    let expected = spec.initial.len();
                    if f.value.len() != expected {
                        self.errors.push(format!(
                            "blocks[{block}].fields.{}: {} value(s) given; the {} field `{}` takes {expected}",
                            f.name,
                            f.value.len(),
                            spec.kind.label(),
                            f.name
                        ));
                    }
                }
            }
        }
    }
}
