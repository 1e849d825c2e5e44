//! Contiguous, cell-sorted particle arrays for the pair loops, and the systems that copy
//! components into them (gather) and back (scatter).
//!
//! Entities are the unit of authoring; the pair loops need contiguous data. At the start of a
//! step [`gather`] copies every particle's components into [`Particles`] at the index its
//! [`ArrayIndex`] names (fluid first, then walls). All evaluations and integrator stages of the step
//! work on these arrays in parallel. At the end [`scatter`] copies the state back into the
//! components, so that they hold the state after every step. Every [`RESORT_INTERVAL`] steps
//! it also re-sorts the arrays in place by grid cell and rewrites each [`ArrayIndex`] to match,
//! which keeps neighbours close in memory (particles move a small fraction of a cell per
//! step, so the order stays close to sorted in between).
//!
//! The rates of the last evaluation (`acc`, `drho`) live in the arrays only (they are not
//! components): they move with their particles at a re-sort, when particles come and go, and
//! are saved in checkpoints by index.
//!
//! The gather has work only when the components can differ from the arrays: after
//! [`Simulation::world_mut`](crate::simulation::Simulation::world_mut) or a restore, and at
//! every step when some system other than these two may write a particle component, spawn or
//! despawn entities, or take the whole world ([`ComponentSync`], decided from the systems'
//! declared access). Otherwise the arrays already hold the state and the gather returns at
//! once. Both are O(N), against the O(N K) pair work.

use crate::clock::SimClock;
use crate::components::*;
use crate::field::{Column, FieldColumns, FieldType};
use crate::material::MaterialId;
use crate::neighbours::NeighbourGrid;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use rayon::prelude::*;

/// The particle state of the current step in contiguous arrays: fluid particles at
/// `0..n_fluid`, walls at `n_fluid..len()`.
#[derive(Resource, Debug, Default)]
pub struct Particles<V: Vector> {
    /// Number of fluid particles (they come first).
    pub n_fluid: usize,
    /// Positions.
    pub pos: Vec<V>,
    /// Velocities.
    pub vel: Vec<V>,
    /// Accelerations of the fluid particles (`n_fluid` long).
    pub acc: Vec<V>,
    /// Masses.
    pub mass: Vec<f64>,
    /// Densities.
    pub rho: Vec<f64>,
    /// Pressures.
    pub p: Vec<f64>,
    /// Density rates; empty unless the density model integrates the continuity equation.
    pub drho: Vec<f64>,
    /// Material of each particle; empty unless the simulation has several materials (then
    /// walls are material 0).
    pub material: Vec<u16>,
    /// Stable particle ids.
    pub id: Vec<u32>,
    /// Whether `drho` is in use.
    pub density_rate: bool,
    /// Whether `material` is in use.
    pub several_materials: bool,
    /// The columns of the fields the models declared ([`field`](crate::field)); none
    /// unless a model declares one.
    pub fields: FieldColumns<V>,
    /// The field column shown to the pair terms as every particle's velocity, while a
    /// boundary model shows one ([`show_velocity`](Particles::show_velocity)).
    shown_vel: Option<Column<V>>,
    ranks: Vec<u32>,
    counts: Vec<u32>,
    /// One bit per slot: taken by a particle in this gather (checks that slots are a
    /// permutation).
    taken: Vec<u64>,
}

impl<V: Vector> Particles<V> {
    /// Number of particles, fluid and wall.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Whether index `i` is a fluid particle.
    #[inline(always)]
    pub fn is_fluid(&self, i: usize) -> bool {
        i < self.n_fluid
    }

    /// The material index of particle `i` (0 when there is a single material).
    #[inline(always)]
    pub fn material_of(&self, i: usize) -> usize {
        if self.material.is_empty() {
            0
        } else {
            self.material[i] as usize
        }
    }

    /// The column of a declared field (see [`field`](crate::field)).
    #[inline(always)]
    pub fn field<T: FieldType<V>>(&self, c: Column<T>) -> &[T] {
        &T::columns(&self.fields)[c.index()]
    }

