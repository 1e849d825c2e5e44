//! Continuity density `d rho_a/dt = sum_b m_b v_ab . grad_a W_ab` (Monaghan 1992, eq. 2.3),
//! with an optional density-diffusion term (delta-SPH) between fluid particles:
//!
//! `D_a += delta h c0 sum_b 2 psi_ab (r_ab . grad_a W_ab) / (r_ab^2 + 0.01 h^2) m_b / rho_b`
//!
//! - Molteni & Colagrossi 2009 (Comput. Phys. Commun. 180, 861): `psi_ab = rho_a - rho_b`.
//! - Fourtakas et al. 2019 (Comput. Fluids 190, 346): only the dynamic part diffuses,
//!   `psi_ab = (rho_a - rho_b) - rho_ab^H` with the hydrostatic difference
//!   `rho_ab^H = rho0 ((1 + rho0 g . r_ab / B)^(1/gamma) - 1)` of the Tait equation.
//!
//! With several materials the rate is `rho_a sum_b (m_b / rho_b) v_ab . grad_a W_ab`
//! (Colagrossi & Landrini 2003, eq. 2.4) and diffusion acts only within a material, with that
//! material's `rho0`, `c0` and `B` (see [`crate::material`]).

use crate::builder::SimBuilder;
use crate::eos::TaitTable;
use crate::interaction::{Neighbour, PairStage, PairSum, PairTerm, lanes};
use crate::model::{BuildError, Model, ParamError, Slot};
use crate::particles::Particles;
use crate::vector::Vector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use wide::f64x2;

/// The density-diffusion term added to the continuity equation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum DensityDiffusion {
    /// No diffusion.
    #[default]
    None,
    /// Molteni & Colagrossi 2009.
    MolteniColagrossi {
        /// Coefficient, typically 0.1.
        delta: f64,
    },
    /// Fourtakas et al. 2019: diffuses only the non-hydrostatic part.
    Fourtakas {
        /// Coefficient, typically 0.1.
        delta: f64,
    },
}

/// Density from the continuity equation, integrated in time; carries a density rate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContinuityDensity {
    /// Density diffusion (default none).
    #[serde(default)]
    pub diffusion: DensityDiffusion,
}

impl Model for ContinuityDensity {
    const NAME: &'static str = "Continuity";
    const SLOT: Slot = Slot::Density;
    fn validate(&self) -> Result<(), ParamError> {
        match self.diffusion {
            DensityDiffusion::None => Ok(()),
            DensityDiffusion::MolteniColagrossi { delta }
            | DensityDiffusion::Fourtakas { delta } => {
                ParamError::check_range("delta", delta, 0.0, 1.0).map_err(|e| e.within("diffusion"))
            }
        }
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        let tait = b.world_mut().get_resource::<TaitTable>().cloned();
        let materials = b.config().materials.clone();
        let per_material: Vec<DiffusionConstants> = match (self.diffusion, tait) {
            (DensityDiffusion::Fourtakas { .. }, None) => {
                return Err(BuildError::Requires {
                    model: "Continuity with Fourtakas diffusion".into(),
                    needs: "the Tait equation of state".into(),
                });
            }
            (_, Some(t)) => {
                t.0.iter()
                    .zip(&materials)
                    .map(|(t, m)| DiffusionConstants {
                        c0: m.sound_speed,
                        hydro: m.rest_density / t.b,
                        hydrostatic: Hydrostatic::new(m.rest_density, t.gamma),
                    })
                    .collect()
            }
            (_, None) => materials
                .iter()
                .map(|m| DiffusionConstants {
                    c0: m.sound_speed,
                    hydro: 0.0,
                    hydrostatic: Hydrostatic::new(m.rest_density, 1.0),
                })
                .collect(),
        };
        let h = b.config().h;
        let (delta, fourtakas) = match self.diffusion {
            DensityDiffusion::None => (0.0, false),
            DensityDiffusion::MolteniColagrossi { delta } => (delta, false),
            DensityDiffusion::Fourtakas { delta } => (delta, true),
        };
        let g = b.config().gravity;
        let term = || ContinuityTerm {
            per_material: per_material.clone(),
            delta,
            h,
            g,
            vol: Vec::new(),
            walls_move: true,
        };
        let several = materials.len() > 1;
        b.use_density_rate();
        // The variant with the loops the scene needs, chosen once here.
        match (several, delta > 0.0, fourtakas) {
            (false, false, _) => {
                b.add_pair_term(PairStage::Density, Continuity::<V, false, 0>(term()))
            }
            (false, true, false) => {
                b.add_pair_term(PairStage::Density, Continuity::<V, false, 1>(term()))
            }
            (false, true, true) => {
                b.add_pair_term(PairStage::Density, Continuity::<V, false, 2>(term()))
            }
            (true, false, _) => {
                b.add_pair_term(PairStage::Density, Continuity::<V, true, 0>(term()))
            }
            (true, true, false) => {
                b.add_pair_term(PairStage::Density, Continuity::<V, true, 1>(term()))
            }
            (true, true, true) => {
                b.add_pair_term(PairStage::Density, Continuity::<V, true, 2>(term()))
            }
        };
        Ok(())
    }
}

