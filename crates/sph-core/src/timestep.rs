//! Adaptive time step: `dt = safety * min(limits)` over the limits the models impose, or a
//! fixed `dt`.
//!
//! Core limits (Monaghan 1992, Ann. Rev. Astron. Astrophys. 30, 543):
//! acoustic `h / (c0 + |v|_max)` and force `sqrt(h / |a|_max)`. Models add their own, e.g.
//! the viscous `h^2 / nu` limit of laminar viscosity (Morris et al. 1997).

use crate::clock::SimClock;
use crate::config::FluidProperties;
use crate::particles::Particles;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// How the step size is chosen.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum TimeStepControl {
    /// `dt = safety * min(limits)`.
    Adaptive {
        /// Safety factor (CFL number), typically 0.1 to 0.4.
        safety: f64,
    },
    /// A constant step (s).
    Fixed {
        /// The step.
        dt: f64,
    },
}

impl Default for TimeStepControl {
    fn default() -> Self {
        TimeStepControl::Adaptive { safety: 0.2 }
    }
}

/// Limits pushed by models for the current step: (name, largest stable dt).
#[derive(Resource, Debug, Default)]
pub struct DtLimits(pub Vec<(&'static str, f64)>);

impl DtLimits {
    /// Adds a limit; non-finite or non-positive limits are ignored.
    pub fn push(&mut self, name: &'static str, dt: f64) {
        if dt.is_finite() && dt > 0.0 {
            self.0.push((name, dt));
        }
    }
}

/// The times a step lands on instead of stepping over them: the end time of the run (set for
/// each step by [`Simulation::step_towards`](crate::simulation::Simulation::step_towards)) and
/// the multiples of every sampling interval that frame writers and probes registered
/// ([`SimBuilder::land_on_multiples_of`](crate::builder::SimBuilder::land_on_multiples_of)), so
/// that a frame asked for every 0.05 s is written at t = 0.05 s, not at the first step past it.
#[derive(Resource, Debug, Default, Clone)]
pub struct Landmarks {
    /// The end time of the run, when stepping towards one.
    pub end: Option<f64>,
    /// Sampling intervals (s, each > 0), every multiple of which a step lands on.
    pub every: Vec<f64>,
}

impl Landmarks {
    /// Relative tolerance within which a time counts as on a multiple of an interval (the
    /// tolerance of [`Cadence::due`](crate::probes::Cadence::due)).
    pub const TOLERANCE: f64 = 1e-9;

    /// Adds an interval (ignored unless finite and > 0, or when already there).
    pub fn add_interval(&mut self, every: f64) {
        if every.is_finite() && every > 0.0 && !self.every.contains(&every) {
            self.every.push(every);
        }
    }

    /// The nearest landmark after `t` that a step `dt` would reach or pass (within the
    /// tolerance), if any.
    pub fn reached_by(&self, t: f64, dt: f64) -> Option<f64> {
        let end = self.end.filter(|&e| e > t && t + dt >= e - 1e-12 * e.abs());
        let multiples = self.every.iter().filter_map(|&e| {
            let tol = Self::TOLERANCE * e;
            let next = (((t + tol) / e).floor() + 1.0) * e;
            (t + dt >= next - tol).then_some(next)
        });
        end.into_iter().chain(multiples).reduce(f64::min)
    }
}

/// The landmark the current step lands on exactly (see [`Landmarks`]), when it was shortened
/// (or stretched by less than the tolerance) to reach it.
#[derive(Resource, Debug, Default, Clone, Copy)]
pub struct Landing(pub Option<f64>);

/// Statistics of the steps taken.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DtStats {
    /// Smallest step.
    pub min: f64,
    /// Largest step.
    pub max: f64,
    /// Sum of steps.
    pub sum: f64,
    /// Steps counted.
    pub count: u64,
}

impl Default for DtStats {
    fn default() -> Self {
        DtStats {
            min: f64::INFINITY,
            max: 0.0,
            sum: 0.0,
            count: 0,
        }
    }
}

impl DtStats {
    /// Mean step, 0 before the first.
    pub fn mean(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            self.sum / self.count as f64
        }
    }
}

