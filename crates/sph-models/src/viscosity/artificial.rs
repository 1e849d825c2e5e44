//! Monaghan artificial viscosity (Monaghan 1992, eq. 4.1):
//! `dv_a/dt -= sum_b m_b Pi_ab grad_a W_ab`, with, for approaching pairs (`v_ab . r_ab < 0`),
//! `Pi_ab = (-alpha c0 mu_ab + beta mu_ab^2) / rho_ab`, `mu_ab = h v_ab . r_ab / (r_ab^2 + 0.01 h^2)`,
//! `rho_ab = (rho_a + rho_b) / 2`; zero for receding pairs. With several materials `c0` is
//! the pair's mean `(c_a + c_b) / 2`.

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};
use sph_core::builder::SimBuilder;
use sph_core::interaction::{Acceleration, Neighbour, PairStage, PairTerm};
use sph_core::lanes::{F64x2, Lane};
use sph_core::model::{BuildError, Model, ParamError, Slot};
use sph_core::particles::Particles;
use sph_core::vector::Vector;

/// Artificial viscosity parameters.
/// (A resource too, for wall models that take the same dissipation.)
#[derive(Resource, Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Artificial {
    /// Linear coefficient `alpha` (0.01 to 0.1 for water).
    pub alpha: f64,
    /// Quadratic coefficient `beta` (default 0).
    #[serde(default)]
    pub beta: f64,
}

impl Model for Artificial {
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
    /// The formula: `(F_ab Pi_ab m_b, F_ab Pi_ab m_a)` of the pairs `(a, n[i].b)`, one pair
    /// in each lane of `S` (`Pi_ab = Pi_ba`: `v_ab . r_ab = v_ba . r_ba`).
    #[inline(always)]
    fn factors<V: Vector, S: Lane>(
        &self,
        p: &Particles<V>,
        a: usize,
        n: &[Neighbour<V>],
    ) -> (S, S) {
        let t = &self.0;
        // Cut to one length, so that one bounds check on `b` serves both.
        let (mass, rho) = (&p.mass[..p.len()], &p.rho[..p.len()]);
        let at = |x: &[f64]| Neighbour::lanes::<S>(n, |n| x[n.b]);
        // Receding pairs (v_ab . r_ab >= 0) give mu = 0, so no branch is needed.
        let vr = Neighbour::lanes::<S>(n, |n| n.vr).min(S::splat(0.0));
        let alpha_c = if SEVERAL {
            let of = |i: usize| t.alpha_c[usize::from(p.material[i])];
            Neighbour::lanes(n, |n| 0.5 * (of(a) + of(n.b)))
        } else {
            S::splat(t.alpha_c[0])
        };
        let mu = S::splat(t.h) * vr * Neighbour::lanes(n, |n| n.inv_r2);
        let pi = (-alpha_c * mu + S::splat(t.beta) * mu * mu)
            / (S::splat(0.5) * (S::splat(rho[a]) + at(rho)));
        let fpi = Neighbour::lanes::<S>(n, |n| n.f) * pi;
        (fpi * at(mass), fpi * S::splat(mass[a]))
    }
}

impl<V: Vector, const SEVERAL: bool> PairTerm<V> for Viscosity<SEVERAL> {
    type Rate = Acceleration<V>;

    fn name(&self) -> String {
        "artificial_viscosity".into()
    }

    fn reads(&self) -> Vec<&'static str> {
        vec!["position", "velocity", "mass", "density"]
    }

    #[inline(always)]
    fn pair(&self, p: &Particles<V>, a: usize, n: &Neighbour<V>) -> Self::Rate {
        self.both(p, a, n).0
    }

    /// `-m_b Pi_ab F_ab r_ab` to `a`; to `b` the same with `m_a` and `r_ba = -r_ab`.
    #[inline(always)]
    fn both(&self, p: &Particles<V>, a: usize, n: &Neighbour<V>) -> (Self::Rate, Self::Rate) {
        let (w, u): (f64, f64) = self.factors(p, a, std::slice::from_ref(n));
        (Acceleration(-(n.r * w)), Acceleration(n.r * u))
    }

    /// Two pairs in the two lanes of one vector (one division for both).
    const TWO_AT_A_TIME: bool = true;

    #[inline(always)]
    fn both_x2(
        &self,
        p: &Particles<V>,
        a: usize,
        n: &[Neighbour<V>; 2],
    ) -> [(Self::Rate, Self::Rate); 2] {
        let (w, u): (F64x2, F64x2) = self.factors(p, a, n);
        [0, 1].map(|i| {
            (
                Acceleration(-(n[i].r * w.lane(i))),
                Acceleration(n[i].r * u.lane(i)),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::{Viscosity, ViscosityTerm};
    use glam::DVec2;
    use sph_core::interaction::{Neighbour, PairTerm};
    use sph_core::particles::Particles;

    /// The formula in two lanes gives each pair what it gives one pair at a time, to the bit,
    /// approaching and receding pairs alike.
    #[test]
    fn two_pairs_in_lanes_give_what_one_pair_at_a_time_gives() {
        let n = 10;
        let mut p = Particles::<DVec2>::default();
        p.n_fluid = 7;
        p.pos = (0..n)
            .map(|i| DVec2::new(0.01 * i as f64, 0.002 * (i * 3 % 5) as f64))
            .collect();
        p.mass = (0..n).map(|i| 0.1 + 0.003 * i as f64).collect();
        p.rho = (0..n).map(|i| 990.0 + 1.7 * (i * 7 % 9) as f64).collect();
        let term = Viscosity::<false>(ViscosityTerm {
            alpha_c: vec![0.1 * 30.0],
            beta: 0.2,
            h: 0.013,
        });
        for a in 0..n {
            let nbrs: Vec<Neighbour<DVec2>> = (0..n)
                .filter(|&b| b != a)
                .map(|b| {
                    let r = p.pos[a] - p.pos[b];
                    let r2 = r.length_squared();
                    Neighbour {
                        b,
                        r,
                        r2,
                        f: -2e4 / (1.0 + b as f64),
                        inv_r2: 1.0 / (r2 + 1e-6),
                        vr: 0.05 * (b as f64 - 4.5),
                    }
                })
                .collect();
            for two in nbrs.chunks_exact(2) {
                let got = PairTerm::<DVec2>::both_x2(&term, &p, a, two.try_into().unwrap());
                for (i, nb) in two.iter().enumerate() {
                    let one = PairTerm::<DVec2>::both(&term, &p, a, nb);
                    let bits = |v: DVec2| (v.x.to_bits(), v.y.to_bits());
                    assert_eq!(
                        (bits(got[i].0.0), bits(got[i].1.0)),
                        (bits(one.0.0), bits(one.1.0)),
                        "a = {a}, b = {}",
                        nb.b
                    );
                }
            }
        }
    }
}
