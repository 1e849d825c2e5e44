//! The pair pass: every pair term of an evaluation summed in one sweep over each particle's
//! neighbours.
//!
//! The continuity equation, the pressure gradient and the viscosities are sums over the
//! neighbours `b` of a particle `a` of terms in `r_ab = x_a - x_b` and the kernel gradient
//! `grad_a W_ab = F_ab r_ab`, `F_ab = (dW/dr)(r_ab) / r_ab`. Run as separate systems, each
//! would search (or read a stored list of) the neighbours again. The pass instead finds the
//! neighbours of `a` once on the [`NeighbourGrid`], with `r_ab`, `r_ab^2` and `F_ab`, into a
//! small buffer that stays in cache, and hands that run to every registered [`PairTerm`] in
//! turn (the fused interaction loop of DualSPHysics, Dominguez et al. 2022, sec. 3, with
//! plug-in terms). Built-in and user terms take the same path:
//! [`SimBuilder::add_pair_term`](crate::builder::SimBuilder::add_pair_term).
//!
//! Terms read the state at the start of the evaluation and add to `a`'s acceleration and
//! density rate; the pass adds the sums to [`Particles::acc`] and [`Particles::drho`] after
//! the sweep, so terms see no partial results. Each particle visits its neighbours in the
//! grid's fixed order, so the sums are bit-identical for any number of threads. Buffers keep
//! their capacity from step to step: the pass allocates nothing in steady state.

use crate::kernel::{Kernel, KernelShape};
use crate::neighbours::NeighbourGrid;
use crate::particles::Particles;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use rayon::prelude::*;

/// One neighbour `b` of the particle being summed.
#[derive(Clone, Copy, Debug)]
pub struct Neighbour<V: Vector> {
    /// Its index in [`Particles`].
    pub b: usize,
    /// `r_ab = x_a - x_b` (the nearest image across periodic seams).
    pub r: V,
    /// `|r_ab|^2`.
    pub r2: f64,
    /// The kernel gradient factor `F_ab = (dW/dr) / r_ab`, so that `grad_a W_ab = F_ab r_ab`
    /// (zero for coincident particles).
    pub f: f64,
    /// `1 / (r_ab^2 + eta^2)`, `eta^2 = 0.01 h^2`: the regularised inverse square distance of
    /// the viscosity and density-diffusion terms (Monaghan 1992, eq. 4.2).
    pub inv_r2: f64,
}

impl<V: Vector> Default for Neighbour<V> {
    fn default() -> Self {
        Neighbour {
            b: 0,
            r: V::ZERO,
            r2: 0.0,
            f: 0.0,
            inv_r2: 0.0,
        }
    }
}

/// What the terms add to one particle.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairSum<V: Vector> {
    /// Acceleration (used for fluid particles only).
    pub acc: V,
    /// Density rate (used when the simulation integrates density).
    pub drho: f64,
}

/// A sum over neighbours, evaluated in the [pair pass](self).
///
/// ```
/// use glam::DVec2;
/// use sph_core::interaction::{Neighbour, PairSum, PairTerm};
/// use sph_core::particles::Particles;
///
/// /// A spring pulling each fluid particle towards its neighbours, `k sum_b -r_ab`.
/// struct Cohesion { k: f64 }
///
/// impl PairTerm<DVec2> for Cohesion {
///     fn add(&self, parts: &Particles<DVec2>, a: usize, nbrs: &[Neighbour<DVec2>], sum: &mut PairSum<DVec2>) {
///         if parts.is_fluid(a) {
///             sum.acc -= nbrs.iter().map(|n| n.r).sum::<DVec2>() * self.k;
///         }
///     }
/// }
/// ```
pub trait PairTerm<V: Vector>: Send + Sync + 'static {
    /// The name `sph inspect` lists under the pass (default: the type's short name).
    fn name(&self) -> String {
        crate::simulation::short_type_name(std::any::type_name::<Self>())
    }

    /// Called once per evaluation before the sweep, with exclusive access to the term: the
    /// place to compute per-particle factors (into buffers the term keeps).
    fn prepare(&mut self, _parts: &Particles<V>) {}

    /// Adds the contribution of the neighbours `nbrs` (all of them, in the grid's order) to
    /// particle `a` (fluid or wall) into `sum`.
    fn add(&self, parts: &Particles<V>, a: usize, nbrs: &[Neighbour<V>], sum: &mut PairSum<V>);
}

/// The set whose pass evaluates a term.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PairStage {
    /// With the density ([`SphSet::Density`](crate::schedule::SphSet::Density)): density
    /// rates, which the equation of state does not read.
    Density = 0,
    /// With the forces ([`SphSet::Forces`](crate::schedule::SphSet::Forces)), after the
    /// equation of state and the wall models.
    Forces = 1,
}