/// The constants density diffusion needs for one material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffusionConstants {
    /// Speed of sound `c0`.
    pub c0: f64,
    /// `rho0 / B` of the Tait equation (0 without it).
    pub hydro: f64,
    /// The hydrostatic density difference of the Tait equation (it holds `rho0`).
    pub hydrostatic: Hydrostatic,
}

/// Resolved parameters of the continuity term.
#[derive(Clone, Debug)]
struct ContinuityTerm<V: Vector> {
    per_material: Vec<DiffusionConstants>,
    delta: f64,
    h: f64,
    g: V,
    /// `m_b / rho_b` of every particle, for the pass under way.
    vol: Vec<f64>,
    /// Whether any wall particle has a velocity, for the pass under way.
    walls_move: bool,
}

impl<V: Vector> ContinuityTerm<V> {
    /// The masses, densities and volumes (filled by `prepare` only with `SEVERAL` materials
    /// or diffusion) of all particles, cut to one length so that one bounds check on a
    /// neighbour's index serves them all; and the fluid count.
    #[inline(always)]
    fn arrays<'a, const SEVERAL: bool, const DIFFUSION: u8>(
        &'a self,
        p: &'a Particles<V>,
    ) -> (&'a [f64], &'a [f64], &'a [f64], usize) {
        let n = p.len();
        let vol = if SEVERAL || DIFFUSION > 0 {
            &self.vol[..n]
        } else {
            &self.vol[..]
        };
        (&p.mass[..n], &p.rho[..n], vol, p.n_fluid)
    }
}

/// The continuity rate with diffusion `DIFFUSION` (0 none, 1 Molteni-Colagrossi,
/// 2 Fourtakas), for one material or `SEVERAL`.
struct Continuity<V: Vector, const SEVERAL: bool, const DIFFUSION: u8>(ContinuityTerm<V>);

