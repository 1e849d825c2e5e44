//! `sph-surface-tension`: the `sph` command with the built-in models and
//! [`SurfaceTension`](sph_example_surface_tension::SurfaceTension).

/// Counts the heap, for the memory figures of `sph inspect` and `summary.json`.
#[global_allocator]
static HEAP: sph_cli::heap::CountingAllocator = sph_cli::heap::CountingAllocator;

fn main() -> std::process::ExitCode {
    let mut registry = sph_cli::default_registry();
    sph_example_surface_tension::register(&mut registry);
    sph_cli::main_with(registry)
}
