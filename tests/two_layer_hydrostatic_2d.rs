//! Two materials at rest (`scenes/two_layer_hydrostatic_2d.ron`): brine (1500 kg/m^3) under
//! water (1000 kg/m^3), each 0.5 m deep. After 1.5 s the pressure at four heights is within
//! 3 % of the piecewise hydrostatic profile and neither layer has crossed the interface by
//! more than one spacing.

use glam::DVec2;
use sph_core::prelude::*;
use sph_tests::*;

/// `p(y)` of the two layers.
fn hydrostatic(y: f64) -> f64 {
    let (g, water, brine) = (9.81, 1000.0, 1500.0);
    if y >= 0.5 {
        water * g * (1.0 - y)
    } else {
        g * (water * 0.5 + brine * (0.5 - y))
    }
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: under a minute in release mode, far longer in debug"
)]
fn two_layers_settle_to_piecewise_hydrostatic_pressure() {
    let scene = scene("two_layer_hydrostatic_2d.ron", &[]);
    let (sim, log) = run(&scene);
    let sph_scene::AnySimulation::Two(sim) = sim else {
        panic!("a 2D scene")
    };
    let mut worst: f64 = 0.0;
    for (name, y) in [
        ("p_015", 0.15),
        ("p_035", 0.35),
        ("p_065", 0.65),
        ("p_085", 0.85),
    ] {
        let last = series(&log, name).last().expect("samples").clone();
        let expected = hydrostatic(y);
        let error = (last[1] - expected).abs() / expected;
        println!(
            "t = {:.3} s, y = {y}: p = {:.1} Pa against {expected:.1} Pa ({:.2} %)",
            last[0],
            last[1],
            100.0 * error
        );
        worst = worst.max(error);
    }
    let parts = sim.world().resource::<Particles<DVec2>>();
    let dx = 0.025;
    let (mut top_brine, mut bottom_water) = (f64::NEG_INFINITY, f64::INFINITY);
    for i in 0..parts.n_fluid {
        let y = parts.pos[i].y;
        match parts.material_of(i) {
            1 => top_brine = top_brine.max(y),
            _ => bottom_water = bottom_water.min(y),
        }
    }
    println!(
        "highest brine particle y = {top_brine:.4}, lowest water particle y = {bottom_water:.4}"
    );
    assert!(worst < 0.03, "pressure off by {:.2} %", 100.0 * worst);
    assert!(
        top_brine < 0.5 + dx && bottom_water > 0.5 - dx,
        "the layers mixed: brine up to {top_brine}, water down to {bottom_water}"
    );
}
