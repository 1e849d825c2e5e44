//! Consistency of every kernel in 2D and 3D: normalisation by quadrature, gradient against a
//! finite difference, and partition of unity on a lattice.

use super::*;
use glam::{DVec2, DVec3};

/// `integral of W dV` over the support by the composite Simpson rule on the radius:
/// `2 pi int r W dr` in 2D, `4 pi int r^2 W dr` in 3D.
fn volume_integral<S: KernelShape>(dim: usize) -> f64 {
    let h = 0.7;
    let k = Kernel::<S>::new(h, dim);
    let n = 20_000;
    let a = k.radius();
    let dr = a / n as f64;
    let g = |r: f64| {
        if dim == 2 {
            2.0 * std::f64::consts::PI * r * k.w(r)
        } else {
            4.0 * std::f64::consts::PI * r * r * k.w(r)
        }
    };
    let mut s = g(0.0) + g(a);
    for i in 1..n {
        let r = i as f64 * dr;
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * g(r);
    }
    s * dr / 3.0
}

fn check_all(f: impl Fn(KernelKind)) {
    for kind in KernelKind::ALL {
        f(kind);
    }
}

#[test]
fn every_kernel_integrates_to_one() {
    check_all(|kind| {
        for dim in [2, 3] {
            let integral = crate::with_kernel!(kind, K => volume_integral::<K>(dim));
            assert!(
                (integral - 1.0).abs() < 1e-6,
                "{} in {dim}D integrates to {integral}",
                kind.name()
            );
        }
    });
}

fn gradient_matches_finite_difference<S: KernelShape>(dim: usize) {
    let k = Kernel::<S>::new(0.5, dim);
    let eps = 1e-6;
    for i in 1..60 {
        let r = k.radius() * i as f64 / 60.0;
        let fd = (k.w(r + eps) - k.w(r - eps)) / (2.0 * eps);
        let an = k.dw_dr(r);
        let scale = k.w(0.0) / k.h();
        assert!(
            (fd - an).abs() < 1e-6 * scale,
            "{} {dim}D at r = {r}: dW/dr {an}, finite difference {fd}",
            S::NAME
        );
    }
    // The vector gradient points along r_ab with magnitude |dW/dr|.
    let r_ab = DVec2::new(0.3, -0.4);
    let g = k.grad_w(r_ab, r_ab.length());
    assert!((g - r_ab * (k.dw_dr(0.5) / 0.5)).length() < 1e-15);
}

#[test]
fn every_gradient_matches_a_finite_difference() {
    check_all(|kind| {
        for dim in [2, 3] {
            crate::with_kernel!(kind, K => gradient_matches_finite_difference::<K>(dim));
        }
    });
}

/// On a regular lattice with spacing `dx` and `h = h_factor dx`, an interior particle sees
/// `sum_b V_b W_ab = 1` within 1 % and `sum_b V_b grad W_ab = 0`.
///
/// Holds for every kernel from `h = 1.414 dx` (the shipped default) up. Below it the Wendland
/// kernels overshoot: at `h = 1.3 dx` Wendland C2 sums to 1.0105 in 2D and C4 to 1.0085.
fn lattice_partition_of_unity<S: KernelShape>(dim: usize, h_factor: f64) {
    let dx = 0.1;
    let k = Kernel::<S>::new(h_factor * dx, dim);
    let vol = dx.powi(dim as i32);
    let n = (k.radius() / dx).ceil() as i64 + 1;
    let (mut sum, mut grad) = (0.0, DVec3::ZERO);
    let zs: Vec<i64> = if dim == 3 {
        (-n..=n).collect()
    } else {
        vec![0]
    };
    let origin = DVec3::new(0.013, -0.021, if dim == 3 { 0.007 } else { 0.0 }) * dx;
    for i in -n..=n {
        for j in -n..=n {
            for &l in &zs {
                let x_b = DVec3::new(i as f64, j as f64, l as f64) * dx;
                let r_ab = origin - x_b;
                let r = r_ab.length();
                sum += vol * k.w(r);
                grad += vol * k.grad_w(r_ab, r);
            }
        }
    }
    assert!(
        (sum - 1.0).abs() < 0.01,
        "{} {dim}D, h = {h_factor} dx: sum V W = {sum}",
        S::NAME
    );
    assert!(
        grad.length() * k.h() < 0.01,
        "{} {dim}D: |sum V grad W| h = {}",
        S::NAME,
        grad.length() * k.h()
    );
}

#[test]
fn every_kernel_is_a_partition_of_unity_on_a_lattice() {
    check_all(|kind| {
        for dim in [2, 3] {
            for h_factor in [1.414, 1.5, 2.0] {
                crate::with_kernel!(kind, K => lattice_partition_of_unity::<K>(dim, h_factor));
            }
        }
    });
}

#[test]
fn kernels_vanish_outside_their_support() {
    check_all(|kind| {
        crate::with_kernel!(kind, K => {
            let k = Kernel::<K>::new(1.0, 2);
            assert_eq!(k.w(k.radius()), 0.0);
            assert_eq!(k.dw_dr(k.radius() * 1.01), 0.0);
            assert!(k.w(0.0) > 0.0);
        });
    });
}

fn grad_factor_matches<S: KernelShape>() {
    let k = Kernel::<S>::new(0.3, 2);
    for i in 1..200 {
        let r = i as f64 * k.radius() / 199.0;
        let want = k.dw_dr(r) / r;
        let got = k.grad_factor(r);
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1e-9),
            "{} at r = {r}: {got} against {want}",
            S::NAME
        );
    }
    assert_eq!(k.grad_factor(0.0), 0.0);
    assert_eq!(k.grad_factor(k.radius()), 0.0);
}

/// Two lanes give each lane's scalar factor to the bit, inside the support, at its edge,
/// beyond it and at zero.
fn two_lanes_match_one<S: KernelShape>() {
    let k = Kernel::<S>::new(0.3, 2);
    let rs: Vec<f64> = (0..=230).map(|i| i as f64 * k.radius() / 200.0).collect();
    for pair in rs.windows(2) {
        let got = k.grad_factor_x2(wide::f64x2::from([pair[0], pair[1]]));
        let want = [k.grad_factor(pair[0]), k.grad_factor(pair[1])];
        assert_eq!(
            got.to_array().map(f64::to_bits),
            want.map(f64::to_bits),
            "{} at r = {pair:?}",
            S::NAME
        );
    }
}

#[test]
fn the_two_lane_gradient_factor_is_the_scalar_one() {
    check_all(|kind| crate::with_kernel!(kind, K => two_lanes_match_one::<K>()));
}

#[test]
fn the_gradient_factor_is_dw_dr_over_r() {
    check_all(|kind| crate::with_kernel!(kind, K => grad_factor_matches::<K>()));
}
