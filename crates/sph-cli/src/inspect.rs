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
    let before = heap::live_bytes();
    // Built without outputs or probes, so that the timed steps below write nothing.
    let mut quiet = scene.clone();
    quiet.outputs.clear();
    quiet.probes.clear();
    match sph_scene::build(&quiet, &opts) {
        Ok(mut sim) => {
            let (nf, nw) = counts(&sim);
            println!(
                "{}: ok ({}D, {nf} fluid and {nw} wall particles, end time {} s)",
                args.scene.display(),
                scene.dimension,
                scene.end_time
            );
            println!("{}", cost(&mut sim, (nf, nw), scene.end_time, before));
            EXIT_OK
        }
        Err(e) => bad_input(e),
    }
}

/// Wall time `sph check` spends stepping the scene to estimate its cost.
const COST_SECONDS: f64 = 2.0;
/// Most steps `sph check` takes to estimate the cost.
const COST_STEPS: u64 = 20;

/// What the run will cost, from the scene's first steps on this machine (up to
/// [`COST_STEPS`] or [`COST_SECONDS`], at least one): the step size they took, the steps to
/// `end` at that size, the heap the simulation holds and the wall time at their rate.
fn cost(
    sim: &mut AnySimulation,
    (nf, nw): (usize, usize),
    end: f64,
    before: Option<usize>,
) -> String {
    let n = (nf + nw).max(1) as f64;
    with_sim!(sim, s => {
        if let Err(e) = s.initialize() {
            return format!("cost: not estimated: the initial state fails the checks: {e}");
        }
        let started = std::time::Instant::now();
        while s.steps() < COST_STEPS
            && (s.steps() == 0 || started.elapsed().as_secs_f64() < COST_SECONDS)
        {
            if let Err(e) = s.step() {
                return format!("cost: not estimated: step {} fails the checks: {e}", s.steps());
            }
        }
        let wall = started.elapsed().as_secs_f64() / s.steps() as f64;
        let dt = s.time() / s.steps() as f64;
        let steps = (end / dt).ceil();
        let memory = match before.zip(heap::live_bytes()) {
            Some((b, l)) => {
                let held = l.saturating_sub(b) as f64;
                format!("{:.1} MB held ({:.0} bytes per particle)", held / 1e6, held / n)
            }
            None => format!("about {:.1} MB in the arrays", s.bytes_per_particle() * n / 1e6),
        };
        format!(
            "cost: dt {dt:.3e} s over the first {} steps, so about {steps:.0} steps to {end} s; {memory}; {:.3e} s a step on this machine ({} threads, {:.2e} fluid particle-steps/s), so about {} of wall time",
            s.steps(),
            wall,
            rayon::current_num_threads(),
            nf as f64 / wall,
            duration(steps * wall)
        )
    })
}

/// `seconds` as a person reads it: `12 s`, `4.2 min`, `3.1 h`, `2.5 days`.
fn duration(seconds: f64) -> String {
    if seconds < 120.0 {
        format!("{seconds:.0} s")
    } else if seconds < 7200.0 {
        format!("{:.1} min", seconds / 60.0)
    } else if seconds < 172_800.0 {
        format!("{:.1} h", seconds / 3600.0)
    } else {
        format!("{:.1} days", seconds / 86_400.0)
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
