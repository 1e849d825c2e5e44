//! Particle components and the contiguous arrays (`sph_core::particles`): the components hold
//! the state after every step; the arrays read them back only when something may have changed
//! them — a system that writes them (found from its declared access), or a caller of
//! `Simulation::world_mut`.

use glam::DVec2;
use sph_core::components::{Fluid, ParticleId, Position};
use sph_core::particles::Particles;
use sph_core::schedule::SphSet;
use sph_core::simulation::Simulation;
use sph_scene::{AnySimulation, BuildOptions};
use sph_validate::support::scene;
use std::collections::HashMap;

/// Steps of each run: past the first re-sorts (every `RESORT_INTERVAL` = 16 steps).
const STEPS: usize = 40;

/// The shipped dam break, coarse (800 fluid particles).
fn dam_break() -> Simulation<DVec2> {
    let s = scene(
        "dam_break_2d.ron",
        &["resolution.dx=0.05", "probes=[]", "integrator=Leapfrog"],
    );
    match sph_scene::build(&s, &BuildOptions::default()).expect("the dam break builds") {
        AnySimulation::Two(sim) => sim,
        AnySimulation::Three(_) => unreachable!("the dam break is 2D"),
    }
}

/// Position of every particle by id, from the components, through the shared world (a
/// query through `world_mut` would make the next step read the components back).
fn component_positions(sim: &Simulation<DVec2>) -> HashMap<u32, DVec2> {
    sim.world()
        .iter_entities()
        .filter_map(|e| Some((e.get::<ParticleId>()?.0, e.get::<Position<DVec2>>()?.0)))
        .collect()
}

/// Position of every particle by id, from the arrays.
fn array_positions(sim: &Simulation<DVec2>) -> HashMap<u32, DVec2> {
    let p = sim.world().resource::<Particles<DVec2>>();
    p.id.iter().copied().zip(p.pos.iter().copied()).collect()
}

/// Mean x of the fluid, from the arrays.
fn fluid_mean_x(sim: &Simulation<DVec2>) -> f64 {
    let p = sim.world().resource::<Particles<DVec2>>();
    p.pos[..p.n_fluid].iter().map(|x| x.x).sum::<f64>() / p.n_fluid as f64
}

/// A user system at the end of every step, after the scatter: it moves every fluid particle
/// 1 mm to the right.
fn push_right(
    mut q: sph_core::bevy_ecs::prelude::Query<
        &mut Position<DVec2>,
        sph_core::bevy_ecs::prelude::With<Fluid>,
    >,
) {
    for mut x in &mut q {
        x.0.x += 1e-3;
    }
}

/// A user system that may write velocities (it asks for them mutably) but changes nothing.
fn touches_nothing(
    mut q: sph_core::bevy_ecs::prelude::Query<&mut sph_core::components::Velocity<DVec2>>,
) {
    for v in &mut q {
        let _ = v.0;
    }
}

#[test]
fn components_hold_the_state_after_every_step() {
    let mut sim = dam_break();
    assert_eq!(
        sim.component_writer(),
        None,
        "no system of the scene writes components"
    );
    for step in 0..STEPS {
        sim.step().expect("stable");
        let (arrays, components) = (array_positions(&sim), component_positions(&sim));
        assert_eq!(components.len(), arrays.len());
        for (id, x) in &arrays {
            assert_eq!(components[id], *x, "step {step}: particle {id}");
        }
    }
}

#[test]
fn a_system_that_writes_components_is_read_back_at_every_step() {
    let mut pushed = dam_break();
    pushed.add_systems(SphSet::Output, push_right);
    let writer = pushed
        .component_writer()
        .expect("push_right writes positions");
    assert!(writer.contains("push_right"), "{writer}");
    let mut plain = dam_break();
    for _ in 0..STEPS {
        pushed.step().expect("stable");
        plain.step().expect("stable");
    }
    // Every push but the last (written after the last step's scatter) reached the arrays;
    // the fluid's own motion differs only slightly between the two runs.
    let shift = fluid_mean_x(&pushed) - fluid_mean_x(&plain);
    let expected = (STEPS - 1) as f64 * 1e-3;
    assert!(
        (shift - expected).abs() < 0.1 * expected,
        "the fluid moved {shift} m further, the pushes {expected} m"
    );
}

#[test]
fn changes_made_through_world_mut_between_steps_count() {
    let (mut moved, mut plain) = (dam_break(), dam_break());
    // Off a re-sort (steps 16 and 32), where the arrays would not read components back.
    for _ in 0..20 {
        moved.step().expect("stable");
        plain.step().expect("stable");
    }
    let world = moved.world_mut();
    for mut x in world
        .query_filtered::<&mut Position<DVec2>, sph_core::bevy_ecs::prelude::With<Fluid>>()
        .iter_mut(world)
    {
        x.0.x += 0.01;
    }
    moved.step().expect("stable");
    plain.step().expect("stable");
    let shift = fluid_mean_x(&moved) - fluid_mean_x(&plain);
    assert!(
        (shift - 0.01).abs() < 1e-3,
        "the fluid moved {shift} m further, not 0.01 m"
    );
}

#[test]
fn reading_components_back_at_every_step_changes_no_result() {
    let mut lazy = dam_break();
    let mut eager = dam_break();
    eager.add_systems(SphSet::Output, touches_nothing);
    assert!(eager.component_writer().is_some());
    for _ in 0..STEPS {
        lazy.step().expect("stable");
        eager.step().expect("stable");
    }
    // Both re-sort at the same steps; reading back what the scatter wrote changes nothing.
    assert_eq!(array_positions(&lazy), array_positions(&eager));
}
