//! Still water 1.0 m deep (`scenes/hydrostatic_2d.ron`), with each wall method: after 2 s of
//! settling the pressure probed at y = 0.1, 0.2, ..., 0.9 m is within 2 % (relative L2) of
//! `rho0 g (H - y)`, and the largest speed is below 1 % of c0.

use glam::DVec2;
use sph_core::prelude::*;
use sph_tests::*;

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: about a minute in release mode, far longer in debug"
)]
fn still_water_settles_to_hydrostatic_pressure() {
    for boundary in [r#"{"DynamicParticles": {}}"#, r#"{"GeneralizedWall": {}}"#] {
        settles_with(boundary);
    }
}

fn settles_with(boundary: &str) {
    let scene = scene("hydrostatic_2d.ron", &[&format!("boundaries=[{boundary}]")]);
    assert_eq!(scene.end_time, 2.0);
    let (sim, log) = run(&scene);
    let sph_scene::AnySimulation::Two(sim) = sim else {
        panic!("a 2D scene")
    };
    // The profile at y = 0.1, 0.2, ..., 0.9 against rho0 g (H - y).
    let names = [
        "p_bottom", "p_020", "p_030", "p_040", "p_050", "p_060", "p_070", "p_080", "p_090",
    ];
    let (mut num, mut den) = (0.0, 0.0);
    let mut last = vec![];
    for (k, name) in names.iter().enumerate() {
        let y = 0.1 * (k + 1) as f64;
        last = series(&log, name).last().expect("samples").clone();
        let expected = 1000.0 * 9.81 * (1.0 - y);
        num += (last[1] - expected).powi(2);
        den += expected * expected;
    }
    let error = (num / den).sqrt();
    let parts = sim.world().resource::<Particles<DVec2>>();
    let c0 = sim.world().resource::<FluidProperties>().sound_speed;
    let vmax = parts.vel[..parts.n_fluid]
        .iter()
        .map(|v| v.length())
        .fold(0.0, f64::max);
    println!(
        "{boundary}: t = {:.3} s: pressure profile L2 error {:.2} %, max speed {vmax:.4} m/s = {:.3} % of c0",
        last[0],
        100.0 * error,
        100.0 * vmax / c0
    );
    assert!((last[0] - 2.0).abs() < 1e-9);
    assert!(
        error < 0.02,
        "{boundary}: pressure profile off by {:.2} % (L2)",
        100.0 * error
    );
    assert!(
        vmax < 0.01 * c0,
        "{boundary}: largest speed {vmax} m/s is not below 1 % of c0 = {c0}"
    );
}
