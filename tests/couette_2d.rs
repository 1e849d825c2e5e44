//! Start-up of plane Couette flow (`scenes/couette_2d.ron`, Morris et al. 1997): the upper
//! plate slides at `U`; the profile against the transient series solution at three times
//! during start-up and at steady state within 2 % (relative L2) with generalised no-slip
//! walls (`sph_validate::cases::channel`).

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: about a minute in release mode, far longer in debug"
)]
fn a_sliding_plate_drives_the_start_up_series_solution() {
    sph_validate::cases::channel::couette(sph_validate::Level::Full).assert_passed();
}