/// Acoustic limit `h / (c0 + |v|_max)` over fluid particles, `c0` the largest of the
/// materials.
pub fn acoustic_limit<V: Vector>(
    parts: Res<Particles<V>>,
    props: Res<FluidProperties>,
    mut limits: ResMut<DtLimits>,
) {
    let v2 = parts.vel[..parts.n_fluid]
        .par_iter()
        .with_min_len(1024)
        .map(|v| v.length_squared())
        .reduce(|| 0.0, f64::max);
    limits.push("acoustic", props.h / (props.max_sound_speed + v2.sqrt()));
}

/// Force limit `sqrt(h / |a|_max)` over fluid particles.
pub fn force_limit<V: Vector>(
    parts: Res<Particles<V>>,
    props: Res<FluidProperties>,
    mut limits: ResMut<DtLimits>,
) {
    let a2 = parts
        .acc
        .par_iter()
        .with_min_len(1024)
        .map(|a| a.length_squared())
        .reduce(|| 0.0, f64::max);
    if a2 > 0.0 {
        limits.push("force", (props.h / a2.sqrt()).sqrt());
    }
}

/// Picks `dt` for this step and clears the limits.
pub fn choose_dt(
    control: Res<TimeStepControl>,
    mut limits: ResMut<DtLimits>,
    landmarks: Res<Landmarks>,
    mut landing: ResMut<Landing>,
    mut clock: ResMut<SimClock>,
    mut stats: ResMut<DtStats>,
) {
    let mut dt = match *control {
        TimeStepControl::Fixed { dt } => dt,
        TimeStepControl::Adaptive { safety } => {
            safety
                * limits
                    .0
                    .iter()
                    .map(|(_, l)| *l)
                    .fold(f64::INFINITY, f64::min)
        }
    };
    if !dt.is_finite() {
        dt = match *control {
            TimeStepControl::Fixed { dt } => dt,
            TimeStepControl::Adaptive { .. } => 1e-4,
        };
    }
    landing.0 = landmarks.reached_by(clock.time, dt);
    if let Some(target) = landing.0 {
        dt = target - clock.time;
    }
    limits.0.clear();
    clock.dt = dt;
    stats.min = stats.min.min(dt);
    stats.max = stats.max.max(dt);
    stats.sum += dt;
    stats.count += 1;
}

#[cfg(test)]
mod tests {
    use super::Landmarks;

    /// A step lands on the nearest multiple of any interval, or the end, that it would pass,
    /// and on one it would miss by less than the tolerance; otherwise it is left alone.
    #[test]
    fn a_step_lands_on_the_nearest_landmark_it_would_pass() {
        let mut marks = Landmarks::default();
        marks.add_interval(0.05);
        marks.add_interval(0.02);
        marks.add_interval(0.0);
        assert_eq!(marks.every, [0.05, 0.02]);
        let near = |x: Option<f64>, y: f64| x.is_some_and(|x| (x - y).abs() < 1e-15);
        assert_eq!(marks.reached_by(0.0, 0.01), None);
        assert_eq!(marks.reached_by(0.015, 0.01), Some(0.02));
        assert!(near(marks.reached_by(0.039, 0.5), 0.04));
        assert_eq!(marks.reached_by(0.045, 0.01), Some(0.05));
        // On a landmark (up to round-off), the next one is the next multiple.
        assert!(near(marks.reached_by(0.1 - 1e-15, 0.025), 0.12));
        assert_eq!(marks.reached_by(0.1 - 1e-15, 0.015), None);
        assert_eq!(marks.reached_by(0.02, 0.001), None);
        // Within the tolerance of a multiple: land on it rather than a step just short.
        assert_eq!(marks.reached_by(0.019, 0.001 - 1e-13), Some(0.02));
        marks.end = Some(0.03);
        assert_eq!(marks.reached_by(0.025, 0.1), Some(0.03));
        assert!(near(marks.reached_by(0.03, 0.1), 0.04));
    }
}
