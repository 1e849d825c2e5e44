//! No heap allocation per step in steady state: a counting global allocator around the
//! framework's dam-break step.

use sph_bench::dam_break;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_per_step(extra: &[&str]) -> f64 {
    let mut sim = dam_break(0.04, extra);
    // Warm-up: buffers grow to their working size.
    for _ in 0..100 {
        sim.step().expect("stable");
    }
    // As `sph run` does: the stepping loop on a worker of the pool (started from outside,
    // every parallel loop would pass through rayon's global queue, which allocates).
    rayon::scope(|_| {
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        let steps = 200;
        for _ in 0..steps {
            sim.step().expect("stable");
        }
        (ALLOCATIONS.load(Ordering::Relaxed) - before) as f64 / steps as f64
    })
}

#[test]
fn a_step_allocates_nothing_in_steady_state() {
    for (what, extra) in [
        ("velocity Verlet", &[][..]),
        ("symplectic", &["integrator=Symplectic"][..]),
    ] {
        let per_step = allocations_per_step(extra);
        println!("{what}: {per_step} heap allocations per step");
        assert_eq!(per_step, 0.0, "{what}");
    }
}
