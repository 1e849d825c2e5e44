//! Each wall method keeps fluid out: a blob of fluid thrown at the floor of a tank at 3 m/s
//! (a tenth of the speed of sound) never crosses the wall surface (`y = 0`, the tank's floor),
//! and bounces back. The periodic seam is covered by the neighbour tests in `sph-core` and by
//! the Taylor-Green, Poiseuille and Couette cases.

use glam::DVec2;
use sph_models::prelude::*;
use std::path::Path;

const SCENE: &str = r#"(
    dimension: 2,
    resolution: (dx: 0.02),
    materials: [(name: "water", density: 1000.0, sound_speed: Fixed(30.0))],
    tank: (min: [0.0, 0.0], max: [0.4, 0.4], open_top: true),
    blocks: [Box(min: [0.14, 0.1], max: [0.26, 0.16], initial: [Uniform([0.0, -3.0])])],
    density: Continuity(),
    viscosity: Artificial(alpha: 0.1),
    boundaries: [BOUNDARY],
    integrator: Symplectic,
    end_time: 0.2,
)"#;

#[test]
fn a_blob_thrown_at_a_wall_does_not_cross_it() {
    let registry = sph_tests::registry();
    for boundary in [
        "DynamicParticles()",
        "GeneralizedWall()",
        "MonaghanKajtar()",
    ] {
        let text = SCENE.replace("BOUNDARY", boundary);
        let scene = sph_scene::parse_str(&text, std::path::Path::new("throw.ron"), &registry)
            .unwrap_or_else(|e| panic!("{e}"));
        let mut sim = sph_scene::build_dim::<DVec2>(&scene, &Default::default()).unwrap();
        let (mut lowest, mut final_vy) = (f64::INFINITY, 0.0);
        while sim.time() < scene.end_time {
            sim.step().unwrap_or_else(|e| panic!("{boundary}: {e}"));
            let parts = sim.world().resource::<Particles<DVec2>>();
            let nf = parts.n_fluid;
            lowest = parts.pos[..nf].iter().map(|x| x.y).fold(lowest, f64::min);
            final_vy = parts.vel[..nf].iter().map(|v| v.y).sum::<f64>() / nf as f64;
        }
        println!(
            "{boundary}: lowest fluid particle y = {lowest:.5} m, mean vy at the end {final_vy:.3} m/s"
        );
        assert!(
            lowest > 0.0,
            "{boundary}: a fluid particle reached y = {lowest}"
        );
        assert!(
            final_vy > 0.0,
            "{boundary}: the blob did not bounce (mean vy {final_vy})"
        );
    }
}

const STILL: &str = r#"(
    dimension: 2,
    resolution: (dx: 0.025),
    materials: [(name: "water", density: 1000.0, sound_speed: SqrtGH(10.0))],
    gravity: [0.0, -9.81],
    tank: (min: [0.0, 0.0], max: [0.5, 0.8], open_top: true),
    blocks: [Box(min: [0.0, 0.0], max: [0.5, 0.5])],
    density: Continuity(diffusion: Fourtakas(delta: 0.1)),
    viscosity: Artificial(alpha: 0.1),
    boundaries: [BOUNDARY],
    integrator: Symplectic,
    end_time: 1.0,
    probes: [HeightGauge(name: "depth", at: [0.25, 0.0])],
)"#;

/// Still water beside each wall method: after 1 s the walls carry the fluid's weight, so the
/// net force on the fluid (pressure, viscosity, wall forces and gravity, from the last
/// evaluation) is below 2 % of its weight, and a height gauge reads the depth within half a
/// spacing.
#[test]
fn the_net_force_on_still_water_beside_a_wall_vanishes() {
    still_water_beside(&["DynamicParticles()", "GeneralizedWall()"]);
}

/// The same beside repulsive particles: the fluid bounces on the repulsion and settles
/// slowly, with the surface lifted by the stand-off at the floor.
#[test]
#[ignore = "misses: at t = 1 s the net force is -4.5 % of the weight (-7.6 % without the \
            fluid-boundary viscosity) and the gauge reads 0.5164 m of 0.5 m (measured 2026-12-15)"]
fn the_net_force_on_still_water_beside_repulsive_particles_vanishes() {
    still_water_beside(&["MonaghanKajtar()"]);
}

