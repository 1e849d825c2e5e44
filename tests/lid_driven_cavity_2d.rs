//! Lid-driven cavity at Re = 100 (`scenes/lid_driven_cavity_2d.ron`): the run reaches a steady
//! state (kinetic energy changes by less than 1 % over its last 2 s) and the centre-line
//! probes show the primary vortex turning with the lid: fluid moves with the lid near the top
//! (u > 0), returns below the centre (u < 0), rises near the left wall and sinks near the
//! right (v > 0 at x = 0.2, v < 0 at x = 0.8). No reference profile is compared: the case's
//! floor is a steady run with its probes written.

use sph_tests::*;

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: about a minute in release mode, far longer in debug"
)]
fn the_cavity_reaches_a_steady_vortex() {
    let scene = scene("lid_driven_cavity_2d.ron", &[]);
    let (_, log) = run(&scene);
    let ke = series(&log, "kinetic_energy");
    let last = ke.last().expect("samples");
    let before = ke
        .iter()
        .rev()
        .find(|r| r[0] <= last[0] - 2.0 + 1e-9)
        .expect("samples 2 s before the end");
    let change = (last[1] - before[1]).abs() / last[1];
    let u = series(&log, "u_vertical_centreline")
        .last()
        .unwrap()
        .clone();
    let v = series(&log, "v_horizontal_centreline")
        .last()
        .unwrap()
        .clone();
    // Points i = 0..=20 at y (or x) = i / 20; each has (u, v) columns after t.
    let u_at = |i: usize| u[1 + 2 * i];
    let v_at = |i: usize| v[2 + 2 * i];
    println!(
        "t = {:.2} s: kinetic energy {:.4e} J/m, change over the last 2 s {:.3} %; \
         u(0.5, y) for y = 0, 0.05, ..., 1: {:?}; v(x, 0.5): {:?}",
        last[0],
        last[1],
        100.0 * change,
        (0..=20)
            .map(|i| (u_at(i) * 1e3).round() / 1e3)
            .collect::<Vec<_>>(),
        (0..=20)
            .map(|i| (v_at(i) * 1e3).round() / 1e3)
            .collect::<Vec<_>>(),
    );
    assert!(
        change < 0.01,
        "not steady: kinetic energy changed {:.2} %",
        100.0 * change
    );
    assert!(
        u_at(19) > 0.2,
        "no flow with the lid near the top: u = {}",
        u_at(19)
    );
    assert!(
        u_at(6) < 0.0,
        "no return flow below the centre: u = {}",
        u_at(6)
    );
    assert!(
        v_at(4) > 0.0 && v_at(16) < 0.0,
        "the vortex does not turn with the lid"
    );
}
