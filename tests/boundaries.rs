//! Each wall method keeps fluid out: a blob of fluid thrown at the floor of a tank at 3 m/s
//! (a tenth of the speed of sound) never crosses the wall surface (`y = 0`, the tank's floor),
//! and bounces back. The periodic seam is covered by the neighbour tests in `sph-core` and by
//! the Taylor-Green, Poiseuille and Couette cases.

use glam::DVec2;
use sph_core::prelude::*;

const SCENE: &str = r#"(
    dimension: 2,
    resolution: (dx: 0.02),
    materials: [(name: "water", density: 1000.0, sound_speed: Fixed(30.0))],
    tank: (min: [0.0, 0.0], max: [0.4, 0.4], open_top: true),
    blocks: [Box(min: [0.14, 0.1], max: [0.26, 0.16], initial: [Uniform([0.0, -3.0])])],
    density: Continuity(),
    viscosity: Artificial(alpha: 0.1),
    boundaries: [BOUNDARY],
    integrator: Symplectic,
    end_time: 0.2,
)"#;

#[test]
fn a_blob_thrown_at_a_wall_does_not_cross_it() {
    let registry = sph_tests::registry();
    for boundary in ["DynamicParticles()", "GeneralizedWall()"] {
        let text = SCENE.replace("BOUNDARY", boundary);
        let scene = sph_scene::parse_str(&text, std::path::Path::new("throw.ron"), &registry)
            .unwrap_or_else(|e| panic!("{e}"));
        let mut sim = sph_scene::build_dim::<DVec2>(&scene, &Default::default()).unwrap();
        let (mut lowest, mut final_vy) = (f64::INFINITY, 0.0);
        while sim.time() < scene.end_time {
            sim.step().unwrap_or_else(|e| panic!("{boundary}: {e}"));
            let parts = sim.world().resource::<Particles<DVec2>>();
            let nf = parts.n_fluid;
            lowest = parts.pos[..nf].iter().map(|x| x.y).fold(lowest, f64::min);
            final_vy = parts.vel[..nf].iter().map(|v| v.y).sum::<f64>() / nf as f64;
        }
        println!(
            "{boundary}: lowest fluid particle y = {lowest:.5} m, mean vy at the end {final_vy:.3} m/s"
        );
        assert!(
            lowest > 0.0,
            "{boundary}: a fluid particle reached y = {lowest}"
        );
        assert!(
            final_vy > 0.0,
            "{boundary}: the blob did not bounce (mean vy {final_vy})"
        );
    }
}
