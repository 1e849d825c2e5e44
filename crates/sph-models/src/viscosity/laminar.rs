//! Laminar viscosity of Morris, Fox & Zhu 1997 (J. Comput. Phys. 136, 214, eq. 8) with
//! `mu = rho nu`:
//! `dv_a/dt += sum_b m_b nu (rho_a + rho_b) / (rho_a rho_b) (r_ab . grad_a W_ab) / (r_ab^2 + 0.01 h^2) v_ab`.
//! Adds the viscous time-step limit `dt <= 0.125 h^2 / nu_max`.
//!
//! `nu` is the model's `nu`, or a material's own viscosity where it sets one. With several
//! materials the pair term uses `mu_a + mu_b = rho_a nu_a + rho_b nu_b` in place of
//! `nu (rho_a + rho_b)`; a wall particle takes the viscosity of the fluid particle it meets.
//!
//! **Lattice correction.** On the particle lattice the scene starts from, the sum returns
//! only a fraction [`lattice_response`] of the Laplacian of a quadratic velocity field
//! (0.980 for Wendland C2 at `h = 1.414 dx` in 2D: 0.8 points from the lattice sum of the
//! kernel, 1.2 from `eta`), so the fluid is that much less viscous than its `nu`: plane
//! Poiseuille flow runs 2.1 % too fast at steady state. With `lattice_correction: true` the
//! term divides `nu` by that fraction, which makes the operator exact for quadratic fields
//! on that lattice (Poiseuille within 0.07 %). Where the particles leave the lattice (the
//! Taylor-Green vortex with shifting) the correction is no longer exact and only adds to
//! the other dissipation there: the vortex's decay rate at 50 x 50 goes from +2.1 % to
//! +6.8 % (measured 2026-12-18). The response is that of the square (cubic) lattice of
//! spacing `dx` that blocks are filled on; particles read from a file or jittered start
//! elsewhere. Off by default, the operator of Morris et al. and of the peer codes.

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};
use sph_core::builder::SimBuilder;
use sph_core::interaction::{Acceleration, ETA2_PER_H2, Neighbour, PairStage, PairTerm};
use sph_core::kernel::{Kernel, KernelShape};
use sph_core::model::{BuildError, Model, ParamError, Slot};
use sph_core::particles::Particles;
use sph_core::schedule::SphSet;
use sph_core::timestep::DtLimits;
use sph_core::vector::Vector;

/// Laminar viscosity parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Laminar {
    /// Kinematic viscosity `nu` (m^2/s; 1e-6 for water) of every material that does not set
    /// its own; may be left out when every material sets one.
    #[serde(default)]
    pub nu: Option<f64>,
    /// Divide `nu` by the operator's [`lattice_response`] on the starting lattice (see the
    /// module documentation); default false.
    #[serde(default)]
    pub lattice_correction: bool,
}

