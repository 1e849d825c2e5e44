//! Delta-plus SPH's particle shifting and tensile-instability control (`shifting:
//! DeltaPlus()`, Sun et al. 2017): the free-surface indicator finds the surface of a still
//! tank, the shifting orders a disordered tank without moving its surface, and the
//! tensile-instability control takes the force of a uniform tension to zero where the
//! symmetric pressure gradient pulls a disordered distribution together. Next to a wall
//! neither this shifting nor the Fickian one moves a particle towards it.

use glam::DVec2;
use sph_core::field::Fields;
use sph_models::prelude::*;

/// A tank of still water 1 m wide and 0.5 m deep, dx = 0.02, dynamic boundary particles.
const TANK: &str = r#"(
    dimension: 2,
    resolution: (dx: 0.02),
    materials: [(name: "water", density: 1000.0, sound_speed: SqrtGH(20.0))],
    gravity: [0.0, -9.81],
    tank: (min: [0.0, 0.0], max: [1.0, 1.0], open_top: true),
    blocks: [Box(min: [0.0, 0.0], max: [1.0, 0.5], initial: [INITIAL])],
    density: Continuity(diffusion: Antuono(delta: 0.1)),
    equation_of_state: Tait(gamma: 7.0),
    viscosity: Artificial(alpha: 0.02),
    boundaries: [DynamicParticles(layers: 3)],
    SHIFTING
    integrator: Symplectic,
    time_step: Adaptive(safety: 0.2),
    end_time: 1.0,
    output: (interval: 1.0),
)"#;

/// A periodic box of water, 40 x 40 particles jittered by a fifth of a spacing, no gravity.
const PERIODIC: &str = r#"(
    dimension: 2,
    resolution: (dx: 0.025),
    materials: [(name: "water", density: 1000.0, sound_speed: Fixed(10.0))],
    gravity: [0.0, 0.0],
    tank: (min: [0.0, 0.0], max: [1.0, 1.0], open_top: false, periodic: [X, Y]),
    blocks: [Box(min: [0.0, 0.0], max: [1.0, 1.0], initial: [Jitter(amplitude: 0.2)])],
    density: Continuity(),
    equation_of_state: Tait(gamma: 7.0),
    viscosity: Artificial(alpha: 0.02),
    SHIFTING
    integrator: Symplectic,
    time_step: Adaptive(safety: 0.2),
    end_time: 1.0,
    output: (interval: 1.0),
)"#;

