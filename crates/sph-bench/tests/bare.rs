//! The bare f32 loop against the f64 reference step (itself the framework's step to
//! round-off): the same physics, so the same dam break to single-precision accuracy.

use sph_bench::{bare::Bare, dam_break, reference::Reference, reference_from};
use std::collections::HashMap;

/// The reference's index of each particle id.
fn index(r: &Reference) -> HashMap<u32, usize> {
    let ids = r.state.id.iter().enumerate();
    ids.map(|(k, id)| (*id, k)).collect()
}

/// Largest distance between the two solvers' particles (matched by id), in units of the
/// particle spacing `dx`, and the largest density difference relative to `rho0`.
fn differences(r: &Reference, b: &Bare, dx: f64) -> (f64, f64) {
    let (s, by_id) = (&r.state, index(r));
    let pos = b
        .positions()
        .map(|(id, [x, y])| {
            let p = s.pos[by_id[&id]];
            ((p.x - f64::from(x)).powi(2) + (p.y - f64::from(y)).powi(2)).sqrt() / dx
        })
        .fold(0.0, f64::max);
    let rho = b
        .densities()
        .map(|(id, rho)| (s.rho[by_id[&id]] - f64::from(rho)).abs() / r.params.rho0)
        .fold(0.0, f64::max);
    (pos, rho)
}

/// Measured at dx = 0.04 (1,250 fluid particles): accelerations at t = 0 differ by 3.2e-5 of
/// the largest; after 400 steps (t = 0.051 s) time steps by 4.3e-7 at most, positions by
/// 7.0e-5 dx and densities by 2.0e-6 rho0. Each of these faults in the bare loop broke the
/// bounds by a factor of 70 or more: no artificial viscosity (positions 8.1e-2 dx, densities
/// 7.5e-4 rho0), no density diffusion (7.9e-2 dx, 3.5e-2 rho0), no wall density floor
/// (1.7e-1 dx). (The t = 0 density rates are not compared: the state starts hydrostatic, so
/// they are the small residue of `rho_a - rho_b - rho_ab^H`, which f32 resolves to about
/// 10 %.)
#[test]
fn the_bare_f32_loop_runs_the_reference_dam_break_to_single_precision() {
    let dx = 0.04;
    let mut r = reference_from(&mut dam_break(dx, &[]));
    let mut b = Bare::from_reference(&r);
    assert_eq!(b.n_fluid(), r.state.n_fluid);
    let (s, by_id) = (&r.state, index(&r));
    let (mut acc, mut scale) = (0.0f64, 0.0f64);
    for (id, [ax, ay], _) in b.rates() {
        let a = s.acc[by_id[&id]];
        acc = acc.max((a.x - f64::from(ax)).hypot(a.y - f64::from(ay)));
        scale = scale.max(a.length());
    }
    let acc = acc / scale;
    let mut worst_dt = 0.0f64;
    for _ in 0..400 {
        let (dt, dt_ref) = (b.step(), r.step());
        worst_dt = worst_dt.max((f64::from(dt) - dt_ref).abs() / dt_ref);
    }
    let (pos, rho) = differences(&r, &b, dx);
    println!(
        "t = 0: accelerations differ by {acc:.2e} of the largest; after 400 steps (t = {:.4} s): \
         time steps by {worst_dt:.2e}, positions by {pos:.2e} dx, densities by {rho:.2e} rho0",
        r.state.time
    );
    assert!(acc < 1e-4, "accelerations at t = 0");
    assert!(worst_dt < 1e-5, "time steps");
    assert!(pos < 1e-3 && rho < 1e-5, "positions and densities");
}
