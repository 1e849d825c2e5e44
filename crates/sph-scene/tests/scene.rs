//! Reading, overriding and printing scenes.

use sph_scene::*;
use std::path::Path;

const TEXT: &str = r#"(
    dimension: 2,
    resolution: (dx: 0.05),
    materials: [(name: "water", density: 1000.0, sound_speed: Fixed(30.0))],
    gravity: [0.0, -9.81],
    tank: (min: [0.0, 0.0], max: [1.0, 1.0]),
    blocks: [Box(min: [0.0, 0.0], max: [0.5, 0.5], initial: [Uniform([1.0, 0.0])])],
    density: Summation,
    viscosity: Laminar(nu: 1e-3),
    boundaries: [DynamicParticles()],
    integrator: Leapfrog,
    time_step: Fixed(dt: 1e-4),
    end_time: 0.01,
)"#;

fn parse(text: &str) -> Result<Scene, SceneError> {
    parse_str(text, Path::new("s.ron"), &sph_models::registry())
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
            .get::<sph_models::boundary::DynamicParticles>()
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
    let r = sph_models::registry();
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
            .get::<sph_models::viscosity::Laminar>()
            .unwrap()
            .nu,
        Some(0.002)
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
    let r = sph_models::registry();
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
    let e = err("materials.0.colour=1");
    assert!(
        e.contains("valid fields: density, name, sound_speed, viscosity"),
        "{e}"
    );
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
        sph_scene::slots::DensityModel::from(sph_models::integrate::Symplectic)
    });
    assert!(result.is_err());
}

