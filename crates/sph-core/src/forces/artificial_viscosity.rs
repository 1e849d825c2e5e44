//! Monaghan artificial viscosity (Monaghan 1992, eq. 4.1):
//! `dv_a/dt -= sum_b m_b Pi_ab grad_a W_ab`, with, for approaching pairs (`v_ab . r_ab < 0`),
//! `Pi_ab = (-alpha c0 mu_ab + beta mu_ab^2) / rho_ab`, `mu_ab = h v_ab . r_ab / (r_ab^2 + 0.01 h^2)`,
//! `rho_ab = (rho_a + rho_b) / 2`; zero for receding pairs. With several materials `c0` is
//! the pair's mean `(c_a + c_b) / 2`.

use crate::builder::SimBuilder;
use crate::interaction::{Neighbour, PairStage, PairSum, PairTerm, lanes};
use crate::model::{BuildError, Model, ParamError, Slot};
use crate::particles::Particles;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};
use wide::f64x2;

/// Artificial viscosity parameters.
/// (A resource too, for wall models that take the same dissipation.)
#[derive(Resource, Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArtificialViscosity {
    /// Linear coefficient `alpha` (0.01 to 0.1 for water).
    pub alpha: f64,
    /// Quadratic coefficient `beta` (default 0).
    #[serde(default)]
    pub beta: f64,
}

impl Model for ArtificialViscosity {
    const NAME: &'static str = "Artificial";
    const SLOT: Slot = Slot::Viscosity;
    fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_range("alpha", self.alpha, 0.0, 1.0)?;
        ParamError::check_range("beta", self.beta, 0.0, 2.0)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        b.insert_resource(*self);
        let h = b.config().h;
        let materials = &b.config().materials;
        let term = ViscosityTerm {
            alpha_c: materials
                .iter()
                .map(|m| self.alpha * m.sound_speed)
                .collect(),
            beta: self.beta,
            h,
        };
        if materials.len() > 1 {
            b.add_pair_term(PairStage::Forces, Viscosity::<true>(term));
        } else {
            b.add_pair_term(PairStage::Forces, Viscosity::<false>(term));
        }
        Ok(())
    }
}

/// Resolved parameters: `alpha c0` of every material.
struct ViscosityTerm {
    alpha_c: Vec<f64>,
    beta: f64,
    h: f64,
}

/// The artificial-viscosity term of the pair pass, for one material or `SEVERAL`.
struct Viscosity<const SEVERAL: bool>(ViscosityTerm);

impl<const SEVERAL: bool> Viscosity<SEVERAL> {
    /// `Pi_ab` of `a` and its neighbour `n` (equal to `Pi_ba`: `v_ab . r_ab = v_ba . r_ba`),
    /// with `rho` the densities of all particles.
    #[inline(always)]
    fn pi<V: Vector>(&self, p: &Particles<V>, rho: &[f64], a: usize, n: &Neighbour<V>) -> f64 {
        let (t, b) = (&self.0, n.b);
        // Receding pairs (v_ab . r_ab >= 0) give mu = 0, so no branch is needed.
        let vr = n.vr.min(0.0);
        let alpha_c = if SEVERAL {
            0.5 * (t.alpha_c[usize::from(p.material[a])] + t.alpha_c[usize::from(p.material[b])])
        } else {
            t.alpha_c[0]
        };
        let mu = t.h * vr * n.inv_r2;
        (-alpha_c * mu + t.beta * mu * mu) / (0.5 * (rho[a] + rho[b]))
    }
}

