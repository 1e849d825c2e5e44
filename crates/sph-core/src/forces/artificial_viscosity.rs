//! Monaghan artificial viscosity (Monaghan 1992, eq. 4.1):
//! `dv_a/dt -= sum_b m_b Pi_ab grad_a W_ab`, with, for approaching pairs (`v_ab . r_ab < 0`),
//! `Pi_ab = (-alpha c0 mu_ab + beta mu_ab^2) / rho_ab`, `mu_ab = h v_ab . r_ab / (r_ab^2 + 0.01 h^2)`,
//! `rho_ab = (rho_a + rho_b) / 2`; zero for receding pairs. With several materials `c0` is
//! the pair's mean `(c_a + c_b) / 2`.

use crate::builder::{FluidProperties, SimBuilder};
use crate::material::Materials;
use crate::model::{BuildError, Model, ParamError, Slot};
use crate::neighbours::NeighbourList;
use crate::particles::Particles;
use crate::schedule::SphSet;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Artificial viscosity parameters.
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
        b.add_systems(SphSet::Forces, artificial_viscosity::<V>);
        Ok(())
    }
}

/// Adds the artificial-viscosity acceleration to every fluid particle.
pub fn artificial_viscosity<V: Vector>(
    mut parts: ResMut<Particles<V>>,
    list: Res<NeighbourList>,
    visc: Res<ArtificialViscosity>,
    props: Res<FluidProperties>,
    materials: Res<Materials>,
) {
    let p = &mut *parts;
    let (pos, vel, mass, rho, material) = (&p.pos, &p.vel, &p.mass, &p.rho, &p.material);
    let h = props.h;
    let eta2 = 0.01 * h * h;
    let beta = visc.beta;
    let several = !material.is_empty();
    let alpha_c_of = |a: usize, b: usize| {
        if several {
            let c = |i: usize| materials.0[usize::from(material[i])].sound_speed;
            visc.alpha * 0.5 * (c(a) + c(b))
        } else {
            visc.alpha * props.sound_speed
        }
    };
    p.acc
        .par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(a, acc)| {
            let mut s = V::ZERO;
            list.for_each(pos, a, |b, r_ab, f| {
                let vr = (vel[a] - vel[b]).dot(r_ab);
                if vr < 0.0 {
                    let mu = h * vr / (r_ab.length_squared() + eta2);
                    let pi = (-alpha_c_of(a, b) * mu + beta * mu * mu) / (0.5 * (rho[a] + rho[b]));
                    s -= r_ab * (f * mass[b] * pi);
                }
            });
            *acc += s;
        });
}