impl Model for Laminar {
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
        let nu = if self.lattice_correction {
            let (dx, h) = (b.config().dx, b.config().h);
            let eta2 = ETA2_PER_H2 * h * h;
            let response = sph_core::with_kernel!(b.kernel(), K => {
                lattice_response(&Kernel::<K>::new(h, V::DIM), dx, V::DIM, eta2)
            });
            nu.iter().map(|nu| nu / response).collect()
        } else {
            nu
        };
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

/// The response of Morris's operator to a quadratic field on the square (cubic) lattice of
/// spacing `dx` that the scene starts from, at a particle the lattice surrounds:
/// `S = -(1/d) sum_{b != a} dx^d r_b^3 W'(r_b) / (r_b^2 + eta^2)`, the lattice sum of
/// `dx^d (r . grad W) r^2 / (r^2 + eta^2)` over the neighbours, whose integral is 1 for
/// `eta = 0` (`-(1/d) int r W'(r) dV = 1`). The operator gives `S` times the exact
/// Laplacian of any quadratic field there: for `u = y^2`,
/// `2 sum_b V_b (r_ab . grad_a W_ab) / (r_ab^2 + eta^2) (u_a - u_b) = 2 S`.
///
/// ```
/// use sph_models::viscosity::laminar::lattice_response;
/// use sph_core::kernel::{Kernel, WendlandC2};
/// let (dx, h) = (1.0, 1.414);
/// let with_eta = lattice_response(&Kernel::<WendlandC2>::new(h, 2), dx, 2, 0.01 * h * h);
/// let without = lattice_response(&Kernel::<WendlandC2>::new(h, 2), dx, 2, 0.0);
/// assert!((with_eta - 0.980).abs() < 1e-3 && (without - 0.992).abs() < 1e-3);
/// ```
pub fn lattice_response<K: KernelShape>(kernel: &Kernel<K>, dx: f64, dim: usize, eta2: f64) -> f64 {
    let reach = (kernel.radius() / dx).ceil() as i64;
    let span = -reach..=reach;
    let third = if dim == 3 { span.clone() } else { 0..=0 };
    let mut sum = 0.0;
    for i in span.clone() {
        for j in span.clone() {
            for k in third.clone() {
                let r2 = ((i * i + j * j + k * k) as f64) * dx * dx;
                if r2 > 0.0 {
                    let r = r2.sqrt();
                    sum += r2 * r * kernel.dw_dr(r) / (r2 + eta2);
                }
            }
        }
    }
    -sum * dx.powi(dim as i32) / dim as f64
}

/// The kinematic viscosity `nu` of every material (m^2/s), in the order of
/// [`Materials`](sph_core::material::Materials), as the term applies it: divided by the
/// [`lattice_response`] with `lattice_correction`.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct KinematicViscosity(pub Vec<f64>);

/// Viscous limit `0.125 h^2 / nu_max`.
pub fn viscous_limit<V: Vector>(
    visc: Res<KinematicViscosity>,
    props: Res<sph_core::builder::FluidProperties>,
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
        let (rho, b) = (&p.rho[..p.len()], n.b);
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
    type Rate = Acceleration<V>;

    fn name(&self) -> String {
        "laminar_viscosity".into()
    }

    fn reads(&self) -> Vec<&'static str> {
        vec!["position", "velocity", "mass", "density"]
    }

    #[inline(always)]
    fn pair(&self, p: &Particles<V>, a: usize, n: &Neighbour<V>) -> Self::Rate {
        self.both(p, a, n).0
    }

    /// `m_b v_ab` times the [coefficient](LaminarTerm::coefficient) to `a`, `-m_a v_ab` times
    /// it to `b` (the coefficient is the same both ways).
    #[inline(always)]
    fn both(&self, p: &Particles<V>, a: usize, n: &Neighbour<V>) -> (Self::Rate, Self::Rate) {
        // Cut to one length, so that one bounds check on `b` serves all.
        let (vel, mass) = (&p.pair_velocity()[..p.len()], &p.mass[..p.len()]);
        let coef = self.coefficient(p, a, n);
        let vab = vel[a] - vel[n.b];
        (
            Acceleration(vab * (mass[n.b] * coef)),
            Acceleration(-(vab * (mass[a] * coef))),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_core::kernel::{CubicSpline, QuinticSpline, WendlandC2, WendlandC4};

    /// The lattice sum tends to the integral, 1, as the support holds more particles
    /// (`eta = 0`), in 2D and 3D, for every kernel.
    #[test]
    fn the_lattice_response_tends_to_the_exact_laplacian_on_finer_lattices() {
        fn check<K: KernelShape>() {
            for dim in [2, 3] {
                let kernel = Kernel::<K>::new(1.0, dim);
                let coarse = lattice_response(&kernel, 1.0 / 1.414, dim, 0.0);
                let fine = lattice_response(&kernel, 1.0 / 4.0, dim, 0.0);
                assert!(
                    (fine - 1.0).abs() < 1e-3,
                    "{} in {dim}D at h = 4 dx: {fine}",
                    K::NAME
                );
                assert!(
                    (fine - 1.0).abs() < (coarse - 1.0).abs() || (coarse - 1.0).abs() < 1e-3,
                    "{} in {dim}D: {coarse} at h = 1.414 dx, {fine} at 4 dx",
                    K::NAME
                );
            }
        }
        check::<CubicSpline>();
        check::<WendlandC2>();
        check::<WendlandC4>();
        check::<QuinticSpline>();
    }

    /// `eta` lowers the response: the regularised `1 / (r^2 + eta^2)` is smaller.
    #[test]
    fn eta_lowers_the_lattice_response() {
        let kernel = Kernel::<WendlandC2>::new(1.414, 2);
        let with = lattice_response(&kernel, 1.0, 2, 0.01 * 1.414 * 1.414);
        let without = lattice_response(&kernel, 1.0, 2, 0.0);
        assert!(with < without, "{with} against {without}");
    }
}
