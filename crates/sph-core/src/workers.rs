//! Keeping rayon's workers awake through a step.
//!
//! A step is a chain of short parallel loops with serial work between them. A rayon worker
//! that finds no work goes to sleep within microseconds, and waking it again costs far more
//! than most of these loops take: on the project's 2-core virtual machine a parallel sum
//! over 23,000 numbers takes 13 us serially, 77 to 94 us from the main thread after a
//! serial gap of 100 to 500 us, 24 to 29 us on a worker, and 8 to 10 us on a worker while
//! the other worker polls for work. So a step runs on a worker of the pool, and every other
//! worker polls for the step's parallel work until the step ends (as OpenMP's active wait
//! does), instead of sleeping between loops.
//!
//! A poller that finds no work yields its core to the operating system (`sched_yield`)
//! rather than spinning: alone on the machine it is as fast, and when other processes want
//! the cores it gives them way. Two 2-thread runs of the 20k dam break at once each reached
//! 4.3e6 particle-steps/s with yielding pollers, 2.2e6 with spinning ones, 4.6e6 without
//! pollers.

use std::sync::atomic::{AtomicBool, Ordering};

/// Runs `body` on a worker of the current rayon pool while the other workers poll for work.
///
/// Each poller is the second half of a `rayon::join` (no heap allocation), so another
/// worker steals it first, before any of the body's own parallel work. If the body's worker
/// takes one back, it returns at once (a poller there would never return while the body
/// waits on it). The pollers stop when the body returns or unwinds.
pub fn with_workers_awake<R: Send>(body: impl FnOnce() -> R + Send) -> R {
    let pollers = rayon::current_num_threads().saturating_sub(1);
    if pollers == 0 {
        return body();
    }
    // On a worker of the pool (a caller outside it blocks until the body has run there).
    rayon::scope(|_| {
        let own = rayon::current_thread_index();
        let done = AtomicBool::new(false);
        let poll = || {
            if rayon::current_thread_index() == own {
                return;
            }
            while !done.load(Ordering::Acquire) {
                if rayon::yield_now() != Some(rayon::Yield::Executed) {
                    std::thread::yield_now();
                }
            }
        };
        with_pollers(pollers, &poll, || {
            let _stop = Stop(&done);
            body()
        })
    })
}

/// `body` beside `n` copies of `poll`, each the stealable half of a join.
fn with_pollers<R: Send>(
    n: usize,
    poll: &(impl Fn() + Sync),
    body: impl FnOnce() -> R + Send,
) -> R {
    if n == 0 {
        return body();
    }
    rayon::join(|| with_pollers(n - 1, poll, body), poll).0
}

/// Tells the pollers to stop when dropped (also when the body unwinds).
struct Stop<'a>(&'a AtomicBool);

impl Drop for Stop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Release);
    }
}

/// The piece length for an element-wise loop over `n` items: one piece per worker of the
/// current pool (at least `min`). Split finer, rayon hands pieces to whichever worker is
/// free, so each worker reads parts of the arrays that the other wrote last and finds them
/// in the other core's cache. Split this way, the worker running the step takes the first
/// piece of every loop and the other the second, so each keeps to its own part.
pub fn per_worker(n: usize, min: usize) -> usize {
    n.div_ceil(rayon::current_num_threads()).max(min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a pool")
    }

    #[test]
    fn the_body_runs_its_parallel_work_and_returns_on_any_pool() {
        for threads in [1, 2, 3] {
            let sum = pool(threads).install(|| {
                with_workers_awake(|| {
                    (0..10)
                        .map(|_| (0..100_000u64).into_par_iter().sum::<u64>())
                        .sum::<u64>()
                })
            });
            assert_eq!(sum, 10 * 99_999 * 100_000 / 2, "{threads} threads");
        }
    }

    #[test]
    fn nested_calls_and_calls_from_outside_the_pool_return() {
        let p = pool(2);
        let n = p.install(|| with_workers_awake(|| with_workers_awake(|| 7)));
        assert_eq!(n, 7);
        // From this (non-worker) test thread, into the global pool.
        assert_eq!(with_workers_awake(|| 8), 8);
    }

    #[test]
    fn a_panic_in_the_body_stops_the_pollers_and_reaches_the_caller() {
        let p = pool(2);
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            p.install(|| with_workers_awake(|| panic!("in the body")))
        }));
        assert!(caught.is_err());
        // The pool is free again.
        assert_eq!(p.install(|| with_workers_awake(|| 1)), 1);
    }

    #[test]
    fn per_worker_gives_one_piece_per_worker_and_at_least_the_minimum() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        pool.install(|| {
            assert_eq!(super::per_worker(10_001, 1024), 5_001);
            assert_eq!(super::per_worker(100, 1024), 1024);
        });
    }
}
