//! The ordered system sets of one time step and the phases that run them.
//!
//! A step runs four schedules. `Begin` once, then `Evaluate` and `Integrate` once per stage of
//! the integrator (one for Euler and leapfrog, two for the symplectic scheme), then `End`:
//!
//! | phase | sets, in order |
//! |---|---|
//! | Begin | [`Gather`](SphSet::Gather), [`TimeStep`](SphSet::TimeStep), [`ChooseDt`](SphSet::ChooseDt), [`PreStep`](SphSet::PreStep) |
//! | Evaluate | [`Neighbours`](SphSet::Neighbours), [`Density`](SphSet::Density), [`EquationOfState`](SphSet::EquationOfState), [`Boundaries`](SphSet::Boundaries), [`Forces`](SphSet::Forces) |
//! | Integrate | [`Integrate`](SphSet::Integrate), [`Constraints`](SphSet::Constraints) |
//! | End | [`Diagnostics`](SphSet::Diagnostics), [`Scatter`](SphSet::Scatter), [`Output`](SphSet::Output) |
//!
//! Boundaries come before forces (DESIGN.md lists them after): a wall model sets the wall
//! state that the forces read. Systems in one set run in the order the models added them.
//! Scatter and Output are skipped once a step has diverged.

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{ScheduleConfigs, ScheduleLabel, SingleThreadedExecutor};
use bevy_ecs::system::ScheduleSystem;
use std::collections::BTreeMap;

/// A stage of the step. See the module documentation for the order.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SphSet {
    /// Components are copied into the contiguous [`Particles`](crate::particles::Particles) arrays.
    Gather,
    /// Models push their time-step limits into [`DtLimits`](crate::timestep::DtLimits).
    TimeStep,
    /// The step size is chosen from the limits.
    ChooseDt,
    /// Integrator work before the first evaluation (leapfrog's kick and drift).
    PreStep,
    /// The cell grid is rebuilt and the rate accumulators are zeroed.
    Neighbours,
    /// Density (summation), or the density pair pass (continuity) when a wall model sits in
    /// [`Boundaries`](SphSet::Boundaries); otherwise the continuity term runs in the force
    /// pass (see [`PairTerms`](crate::interaction::PairTerms)).
    Density,
    /// Pressure from density.
    EquationOfState,
    /// Wall states that the forces read.
    Boundaries,
    /// Accelerations of fluid particles.
    Forces,
    /// State update by the integrator.
    Integrate,
    /// Corrections after the update (wall density floor, prescribed motion).
    Constraints,
    /// Checks for divergence.
    Diagnostics,
    /// Arrays are copied back into components, re-sorted by cell.
    Scatter,
    /// Probes and files.
    Output,
}

/// The schedule a set belongs to.
#[derive(ScheduleLabel, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Phase {
    /// Once per step, before the evaluations.
    Begin,
    /// Once per integrator stage: neighbours, density, pressure, walls, forces.
    Evaluate,
    /// Once per integrator stage, after its evaluation.
    Integrate,
    /// Once per step, at its end.
    End,
}

impl SphSet {
    /// Every set in execution order.
    pub const ALL: [SphSet; 14] = [
        SphSet::Gather,
        SphSet::TimeStep,
        SphSet::ChooseDt,
        SphSet::PreStep,
        SphSet::Neighbours,
        SphSet::Density,
        SphSet::EquationOfState,
        SphSet::Boundaries,
        SphSet::Forces,
        SphSet::Integrate,
        SphSet::Constraints,
        SphSet::Diagnostics,
        SphSet::Scatter,
        SphSet::Output,
    ];

    /// The phase whose schedule runs this set.
    pub fn phase(self) -> Phase {
        use SphSet::*;
        match self {
            Gather | TimeStep | ChooseDt | PreStep => Phase::Begin,
            Neighbours | Density | EquationOfState | Boundaries | Forces => Phase::Evaluate,
            Integrate | Constraints => Phase::Integrate,
            Diagnostics | Scatter | Output => Phase::End,
        }
    }
}

/// The mark system of `set`: `stage_mark<N>` with `N` its index in [`SphSet::ALL`].
fn stage_mark(set: SphSet) -> ScheduleConfigs<ScheduleSystem> {
    fn mark<const N: usize>(mut t: ResMut<StageTimes>) {
        t.enter(SphSet::ALL[N]);
    }
    macro_rules! by_index {
        ($($n:literal)*) => {
            match set as usize {
                $($n => mark::<$n>.into_configs(),)*
                _ => unreachable!("14 sets"),
            }
        };
    }
    by_index!(0 1 2 3 4 5 6 7 8 9 10 11 12 13)
}

/// Whether a system name is that of a timing mark.
pub(crate) fn is_stage_mark(name: &str) -> bool {
    name.starts_with("mark<")
}

/// The timing mark that runs just before a set.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Mark(SphSet);

/// Wall seconds spent in each set so far, like DualSPHysics' timers: a mark system before
/// every set closes the running interval and opens the set's own, and
/// [`StageTimes::close`] ends the last one when a phase finishes.
#[derive(Resource, Debug, Clone)]
pub struct StageTimes {
    seconds: [f64; SphSet::ALL.len()],
    current: Option<(SphSet, std::time::Instant)>,
}

