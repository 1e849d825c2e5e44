//! Two materials at rest (`scenes/two_layer_hydrostatic_2d.ron`): brine under water; after
//! 1.5 s the pressure at four heights is within 3 % of the piecewise hydrostatic profile and
//! neither layer has crossed the interface by more than one spacing
//! (`sph_validate::cases::two_layer`).

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: under a minute in release mode, far longer in debug"
)]
fn two_layers_settle_to_piecewise_hydrostatic_pressure() {
    sph_validate::cases::two_layer::run(sph_validate::Level::Full).assert_passed();
}
