//! Continuity density `d rho_a/dt = sum_b m_b v_ab . grad_a W_ab` (Monaghan 1992, eq. 2.3),
//! with an optional density-diffusion term (delta-SPH) between fluid particles:
//!
//! `D_a += delta h c0 sum_b 2 psi_ab (r_ab . grad_a W_ab) / (r_ab^2 + 0.01 h^2) m_b / rho_b`
//!
//! - Molteni & Colagrossi 2009 (Comput. Phys. Commun. 180, 861): `psi_ab = rho_a - rho_b`.
//! - Fourtakas et al. 2019 (Comput. Fluids 190, 346): only the dynamic part diffuses,
//!   `psi_ab = (rho_a - rho_b) - rho_ab^H` with the hydrostatic difference
//!   `rho_ab^H = rho0 ((1 + rho0 g . r_ab / B)^(1/gamma) - 1)` of the Tait equation.

use crate::builder::{FluidProperties, Gravity, SimBuilder};
use crate::eos::TaitEos;
use crate::model::{BuildError, Model, ParamError, Slot};
use crate::neighbours::NeighbourList;
use crate::particles::Particles;
use crate::schedule::SphSet;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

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
        let tait = b.world_mut().get_resource::<TaitEos>().copied();
        let hydro = match (self.diffusion, tait) {
            (DensityDiffusion::Fourtakas { .. }, None) => {
                return Err(BuildError::Requires {
                    model: "Continuity with Fourtakas diffusion".into(),
                    needs: "the Tait equation of state".into(),
                });
            }
            (_, Some(t)) => (t.b, t.gamma),
            (_, None) => (1.0, 1.0),
        };
        b.insert_resource(ContinuityConfig {
            diffusion: self.diffusion,
            tait_b: hydro.0,
            gamma: hydro.1,
        });
        b.use_density_rate();
        b.add_systems(SphSet::Density, continuity::<V>);
        Ok(())
    }
}

/// Resolved parameters of [`continuity`].
#[derive(Resource, Clone, Copy, Debug)]
pub struct ContinuityConfig {
    /// Diffusion term.
    pub diffusion: DensityDiffusion,
    /// Tait stiffness `B` (for the Fourtakas hydrostatic part).
    pub tait_b: f64,
    /// Tait exponent.
    pub gamma: f64,
}

/// Density rate of every particle from the continuity equation plus diffusion.
pub fn continuity<V: Vector>(
    mut parts: ResMut<Particles<V>>,
    list: Res<NeighbourList>,
    cfg: Res<ContinuityConfig>,
    props: Res<FluidProperties>,
    gravity: Res<Gravity<V>>,
) {
    let p = &mut *parts;
    let (pos, vel, mass, rho, nf) = (&p.pos, &p.vel, &p.mass, &p.rho, p.n_fluid);
    let h = props.h;
    let eta2 = 0.01 * h * h;
    let rho0 = props.rest_density;
    let (delta, fourtakas) = match cfg.diffusion {
        DensityDiffusion::None => (0.0, false),
        DensityDiffusion::MolteniColagrossi { delta } => (delta, false),
        DensityDiffusion::Fourtakas { delta } => (delta, true),
    };
    let diffuse = delta > 0.0;
    let coef = delta * h * props.sound_speed;
    let (g, inv_gamma, hydro) = (gravity.0, 1.0 / cfg.gamma, rho0 / cfg.tait_b);
    p.drho
        .par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(a, out)| {
            let (va, rho_a) = (vel[a], rho[a]);
            let fluid_a = a < nf;
            let (mut d, mut diff) = (0.0, 0.0);
            list.for_each(pos, a, |b, r_ab, f| {
                d += mass[b] * f * (va - vel[b]).dot(r_ab);
                if diffuse && fluid_a && b < nf {
                    let mut psi = rho_a - rho[b];
                    if fourtakas {
                        psi -= rho0 * (pow_1p(hydro * g.dot(r_ab), inv_gamma) - 1.0);
                    }
                    // r dW/dr = F r^2.
                    let r2 = r_ab.length_squared();
                    diff += 2.0 * psi * f * r2 / (r2 + eta2) * mass[b] / rho[b];
                }
            });
            *out = d + coef * diff;
        });
}

/// `(1 + x)^e`: a third-order Taylor series for `|x| < 1e-3` (relative error below 1e-12,
/// and the hydrostatic `x = rho0 g . r_ab / B` is of order 1e-4), `powf` otherwise.
#[inline(always)]
fn pow_1p(x: f64, e: f64) -> f64 {
    if x.abs() < 1e-3 {
        1.0 + e * x * (1.0 + 0.5 * (e - 1.0) * x * (1.0 + (e - 2.0) / 3.0 * x))
    } else {
        (1.0 + x).powf(e)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn pow_1p_matches_powf() {
        for x in [-9e-4, -1e-5, 0.0, 3e-6, 2e-4, 9.9e-4, 0.01, -0.2] {
            let e = 1.0 / 7.0;
            let exact = (1.0f64 + x).powf(e);
            assert!((super::pow_1p(x, e) - exact).abs() < 1e-13, "x = {x}");
        }
    }
}
