//! Fluid particle-steps per second of the framework's dam-break step (velocity Verlet, one
//! force evaluation per step, as DualSPHysics' Verlet case): at 20,000 and about 100,000
//! particles with 1 and 2 threads against the peers of `shared/PEERS.md` and against the
//! bare f32 loop of [`sph_bench::bare`] run here, and the time per step at 25,000, 100,000
//! and 400,000 particles (linear in N).
//!
//! `cargo run --release -p sph-bench --bin throughput` (about a minute on two cores).
//!
//! On a shared machine the speed of one core drifts by tens of per cent within a minute. So
//! the simulations compared with each other are built once and stepped in turn, a short
//! block of steps each, in rounds whose order alternates; each figure is the median over the
//! rounds, and a ratio (thread scaling, time for 4x the particles) is the median of the
//! ratios within a round, printed with the lowest and highest of them.

use glam::DVec2;
use sph_bench::bare::Bare;
use sph_bench::{dam_break, median, reference_from};
use sph_core::simulation::Simulation;
use std::time::Instant;

/// DualSPHysics 5.4 CPU, 2 OpenMP threads, on a quiet machine of this kind
/// (shared/PEERS.md, 2026-12-21: 1.79e6 and 1.73e6; the 5.1e5 of a loaded machine is
/// withdrawn).
const DUALSPHYSICS: f64 = 1.75e6;
/// The bare plain-Rust f32 loop of shared/PEERS.md built for the CPU
/// (`shared/yardstick/run.sh`), 2 threads: 1.38e7 and 1.32e7.
const BARE_LOOP: f64 = 1.35e7;
/// Rounds of each comparison.
const ROUNDS: usize = 7;

/// The framework's simulation, or the bare f32 loop started from its initial state.
enum Solver {
    Framework(Box<Simulation<DVec2>>),
    Bare(Box<Bare>),
}

impl Solver {
    fn step(&mut self) {
        match self {
            Solver::Framework(sim) => sim.step().expect("stable"),
            // With the pool's other workers polling for work, as `Simulation::step` runs.
            Solver::Bare(bare) => {
                sph_core::workers::with_workers_awake(|| bare.step());
            }
        }
    }

    fn fluid(&self) -> usize {
        match self {
            Solver::Framework(sim) => {
                let p = sim
                    .world()
                    .resource::<sph_core::particles::Particles<DVec2>>();
                p.n_fluid
            }
            Solver::Bare(bare) => bare.n_fluid(),
        }
    }
}

/// A solver and the thread pool it steps on.
struct Run {
    solver: Solver,
    pool: rayon::ThreadPool,
    /// Seconds per step of each round.
    seconds: Vec<f64>,
}

impl Run {
    /// The dam break at spacing `dx` on `threads` threads (the bare loop's when `bare`),
    /// after `warm` steps.
    fn new(dx: f64, threads: usize, warm: u64, bare: bool) -> Self {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        let mut solver = pool.install(|| {
            let mut sim = dam_break(dx, &[]);
            if bare {
                Solver::Bare(Box::new(Bare::from_reference(&reference_from(&mut sim))))
            } else {
                Solver::Framework(Box::new(sim))
            }
        });
        pool.install(|| (0..warm).for_each(|_| solver.step()));
        Run {
            solver,
            pool,
            seconds: Vec::new(),
        }
    }

    /// Times `steps` steps and records the seconds per step.
    fn time(&mut self, steps: u64) {
        let solver = &mut self.solver;
        let start = Instant::now();
        self.pool.install(|| (0..steps).for_each(|_| solver.step()));
        self.seconds
            .push(start.elapsed().as_secs_f64() / steps as f64);
    }

    fn fluid(&self) -> usize {
        self.solver.fluid()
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
        "x PEERS: against the figures of shared/PEERS.md (another sitting, maybe another \
         machine); x bare here: against the bare f32 loop in these rounds.\n"
    );
    println!(
        "| solver | fluid particles | threads | s per step | particle-steps/s | x DualSPHysics (PEERS) | x bare loop (PEERS) | x bare loop here |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (dx, steps) in [(0.01, 100), (0.0045, 20)] {
        let mut runs = [
            Run::new(dx, 1, 20, false),
            Run::new(dx, 2, 20, false),
            Run::new(dx, 1, 20, true),
            Run::new(dx, 2, 20, true),
        ];
        rounds(&mut runs, &[steps; 4]);
        for (k, run) in runs.iter().enumerate() {
            let (n, s) = (run.fluid(), median(run.seconds.clone()));
            let pps = n as f64 / s;
            let (name, threads) = (["framework", "bare f32 loop"][k / 2], 1 + k % 2);
            let here = if k < 2 {
                ratio(&runs[k + 2], run)
            } else {
                String::new()
            };
            println!(
                "| {name} | {n} | {threads} | {s:.3e} | {pps:.3e} | {:.1} | {:.2} | {here} |",
                pps / DUALSPHYSICS,
                pps / BARE_LOOP
            );
        }
        for k in [0, 2] {
            println!(
                "| {} | | scaling 1 -> 2 threads | {} | | | | |",
                ["framework", "bare f32 loop"][k / 2],
                ratio(&runs[k], &runs[k + 1])
            );
        }
    }
    println!("\n# Time per step against N (2 threads)\n");
    println!("| fluid particles | s per step | ratio to the previous (4x particles) |");
    println!("|---|---|---|");
    let mut runs: Vec<Run> = [0.008944, 0.004472, 0.002236]
        .into_iter()
        .map(|dx| Run::new(dx, 2, 5, false))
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