impl<V: Vector, const SEVERAL: bool, const DIFFUSION: u8> Continuity<V, SEVERAL, DIFFUSION> {
    /// The loop of [`PairTerm::add_pairs`] with diffusion from a fluid particle `a`, for one
    /// material (not `SEVERAL`), over pairs of neighbours in two lanes (the same operations
    /// in the same order, so the same result to the bit); returns what is left for the
    /// scalar loop: the odd neighbour, or everything from the first pair whose hydrostatic
    /// difference needs `powf`.
    #[inline(always)]
    fn diffuse_two_at_a_time<'n, 'r>(
        &self,
        p: &Particles<V>,
        a: usize,
        nbrs: &'n [Neighbour<V>],
        d: &mut f64,
        reaction: &'r mut [PairSum<V>],
    ) -> (&'n [Neighbour<V>], &'r mut [PairSum<V>]) {
        let t = &self.0;
        let (mass, rho, vol, nf) = t.arrays::<SEVERAL, DIFFUSION>(p);
        let k = t.per_material[0];
        let coef = f64x2::splat(2.0 * t.delta * t.h * k.c0);
        let (rho_a, w_a, vol_a) = (f64x2::splat(rho[a]), f64x2::splat(mass[a]), vol[a]);
        let hydro = f64x2::splat(k.hydro);
        let even = nbrs.len().min(reaction.len()) & !1;
        let mut done = 0;
        for (n, r) in nbrs[..even]
            .chunks_exact(2)
            .zip(reaction[..even].chunks_exact_mut(2))
        {
            let (n0, n1) = (&n[0], &n[1]);
            let (b0, b1) = (n0.b, n1.b);
            let psi = rho_a - lanes(rho[b0], rho[b1]);
            let (psi_a, psi_b) = if DIFFUSION == 2 {
                let x = hydro * lanes(t.g.dot(n0.r), t.g.dot(n1.r));
                let Some((h_ab, h_ba)) = k.hydrostatic.pair_x2(x) else {
                    break;
                };
                (psi - h_ab, -psi - h_ba)
            } else {
                (psi, -psi)
            };
            let f = lanes(n0.f, n1.f);
            let fv = f * lanes(n0.vr, n1.vr);
            let (da, db) = (lanes(mass[b0], mass[b1]) * fv, w_a * fv);
            // Masked to fluid neighbours; r dW/dr = F r^2.
            let same = |b: usize| f64::from_bits(u64::from(b < nf).wrapping_neg());
            let g = coef * f * lanes(n0.r2, n1.r2) * lanes(n0.inv_r2, n1.inv_r2);
            let g = g & lanes(same(b0), same(b1));
            let [da0, da1] = (da + g * psi_a * lanes(vol[b0], vol[b1])).to_array();
            let [db0, db1] = (db + g * psi_b * f64x2::splat(vol_a)).to_array();
            *d += da0;
            *d += da1;
            r[0].drho += db0;
            r[1].drho += db1;
            done += 2;
        }
        (&nbrs[done..], &mut reaction[done..])
    }
}

