//! A built simulation: the world and its four phase schedules, stepped headless.

use crate::checkpoint::{Checkpoint, CheckpointError};
use crate::clock::SimClock;
use crate::components::ComponentRecord;
use crate::components::*;
use crate::diagnostics::{Divergence, RunStatus};
use crate::material::MaterialId;
use crate::particles::{ComponentSync, Particles, gather};
use crate::schedule::{Phase, PhaseSchedules, SphSet, StageTimes};
use crate::timestep::{Landing, Landmarks};
use crate::type_name::short_type_name;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use bevy_ecs::system::{RunSystemOnce, ScheduleSystem};

/// Number of evaluations (integrator stages) per step, for systems that act once a step.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq)]
pub struct StageCount(pub usize);

/// A simulation ready to step.
///
/// Built by [`SimBuilder::finish`](crate::builder::SimBuilder::finish); `sph-models`' crate
/// documentation builds and steps one in code.
pub struct Simulation<V: Vector> {
    world: World,
    schedules: PhaseSchedules,
    stages: usize,
    components: Vec<ComponentRecord>,
    initialized: bool,
    /// Whether [`ComponentSync::writer`] is up to date with the schedules.
    writers_known: bool,
    phase_seconds: [f64; 4],
    _v: std::marker::PhantomData<V>,
}

impl<V: Vector> Simulation<V> {
    pub(crate) fn new(
        mut world: World,
        schedules: PhaseSchedules,
        stages: usize,
        components: Vec<ComponentRecord>,
    ) -> Self {
        world.insert_resource(StageCount(stages));
        world.init_resource::<StageTimes>();
        Simulation {
            world,
            schedules,
            stages,
            components,
            initialized: false,
            writers_known: false,
            phase_seconds: [0.0; 4],
            _v: Default::default(),
        }
    }

    /// The world: entities, components and resources.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The world, mutably (custom queries, spawning particles between steps). The next step
    /// reads every particle's components back into the arrays, so changes made here count.
    pub fn world_mut(&mut self) -> &mut World {
        self.mark_components_changed();
        &mut self.world
    }

    /// Makes the next step read every particle's components back into the arrays.
    fn mark_components_changed(&mut self) {
        if let Some(mut sync) = self.world.get_resource_mut::<ComponentSync>() {
            sync.mark_stale();
        }
    }

    /// The first system, other than the gather and the scatter, that may write a particle
    /// component, spawn or despawn entities (deferred commands) or take the whole world, by
    /// its declared access; the gather then reads the components back at every step (see
    /// [`particles`](crate::particles)).
    pub fn component_writer(&mut self) -> Option<String> {
        let w = &self.world;
        let ids: Vec<_> = [
            w.component_id::<Position<V>>(),
            w.component_id::<Velocity<V>>(),
            w.component_id::<Mass>(),
            w.component_id::<Density>(),
            w.component_id::<Pressure>(),
            w.component_id::<ParticleId>(),
            w.component_id::<ArrayIndex>(),
            w.component_id::<MaterialId>(),
            w.component_id::<Fluid>(),
        ]
        .into_iter()
        .flatten()
        .chain(
            w.get_resource::<crate::field::Fields>()
                .into_iter()
                .flat_map(|f| f.component_ids()),
        )
        .collect();
        for phase in Phase::ALL {
            let schedule = self.schedules.get_mut(phase);
            schedule
                .initialize(&mut self.world)
                .expect("schedule builds");
            let Ok(systems) = schedule.systems_with_access() else {
                continue;
            };
            for (_, system) in systems {
                let name = short_type_name(&system.system().name().to_string());
                if name.starts_with("gather<")
                    || name.starts_with("scatter<")
                    || crate::field_sync::is_field_sync(&name)
                {
                    continue;
                }
                let access = system.access();
                let set = access.to_filtered_access_set();
                let combined = set.combined_access();
                if access.is_exclusive()
                    || system.system().has_deferred()
                    || combined.has_write_all()
                    || ids.iter().any(|&id| combined.has_write(id))
                {
                    return Some(name);
                }
            }
        }
        None
    }

    /// Brings [`ComponentSync::writer`] up to date with the schedules.
    fn find_component_writers(&mut self) {
        if !self.writers_known {
            self.writers_known = true;
            let writer = self.component_writer();
            self.world.resource_mut::<ComponentSync>().writer = writer;
        }
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.world.resource::<SimClock>().time
    }

    /// Steps done.
    pub fn steps(&self) -> u64 {
        self.world.resource::<SimClock>().step
    }