impl Default for StageTimes {
    fn default() -> Self {
        StageTimes {
            seconds: [0.0; SphSet::ALL.len()],
            current: None,
        }
    }
}

impl StageTimes {
    fn enter(&mut self, set: SphSet) {
        let now = std::time::Instant::now();
        self.close_at(now);
        self.current = Some((set, now));
    }

    fn close_at(&mut self, now: std::time::Instant) {
        if let Some((set, since)) = self.current.take() {
            self.seconds[set as usize] += (now - since).as_secs_f64();
        }
    }

    /// Ends the interval of the set that ran last.
    pub fn close(&mut self) {
        self.close_at(std::time::Instant::now());
    }

    /// Seconds spent in `set`.
    pub fn seconds(&self, set: SphSet) -> f64 {
        self.seconds[set as usize]
    }

    /// The wall time grouped as DualSPHysics reports it: neighbours (grid and list),
    /// density (density and equation of state), boundaries (wall models and constraints),
    /// forces, integration (time step and integrator), output (probes and files), and
    /// the framework's own work (gather, scatter and diagnostics) as `sync`.
    pub fn grouped(&self) -> [(&'static str, f64); 7] {
        use SphSet::*;
        let s = |sets: &[SphSet]| sets.iter().map(|x| self.seconds(*x)).sum::<f64>();
        [
            ("neighbours", s(&[Neighbours])),
            ("density", s(&[Density, EquationOfState])),
            ("boundaries", s(&[Boundaries, Constraints])),
            ("forces", s(&[Forces])),
            ("integration", s(&[TimeStep, ChooseDt, PreStep, Integrate])),
            ("output", s(&[Output])),
            ("sync", s(&[Gather, Scatter, Diagnostics])),
        ]
    }
}

/// One position inside a set: systems added to the same set are chained in insertion order.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Seq(SphSet, usize);

impl Phase {
    /// Every phase in the order a step runs them.
    pub const ALL: [Phase; 4] = [Phase::Begin, Phase::Evaluate, Phase::Integrate, Phase::End];

    fn index(self) -> usize {
        self as usize
    }
}

/// The four single-threaded phase schedules of a simulation (parallelism comes from rayon
/// inside the systems, so bevy's multi-threaded executor would only compete with it).
pub(crate) struct PhaseSchedules {
    schedules: [Schedule; 4],
    seq: BTreeMap<SphSet, usize>,
}

impl PhaseSchedules {
    pub(crate) fn new() -> Self {
        let schedules = Phase::ALL.map(|phase| {
            let mut s = Schedule::new(phase);
            s.set_executor(SingleThreadedExecutor::new());
            let sets: Vec<SphSet> = SphSet::ALL
                .into_iter()
                .filter(|set| set.phase() == phase)
                .collect();
            for w in sets.windows(2) {
                s.configure_sets(w[1].after(w[0]));
            }
            // A timing mark starts each set (see `StageTimes`).
            for set in &sets {
                s.configure_sets(Mark(*set).before(*set));
                s.add_systems(stage_mark(*set).in_set(Mark(*set)));
            }
            for w in sets.windows(2) {
                s.configure_sets(Mark(w[1]).after(w[0]));
            }
            // A diverged state is neither copied back nor written: the world and the output
            // files keep the last good state.
            // Nor is a state evaluated once a check before the pair loops
            // ([`stop_on_crowding`](crate::diagnostics::stop_on_crowding)) has stopped the run.
            if phase == Phase::Evaluate {
                s.configure_sets(
                    (
                        SphSet::Density,
                        SphSet::EquationOfState,
                        SphSet::Boundaries,
                        SphSet::Forces,
                    )
                        .run_if(crate::diagnostics::healthy),
                );
            }
            if phase == Phase::End {
                s.configure_sets(
                    (SphSet::Scatter, SphSet::Output).run_if(crate::diagnostics::healthy),
                );
            }
            s
        });
        PhaseSchedules {
            schedules,
            seq: BTreeMap::new(),
        }
    }

    /// Adds systems to `set`, after every system added to `set` before them.
    pub(crate) fn add<M>(
        &mut self,
        set: SphSet,
        systems: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) {
        let k = self.seq.entry(set).or_insert(0);
        let this = Seq(set, *k);
        *k += 1;
        let schedule = &mut self.schedules[set.phase().index()];
        schedule.configure_sets(this.in_set(set));
        if this.1 > 0 {
            schedule.configure_sets(this.after(Seq(set, this.1 - 1)));
        }
        let configs: ScheduleConfigs<ScheduleSystem> = systems.into_configs();
        schedule.add_systems(configs.in_set(this));
    }

    pub(crate) fn run(&mut self, phase: Phase, world: &mut World) {
        self.schedules[phase.index()].run(world);
    }

    /// Whether any system was added to `set`.
    pub(crate) fn has_systems(&self, set: SphSet) -> bool {
        self.seq.get(&set).is_some_and(|k| *k > 0)
    }

    pub(crate) fn get_mut(&mut self, phase: Phase) -> &mut Schedule {
        &mut self.schedules[phase.index()]
    }
}
