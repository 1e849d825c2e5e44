//! The Taylor-Green vortex at Re = 100 (`scenes/taylor_green_2d.ron`, doubly periodic): the
//! largest speed decays as `exp(-8 pi^2 t / Re)`. The decay rate fitted to `ln max|v|` over
//! `t` in [0.1, 1] s is within 5 % of `8 pi^2 / Re` at 100 x 100 particles, and closer than at
//! 50 x 50.

use sph_tests::*;

/// Least-squares decay rate `k` of `v = v0 exp(-k t)` over the samples with `t` in `[t0, t1]`.
fn decay_rate(rows: &[Vec<f64>], t0: f64, t1: f64) -> f64 {
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r[0] >= t0 - 1e-9 && r[0] <= t1 + 1e-9)
        .map(|r| (r[0], r[1].ln()))
        .collect();
    let n = pts.len() as f64;
    let (mt, mv) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), (t, v)| (a + t / n, b + v / n));
    let cov: f64 = pts.iter().map(|(t, v)| (t - mt) * (v - mv)).sum();
    let var: f64 = pts.iter().map(|(t, _)| (t - mt) * (t - mt)).sum();
    -cov / var
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: about two minutes in release mode, far longer in debug"
)]
fn the_vortex_decays_at_the_viscous_rate() {
    let expected = 8.0 * std::f64::consts::PI.powi(2) / 100.0;
    let mut errors = vec![];
    for (n, dx) in [(50, "0.02"), (100, "0.01")] {
        let scene = scene("taylor_green_2d.ron", &[&format!("resolution.dx={dx}")]);
        let (_, log) = run(&scene);
        let rows = series(&log, "max_speed");
        let rate = decay_rate(rows, 0.1, 1.0);
        let error = (rate - expected) / expected;
        println!(
            "{n} x {n}: decay rate {rate:.4} /s against {expected:.4} /s ({:+.2} %)",
            100.0 * error
        );
        errors.push(error.abs());
    }
    assert!(
        errors[1] < 0.05,
        "decay rate off by {:.2} % at 100 x 100",
        100.0 * errors[1]
    );
    assert!(
        errors[1] < errors[0],
        "the error does not fall with resolution: {errors:?}"
    );
}