    /// Force evaluations per step.
    pub fn stages(&self) -> usize {
        self.stages
    }

    /// Components per particle kind.
    pub fn components(&self) -> &[ComponentRecord] {
        &self.components
    }

    /// Adds systems to a set, after the systems already there.
    pub fn add_systems<M>(
        &mut self,
        set: SphSet,
        systems: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) {
        self.schedules.add(set, systems);
        self.writers_known = false;
    }

    fn run(&mut self, phase: Phase) {
        let start = std::time::Instant::now();
        self.schedules.run(phase, &mut self.world);
        self.world.resource_mut::<StageTimes>().close();
        self.phase_seconds[phase as usize] += start.elapsed().as_secs_f64();
    }

    /// Wall seconds spent in each phase so far (Begin, Evaluate, Integrate, End).
    pub fn phase_seconds(&self) -> [(Phase, f64); 4] {
        [0, 1, 2, 3].map(|i| (Phase::ALL[i], self.phase_seconds[i]))
    }

    /// Wall seconds spent in each set so far.
    pub fn stage_times(&self) -> &StageTimes {
        self.world.resource::<StageTimes>()
    }

    fn status(&self) -> Result<(), Divergence> {
        match &self.world.resource::<RunStatus>().diverged {
            Some(d) => Err(d.clone()),
            None => Ok(()),
        }
    }

    /// Evaluates densities, pressures and forces of the initial state and runs the end of
    /// step (diagnostics, scatter, outputs at t = 0). Called by the first [`Self::step`].
    pub fn initialize(&mut self) -> Result<(), Divergence> {
        if self.initialized {
            return Ok(());
        }
        self.initialized = true;
        self.find_component_writers();
        self.world
            .run_system_once(gather::<V>)
            .expect("the gather system is valid");
        let field_gathers = self
            .world
            .get_resource::<crate::field_sync::FieldGathers>()
            .cloned();
        for gather_field in field_gathers.iter().flat_map(|g| g.0.iter()) {
            gather_field(&mut self.world);
        }
        self.run(Phase::Evaluate);
        self.run(Phase::End);
        self.status()
    }

    /// Advances one step: gather, time step, the integrator's stages (each an evaluation and
    /// an update), then diagnostics, scatter and outputs.
    pub fn step(&mut self) -> Result<(), Divergence> {
        self.initialize()?;
        self.status()?;
        self.find_component_writers();
        crate::workers::with_workers_awake(|| self.run_step());
        self.status()
    }

    /// The phases of one step.
    fn run_step(&mut self) {
        self.run(Phase::Begin);
        for stage in 0..self.stages {
            self.world.resource_mut::<SimClock>().stage = stage;
            self.run(Phase::Evaluate);
            self.run(Phase::Integrate);
        }
        {
            let landing = self.world.resource::<Landing>().0;
            let mut clock = self.world.resource_mut::<SimClock>();
            clock.previous = Some(clock.time);
            clock.time = landing.unwrap_or(clock.time + clock.dt);
            clock.step += 1;
            clock.stage = 0;
        }
        self.run(Phase::End);
    }

    /// The state carried to the next step (see [`checkpoint`](crate::checkpoint)).
    pub fn checkpoint(&mut self) -> Result<Checkpoint, CheckpointError> {
        crate::checkpoint::save(&mut self.world)
    }

    /// Takes the state of `checkpoint` into this freshly built simulation of the same scene;
    /// the next [`Self::step`] continues exactly where the saved run would have.
    pub fn restore(&mut self, checkpoint: &Checkpoint) -> Result<(), CheckpointError> {
        crate::checkpoint::restore(&mut self.world, checkpoint)?;
        self.mark_components_changed();
        self.initialized = true;
        Ok(())
    }

    /// Whether the simulated time has reached `t_end`.
    pub fn reached(&self, t_end: f64) -> bool {
        self.time() >= t_end * (1.0 - 1e-12)
    }

    /// One step, shortened if needed so as to land on `t_end` rather than pass it.
    pub fn step_towards(&mut self, t_end: f64) -> Result<(), Divergence> {
        self.world.resource_mut::<Landmarks>().end = Some(t_end);
        let result = self.step();
        self.world.resource_mut::<Landmarks>().end = None;
        result
    }

    /// Steps until the simulated time reaches `t_end` (the last step is shortened to land on
    /// it), calling `after_step` after each step.
    pub fn run_until(
        &mut self,
        t_end: f64,
        mut after_step: impl FnMut(&World),
    ) -> Result<(), Divergence> {
        self.initialize()?;
        while !self.reached(t_end) {
            self.step_towards(t_end)?;
            after_step(&self.world);
        }
        Ok(())
    }

