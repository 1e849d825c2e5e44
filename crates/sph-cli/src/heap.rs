//! The heap a simulation holds, measured by counting the bytes of every allocation.
//!
//! A binary installs [`CountingAllocator`] as its global allocator (the `sph` command does);
//! [`live_bytes`] is then the number of bytes allocated and not yet freed. `sph inspect` and
//! `sph run` take the difference across the build of a simulation and its first steps, so the
//! figure holds everything the run keeps: the components and the ECS's records of each
//! entity, the contiguous arrays, the neighbour grid, the buffers of the pair terms and the
//! integrator, the schedules. Without the allocator installed, [`live_bytes`] is `None`.
//!
//! ```
//! #[global_allocator]
//! static HEAP: sph_cli::heap::CountingAllocator = sph_cli::heap::CountingAllocator;
//!
//! fn main() {
//!     let before = sph_cli::heap::live_bytes().expect("installed above");
//!     let v = vec![0u8; 1 << 20];
//!     let held = sph_cli::heap::live_bytes().unwrap() - before;
//!     assert!(held >= 1 << 20, "{held}");
//!     drop(v);
//! }
//! ```

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The system allocator, counting the bytes it holds.
pub struct CountingAllocator;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static INSTALLED: AtomicBool = AtomicBool::new(false);

// SAFETY: every call goes to the system allocator with the caller's arguments; the counts
// are side effects only.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's guarantees are those of `System.alloc`.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            LIVE.fetch_add(layout.size(), Ordering::Relaxed);
            INSTALLED.store(true, Ordering::Relaxed);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            LIVE.fetch_add(layout.size(), Ordering::Relaxed);
            INSTALLED.store(true, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from this allocator with `layout`, so from `System`.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as `dealloc`, and `new_size` is the caller's to vouch for.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            LIVE.fetch_add(new_size, Ordering::Relaxed);
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }
}

/// Bytes allocated and not yet freed, when [`CountingAllocator`] is the global allocator.
pub fn live_bytes() -> Option<usize> {
    // Any program allocates before it asks (the runtime does), so an installed allocator
    // has seen an allocation by now.
    INSTALLED
        .load(Ordering::Relaxed)
        .then(|| LIVE.load(Ordering::Relaxed))
}
