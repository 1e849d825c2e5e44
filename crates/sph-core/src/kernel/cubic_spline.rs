use super::KernelShape;
use std::f64::consts::PI;

/// Cubic B-spline M4 (Monaghan & Lattanzio 1985, A&A 149, 135):
/// `f(q) = 1 - 3/2 q^2 + 3/4 q^3` for `q < 1`, `1/4 (2 - q)^3` for `1 <= q < 2`;
/// `sigma_2 = 10 / (7 pi)`, `sigma_3 = 1 / pi`.
#[derive(Clone, Copy, Debug, Default)]
pub struct CubicSpline;

impl KernelShape for CubicSpline {
    const NAME: &'static str = "CubicSpline";
    const SUPPORT: f64 = 2.0;
    fn sigma(dim: usize) -> f64 {
        match dim {
            2 => 10.0 / (7.0 * PI),
            _ => 1.0 / PI,
        }
    }
    #[inline(always)]
    fn f(q: f64) -> f64 {
        if q < 1.0 {
            1.0 - 1.5 * q * q + 0.75 * q * q * q
        } else {
            let t = 2.0 - q;
            0.25 * t * t * t
        }
    }
    #[inline(always)]
    fn df(q: f64) -> f64 {
        if q < 1.0 {
            -3.0 * q + 2.25 * q * q
        } else {
            let t = 2.0 - q;
            -0.75 * t * t
        }
    }
}
