//! Neighbour search on a uniform cell grid, rebuilt at every force evaluation.
//!
//! Cells are half the kernel support wide (or wider when the particle cloud is so spread out
//! that the cell count would exceed a cap), so every neighbour of a particle lies within
//! `reach` cells of its own along each axis (2 for half-support cells: 5 x 5 cells in 2D,
//! half the area of 3 x 3 support-sized cells, so half the candidates to test). The grid
//! covers the bounding box of the particles clipped to the nominal domain; particles outside
//! are clamped into the border cells. Clamping is 1-Lipschitz in every coordinate, so two
//! particles closer than the support stay within reach: nothing is dropped, far-away
//! particles only cost extra distance checks, and [`NeighbourGrid::outside`] counts them.
//!
//! Each particle visits its neighbours in a fixed order (cell by cell, then by index), so sums
//! over neighbours are bit-identical for any number of threads.
//!
//! Along a periodic axis (period `L`, see [`NeighbourGrid::set_periodic`]) the grid spans
//! exactly one period in a whole number of cells, neighbouring cells wrap around the seam, and
//! pair vectors take the nearest image, `r -= L round(r / L)`.

use crate::kernel::{Kernel, KernelShape};
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use rayon::prelude::*;

/// A cell grid over a set of positions, built by a counting sort of particle indices.
#[derive(Resource, Debug, Clone)]
pub struct NeighbourGrid<V: Vector> {
    origin: V,
    inv_cell: [f64; 3],
    dims: [usize; 3],
    /// Cells on each side of a particle's own that can hold its neighbours.
    reach: [usize; 3],
    periodicity: Periodicity,
    /// `cell_start[c]..cell_start[c + 1]` indexes `sorted` for the particles in cell `c`.
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    cell_of: Vec<u32>,
    /// Each particle's place among the particles of its cell (the sort's scratch).
    rank: Vec<u32>,
    /// The most particles in one cell.
    max_in_cell: u32,
    radius: f64,
    domain: Option<(V, V)>,
    outside: usize,
    /// Whether every position of the last build lies within the period along each periodic
    /// axis (its cell before wrapping is its cell): not so for a particle that drifted across
    /// the seam and is not wrapped yet (the leapfrog's drift comes before the wrap).
    in_period: bool,
}

/// Most cells a grid may have per particle before its cells are enlarged.
const MAX_CELLS_PER_PARTICLE: usize = 8;
const MIN_CELL_CAP: usize = 4096;

impl<V: Vector> NeighbourGrid<V> {
    /// An empty grid for interaction radius `radius`, clipped to `domain` (min, max corners)
    /// when one is given.
    pub fn new(radius: f64, domain: Option<(V, V)>) -> Self {
        Self {
            origin: V::ZERO,
            inv_cell: [1.0 / radius; 3],
            dims: [1; 3],
            reach: [1; 3],
            periodicity: Periodicity::default(),
            cell_start: Vec::new(),
            sorted: Vec::new(),
            cell_of: Vec::new(),
            rank: Vec::new(),
            max_in_cell: 0,
            radius,
            domain,
            outside: 0,
            in_period: false,
        }
    }

    /// Particles outside the nominal domain at the last build.
    pub fn outside(&self) -> usize {
        self.outside
    }

    /// Makes `axis` periodic with the period `min..max` (`max - min` must be at least twice
    /// the radius, so that only the nearest image can be a neighbour).
    pub fn set_periodic(&mut self, axis: usize, min: f64, max: f64) {
        assert!(
            max - min >= 2.0 * self.radius,
            "a period shorter than twice the interaction radius"
        );
        self.periodicity.min[axis] = min;
        self.periodicity.length[axis] = max - min;
    }

    /// The periodic axes.
    pub fn periodicity(&self) -> Periodicity {
        self.periodicity
    }

    /// Whether `x` lies in the nominal domain along every axis that is not periodic (always,
    /// without a domain).
    pub fn in_domain(&self, x: V) -> bool {
        self.domain.is_none_or(|(lo, hi)| {
            (0..V::DIM).all(|a| {
                self.periodicity.is_periodic(a) || (x.get(a) >= lo.get(a) && x.get(a) <= hi.get(a))
            })
        })
    }

    /// The nominal domain, for messages.
    pub fn domain_text(&self) -> String {
        match self.domain {
            Some((lo, hi)) => format!(
                "inside the domain {:?} to {:?}",
                lo.to_array3(),
                hi.to_array3()
            ),
            None => "anywhere".into(),
        }
    }

    /// Rebuilds the grid for `pos`. Allocates only when the particle or cell count grows.
    pub fn build(&mut self, pos: &[V]) {
        self.build_beside(pos, || {});
    }

