use super::KernelShape;
use std::f64::consts::PI;

/// Wendland C4 (Wendland 1995; normalisation of Dehnen & Aly 2012, MNRAS 425, 1068):
/// `f(q) = (1 - q/2)^6 (1 + 3q + 35/12 q^2)` for `q < 2`;
/// `sigma_2 = 9 / (4 pi)`, `sigma_3 = 495 / (256 pi)`.
#[derive(Clone, Copy, Debug, Default)]
pub struct WendlandC4;

impl KernelShape for WendlandC4 {
    const NAME: &'static str = "WendlandC4";
    const SUPPORT: f64 = 2.0;
    fn sigma(dim: usize) -> f64 {
        match dim {
            2 => 9.0 / (4.0 * PI),
            _ => 495.0 / (256.0 * PI),
        }
    }
    #[inline(always)]
    fn f(q: f64) -> f64 {
        let t = 1.0 - 0.5 * q;
        let t2 = t * t;
        t2 * t2 * t2 * (1.0 + 3.0 * q + 35.0 / 12.0 * q * q)
    }
    /// `df/dq = -(14/3) q (1 - q/2)^5 (1 + 5q/2)`.
    #[inline(always)]
    fn df(q: f64) -> f64 {
        let t = 1.0 - 0.5 * q;
        let t2 = t * t;
        -14.0 / 3.0 * q * t2 * t2 * t * (1.0 + 2.5 * q)
    }
    /// `f'(q) / q = -14/3 (1 - q/2)^5 (1 + 5q/2)`.
    #[inline(always)]
    fn df_over_q(q: f64) -> f64 {
        let t = 1.0 - 0.5 * q;
        let t2 = t * t;
        -14.0 / 3.0 * t2 * t2 * t * (1.0 + 2.5 * q)
    }
    /// The same operations as [`Self::df_over_q`] in two lanes.
    #[inline(always)]
    fn df_over_q_x2(q: wide::f64x2) -> wide::f64x2 {
        use wide::f64x2;
        let t = f64x2::ONE - f64x2::splat(0.5) * q;
        let t2 = t * t;
        f64x2::splat(-14.0 / 3.0) * t2 * t2 * t * (f64x2::ONE + f64x2::splat(2.5) * q)
    }
}
