//! Accelerations of fluid particles: the pressure gradient, viscosities and body forces.

pub mod artificial_viscosity;
pub mod body;
pub mod gravity;
pub mod laminar_viscosity;
pub mod pressure;

pub use artificial_viscosity::ArtificialViscosity;
pub use body::BodyForce;
pub use laminar_viscosity::LaminarViscosity;
pub use pressure::PressureGradient;
