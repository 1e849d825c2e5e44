//! # sph-bench
//!
//! Yardsticks for the framework's speed on the 2D dam break of `scenes/dam_break_2d.ron`
//! with one force evaluation per step (velocity Verlet), as DualSPHysics' Verlet case:
//!
//! - [`reference`]: the same step written as a bare loop, with no ECS, no plug-in terms and
//!   no outputs: contiguous cell-sorted arrays and one fused pass over each particle's
//!   neighbours. The framework's step must stay within 1.25x of its time
//!   (`cargo bench -p sph-bench`), and `tests/reference.rs` checks that both give the same
//!   state to round-off.
//! - [`bare`]: the bare plain-Rust f32 loop of `shared/PEERS.md`, written again from its
//!   description so that the framework can be timed against it on the machine at hand
//!   (`tests/bare.rs` checks that it runs the same dam break to single precision).
//! - [`naive`]: the all-pairs loop of the notes the project started from, `O(N^2)`.
//! - [`dam_break`]: the framework's simulation of the shipped scene at a chosen resolution.
//!
//! The binaries print figures for BENCHMARKS.md: `throughput` (particle-steps per second at
//! 20,000 and 100,000 particles on 1 and 2 threads, time per step against N) and
//! `interactions` (time per particle-neighbour interaction, 2D against 3D).

pub mod bare;
pub mod naive;
pub mod reference;

use glam::DVec2;
use sph_core::builder::{FluidProperties, Gravity};
use sph_core::particles::Particles;
use sph_core::simulation::Simulation;
use sph_core::timestep::TimeStepControl;
use sph_models::viscosity::Artificial;
use std::path::PathBuf;

/// The median of `v` (the mean of the middle two when `v` has an even length), the figure the
/// benchmark binaries print of their rounds.
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// The shipped 2D dam break scene file.
pub fn dam_break_scene() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/dam_break_2d.ron")
}

/// The framework's 2D dam break at spacing `dx` with velocity Verlet (`Leapfrog`), no probes
/// and no outputs, plus the scene overrides in `extra`.
pub fn dam_break(dx: f64, extra: &[&str]) -> Simulation<DVec2> {
    let mut overrides = vec![
        format!("resolution.dx={dx}"),
        "integrator=Leapfrog".into(),
        "probes=[]".into(),
        "outputs=[]".into(),
    ];
    overrides.extend(extra.iter().map(|s| s.to_string()));
    let mut registry = sph_models::registry();
    sph_io::register(&mut registry);
    let scene = sph_scene::load(&dam_break_scene(), &registry, &overrides)
        .expect("the shipped dam break loads");
    match sph_scene::build(&scene, &sph_scene::BuildOptions::default()).expect("it builds") {
        sph_scene::AnySimulation::Two(sim) => sim,
        sph_scene::AnySimulation::Three(_) => unreachable!("the dam break is 2D"),
    }
}

/// A [`reference::Reference`] started from the framework's dam break `sim` at t = 0: its
/// particles (positions, velocities, densities, masses, ids) and constants.
pub fn reference_from(sim: &mut Simulation<DVec2>) -> reference::Reference {
    sim.initialize().expect("the initial state is sound");
    let w = sim.world();
    let props = w.resource::<FluidProperties>();
    let safety = match *w.resource::<TimeStepControl>() {
        TimeStepControl::Adaptive { safety } => safety,
        TimeStepControl::Fixed { .. } => panic!("the dam break has an adaptive step"),
    };
    let params = reference::Params {
        h: props.h,
        rho0: props.rest_density,
        c0: props.sound_speed,
        g: w.resource::<Gravity<DVec2>>().0,
        // The scene's Continuity(diffusion: Fourtakas(delta: 0.1)).
        delta: 0.1,
        alpha: w.resource::<Artificial>().alpha,
        safety,
    };
    let p = w.resource::<Particles<DVec2>>();
    let state = reference::State::new(
        p.n_fluid,
        p.pos.clone(),
        p.vel.clone(),
        p.rho.clone(),
        p.mass.clone(),
        p.id.clone(),
    );
    reference::Reference::new(params, state)
}