    /// [`Self::build`], running `beside` on another worker while the counting sort, which is
    /// serial, runs on this one.
    pub(crate) fn build_beside(&mut self, pos: &[V], beside: impl FnOnce() + Send) {
        let n = pos.len();
        let (mut lo, mut hi, outside) = self.bounds(pos);
        self.outside = outside;
        let per = self.periodicity;
        let (first, last) = (lo, hi);
        if let Some((dmin, dmax)) = self.domain {
            lo = lo.max(dmin);
            hi = hi.min(dmax);
            // No particle inside the domain along an axis: one layer of cells there.
            for a in 0..V::DIM {
                if hi.get(a) < lo.get(a) {
                    hi.set(a, lo.get(a));
                }
            }
        }
        for a in 0..V::DIM {
            if per.is_periodic(a) {
                lo.set(a, per.min[a]);
                hi.set(a, per.min[a] + per.length[a]);
            }
        }
        let cap = (MAX_CELLS_PER_PARTICLE * n).max(MIN_CELL_CAP);
        // Cells of half the radius: the 5 x 5 cells around a particle cover 50 % less
        // area than 3 x 3 cells of the radius (58 % less volume in 3D), so fewer candidates
        // are tested.
        let mut cell = 0.5 * self.radius;
        // Cells along an axis: a whole number per period on a periodic axis.
        let cells = |a: usize, cell: f64| -> usize {
            if per.is_periodic(a) {
                ((per.length[a] / cell) as usize).max(1)
            } else {
                ((hi.get(a) - lo.get(a)) / cell) as usize + 1
            }
        };
        loop {
            let mut total = 1usize;
            for a in 0..V::DIM {
                total = total.saturating_mul(cells(a, cell));
            }
            if total <= cap {
                break;
            }
            cell *= 2.0;
        }
        self.origin = lo;
        self.dims = [1; 3];
        self.reach = [0; 3];
        for a in 0..V::DIM {
            self.dims[a] = cells(a, cell);
            self.inv_cell[a] = if per.is_periodic(a) {
                self.dims[a] as f64 / per.length[a]
            } else {
                1.0 / cell
            };
            // The fewest cells of this width that span the radius (the factor absorbs the
            // rounding of radius / width where it is a whole number).
            self.reach[a] = ((self.radius * self.inv_cell[a]) * (1.0 - 1e-12))
                .ceil()
                .max(1.0) as usize;
        }
        self.in_period = (0..V::DIM).all(|a| {
            !per.is_periodic(a) || (self.in_period_at(a, first) && self.in_period_at(a, last))
        });
        let n_cells = self.dims[0] * self.dims[1] * self.dims[2];
        self.cell_of.resize(n, 0);
        let mut cell_of = std::mem::take(&mut self.cell_of);
        let mut cell_start = std::mem::take(&mut self.cell_start);
        let this = &*self;
        // The counts are zeroed while the cells are found. Chunks of plain loops, so that
        // the cell's arithmetic is inlined (a call per particle through a zip of parallel
        // iterators doubled the time of this pass).
        const CHUNK: usize = 2048;
        rayon::join(
            || {
                cell_start.clear();
                cell_start.resize(n_cells + 1, 0);
            },
            || {
                let open = (!per.any()).then(|| OpenCells::of(this));
                cell_of
                    .par_chunks_mut(CHUNK)
                    .zip(pos.par_chunks(CHUNK))
                    .for_each(|(cells, pos)| match open {
                        Some(open) => {
                            for (c, x) in cells.iter_mut().zip(pos) {
                                *c = open.index(*x);
                            }
                        }
                        None => {
                            for (c, x) in cells.iter_mut().zip(pos) {
                                *c = this.cell_index(this.cell_coords(*x)) as u32;
                            }
                        }
                    })
            },
        );
        self.cell_of = cell_of;
        self.cell_start = cell_start;
        rayon::join(|| self.sort_by_cell(n, n_cells), beside);
    }

    /// The counting sort of [`Self::build`] on the cells in `cell_of`.
    fn sort_by_cell(&mut self, n: usize, n_cells: usize) {
        // Counting sort: each particle's rank in its cell while the cells are counted, the
        // counts' exclusive running sum (each cell's start), then a fill with no chain from
        // one particle to the next (rank order is index order, so each cell lists its
        // particles in increasing index).
        // (Through local slices: writes through `self`'s vectors would make the compiler
        // reload their pointers and lengths at every particle.)
        self.sorted.resize(n, 0);
        self.rank.resize(n, 0);
        let (cell_start, sorted, cell_of, rank) = (
            &mut self.cell_start[..],
            &mut self.sorted[..],
            &self.cell_of[..],
            &mut self.rank[..],
        );
        for (r, &c) in rank.iter_mut().zip(cell_of) {
            let count = &mut cell_start[c as usize];
            *r = *count;
            *count += 1;
        }
        let (mut max, mut start) = (0, 0);
        for s in &mut cell_start[..n_cells] {
            let count = *s;
            max = max.max(count);
            *s = start;
            start += count;
        }
        self.max_in_cell = max;
        cell_start[n_cells] = n as u32;
        for (i, (&c, &r)) in cell_of.iter().zip(&*rank).enumerate() {
            sorted[(cell_start[c as usize] + r) as usize] = i as u32;
        }
    }

    /// The bounding box of `pos` (a point at the origin when `pos` is empty) and the number of
    /// positions outside the nominal domain. The count takes a second pass only when some
    /// position may be outside: one that is not finite (which the box leaves out), or a box
    /// that passes the domain along an axis that is not periodic.
    fn bounds(&self, pos: &[V]) -> (V, V, usize) {
        let Some(&first) = pos.first() else {
            return (V::ZERO, V::ZERO, 0);
        };
        let start = || (first, first, true);
        let (lo, hi, finite) = pos
            .par_iter()
            .with_min_len(4096)
            .fold(start, |(lo, hi, finite), x| {
                (lo.min(*x), hi.max(*x), finite & x.is_finite())
            })
            .reduce(start, |a, b| (a.0.min(b.0), a.1.max(b.1), a.2 & b.2));
        let inside = finite && self.in_domain(lo) && self.in_domain(hi);
        let outside = if inside {
            0
        } else {
            pos.par_iter()
                .with_min_len(4096)
                .filter(|x| !self.in_domain(**x))
                .count()
        };
        (lo, hi, outside)
    }

    /// Whether `x` lies within the period along the periodic axis `a`: its cell there
    /// before wrapping is one of the period's (false for NaN).
    #[inline(always)]
    fn in_period_at(&self, a: usize, x: V) -> bool {
        let f = (x.get(a) - self.origin.get(a)) * self.inv_cell[a];
        f >= 0.0 && f < self.dims[a] as f64
    }

    #[inline(always)]
    fn cell_coords(&self, x: V) -> [usize; 3] {
        let mut c = [0usize; 3];
        for (a, ca) in c.iter_mut().enumerate().take(V::DIM) {
            let f = (x.get(a) - self.origin.get(a)) * self.inv_cell[a];
            *ca = if self.periodicity.is_periodic(a) {
                f.floor().rem_euclid(self.dims[a] as f64) as usize % self.dims[a]
            } else {
                // Truncation is the floor for `f >= 0` (and a NaN gives 0); no `floor` call,
                // which the baseline x86-64 target makes a library function. The signed
                // conversion is a single instruction there; the unsigned one is not.
                (f.max(0.0) as i64 as usize).min(self.dims[a] - 1)
            };
        }
        c
    }

