//! Laminar viscosity of Morris, Fox & Zhu 1997 (J. Comput. Phys. 136, 214, eq. 8) with
//! `mu = rho nu`:
//! `dv_a/dt += sum_b m_b nu (rho_a + rho_b) / (rho_a rho_b) (r_ab . grad_a W_ab) / (r_ab^2 + 0.01 h^2) v_ab`.
//! Adds the viscous time-step limit `dt <= 0.125 h^2 / nu_max`.
//!
//! `nu` is the model's `nu`, or a material's own viscosity where it sets one. With several
//! materials the pair term uses `mu_a + mu_b = rho_a nu_a + rho_b nu_b` in place of
//! `nu (rho_a + rho_b)`; a wall particle takes the viscosity of the fluid particle it meets.

use crate::builder::SimBuilder;
use crate::interaction::{Neighbour, PairStage, PairSum, PairTerm};
use crate::model::{BuildError, Model, ParamError, Slot};
use crate::particles::Particles;
use crate::schedule::SphSet;
use crate::timestep::DtLimits;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

/// Laminar viscosity parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaminarViscosity {
    /// Kinematic viscosity `nu` (m^2/s; 1e-6 for water) of every material that does not set
    /// its own; may be left out when every material sets one.
    #[serde(default)]
    pub nu: Option<f64>,
}

impl Model for LaminarViscosity {
    const NAME: &'static str = "Laminar";
    const SLOT: Slot = Slot::Viscosity;
    fn validate(&self) -> Result<(), ParamError> {
        match self.nu {
            Some(nu) => ParamError::check_range("nu", nu, 0.0, 1e3),
            None => Ok(()),
        }
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        let nu = b
            .config()
            .materials
            .iter()
            .map(|m| {
                m.viscosity.or(self.nu).ok_or_else(|| BuildError::Requires {
                    model: Self::NAME.into(),
                    needs: format!(
                        "`nu`, or a viscosity on material `{}` (it sets none)",
                        m.name
                    ),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        if nu.len() > 1 {
            b.add_pair_term(PairStage::Forces, LaminarTerm::<true> { nu: nu.clone() });
        } else {
            b.add_pair_term(PairStage::Forces, LaminarTerm::<false> { nu: nu.clone() });
        }
        b.insert_resource(KinematicViscosity(nu));
        b.add_systems(SphSet::TimeStep, viscous_limit::<V>);
        Ok(())
    }
}

/// The kinematic viscosity `nu` of every material (m^2/s), in the order of
/// [`Materials`](crate::material::Materials).
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct KinematicViscosity(pub Vec<f64>);

/// Viscous limit `0.125 h^2 / nu_max`.
pub fn viscous_limit<V: Vector>(
    visc: Res<KinematicViscosity>,
    props: Res<crate::builder::FluidProperties>,
    mut limits: ResMut<DtLimits>,
) {
    let nu = visc.0.iter().copied().fold(0.0, f64::max);
    if nu > 0.0 {
        limits.push("viscous", 0.125 * props.h * props.h / nu);
    }
}

/// The laminar-viscosity term of the pair pass, for one material or `SEVERAL`.
struct LaminarTerm<const SEVERAL: bool> {
    nu: Vec<f64>,
}

impl<const SEVERAL: bool> LaminarTerm<SEVERAL> {
    /// `(mu_a + mu_b) / (rho_a rho_b) F_ab r_ab^2 / (r_ab^2 + eta^2)` of `a` and its
    /// neighbour `n`, `mu = rho nu` (the same for `b` and `a`). A wall takes the viscosity of
    /// the fluid particle it meets.
    #[inline(always)]
    fn coefficient<V: Vector>(&self, p: &Particles<V>, a: usize, n: &Neighbour<V>) -> f64 {
        let (rho, b) = (&p.rho, n.b);
        let mu_sum = if SEVERAL {
            let own = |i: usize| self.nu[usize::from(p.material[i])];
            let (nu_a, nu_b) = match (a < p.n_fluid, b < p.n_fluid) {
                (true, true) => (own(a), own(b)),
                (true, false) => (own(a), own(a)),
                (false, true) => (own(b), own(b)),
                (false, false) => (0.0, 0.0),
            };
            rho[a] * nu_a + rho[b] * nu_b
        } else {
            self.nu[0] * (rho[a] + rho[b])
        };
        // r_ab . grad W / (r^2 + eta^2) = F r^2 / (r^2 + eta^2).
        mu_sum / (rho[a] * rho[b]) * n.f * n.r2 * n.inv_r2
    }
}

impl<V: Vector, const SEVERAL: bool> PairTerm<V> for LaminarTerm<SEVERAL> {
    fn name(&self) -> String {
        "laminar_viscosity".into()
    }

    #[inline(always)]
    fn add(&self, p: &Particles<V>, a: usize, nbrs: &[Neighbour<V>], sum: &mut PairSum<V>) {
        if !p.is_fluid(a) {
            return;
        }
        let (vel, mass) = (&p.vel, &p.mass);
        let va = vel[a];
        let mut s = V::ZERO;
        for n in nbrs {
            s += (va - vel[n.b]) * (mass[n.b] * self.coefficient(p, a, n));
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
        let (vel, mass) = (&p.vel, &p.mass);
        let (va, m_a) = (vel[a], mass[a]);
        let mut s = V::ZERO;
        for (n, r) in nbrs.iter().zip(reaction) {
            let coef = self.coefficient(p, a, n);
            let vab = va - vel[n.b];
            s += vab * (mass[n.b] * coef);
            r.acc -= vab * (m_a * coef);
        }
        sum.acc += s;
    }
}
