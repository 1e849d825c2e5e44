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

/// Held by each test throughout: the count is of the whole process, and `cargo test` runs
/// the tests as threads of one.
static ALONE: std::sync::Mutex<()> = std::sync::Mutex::new(());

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
    let _alone = ALONE.lock().unwrap_or_else(|e| e.into_inner());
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

/// The same when one worker of the pool sat out the whole warm-up, as on a loaded machine:
/// worker 1 spins in a job of its own while worker 0 takes the first 100 steps alone, then
/// joins in. Its first stripes of the pair pass must find their buffer sized (they
/// allocated 7,168 and 3,072 bytes in a full `cargo nextest` run of session 16, when the
/// worker took its first stripe inside the count).
#[test]
fn a_worker_that_sat_out_the_warm_up_allocates_nothing_when_it_joins_in() {
    let _alone = ALONE.lock().unwrap_or_else(|e| e.into_inner());
    use std::sync::Arc;
    use std::sync::atomic::AtomicBool;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("a pool");
    let mut sim = dam_break(0.04, &[]);
    let release = Arc::new(AtomicBool::new(false));
    let held = Arc::clone(&release);
    pool.spawn_broadcast(move |ctx| {
        if ctx.index() == 1 {
            while !held.load(Ordering::Acquire) {
                std::hint::spin_loop();
            }
        }
    });
    pool.install(|| {
        for _ in 0..100 {
            sim.step().expect("stable");
        }
    });
    release.store(true, Ordering::Release);
    // Both workers have taken a job by now (the broadcast), so crossbeam's records exist.
    pool.broadcast(|_| ());
    let per_step = pool.install(|| {
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        let steps = 200;
        for _ in 0..steps {
            sim.step().expect("stable");
        }
        (ALLOCATIONS.load(Ordering::Relaxed) - before) as f64 / steps as f64
    });
    assert_eq!(per_step, 0.0);
}
