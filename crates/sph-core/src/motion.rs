//! Walls with prescribed motion. A wall solid may name a motion model (slot
//! [`Slot::WallMotion`](crate::model::Slot::WallMotion)); its wall particles then carry a [`WallMotion`] component and, once a
//! step (at mid-step, `t + dt/2`), are placed at `origin + d(t)` and given the velocity `v(t)`
//! of their motion. The boundary models read that velocity: dynamic boundary particles use it
//! directly, generalised walls in their no-slip ghost velocity `2 v_wall - v_fluid`.
//!
//! The motions are models (the built-in `Sliding`, `Translating` and `Sinusoidal` are in
//! `sph-models`): a model in `Slot::WallMotion` whose `build` calls
//! [`SimBuilder::set_wall_motion`](crate::builder::SimBuilder::set_wall_motion) with any
//! [`WallMotionFn`].

use crate::clock::SimClock;
use crate::components::ArrayIndex;
use crate::particles::Particles;
use crate::vector::Vector;
use bevy_ecs::prelude::*;

/// A prescribed motion: displacement from the initial position, velocity and acceleration at
/// time `t`.
pub trait WallMotionFn<V: Vector>: Send + Sync + 'static {
    /// Displacement at `t` (zero at the start for a wall that starts where it is built).
    fn displacement(&self, t: f64) -> V;
    /// Velocity at `t`.
    fn velocity(&self, t: f64) -> V;
    /// Acceleration at `t` (the generalised walls carry the pressure into an accelerating
    /// wall with `g - a_w`).
    fn acceleration(&self, t: f64) -> V;
}

/// The motion of a wall particle: an index into [`WallMotions`] and its initial position.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct WallMotion<V: Vector> {
    /// Index of the motion.
    pub motion: u16,
    /// Position at `t = 0`.
    pub origin: V,
}

/// Every prescribed motion of a simulation.
#[derive(Resource)]
pub struct WallMotions<V: Vector>(pub Vec<Box<dyn WallMotionFn<V>>>);

impl<V: Vector> WallMotions<V> {
    /// The time the moving walls stand at during the step under way: its middle,
    /// `t + dt/2` (at `t = 0` before the first step).
    pub fn placement_time(clock: &SimClock) -> f64 {
        clock.time + 0.5 * clock.dt
    }

    /// How far motion `motion` has moved its walls from where they were built, during the
    /// step under way: a wall model that knows a solid's shape at `t = 0` finds its surface
    /// now by this shift (the motions are translations).
    pub fn displacement(&self, motion: u16, clock: &SimClock) -> V {
        self.0[usize::from(motion)].displacement(Self::placement_time(clock))
    }

    /// The acceleration of motion `motion` during the step under way (at the time the walls
    /// stand at, [`Self::placement_time`]).
    pub fn acceleration(&self, motion: u16, clock: &SimClock) -> V {
        self.0[usize::from(motion)].acceleration(Self::placement_time(clock))
    }
}

/// Places every moving wall particle and sets its velocity, at mid-step.
pub fn move_walls<V: Vector>(
    mut parts: ResMut<Particles<V>>,
    motions: Res<WallMotions<V>>,
    clock: Res<SimClock>,
    q: Query<(&ArrayIndex, &WallMotion<V>)>,
) {
    let t = WallMotions::<V>::placement_time(&clock);
    for (slot, m) in &q {
        let motion = &motions.0[usize::from(m.motion)];
        let i = slot.0 as usize;
        parts.pos[i] = m.origin + motion.displacement(t);
        parts.vel[i] = motion.velocity(t);
    }
}