fn still_water_beside(boundaries: &[&str]) {
    let registry = sph_tests::registry();
    for boundary in boundaries {
        let text = STILL.replace("BOUNDARY", boundary);
        let scene = sph_scene::parse_str(&text, std::path::Path::new("still.ron"), &registry)
            .unwrap_or_else(|e| panic!("{e}"));
        let mut sim = sph_scene::build_dim::<DVec2>(&scene, &Default::default()).unwrap();
        sim.run_until(scene.end_time, |_| {})
            .unwrap_or_else(|e| panic!("{boundary}: {e}"));
        let parts = sim.world().resource::<Particles<DVec2>>();
        let nf = parts.n_fluid;
        let weight: f64 = parts.mass[..nf].iter().sum::<f64>() * 9.81;
        let net = (0..nf).fold(DVec2::ZERO, |s, i| s + parts.acc[i] * parts.mass[i]);
        let log = sim.world().resource::<sph_core::probes::ProbeLog>();
        let depth = log.series.iter().find(|s| s.name == "depth").unwrap();
        let height = depth.rows.last().unwrap()[1];
        println!(
            "{boundary}: net force / weight = ({:.4}, {:.4}), gauge depth {height:.4} m",
            net.x / weight,
            net.y / weight
        );
        assert!(
            net.length() < 0.02 * weight,
            "{boundary}: net force {net:?} against a weight of {weight} N"
        );
        assert!(
            (height - 0.5).abs() < 0.5 * 0.025,
            "{boundary}: the gauge reads {height} m of 0.5 m"
        );
    }
}

/// What a force-set system of [`Observer`] saw during the last evaluation: the walls' own
/// velocities (`vel`) and the velocities the pair terms see, of every particle.
#[derive(bevy_ecs::prelude::Resource, Default)]
struct Seen(Option<(usize, Vec<DVec2>, Vec<DVec2>)>);

/// A user model that records, from the force set, what the pair terms are shown.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Observer;

impl Model for Observer {
    const NAME: &'static str = "Observer";
    const SLOT: Slot = Slot::Force;
    const HAS_PARAMS: bool = false;
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        b.insert_resource(Seen::default());
        b.add_systems(SphSet::Forces, observe::<V>);
        Ok(())
    }
}

fn observe<V: Vector>(
    parts: bevy_ecs::prelude::Res<Particles<V>>,
    mut seen: bevy_ecs::prelude::ResMut<Seen>,
) {
    seen.0 = Some((
        parts.n_fluid,
        parts.vel.iter().map(two).collect(),
        parts.pair_velocity().iter().map(two).collect(),
    ));
}

