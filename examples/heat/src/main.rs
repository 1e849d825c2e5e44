//! `sph-heat`: the `sph` command with the built-in models and
//! [`HeatConduction`](sph_example_heat::HeatConduction).

/// Counts the heap, for the memory figures of `sph inspect` and `summary.json`.
#[global_allocator]
static HEAP: sph_cli::heap::CountingAllocator = sph_cli::heap::CountingAllocator;

fn main() -> std::process::ExitCode {
    let mut registry = sph_cli::default_registry();
    sph_example_heat::register(&mut registry);
    sph_cli::main_with(registry)
}
