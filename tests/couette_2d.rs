//! Start-up of plane Couette flow (`scenes/couette_2d.ron`, Morris et al. 1997): the upper
//! plate slides at `U`; the profile across the channel against the series solution
//!
//! `u(y, t) = U y / L + sum_n 2 U / (n pi) (-1)^n sin(n pi y / L) exp(-nu n^2 pi^2 t / L^2)`
//!
//! at three times during start-up and at steady state, as a relative L2 error over 19 points
//! from 0.05 L to 0.95 L: within 2 % with generalised no-slip walls.

use sph_tests::*;

const U: f64 = 1.25e-5;
const NU: f64 = 1e-6;
const L: f64 = 1e-3;

fn series_solution(y: f64, t: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let mut u = U * y / L;
    for n in 1..200 {
        let k = n as f64;
        let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
        u += 2.0 * U / (k * pi)
            * sign
            * (k * pi * y / L).sin()
            * (-NU * k * k * pi * pi * t / (L * L)).exp();
    }
    u
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: about a minute in release mode, far longer in debug"
)]
fn a_sliding_plate_drives_the_start_up_series_solution() {
    let scene = scene("couette_2d.ron", &[]);
    let (_, log) = run(&scene);
    let ys: Vec<f64> = (0..19)
        .map(|i| 0.05 * L + i as f64 * 0.9 * L / 18.0)
        .collect();
    let errors = profile_errors(&log, "profile", &ys, &[0.1, 0.2, 0.4, 1.0], series_solution);
    for (t, e) in &errors {
        println!("t = {t:.3} s: L2 error {:.2} %", 100.0 * e);
    }
    assert!(errors.iter().all(|(_, e)| *e < 0.02), "{errors:?}");
}