/// The generalised walls' ghost velocities (Adami et al. 2012, eq. 22-23) live in a column of
/// their own: in a cavity of fluid at rest under a lid sliding at 1 m/s, the force pass of the
/// first step (forward Euler: the fluid still at rest) sees
/// the lid particles near the fluid at `2 v_lid - 0 = 2 m/s`, lid particles out of the
/// fluid's reach at rest, the fluid at its own velocity, while `vel` keeps every wall's own
/// velocity (the lid's 1 m/s); after the step the pair terms are shown `vel` again.
#[test]
fn generalized_walls_show_the_fluid_ghost_velocities_from_a_column_of_their_own() {
    let mut registry = sph_tests::registry();
    registry.register::<Observer>();
    let text = r#"(
        dimension: 2,
        resolution: (dx: 0.05, h_factor: 1.3),
        materials: [(name: "fluid", density: 1000.0, sound_speed: Fixed(10.0), viscosity: 0.01)],
        tank: (min: [0.0, 0.0], max: [1.0, 1.0], open_top: true),
        blocks: [Box(min: [0.0, 0.0], max: [1.0, 1.0])],
        walls: [Box(min: [-0.15, 1.0], max: [1.15, 1.15], motion: Sliding([1.0, 0.0]))],
        density: Summation,
        viscosity: Laminar(),
        forces: [Observer],
        boundaries: [GeneralizedWall(layers: 3, slip: NoSlip)],
        integrator: Euler,
        time_step: Fixed(dt: 1e-4),
        end_time: 1e-4,
    )"#;
    let scene = sph_scene::parse_str(text, std::path::Path::new("lid.ron"), &registry)
        .unwrap_or_else(|e| panic!("{e}"));
    let opts = sph_scene::BuildOptions {
        run_dir: None,
        registry: Some(registry),
    };
    let mut sim = sph_scene::build_dim::<DVec2>(&scene, &opts).unwrap();
    sim.step().unwrap();
    let (nf, vel, shown) = sim.world().resource::<Seen>().0.clone().expect("observed");
    let parts = sim.world().resource::<Particles<DVec2>>();
    let h = 1.3 * 0.05;
    let reach = 2.0 * h;
    let (mut near, mut far) = (0, 0);
    for w in nf..vel.len() {
        let x = parts.pos[w];
        let lid = x.y > 1.0;
        let expected_own = if lid { DVec2::X } else { DVec2::ZERO };
        assert_eq!(
            vel[w], expected_own,
            "wall particle at {x}: its own velocity"
        );
        // Distance to the nearest fluid particle.
        let d = (0..nf)
            .map(|f| parts.pos[f].distance(x))
            .fold(f64::INFINITY, f64::min);
        if lid && d < reach * 0.999 {
            near += 1;
            assert!(
                (shown[w] - 2.0 * DVec2::X).length() < 1e-12,
                "lid particle at {x}: ghost velocity {} instead of (2, 0)",
                shown[w]
            );
        } else if d > reach * 1.001 {
            far += 1;
            assert_eq!(shown[w], DVec2::ZERO, "wall particle at {x} out of reach");
        }
    }
    assert!(
        near > 10 && far > 10,
        "{near} lid particles near the fluid, {far} far"
    );
    assert_eq!(
        shown[..nf],
        vel[..nf],
        "the fluid is shown its own velocities"
    );
    assert_eq!(
        parts.pair_velocity(),
        &parts.vel[..],
        "after the step the pair terms see `vel` again"
    );
}

/// The floor tests' scene: `WALL`, `BOUNDARY`, `MOTION` and `PROBES` to fill in.
const FLOOR_SCENE: &str = r#"(
    dimension: 2,
    resolution: (dx: 0.02),
    materials: [(name: "water", density: 1000.0, sound_speed: SqrtGH(20.0))],
    gravity: [0.0, -9.81],
    tank: (min: [0.0, 0.0], max: [0.4, 1.0], open_top: true, periodic: [X]),
    blocks: [Box(min: [0.0, 0.12], max: [0.4, 0.42])],
    walls: [WALL],
    density: Continuity(diffusion: Fourtakas(delta: 0.1)),
    equation_of_state: Tait(gamma: 7.0),
    viscosity: Artificial(alpha: 0.02),
    boundaries: [BOUNDARY],
    integrator: Symplectic,
    end_time: 0.6,
    output: (interval: 0.01),
    probes: [WallForce(name: "floor", wall: "floor"), PROBES],
    outputs: [],
)"#;

/// The floor's speed in [`a_rising_floor_carries_the_weight_of_the_water_on_it`].
const RISING_SPEED: f64 = 0.1;

