//! The closest approach of the particles a simulation starts from.
//!
//! Two particles on top of each other hold twice the mass of one where the lattice has one,
//! and a pair at a distance far below the spacing `dx` gives a kernel sum and a pressure
//! gradient that no time step resolves. However they got there (blocks that overlap, a
//! particle file that repeats a point, an initial condition of a user crate), a fluid
//! particle closer than [`MIN_SEPARATION`] `dx` to any other particle, fluid or wall, is an
//! error before the first step. (Walls may touch walls: their pairs take no force.)

use crate::error::BuildError;
use crate::neighbours::NeighbourGrid;
use crate::vector::Vector;

/// The least distance between a fluid particle and any other at the start, as a fraction
/// of the spacing. A lattice holds particles `dx` apart, the built-in jitter moves them by
/// at most a quarter spacing along each axis, so legitimate starts keep half a spacing;
/// a tenth leaves room for user packings while catching coincident particles.
pub const MIN_SEPARATION: f64 = 0.1;

/// Checks that no particle of `fluid` starts closer than [`MIN_SEPARATION`] `dx` to another
/// of `fluid` or of `walls`, and names the first that does (by index, in the order given).
pub fn check_separation<V: Vector>(fluid: &[V], walls: &[V], dx: f64) -> Result<(), BuildError> {
    let limit = MIN_SEPARATION * dx;
    let all: Vec<V> = fluid.iter().chain(walls).copied().collect();
    // The grid of the pair loops, on the radius `limit` (it enlarges its cells where the
    // box holds few particles, so its memory follows the particle count).
    let mut grid = NeighbourGrid::new(limit, None);
    grid.build(&all);
    for (i, &x) in fluid.iter().enumerate() {
        let mut closest: Option<(f64, usize)> = None;
        grid.for_each_neighbour(&all, i, |j, _, r2| {
            let d = r2.sqrt();
            if d < limit && closest.is_none_or(|(best, k)| (d, j) < (best, k)) {
                closest = Some((d, j));
            }
        });
        if let Some((distance, j)) = closest {
            let other = if j < fluid.len() {
                format!("fluid particle {j}")
            } else {
                format!("wall particle {}", j - fluid.len())
            };
            return Err(BuildError::TooClose {
                index: i,
                at: components(x),
                other,
                other_at: components(all[j]),
                distance,
                fraction: MIN_SEPARATION,
                limit,
            });
        }
    }
    Ok(())
}

fn components<V: Vector>(x: V) -> Vec<f64> {
    (0..V::DIM).map(|a| x.get(a)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn a_lattice_passes_and_a_repeated_point_is_named() {
        let dx = 0.5;
        let lattice: Vec<DVec2> = (0..100)
            .map(|k| DVec2::new((k % 10) as f64 * dx, (k / 10) as f64 * dx))
            .collect();
        let wall: Vec<DVec2> = (0..10).map(|k| DVec2::new(k as f64 * dx, -dx)).collect();
        assert!(check_separation(&lattice, &wall, dx).is_ok());
        let mut twice = lattice.clone();
        twice.push(lattice[37] + DVec2::new(0.05 * dx, 0.0));
        let e = check_separation(&twice, &wall, dx).unwrap_err().to_string();
        assert!(
            e.starts_with(
                "fluid particle 37 at [3.5, 1.5] starts 2.500e-2 m from fluid particle 100 at [3.525, 1.5], closer than 0.1 dx = 5.000e-2 m"
            ),
            "{e}"
        );
        let mut on_wall = lattice;
        on_wall[3] = wall[3];
        let e = check_separation(&on_wall, &wall, dx)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("fluid particle 3 at [1.5, -0.5] starts 0.000e0 m from wall particle 3 at [1.5, -0.5]"),
            "{e}"
        );
    }
}
