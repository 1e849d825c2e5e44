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
    blocks: [Box(min: [0.0, 0.0], max: [0.5, 0.5], velocity: Uniform([1.0, 0.0]))],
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
    let Block::Box { max, .. } = &s.blocks[0] else {
        panic!("a box")
    };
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
    assert_eq!(derive(&s).unwrap().fluid_particles, 100);
}

#[test]
fn models_from_code_must_match_their_slot() {
    let result = std::panic::catch_unwind(|| {
        sph_scene::slots::DensityModel::from(sph_core::integrate::Symplectic)
    });
    assert!(result.is_err());
}

fn with_block(block: &str, dim3: bool) -> String {
    let text = TEXT.replace(
        "blocks: [Box(min: [0.0, 0.0], max: [0.5, 0.5], velocity: Uniform([1.0, 0.0]))]",
        &format!("blocks: [{block}]"),
    );
    if dim3 {
        text.replace("dimension: 2", "dimension: 3")
            .replace("gravity: [0.0, -9.81]", "gravity: [0.0, 0.0, -9.81]")
            .replace(
                "tank: (min: [0.0, 0.0], max: [1.0, 1.0])",
                "tank: (min: [0.0, 0.0, 0.0], max: [1.0, 1.0, 1.0])",
            )
    } else {
        text
    }
}

#[test]
fn spheres_cylinders_and_particle_files_fill_with_particles() {
    let circle = parse(&with_block(
        "Sphere(center: [0.5, 0.5], radius: 0.25)",
        false,
    ))
    .unwrap();
    let n = derive(&circle).unwrap().fluid_particles as f64;
    let expected = std::f64::consts::PI * 0.25 * 0.25 / (0.05 * 0.05);
    assert!(
        (n - expected).abs() / expected < 0.05,
        "{n} particles in the circle, area says {expected}"
    );

    let cyl = parse(&with_block(
        "Cylinder(base: [0.5, 0.5, 0.0], radius: 0.2, height: 0.5)",
        true,
    ))
    .unwrap();
    let n = derive(&cyl).unwrap().fluid_particles as f64;
    let expected = std::f64::consts::PI * 0.04 * 0.5 / 0.05f64.powi(3);
    assert!(
        (n - expected).abs() / expected < 0.05,
        "{n} particles in the cylinder, volume says {expected}"
    );

    let dir = std::env::temp_dir().join(format!("sph-scene-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("pts.csv"), "x,y\n0.1,0.1\n0.2,0.1\n0.3,0.15\n").unwrap();
    let path = dir.join("s.ron");
    std::fs::write(&path, with_block("Particles(file: \"pts.csv\")", false)).unwrap();
    let registry = Registry::with_builtins();
    let scene = load(&path, &registry, &[]).unwrap();
    assert_eq!(derive(&scene).unwrap().fluid_particles, 3);
    std::fs::write(dir.join("pts.csv"), "x,y\n0.1,0.1\n0.2,oops\n").unwrap();
    let err = load(&path, &registry, &[]).unwrap_err().to_string();
    assert!(
        err.contains("pts.csv, line 3") && err.contains("\"0.2,oops\""),
        "{err}"
    );
    std::fs::remove_file(dir.join("pts.csv")).unwrap();
    let err = load(&path, &registry, &[]).unwrap_err().to_string();
    assert!(err.contains("pts.csv") && err.contains("readable"), "{err}");
    let cyl2d = parse(&with_block(
        "Cylinder(base: [0.5, 0.0], radius: 0.2, height: 0.5)",
        false,
    ))
    .unwrap();
    assert!(
        validate(&cyl2d)
            .unwrap_err()
            .to_string()
            .contains("a 3D scene")
    );
}

#[test]
fn a_taylor_green_block_starts_on_the_vortex() {
    let text = with_block(
        "Box(min: [0.0, 0.0], max: [1.0, 1.0], velocity: TaylorGreen(u0: 2.0, length: 1.0))",
        false,
    );
    let scene = parse(&text).unwrap();
    validate(&scene).unwrap();
    let seeds = scene.blocks[0].seeds(0.05, 2, scene.base()).unwrap();
    assert_eq!(seeds.len(), 400);
    let k = 2.0 * std::f64::consts::PI;
    let (mut px, mut py) = (0.0, 0.0);
    for (x, v) in &seeds {
        assert!((v[0] - 2.0 * (k * x[0]).sin() * (k * x[1]).cos()).abs() < 1e-12);
        assert!((v[1] + 2.0 * (k * x[0]).cos() * (k * x[1]).sin()).abs() < 1e-12);
        px += v[0];
        py += v[1];
    }
    // Whole periods: no net momentum.
    assert!(px.abs() < 1e-9 && py.abs() < 1e-9);
    let bad = parse(&text.replace("length: 1.0", "length: 0.0")).unwrap();
    assert!(
        validate(&bad)
            .unwrap_err()
            .to_string()
            .contains("blocks[0].velocity.TaylorGreen.length = 0")
    );
}
