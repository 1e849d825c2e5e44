//! A wall oscillating about its place, `d(t) = A sin(2 pi t / T)` (a piston or wave paddle).

use super::{finite, vector};
use serde::{Deserialize, Serialize};
use sph_core::builder::SimBuilder;
use sph_core::model::{BuildError, Model, ParamError, Slot};
use sph_core::motion::WallMotionFn;
use sph_core::vector::Vector;

/// An oscillating wall (a piston, a wave paddle): `x = x0 + A sin(2 pi t / T)`,
/// `v = A (2 pi / T) cos(2 pi t / T)`, `a = -A (2 pi / T)^2 sin(2 pi t / T)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sinusoidal {
    /// Amplitude `A` (m), one component per dimension.
    pub amplitude: Vec<f64>,
    /// Period `T` (s).
    pub period: f64,
}

struct Oscillation<V> {
    amplitude: V,
    omega: f64,
}

impl<V: Vector> WallMotionFn<V> for Oscillation<V> {
    fn displacement(&self, t: f64) -> V {
        self.amplitude * (self.omega * t).sin()
    }
    fn velocity(&self, t: f64) -> V {
        self.amplitude * (self.omega * (self.omega * t).cos())
    }
    fn acceleration(&self, t: f64) -> V {
        self.amplitude * (-self.omega * self.omega * (self.omega * t).sin())
    }
}

impl Model for Sinusoidal {
    const NAME: &'static str = "Sinusoidal";
    const SLOT: Slot = Slot::WallMotion;
    fn validate(&self) -> Result<(), ParamError> {
        finite("amplitude", &self.amplitude)?;
        ParamError::check_above("period", self.period, 0.0)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        let amplitude = vector::<V>(Self::NAME, &self.amplitude)?;
        b.set_wall_motion(Oscillation {
            amplitude,
            omega: 2.0 * std::f64::consts::PI / self.period,
        });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn the_sinusoidal_velocity_and_acceleration_are_the_derivatives_of_its_displacement() {
        let m = Oscillation {
            amplitude: DVec2::new(0.1, 0.0),
            omega: 3.0,
        };
        for t in [0.0, 0.3, 1.7] {
            let h = 1e-6;
            let fd = (m.displacement(t + h) - m.displacement(t - h)) * (0.5 / h);
            assert!((fd - m.velocity(t)).length() < 1e-8);
            let fd = (m.velocity(t + h) - m.velocity(t - h)) * (0.5 / h);
            assert!((fd - m.acceleration(t)).length() < 1e-7);
        }
        assert_eq!(m.displacement(0.0), DVec2::ZERO);
    }
}