    #[inline(always)]
    fn cell_index(&self, c: [usize; 3]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Calls `f(b, x_a - x_b, |x_a - x_b|^2)` for every particle `b != a` of the last build
    /// within the radius of the point `x_a` (`a = usize::MAX` for a point that is not a
    /// particle). `pos` must be the slice the grid was built on.
    #[inline(always)]
    pub fn for_each_near(&self, pos: &[V], a: usize, x_a: V, mut f: impl FnMut(usize, V, f64)) {
        let r2max = self.radius * self.radius;
        let c = self.cell_coords(x_a);
        if self.periodicity.any() {
            return self.for_each_near_periodic(pos, a, x_a, c, f);
        }
        let [(x0, x1), (y0, y1), (z0, z1)] = self.stencil(c);
        for cz in z0..=z1 {
            for cy in y0..=y1 {
                let first = self.cell_index([x0, cy, cz]);
                let last = self.cell_index([x1, cy, cz]);
                let range = self.cell_start[first] as usize..self.cell_start[last + 1] as usize;
                for &b in &self.sorted[range] {
                    let b = b as usize;
                    if b == a {
                        continue;
                    }
                    let r_ab = x_a - pos[b];
                    let r2 = r_ab.length_squared();
                    if r2 < r2max {
                        f(b, r_ab, r2);
                    }
                }
            }
        }
    }

    /// The candidates of a point `x` on a grid without periodic axes: calls `f` with each
    /// run of particle indices (three adjacent cells of one row, in increasing cell order)
    /// that holds every particle within the radius of `x`, along with farther ones. Returns
    /// `false`, calling nothing, when an axis is periodic (use [`Self::for_each_near`]).
    #[inline(always)]
    pub fn candidate_runs(&self, x: V, mut f: impl FnMut(&[u32])) -> bool {
        if self.periodicity.any() {
            return false;
        }
        let c = self.cell_coords(x);
        let [(x0, x1), (y0, y1), (z0, z1)] = self.stencil(c);
        for cz in z0..=z1 {
            for cy in y0..=y1 {
                let first = self.cell_index([x0, cy, cz]);
                let last = self.cell_index([x1, cy, cz]);
                f(&self.sorted
                    [self.cell_start[first] as usize..self.cell_start[last + 1] as usize]);
            }
        }
        true
    }

    /// The stripes of a half sweep, or `None` on a grid with a periodic axis.
    ///
    /// A stripe is `reach` consecutive cell layers along the last axis (y in 2D, z in 3D).
    /// [`Self::for_each_forward`] gives each particle of a stripe the neighbours that come
    /// after it in the grid's cell order, which lie in its own stripe or the next one: the
    /// even stripes can then be swept in parallel, and then the odd ones, each pair once.
    pub fn stripes(&self) -> Option<usize> {
        if self.periodicity.any() {
            return None;
        }
        let axis = V::DIM - 1;
        Some(self.dims[axis].div_ceil(self.reach[axis]))
    }

    /// The number of particles the grid was built over (its indices run below it).
    pub fn particle_count(&self) -> usize {
        self.sorted.len()
    }

    /// An upper bound on the candidates of any particle: the cells of a stencil times the
    /// most particles in one cell.
    pub fn max_candidates(&self) -> usize {
        let cells: usize = self.reach[..V::DIM].iter().map(|r| 2 * r + 1).product();
        cells * self.max_in_cell as usize
    }

    /// Calls `f(a, runs)` for every particle `a` of stripe `stripe` (see [`Self::stripes`]),
    /// in the grid's cell order, where `runs` holds the candidates that come after `a` in
    /// that order: the rest of `a`'s own run of cells, then the later runs of the stencil.
    /// Every pair within the radius is seen once, from the particle that comes first.
    #[inline(always)]
    pub fn for_each_forward(&self, stripe: usize, mut f: impl FnMut(usize, ForwardRuns<'_, V>)) {
        let axis = V::DIM - 1;
        let layer: usize = self.dims[..axis].iter().product();
        let lo = stripe * self.reach[axis] * layer;
        let hi = ((stripe + 1) * self.reach[axis]).min(self.dims[axis]) * layer;
        // The coordinates of cell `ci`, stepped along with it (no divisions).
        let mut c = [0, 0, 0];
        c[axis] = stripe * self.reach[axis];
        for ci in lo..hi {
            for k in self.cell_start[ci] as usize..self.cell_start[ci + 1] as usize {
                f(self.sorted[k] as usize, ForwardRuns { grid: self, k, c });
            }
            c[0] += 1;
            if c[0] == self.dims[0] {
                c[0] = 0;
                c[1] += 1;
                if c[1] == self.dims[1] {
                    c[1] = 0;
                    c[2] += 1;
                }
            }
        }
    }

    /// The first and last cell along each axis (not periodic) that can hold neighbours of a
    /// point in cell `c`.
    #[inline(always)]
    fn stencil(&self, c: [usize; 3]) -> [(usize, usize); 3] {
        let mut out = [(0, 0); 3];
        for (a, o) in out.iter_mut().enumerate().take(V::DIM) {
            let r = self.reach[a];
            *o = (c[a].saturating_sub(r), (c[a] + r).min(self.dims[a] - 1));
        }
        out
    }

    /// The interaction radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The most particles one cell held at the last build.
    pub fn max_in_cell(&self) -> u32 {
        self.max_in_cell
    }

    /// The side of a cell along `axis` (m).
    pub fn cell_side(&self, axis: usize) -> f64 {
        1.0 / self.inv_cell[axis]
    }

    /// The cell of the last build that holds the most particles: its centre, its count and
    /// the first particle in it (`None` before any build).
    pub fn fullest_cell(&self) -> Option<(V, u32, usize)> {
        let (c, n) = self
            .cell_start
            .windows(2)
            .map(|w| w[1] - w[0])
            .enumerate()
            .max_by_key(|&(c, n)| (n, std::cmp::Reverse(c)))?;
        let first = *self.sorted.get(self.cell_start[c] as usize)? as usize;
        let mut centre = self.origin;
        let mut rest = c;
        for a in 0..V::DIM {
            let i = rest % self.dims[a];
            rest /= self.dims[a];
            centre.set(a, self.origin.get(a) + (i as f64 + 0.5) / self.inv_cell[a]);
        }
        Some((centre, n, first))
    }

    /// [`Self::for_each_near`] with wrapped cells and nearest images: each axis visits its
    /// distinct neighbouring cells in increasing index order (fewer when a period holds few
    /// cells).
    ///
    /// Where every periodic axis holds at least `2 reach + 1` cells and every position (of
    /// the build, and `x_a`) lies within the period, each neighbouring cell is
    /// reached at one offset from `a`'s cell, so one image shift serves all its particles: the
    /// pair vector is `x_a - x_b` plus the cell's shift (`+L` on the axes where the cell was
    /// reached by wrapping below the period, `-L` above), the very operation
    /// [`Periodicity::nearest`] does for a neighbour (its image within the radius is the
    /// only one within half a period), and the cells of a row that share a shift are one run
    /// of particles. Otherwise the nearest image is taken candidate by candidate.
    fn for_each_near_periodic(
        &self,
        pos: &[V],
        a: usize,
        x_a: V,
        c: [usize; 3],
        mut f: impl FnMut(usize, V, f64),
    ) {
        let r2max = self.radius * self.radius;
        let per = self.periodicity;
        // The cells along `axis`, in increasing order, each with the image shift of its
        // particles, and whether each cell was reached at one offset only.
        let axis_cells = |axis: usize| -> ([(usize, f64); 5], usize, bool) {
            let mut out = [(0, 0.0); 5];
            if axis >= V::DIM {
                return (out, 1, true);
            }
            let n = self.dims[axis];
            let r = self.reach[axis];
            if per.is_periodic(axis) {
                let l = per.length[axis];
                let mut k = 0;
                for d in 0..=2 * r {
                    // The cell `offset` cells along from `a`'s, wrapped into the period.
                    let offset = c[axis] as isize + d as isize - r as isize;
                    let cand = offset.rem_euclid(n as isize) as usize;
                    // Reached below the period: b's image lies a period lower (and above, higher).
                    let shift = if offset < 0 {
                        l
                    } else if offset >= n as isize {
                        -l
                    } else {
                        0.0
                    };
                    if !out[..k].iter().any(|(cell, _)| *cell == cand) {
                        out[k] = (cand, shift);
                        k += 1;
                    }
                }
                out[..k].sort_unstable_by_key(|(cell, _)| *cell);
                (out, k, n > 2 * r)
            } else {
                let lo = c[axis].saturating_sub(r);
                let hi = (c[axis] + r).min(n - 1);
                for (k, v) in (lo..=hi).enumerate() {
                    out[k] = (v, 0.0);
                }
                (out, hi - lo + 1, true)
            }
        };
        let (xs, nx, x_once) = axis_cells(0);
        let (ys, ny, y_once) = axis_cells(1);
        let (zs, nz, z_once) = axis_cells(2);
        let within = self.in_period
            && (0..V::DIM).all(|axis| !per.is_periodic(axis) || self.in_period_at(axis, x_a));
        if !(x_once && y_once && z_once && within) {
            for &(cz, _) in &zs[..nz] {
                for &(cy, _) in &ys[..ny] {
                    for &(cx, _) in &xs[..nx] {
                        let cell = self.cell_index([cx, cy, cz]);
                        let range =
                            self.cell_start[cell] as usize..self.cell_start[cell + 1] as usize;
                        for &b in &self.sorted[range] {
                            let b = b as usize;
                            if b == a {
                                continue;
                            }
                            let r_ab = per.nearest(x_a - pos[b]);
                            let r2 = r_ab.length_squared();
                            if r2 < r2max {
                                f(b, r_ab, r2);
                            }
                        }
                    }
                }
            }
            return;
        }
        // The runs of consecutive cells along x that share a shift (at most two).
        let mut runs = [(0, 0, 0.0); 2];
        let mut n_runs = 0;
        for &(cx, sx) in &xs[..nx] {
            if n_runs > 0 && runs[n_runs - 1].1 + 1 == cx && runs[n_runs - 1].2 == sx {
                runs[n_runs - 1].1 = cx;
            } else {
                runs[n_runs] = (cx, cx, sx);
                n_runs += 1;
            }
        }
        for &(cz, sz) in &zs[..nz] {
            for &(cy, sy) in &ys[..ny] {
                for &(x0, x1, sx) in &runs[..n_runs] {
                    let shift = [sx, sy, sz];
                    let first = self.cell_index([x0, cy, cz]);
                    let last = self.cell_index([x1, cy, cz]);
                    let range = self.cell_start[first] as usize..self.cell_start[last + 1] as usize;
                    let shifted = shift.iter().any(|s| *s != 0.0);
                    for &b in &self.sorted[range] {
                        let b = b as usize;
                        if b == a {
                            continue;
                        }
                        let mut r_ab = x_a - pos[b];
                        if shifted {
                            for (axis, s) in shift.iter().enumerate().take(V::DIM) {
                                if *s != 0.0 {
                                    r_ab.set(axis, r_ab.get(axis) + s);
                                }
                            }
                        }
                        let r2 = r_ab.length_squared();
                        if r2 < r2max {
                            f(b, r_ab, r2);
                        }
                    }
                }
            }
        }
    }

    /// Neighbours of particle `a`: [`Self::for_each_near`] at its own position.
    #[inline(always)]
    pub fn for_each_neighbour(&self, pos: &[V], a: usize, f: impl FnMut(usize, V, f64)) {
        self.for_each_near(pos, a, pos[a], f);
    }

    /// Writes into `rank` the position of every particle when fluid (`0..n_fluid`) and walls
    /// are each sorted by their cell at the last build, stable in index: the same order as
    /// [`Self::sort_ranks`] on the build's positions, read off the build instead of binned
    /// again. Returns `false`, writing nothing, when `rank` does not match the build's count.
    pub fn ranks_by_cell(&self, n_fluid: usize, rank: &mut [u32]) -> bool {
        if rank.len() != self.sorted.len() {
            return false;
        }
        let (mut fluid, mut wall) = (0u32, n_fluid as u32);
        for &i in &self.sorted {
            let next = if (i as usize) < n_fluid {
                &mut fluid
            } else {
                &mut wall
            };
            rank[i as usize] = *next;
            *next += 1;
        }
        true
    }

    /// Writes into `rank` the position of each particle of `range` when that range is sorted
    /// by the cell of `pos` (stable). Used to keep the arrays cell-sorted from step to step.
    pub fn sort_ranks(
        &self,
        pos: &[V],
        range: std::ops::Range<usize>,
        counts: &mut Vec<u32>,
        rank: &mut [u32],
    ) {
        let n_cells = self.dims[0] * self.dims[1] * self.dims[2];
        counts.clear();
        counts.resize(n_cells + 1, 0);
        for x in &pos[range.clone()] {
            counts[self.cell_index(self.cell_coords(*x)) + 1] += 1;
        }
        for c in 0..n_cells {
            counts[c + 1] += counts[c];
        }
        for (k, x) in pos[range.clone()].iter().enumerate() {
            let c = self.cell_index(self.cell_coords(*x));
            rank[range.start + k] = range.start as u32 + counts[c];
            counts[c] += 1;
        }
    }
}

/// The cell of a point on a grid with no periodic axis, as [`NeighbourGrid::cell_coords`] and
/// [`NeighbourGrid::cell_index`] give it, in straight-line code: the clamp to the border cells
/// is done in floating point (`f.max(0).min(last)` truncates to the same cell as truncating
/// first and clamping after, a NaN included, which `max` takes to 0), so the conversion needs
/// no range checks and the loop over particles no branches.
#[derive(Clone, Copy, Debug)]
struct OpenCells {
    origin: [f64; 3],
    inv_cell: [f64; 3],
    /// The last cell along each axis, `dims[a] - 1`.
    last: [f64; 3],
    /// `1, dims[0], dims[0] dims[1]`.
    stride: [u32; 3],
}

impl OpenCells {
    fn of<V: Vector>(g: &NeighbourGrid<V>) -> Self {
        let mut origin = [0.0; 3];
        for (a, o) in origin.iter_mut().enumerate().take(V::DIM) {
            *o = g.origin.get(a);
        }
        OpenCells {
            origin,
            inv_cell: g.inv_cell,
            last: g.dims.map(|d| (d - 1) as f64),
            stride: [1, g.dims[0] as u32, (g.dims[0] * g.dims[1]) as u32],
        }
    }

    #[inline(always)]
    fn index<V: Vector>(&self, x: V) -> u32 {
        let mut index = 0;
        for a in 0..V::DIM {
            let f = (x.get(a) - self.origin[a]) * self.inv_cell[a];
            index += f.max(0.0).min(self.last[a]) as u32 * self.stride[a];
        }
        index
    }
}

/// The periodic axes of a simulation: `length[a] > 0` for a periodic axis `a`, whose period
/// is `min[a]..min[a] + length[a]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Periodicity {
    /// Start of the period along each axis.
    pub min: [f64; 3],
    /// Period along each axis; 0 where the axis is not periodic.
    pub length: [f64; 3],
}

impl Periodicity {
    /// Whether `axis` is periodic.
    #[inline(always)]
    pub fn is_periodic(&self, axis: usize) -> bool {
        self.length[axis] > 0.0
    }