impl<const SEVERAL: bool> Viscosity<SEVERAL> {
    /// The loop of [`PairTerm::add_pairs`] for one material (not `SEVERAL`) over pairs of
    /// neighbours, the two `Pi_ab` in two lanes (the same operations in the same order, so
    /// the same result to the bit); returns the odd neighbour left over, for the scalar
    /// loop.
    #[inline(always)]
    fn add_two_at_a_time<'n, 'r, V: Vector>(
        &self,
        rho: &[f64],
        mass: &[f64],
        a: usize,
        nbrs: &'n [Neighbour<V>],
        s: &mut V,
        reaction: &'r mut [PairSum<V>],
    ) -> (&'n [Neighbour<V>], &'r mut [PairSum<V>]) {
        let t = &self.0;
        let (h, beta, m_a) = (f64x2::splat(t.h), f64x2::splat(t.beta), mass[a]);
        let (alpha_c, rho_a) = (f64x2::splat(-t.alpha_c[0]), f64x2::splat(rho[a]));
        let even = nbrs.len().min(reaction.len()) & !1;
        let (nbrs, rest) = nbrs.split_at(even);
        let (reaction, rest_reaction) = reaction.split_at_mut(even);
        for (n, r) in nbrs.chunks_exact(2).zip(reaction.chunks_exact_mut(2)) {
            let (n0, n1) = (&n[0], &n[1]);
            let vr = lanes(n0.vr, n1.vr).fast_min(f64x2::ZERO);
            let mu = h * vr * lanes(n0.inv_r2, n1.inv_r2);
            let rho_ab = f64x2::splat(0.5) * (rho_a + lanes(rho[n0.b], rho[n1.b]));
            let pi = (alpha_c * mu + beta * mu * mu) / rho_ab;
            let fpi = lanes(n0.f, n1.f) * pi;
            let [w0, w1] = (fpi * lanes(mass[n0.b], mass[n1.b])).to_array();
            let [u0, u1] = (fpi * f64x2::splat(m_a)).to_array();
            *s -= n0.r * w0;
            *s -= n1.r * w1;
            r[0].acc += n0.r * u0;
            r[1].acc += n1.r * u1;
        }
        (rest, rest_reaction)
    }
}

impl<V: Vector, const SEVERAL: bool> PairTerm<V> for Viscosity<SEVERAL> {
    fn name(&self) -> String {
        "artificial_viscosity".into()
    }

    fn reads(&self) -> Vec<&'static str> {
        vec!["position", "velocity", "mass", "density"]
    }

    fn writes(&self) -> Vec<&'static str> {
        vec!["acceleration"]
    }

    #[inline(always)]
    fn add(&self, p: &Particles<V>, a: usize, nbrs: &[Neighbour<V>], sum: &mut PairSum<V>) {
        if !p.is_fluid(a) {
            return;
        }
        // Cut to one length, so that one bounds check on `b` serves both.
        let (mass, rho) = (&p.mass[..p.len()], &p.rho[..p.len()]);
        let mut s = V::ZERO;
        for n in nbrs {
            s -= n.r * (n.f * mass[n.b] * self.pi(p, rho, a, n));
        }
        sum.acc += s;
    }

    fn symmetric(&self) -> bool {
        true
    }

    /// Walls take no acceleration.
    fn wall_pairs(&self) -> bool {
        false
    }

    #[inline(always)]
    fn add_pairs(
        &self,
        p: &Particles<V>,
        a: usize,
        nbrs: &[Neighbour<V>],
        sum: &mut PairSum<V>,
        reaction: &mut [PairSum<V>],
    ) {
        // Cut to one length, so that one bounds check on `b` serves both.
        let (mass, rho, m_a) = (&p.mass[..p.len()], &p.rho[..p.len()], p.mass[a]);
        let mut s = V::ZERO;
        let (nbrs, reaction) = if SEVERAL {
            (nbrs, reaction)
        } else {
            self.add_two_at_a_time(rho, mass, a, nbrs, &mut s, reaction)
        };
        for (n, r) in nbrs.iter().zip(reaction) {
            // Pi_ab = Pi_ba, and grad_b W_ba = -grad_a W_ab.
            let fpi = n.f * self.pi(p, rho, a, n);
            s -= n.r * (fpi * mass[n.b]);
            r.acc += n.r * (fpi * m_a);
        }
        sum.acc += s;
    }
}
