//! `sph-drag`: the `sph` command with the built-in models and [`Drag`](sph_example_drag::Drag).

fn main() -> std::process::ExitCode {
    let mut registry = sph_cli::default_registry();
    sph_example_drag::register(&mut registry);
    sph_cli::main_with(registry)
}
