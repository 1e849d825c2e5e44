//! `docs/scene-format.md` documents every field and variant of the schema: every key of the
//! serialised scenes below (which together use every option) appears in the document as the
//! start of a code span, and every model registered in any slot has a table row.

use std::collections::BTreeSet;
use std::path::Path;

const SCENES: [&str; 2] = [
    r#"(
        dimension: 2,
        resolution: (dx: 0.05, h_factor: 1.3),
        kernel: QuinticSpline,
        materials: [(name: "water", density: 1000.0, sound_speed: SqrtGH(20.0))],
        gravity: [0.0, -9.81],
        tank: (min: [0.0, 0.0], max: [1.0, 1.0], open_top: false),
        blocks: [
            Box(min: [0.0, 0.0], max: [0.5, 0.5], material: "water", initial: [Uniform([0.0, 0.0])], fields: {"temperature": 300.0}),
            Sphere(center: [0.7, 0.7], radius: 0.1, initial: [TaylorGreen(u0: 1.0, length: 1.0), Jitter(amplitude: 0.1)]),
            Particles(file: "points.ply"),
        ],
        walls: [
            Box(min: [0.8, 0.0], max: [0.9, 0.2], motion: Sliding([0.1, 0.0])),
            Plane(point: [0.0, 0.0], normal: [0.0, 1.0], motion: Translating([0.0, 0.0])),
            Particles(file: "walls.csv", motion: Sinusoidal(amplitude: [0.01, 0.0], period: 1.0)),
        ],
        density: Continuity(diffusion: Fourtakas(delta: 0.1)),
        equation_of_state: Tait(gamma: 7.0),
        viscosity: Artificial(alpha: 0.02, beta: 0.0),
        forces: [],
        boundaries: [DynamicParticles(layers: 2)],
        integrator: Symplectic,
        time_step: Adaptive(safety: 0.2),
        end_time: 1.0,
        output: (dir: "out/x", interval: 0.1),
        probes: [Front(every: 0.1), PointPressure(name: "p", at: [0.5, 0.1], every: 0.1), KineticEnergy(every: 0.1)],
        outputs: [Vtk(every: 0.1), Csv(every: 0.1)],
        seed: 3,
        leaving: Remove,
        limits: (max_particles: 1000000),
    )"#,
    r#"(
        dimension: 3,
        resolution: (dx: 0.1),
        kernel: CubicSpline,
        materials: [
            (name: "water", density: 1000.0, sound_speed: Fixed(20.0)),
            (name: "oil", density: 900.0, sound_speed: Fixed(20.0), viscosity: 1e-4),
        ],
        tank: (min: [0.0, 0.0, 0.0], max: [1.0, 1.0, 1.0], periodic: [X, Y]),
        blocks: [
            Box(min: [0.0, 0.0, 0.0], max: [0.5, 0.5, 0.5]),
            Cylinder(base: [0.7, 0.7, 0.0], radius: 0.1, height: 0.3, material: "oil"),
        ],
        density: Continuity(diffusion: MolteniColagrossi(delta: 0.1)),
        equation_of_state: Tait(background: 100.0),
        viscosity: Laminar(nu: 1e-6),
        shifting: Fickian(coefficient: 2.0, surface_threshold: 2.4, max_shift: 0.1),
        integrator: Leapfrog,
        time_step: Fixed(dt: 1e-4),
        end_time: 1.0,
        boundaries: [GeneralizedWall(layers: 3, slip: FreeSlip)],
        probes: [MaxSpeed(), VelocityLine(name: "u", from: [0.5, 0.0, 0.5], to: [0.5, 1.0, 0.5], points: 5), Sample(name: "rho", field: "density", at: [0.5, 0.5, 0.5])],
    )"#,
];

fn keys(v: &serde_json::Value, out: &mut BTreeSet<String>) {
    match v {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                out.insert(k.clone());
                keys(v, out);
            }
        }
        serde_json::Value::Array(items) => items.iter().for_each(|v| keys(v, out)),
        // Unit variants and models without parameters serialise as strings.
        serde_json::Value::String(s)
            if s.chars().next().is_some_and(|c| c.is_ascii_uppercase()) =>
        {
            out.insert(s.clone());
        }
        _ => {}
    }
}

#[test]
fn the_scene_reference_covers_every_field() {
    let doc_path = sph_tests::root().join("docs/scene-format.md");
    let doc = std::fs::read_to_string(&doc_path).unwrap();
    let registry = sph_tests::registry();
    let mut all = BTreeSet::new();
    for text in SCENES {
        let scene = sph_scene::parse_str(text, Path::new("kitchen-sink.ron"), &registry)
            .unwrap_or_else(|e| panic!("{e}"));
        keys(&serde_json::to_value(&scene).unwrap(), &mut all);
    }
    for kind in [
        "WendlandC2",
        "WendlandC4",
        "Summation",
        "Euler",
        "None",
        "Keep",
        "Stop",
        "NoSlip",
    ] {
        all.insert(kind.to_string());
    }
    let missing: Vec<&String> = all
        .iter()
        .filter(|k| !doc.contains(&format!("`{k}")))
        .collect();
    assert!(
        missing.is_empty(),
        "docs/scene-format.md does not document: {missing:?}"
    );
    assert!(all.len() > 50, "{} keys", all.len());
    // Every registered model, in every slot, has its entry.
    let undocumented: Vec<String> = sph_core::model::Slot::ALL
        .iter()
        .flat_map(|slot| registry.names(*slot))
        .filter(|name| !doc.contains(&format!("| `{name}` |")))
        .map(String::from)
        .collect();
    assert!(
        undocumented.is_empty(),
        "docs/scene-format.md has no table row for the models {undocumented:?}"
    );
}