    /// The systems of each phase in execution order, with short type names.
    pub fn schedule_listing(&mut self) -> Vec<(Phase, String)> {
        let mut out = Vec::new();
        for phase in Phase::ALL {
            let schedule = self.schedules.get_mut(phase);
            schedule
                .initialize(&mut self.world)
                .expect("schedule builds");
            if let Ok(systems) = schedule.systems() {
                for (_, system) in systems {
                    let name = short_type_name(&system.name().to_string());
                    if !crate::schedule::is_stage_mark(&name) {
                        out.push((phase, name));
                    }
                }
            }
        }
        // Each pair pass lists its terms and how it sweeps.
        let terms = self.world.resource::<crate::interaction::PairTerms<V>>();
        let periodic = self
            .world
            .resource::<crate::neighbours::NeighbourGrid<V>>()
            .periodicity()
            .any();
        for (_, name) in &mut out {
            if name.starts_with("pair_pass<") {
                let pass = usize::from(name.ends_with("1>"));
                let sweep = if terms.pair_once_allowed() && !periodic {
                    "each pair once"
                } else {
                    "all neighbours of each particle"
                };
                *name = format!("{name}: {} ({sweep})", terms.names(pass).join(", "));
            }
        }
        out
    }

    /// The data flow of the models, for `sph inspect`: the declared fields, the field passes
    /// in order with what each term reads and writes, the pair passes' terms with theirs,
    /// and every declared access of a model's systems.
    pub fn data_flow(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(fields) = self.world.get_resource::<crate::field::Fields>() {
            for f in fields.specs() {
                out.push(format!(
                    "field {} ({}{}; declared by {})",
                    f.name,
                    f.kind.label(),
                    if f.output { ", in frames" } else { "" },
                    f.declared_by.join(", ")
                ));
            }
        }
        if let Some(terms) = self
            .world
            .get_resource::<crate::field_pass::FieldTerms<V>>()
        {
            for (i, pass) in terms.listing().iter().enumerate() {
                out.push(format!(
                    "field pass {} (Forces, before the pair pass):",
                    i + 1
                ));
                for (name, reads, writes) in pass {
                    out.push(format!(
                        "  {name}: reads {}; writes {writes}",
                        reads.join(", ")
                    ));
                }
            }
        }
        let pair = self.world.resource::<crate::interaction::PairTerms<V>>();
        for (pass, set) in [(0, "Density"), (1, "Forces")] {
            let access = pair.access(pass);
            if !access.is_empty() {
                out.push(format!("pair pass ({set}):"));
            }
            for (name, reads, writes) in access {
                let list = |v: &[&str]| {
                    if v.is_empty() {
                        "(not declared)".to_string()
                    } else {
                        v.join(", ")
                    }
                };
                out.push(format!(
                    "  {name}: reads {}; adds to {}",
                    list(&reads),
                    list(&writes)
                ));
            }
        }
        if let Some(flow) = self.world.get_resource::<crate::data_flow::DataFlow>() {
            for a in &flow.0 {
                let list = |v: &[String]| {
                    if v.is_empty() {
                        "nothing".to_string()
                    } else {
                        v.join(", ")
                    }
                };
                out.push(format!(
                    "{} ({:?}): reads {}; writes {}",
                    a.model,
                    a.set,
                    list(&a.reads),
                    list(&a.writes)
                ));
            }
        }
        out
    }

    /// Bytes per particle: the components each kind carries, weighted by the particle
    /// counts, plus the contiguous arrays (see [`Self::component_bytes_per_particle`]).
    pub fn bytes_per_particle(&self) -> f64 {
        self.component_bytes_per_particle()
            + self.world.resource::<Particles<V>>().bytes_per_particle()
    }

    /// The columns of the contiguous arrays and the bytes each holds per particle
    /// ([`Particles::columns`]).
    pub fn array_columns(&self) -> Vec<(&'static str, f64)> {
        self.world.resource::<Particles<V>>().columns()
    }

    /// Bytes per particle held in components: the components each kind carries, weighted by
    /// the particle counts.
    pub fn component_bytes_per_particle(&self) -> f64 {
        let parts = self.world.resource::<Particles<V>>();
        let (n, nf) = (parts.len().max(1) as f64, parts.n_fluid as f64);
        self.components
            .iter()
            .map(|c| {
                c.bytes as f64
                    * (if c.fluid { nf } else { 0.0 } + if c.wall { n - nf } else { 0.0 })
            })
            .sum::<f64>()
            / n
    }
}
