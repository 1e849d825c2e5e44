//! Memory per particle of the shipped 2D dam break, as `sph inspect` reports it (issue 6:
//! at most 150 bytes): the components each particle carries plus the contiguous arrays.

use sph_scene::{AnySimulation, BuildOptions};
use sph_validate::support::scene;

#[test]
fn the_shipped_dam_break_holds_at_most_150_bytes_per_particle() {
    let s = scene("dam_break_2d.ron", &[]);
    let AnySimulation::Two(mut sim) =
        sph_scene::build(&s, &BuildOptions::default()).expect("the dam break builds")
    else {
        unreachable!("the dam break is 2D")
    };
    sim.initialize().expect("the initial state is sound");
    let bytes = sim.bytes_per_particle();
    let columns = sim.array_columns();
    assert!(
        bytes <= 150.0,
        "{bytes:.1} bytes per particle ({:.1} in components; arrays {columns:?})",
        sim.component_bytes_per_particle()
    );
    // The rates live in the arrays only, the state in components and arrays.
    let names: Vec<&str> = columns.iter().map(|(n, _)| *n).collect();
    for name in ["pos", "vel", "acc", "rho", "p", "drho"] {
        assert!(names.contains(&name), "{name} missing from {names:?}");
    }
}