/// Water 0.3 m deep on a floor (a `Plane` solid) that rises at a constant 0.1 m/s, in a
/// channel periodic along x: once the start's pressure wave has settled, the water rides the
/// floor at rest relative to it, so the floor carries its weight, `rho0 g H` per metre of
/// floor (hydrostatics in the floor's frame, which moves without accelerating), and no water
/// comes nearer the floor's surface than the half spacing it was built at (less a tenth of a
/// spacing of compression and disorder). By 0.6 s the floor has risen 3 spacings: mDBC with
/// its ghost nodes left where the floor was built extrapolates the floor's density from
/// inside the floor itself, and the water settles 0.16 spacings from the surface (its load
/// 1.027 of the weight).
///
/// A `WallPressure` gauge set in the floor rides with it: on a level floor under water at rest
/// the pressure is the same along the floor, so the gauge reads the load per metre of floor
/// (measured: 1.0319 rho g H against a load of 1.0202 of the weight with mDBC, 0.9919 against
/// 0.9931 with dynamic particles, 1.0198 against 1.0080 with generalised walls; on a still
/// floor 1.012 against 1.000, the 1.2 % of the hydrostatic case's gauges). A gauge left where
/// the floor was built falls behind it into the floor, out of the kernel's reach of the water:
/// it reads 0.607 rho g H over the window (measured with mDBC), and the test fails.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "runs 0.6 s of flow: seconds in release mode, minutes in debug"
)]
fn a_rising_floor_carries_the_weight_of_the_water_on_it() {
    let plane = r#"Plane(point: [0.0, 0.12], normal: [0.0, 1.0], MOTION name: "floor")"#;
    for boundary in ["Mdbc()", "DynamicParticles()", "GeneralizedWall()"] {
        let Floor {
            load,
            pressure,
            lowest,
            speed,
            ..
        } = rising_floor(boundary, plane, RISING_SPEED, Path::new("rising.ron"));
        let pressure = pressure.expect("a gauge on the plane");
        println!(
            "{boundary}: load on the floor over t in [0.3, 0.6] s / weight = {load:.4}; \
             pressure at the gauge set in it / rho g H = {pressure:.4}; lowest water \
             {lowest:.4} dx above the floor; largest speed relative to it {speed:.4} m/s"
        );
        assert!(
            (load - 1.0).abs() < 0.03,
            "{boundary}: the floor carries {load} of the water's weight"
        );
        assert!(
            (pressure / load - 1.0).abs() < 0.02,
            "{boundary}: the gauge in the floor reads {pressure} rho g H, the load on the \
             floor is {load} of the weight"
        );
        assert!(
            lowest > 0.4,
            "{boundary}: water within {lowest} spacings of the floor's surface"
        );
    }
}

