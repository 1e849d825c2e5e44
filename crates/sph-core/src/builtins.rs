//! Registration of the built-in models, through the same API user crates call.

use crate::model::Registry;

/// Registers every model of `sph-core`.
pub fn register(r: &mut Registry) {
    use crate::boundary::{DynamicBoundary, GeneralizedWall, MonaghanKajtar};
    use crate::density::{ContinuityDensity, SummationDensity};
    use crate::eos::Tait;
    use crate::forces::{ArtificialViscosity, LaminarViscosity, PressureGradient};
    use crate::initial::{Jitter, TaylorGreen, UniformVelocity};
    use crate::integrate::{ExplicitEuler, Leapfrog, Symplectic};
    use crate::probes::{
        FrontProbe, KineticEnergyProbe, MaxSpeedProbe, PointPressureProbe, VelocityLineProbe,
    };
    r.register::<SummationDensity>()
        .register::<ContinuityDensity>()
        .register::<Tait>()
        .register::<PressureGradient>()
        .register::<ArtificialViscosity>()
        .register::<LaminarViscosity>()
        .register::<DynamicBoundary>()
        .register::<GeneralizedWall>()
        .register::<MonaghanKajtar>()
        .register::<ExplicitEuler>()
        .register::<Leapfrog>()
        .register::<Symplectic>()
        .register::<FrontProbe>()
        .register::<KineticEnergyProbe>()
        .register::<PointPressureProbe>()
        .register::<MaxSpeedProbe>()
        .register::<VelocityLineProbe>()
        .register::<crate::probes::FieldProbe>()
        .register::<crate::height_gauge::HeightGaugeProbe>()
        .register::<UniformVelocity>()
        .register::<TaylorGreen>()
        .register::<Jitter>()
        .register::<crate::shifting::FickianShifting>()
        .register::<crate::motion::Sliding>()
        .register::<crate::motion::Translating>()
        .register::<crate::motion::Sinusoidal>();
}