    /// Whether any axis is periodic.
    #[inline(always)]
    pub fn any(&self) -> bool {
        self.length.iter().any(|l| *l > 0.0)
    }

    /// The nearest image of the pair vector `r` on periodic axes: `r_a - L_a` when
    /// `r_a > L_a / 2`, `r_a + L_a` when `r_a < -L_a / 2` (positions lie within the period, so
    /// `|r_a| < L_a` and one shift suffices; a branch is far cheaper than `round`).
    #[inline(always)]
    pub fn nearest<V: Vector>(&self, mut r: V) -> V {
        for a in 0..V::DIM {
            let l = self.length[a];
            if l > 0.0 {
                let x = r.get(a);
                if x > 0.5 * l {
                    r.set(a, x - l);
                } else if x < -0.5 * l {
                    r.set(a, x + l);
                }
            }
        }
        r
    }

    /// `x` moved into the period on every periodic axis.
    #[inline(always)]
    pub fn wrap<V: Vector>(&self, mut x: V) -> V {
        for a in 0..V::DIM {
            let l = self.length[a];
            if l > 0.0 {
                let mut y = self.min[a] + (x.get(a) - self.min[a]).rem_euclid(l);
                // rem_euclid may round up to exactly l.
                if y >= self.min[a] + l {
                    y = self.min[a];
                }
                x.set(a, y);
            }
        }
        x
    }
}

/// Particles per block of a [`NeighbourList`]; blocks are built in parallel.
const BLOCK: usize = 512;

#[derive(Debug, Default, Clone)]
struct ListBlock {
    start: Vec<u32>,
    nb: Vec<u32>,
    f: Vec<f64>,
}

/// Every particle's neighbours within the kernel support, with the kernel gradient factor
/// `F_ab = (dW/dr)(r_ab) / r_ab`, so that `grad_a W_ab = F_ab r_ab` (zero for coincident
/// particles). Built once per evaluation from the [`NeighbourGrid`], so the pair systems of
/// that evaluation visit only true neighbours and evaluate no kernel. Neighbours are listed in
/// the grid's fixed order. Buffers are reused from step to step.
#[derive(Resource, Debug, Default, Clone)]
pub struct NeighbourList {
    blocks: Vec<ListBlock>,
    periodicity: Periodicity,
}

impl NeighbourList {
    /// Neighbour indices of particle `a` and their gradient factors.
    #[inline(always)]
    pub fn of(&self, a: usize) -> (&[u32], &[f64]) {
        let block = &self.blocks[a / BLOCK];
        let i = a % BLOCK;
        let range = block.start[i] as usize..block.start[i + 1] as usize;
        (&block.nb[range.clone()], &block.f[range])
    }

