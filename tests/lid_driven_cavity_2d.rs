//! Lid-driven cavity at Re = 100 (`scenes/lid_driven_cavity_2d.ron`): a steady state (kinetic
//! energy changes by less than 1 % over the last 2 s) with the primary vortex turning with the
//! lid in the centre-line probes (`sph_validate::cases::cavity`).

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: about a minute in release mode, far longer in debug"
)]
fn the_cavity_reaches_a_steady_vortex() {
    sph_validate::cases::cavity::run(sph_validate::Level::Full).assert_passed();
}
