//! Fluid materials: rest density, speed of sound and (optionally) kinematic viscosity.
//!
//! A simulation has one or more materials; each fluid particle belongs to one and wall
//! particles belong to the first (the reference material). With a single material nothing
//! per particle is stored. With several, fluid particles carry a [`MaterialId`] and the
//! arrays a `material` column, and the models switch to forms that stay sharp across an
//! interface with a density jump:
//!
//! - summation density counts particles rather than summing masses,
//!   `rho_a = m_a sum_b W_ab` (Hu & Adams 2006, J. Comput. Phys. 213, 844, eq. 4);
//! - the continuity equation uses `d rho_a/dt = rho_a sum_b (m_b / rho_b) v_ab . grad_a W_ab`
//!   (Colagrossi & Landrini 2003, J. Comput. Phys. 191, 448, eq. 2.4), and density diffusion
//!   acts only between particles of the same material (Mokos et al. 2017, Comput. Part. Mech.
//!   4, 365);
//! - each particle's pressure follows its own material's equation of state, and the
//!   artificial viscosity uses the pair's mean speed of sound.

use bevy_ecs::prelude::*;

/// One fluid material.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name, as scenes refer to it.
    pub name: String,
    /// Rest density `rho0` (kg/m^3).
    pub rest_density: f64,
    /// Reference speed of sound `c0` (m/s).
    pub sound_speed: f64,
    /// Kinematic viscosity `nu` (m^2/s) used by the laminar viscosity model, if set.
    pub viscosity: Option<f64>,
}

impl Material {
    /// A material called `fluid` with rest density `rho0` and speed of sound `c0`.
    pub fn new(rest_density: f64, sound_speed: f64) -> Self {
        Material {
            name: "fluid".into(),
            rest_density,
            sound_speed,
            viscosity: None,
        }
    }
}

/// The materials of a simulation; index 0 is the reference material walls are made of.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct Materials(pub Vec<Material>);

impl Materials {
    /// Whether there is more than one material (and so a per-particle material column).
    pub fn several(&self) -> bool {
        self.0.len() > 1
    }

    /// The largest speed of sound.
    pub fn max_sound_speed(&self) -> f64 {
        self.0.iter().map(|m| m.sound_speed).fold(0.0, f64::max)
    }
}

/// The material of a fluid particle, an index into [`Materials`]; carried only when a
/// simulation has several materials.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MaterialId(pub u16);