    /// Calls `f(b, r_ab, F_ab)` for every neighbour `b` of `a`; `r_ab = x_a - x_b` (its
    /// nearest image across periodic seams).
    #[inline(always)]
    pub fn for_each<V: Vector>(&self, pos: &[V], a: usize, mut f: impl FnMut(usize, V, f64)) {
        let (nb, fs) = self.of(a);
        let xa = pos[a];
        if self.periodicity.any() {
            for (&b, &fab) in nb.iter().zip(fs) {
                let b = b as usize;
                f(b, self.periodicity.nearest(xa - pos[b]), fab);
            }
        } else {
            for (&b, &fab) in nb.iter().zip(fs) {
                let b = b as usize;
                f(b, xa - pos[b], fab);
            }
        }
    }

    /// Rebuilds the list for `pos` from `grid` (which must be built on `pos`).
    pub fn build<V: Vector, K: KernelShape>(
        &mut self,
        grid: &NeighbourGrid<V>,
        kernel: &Kernel<K>,
        pos: &[V],
    ) {
        let n = pos.len();
        let n_blocks = n.div_ceil(BLOCK);
        self.periodicity = grid.periodicity;
        self.blocks.resize_with(n_blocks, ListBlock::default);
        self.blocks
            .par_iter_mut()
            .enumerate()
            .for_each(|(k, block)| {
                let range = k * BLOCK..((k + 1) * BLOCK).min(n);
                block.start.clear();
                block.nb.clear();
                block.f.clear();
                block.start.push(0);
                for a in range {
                    grid.for_each_neighbour(pos, a, |b, _, r2| {
                        let r = r2.sqrt();
                        block.nb.push(b as u32);
                        block
                            .f
                            .push(if r > 0.0 { kernel.dw_dr(r) / r } else { 0.0 });
                    });
                    block.start.push(block.nb.len() as u32);
                }
            });
    }
}

/// The candidates after one particle in the grid's cell order (see
/// [`NeighbourGrid::for_each_forward`]).
#[derive(Clone, Copy)]
pub struct ForwardRuns<'g, V: Vector> {
    grid: &'g NeighbourGrid<V>,
    /// The particle's place in the cell-sorted index list.
    k: usize,
    c: [usize; 3],
}