    /// The column of a declared field, mutably.
    #[inline(always)]
    pub fn field_mut<T: FieldType<V>>(&mut self, c: Column<T>) -> &mut [T] {
        &mut T::columns_mut(&mut self.fields)[c.index()]
    }

    /// The velocities the pair terms see (`v_b` of `v_ab`, and [`Neighbour::vr`]): `vel`,
    /// or the field column a boundary model shows in its place from its
    /// [`Boundaries`](crate::schedule::SphSet::Boundaries) system to its
    /// [`Constraints`](crate::schedule::SphSet::Constraints) system (the ghost velocities
    /// that generalised walls show the fluid, Adami et al. 2012, eq. 22-23).
    ///
    /// [`Neighbour::vr`]: crate::interaction::Neighbour::vr
    #[inline(always)]
    pub fn pair_velocity(&self) -> &[V] {
        match self.shown_vel {
            Some(c) => self.field(c),
            None => &self.vel,
        }
    }

    /// Shows the pair terms the vector field column `c` as every particle's velocity
    /// (see [`pair_velocity`](Particles::pair_velocity)) until
    /// [`show_own_velocity`](Particles::show_own_velocity). The column must hold each fluid
    /// particle's own velocity: only the walls' entries may differ. `vel` keeps every
    /// particle's own velocity throughout.
    pub fn show_velocity(&mut self, c: Column<V>) {
        self.shown_vel = Some(c);
    }

    /// Shows the pair terms the particles' own velocities `vel` again.
    pub fn show_own_velocity(&mut self) {
        self.shown_vel = None;
    }

    /// Bytes held by the arrays per particle (capacity, not just length).
    pub fn bytes_per_particle(&self) -> f64 {
        self.columns().iter().map(|(_, b)| b).sum()
    }

    /// The columns in use and the bytes each holds per particle (capacity, not just length);
    /// the re-sort's scratch (ranks, counts, the gather's slot bits) as one entry.
    pub fn columns(&self) -> Vec<(&'static str, f64)> {
        fn bytes<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        let n = self.len().max(1) as f64;
        let all = [
            ("pos", bytes(&self.pos)),
            ("vel", bytes(&self.vel)),
            ("acc", bytes(&self.acc)),
            ("mass", bytes(&self.mass)),
            ("rho", bytes(&self.rho)),
            ("p", bytes(&self.p)),
            ("drho", bytes(&self.drho)),
            ("material", bytes(&self.material)),
            ("id", bytes(&self.id)),
            ("fields", self.fields.bytes()),
            (
                "re-sort scratch",
                bytes(&self.ranks) + bytes(&self.counts) + bytes(&self.taken),
            ),
        ];
        all.into_iter()
            .filter(|(_, b)| *b > 0)
            .map(|(name, b)| (name, b as f64 / n))
            .collect()
    }

    fn resize(&mut self, n: usize, n_fluid: usize) {
        self.n_fluid = n_fluid;
        self.pos.resize(n, V::ZERO);
        self.vel.resize(n, V::ZERO);
        self.acc.resize(n_fluid, V::ZERO);
        self.mass.resize(n, 0.0);
        self.rho.resize(n, 0.0);
        self.p.resize(n, 0.0);
        self.drho.resize(if self.density_rate { n } else { 0 }, 0.0);
        self.material
            .resize(if self.several_materials { n } else { 0 }, 0);
        self.id.resize(n, 0);
        self.fields.resize(n);
        self.ranks.resize(n, 0);
    }

    /// Moves every column's entry `i` to index `rank[i]`, in place: the re-sort's
    /// permutation, applied cycle by cycle (fluid ranks stay in `0..n_fluid`). Leaves `rank`
    /// the identity.
    fn permute(&mut self, rank: &mut [u32]) {
        for i in 0..rank.len() {
            loop {
                let r = rank[i] as usize;
                if r == i {
                    break;
                }
                self.swap(i, r);
                rank.swap(i, r);
            }
        }
    }