fn with_block(block: &str, dim3: bool) -> String {
    let text = TEXT.replace(
        "blocks: [Box(min: [0.0, 0.0], max: [0.5, 0.5], initial: [Uniform([1.0, 0.0])])]",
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
    let registry = sph_models::registry();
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

/// A fluid particle's position, velocity, mass and material component.
type State = ([f64; 2], [f64; 2], f64, Option<u16>);

/// The fluid particles of a built 2D scene, by id.
fn fluid_state(scene: &Scene) -> Vec<State> {
    use sph_models::prelude::*;
    let mut sim = build_dim::<glam::DVec2>(scene, &BuildOptions::default()).unwrap();
    let world = sim.world_mut();
    let mut q = world.query_filtered::<(
        &ParticleId,
        &Position<glam::DVec2>,
        &Velocity<glam::DVec2>,
        &Mass,
        Option<&MaterialId>,
    ), bevy_ecs::query::With<Fluid>>();
    let mut out: Vec<_> = q
        .iter(world)
        .map(|(id, x, v, m, mat)| {
            (
                id.0,
                (x.0.to_array(), v.0.to_array(), m.0, mat.map(|m| m.0)),
            )
        })
        .collect();
    out.sort_by_key(|(id, _)| *id);
    out.into_iter().map(|(_, s)| s).collect()
}

#[test]
fn initial_condition_models_set_each_blocks_velocity_in_order() {
    let text = with_block(
        "Box(min: [0.0, 0.0], max: [1.0, 1.0], initial: [Uniform([5.0, 5.0]), TaylorGreen(u0: 2.0, length: 1.0)])",
        false,
    );
    let scene = parse(&text).unwrap();
    validate(&scene).unwrap();
    let state = fluid_state(&scene);
    assert_eq!(state.len(), 400);
    let k = 2.0 * std::f64::consts::PI;
    let (mut px, mut py) = (0.0, 0.0);
    for (x, v, ..) in &state {
        assert!((v[0] - 2.0 * (k * x[0]).sin() * (k * x[1]).cos()).abs() < 1e-12);
        assert!((v[1] + 2.0 * (k * x[0]).cos() * (k * x[1]).sin()).abs() < 1e-12);
        px += v[0];
        py += v[1];
    }
    // Whole periods: no net momentum.
    assert!(px.abs() < 1e-9 && py.abs() < 1e-9);
    let bad = parse(&text.replace("length: 1.0", "length: 0.0")).unwrap();
    let e = validate(&bad).unwrap_err().to_string();
    assert!(e.contains("blocks[0].initial[1].length = 0"), "{e}");

    let uniform = parse(&with_block(
        "Box(min: [0.0, 0.0], max: [0.5, 0.5], initial: [Uniform([1.5, -0.5])])",
        false,
    ))
    .unwrap();
    assert!(
        fluid_state(&uniform)
            .iter()
            .all(|(_, v, ..)| *v == [1.5, -0.5])
    );
    let three = parse(&with_block(
        "Box(min: [0.0, 0.0], max: [0.5, 0.5], initial: [Uniform([1.0, 0.0, 0.0])])",
        false,
    ))
    .unwrap();
    let e = validate(&three).unwrap_err().to_string();
    assert!(
        e.contains("blocks[0].initial[0].Uniform") && e.contains("2 finite"),
        "{e}"
    );
    let unknown = parse(&with_block(
        "Box(min: [0.0, 0.0], max: [0.5, 0.5], initial: [Vortex(u0: 1.0)])",
        false,
    ))
    .unwrap_err()
    .to_string();
    assert!(
        unknown.contains("known initial-condition models: Jitter, TaylorGreen, Uniform"),
        "{unknown}"
    );
}

#[test]
fn jitter_draws_from_the_scene_seed() {
    let text = with_block(
        "Box(min: [0.0, 0.0], max: [0.5, 0.5], initial: [Jitter(amplitude: 0.2)])",
        false,
    );
    let lattice =
        fluid_state(&parse(&with_block("Box(min: [0.0, 0.0], max: [0.5, 0.5])", false)).unwrap());
    let a = fluid_state(&parse(&text).unwrap());
    let again = fluid_state(&parse(&text).unwrap());
    let seeded = text.replace("end_time: 0.01,", "end_time: 0.01, seed: 7,");
    let other = fluid_state(&parse(&seeded).unwrap());
    assert_eq!(a, again, "same seed, same particles");
    assert_ne!(a, other, "another seed, other particles");
    let mut largest: f64 = 0.0;
    for (p, q) in lattice.iter().zip(&a) {
        for axis in 0..2 {
            let d = (p.0[axis] - q.0[axis]).abs();
            assert!(d <= 0.2 * 0.05 + 1e-15, "moved {d}");
            largest = largest.max(d);
        }
    }
    assert!(largest > 0.15 * 0.05, "largest displacement {largest}");
    let bad = parse(&text.replace("0.2)", "0.3)")).unwrap();
    let e = validate(&bad).unwrap_err().to_string();
    assert!(
        e.contains("blocks[0].initial[0].amplitude = 0.3") && e.contains("0.25"),
        "{e}"
    );
}

const TWO_MATERIALS: &str = r#"materials: [
        (name: "water", density: 1000.0, sound_speed: Fixed(30.0)),
        (name: "brine", density: 1200.0, sound_speed: Fixed(25.0), viscosity: 2e-3),
    ]"#;

#[test]
fn blocks_name_their_material() {
    let text = with_block(
        r#"Box(min: [0.0, 0.0], max: [0.5, 0.25], material: "brine"), Box(min: [0.0, 0.25], max: [0.5, 0.5])"#,
        false,
    )
    .replace(
        r#"materials: [(name: "water", density: 1000.0, sound_speed: Fixed(30.0))]"#,
        TWO_MATERIALS,
    );
    let scene = parse(&text).unwrap();
    validate(&scene).unwrap();
    let state = fluid_state(&scene);
    assert_eq!(state.len(), 100);
    let area = 0.05 * 0.05;
    for (x, _, m, mat) in &state {
        let (rho0, id) = if x[1] < 0.25 {
            (1200.0, 1)
        } else {
            (1000.0, 0)
        };
        assert!((m - rho0 * area).abs() < 1e-12, "mass {m} at {x:?}");
        assert_eq!(*mat, Some(id));
    }
    // One material: no material component at all.
    let single =
        fluid_state(&parse(&with_block("Box(min: [0.0, 0.0], max: [0.5, 0.5])", false)).unwrap());
    assert!(single.iter().all(|s| s.3.is_none()));

    let e = validate(&parse(&text.replace(r#""brine")"#, r#""oil")"#)).unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("blocks[0].material")
            && e.contains("one of the scene's materials: water, brine"),
        "{e}"
    );
    let e = validate(&parse(&text.replace(r#"name: "brine""#, r#"name: "water""#)).unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("materials[1].name") && e.contains("materials[0] has it"),
        "{e}"
    );
    let e = validate(&parse(&text.replace("viscosity: Laminar(nu: 1e-3),", "")).unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("materials[1].viscosity") && e.contains("Laminar"),
        "{e}"
    );
}

#[test]
fn particle_blocks_read_ascii_and_binary_ply() {
    let dir = std::env::temp_dir().join(format!("sph-scene-ply-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let header = |format: &str, ty: &str| {
        format!(
            "ply\nformat {format} 1.0\nelement vertex 3\nproperty {ty} x\nproperty {ty} y\nproperty {ty} z\nend_header\n"
        )
    };
    let pts = [[0.1, 0.1, 0.0], [0.2, 0.1, 0.0], [0.3, 0.15, 0.0]];
    let mut ascii = header("ascii", "float");
    for p in pts {
        ascii += &format!("{} {} {}\n", p[0], p[1], p[2]);
    }
    std::fs::write(dir.join("a.ply"), ascii).unwrap();
    let mut binary = header("binary_little_endian", "double").into_bytes();
    for p in pts {
        for x in p {
            binary.extend_from_slice(&f64::to_le_bytes(x));
        }
    }
    std::fs::write(dir.join("b.ply"), binary).unwrap();
    let registry = sph_models::registry();
    for file in ["a.ply", "b.ply"] {
        let path = dir.join("s.ron");
        std::fs::write(
            &path,
            with_block(&format!("Particles(file: \"{file}\")"), false),
        )
        .unwrap();
        let scene = load(&path, &registry, &[]).unwrap();
        let got: Vec<[f64; 2]> = fluid_state(&scene).iter().map(|s| s.0).collect();
        for (g, p) in got.iter().zip(&pts) {
            assert!(
                (g[0] - p[0]).abs() < 1e-7 && (g[1] - p[1]).abs() < 1e-7,
                "{file}: {g:?}"
            );
        }
        assert_eq!(got.len(), 3, "{file}");
    }
    std::fs::write(
        dir.join("a.ply"),
        "ply\nformat ascii 1.0\nelement vertex 2\nend_header\n1 2\n",
    )
    .unwrap();
    let path = dir.join("s.ron");
    std::fs::write(&path, with_block("Particles(file: \"a.ply\")", false)).unwrap();
    let e = load(&path, &registry, &[]).unwrap_err().to_string();
    assert!(e.contains("a.ply") && e.contains("PLY"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The normals a wall model may need (mDBC's vectors to the ghost nodes): `nx`, `ny` (, `nz`)
/// of a PLY file's vertices, or the columns a CSV header names so, the positions then in the
/// columns it names `x`, `y`; none where the file has none.
#[test]
fn particle_files_give_their_normals_where_they_have_them() {
    let dir = std::env::temp_dir().join(format!("sph-scene-normals-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let read = |name: &str, text: &str, dim: usize| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        geometry::read_points_with_normals(&path, dim)
    };
    let ply = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n\
               property float z\nproperty float nx\nproperty float ny\nproperty float nz\n\
               end_header\n0.5 1.5 2.5 0 0.25 0\n1 2 3 -0.5 0 0\n";
    let (pos, normals) = read("n.ply", ply, 3).unwrap();
    assert_eq!(pos, vec![vec![0.5, 1.5, 2.5], vec![1.0, 2.0, 3.0]]);
    assert_eq!(
        normals,
        Some(vec![vec![0.0, 0.25, 0.0], vec![-0.5, 0.0, 0.0]])
    );
    let (pos, normals) = read("n.csv", "ny,x,nx,y\n0.25,1,0,2\n-0.5,3,0.5,4\n", 2).unwrap();
    assert_eq!(pos, vec![vec![1.0, 2.0], vec![3.0, 4.0]]);
    assert_eq!(normals, Some(vec![vec![0.0, 0.25], vec![0.5, -0.5]]));
    let (pos, normals) = read("plain.csv", "x,y\n1,2\n", 2).unwrap();
    assert_eq!((pos, normals), (vec![vec![1.0, 2.0]], None));
    let (_, normals) = read("plain.ply", &ply.replace("nx", "u"), 3).unwrap();
    assert_eq!(normals, None);
    let e = read("short.csv", "x,y,nx,ny\n1,2,0\n", 2)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("short.csv, line 2") && e.contains("at least 4"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn periodic_axes_are_checked() {
    let text = TEXT.replace(
        "tank: (min: [0.0, 0.0], max: [1.0, 1.0])",
        "tank: (min: [0.0, 0.0], max: [1.0, 1.0], periodic: [X])",
    );
    validate(&parse(&text).unwrap()).unwrap();
    let e = |t: String| validate(&parse(&t).unwrap()).unwrap_err().to_string();
    let z = e(text.replace("periodic: [X]", "periodic: [Z]"));
    assert!(
        z.contains("tank.periodic[0] = Z") && z.contains("2D"),
        "{z}"
    );
    let twice = e(text.replace("periodic: [X]", "periodic: [X, X]"));
    assert!(
        twice.contains("tank.periodic[1]") && twice.contains("each axis once"),
        "{twice}"
    );
    let short = e(text
        .replace("max: [1.0, 1.0], periodic", "max: [0.3, 1.0], periodic")
        .replace("max: [0.5, 0.5]", "max: [0.3, 0.5]"));
    assert!(short.contains("three kernel supports"), "{short}");
    // A wall across the seam (the one that made the first neighbour build quadratic), a
    // plane tilted to the periodic axis; a wall within the period is accepted.
    let with_wall = |wall: &str| {
        text.replace(
            "boundaries: [DynamicParticles()],",
            &format!("walls: [{wall}],\n    boundaries: [DynamicParticles()],"),
        )
    };
    validate(&parse(&with_wall("Box(min: [0.6, 0.8], max: [0.9, 0.9])")).unwrap()).unwrap();
    let seam = e(with_wall("Box(min: [-9.81, 0.8], max: [0.2, 0.9])"));
    assert!(
        seam.contains("walls[0]")
            && seam.contains("from -9.81 to 0.2 m along the periodic axis x")
            && seam.contains("within the period 0 to 1 m"),
        "{seam}"
    );
    let tilted = e(with_wall("Plane(point: [0.0, 0.1], normal: [0.1, 1.0])"));
    assert!(
        tilted.contains("walls[0].normal") && tilted.contains("periodic axis x"),
        "{tilted}"
    );
    validate(&parse(&with_wall("Plane(point: [0.0, 0.0], normal: [0.0, 1.0])")).unwrap()).unwrap();
}

/// A scene that still names a model by a name it had before is told the name it has now,
/// with where in the file it stands, and is not run under the old name.
#[test]
fn a_renamed_model_is_named_in_the_error() {
    let text = TEXT.replace(
        "end_time:",
        "probes: [Pressure(name: \"p\", at: [0.5, 0.1])],\n    end_time:",
    );
    let e = parse(&text).unwrap_err().to_string();
    assert!(
        e.contains("unknown probe model `Pressure` (it is now called `PointPressure`)")
            && e.contains("s.ron:"),
        "{e}"
    );
    let now = text.replace("Pressure(name", "PointPressure(name");
    assert_eq!(parse(&now).unwrap().probes[0].0.name(), "PointPressure");
}

/// Two blocks of water and brine, the second overlapping the first, with `overlap` given.
fn overlapping(overlap: &str) -> String {
    with_block(
        &format!(
            r#"Box(min: [0.0, 0.0], max: [0.5, 0.5]), Box(min: [0.25, 0.0], max: [0.75, 0.25], material: "brine"{overlap})"#
        ),
        false,
    )
    .replace(
        r#"materials: [(name: "water", density: 1000.0, sound_speed: Fixed(30.0))]"#,
        TWO_MATERIALS,
    )
}

/// Overlapping blocks are refused by default, naming both blocks, the extent of the overlap
/// and where the later block stands in the file; blocks that only touch are accepted.
#[test]
fn overlapping_blocks_are_refused_with_the_overlap() {
    let e = parse(&overlapping(""))
        .and_then(|s| validate(&s).map(|_| s))
        .unwrap_err()
        .located(Path::new("s.ron"), &overlapping(""), &[])
        .to_string();
    // dx = 0.05: blocks[1] from x = 0.275 on, blocks[0] up to x = 0.475 and y = 0.225.
    assert!(
        e.contains("s.ron:10:")
            && e.contains("blocks[1] = a block that overlaps blocks[0] from [0.275000, 0.025000] to [0.475000, 0.225000]")
            && e.contains("25 of its particles lie inside blocks[0] and 25 of blocks[0]'s inside it")
            && e.contains("`overlap: Replace`")
            && e.contains("`overlap: Keep`"),
        "{e}"
    );
    let touching = with_block(
        "Box(min: [0.0, 0.0], max: [0.5, 0.25]), Box(min: [0.0, 0.25], max: [0.5, 0.5])",
        false,
    );
    validate(&parse(&touching).unwrap()).unwrap();
}

/// `Replace` gives the overlap to the later block, `Keep` to the earlier one: either way
/// one particle per lattice point, of the block that holds it.
#[test]
fn a_later_block_replaces_or_keeps_the_overlap_as_it_says() {
    // blocks[0]: 10 x 10 water; blocks[1]: 10 x 5 brine, half of it over blocks[0].
    for (overlap, water, brine) in [("Replace", 100 - 25, 50), ("Keep", 100, 50 - 25)] {
        let scene = parse(&overlapping(&format!(", overlap: {overlap}"))).unwrap();
        validate(&scene).unwrap();
        let state = fluid_state(&scene);
        let count = |id: u16| state.iter().filter(|s| s.3 == Some(id)).count();
        assert_eq!((count(0), count(1)), (water, brine), "{overlap}");
        let in_overlap = |x: &[f64; 2]| x[0] > 0.25 && x[0] < 0.5 && x[1] < 0.25;
        let owner = if overlap == "Replace" { 1 } else { 0 };
        assert!(
            state
                .iter()
                .filter(|s| in_overlap(&s.0))
                .all(|s| s.3 == Some(owner)),
            "{overlap}"
        );
        // The resolved scene prints the option and reads back with it.
        assert!(to_ron(&scene).contains(&format!("overlap: {overlap}")));
    }
    // A drop carved out of the tank it falls in: a circle replacing a box.
    let drop = with_block(
        "Box(min: [0.0, 0.0], max: [0.5, 0.5]), Sphere(center: [0.25, 0.25], radius: 0.1, overlap: Replace)",
        false,
    );
    let scene = parse(&drop).unwrap();
    validate(&scene).unwrap();
    let state = fluid_state(&scene);
    assert_eq!(state.len(), 100);
}

/// A particle file that repeats a point, or blocks whose particles end up on each other in
/// any other way, is stopped before the first step with the particles' positions.
#[test]
fn coincident_particles_are_refused_with_their_positions() {
    let dir = std::env::temp_dir().join(format!("sph-scene-coincident-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("points.csv");
    std::fs::write(&file, "x,y\n0.1,0.1\n0.2,0.1\n0.1,0.1\n").unwrap();
    let text = with_block(
        &format!("Particles(file: {:?})", file.to_str().unwrap()),
        false,
    );
    let scene = parse(&text).unwrap();
    validate(&scene).unwrap();
    let e = build_dim::<glam::DVec2>(&scene, &BuildOptions::default())
        .err()
        .expect("refused")
        .to_string();
    assert!(
        e.contains("fluid particle 0 at [0.1, 0.1] starts 0.000e0 m from fluid particle 2 at [0.1, 0.1], closer than 0.1 dx = 5.000e-3 m"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A particle file's region is half a spacing around each of its points: a box over them
/// overlaps it, and `Keep` leaves out the box's lattice points near them.
#[test]
fn a_particle_file_overlaps_the_blocks_near_its_points() {
    let dir = std::env::temp_dir().join(format!("sph-scene-file-overlap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("points.csv");
    // Two points on the box's lattice (dx = 0.05: 0.025 + i 0.05), one far from it.
    std::fs::write(&file, "x,y\n0.125,0.125\n0.225,0.125\n0.9,0.9\n").unwrap();
    let blocks = |overlap: &str| {
        with_block(
            &format!(
                "Particles(file: {:?}), Box(min: [0.0, 0.0], max: [0.5, 0.5]{overlap})",
                file.to_str().unwrap()
            ),
            false,
        )
    };
    let e = validate(&parse(&blocks("")).unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("blocks[1] = a block that overlaps blocks[0] from [0.125000, 0.125000] to [0.225000, 0.125000]: 2 of its particles lie inside blocks[0] and 2 of blocks[0]'s inside it"),
        "{e}"
    );
    let scene = parse(&blocks(", overlap: Keep")).unwrap();
    validate(&scene).unwrap();
    assert_eq!(fluid_state(&scene).len(), 3 + 100 - 2);
    std::fs::remove_dir_all(&dir).unwrap();
}