impl<V: Vector, const SEVERAL: bool, const DIFFUSION: u8> PairTerm<V>
    for Continuity<V, SEVERAL, DIFFUSION>
{
    fn name(&self) -> String {
        "continuity".into()
    }

    fn reads(&self) -> Vec<&'static str> {
        vec!["position", "velocity", "mass", "density", "pressure"]
    }

    fn writes(&self) -> Vec<&'static str> {
        vec!["density_rate"]
    }

    fn prepare(&mut self, parts: &Particles<V>) {
        let t = &mut self.0;
        t.walls_move = parts.vel[parts.n_fluid..]
            .par_iter()
            .with_min_len(4096)
            .any(|v| v.length_squared() > 0.0);
        if SEVERAL || DIFFUSION > 0 {
            t.vol.resize(parts.len(), 0.0);
            t.vol
                .par_iter_mut()
                .zip(parts.mass.par_iter().zip(parts.rho.par_iter()))
                .with_min_len(1024)
                .for_each(|(v, (m, r))| *v = m / r);
        }
    }

    #[inline(always)]
    fn add(&self, p: &Particles<V>, a: usize, nbrs: &[Neighbour<V>], sum: &mut PairSum<V>) {
        let t = &self.0;
        let (mass, rho, vol, nf) = t.arrays::<SEVERAL, DIFFUSION>(p);
        let rho_a = rho[a];
        let m_a = if SEVERAL { p.material[a] } else { 0 };
        let k = t.per_material[usize::from(m_a)];
        // The rate of the continuity equation: `m_b F_ab v_ab . r_ab` (`V_b ...` with
        // several materials, scaled by `rho_a` after the sum).
        let rate = |n: &Neighbour<V>| {
            let b = n.b;
            let w = if SEVERAL { vol[b] } else { mass[b] };
            w * n.f * n.vr
        };
        let (mut d, mut diff) = (0.0, 0.0);
        if DIFFUSION > 0 && a < nf {
            // One sweep for both sums; the diffusion term is masked (not branched) to the
            // fluid neighbours of `a`'s material.
            for n in nbrs {
                let b = n.b;
                d += rate(n);
                let same = b < nf && (!SEVERAL || p.material[b] == m_a);
                let mut psi = rho_a - rho[b];
                if DIFFUSION == 2 {
                    psi -= k.hydrostatic.at(k.hydro * t.g.dot(n.r));
                }
                // r dW/dr = F r^2.
                let term = 2.0 * psi * n.f * n.r2 * n.inv_r2 * vol[b];
                diff += if same { term } else { 0.0 };
            }
        } else {
            for n in nbrs {
                d += rate(n);
            }
        }
        let d = if SEVERAL { rho_a * d } else { d };
        sum.drho += d + t.delta * t.h * k.c0 * diff;
    }

    fn symmetric(&self) -> bool {
        true
    }

    /// Two walls add to each other's rate only when they move apart or together (the
    /// diffusion is between fluid particles only); walls that all stand still need no
    /// wall-wall pairs.
    fn wall_pairs(&self) -> bool {
        self.0.walls_move
    }

    /// Both shares of a pair: the rate `F_ab v_ab . r_ab` is the same seen from either side,
    /// weighted by the other's mass (volume); the diffusion `psi` of `b` is `rho_b - rho_a`
    /// less the hydrostatic difference along `r_ba = -r_ab`.
    #[inline(always)]
    fn add_pairs(
        &self,
        p: &Particles<V>,
        a: usize,
        nbrs: &[Neighbour<V>],
        sum: &mut PairSum<V>,
        reaction: &mut [PairSum<V>],
    ) {
        let t = &self.0;
        let (mass, rho, vol, nf) = t.arrays::<SEVERAL, DIFFUSION>(p);
        let rho_a = rho[a];
        let m_a = if SEVERAL { p.material[a] } else { 0 };
        let k = t.per_material[usize::from(m_a)];
        let w_a = if SEVERAL { vol[a] } else { mass[a] };
        // The rate shares of `a` and `b`.
        let rate = |n: &Neighbour<V>| {
            let b = n.b;
            let fv = n.f * n.vr;
            if SEVERAL {
                (rho_a * vol[b] * fv, rho[b] * w_a * fv)
            } else {
                (mass[b] * fv, w_a * fv)
            }
        };
        let mut d = 0.0;
        if DIFFUSION == 0 || a >= nf {
            // No diffusion, or a wall: the diffusion is between fluid particles only.
            for (n, r) in nbrs.iter().zip(reaction) {
                let (da, db) = rate(n);
                d += da;
                r.drho += db;
            }
        } else {
            let (coef, vol_a) = (2.0 * t.delta * t.h * k.c0, vol[a]);
            let (nbrs, reaction) = if SEVERAL {
                (nbrs, reaction)
            } else {
                self.diffuse_two_at_a_time(p, a, nbrs, &mut d, reaction)
            };
            for (n, r) in nbrs.iter().zip(reaction) {
                let b = n.b;
                let (mut da, mut db) = rate(n);
                // Masked, not branched, to fluid neighbours of `a`'s material;
                // r dW/dr = F r^2.
                let same = b < nf && (!SEVERAL || p.material[b] == m_a);
                let g = if same {
                    coef * n.f * n.r2 * n.inv_r2
                } else {
                    0.0
                };
                let psi = rho_a - rho[b];
                let (psi_a, psi_b) = if DIFFUSION == 2 {
                    let (h_ab, h_ba) = k.hydrostatic.pair(k.hydro * t.g.dot(n.r));
                    (psi - h_ab, -psi - h_ba)
                } else {
                    (psi, -psi)
                };
                da += g * psi_a * vol[b];
                db += g * psi_b * vol_a;
                d += da;
                r.drho += db;
            }
        }
        sum.drho += d;
    }
}

/// The hydrostatic density difference of the Tait equation between two particles,
/// `rho_ab^H = rho0 ((1 + x)^(1/gamma) - 1)` with `x = rho0 g . r_ab / B` (Fourtakas et al.
/// 2019, eq. 14), by its third-order Taylor series `rho0 (c1 x + c2 x^2 + c3 x^3)` for
/// `|x| < 1e-3` (relative error below 1e-9; `x` is of order 1e-4 between neighbours) and by
/// `powf` otherwise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hydrostatic {
    rho0: f64,
    e: f64,
    /// `rho0 e`, `rho0 e (e - 1) / 2`, `rho0 e (e - 1) (e - 2) / 6` with `e = 1 / gamma`.
    c: [f64; 3],
}

