//! The `sph` command with the built-in models.

fn main() -> std::process::ExitCode {
    sph_cli::main_with(sph_cli::default_registry())
}
