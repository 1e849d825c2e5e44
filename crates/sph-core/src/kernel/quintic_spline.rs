use super::KernelShape;
use std::f64::consts::PI;

/// Quintic spline M6 (Morris, Fox & Zhu 1997, J. Comput. Phys. 136, 214):
/// `f(q) = (3-q)^5 - 6 (2-q)^5 + 15 (1-q)^5`, each term only while its bracket is positive;
/// support `3h`; `sigma_2 = 7 / (478 pi)`, `sigma_3 = 1 / (120 pi)`.
#[derive(Clone, Copy, Debug, Default)]
pub struct QuinticSpline;

impl KernelShape for QuinticSpline {
    const NAME: &'static str = "QuinticSpline";
    const SUPPORT: f64 = 3.0;
    fn sigma(dim: usize) -> f64 {
        match dim {
            2 => 7.0 / (478.0 * PI),
            _ => 1.0 / (120.0 * PI),
        }
    }
    #[inline(always)]
    fn f(q: f64) -> f64 {
        let p5 = |x: f64| {
            let x2 = x * x;
            x2 * x2 * x
        };
        let mut s = p5(3.0 - q);
        if q < 2.0 {
            s -= 6.0 * p5(2.0 - q);
        }
        if q < 1.0 {
            s += 15.0 * p5(1.0 - q);
        }
        s
    }
    #[inline(always)]
    fn df(q: f64) -> f64 {
        let p4 = |x: f64| {
            let x2 = x * x;
            x2 * x2
        };
        let mut s = -5.0 * p4(3.0 - q);
        if q < 2.0 {
            s += 30.0 * p4(2.0 - q);
        }
        if q < 1.0 {
            s -= 75.0 * p4(1.0 - q);
        }
        s
    }
}