impl Hydrostatic {
    /// The difference for rest density `rho0` and the Tait exponent `gamma`.
    pub fn new(rho0: f64, gamma: f64) -> Self {
        let e = 1.0 / gamma;
        Hydrostatic {
            rho0,
            e,
            c: [
                rho0 * e,
                rho0 * e * (e - 1.0) / 2.0,
                rho0 * e * (e - 1.0) * (e - 2.0) / 6.0,
            ],
        }
    }

    /// [`Self::pair`] of two `x` at once by the series, or `None` when a lane needs `powf`.
    #[inline(always)]
    pub(crate) fn pair_x2(&self, x: f64x2) -> Option<(f64x2, f64x2)> {
        if !x.abs().simd_lt(f64x2::splat(1e-3)).all() {
            return None;
        }
        let [c1, c2, c3] = self.c.map(f64x2::splat);
        let x2 = x * x;
        let odd = x * (c1 + c3 * x2);
        let even = c2 * x2;
        Some((even + odd, even - odd))
    }

    /// `rho^H(x)`.
    ///
    /// ```
    /// use sph_core::density::continuity::Hydrostatic;
    /// let h = Hydrostatic::new(1000.0, 7.0);
    /// let x = 2e-4;
    /// assert!((h.at(x) - 1000.0 * ((1.0f64 + x).powf(1.0 / 7.0) - 1.0)).abs() < 1e-12);
    /// ```
    #[inline(always)]
    pub fn at(&self, x: f64) -> f64 {
        self.pair(x).0
    }

    /// `(rho^H(x), rho^H(-x))`, the differences seen from `a` and from `b` (`r_ba = -r_ab`),
    /// from one series: its odd part changes sign, its even part does not.
    #[inline(always)]
    pub fn pair(&self, x: f64) -> (f64, f64) {
        if x.abs() < 1e-3 {
            let [c1, c2, c3] = self.c;
            let x2 = x * x;
            let odd = x * (c1 + c3 * x2);
            let even = c2 * x2;
            (even + odd, even - odd)
        } else {
            let h = |x: f64| self.rho0 * ((1.0 + x).powf(self.e) - 1.0);
            (h(x), h(-x))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Hydrostatic;

    #[test]
    fn two_lanes_of_the_hydrostatic_series_are_the_scalar_ones() {
        let h = Hydrostatic::new(1000.0, 7.0);
        let xs = [-9.9e-4, -1e-5, 0.0, 3e-6, 2e-4, 9.9e-4];
        for pair in xs.windows(2) {
            let (ab, ba) = h.pair_x2(wide::f64x2::from([pair[0], pair[1]])).unwrap();
            for (lane, &x) in pair.iter().enumerate() {
                let (want_ab, want_ba) = h.pair(x);
                assert_eq!(ab.to_array()[lane].to_bits(), want_ab.to_bits(), "x = {x}");
                assert_eq!(ba.to_array()[lane].to_bits(), want_ba.to_bits(), "x = {x}");
            }
        }
        // A lane beyond the series' range leaves the pair to `powf`.
        assert!(h.pair_x2(wide::f64x2::from([2e-4, 1e-3])).is_none());
        assert!(h.pair_x2(wide::f64x2::from([-0.2, 0.0])).is_none());
    }

    #[test]
    fn the_hydrostatic_series_matches_powf_on_both_sides() {
        let h = Hydrostatic::new(1000.0, 7.0);
        let exact = |x: f64| 1000.0 * ((1.0f64 + x).powf(1.0 / 7.0) - 1.0);
        for x in [-9e-4, -1e-5, 0.0, 3e-6, 2e-4, 9.9e-4, 0.01, -0.2] {
            let (ab, ba) = h.pair(x);
            // 1e-9 relative to rho0 x, and exact at x = 0.
            let tol = 1e-9 * 1000.0 * x.abs();
            assert!(
                (ab - exact(x)).abs() <= tol,
                "x = {x}: {ab} against {}",
                exact(x)
            );
            assert!(
                (ba - exact(-x)).abs() <= tol,
                "x = {x}: {ba} against {}",
                exact(-x)
            );
        }
    }
}
