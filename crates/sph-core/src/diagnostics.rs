//! Divergence detection after every step: a run that goes unstable stops with the step,
//! time, particle and quantity that went wrong.
//!
//! A fluid particle diverges when its position, velocity or density is not finite, when
//! `|v| > c0` (the weakly compressible assumption, Mach < 0.1, is then lost by far), or when
//! `rho / rho0` leaves `[0.5, 2]`. Wall particles are checked for their density.

use crate::clock::SimClock;
use crate::config::FluidProperties;
use crate::material::{Material, Materials};
use crate::neighbours::NeighbourGrid;
use crate::particles::Particles;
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

crate::persist::persist_whole!(Compressibility);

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

/// The most particles a neighbour cell may hold, as a multiple of the most that a lattice
/// of spacing `dx` can put in it (`ceil(side / dx)` per axis, however the lattice sits). A
/// weakly compressible fluid stays within a few per cent of its rest density (and
/// [`DENSITY_RATIO_RANGE`] stops it at twice), so a cell past eight times that count holds
/// particles piled up (walls built over each other, a particle file
/// that repeats its points, a collapse): the candidate scan of the pair loop grows as the
/// square of a cell's count, and a run would seem to hang where it should stop.
pub const CROWDING: f64 = 8.0;

/// Stops the run, before the pair loop of the evaluation, when a cell of the neighbour grid
/// just built holds more than [`CROWDING`] times the particles of a lattice cell, naming
/// the cell's centre, its count and a particle in it.
pub fn stop_on_crowding<V: Vector>(
    parts: Res<Particles<V>>,
    grid: Res<NeighbourGrid<V>>,
    props: Res<FluidProperties>,
    clock: Res<SimClock>,
    mut status: ResMut<RunStatus>,
) {
    let lattice: f64 = (0..V::DIM)
        .map(|a| {
            (grid.cell_side(a) / props.dx * (1.0 - 1e-9))
                .ceil()
                .max(1.0)
        })
        .product();
    let limit = CROWDING * lattice;
    if status.diverged.is_some() || f64::from(grid.max_in_cell()) <= limit {
        return;
    }
    let Some((centre, count, i)) = grid.fullest_cell() else {
        return;
    };
    let side = grid.cell_side(0);
    status.diverged = Some(Divergence {
        step: clock.step,
        time: clock.time,
        particle: parts.id[i],
        kind: if i < parts.n_fluid { "fluid" } else { "wall" },
        position: parts.pos[i].to_array3(),
        quantity: "particles in its neighbour cell",
        value: f64::from(count),
        accepted: format!(
            "at most {limit} ({CROWDING} times the {lattice} of a lattice of spacing dx = {} m in a cell {side:.4e} m on a side centred at {:?}): particles piled up, and the neighbour search would grow as the square of their count",
            props.dx,
            centre.to_array3(),
        ),
    });
}

/// Checks every particle and updates [`Compressibility`]; records the first failing
/// particle (lowest index, so the report does not depend on the thread count). One parallel
/// pass over chunks: each particle's test is a few comparisons (squared speeds against
/// `c0^2`, density ratios against the accepted range), and the message is built only for a
/// failure.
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
        // As the scan below computes it, so that a failure it finds is found here.
        let ratio = parts.rho[i] / rho0;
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
    // Per chunk of particles: the largest |rho/rho0 - 1| and (|v|/c0)^2 (fluid only) and
    // whether any particle fails, in straight loops (no early exit); the failing index is
    // looked for only in a chunk that has one.
    const CHUNK: usize = 4096;
    let scan = |k: usize| -> (f64, f64, Option<usize>) {
        let range = k * CHUNK..((k + 1) * CHUNK).min(parts.len());
        let split = range.end.min(nf).max(range.start);
        let (fluid, walls) = (range.start..split, split..range.end);
        // One material: its constants stay in registers through the loop.
        let (deviation, mach2, bad) = if parts.material.is_empty() {
            let m = &materials.0[0];
            scan_chunk(&parts, fluid, walls, |_| m)
        } else {
            scan_chunk(&parts, fluid, walls, |i| {
                &materials.0[parts.material[i] as usize]
            })
        };
        let first = if bad {
            range.into_iter().find(|&i| check(i).is_some())
        } else {
            None
        };
        (deviation, mach2, first)
    };
    let (deviation, mach2, found) = (0..parts.len().div_ceil(CHUNK))
        .into_par_iter()
        .map(scan)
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

