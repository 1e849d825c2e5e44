//! Fluid particle-steps per second of the framework's dam-break step (velocity Verlet, one
//! force evaluation per step, as DualSPHysics' Verlet case): at 20,000 and about 100,000
//! particles with 1 and 2 threads against the peers of `shared/PEERS.md`, and the time per
//! step at 25,000, 100,000 and 400,000 particles (linear in N).
//!
//! `cargo run --release -p sph-bench --bin throughput` (about two minutes on two cores).

use sph_bench::dam_break;
use std::time::Instant;

/// DualSPHysics 5.4 CPU, 2 OpenMP threads, on this machine kind (shared/PEERS.md).
const DUALSPHYSICS: f64 = 5.1e5;
/// The bare plain-Rust f32 loop of shared/PEERS.md, 2 threads.
const BARE_LOOP: f64 = 1.1e7;

/// Seconds per step and fluid particles of `steps` steps at spacing `dx` on `threads`
/// threads, after `warm` steps.
fn time_steps(dx: f64, threads: usize, warm: u64, steps: u64) -> (f64, usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    pool.install(|| {
        let mut sim = dam_break(dx, &[]);
        for _ in 0..warm {
            sim.step().expect("stable");
        }
        let start = Instant::now();
        for _ in 0..steps {
            sim.step().expect("stable");
        }
        let n = sim
            .world()
            .resource::<sph_core::particles::Particles<glam::DVec2>>()
            .n_fluid;
        (start.elapsed().as_secs_f64() / steps as f64, n)
    })
}

fn main() {
    println!("# Throughput of the 2D dam break, velocity Verlet (fluid particle-steps/s)\n");
    println!(
        "| fluid particles | threads | s per step | particle-steps/s | x DualSPHysics | x bare loop |"
    );
    println!("|---|---|---|---|---|---|");
    for dx in [0.01, 0.0045] {
        let mut per_thread = Vec::new();
        for threads in [1, 2] {
            let (s, n) = time_steps(dx, threads, 20, 200);
            let pps = n as f64 / s;
            per_thread.push(s);
            println!(
                "| {n} | {threads} | {s:.3e} | {pps:.3e} | {:.1} | {:.2} |",
                pps / DUALSPHYSICS,
                pps / BARE_LOOP
            );
        }
        println!(
            "| | scaling 1 -> 2 threads | {:.2}x | | | |",
            per_thread[0] / per_thread[1]
        );
    }
    println!("\n# Time per step against N (2 threads)\n");
    println!("| fluid particles | s per step | ratio to the previous (4x particles) |");
    println!("|---|---|---|");
    let mut previous: Option<f64> = None;
    for dx in [0.008944, 0.004472, 0.002236] {
        let (s, n) = time_steps(dx, 2, 5, 30);
        let ratio = previous.map_or(String::new(), |p| format!("{:.2}", s / p));
        println!("| {n} | {s:.3e} | {ratio} |");
        previous = Some(s);
    }
}
