//! The `sph` command with the built-in models.

/// Counts the heap, for the memory figures of `sph inspect` and `summary.json`.
#[global_allocator]
static HEAP: sph_cli::heap::CountingAllocator = sph_cli::heap::CountingAllocator;

fn main() -> std::process::ExitCode {
    sph_cli::main_with(sph_cli::default_registry())
}
