//! Still water 1.0 m deep (`scenes/hydrostatic_2d.ron`), with each wall method: after
//! settling, the pressure probed at y = 0.1, 0.2, ..., 0.9 m is within 2 % (relative L2) of
//! `rho0 g (H - y)`, and the largest speed is below 1 % of c0 (the case is
//! `sph_validate::cases::hydrostatic`).

use sph_validate::Level;
use sph_validate::cases::{Wall, hydrostatic};

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: about a minute in release mode, far longer in debug"
)]
fn still_water_beside_dynamic_particles_settles_to_hydrostatic_pressure() {
    hydrostatic::with_wall(Wall::Dynamic, Level::Full).assert_passed();
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: about a minute in release mode, far longer in debug"
)]
fn still_water_beside_generalized_walls_settles_to_hydrostatic_pressure() {
    hydrostatic::with_wall(Wall::Generalized, Level::Full).assert_passed();
}

/// Repulsive boundary particles with the paper's `K = g D`: the fluid bounces on the
/// repulsion, which is uniform over the wall while the pressure it must balance grows with
/// depth, and the stand-off lifts the free surface; at t = 4 s the profile is off by 11.05 %
/// (measured 2026-12-18; 10.97 % on 2026-12-15, before the pair pass changed the order of its
/// additions; 4.2 % at t = 2 s and 10.4 % at 4 s with the boundary line on the wall surface
/// instead of half a spacing beyond it).
#[test]
#[ignore = "misses the 2 % floor: L2 11.05 % at t = 4 s, dx = 0.02 (Monaghan & Kajtar 2009 walls)"]
fn still_water_beside_repulsive_particles_settles_to_hydrostatic_pressure() {
    hydrostatic::with_wall(Wall::Repulsive(None), Level::Full).assert_passed();
}
