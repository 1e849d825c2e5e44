//! Fluid particle-steps per second of the framework's dam-break step (velocity Verlet, one
//! force evaluation per step, as DualSPHysics' Verlet case): at 20,000 and about 100,000
//! particles with 1 and 2 threads against the peers of `shared/PEERS.md`, and the time per
//! step at 25,000, 100,000 and 400,000 particles (linear in N).
//!
//! `cargo run --release -p sph-bench --bin throughput` (about a minute on two cores).
//!
//! On a shared machine the speed of one core drifts by tens of per cent within a minute. So
//! the simulations compared with each other are built once and stepped in turn, a short
//! block of steps each, in rounds whose order alternates; each figure is the median over the
//! rounds, and a ratio (thread scaling, time for 4x the particles) is the median of the
//! ratios within a round, printed with the lowest and highest of them.

use glam::DVec2;
use sph_bench::dam_break;
use sph_core::simulation::Simulation;
use std::time::Instant;

/// DualSPHysics 5.4 CPU, 2 OpenMP threads, on this machine kind (shared/PEERS.md).
const DUALSPHYSICS: f64 = 5.1e5;
/// The bare plain-Rust f32 loop of shared/PEERS.md, 2 threads.
const BARE_LOOP: f64 = 1.1e7;
/// Rounds of each comparison.
const ROUNDS: usize = 7;

/// A simulation and the thread pool it steps on.
struct Run {
    sim: Simulation<DVec2>,
    pool: rayon::ThreadPool,
    /// Seconds per step of each round.
    seconds: Vec<f64>,
}

impl Run {
    /// The dam break at spacing `dx` on `threads` threads, after `warm` steps.
    fn new(dx: f64, threads: usize, warm: u64) -> Self {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        let mut sim = pool.install(|| dam_break(dx, &[]));
        pool.install(|| (0..warm).for_each(|_| sim.step().expect("stable")));
        Run {
            sim,
            pool,
            seconds: Vec::new(),
        }
    }

    /// Times `steps` steps and records the seconds per step.
    fn time(&mut self, steps: u64) {
        let sim = &mut self.sim;
        let start = Instant::now();
        self.pool
            .install(|| (0..steps).for_each(|_| sim.step().expect("stable")));
        self.seconds
            .push(start.elapsed().as_secs_f64() / steps as f64);
    }

    fn fluid(&self) -> usize {
        self.sim
            .world()
            .resource::<sph_core::particles::Particles<DVec2>>()
            .n_fluid
    }
}

/// Times `steps[i]` steps of `runs[i]` in each of [`ROUNDS`] rounds, in turn, forwards in
/// even rounds and backwards in odd ones.
fn rounds(runs: &mut [Run], steps: &[u64]) {
    for round in 0..ROUNDS {
        let mut order: Vec<usize> = (0..runs.len()).collect();
        if round % 2 == 1 {
            order.reverse();
        }
        for i in order {
            runs[i].time(steps[i]);
        }
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// Median, lowest and highest of the per-round ratios `a / b`.
fn ratio(a: &Run, b: &Run) -> String {
    let r: Vec<f64> = a
        .seconds
        .iter()
        .zip(&b.seconds)
        .map(|(a, b)| a / b)
        .collect();
    let (lo, hi) = r
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), x| (lo.min(*x), hi.max(*x)));
    format!("{:.2}x ({lo:.2} to {hi:.2})", median(r))
}

fn main() {
    println!("# Throughput of the 2D dam break, velocity Verlet (fluid particle-steps/s)\n");
    println!(
        "Medians of {ROUNDS} rounds; ratios: median of the rounds' ratios (lowest to highest).\n"
    );
    println!(
        "| fluid particles | threads | s per step | particle-steps/s | x DualSPHysics | x bare loop |"
    );
    println!("|---|---|---|---|---|---|");
    for (dx, steps) in [(0.01, 100), (0.0045, 20)] {
        let mut runs = [Run::new(dx, 1, 20), Run::new(dx, 2, 20)];
        rounds(&mut runs, &[steps, steps]);
        for (threads, run) in [1, 2].into_iter().zip(&runs) {
            let (n, s) = (run.fluid(), median(run.seconds.clone()));
            let pps = n as f64 / s;
            println!(
                "| {n} | {threads} | {s:.3e} | {pps:.3e} | {:.1} | {:.2} |",
                pps / DUALSPHYSICS,
                pps / BARE_LOOP
            );
        }
        println!(
            "| | scaling 1 -> 2 threads | {} | | | |",
            ratio(&runs[0], &runs[1])
        );
    }
    println!("\n# Time per step against N (2 threads)\n");
    println!("| fluid particles | s per step | ratio to the previous (4x particles) |");
    println!("|---|---|---|");
    let mut runs: Vec<Run> = [0.008944, 0.004472, 0.002236]
        .into_iter()
        .map(|dx| Run::new(dx, 2, 5))
        .collect();
    rounds(&mut runs, &[48, 12, 3]);
    for (i, run) in runs.iter().enumerate() {
        let r = if i == 0 {
            String::new()
        } else {
            ratio(run, &runs[i - 1])
        };
        let (n, s) = (run.fluid(), median(run.seconds.clone()));
        println!("| {n} | {s:.3e} | {r} |");
    }
}
