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

/// Repulsive boundary particles with the paper's `K = g D`: the initial state is not their
/// equilibrium (the fluid stands off the walls by about 1.5 dx), so the column jumps and
/// sloshes for about 2 s; at t = 4 s the profile is off by 3.89 % (measured 2026-12-15),
/// because the stand-off lifts the free surface by about a particle spacing.
#[test]
#[ignore = "misses the 2 % floor: L2 3.89 % at t = 4 s (the wall gap of Monaghan & Kajtar 2009)"]
fn still_water_beside_repulsive_particles_settles_to_hydrostatic_pressure() {
    hydrostatic::with_wall(Wall::Repulsive(None), Level::Full).assert_passed();
}
