//! Reading, overriding and printing scenes.

use sph_core::model::Registry;
use sph_scene::*;
use std::path::Path;

const TEXT: &str = r#"(
    dimension: 2,
    resolution: (dx: 0.05),
    fluid: (density: 1000.0, sound_speed: Fixed(30.0)),
    gravity: [0.0, -9.81],
    tank: (min: [0.0, 0.0], max: [1.0, 1.0]),
    blocks: [Box(min: [0.0, 0.0], max: [0.5, 0.5], velocity: [1.0, 0.0])],
    density: Summation,
    viscosity: Laminar(nu: 1e-3),
    boundaries: [DynamicParticles()],
    integrator: Leapfrog,
    time_step: Fixed(dt: 1e-4),
    end_time: 0.01,
)"#;

fn parse(text: &str) -> Result<Scene, SceneError> {
    parse_str(text, Path::new("s.ron"), &Registry::with_builtins())
}

#[test]
fn defaults_are_filled_in() {
    let s = parse(TEXT).unwrap();
    assert_eq!(s.resolution.h_factor, 1.414);
    assert_eq!(s.kernel, sph_core::kernel::KernelKind::WendlandC2);
    assert_eq!(s.equation_of_state.0.name(), "Tait");
    assert_eq!(
        s.boundaries[0]
            .0
            .get::<sph_core::boundary::DynamicBoundary>()
            .unwrap()
            .layers,
        3
    );
    assert_eq!(s.output.interval, 0.02);
    assert!(s.tank.open_top);
}

#[test]
fn the_resolved_scene_reads_back_identically() {
    let s = parse(TEXT).unwrap();
    let again = parse(&to_ron(&s)).unwrap();
    assert_eq!(
        serde_json::to_value(&s).unwrap(),
        serde_json::to_value(&again).unwrap()
    );
}

#[test]
fn overrides_reach_nested_fields_models_and_lists() {
    let r = Registry::with_builtins();
    let s = parse(TEXT).unwrap();
    let sets: Vec<String> = [
        "resolution.dx=0.025",
        "viscosity.nu=0.002",
        "blocks.0.max=[0.25, 0.5]",
        "kernel=CubicSpline",
        "integrator=Symplectic",
        "density={\"Continuity\": {\"diffusion\": {\"MolteniColagrossi\": {\"delta\": 0.1}}}}",
    ]
    .map(String::from)
    .to_vec();
    let s = apply_overrides(&s, &sets, &r).unwrap();
    assert_eq!(s.resolution.dx, 0.025);
    assert_eq!(
        s.viscosity
            .as_ref()
            .unwrap()
            .0
            .get::<sph_core::forces::LaminarViscosity>()
            .unwrap()
            .nu,
        0.002
    );
    let Block::Box { max, .. } = &s.blocks[0];
    assert_eq!(max, &vec![0.25, 0.5]);
    assert_eq!(s.kernel, sph_core::kernel::KernelKind::CubicSpline);
    assert_eq!(s.integrator.0.name(), "Symplectic");
    assert_eq!(s.density.0.name(), "Continuity");
}

#[test]
fn bad_overrides_say_what_is_valid() {
    let r = Registry::with_builtins();
    let s = parse(TEXT).unwrap();
    let err = |set: &str| {
        apply_overrides(&s, &[set.to_string()], &r)
            .unwrap_err()
            .to_string()
    };
    assert!(
        err("blocks.3.max=[1,1]").contains("index 3 is out of range"),
        "{}",
        err("blocks.3.max=[1,1]")
    );
    assert!(err("fluid.colour=1").contains("valid fields: density, sound_speed"));
    assert!(
        err("integrator=Verlet").contains("known integrator models: Euler, Leapfrog, Symplectic")
    );
    assert!(err("resolution.dx").contains("PATH=VALUE"));
}

#[test]
fn a_scene_builds_and_runs_from_code() {
    let mut s = parse(TEXT).unwrap();
    s.end_time = 0.002;
    let mut sim = build(&s, &BuildOptions::default()).unwrap();
    let AnySimulation::Two(sim2) = &mut sim else {
        panic!("2D")
    };
    sim2.run_until(s.end_time, |_| {}).unwrap();
    assert_eq!(sim2.steps(), 20);
    assert_eq!(derive(&s).fluid_particles, 100);
}

#[test]
fn models_from_code_must_match_their_slot() {
    let result = std::panic::catch_unwind(|| {
        sph_scene::slots::DensityModel::from(sph_core::integrate::Symplectic)
    });
    assert!(result.is_err());
}
