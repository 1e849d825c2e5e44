//! Heat conduction: Cleary and Monaghan (1999), "Conduction modelling using smoothed
//! particle hydrodynamics", J. Comput. Phys. 148, 227-264: their conduction term, with the
//! harmonic mean of the two conductivities that keeps the flux continuous where materials
//! meet, here with one conductivity `k`:
//!
//! ```text
//! c dT_a/dt = sum_b (4 m_b / (rho_a rho_b)) (k_a k_b / (k_a + k_b)) (T_a - T_b)
//!                   (r_ab . grad_a W_ab) / (r_ab^2 + eta^2)
//!           = sum_b (2 k m_b / (rho_a rho_b)) (T_a - T_b) F_ab r_ab^2 / (r_ab^2 + eta^2)
//! ```
//!
//! (`grad_a W_ab = F_ab r_ab`, `eta^2 = 0.01 h^2`), the SPH form of `rho c dT/dt = k lap T`.
//! Each pair exchanges `m_a c dT_a/dt = -m_b c dT_b/dt`, so the heat `sum_a m_a c T_a` is
//! conserved to round-off. Walls take no part: a wall is insulated (no flux through it).
//!
//! The model owns two fields: `temperature` (written to frames) and `temperature_rate`
//! (internal). A field term computes the rate from the temperatures; a system of the model
//! advances the temperature once a step, `T += dt dT/dt` (forward Euler on the rate of the
//! step's last evaluation: first order in time, stable for `dt < rho c h^2 / (2 k)` in 2D,
//! and the model keeps `dt <= 0.1 rho c h^2 / k`).

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};
use sph_core::builder::FluidProperties;
use sph_core::field::{Column, Field, FieldDecl};
use sph_core::field_pass::{FieldTerm, Pairs};
use sph_core::interaction::Neighbour;
use sph_core::prelude::*;
use sph_core::simulation::StageCount;
use sph_core::timestep::DtLimits;

/// Temperature `T` (K).
pub struct Temperature;
impl Field for Temperature {
    const NAME: &'static str = "temperature";
    type Value<V: Vector> = f64;
}

/// Its rate `dT/dt` (K/s) from the last evaluation.
pub struct TemperatureRate;
impl Field for TemperatureRate {
    const NAME: &'static str = "temperature_rate";
    type Value<V: Vector> = f64;
}

/// Heat conduction in the fluid (see [the module](self)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeatConduction {
    /// Thermal conductivity `k` (W/(m K)).
    pub conductivity: f64,
    /// Specific heat capacity `c` (J/(kg K)).
    pub heat_capacity: f64,
    /// Temperature of the particles whose block sets none (K).
    pub temperature: f64,
}

impl Model for HeatConduction {
    const NAME: &'static str = "HeatConduction";
    const SLOT: Slot = Slot::Force;
    const FIELDS: &'static [&'static str] = &["temperature", "temperature_rate"];
    fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_range("conductivity", self.conductivity, 0.0, 1e6)?;
        ParamError::check_above("heat_capacity", self.heat_capacity, 0.0)?;
        ParamError::check_finite("temperature", self.temperature)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        let t = b.declare_field::<Temperature>(FieldDecl::new(Self::NAME, self.temperature));
        let rate = b.declare_field::<TemperatureRate>(FieldDecl::new(Self::NAME, 0.0).internal());
        b.add_field_term(ConductionRate {
            temperature: t,
            k_over_c: self.conductivity / self.heat_capacity,
        });
        b.insert_resource(Conduction {
            temperature: t,
            rate,
            diffusivity: self.conductivity / self.heat_capacity,
        });
        b.declare_access(
            Self::NAME,
            SphSet::Integrate,
            &["temperature_rate"],
            &["temperature"],
        );
        b.add_systems(SphSet::TimeStep, conduction_limit);
        b.add_systems(SphSet::Integrate, advance_temperature::<V>);
        Ok(())
    }
}

/// The pair term: what neighbour `b` gives `dT_a/dt`,
/// `(2 k / c) (m_b / (rho_a rho_b)) (T_a - T_b) F_ab r_ab^2 / (r_ab^2 + eta^2)`.
pub struct ConductionRate {
    temperature: Column<f64>,
    k_over_c: f64,
}

impl<V: Vector> FieldTerm<V> for ConductionRate {
    type Out = f64;
    type Sum = f64;
    fn writes(&self) -> &'static str {
        "temperature_rate"
    }
    fn reads(&self) -> Vec<&'static str> {
        vec!["temperature", "mass", "density"]
    }
    /// Walls are insulated: fluid particles exchange heat with fluid neighbours only.
    fn pairs(&self) -> Pairs {
        Pairs::FluidFluid
    }
    #[inline]
    fn pair(&self, p: &Particles<V>, a: usize, n: &Neighbour<V>) -> f64 {
        let t = p.field(self.temperature);
        2.0 * self.k_over_c * p.mass[n.b] / (p.rho[a] * p.rho[n.b])
            * (t[a] - t[n.b])
            * n.f
            * n.r2
            * n.inv_r2
    }
    fn finish(&self, _: &Particles<V>, _a: usize, rate: f64) -> f64 {
        rate
    }
}

/// What the model's systems need: its columns and `k / c`.
#[derive(Resource, Clone, Copy, Debug)]
pub struct Conduction {
    temperature: Column<f64>,
    rate: Column<f64>,
    /// `k / c` (kg/(m s)); the thermal diffusivity is this over the density.
    diffusivity: f64,
}

/// The explicit conduction limit `dt <= 0.1 rho0 c h^2 / k`.
pub fn conduction_limit(
    heat: Res<Conduction>,
    props: Res<FluidProperties>,
    mut limits: ResMut<DtLimits>,
) {
    limits.push(
        "conduction",
        0.1 * props.rest_density * props.h * props.h / heat.diffusivity,
    );
}

/// `T_a += dt dT_a/dt` for every fluid particle, once a step (at its last stage).
pub fn advance_temperature<V: Vector>(
    heat: Res<Conduction>,
    clock: Res<SimClock>,
    stages: Res<StageCount>,
    mut parts: ResMut<Particles<V>>,
) {
    if clock.stage + 1 != stages.0 {
        return;
    }
    let (nf, dt) = (parts.n_fluid, clock.dt);
    let [t, rate] = parts
        .fields
        .scalars
        .get_disjoint_mut([heat.temperature.index(), heat.rate.index()])
        .expect("the two fields have columns of their own");
    for (t, r) in t[..nf].iter_mut().zip(&rate[..nf]) {
        *t += dt * r;
    }
}