impl<V: Vector> ForwardRuns<'_, V> {
    /// Calls `f` with each run of candidate indices.
    #[inline(always)]
    pub fn for_each(&self, mut f: impl FnMut(&[u32])) {
        let g = self.grid;
        let c = self.c;
        let [(x0, x1), (y0, y1), (_, z1)] = g.stencil(c);
        let run = |cy: usize, cz: usize| {
            let first = g.cell_index([x0, cy, cz]);
            let last = g.cell_index([x1, cy, cz]);
            &g.sorted[g.cell_start[first] as usize..g.cell_start[last + 1] as usize]
        };
        // The rest of the own row, then the later rows of the own plane, then later planes.
        let end = g.cell_start[g.cell_index([x1, c[1], c[2]]) + 1] as usize;
        f(&g.sorted[self.k + 1..end]);
        for cy in c[1] + 1..=y1 {
            f(run(cy, c[2]));
        }
        for cz in c[2] + 1..=z1 {
            for cy in y0..=y1 {
                f(run(cy, cz));
            }
        }
    }

    /// [`Self::for_each`] with only the candidates below `bmax`, in the same order: each cell
    /// lists its particles in increasing index, so those below `bmax` are a prefix of it, and
    /// the runs are cut cell by cell. A wall particle, whose neighbours are the fluid
    /// particles (indices below the fluid count) when no term needs wall-wall pairs, thus
    /// never tests the walls around it.
    #[inline(always)]
    pub fn for_each_below(&self, bmax: usize, mut f: impl FnMut(&[u32])) {
        let g = self.grid;
        let c = self.c;
        let [(x0, x1), (y0, y1), (_, z1)] = g.stencil(c);
        let mut cells = |first: usize, last: usize, from: usize| {
            for ci in first..=last {
                let start = (g.cell_start[ci] as usize).max(from);
                let cell = &g.sorted[start..g.cell_start[ci + 1] as usize];
                let below = cell.partition_point(|&b| (b as usize) < bmax);
                f(&cell[..below]);
            }
        };
        // The rest of the own row, then the later rows of the own plane, then later planes.
        let own = g.cell_index(c);
        cells(own, g.cell_index([x1, c[1], c[2]]), self.k + 1);
        for cy in c[1] + 1..=y1 {
            cells(
                g.cell_index([x0, cy, c[2]]),
                g.cell_index([x1, cy, c[2]]),
                0,
            );
        }
        for cz in c[2] + 1..=z1 {
            for cy in y0..=y1 {
                cells(g.cell_index([x0, cy, cz]), g.cell_index([x1, cy, cz]), 0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DVec2, DVec3};
    use proptest::prelude::*;
    use std::collections::BTreeSet;

    fn grid_pairs<V: Vector>(
        pos: &[V],
        radius: f64,
        domain: Option<(V, V)>,
    ) -> BTreeSet<(usize, usize)> {
        let mut g = NeighbourGrid::new(radius, domain);
        g.build(pos);
        let mut set = BTreeSet::new();
        for a in 0..pos.len() {
            g.for_each_neighbour(pos, a, |b, r_ab, r2| {
                assert!((r_ab.length_squared() - r2).abs() < 1e-12);
                assert!(set.insert((a, b)), "pair ({a}, {b}) visited twice");
            });
        }
        set
    }

    fn brute_pairs<V: Vector>(pos: &[V], radius: f64) -> BTreeSet<(usize, usize)> {
        let mut set = BTreeSet::new();
        for a in 0..pos.len() {
            for b in 0..pos.len() {
                if a != b && (pos[a] - pos[b]).length_squared() < radius * radius {
                    set.insert((a, b));
                }
            }
        }
        set
    }

    /// The unordered pairs of a half sweep over every stripe, checking that each comes once
    /// and that the later particle lies in the stripe of the first or in the next one.
    fn forward_pairs<V: Vector>(
        pos: &[V],
        radius: f64,
        domain: Option<(V, V)>,
    ) -> BTreeSet<(usize, usize)> {
        let mut g = NeighbourGrid::new(radius, domain);
        g.build(pos);
        let axis = V::DIM - 1;
        let layer: usize = g.dims[..axis].iter().product();
        let stripe_of = |i: usize| g.cell_of[i] as usize / layer / g.reach[axis];
        let mut set = BTreeSet::new();
        for s in 0..g.stripes().expect("no periodic axis") {
            g.for_each_forward(s, |a, runs| {
                assert_eq!(stripe_of(a), s);
                runs.for_each(|run| {
                    for &b in run {
                        let b = b as usize;
                        assert_ne!(a, b);
                        assert!(stripe_of(b) == s || stripe_of(b) == s + 1);
                        if (pos[a] - pos[b]).length_squared() < radius * radius {
                            assert!(set.insert((a.min(b), a.max(b))), "pair ({a}, {b}) twice");
                        }
                    }
                });
            });
        }
        set
    }

    fn unordered(pairs: BTreeSet<(usize, usize)>) -> BTreeSet<(usize, usize)> {
        pairs.into_iter().filter(|(a, b)| a < b).collect()
    }

    /// Random clouds with points snapped to cell edges, duplicated points and points far
    /// outside the nominal domain [0, 1]^d.
    fn cloud(dim: usize) -> impl Strategy<Value = Vec<[f64; 3]>> {
        let coord = prop_oneof![
            6 => -0.1f64..1.1,
            2 => (0i32..=10).prop_map(|k| k as f64 * 0.1),
            1 => -50.0f64..50.0,
        ];
        prop::collection::vec([coord.clone(), coord.clone(), coord], 0..120).prop_map(
            move |mut v| {
                let n = v.len();
                for i in 0..n / 6 {
                    v.push(v[i * 5 % n]);
                }
                if dim == 2 {
                    for p in &mut v {
                        p[2] = 0.0;
                    }
                }
                v
            },
        )
    }

    proptest! {
        #[test]
        fn grid_finds_exactly_the_brute_force_pairs_in_2d(pts in cloud(2), radius in 0.05f64..0.4) {
            let pos: Vec<DVec2> = pts.iter().map(|p| DVec2::new(p[0], p[1])).collect();
            let domain = Some((DVec2::ZERO, DVec2::ONE));
            prop_assert_eq!(grid_pairs(&pos, radius, domain), brute_pairs(&pos, radius));
            prop_assert_eq!(grid_pairs(&pos, radius, None), brute_pairs(&pos, radius));
        }

        #[test]
        fn grid_finds_exactly_the_brute_force_pairs_in_3d(pts in cloud(3), radius in 0.05f64..0.4) {
            let pos: Vec<DVec3> = pts.iter().map(|p| DVec3::from_array(*p)).collect();
            let domain = Some((DVec3::ZERO, DVec3::ONE));
            prop_assert_eq!(grid_pairs(&pos, radius, domain), brute_pairs(&pos, radius));
            prop_assert_eq!(grid_pairs(&pos, radius, None), brute_pairs(&pos, radius));
        }
    }

    proptest! {
        #[test]
        fn a_half_sweep_finds_each_brute_force_pair_once_in_2d(pts in cloud(2), radius in 0.05f64..0.4) {
            let pos: Vec<DVec2> = pts.iter().map(|p| DVec2::new(p[0], p[1])).collect();
            let want = unordered(brute_pairs(&pos, radius));
            prop_assert_eq!(forward_pairs(&pos, radius, Some((DVec2::ZERO, DVec2::ONE))), want.clone());
            prop_assert_eq!(forward_pairs(&pos, radius, None), want);
        }

        #[test]
        fn a_half_sweep_finds_each_brute_force_pair_once_in_3d(pts in cloud(3), radius in 0.05f64..0.4) {
            let pos: Vec<DVec3> = pts.iter().map(|p| DVec3::from_array(*p)).collect();
            let want = unordered(brute_pairs(&pos, radius));
            prop_assert_eq!(forward_pairs(&pos, radius, Some((DVec3::ZERO, DVec3::ONE))), want.clone());
            prop_assert_eq!(forward_pairs(&pos, radius, None), want);
        }
    }

    /// Pairs within `radius` by the nearest image, with the bits of their pair vectors, by
    /// brute force.
    fn brute_periodic(
        pos: &[DVec3],
        radius: f64,
        per: &Periodicity,
    ) -> Vec<(usize, usize, [u64; 3])> {
        let mut out = vec![];
        for a in 0..pos.len() {
            for b in 0..pos.len() {
                let r = per.nearest(pos[a] - pos[b]);
                if a != b && r.length_squared() < radius * radius {
                    out.push((a, b, r.to_array().map(f64::to_bits)));
                }
            }
        }
        out.sort();
        out
    }

    /// A grid over the box (1, 0.6, 0.9) with the chosen axes periodic (those at least twice
    /// `radius` long).
    fn periodic_grid(radius: f64, axes: [bool; 3]) -> NeighbourGrid<DVec3> {
        let max = [1.0, 0.6, 0.9];
        let mut g = NeighbourGrid::new(radius, Some((DVec3::ZERO, DVec3::from_array(max))));
        for a in (0..3).filter(|a| axes[*a] && max[*a] >= 2.0 * radius) {
            g.set_periodic(a, 0.0, max[a]);
        }
        g
    }

    /// Every pair the grid built on `pos` finds, with the bits of its pair vector, sorted.
    fn periodic_pairs(
        g: &mut NeighbourGrid<DVec3>,
        pos: &[DVec3],
    ) -> Vec<(usize, usize, [u64; 3])> {
        g.build(pos);
        let mut got = vec![];
        for a in 0..pos.len() {
            g.for_each_neighbour(pos, a, |b, r, _| {
                got.push((a, b, r.to_array().map(f64::to_bits)));
            });
        }
        got.sort();
        got
    }

    proptest! {
        #[test]
        fn periodic_neighbours_are_found_across_the_seam(
            pts in prop::collection::vec([0.0f64..1.0, 0.0f64..0.6, 0.0f64..0.9], 0..120),
            radius in 0.05f64..0.3,
            axes in prop::array::uniform3(any::<bool>()),
        ) {
            let pos: Vec<DVec3> = pts.iter().map(|p| DVec3::from_array(*p)).collect();
            let mut g = periodic_grid(radius, axes);
            let mut got = periodic_pairs(&mut g, &pos);
            let n = got.len();
            got.dedup();
            prop_assert_eq!(n, got.len(), "a pair visited twice");
            prop_assert_eq!(got, brute_periodic(&pos, radius, &g.periodicity()));
        }
    }

    proptest! {
        /// Positions a little outside the period (a particle that drifted across the seam and
        /// is not wrapped yet, a probe or ghost node past the period's end) find what the
        /// nearest image finds, to the bit, as particles of the build and as query points.
        #[test]
        fn positions_just_outside_the_period_find_the_nearest_image_neighbours(
            pts in prop::collection::vec([-0.05f64..1.05, -0.05f64..0.65, -0.05f64..0.95], 0..120),
            wrapped in any::<bool>(),
            query in [-0.05f64..1.05, -0.05f64..0.65, -0.05f64..0.95],
            radius in 0.05f64..0.3,
            axes in prop::array::uniform3(any::<bool>()),
        ) {
            let mut g = periodic_grid(radius, axes);
            let per = g.periodicity();
            // Either the cloud itself strays past the seams, or only the query point does.
            let pos: Vec<DVec3> = pts
                .iter()
                .map(|p| DVec3::from_array(*p))
                .map(|x| if wrapped { per.wrap(x) } else { x })
                .collect();
            prop_assert_eq!(periodic_pairs(&mut g, &pos), brute_periodic(&pos, radius, &per));
            let x = DVec3::from_array(query);
            let mut near = vec![];
            g.for_each_near(&pos, usize::MAX, x, |b, r, _| near.push((b, r.to_array().map(f64::to_bits))));
            near.sort();
            let mut brute: Vec<_> = (0..pos.len())
                .map(|b| (b, per.nearest(x - pos[b])))
                .filter(|(_, r)| r.length_squared() < radius * radius)
                .map(|(b, r)| (b, r.to_array().map(f64::to_bits)))
                .collect();
            brute.sort();
            prop_assert_eq!(near, brute);
        }
    }

    #[test]
    fn wrapping_keeps_positions_in_the_period() {
        let per = Periodicity {
            min: [-1.0, 0.0, 0.0],
            length: [2.0, 0.0, 0.0],
        };
        assert_eq!(per.wrap(DVec2::new(1.25, 7.0)), DVec2::new(-0.75, 7.0));
        assert_eq!(per.wrap(DVec2::new(-1.5, 0.0)), DVec2::new(0.5, 0.0));
        assert_eq!(per.wrap(DVec2::new(1.0, 0.0)), DVec2::new(-1.0, 0.0));
        let tiny = per.wrap(DVec2::new(-1.0 - 1e-17, 0.0)).x;
        assert!((-1.0..1.0).contains(&tiny));
        assert_eq!(per.nearest(DVec2::new(1.9, 0.3)).x, 1.9 - 2.0);
    }

    #[test]
    fn particles_outside_the_domain_are_counted_and_kept() {
        let pos = vec![
            DVec2::new(0.5, 0.5),
            DVec2::new(3.0, 0.5),
            DVec2::new(3.05, 0.5),
        ];
        let mut g = NeighbourGrid::new(0.1, Some((DVec2::ZERO, DVec2::ONE)));
        g.build(&pos);
        assert_eq!(g.outside(), 2);
        let mut found = vec![];
        g.for_each_neighbour(&pos, 1, |b, _, _| found.push(b));
        assert_eq!(found, vec![2]);
        // Inside the domain: none outside; a position that is not finite is outside, though
        // the bounding box leaves it out.
        let mut inside = vec![DVec2::splat(0.25), DVec2::splat(0.75)];
        g.build(&inside);
        assert_eq!(g.outside(), 0);
        inside.push(DVec2::new(f64::NAN, 0.5));
        g.build(&inside);
        assert_eq!(g.outside(), 1);
    }

    #[test]
    fn sort_ranks_is_a_permutation_grouping_cells() {
        let pos: Vec<DVec2> = (0..50)
            .map(|i| DVec2::new((i * 37 % 50) as f64 * 0.02, (i * 11 % 50) as f64 * 0.02))
            .collect();
        let mut g = NeighbourGrid::new(0.1, None);
        g.build(&pos);
        let mut rank = vec![0; 50];
        g.sort_ranks(&pos, 0..50, &mut Vec::new(), &mut rank);
        let set: BTreeSet<u32> = rank.iter().copied().collect();
        assert_eq!(set.len(), 50);
        assert_eq!(*set.iter().max().unwrap(), 49);
    }

    #[test]
    fn each_cell_lists_its_own_particles_once_in_increasing_index() {
        // 400 points in a 0.2 x 0.2 box, cells of 0.05: about 16 to a cell.
        let pos: Vec<DVec2> = (0..400)
            .map(|i| DVec2::new((i * 37 % 400) as f64 * 5e-4, (i * 11 % 400) as f64 * 5e-4))
            .collect();
        let mut g = NeighbourGrid::new(0.1, None);
        g.build(&pos);
        assert!(g.max_in_cell >= 8, "{} at most in a cell", g.max_in_cell);
        let mut seen = vec![false; pos.len()];
        for c in 0..g.cell_start.len() - 1 {
            let list = &g.sorted[g.cell_start[c] as usize..g.cell_start[c + 1] as usize];
            assert!(list.windows(2).all(|w| w[0] < w[1]), "cell {c}: {list:?}");
            for &i in list {
                let i = i as usize;
                assert_eq!(g.cell_index(g.cell_coords(pos[i])), c, "particle {i}");
                assert!(!std::mem::replace(&mut seen[i], true), "particle {i} twice");
            }
        }
        assert!(seen.iter().all(|s| *s), "a particle in no cell");
    }

    #[test]
    fn ranks_read_off_the_build_match_a_fresh_sort() {
        let pos: Vec<DVec2> = (0..80)
            .map(|i| DVec2::new((i * 37 % 80) as f64 * 0.0125, (i * 11 % 80) as f64 * 0.0125))
            .collect();
        let mut g = NeighbourGrid::new(0.1, None);
        g.build(&pos);
        let (mut fresh, mut read) = (vec![0; 80], vec![0; 80]);
        g.sort_ranks(&pos, 0..30, &mut Vec::new(), &mut fresh);
        g.sort_ranks(&pos, 30..80, &mut Vec::new(), &mut fresh);
        assert!(g.ranks_by_cell(30, &mut read));
        assert_eq!(read, fresh);
        assert!(!g.ranks_by_cell(30, &mut [0; 79]));
    }
}
