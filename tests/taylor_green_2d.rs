//! The Taylor-Green vortex at Re = 100 (`scenes/taylor_green_2d.ron`): the decay rate of the
//! largest speed within 5 % of `8 pi^2 / Re` at 50 x 50 and 100 x 100, and closer at 100
//! (`sph_validate::cases::taylor_green`; `sph validate` adds 200 x 200).

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: about two minutes in release mode, far longer in debug"
)]
fn the_vortex_decays_at_the_viscous_rate() {
    sph_validate::cases::taylor_green::at(&[50, 100], sph_validate::Level::Full).assert_passed();
}
