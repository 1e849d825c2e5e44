//! Divergence detection after every step: a run that goes unstable stops with the step,
//! time, particle and quantity that went wrong.
//!
//! A fluid particle diverges when its position, velocity or density is not finite, when
//! `|v| > c0` (the weakly compressible assumption, Mach < 0.1, is then lost by far), or when
//! `rho / rho0` leaves `[0.5, 2]`. Wall particles are checked for their density.

use crate::material::Materials;
use crate::particles::Particles;
use crate::simulation::SimClock;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use rayon::prelude::*;

/// Smallest and largest accepted `rho / rho0`.
pub const DENSITY_RATIO_RANGE: (f64, f64) = (0.5, 2.0);

/// Where and why a run diverged.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "diverged at step {step} (t = {time:.6} s): {kind} particle {particle} at {position:?}: {quantity} = {value:.6e}, accepted {accepted}"
)]
pub struct Divergence {
    /// Step at whose end the check failed.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// The particle's stable id.
    pub particle: u32,
    /// "fluid" or "wall".
    pub kind: &'static str,
    /// Its position (padded to 3D).
    pub position: [f64; 3],
    /// The quantity that went wrong.
    pub quantity: &'static str,
    /// Its value.
    pub value: f64,
    /// The accepted range.
    pub accepted: String,
}

/// How far the run strayed from incompressibility: the largest `|rho/rho0 - 1|` and Mach
/// number `|v|/c0` of any fluid particle at the end of any step so far. Weakly compressible
/// SPH assumes both small (density within about 1 %, Mach below 0.1; Monaghan 1994).
#[derive(
    Resource, Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize,
)]
pub struct Compressibility {
    /// Largest `|rho/rho0 - 1|` of a fluid particle.
    pub max_density_deviation: f64,
    /// Largest `|v| / c0` of a fluid particle.
    pub max_mach: f64,
}

crate::checkpoint::persist_whole!(Compressibility);

/// `None` while the run is healthy.
#[derive(Resource, Clone, Debug, Default)]
pub struct RunStatus {
    /// The first divergence found.
    pub diverged: Option<Divergence>,
}

/// Run condition: no divergence so far.
pub fn healthy(status: Res<RunStatus>) -> bool {
    status.diverged.is_none()
}

/// Checks every particle and updates [`Compressibility`]; records the first failing
/// particle (lowest index, so the report does not depend on the thread count). One parallel
/// pass: each particle's test is a few comparisons (squared speeds against `c0^2`, densities
/// against the accepted range times `rho0`), and the message is built only for a failure.
pub fn check_divergence<V: Vector>(
    parts: Res<Particles<V>>,
    materials: Res<Materials>,
    clock: Res<SimClock>,
    mut status: ResMut<RunStatus>,
    mut stats: ResMut<Compressibility>,
) {
    if status.diverged.is_some() {
        return;
    }
    let (lo, hi) = DENSITY_RATIO_RANGE;
    // The tests of one particle, in the order they are reported.
    let check = |i: usize| -> Option<(&'static str, f64, String)> {
        let material = &materials.0[parts.material_of(i)];
        let (c0, rho0) = (material.sound_speed, material.rest_density);
        let ratio = parts.rho[i] * (1.0 / rho0);
        if i < parts.n_fluid {
            if !parts.pos[i].is_finite() {
                return Some(("position", f64::NAN, "finite".into()));
            }
            let v2 = parts.vel[i].length_squared();
            if !v2.is_finite() || v2 > c0 * c0 {
                return Some(("speed |v|", v2.sqrt(), format!("|v| <= c0 = {c0}")));
            }
        }
        if !(lo..=hi).contains(&ratio) {
            return Some((
                "density ratio rho/rho0",
                ratio,
                format!("{lo} <= rho/rho0 <= {hi}"),
            ));
        }
        None
    };
    let nf = parts.n_fluid;
    // Per particle: (|rho/rho0 - 1|, (|v|/c0)^2, whether it fails), fluid only for the first
    // two; reduced to the largest deviations and the lowest failing index.
    let (deviation, mach2, found) = (0..parts.len())
        .into_par_iter()
        .with_min_len(4096)
        .map(|i| {
            let m = &materials.0[parts.material_of(i)];
            let inv_rho0 = 1.0 / m.rest_density;
            let ratio = parts.rho[i] * inv_rho0;
            let bad_density = !(lo..=hi).contains(&ratio);
            if i < nf {
                let v2 = parts.vel[i].length_squared();
                let c2 = m.sound_speed * m.sound_speed;
                let bad = bad_density || !parts.pos[i].is_finite() || !v2.is_finite() || v2 > c2;
                ((ratio - 1.0).abs(), v2 / c2, bad.then_some(i))
            } else {
                (0.0, 0.0, bad_density.then_some(i))
            }
        })
        .reduce(
            || (0.0, 0.0, None),
            |a, b| {
                let first = match (a.2, b.2) {
                    (Some(x), Some(y)) => Some(x.min(y)),
                    (x, y) => x.or(y),
                };
                (a.0.max(b.0), a.1.max(b.1), first)
            },
        );
    stats.max_density_deviation = stats.max_density_deviation.max(deviation);
    stats.max_mach = stats.max_mach.max(mach2.sqrt());
    if let Some(i) = found {
        let (quantity, value, accepted) = check(i).expect("found above");
        status.diverged = Some(Divergence {
            step: clock.step,
            time: clock.time,
            particle: parts.id[i],
            kind: if i < parts.n_fluid { "fluid" } else { "wall" },
            position: parts.pos[i].to_array3(),
            quantity,
            value,
            accepted,
        });
    }
}
