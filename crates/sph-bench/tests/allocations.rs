//! No heap allocation per step in steady state: a counting global allocator around the
//! framework's dam-break step.

use sph_bench::dam_break;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

/// The size and alignment of the last [`SEEN`] allocations (a ring), so that a failure
/// says what was allocated.
const SEEN: usize = 16;
static SIZES: [AtomicUsize; SEEN] = [const { AtomicUsize::new(0) }; SEEN];
static ALIGNS: [AtomicUsize; SEEN] = [const { AtomicUsize::new(0) }; SEEN];

fn count(layout: Layout) {
    let k = ALLOCATIONS.fetch_add(1, Ordering::Relaxed) as usize % SEEN;
    SIZES[k].store(layout.size(), Ordering::Relaxed);
    ALIGNS[k].store(layout.align(), Ordering::Relaxed);
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count(layout);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count(Layout::from_size_align(new_size, layout.align()).unwrap_or(layout));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations per step over 200 steps after a warm-up, and the (size, alignment) of the
/// last ones (up to [`SEEN`]) when there were any.
fn allocations_per_step(extra: &[&str]) -> (f64, Vec<(usize, usize)>) {
    let mut sim = dam_break(0.04, extra);
    // Warm-up: buffers grow to their working size.
    for _ in 0..100 {
        sim.step().expect("stable");
    }
    // Every worker of the pool runs a job once, so that the state a thread sets up when it
    // first takes a job from another's queue (crossbeam's epoch record: 2 allocations,
    // the second 2,304 bytes aligned to 128, on a fresh 2-thread pool) exists before the
    // count starts, even if the machine kept a worker off its core through the whole
    // warm-up. Full `cargo nextest` runs counted exactly 2 allocations in 200 steps twice
    // (sessions 14 and 16), which neither reruns alone nor runs under load repeated.
    rayon::broadcast(|_| ());
    // As `sph run` does: the stepping loop on a worker of the pool (started from outside,
    // every parallel loop would pass through rayon's global queue, which allocates).
    rayon::scope(|_| {
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        let steps = 200;
        for _ in 0..steps {
            sim.step().expect("stable");
        }
        let after = ALLOCATIONS.load(Ordering::Relaxed);
        // Read before allocating the list, which would overwrite the oldest entry.
        let ring: [(usize, usize); SEEN] = std::array::from_fn(|k| {
            (
                SIZES[k].load(Ordering::Relaxed),
                ALIGNS[k].load(Ordering::Relaxed),
            )
        });
        let seen = ((after - before) as usize).min(SEEN);
        let last = (0..seen)
            .map(|i| ring[(after as usize + SEEN - 1 - i) % SEEN])
            .collect();
        ((after - before) as f64 / steps as f64, last)
    })
}

#[test]
fn a_step_allocates_nothing_in_steady_state() {
    for (what, extra) in [
        ("velocity Verlet", &[][..]),
        ("symplectic", &["integrator=Symplectic"][..]),
    ] {
        let (per_step, last) = allocations_per_step(extra);
        println!("{what}: {per_step} heap allocations per step");
        assert_eq!(
            per_step, 0.0,
            "{what}: the last allocations (bytes, alignment), newest first: {last:?}"
        );
    }
}
