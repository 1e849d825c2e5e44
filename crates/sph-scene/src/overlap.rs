//! Fluid blocks that overlap: refused by default, or resolved by the later block's
//! [`Overlap`] option.
//!
//! Two blocks filled over one region put two particles (two particle masses) where the
//! lattice holds one, and the run would go on with a density there twice the rest density.
//! A particle of a block lies in another block's region when it is strictly inside that
//! block's shape (box, circle or sphere, cylinder) or, for a particle file, within half a
//! spacing of one of the file's particles. Blocks that only touch (a box from 0 to 1 beside
//! one from 1 to 2) do not overlap: their lattices keep a spacing `dx` across the face.

use crate::error::SceneError;
use crate::schema::{Block, Overlap, Scene};
use std::collections::HashMap;

/// A block's region, for telling whether a point lies in it.
enum Region {
    Box {
        min: Vec<f64>,
        max: Vec<f64>,
    },
    Sphere {
        center: Vec<f64>,
        r2: f64,
    },
    Cylinder {
        base: Vec<f64>,
        r2: f64,
        top: f64,
    },
    /// The particles of a file, hashed on cells of `cell` (half a spacing around each).
    Points {
        cells: HashMap<Vec<i64>, Vec<Vec<f64>>>,
        cell: f64,
    },
}

impl Region {
    /// The region of `block`, whose particles are `seeds` (a particle file's region is
    /// made of them).
    fn of(block: &Block, seeds: &[Vec<f64>], dx: f64, dim: usize) -> Self {
        match block {
            Block::Box { min, max, .. } => Region::Box {
                min: min.clone(),
                max: max.clone(),
            },
            Block::Sphere { center, radius, .. } => Region::Sphere {
                center: center.clone(),
                r2: radius * radius,
            },
            Block::Cylinder {
                base,
                radius,
                height,
                ..
            } => Region::Cylinder {
                base: base.clone(),
                r2: radius * radius,
                top: base[dim - 1] + height,
            },
            Block::Particles { .. } => {
                let mut cells: HashMap<Vec<i64>, Vec<Vec<f64>>> = HashMap::new();
                for x in seeds {
                    cells.entry(cell_of(x, dx)).or_default().push(x.clone());
                }
                Region::Points { cells, cell: dx }
            }
        }
    }

    fn contains(&self, x: &[f64]) -> bool {
        let dist2 =
            |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum::<f64>();
        match self {
            Region::Box { min, max } => x
                .iter()
                .zip(min.iter().zip(max))
                .all(|(x, (lo, hi))| lo < x && x < hi),
            Region::Sphere { center, r2 } => dist2(x, center) < *r2,
            Region::Cylinder { base, r2, top } => {
                let up = x.len() - 1;
                dist2(&x[..up], &base[..up]) < *r2 && base[up] < x[up] && x[up] < *top
            }
            Region::Points { cells, cell } => {
                let home = cell_of(x, *cell);
                let r2 = 0.25 * cell * cell;
                neighbour_cells(&home).any(|c| {
                    cells
                        .get(&c)
                        .is_some_and(|pts| pts.iter().any(|p| dist2(x, p) < r2))
                })
            }
        }
    }
}

fn cell_of(x: &[f64], cell: f64) -> Vec<i64> {
    x.iter().map(|c| (c / cell).floor() as i64).collect()
}

/// The cell `home` and the cells around it (3 per axis).
fn neighbour_cells(home: &[i64]) -> impl Iterator<Item = Vec<i64>> + '_ {
    let total = 3usize.pow(home.len() as u32);
    (0..total).map(move |mut k| {
        home.iter()
            .map(|c| {
                let d = (k % 3) as i64 - 1;
                k /= 3;
                c + d
            })
            .collect()
    })
}

/// The particles of every block, in the scene's order, with each overlap resolved as the
/// later block's [`Overlap`] says: `Replace` removes the earlier blocks' particles inside it,
/// `Keep` leaves out its own particles inside an earlier block; `Refuse` (the default) is an
/// error naming both blocks, the extent of the overlap and the particles in it.
pub fn block_seeds(scene: &Scene) -> Result<Vec<Vec<Vec<f64>>>, SceneError> {
    let dim = scene.dimension as usize;
    let dx = scene.resolution.dx;
    let mut seeds = Vec::with_capacity(scene.blocks.len());
    for block in &scene.blocks {
        seeds.push(block.seeds(dx, dim, scene.base())?);
    }
    if scene.blocks.len() < 2 {
        return Ok(seeds);
    }
    let regions: Vec<Region> = scene
        .blocks
        .iter()
        .zip(&seeds)
        .map(|(b, s)| Region::of(b, s, dx, dim))
        .collect();
    for j in 1..scene.blocks.len() {
        for i in 0..j {
            match scene.blocks[j].overlap() {
                Overlap::Replace => seeds[i].retain(|x| !regions[j].contains(x)),
                Overlap::Keep => seeds[j].retain(|x| !regions[i].contains(x)),
                Overlap::Refuse => {
                    let of_j: Vec<&Vec<f64>> =
                        seeds[j].iter().filter(|x| regions[i].contains(x)).collect();
                    let of_i: Vec<&Vec<f64>> =
                        seeds[i].iter().filter(|x| regions[j].contains(x)).collect();
                    if !of_j.is_empty() || !of_i.is_empty() {
                        return Err(refusal((i, &of_i), (j, &of_j), dim));
                    }
                }
            }
        }
    }
    Ok(seeds)
}

fn refusal(
    (i, of_i): (usize, &[&Vec<f64>]),
    (j, of_j): (usize, &[&Vec<f64>]),
    dim: usize,
) -> SceneError {
    let mut lo = vec![f64::INFINITY; dim];
    let mut hi = vec![f64::NEG_INFINITY; dim];
    for x in of_i.iter().chain(of_j) {
        for a in 0..dim {
            lo[a] = lo[a].min(x[a]);
            hi[a] = hi[a].max(x[a]);
        }
    }
    let fmt = |v: &[f64]| {
        let parts: Vec<String> = v.iter().map(|c| format!("{c:.6}")).collect();
        format!("[{}]", parts.join(", "))
    };
    SceneError::invalid(
        format!("blocks[{j}]"),
        format!(
            "a block that overlaps blocks[{i}] from {} to {}: {} of its particles lie inside blocks[{i}] and {} of blocks[{i}]'s inside it (two blocks filled over one region double the mass there)",
            fmt(&lo),
            fmt(&hi),
            of_j.len(),
            of_i.len()
        ),
        format!(
            "blocks that do not overlap, or `overlap: Replace` on blocks[{j}] (it takes the overlap from blocks[{i}]) or `overlap: Keep` (blocks[{i}] keeps it)"
        ),
    )
}
