//! `sph check` and `sph inspect`.

use crate::{EXIT_OK, InspectArgs, SceneArgs, bad_input, heap, load};
use sph_core::model::Registry;
use sph_scene::{AnySimulation, BuildOptions, with_sim};

/// Validates and builds the scene without running or writing anything.
pub fn check(args: &SceneArgs, registry: &Registry) -> u8 {
    let scene = match load(args, registry) {
        Ok(s) => s,
        Err(e) => return bad_input(e),
    };
    let opts = BuildOptions {
        run_dir: Some(std::env::temp_dir()),
        registry: Some(registry.clone()),
    };
    match sph_scene::build(&scene, &opts) {
        Ok(sim) => {
            let (nf, nw) = counts(&sim);
            println!(
                "{}: ok ({}D, {nf} fluid and {nw} wall particles, end time {} s)",
                args.scene.display(),
                scene.dimension,
                scene.end_time
            );
            EXIT_OK
        }
        Err(e) => bad_input(e),
    }
}

fn counts(sim: &AnySimulation) -> (usize, usize) {
    use sph_core::components::{Fluid, Wall};
    with_sim!(sim, s => {
        let w = s.world();
        let nf = w.iter_entities().filter(|e| e.contains::<Fluid>()).count();
        let nw = w.iter_entities().filter(|e| e.contains::<Wall>()).count();
        (nf, nw)
    })
}

/// Prints the ordered systems, the components per particle kind and bytes per particle, or
/// the resolved scene as RON.
pub fn inspect(args: &InspectArgs, registry: &Registry) -> u8 {
    let scene = match load(&args.scene, registry) {
        Ok(s) => s,
        Err(e) => return bad_input(e),
    };
    if args.resolved {
        println!("{}", sph_scene::to_ron(&scene));
        return EXIT_OK;
    }
    let opts = BuildOptions {
        run_dir: Some(std::env::temp_dir()),
        registry: Some(registry.clone()),
    };
    let before = heap::live_bytes();
    let mut sim = match sph_scene::build(&scene, &opts) {
        Ok(s) => s,
        Err(e) => return bad_input(e),
    };
    let (nf, nw) = counts(&sim);
    print!("{}", report(&mut sim, nf, nw, before));
    EXIT_OK
}

/// The text of `sph inspect`. `before`: the [live heap](heap::live_bytes) before the
/// simulation was built; the report then takes the simulation's first step and gives the
/// heap it holds by then.
pub fn report(sim: &mut AnySimulation, nf: usize, nw: usize, before: Option<usize>) -> String {
    with_sim!(sim, s => {
        let started = match s.initialize() {
            Ok(()) => s.step().map_err(|e| format!("the first step fails the checks: {e}")),
            Err(e) => Err(format!("the initial state already fails the checks: {e}")),
        };
        if let Err(e) = &started {
            eprintln!("warning: {e}");
        }
        let held = before.zip(heap::live_bytes()).map(|(b, l)| l.saturating_sub(b));
        let mut out = format!("particles: {nf} fluid, {nw} wall\nforce evaluations per step: {}\n\nschedule:\n", s.stages());
        let mut last = None;
        for (phase, name) in s.schedule_listing() {
            if last != Some(phase) {
                out.push_str(&format!("  {phase:?}\n"));
                last = Some(phase);
            }
            out.push_str(&format!("    {name}\n"));
        }
        let flow = s.data_flow();
        if !flow.is_empty() {
            out.push_str("\ndata flow (model-owned fields, field passes in order, declared reads and writes):\n");
            for line in flow {
                out.push_str(&format!("  {line}\n"));
            }
        }
        out.push_str("\ncomponents (bytes; carried by):\n");
        for c in s.components() {
            let who = match (c.fluid, c.wall) {
                (true, true) => "fluid, wall",
                (true, false) => "fluid",
                _ => "wall",
            };
            out.push_str(&format!("  {:<24} {:>3}  {who}\n", c.name, c.bytes));
        }
        let sync = match s.component_writer() {
            Some(name) => format!("read back at every step ({name} may change them)"),
            None => format!(
                "not read back (the arrays hold the state; re-sorted by cell in place every {} steps)",
                sph_core::particles::RESORT_INTERVAL
            ),
        };
        out.push_str(&format!("\ncomponents into the arrays: {sync}\n"));
        let columns: Vec<String> = s
            .array_columns()
            .iter()
            .map(|(name, b)| format!("{name} {b:.1}"))
            .collect();
        out.push_str(&format!(
            "arrays (bytes per particle): {}\n",
            columns.join(", ")
        ));
        let (all, comp) = (s.bytes_per_particle(), s.component_bytes_per_particle());
        out.push_str(&format!(
            "bytes per particle in components and arrays: {all:.1} ({comp:.1} in components, {:.1} in the arrays)\n",
            all - comp
        ));
        let when = if started.is_ok() { "after the first step" } else { "when the checks stopped it" };
        out.push_str(&match held {
            Some(held) => format!(
                "heap held {when}: {:.1} bytes per particle, {:.2} MiB for {} particles (measured: also the ECS's records of each entity, the neighbour grid, the pair terms' and the integrator's buffers, the schedules and outputs)\n",
                held as f64 / (nf + nw).max(1) as f64,
                held as f64 / (1 << 20) as f64,
                nf + nw
            ),
            None => "heap held: not measured (this command's binary does not install sph_cli::heap::CountingAllocator)\n".into(),
        });
        out
    })
}