    /// Swaps particles `i` and `j` (both fluid or both wall) in every column.
    fn swap(&mut self, i: usize, j: usize) {
        self.pos.swap(i, j);
        self.vel.swap(i, j);
        self.mass.swap(i, j);
        self.rho.swap(i, j);
        self.p.swap(i, j);
        self.id.swap(i, j);
        if i < self.acc.len() {
            self.acc.swap(i, j);
        }
        if !self.drho.is_empty() {
            self.drho.swap(i, j);
        }
        if !self.material.is_empty() {
            self.material.swap(i, j);
        }
        self.fields.swap(i, j);
    }
}

/// The rates (accelerations and density rates) carry across steps: the integrators that
/// kick with the previous step's rates (leapfrog) and the force time-step limit read them.
/// They are saved by index; the saved [`ArrayIndex`]s give each particle's index.
impl<V: Vector> crate::persist::PersistResource for Particles<V> {
    type State = (Vec<V>, Vec<f64>);
    fn state(&self) -> Self::State {
        (self.acc.clone(), self.drho.clone())
    }
    fn restore(&mut self, (acc, drho): Self::State) {
        self.acc = acc;
        self.drho = drho;
    }
}

/// Steps between two re-sorts of the arrays by grid cell: the scatter re-sorts after steps
/// whose number is a multiple of it (and at the initial evaluation), so that a run resumed
/// from a checkpoint re-sorts when the saved one would have.
pub const RESORT_INTERVAL: u64 = 16;

/// When the [`gather`] must copy the components into the arrays (see [the module](self)).
#[derive(Resource, Debug, Clone)]
pub struct ComponentSync {
    /// A system other than the gather and the scatter that may write particle components,
    /// spawn or despawn, or take the whole world (its name): then the gather copies and the
    /// scatter re-sorts at every step.
    pub writer: Option<String>,
    /// Whether the components may differ from the arrays.
    pub(crate) stale: bool,
    /// Whether the last gather copied the components (the field gathers then copy theirs).
    pub(crate) copied: bool,
}

impl Default for ComponentSync {
    fn default() -> Self {
        ComponentSync {
            writer: None,
            stale: true,
            copied: false,
        }
    }
}

impl ComponentSync {
    /// The components may have changed (a user holds the world, or a checkpoint was loaded).
    pub(crate) fn mark_stale(&mut self) {
        self.stale = true;
    }
}

/// The components a gather reads.
pub type GatherQuery<'w, 's, V> = Query<
    'w,
    's,
    (
        Entity,
        &'static mut ArrayIndex,
        &'static ParticleId,
        &'static Position<V>,
        &'static Velocity<V>,
        &'static Mass,
        &'static Density,
        &'static Pressure,
        Option<&'static MaterialId>,
        Has<Fluid>,
    ),
>;

/// Copies components into [`Particles`] at their slots. When particles were added or removed
/// since the last step, slots are reassigned in query order first.
pub fn gather<V: Vector>(
    mut parts: ResMut<Particles<V>>,
    mut sync: ResMut<ComponentSync>,
    mut q: GatherQuery<V>,
) {
    // With a writer the scatter marks the arrays stale at every step.
    sync.copied = sync.stale;
    if !sync.stale {
        return;
    }
    sync.stale = false;
    let p = &mut *parts;
    // One pass in steady state: copy while checking that the slots are still a permutation
    // of the arrays' indices, fluid first.
    let (len, nf) = (p.len(), p.n_fluid);
    p.taken.clear();
    p.taken.resize(len.div_ceil(64), 0);
    let (mut n, mut n_fluid, mut consistent) = (0usize, 0usize, true);
    for item in q.iter() {
        n += 1;
        n_fluid += usize::from(item.9);
        let s = item.1.0 as usize;
        if consistent {
            let bit = 1u64 << (s % 64);
            consistent = s < len && (s < nf) == item.9 && p.taken[s / 64] & bit == 0;
            if consistent {
                p.taken[s / 64] |= bit;
                copy_in(p, s, item);
            }
        }
    }
    if consistent && n == len && n_fluid == nf {
        return;
    }
    // Fluid first, then walls, each in the order of their previous slots (new particles
    // last, by id): an order of the components alone, not of the ECS storage, so a
    // simulation restored from a checkpoint lays its arrays out as the saved one did.
    let mut order: Vec<(bool, u32, u32, Entity)> = q
        .iter()
        .map(|(e, slot, id, .., fluid)| (!fluid, slot.0, id.0, e))
        .collect();
    order.sort_unstable();
    // The rates move with their particles. A new particle (no valid previous slot) starts
    // from zero rates; of two particles claiming one slot, the first in this order keeps them.
    let (acc, drho) = (std::mem::take(&mut p.acc), std::mem::take(&mut p.drho));
    p.resize(n, n_fluid);
    let mut previous = None;
    for (s, &(wall, old, _, e)) in order.iter().enumerate() {
        q.get_mut(e).expect("the entity was just queried").1.0 = s as u32;
        let o = old as usize;
        let own = previous != Some((wall, old)) && (wall != (o < acc.len()));
        previous = Some((wall, old));
        if own && !wall {
            p.acc[s] = acc[o];
        }
        if own && p.density_rate && o < drho.len() {
            p.drho[s] = drho[o];
        }
    }
    for item in q.iter() {
        copy_in(p, item.1.0 as usize, item);
    }
}