/// The terms of the two passes, each in the order they were added.
///
/// When no system sits in the [`Boundaries`](crate::schedule::SphSet::Boundaries) set, the
/// density terms join the force pass (ahead of the force terms) and one sweep does both:
/// they read positions, velocities and densities, which nothing between the two sets changes
/// (the equation of state writes only pressures). With a wall model there, the density
/// terms keep their own pass, before the wall state is set.
#[derive(Resource, Default)]
pub struct PairTerms<V: Vector> {
    passes: [Vec<Box<dyn PairTerm<V>>>; 2],
    blocks: Vec<Block<V>>,
}

impl<V: Vector> PairTerms<V> {
    /// Adds a term to the pass of `stage`, after those already there.
    pub fn push(&mut self, stage: PairStage, term: impl PairTerm<V>) {
        self.passes[stage as usize].push(Box::new(term));
    }

    /// Number of terms in the pass of `stage`.
    pub fn count(&self, stage: PairStage) -> usize {
        self.passes[stage as usize].len()
    }

    /// The names of the terms of pass `pass` (0: density, 1: forces), in order.
    pub fn names(&self, pass: usize) -> Vec<String> {
        self.passes[pass].iter().map(|t| t.name()).collect()
    }

    /// Moves the density terms to the front of the force pass.
    pub(crate) fn merge(&mut self) {
        let density = std::mem::take(&mut self.passes[0]);
        self.passes[1].splice(0..0, density);
    }
}

/// Particles per block of the sweep (a unit of parallel work).
const BLOCK: usize = 256;

#[derive(Default)]
struct Block<V: Vector> {
    /// The neighbours of the particle being summed, at the front; never shrinks.
    nbrs: Vec<Neighbour<V>>,
    sums: Vec<PairSum<V>>,
}

impl<V: Vector> Block<V> {
    /// Puts the neighbours of `a` (index, `r_ab`, `r_ab^2`) at the front of `nbrs` and
    /// returns their number. Candidates are written unconditionally and kept by advancing
    /// the count, without a branch on the distance test.
    #[inline(always)]
    fn collect(&mut self, grid: &NeighbourGrid<V>, pos: &[V], a: usize, r2max: f64) -> usize {
        let xa = pos[a];
        let mut count = 0;
        let nbrs = &mut self.nbrs;
        let mut put = |b: usize, r: V, r2: f64| {
            let n = Neighbour {
                b,
                r,
                r2,
                ..Neighbour::default()
            };
            if count < nbrs.len() {
                nbrs[count] = n;
            } else {
                nbrs.push(n);
            }
            count += 1;
        };
        let flat = grid.candidate_runs(xa, |run| {
            for &b in run {
                let b = b as usize;
                let r = xa - pos[b];
                let r2 = r.length_squared();
                if r2 < r2max && b != a {
                    put(b, r, r2);
                }
            }
        });
        if !flat {
            grid.for_each_neighbour(pos, a, &mut put);
        }
        count
    }
}

/// Sums every [`PairTerm`] of pass `PASS` (a [`PairStage`]) over the neighbours of every
/// particle, then adds the sums to the accelerations and density rates.
pub fn pair_pass<V: Vector, K: KernelShape, const PASS: usize>(
    mut parts: ResMut<Particles<V>>,
    mut terms: ResMut<PairTerms<V>>,
    grid: Res<NeighbourGrid<V>>,
    kernel: Res<Kernel<K>>,
) {
    let terms = &mut *terms;
    for t in &mut terms.passes[PASS] {
        t.prepare(&parts);
    }
    let n = parts.len();
    terms.blocks.resize_with(n.div_ceil(BLOCK), Block::default);
    let p = &*parts;
    let list = &terms.passes[PASS];
    let r2max = grid.radius() * grid.radius();
    let eta2 = 0.01 * kernel.h() * kernel.h();
    terms
        .blocks
        .par_iter_mut()
        .enumerate()
        .for_each(|(k, block)| {
            let range = k * BLOCK..((k + 1) * BLOCK).min(n);
            block.sums.clear();
            for a in range {
                let count = block.collect(&grid, &p.pos, a, r2max);
                let nbrs = &mut block.nbrs[..count];
                for n in nbrs.iter_mut() {
                    n.f = kernel.grad_factor(n.r2.sqrt());
                    n.inv_r2 = 1.0 / (n.r2 + eta2);
                }
                let mut sum = PairSum::default();
                for t in list {
                    t.add(p, a, nbrs, &mut sum);
                }
                block.sums.push(sum);
            }
        });
    // Block k holds the sums of particles k BLOCK.., as do the k-th chunks of the arrays
    // (the acceleration array, fluid only, has fewer chunks; zip stops with it).
    let p = &mut *parts;
    let blocks = &terms.blocks;
    p.acc
        .par_chunks_mut(BLOCK)
        .zip(blocks.par_iter())
        .for_each(|(acc, block)| {
            for (a, s) in acc.iter_mut().zip(&block.sums) {
                *a += s.acc;
            }
        });
    p.drho
        .par_chunks_mut(BLOCK)
        .zip(blocks.par_iter())
        .for_each(|(drho, block)| {
            for (d, s) in drho.iter_mut().zip(&block.sums) {
                *d += s.drho;
            }
        });
}