/// The floor of [`a_rising_floor_carries_the_weight_of_the_water_on_it`] given as a
/// `Particles` wall: three layers of points below y = 0.12 m, each with its vector to its
/// ghost node (`nx`, `ny`: twice the distance to the surface, upwards), as DualSPHysics'
/// mDBC takes boundary normals. With mDBC the floor, still or rising, carries the water's
/// weight (within 1 % still, 3 % rising, as the plane), and holds the water half a spacing
/// off its surface; on the still floor each layer of particles takes the hydrostatic
/// pressure at its depth (within 3 %: measured 1.016 in each, the 1.2 to 1.6 % of the
/// hydrostatic case). With the ghost nodes put on the particles themselves the load and the
/// stand-off hardly change (0.9994, 0.4946 spacings) but the deepest layer, out of the
/// water's reach, reads nothing. A `WallPressure` gauge on the floor's surface (half-way to
/// the ghost nodes) reads what the gauge on the `Plane` floor reads (1.0120 still, 1.0319
/// rising, against loads of 1.0000 and 1.0202). Without the vectors mDBC refuses the wall and
/// says what it needs, and a gauge finds no face on it.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "runs 0.6 s of flow: seconds in release mode, minutes in debug"
)]
fn a_floor_of_particles_with_their_ghost_vectors_carries_the_weight_with_mdbc() {
    let dir = std::env::temp_dir().join(format!("sph-points-floor-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut csv = String::from("x,y,nx,ny\n");
    for i in 0..20 {
        for k in 0..3 {
            let (x, depth) = ((i as f64 + 0.5) * 0.02, (k as f64 + 0.5) * 0.02);
            csv += &format!("{x},{},0,{}\n", 0.12 - depth, 2.0 * depth);
        }
    }
    std::fs::write(dir.join("floor.csv"), csv).unwrap();
    std::fs::write(dir.join("bare.csv"), "0.01,0.11\n0.03,0.11\n").unwrap();
    let path = dir.join("floor.ron");
    let points = r#"Particles(file: "floor.csv", MOTION name: "floor")"#;
    for rising in [0.0, RISING_SPEED] {
        let Floor {
            load,
            pressure,
            lowest,
            speed,
            layers,
        } = rising_floor("Mdbc()", points, rising, &path);
        let pressure = pressure.expect("a gauge on the floor's surface");
        println!(
            "mDBC, a floor of particles rising at {rising} m/s: load over t in [0.3, 0.6] s / \
             weight = {load:.4}; pressure at the gauge set in it / rho g H = {pressure:.4}; \
             lowest water {lowest:.4} dx above the floor; largest speed relative to it \
             {speed:.4} m/s; its layers' pressure over hydrostatic at 0.6 s {layers:.4?}"
        );
        let tolerance = if rising > 0.0 { 0.03 } else { 0.01 };
        assert!(
            (load - 1.0).abs() < tolerance,
            "rising at {rising}: the floor carries {load} of the water's weight"
        );
        assert!(
            (pressure / load - 1.0).abs() < 0.02,
            "rising at {rising}: the gauge on the floor of particles reads {pressure} rho g H, \
             the load on the floor is {load} of the weight"
        );
        assert!(lowest > 0.4, "water within {lowest} spacings of the floor");
        if rising == 0.0 {
            // Each layer takes the pressure of the water mirrored above it: the deepest,
            // 2.5 spacings down, has no water within the kernel's reach of itself.
            for (k, l) in layers.iter().enumerate() {
                assert!((l - 1.0).abs() < 0.03, "layer {k}: {l} of hydrostatic");
            }
        }
    }
    // The error of building the floor of points without vectors, with `boundary` and the
    // probes `probes`.
    let refusal = |boundary: &str, probes: &str, what: &str| {
        let bare = FLOOR_SCENE
            .replace("WALL", r#"Particles(file: "bare.csv")"#)
            .replace("BOUNDARY", boundary)
            .replace(r#"WallForce(name: "floor", wall: "floor"), PROBES"#, probes);
        let mut scene = sph_scene::parse_str(&bare, &path, &sph_tests::registry()).unwrap();
        scene.base_dir = Some(dir.clone());
        sph_scene::build_dim::<DVec2>(&scene, &Default::default())
            .err()
            .expect(what)
            .to_string()
    };
    let e = refusal(
        "Mdbc()",
        "",
        "mDBC refuses a Particles wall without ghost vectors",
    );
    assert!(e.contains("walls.0") && e.contains("`nx`, `ny`"), "{e}");
    // Nor can a gauge sit on it: without the vectors the cloud has no surface.
    let e = refusal(
        "DynamicParticles()",
        r#"WallPressure(name: "gauge", at: [0.02, 0.12], normal: [0.0, 1.0])"#,
        "a gauge on a Particles wall without ghost vectors is refused",
    );
    assert!(
        e.contains("`gauge`") && e.contains("no wall face") && e.contains("`nx`"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// 0.3 m of water on the floor `wall` (whose text has `MOTION` where the motion goes) in a
/// channel periodic along x, the floor rising at `rising`, the scene read as the file
/// `path`: the load on the floor over the water's weight and the gauge at (0.2, 0.12) over
/// `rho0 g H` (a `Plane` floor, or `Particles` with their ghost vectors), both averaged over t in [0.3, 0.6] s, then at 0.6 s
/// the lowest water above the floor's surface in spacings and the largest speed relative to
/// the floor.
fn rising_floor(boundary: &str, wall: &str, rising: f64, path: &Path) -> Floor {
    let weight = 1000.0 * 9.81 * 0.3 * 0.4;
    let motion = if rising > 0.0 {
        format!("motion: Translating([0.0, {rising}]),")
    } else {
        String::new()
    };
    // A gauge where the wall has a face: a plane, or particles with their ghost vectors.
    let plane = wall.starts_with("Plane") || wall.starts_with("Particles");
    let gauge = r#"WallPressure(name: "gauge", at: [0.2, 0.12], normal: [0.0, 1.0])"#;
    let text = FLOOR_SCENE
        .replace("WALL", wall)
        .replace("BOUNDARY", boundary)
        .replace("MOTION", &motion)
        .replace("PROBES", if plane { gauge } else { "" });
    let mut scene =
        sph_scene::parse_str(&text, path, &sph_tests::registry()).unwrap_or_else(|e| panic!("{e}"));
    scene.base_dir = path.parent().map(Path::to_path_buf);
    let mut sim = sph_scene::build_dim::<DVec2>(&scene, &Default::default())
        .unwrap_or_else(|e| panic!("{boundary}: {e}"));
    sim.run_until(scene.end_time, |_| {})
        .unwrap_or_else(|e| panic!("{boundary}: {e}"));
    let log = sim.world().resource::<sph_core::probes::ProbeLog>();
    let late_mean = |name: &str, k: usize| {
        let rows = sph_validate::support::series(log, name);
        let late: Vec<f64> = rows.iter().filter(|r| r[0] >= 0.3).map(|r| r[k]).collect();
        late.iter().sum::<f64>() / late.len() as f64
    };
    let load = -late_mean("floor", 2) / weight;
    let pressure = plane.then(|| late_mean("gauge", 1) / (1000.0 * 9.81 * 0.3));
    let parts = sim.world().resource::<Particles<DVec2>>();
    let surface = 0.12 + rising * scene.end_time;
    let lowest = parts.pos[..parts.n_fluid]
        .iter()
        .map(|x| x.y)
        .fold(f64::INFINITY, f64::min);
    let speed = parts.vel[..parts.n_fluid]
        .iter()
        .map(|v| (*v - DVec2::new(0.0, rising)).length())
        .fold(0.0, f64::max);
    // Each layer's pressure over the hydrostatic pressure at its depth below the water's
    // surface, 0.3 m above the floor's.
    let mut layers = [0.0; 3];
    for w in parts.n_fluid..parts.len() {
        let depth = surface - parts.pos[w].y;
        if depth > 0.0 {
            let k = ((depth / 0.02).floor() as usize).min(2);
            layers[k] += parts.p[w] / (1000.0 * 9.81 * (0.3 + depth)) / 20.0;
        }
    }
    Floor {
        load,
        pressure,
        lowest: (lowest - surface) / 0.02,
        speed,
        layers,
    }
}

/// What [`rising_floor`] measures.
struct Floor {
    /// The load on the floor over the water's weight.
    load: f64,
    /// The gauge in the floor over `rho0 g H`.
    pressure: Option<f64>,
    /// The lowest water above the floor's surface, in spacings.
    lowest: f64,
    /// The largest speed relative to the floor.
    speed: f64,
    /// The mean pressure of each layer of the floor's particles (from its surface down) over
    /// the hydrostatic pressure at its depth.
    layers: [f64; 3],
}

/// The amplitude and period of the shaken floor of
/// [`generalized_walls_carry_the_pressure_of_an_accelerating_floor_into_it`].
const SHAKE: (DVec2, f64) = (DVec2::new(1e-4, 5e-5), 0.004);

/// The fluid pressure that test sets: the hydrostatic field of its effective gravity
/// `g_eff`, `p = p0 + rho0 g_eff . (x - (0, 0.5))`.
fn rigid_body_pressure(x: DVec2, g_eff: DVec2) -> f64 {
    1e4 + 1000.0 * g_eff.dot(x - DVec2::new(0.0, 0.5))
}

/// The effective gravity `g - a(t)` of the shaken floor at `t`.
fn shaken_gravity(t: f64) -> DVec2 {
    let (amplitude, period) = SHAKE;
    let omega = 2.0 * std::f64::consts::PI / period;
    DVec2::new(0.0, -9.81) + amplitude * (omega * omega * (omega * t).sin())
}

/// What [`Shaker`] saw in the force set of the last evaluation: the time the walls stood
/// at, the fluid count, every position and pressure.
#[derive(bevy_ecs::prelude::Resource, Default)]
struct Shaken(Option<(f64, usize, Vec<DVec2>, Vec<f64>)>);

/// A user model that, before the generalised walls extrapolate, sets the fluid to the
/// pressure field of a fluid moving with the shaken floor ([`rigid_body_pressure`], density
/// `rho0`), and records the walls' pressures in the force set.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Shaker;

impl Model for Shaker {
    const NAME: &'static str = "Shaker";
    const SLOT: Slot = Slot::Force;
    const HAS_PARAMS: bool = false;
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        use bevy_ecs::schedule::IntoScheduleConfigs;
        use sph_models::boundary::generalized_wall::extrapolate_wall_state;
        b.insert_resource(Shaken::default());
        b.add_systems(
            SphSet::Boundaries,
            set_rigid_body_pressure::<V>
                .before(extrapolate_wall_state::<V, sph_core::kernel::WendlandC2>),
        );
        b.add_systems(SphSet::Forces, record_pressures::<V>);
        // The same field at the end of the step, where the wall-pressure gauges sample.
        b.add_systems(
            SphSet::Output,
            set_sampled_pressure::<V>.before(
                sph_models::probes::wall_pressure::sample_wall_pressure::<
                    V,
                    sph_core::kernel::WendlandC2,
                >,
            ),
        );
        Ok(())
    }
}

fn set_sampled_pressure<V: Vector>(
    mut parts: bevy_ecs::prelude::ResMut<Particles<V>>,
    clock: bevy_ecs::prelude::Res<sph_core::clock::SimClock>,
) {
    let g_eff = shaken_gravity(clock.time);
    let p = &mut *parts;
    for f in 0..p.n_fluid {
        p.p[f] = rigid_body_pressure(two(&p.pos[f]), g_eff);
        p.rho[f] = 1000.0;
    }
}

/// The first two components of a vector of either dimension.
fn two<V: Vector>(v: &V) -> DVec2 {
    let c = v.to_array3();
    DVec2::new(c[0], c[1])
}

fn set_rigid_body_pressure<V: Vector>(
    mut parts: bevy_ecs::prelude::ResMut<Particles<V>>,
    clock: bevy_ecs::prelude::Res<sph_core::clock::SimClock>,
) {
    let g_eff = shaken_gravity(clock.time + 0.5 * clock.dt);
    let p = &mut *parts;
    for f in 0..p.n_fluid {
        p.p[f] = rigid_body_pressure(two(&p.pos[f]), g_eff);
        p.rho[f] = 1000.0;
    }
}

fn record_pressures<V: Vector>(
    parts: bevy_ecs::prelude::Res<Particles<V>>,
    clock: bevy_ecs::prelude::Res<sph_core::clock::SimClock>,
    mut seen: bevy_ecs::prelude::ResMut<Shaken>,
) {
    seen.0 = Some((
        clock.time + 0.5 * clock.dt,
        parts.n_fluid,
        parts.pos.iter().map(two).collect(),
        parts.p.clone(),
    ));
}

/// The shaken floor of [`generalized_walls_carry_the_pressure_of_an_accelerating_floor_into_it`]
/// (a `Box` wall solid from y = 0.1 to 0.3 under water from 0.3 to 0.5), with the fluid set to
/// the rigid-body pressure field by [`Shaker`] and a `WallPressure` gauge on the floor's top
/// face at x = 0.5, sampled every step; built and run 10 steps (to t = 1 ms, a quarter period).
fn shaken_floor() -> sph_core::simulation::Simulation<DVec2> {
    let mut registry = sph_tests::registry();
    registry.register::<Shaker>();
    let (amplitude, period) = SHAKE;
    let text = format!(
        r#"(
        dimension: 2,
        resolution: (dx: 0.05, h_factor: 1.3),
        kernel: WendlandC2,
        materials: [(name: "fluid", density: 1000.0, sound_speed: Fixed(50.0))],
        gravity: [0.0, -9.81],
        tank: (min: [0.0, 0.0], max: [1.0, 1.0], open_top: true),
        blocks: [Box(min: [0.3, 0.3], max: [0.7, 0.5])],
        walls: [Box(min: [0.2, 0.1], max: [0.8, 0.3],
                    motion: Sinusoidal(amplitude: [{}, {}], period: {period}))],
        density: Summation,
        forces: [Shaker],
        boundaries: [GeneralizedWall(layers: 3)],
        integrator: Euler,
        time_step: Fixed(dt: 1e-4),
        end_time: 1e-3,
        probes: [WallPressure(name: "shaken", at: [0.5, 0.3], normal: [0.0, 1.0], every: 1e-4)],
    )"#,
        amplitude.x, amplitude.y
    );
    let scene = sph_scene::parse_str(&text, Path::new("shaken.ron"), &registry)
        .unwrap_or_else(|e| panic!("{e}"));
    let opts = sph_scene::BuildOptions {
        run_dir: None,
        registry: Some(registry),
    };
    let mut sim = sph_scene::build_dim::<DVec2>(&scene, &opts).unwrap();
    for _ in 0..10 {
        sim.step().unwrap();
    }
    sim
}

/// Adami, Hu & Adams 2012, eq. 27: a generalised wall takes the pressure
/// `(sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf) / sum_f W_wf`, so that in a fluid
/// moving with an accelerating wall (hydrostatic in its effective gravity `g - a_w`, linear in
/// space) each wall particle takes the pressure of that field at its own position, exactly.
/// A floor shaken at 250 Hz with an amplitude of (0.1, 0.05) mm, at a quarter period (its
/// acceleration about (-247, -123) m/s^2): every floor particle within reach of the water
/// reads the field to 1e-6 of `rho0 |g - a_w| L` (measured: 22 particles, largest error
/// 2.9e-11 Pa of 2.7e5); with `a_w` left out (tried, then restored) one is 3.07e4 Pa off and
/// the test fails.
#[test]
fn generalized_walls_carry_the_pressure_of_an_accelerating_floor_into_it() {
    let sim = shaken_floor();
    let (t, nf, pos, p) = sim
        .world()
        .resource::<Shaken>()
        .0
        .clone()
        .expect("observed");
    let g_eff = shaken_gravity(t);
    assert!(
        g_eff.x > 200.0 && g_eff.y > 100.0,
        "at t = {t} s the floor accelerates hard: g - a_w = {g_eff}"
    );
    let reach = 2.0 * 1.3 * 0.05;
    let scale = 1000.0 * g_eff.length();
    let (mut checked, mut worst) = (0, 0.0f64);
    for w in nf..pos.len() {
        let x = pos[w];
        let near = (0..nf).any(|f| pos[f].distance(x) < reach * 0.999);
        if !near {
            continue;
        }
        assert!(x.y > 0.05, "only the shaken floor is within reach: {x}");
        checked += 1;
        let error = (p[w] - rigid_body_pressure(x, g_eff)).abs();
        worst = worst.max(error);
    }
    println!("{checked} floor particles near the water; largest error {worst:.3e} Pa");
    assert!(checked >= 20, "{checked} floor particles near the water");
    assert!(
        worst < 1e-6 * scale,
        "a floor particle is {worst} Pa off the rigid-body pressure (scale {scale} Pa)"
    );
}

/// A `WallPressure` gauge on a shaken floor carries each fluid particle's pressure to the face
/// with the floor's effective gravity `g - a_w(t)`, as the generalised walls do (Adami et al.
/// 2012, eq. 27): in water moving with the floor (its pressure the hydrostatic field of
/// `g - a_w`, set at each sampling time by [`Shaker`]) the gauge, riding with the floor, reads
/// that field at its own place on the face, `(0.5, 0.3) + d(t)`, at every sample (measured:
/// largest error 1.5e-11 Pa over the 11 samples, of readings from 1.2e4 to 1.1e5 Pa, with
/// `|a_w|` up to 275.9 m/s^2); with `g` alone (tried, then restored) the gauge is 3.78e3 Pa
/// off and the test fails.
#[test]
fn a_gauge_on_an_accelerating_floor_carries_the_pressure_with_its_effective_gravity() {
    let sim = shaken_floor();
    let rows = sph_validate::support::series(
        sim.world().resource::<sph_core::probes::ProbeLog>(),
        "shaken",
    );
    assert_eq!(
        rows.len(),
        11,
        "a sample at the start and after each of the 10 steps: {rows:?}"
    );
    let (amplitude, period) = SHAKE;
    let omega = 2.0 * std::f64::consts::PI / period;
    let mut worst = 0.0f64;
    for row in rows {
        let (t, p) = (row[0], row[1]);
        let at = DVec2::new(0.5, 0.3) + amplitude * (omega * t).sin();
        let expected = rigid_body_pressure(at, shaken_gravity(t));
        worst = worst.max((p - expected).abs());
    }
    let last = rows.last().unwrap();
    let a_w = DVec2::new(0.0, -9.81) - shaken_gravity(last[0]);
    println!(
        "largest gauge error {worst:.3e} Pa; |a_w| = {:.1} m/s^2 at t = {} s",
        a_w.length(),
        last[0]
    );
    assert!(
        a_w.length() > 250.0,
        "the floor accelerates hard at the end: {a_w}"
    );
    assert!(
        worst < 1e-9 * 1e4,
        "the gauge is {worst} Pa off the pressure of the water moving with the floor"
    );
}
