//! The cross-crate tests, one module per file of `tests/` (each file's own doc says what it
//! holds), built as one test binary: every file instantiates the generic solver, and as
//! separate binaries each compiled it again (about 490 s of the 787 s a fresh-clone test
//! build took on 2 cores, 2026-12-25). `tests/memory.rs` stays a binary of its own: it
//! installs a counting global allocator. nextest runs each test in a process of its own
//! either way. A new file of `tests/` must be added here (the test at the end checks it).

mod boundaries;
mod checkpoint;
mod component_sync;
mod conservation;
mod couette_2d;
mod dam_break_2d;
mod delta_plus;
mod density_diffusion;
mod fields;
mod hydrostatic_2d;
mod layers;
mod lid_driven_cavity_2d;
mod lobovsky_2d;
mod pair_symmetry;
mod poiseuille_2d;
mod scene_format_doc;
mod taylor_green_2d;
mod thread_count;
mod transport_velocity;
mod two_layer_hydrostatic_2d;
mod wall_sensors;

/// With `autotests = false` a new file in `tests/` would not be built at all: every file
/// but this one and `memory.rs` must be a module here.
#[test]
fn every_file_of_tests_is_a_module_of_the_suite() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let suite = std::fs::read_to_string(dir.join("suite.rs")).unwrap();
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let Some(stem) = path.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        let rust = path.extension().is_some_and(|e| e == "rs");
        if rust
            && !["suite", "memory"].contains(&stem)
            && !suite.contains(&format!("\nmod {stem};"))
        {
            missing.push(stem.to_string());
        }
    }
    assert!(
        missing.is_empty(),
        "files of tests/ not in tests/suite.rs: {missing:?}"
    );
}
