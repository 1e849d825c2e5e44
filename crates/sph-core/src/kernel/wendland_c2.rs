use super::KernelShape;
use std::f64::consts::PI;

/// Wendland C2 (Wendland 1995; normalisation of Dehnen & Aly 2012, MNRAS 425, 1068):
/// `f(q) = (1 - q/2)^4 (1 + 2q)` for `q < 2`; `sigma_2 = 7 / (4 pi)`, `sigma_3 = 21 / (16 pi)`.
#[derive(Clone, Copy, Debug, Default)]
pub struct WendlandC2;

impl KernelShape for WendlandC2 {
    const NAME: &'static str = "WendlandC2";
    const SUPPORT: f64 = 2.0;
    fn sigma(dim: usize) -> f64 {
        match dim {
            2 => 7.0 / (4.0 * PI),
            _ => 21.0 / (16.0 * PI),
        }
    }
    #[inline(always)]
    fn f(q: f64) -> f64 {
        let t = 1.0 - 0.5 * q;
        let t2 = t * t;
        t2 * t2 * (1.0 + 2.0 * q)
    }
    /// `df/dq = -5 q (1 - q/2)^3`.
    #[inline(always)]
    fn df(q: f64) -> f64 {
        let t = 1.0 - 0.5 * q;
        -5.0 * q * t * t * t
    }
    /// `f'(q) / q = -5 (1 - q/2)^3`.
    #[inline(always)]
    fn df_over_q(q: f64) -> f64 {
        let t = 1.0 - 0.5 * q;
        -5.0 * t * t * t
    }
    /// The same operations as [`Self::df_over_q`] in two lanes.
    #[inline(always)]
    fn df_over_q_x2(q: wide::f64x2) -> wide::f64x2 {
        use wide::f64x2;
        let t = f64x2::ONE - f64x2::splat(0.5) * q;
        f64x2::splat(-5.0) * t * t * t
    }
}
