//! Laminar viscosity of Morris, Fox & Zhu 1997 (J. Comput. Phys. 136, 214, eq. 8) with
//! `mu = rho nu`:
//! `dv_a/dt += sum_b m_b nu (rho_a + rho_b) / (rho_a rho_b) (r_ab . grad_a W_ab) / (r_ab^2 + 0.01 h^2) v_ab`.
//! Adds the viscous time-step limit `dt <= 0.125 h^2 / nu`.

use crate::builder::SimBuilder;
use crate::model::{BuildError, Model, ParamError, Slot};
use crate::neighbours::NeighbourList;
use crate::particles::Particles;
use crate::schedule::SphSet;
use crate::timestep::DtLimits;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Laminar viscosity parameters.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaminarViscosity {
    /// Kinematic viscosity `nu` (m^2/s; 1e-6 for water).
    pub nu: f64,
}

impl Model for LaminarViscosity {
    const NAME: &'static str = "Laminar";
    const SLOT: Slot = Slot::Viscosity;
    fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_range("nu", self.nu, 0.0, 1e3)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        b.insert_resource(*self);
        b.add_systems(SphSet::TimeStep, viscous_limit::<V>);
        b.add_systems(SphSet::Forces, laminar_viscosity::<V>);
        Ok(())
    }
}

/// Viscous limit `0.125 h^2 / nu`.
pub fn viscous_limit<V: Vector>(
    visc: Res<LaminarViscosity>,
    props: Res<crate::builder::FluidProperties>,
    mut limits: ResMut<DtLimits>,
) {
    if visc.nu > 0.0 {
        limits.push("viscous", 0.125 * props.h * props.h / visc.nu);
    }
}

/// Adds the laminar viscous acceleration to every fluid particle.
pub fn laminar_viscosity<V: Vector>(
    mut parts: ResMut<Particles<V>>,
    list: Res<NeighbourList>,
    visc: Res<LaminarViscosity>,
    props: Res<crate::builder::FluidProperties>,
) {
    let p = &mut *parts;
    let (pos, vel, mass, rho) = (&p.pos, &p.vel, &p.mass, &p.rho);
    let h = props.h;
    let eta2 = 0.01 * h * h;
    let nu = visc.nu;
    p.acc
        .par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(a, acc)| {
            let mut s = V::ZERO;
            list.for_each(pos, a, |b, r_ab, f| {
                // r_ab . grad W / (r^2 + eta^2) = F r^2 / (r^2 + eta^2).
                let r2 = r_ab.length_squared();
                let coef =
                    mass[b] * nu * (rho[a] + rho[b]) / (rho[a] * rho[b]) * f * r2 / (r2 + eta2);
                s += (vel[a] - vel[b]) * coef;
            });
            *acc += s;
        });
}
