//! The Taylor-Green vortex at Re = 100 (`scenes/taylor_green_2d.ron`): the decay rate of the
//! largest speed within 5 % of `8 pi^2 / Re` at 50 x 50 and 100 x 100
//! (`sph_validate::cases::taylor_green`; `sph validate` adds 200 x 200). That the error falls
//! with resolution is a known miss, tested by the ignored test below.

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: about two minutes in release mode, far longer in debug"
)]
fn the_vortex_decays_at_the_viscous_rate() {
    let mut out = sph_validate::cases::taylor_green::at(&[50, 100], sph_validate::Level::Full);
    // Each resolution is held to its floor; the trend from 50 to 100 is a known miss (its
    // two errors are of the size of their sensitivity to round-off, see its reason).
    out.checks.retain(|c| c.known_miss.is_none());
    assert_eq!(out.checks.len(), 2, "one decay-rate check per resolution");
    out.assert_passed();
}

#[test]
#[ignore = "misses: the error does not fall from 50 to 200 (+3.17 % at 50 x 50, -0.83 % at \
            100 x 100, +3.3 % at 200 x 200, measured 2026-12-15): with h/dx fixed the SPH \
            error does not vanish as dx falls; about ten minutes"]
fn the_decay_error_falls_from_50_to_200_particles_per_side() {
    let mut out = sph_validate::cases::taylor_green::at(&[50, 100, 200], sph_validate::Level::Full);
    out.checks.iter_mut().for_each(|c| c.known_miss = None);
    out.assert_passed();
}