/// The scan of [`check_divergence`] over the fluid particles `fluid` and the walls `walls`
/// (consecutive index ranges), each particle of material `material(i)`: the largest
/// `|rho/rho0 - 1|` and `(|v|/c0)^2` of the fluid, and whether any particle fails a test.
#[inline(always)]
fn scan_chunk<'m, V: Vector>(
    parts: &Particles<V>,
    fluid: std::ops::Range<usize>,
    walls: std::ops::Range<usize>,
    material: impl Fn(usize) -> &'m Material,
) -> (f64, f64, bool) {
    let (lo, hi) = DENSITY_RATIO_RANGE;
    let (mut deviation, mut mach2, mut bad) = (0.0f64, 0.0f64, false);
    let start = fluid.start;
    let states = parts.rho[fluid.clone()]
        .iter()
        .zip(&parts.vel[fluid.clone()])
        .zip(&parts.pos[fluid]);
    for (k, ((rho, v), x)) in states.enumerate() {
        let m = material(start + k);
        let ratio = rho / m.rest_density;
        let v2 = v.length_squared();
        let c2 = m.sound_speed * m.sound_speed;
        bad |= !(lo..=hi).contains(&ratio) | !x.is_finite() | !v2.is_finite() | (v2 > c2);
        let (d, q) = ((ratio - 1.0).abs(), v2 / c2);
        // Plain comparisons: a NaN fails above and is not needed here.
        if d > deviation {
            deviation = d;
        }
        if q > mach2 {
            mach2 = q;
        }
    }
    for (k, rho) in parts.rho[walls.clone()].iter().enumerate() {
        bad |= !(lo..=hi).contains(&(rho / material(walls.start + k).rest_density));
    }
    (deviation, mach2, bad)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;
    use bevy_ecs::system::RunSystemOnce;
    use glam::DVec2;

    /// 10,000 fluid particles and 2,000 walls at rest density and rest, `spoil` applied.
    fn check(spoil: impl Fn(&mut Particles<DVec2>)) -> (Option<Divergence>, Compressibility) {
        let mut p = Particles::<DVec2>::default();
        p.n_fluid = 10_000;
        p.pos = vec![DVec2::ONE; 12_000];
        p.vel = vec![DVec2::ZERO; 12_000];
        p.rho = vec![1000.0; 12_000];
        p.id = (0..12_000).collect();
        p.vel[17] = DVec2::new(0.5, 0.0);
        p.rho[23] = 1010.0;
        spoil(&mut p);
        let mut world = World::new();
        world.insert_resource(p);
        // Material 1 is used only where `spoil` sets `material`.
        world.insert_resource(Materials(vec![
            Material::new(1000.0, 10.0),
            Material::new(3000.0, 20.0),
        ]));
        world.insert_resource(SimClock::default());
        world.insert_resource(RunStatus::default());
        world.insert_resource(Compressibility::default());
        world
            .run_system_once(check_divergence::<DVec2>)
            .expect("the check runs");
        let status = world.resource::<RunStatus>().diverged.clone();
        (status, *world.resource::<Compressibility>())
    }

    #[test]
    fn the_largest_deviations_are_recorded_and_a_sound_state_passes() {
        let (status, stats) = check(|_| {});
        assert!(status.is_none(), "{status:?}");
        assert!((stats.max_density_deviation - 0.01).abs() < 1e-12);
        assert!((stats.max_mach - 0.05).abs() < 1e-12);
    }

    #[test]
    fn the_lowest_failing_particle_is_reported_with_its_quantity() {
        let (status, _) = check(|p| {
            p.vel[9_000] = DVec2::new(11.0, 0.0);
            p.rho[5_000] = 2500.0;
            p.rho[11_000] = 400.0;
        });
        let d = status.expect("diverged");
        assert_eq!((d.particle, d.quantity), (5_000, "density ratio rho/rho0"));
        let (status, _) = check(|p| {
            p.vel[9_000] = DVec2::new(11.0, 0.0);
            p.pos[9_500] = DVec2::new(f64::NAN, 0.0);
        });
        let d = status.expect("diverged");
        assert_eq!(
            (d.particle, d.quantity, d.kind),
            (9_000, "speed |v|", "fluid")
        );
        let (status, _) = check(|p| p.rho[11_000] = 400.0);
        let d = status.expect("diverged");
        assert_eq!((d.particle, d.kind), (11_000, "wall"));
        let (status, _) = check(|p| p.pos[4_100] = DVec2::new(f64::NAN, 0.0));
        assert_eq!(status.expect("diverged").quantity, "position");
    }

    #[test]
    fn each_particle_is_checked_against_its_own_material() {
        let (status, stats) = check(|p| {
            p.material = vec![0; 12_000];
            (p.material[3], p.rho[3], p.vel[3]) = (1, 3000.0, DVec2::new(15.0, 0.0));
        });
        assert!(status.is_none(), "{status:?}");
        assert!((stats.max_mach - 0.75).abs() < 1e-12);
        let (status, _) = check(|p| {
            p.material = vec![0; 12_000];
            p.material[10_500] = 1;
        });
        let d = status.expect("diverged");
        assert_eq!(
            (d.particle, d.kind, d.quantity),
            (10_500, "wall", "density ratio rho/rho0")
        );
    }
}