/// What one particle of a [`GatherQuery`] reads.
type GatherItem<'a, V> = (
    Entity,
    &'a ArrayIndex,
    &'a ParticleId,
    &'a Position<V>,
    &'a Velocity<V>,
    &'a Mass,
    &'a Density,
    &'a Pressure,
    Option<&'a MaterialId>,
    bool,
);

/// Copies one particle's components into slot `s`.
#[inline(always)]
fn copy_in<V: Vector>(
    p: &mut Particles<V>,
    s: usize,
    (_, _, id, x, v, m, rho, pressure, material, _): GatherItem<'_, V>,
) {
    p.id[s] = id.0;
    p.pos[s] = x.0;
    p.vel[s] = v.0;
    p.mass[s] = m.0;
    p.rho[s] = rho.0;
    p.p[s] = pressure.0;
    if p.several_materials {
        p.material[s] = material.map_or(0, |m| m.0);
    }
}

/// The components a scatter writes.
pub type ScatterQuery<'w, 's, V> = Query<
    'w,
    's,
    (
        &'static mut ArrayIndex,
        &'static mut Position<V>,
        &'static mut Velocity<V>,
        &'static mut Density,
        &'static mut Pressure,
    ),
>;

/// Copies [`Particles`] back into components; every [`RESORT_INTERVAL`] steps also sorts the
/// arrays by grid cell (the cells of the last neighbour search) and gives each particle its
/// new slot.
///
/// The components are reached table by table as slices (bevy's contiguous iteration), so
/// the copy runs on every thread. Change ticks are not set: the components mirror the
/// arrays, and nothing in the workspace watches them.
pub fn scatter<V: Vector>(
    mut parts: ResMut<Particles<V>>,
    grid: Res<NeighbourGrid<V>>,
    clock: Res<SimClock>,
    mut sync: ResMut<ComponentSync>,
    mut q: ScatterQuery<V>,
) {
    let p = &mut *parts;
    // A writer may change the components after this: the next gather reads them back.
    sync.stale |= sync.writer.is_some();
    let resort = clock.step.is_multiple_of(RESORT_INTERVAL);
    let mut ranks = std::mem::take(&mut p.ranks);
    if resort {
        let n = p.len();
        ranks.resize(n, 0);
        if !grid.ranks_by_cell(p.n_fluid, &mut ranks) {
            grid.sort_ranks(&p.pos, 0..p.n_fluid, &mut p.counts, &mut ranks);
            grid.sort_ranks(&p.pos, p.n_fluid..n, &mut p.counts, &mut ranks);
        }
    }
    let (arrays, new_slot) = (&*p, resort.then_some(&ranks[..]));
    let tables = q
        .contiguous_iter_mut()
        .expect("particle components are stored in tables");
    // Chunks of plain loops (a zip of five parallel iterators costs twice the instructions).
    const CHUNK: usize = 2048;
    for (mut slot, mut x, mut v, mut rho, mut pressure) in tables {
        (
            slot.bypass_change_detection().par_chunks_mut(CHUNK),
            x.bypass_change_detection().par_chunks_mut(CHUNK),
            v.bypass_change_detection().par_chunks_mut(CHUNK),
            rho.bypass_change_detection().par_chunks_mut(CHUNK),
            pressure.bypass_change_detection().par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .for_each(|(slot, x, v, rho, pressure)| {
                let components = x.iter_mut().zip(v).zip(rho).zip(pressure);
                for (slot, (((x, v), rho), pressure)) in slot.iter_mut().zip(components) {
                    let s = slot.0 as usize;
                    x.0 = arrays.pos[s];
                    v.0 = arrays.vel[s];
                    rho.0 = arrays.rho[s];
                    pressure.0 = arrays.p[s];
                    if let Some(rank) = new_slot {
                        slot.0 = rank[s];
                    }
                }
            });
    }
    if resort {
        p.permute(&mut ranks);
    }
    p.ranks = ranks;
}

/// Rebuilds the cell grid on the current positions and zeroes the rate accumulators.
///
/// The zeroing runs on another worker beside the build's counting sort, which is serial.
pub fn build_neighbours<V: Vector>(
    mut parts: ResMut<Particles<V>>,
    mut grid: ResMut<NeighbourGrid<V>>,
) {
    let p = &mut *parts;
    let (pos, acc, drho) = (&p.pos, &mut p.acc, &mut p.drho);
    grid.build_beside(pos, || {
        acc.fill(V::ZERO);
        drho.fill(0.0);
    });
}

/// Rebuilds the [`crate::neighbours::NeighbourList`] of the current evaluation.
pub fn build_neighbour_list<V: Vector, K: crate::kernel::KernelShape>(
    parts: Res<Particles<V>>,
    grid: Res<NeighbourGrid<V>>,
    kernel: Res<crate::kernel::Kernel<K>>,
    mut list: ResMut<crate::neighbours::NeighbourList>,
) {
    list.build(&grid, &kernel, &parts.pos);
}

/// Moves every particle that left the period through one side back in at the other.
pub fn wrap_periodic<V: Vector>(mut parts: ResMut<Particles<V>>, grid: Res<NeighbourGrid<V>>) {
    let per = grid.periodicity();
    parts
        .pos
        .par_iter_mut()
        .with_min_len(1024)
        .for_each(|x| *x = per.wrap(*x));
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn a_re_sort_moves_every_column_with_its_particle() {
        let (n, nf) = (10, 6);
        let mut p = Particles::<DVec2> {
            density_rate: true,
            several_materials: true,
            ..Default::default()
        };
        p.resize(n, nf);
        for i in 0..n {
            let x = i as f64;
            (p.pos[i], p.vel[i]) = (DVec2::splat(x), DVec2::splat(-x));
            (p.mass[i], p.rho[i], p.p[i], p.drho[i]) = (x + 0.1, x + 0.2, x + 0.3, x + 0.4);
            (p.id[i], p.material[i]) = (100 + i as u32, i as u16);
            if i < nf {
                p.acc[i] = DVec2::new(x, 2.0 * x);
            }
        }
        // Fluid ranks within 0..6 (two cycles and a fixed point), walls within 6..10.
        let rank: [u32; 10] = [2, 0, 1, 3, 5, 4, 9, 6, 7, 8];
        p.permute(&mut rank.clone());
        for (i, &r) in rank.iter().enumerate() {
            let (r, x) = (r as usize, i as f64);
            assert_eq!((p.pos[r], p.vel[r]), (DVec2::splat(x), DVec2::splat(-x)));
            assert_eq!((p.mass[r], p.rho[r], p.p[r]), (x + 0.1, x + 0.2, x + 0.3));
            assert_eq!(
                (p.drho[r], p.id[r], p.material[r]),
                (x + 0.4, 100 + i as u32, i as u16)
            );
            if i < nf {
                assert_eq!(p.acc[r], DVec2::new(x, 2.0 * x), "particle {i}");
            }
        }
    }
}
