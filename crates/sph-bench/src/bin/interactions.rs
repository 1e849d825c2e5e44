//! Time per particle-neighbour interaction, 2D against 3D: the shipped 2D dam break and the 3D
//! dam break onto a box (`scenes/dam_break_3d_obstacle.ron`), each with velocity Verlet (one
//! force evaluation per step), no probes and no outputs, at about 20,000 to 25,000 fluid
//! particles, stepped in turn on 2 threads.
//!
//! `cargo run --release -p sph-bench --bin interactions` (about a minute on two cores).
//!
//! An interaction is a pair of particles within the kernel support of which at least one is
//! fluid (the pairs the pair pass visits; pairs of two walls are skipped), counted once per
//! pair from the neighbour grid after each round. The 3D case has about 7 times the
//! neighbours of the 2D one per particle, so its particle-steps per second are lower; the
//! figure that must agree is the time of a whole step over its interactions. Each figure is
//! the median of the rounds; the ratio is the median of the rounds' ratios.

use sph_bench::median;
use sph_core::neighbours::NeighbourGrid;
use sph_core::particles::Particles;
use sph_core::simulation::Simulation;
use sph_core::vector::Vector;
use sph_scene::AnySimulation;
use std::path::PathBuf;
use std::time::Instant;

/// Rounds of the comparison.
const ROUNDS: usize = 7;

fn scene(name: &str, dx: f64) -> AnySimulation {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes")
        .join(name);
    let overrides: Vec<String> = vec![
        format!("resolution.dx={dx}"),
        "integrator=Leapfrog".into(),
        "probes=[]".into(),
        "outputs=[]".into(),
    ];
    let mut registry = sph_models::registry();
    sph_io::register(&mut registry);
    let scene = sph_scene::load(&path, &registry, &overrides).expect("a shipped scene loads");
    sph_scene::build(&scene, &sph_scene::BuildOptions::default()).expect("it builds")
}

/// Pairs within the support with at least one fluid particle, each counted once.
fn interactions<V: Vector>(sim: &Simulation<V>) -> u64 {
    let w = sim.world();
    let (p, grid) = (
        w.resource::<Particles<V>>(),
        w.resource::<NeighbourGrid<V>>(),
    );
    let mut pairs = 0;
    for a in 0..p.len() {
        grid.for_each_neighbour(&p.pos, a, |b, _, _| {
            if b > a && (a < p.n_fluid || b < p.n_fluid) {
                pairs += 1;
            }
        });
    }
    pairs
}

/// A case: its simulation, and per round the seconds per step and the interactions.
struct Case {
    name: &'static str,
    sim: AnySimulation,
    seconds: Vec<f64>,
    pairs: Vec<u64>,
    steps: u64,
}

impl Case {
    fn new(name: &'static str, file: &str, dx: f64, steps: u64) -> Self {
        let mut sim = scene(file, dx);
        sph_scene::with_sim!(&mut sim, s => (0..10).for_each(|_| s.step().expect("stable")));
        Case {
            name,
            sim,
            seconds: vec![],
            pairs: vec![],
            steps,
        }
    }

    fn round(&mut self) {
        let steps = self.steps;
        let start = Instant::now();
        sph_scene::with_sim!(&mut self.sim, s => (0..steps).for_each(|_| s.step().expect("stable")));
        self.seconds
            .push(start.elapsed().as_secs_f64() / steps as f64);
        let pairs = sph_scene::with_sim!(&self.sim, s => interactions(s));
        self.pairs.push(pairs);
    }

    fn fluid(&self) -> usize {
        fn n_fluid<V: Vector>(s: &Simulation<V>) -> usize {
            s.world().resource::<Particles<V>>().n_fluid
        }
        sph_scene::with_sim!(&self.sim, s => n_fluid(s))
    }

    /// Seconds per interaction in round `r`.
    fn per_pair(&self, r: usize) -> f64 {
        self.seconds[r] / self.pairs[r] as f64
    }
}

fn main() {
    rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build_global()
        .expect("the global pool");
    let mut cases = [
        Case::new("2D dam break", "dam_break_2d.ron", 0.01, 60),
        Case::new(
            "3D dam break onto a box",
            "dam_break_3d_obstacle.ron",
            0.03,
            10,
        ),
    ];
    for r in 0..ROUNDS {
        if r % 2 == 0 {
            cases.iter_mut().for_each(Case::round);
        } else {
            cases.iter_mut().rev().for_each(Case::round);
        }
    }
    println!("# Time per interaction, 2D against 3D (2 threads, velocity Verlet)\n");
    println!("Medians of {ROUNDS} rounds, stepped in turn.\n");
    println!(
        "| case | fluid particles | s per step | interactions per step | interactions per fluid particle | ns per interaction |"
    );
    println!("|---|---|---|---|---|---|");
    for c in &cases {
        let pairs = median(c.pairs.iter().map(|&p| p as f64).collect());
        println!(
            "| {} | {} | {:.3e} | {pairs:.0} | {:.1} | {:.2} |",
            c.name,
            c.fluid(),
            median(c.seconds.clone()),
            pairs / c.fluid() as f64,
            1e9 * median((0..ROUNDS).map(|r| c.per_pair(r)).collect()),
        );
    }
    let ratios: Vec<f64> = (0..ROUNDS)
        .map(|r| cases[0].per_pair(r) / cases[1].per_pair(r))
        .collect();
    let (lo, hi) = ratios
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), x| (lo.min(*x), hi.max(*x)));
    println!(
        "\n3D interactions per second over 2D: {:.2}x ({lo:.2} to {hi:.2}); the floor of issue 26 is 0.80x",
        median(ratios)
    );
}