fn build(text: &str, initial: &str, shifting: &str) -> Simulation<DVec2> {
    let registry = sph_tests::registry();
    let text = text
        .replace("INITIAL", initial)
        .replace("SHIFTING", shifting);
    let scene = sph_scene::parse_str(&text, std::path::Path::new("delta_plus.ron"), &registry)
        .unwrap_or_else(|e| panic!("{e}"));
    sph_scene::build_dim::<DVec2>(&scene, &Default::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// Each fluid particle's distance to its nearest fluid neighbour, in spacings (the nearest
/// image across periodic seams of a box of side `period`, if given).
fn nearest(sim: &Simulation<DVec2>, dx: f64, period: Option<f64>) -> Vec<f64> {
    let p = sim.world().resource::<Particles<DVec2>>();
    let nf = p.n_fluid;
    (0..nf)
        .map(|a| {
            (0..nf)
                .filter(|&b| b != a)
                .map(|b| {
                    let mut r = p.pos[a] - p.pos[b];
                    if let Some(l) = period {
                        r -= (r / l).round() * l;
                    }
                    r.length()
                })
                .fold(f64::INFINITY, f64::min)
                / dx
        })
        .collect()
}

/// On a still tank at rest, `lambda` is 1 inside the fluid (within 2 %, the lattice's error),
/// half of that on the flat free surface (a neighbourhood cut in half: `B_yy` = 1/2) with a
/// vertical normal, and the dynamic wall particles complete the neighbourhood of the fluid
/// next to them: no fluid particle is taken for a splash.
#[test]
fn the_free_surface_indicator_finds_the_surface_of_a_still_tank() {
    let mut sim = build(TANK, "", "shifting: DeltaPlus(),");
    sim.initialize().unwrap();
    let (inside, surface, least) = lambda_ranges(&sim, 0.02, 0.5, 1.0);
    println!("lambda inside {inside:?}, on the free surface {surface:?}");
    assert!(inside.0 > 0.98 && inside.1 <= 1.0, "inside {inside:?}");
    assert!(
        (surface.0 - 0.5).abs() < 0.02 && (surface.1 - 0.5).abs() < 0.02,
        "surface {surface:?}"
    );
    assert!(
        least > 0.4,
        "a particle at rest taken for a splash: {least}"
    );
}

/// The range of `lambda` below the top two layers of a still tank `width` wide filled to
/// `depth` (the support is 2h = 2.83 dx) and in its top layer away from the side walls, where
/// the normal must be vertical; and its least value.
fn lambda_ranges<V: Vector>(
    sim: &Simulation<V>,
    dx: f64,
    depth: f64,
    width: f64,
) -> ((f64, f64), (f64, f64), f64) {
    let fields = sim.world().resource::<Fields>();
    let (l, n) = (
        fields.get("surface_lambda").unwrap().column,
        fields.get("surface_normal").unwrap().column,
    );
    let p = sim.world().resource::<Particles<V>>();
    let (lambda, normal) = (&p.fields.scalars[l], &p.fields.vectors[n]);
    let up = V::DIM - 1;
    let (mut inside, mut surface) = ((f64::MAX, f64::MIN), (f64::MAX, f64::MIN));
    for a in 0..p.n_fluid {
        let (x, lam) = (p.pos[a], lambda[a]);
        let away = (0..up).all(|i| x.get(i) > 3.0 * dx && x.get(i) < width - 3.0 * dx);
        if x.get(up) < depth - 2.0 * dx {
            inside = (inside.0.min(lam), inside.1.max(lam));
        } else if x.get(up) > depth - dx && away {
            surface = (surface.0.min(lam), surface.1.max(lam));
            assert!(
                normal[a].get(up).abs() > 0.9999,
                "normal {:?} at {x:?}",
                normal[a]
            );
        }
    }
    let least = lambda[..p.n_fluid].iter().copied().fold(f64::MAX, f64::min);
    (inside, surface, least)
}

/// The same in 3D (a tank 0.5 m square, water 0.25 m deep, dx = 0.05): `lambda` by the 3 x 3
/// eigenvalue, about 1 inside and 1/2 on the flat surface, with a vertical normal.
#[test]
fn the_free_surface_indicator_finds_the_surface_of_a_still_tank_in_3d() {
    let text = TANK
        .replace("dimension: 2", "dimension: 3")
        .replace("dx: 0.02", "dx: 0.05")
        .replace("[0.0, -9.81]", "[0.0, 0.0, -9.81]")
        .replace(
            "tank: (min: [0.0, 0.0], max: [1.0, 1.0]",
            "tank: (min: [0.0, 0.0, 0.0], max: [0.5, 0.5, 0.5]",
        )
        .replace(
            "Box(min: [0.0, 0.0], max: [1.0, 0.5]",
            "Box(min: [0.0, 0.0, 0.0], max: [0.5, 0.5, 0.25]",
        )
        .replace("INITIAL", "")
        .replace("SHIFTING", "shifting: DeltaPlus(),");
    let registry = sph_tests::registry();
    let scene = sph_scene::parse_str(&text, std::path::Path::new("tank_3d.ron"), &registry)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut sim = sph_scene::build_dim::<glam::DVec3>(&scene, &Default::default())
        .unwrap_or_else(|e| panic!("{e}"));
    sim.initialize().unwrap();
    let (inside, surface, _) = lambda_ranges(&sim, 0.05, 0.25, 0.5);
    println!("3D: lambda inside {inside:?}, on the free surface {surface:?}");
    assert!(inside.0 > 0.97 && inside.1 <= 1.0, "inside {inside:?}");
    assert!(
        (surface.0 - 0.5).abs() < 0.03 && (surface.1 - 0.5).abs() < 0.03,
        "surface {surface:?}"
    );
}

/// The tank, jittered by a fifth of a spacing, after `t`: each fluid particle's distance to
/// its nearest neighbour (in spacings) and the highest fluid particle.
fn jittered_tank(shifting: &str, t: f64) -> (Vec<f64>, f64) {
    let mut sim = build(TANK, "Jitter(amplitude: 0.2)", shifting);
    sim.initialize().unwrap();
    while sim.time() < t - 1e-12 {
        sim.step().unwrap();
    }
    let p = sim.world().resource::<Particles<DVec2>>();
    let top = p.pos[..p.n_fluid]
        .iter()
        .map(|x| x.y)
        .fold(f64::MIN, f64::max);
    (nearest(&sim, 0.02, None), top)
}

/// The jitter leaves 467 of 1,250 particles nearer than 0.8 dx to a neighbour. After 0.3 s
/// of settling, the shifting leaves 2 (51 without it): one pair 0.796 dx apart on the free
/// surface next to a side wall, where the shift keeps to the surface and does not move
/// towards the wall (before the wall rule, none; the least distance is the measure that
/// matters there, 0.796 dx against 0.594 dx without). The free surface stays where it
/// was (within a quarter spacing): the tangential shifting at the surface does not lift it.
#[test]
fn the_shifting_orders_a_jittered_tank_without_moving_its_surface() {
    let (start, top0) = jittered_tank("", 0.0);
    let (with, top) = jittered_tank("shifting: DeltaPlus(),", 0.3);
    let (without, _) = jittered_tank("", 0.3);
    let close = |d: &[f64]| d.iter().filter(|x| **x < 0.8).count();
    let mean = |d: &[f64]| d.iter().sum::<f64>() / d.len() as f64;
    let least = |d: &[f64]| d.iter().copied().fold(f64::MAX, f64::min);
    println!(
        "least nearest distance {:.4} / {:.4} / {:.4} dx",
        least(&start),
        least(&with),
        least(&without)
    );
    println!(
        "nearer than 0.8 dx: {} at the start, {} with the shifting, {} without; mean nearest \
         distance {:.4} / {:.4} / {:.4} dx; top {top0:.5} -> {top:.5} m",
        close(&start),
        close(&with),
        close(&without),
        mean(&start),
        mean(&with),
        mean(&without)
    );
    assert!(
        close(&start) > 400 && close(&without) > 20,
        "the jitter is felt"
    );
    assert!(close(&with) * 10 < close(&without), "{}", close(&with));
    assert!(least(&with) > 0.75, "{}", least(&with));
    assert!(mean(&with) > mean(&without));
    assert!((top - top0).abs() < 0.25 * 0.02, "{top0} -> {top}");
}

/// A periodic box at a uniform tension (-970 Pa, continuity density at 0.99 rho0) with a
/// jittered distribution: the exact solution is rest. The symmetric pressure gradient pulls
/// the particles together (the tensile instability: after 0.2 s two are 0.18 dx apart);
/// with the control each particle's pressure force is zero to round-off and the box stays at
/// rest.
#[test]
fn the_tensile_control_holds_a_box_under_uniform_tension_at_rest() {
    let run = |shifting: &str| {
        let mut sim = build(PERIODIC, "", shifting);
        for mut rho in sim
            .world_mut()
            .query::<&mut Density>()
            .iter_mut(sim.world_mut())
        {
            rho.0 = 990.0;
        }
        sim.initialize().unwrap();
        let acc = {
            let p = sim.world().resource::<Particles<DVec2>>();
            let pmax = p.p[..p.n_fluid].iter().map(|x| x.abs()).fold(0.0, f64::max);
            assert!(pmax > 900.0 && p.p[..p.n_fluid].iter().all(|x| *x < 0.0));
            p.acc[..p.n_fluid]
                .iter()
                .map(|a| a.length())
                .fold(0.0, f64::max)
        };
        while sim.time() < 0.2 - 1e-12 {
            sim.step().unwrap();
        }
        let least = nearest(&sim, 0.025, Some(1.0))
            .into_iter()
            .fold(f64::MAX, f64::min);
        let p = sim.world().resource::<Particles<DVec2>>();
        let speed = p.vel[..p.n_fluid]
            .iter()
            .map(|v| v.length())
            .fold(0.0, f64::max);
        (acc, least, speed)
    };
    let (acc0, least0, speed0) = run("");
    let (acc, least, speed) = run("shifting: DeltaPlus(),");
    println!(
        "largest acceleration at t = 0: {acc0:.4e} m/s^2 symmetric, {acc:.4e} with the control; \
         after 0.2 s nearest pair {least0:.4} / {least:.4} dx, largest speed {speed0:.4e} / \
         {speed:.4e} m/s"
    );
    assert!(acc0 > 10.0 && acc < 1e-9 * acc0, "{acc0} {acc}");
    assert!(least0 < 0.3, "the symmetric form clumps: {least0}");
    assert!(least > 0.6 && speed < 1e-12, "{least} {speed}");
}

/// Thresholds out of order are refused with the field, the value and the range.
#[test]
fn thresholds_out_of_order_are_refused() {
    let text = PERIODIC.replace(
        "SHIFTING",
        "shifting: DeltaPlus(free_surface: 0.8, surface_region: 0.75),",
    );
    let registry = sph_tests::registry();
    let scene = sph_scene::parse_str(&text, std::path::Path::new("bad.ron"), &registry)
        .unwrap_or_else(|e| panic!("{e}"));
    let err = sph_scene::validate(&scene).unwrap_err().to_string();
    println!("{err}");
    assert!(
        err.contains("free_surface") && err.contains("0.8") && err.contains("0.75"),
        "{err}"
    );
}

/// One step of the jittered tank with `shifting` and one without from the same state: the
/// two differ by the shifts alone (with the tensile control off the forces are the same).
/// Returns the simulation with the shifting and, away from the side walls, the vertical part
/// of each shift over its length in the bottom layer and inside the fluid (beyond the support
/// of every wall), with the fluid index of each.
fn shift_directions(shifting: &str) -> (Simulation<DVec2>, Vec<(usize, f64)>, Vec<f64>) {
    let step = |shifting: &str| {
        let mut sim = build(TANK, "Jitter(amplitude: 0.2)", shifting);
        sim.initialize().unwrap();
        sim.step().unwrap();
        sim
    };
    let with = step(shifting);
    let without = step("");
    let (p, q) = (
        with.world().resource::<Particles<DVec2>>(),
        without.world().resource::<Particles<DVec2>>(),
    );
    let (dx, h) = (0.02, 0.02 * 1.414);
    let (mut floor, mut inside) = (Vec::new(), Vec::new());
    for a in 0..p.n_fluid {
        let (x, d) = (q.pos[a], p.pos[a] - q.pos[a]);
        let away = x.x > 2.0 * h + dx && x.x < 1.0 - 2.0 * h - dx;
        if x.y < dx && away {
            floor.push((a, d.y / d.length()));
        } else if x.y > 2.0 * h + dx && away && x.y < 0.5 - 4.0 * dx {
            inside.push(d.y / d.length());
        }
    }
    (with, floor, inside)
}

/// Asserts that inside the fluid the shifts go up and down alike, and that in the bottom
/// layer none goes down while some go up (particles too close to the one below are still
/// moved apart).
fn assert_no_shift_into_the_floor(name: &str, floor: &[f64], inside: &[f64]) {
    let down = |v: &[f64], by: f64| v.iter().filter(|y| **y < -by).count();
    let up = |v: &[f64], by: f64| v.iter().filter(|y| **y > by).count();
    let lowest = floor.iter().copied().fold(f64::MAX, f64::min);
    println!(
        "{name}: dy / |dr| in the bottom layer ({} particles): least {lowest:.3e}, {} above \
         0.1; inside ({}): {} below -0.1, {} above 0.1",
        floor.len(),
        up(floor, 0.1),
        inside.len(),
        down(inside, 0.1),
        up(inside, 0.1)
    );
    assert!(floor.len() > 30 && inside.len() > 300);
    assert!(
        down(inside, 0.1) > inside.len() / 4 && up(inside, 0.1) > inside.len() / 4,
        "the jitter shifts up and down inside"
    );
    assert!(
        lowest > -0.01,
        "a particle of the bottom layer is shifted towards the floor: {lowest}"
    );
    assert!(up(floor, 0.1) > 3, "the bottom layer is still shifted up");
}

/// Next to a wall the shift never moves a particle towards it: the part of `dr` into the wall
/// is taken off (`dr - n_w (n_w . dr)` where `n_w . dr < 0`, `n_w` the normal of the walls
/// within the support). On the jittered tank (see [`shift_directions`]) no shift of the
/// bottom layer goes down, and `wall_normal` is the floor's there, upward, and zero beyond
/// the support of every wall. Without this the bottom layer is shifted down as often as up,
/// and the shifting drives noise into the pressure on mDBC walls (Lobovsky's sensor 1: 107 %
/// of rho g H against 10.5 % with it, at 1,800 particles; docs/tradeoffs.md).
#[test]
fn next_to_a_wall_the_shift_never_moves_a_particle_towards_it() {
    let (with, floor, inside) = shift_directions("shifting: DeltaPlus(tensile_control: false),");
    let fields = with.world().resource::<Fields>();
    let n = fields.get("wall_normal").unwrap().column;
    let p = with.world().resource::<Particles<DVec2>>();
    let wall = &p.fields.vectors[n];
    for &(a, _) in &floor {
        assert!((wall[a] - DVec2::Y).length() < 0.01, "{:?}", wall[a]);
    }
    let (dx, h) = (0.02, 0.02 * 1.414);
    for (a, x) in p.pos[..p.n_fluid].iter().enumerate() {
        let away = x.x > 2.0 * h + dx && x.x < 1.0 - 2.0 * h - dx;
        if away && x.y > 2.0 * h + dx && x.y < 0.5 - 4.0 * dx {
            assert_eq!(wall[a], DVec2::ZERO, "at {x:?}");
        }
    }
    let floor: Vec<f64> = floor.iter().map(|f| f.1).collect();
    assert_no_shift_into_the_floor("DeltaPlus", &floor, &inside);
    // `towards_walls: true` (Sun et al.'s scheme) stores no wall normal and shifts the bottom
    // layer down as well as up.
    let (sim, floor, _) =
        shift_directions("shifting: DeltaPlus(tensile_control: false, towards_walls: true),");
    assert!(
        sim.world()
            .resource::<Fields>()
            .get("wall_normal")
            .is_none()
    );
    let lowest = floor.iter().map(|f| f.1).fold(f64::MAX, f64::min);
    println!("towards_walls: true: least dy / |dr| in the bottom layer {lowest:.3}");
    assert!(lowest < -0.5, "{lowest}");
}

/// The same rule in Fickian shifting (Lind et al. 2012) with `towards_walls: false`: no shift
/// of the bottom layer goes down. Without it the Fickian shifting with mDBC walls doubles the
/// wall-pressure noise on Lobovsky's dam break (27.5 % of rho g H at sensor 1 against 13.7 %
/// without shifting; 6.71 % with it).
#[test]
fn next_to_a_wall_the_fickian_shift_keeps_off_it_when_asked() {
    let (_, floor, inside) =
        shift_directions("shifting: Fickian(coefficient: 2.0, towards_walls: false),");
    let floor: Vec<f64> = floor.iter().map(|f| f.1).collect();
    assert_no_shift_into_the_floor("Fickian", &floor, &inside);
}
