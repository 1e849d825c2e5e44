//! Hostile input: the loader, validation, `--set`, building and running never panic on
//! random and mutated scenes (byte edits, other numbers in every numeric field, random
//! overrides); every failure is an error value with a message. Every scene that is accepted
//! runs [`STEPS`] steps within [`BUDGET`] (a hang fails the case, as does a panic), and after
//! each step that reports nothing the state is finite: a non-finite position, velocity,
//! acceleration, density or pressure must come back as a diagnosis. CI runs 512 cases of each
//! property; `PROPTEST_CASES=34000 cargo test --release -p sph-scene --test hostile` runs the
//! long campaign of about 100,000 cases recorded in the README. This campaign found that a
//! huge tank made wall building run for ever; validation now bounds that work.

use proptest::prelude::*;
use sph_core::particles::Particles;
use sph_core::simulation::Simulation;
use sph_core::vector::Vector;
use sph_scene::*;
use std::path::Path;
use std::time::Duration;

/// Steps each accepted scene runs.
const STEPS: usize = 5;

/// Wall time a case may take, loading, building and its steps together: a few hundred times
/// what the largest case (5,000 particles) needs, so that only a hang reaches it.
const BUDGET: Duration = Duration::from_secs(20);

const TEXT: &str = r#"(
    dimension: 2,
    resolution: (dx: 0.05),
    materials: [(name: "water", density: 1000.0, sound_speed: SqrtGH(20.0)), (name: "oil", density: 900.0, sound_speed: Fixed(30.0), viscosity: 1e-3)],
    gravity: [0.0, -9.81],
    tank: (min: [0.0, 0.0], max: [1.0, 1.0], periodic: [X]),
    blocks: [Box(min: [0.0, 0.0], max: [0.5, 0.5], material: "oil", initial: [Uniform([1.0, 0.0]), Jitter(amplitude: 0.1)]), Sphere(center: [0.7, 0.7], radius: 0.1)],
    walls: [Box(min: [0.8, 0.0], max: [0.9, 0.2], motion: Sinusoidal(amplitude: [0.01, 0.0], period: 1.0))],
    density: Continuity(diffusion: Fourtakas(delta: 0.1)),
    viscosity: Laminar(nu: 1e-6),
    boundaries: [GeneralizedWall(layers: 3)],
    shifting: Fickian(),
    integrator: Symplectic,
    end_time: 0.001,
    probes: [Front(), PointPressure(name: "p", at: [0.5, 0.1]), VelocityLine(name: "u", from: [0.1, 0.1], to: [0.9, 0.9], points: 5)],
    leaving: Remove,
)"#;

/// Characters a mutation inserts: RON's punctuation, digits, letters and a few oddities.
const ALPHABET: &[u8] = b"(),:[]{}\"'0123456789.-+eE _abcxyzXYZ\n\\/#";

#[derive(Clone, Debug)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, u8),
    Replace(usize, u8),
}

fn edit() -> impl Strategy<Value = Edit> {
    let ch = (0..ALPHABET.len()).prop_map(|i| ALPHABET[i]);
    prop_oneof![
        (any::<usize>(), 1usize..12).prop_map(|(at, n)| Edit::Delete(at, n)),
        (any::<usize>(), ch.clone()).prop_map(|(at, c)| Edit::Insert(at, c)),
        (any::<usize>(), ch).prop_map(|(at, c)| Edit::Replace(at, c)),
    ]
}

fn mutate(text: &str, edits: &[Edit]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for e in edits {
        let n = bytes.len().max(1);
        match *e {
            Edit::Delete(at, k) => {
                let at = at % n;
                let end = (at + k).min(bytes.len());
                bytes.drain(at.min(end)..end);
            }
            Edit::Insert(at, c) => bytes.insert(at % (bytes.len() + 1), c),
            Edit::Replace(at, c) => {
                if !bytes.is_empty() {
                    bytes[at % n] = c;
                }
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// The first particle whose position, velocity, acceleration, density or pressure is not
/// finite, described.
fn non_finite<V: Vector>(p: &Particles<V>) -> Option<String> {
    let bad = (0..p.len()).find(|&i| {
        !(p.pos[i].is_finite()
            && p.vel[i].is_finite()
            && p.rho[i].is_finite()
            && p.p[i].is_finite())
            || p.acc.get(i).is_some_and(|a| !a.is_finite())
    })?;
    Some(format!(
        "particle {} (of {}) is not finite: x {:?}, v {:?}, rho {}, p {}",
        p.id[bad],
        p.len(),
        p.pos[bad],
        p.vel[bad],
        p.rho[bad],
        p.p[bad]
    ))
}

/// Runs [`STEPS`] steps; a step that fails must say why, and one that does not must leave a
/// finite state.
fn run_checked<V: Vector>(sim: &mut Simulation<V>) {
    for step in 1..=STEPS {
        if let Err(d) = sim.step() {
            assert!(!d.to_string().is_empty());
            return;
        }
        if let Some(what) = non_finite(sim.world().resource::<Particles<V>>()) {
            panic!("step {step} reported nothing but {what}");
        }
    }
}

/// Runs `case` on a thread of its own, failing if it panics or outlasts `budget`.
fn within(budget: Duration, case: impl FnOnce() + Send + 'static) {
    let (done, finished) = std::sync::mpsc::channel();
    let case = std::thread::spawn(move || {
        case();
        let _ = done.send(());
    });
    match finished.recv_timeout(budget) {
        Ok(()) => case.join().unwrap(),
        Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
            // The case panicked: pass its panic on.
            if let Err(panic) = case.join() {
                std::panic::resume_unwind(panic);
            }
        }
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
            panic!("the case ran past its budget of {budget:?} (a hang)")
        }
    }
}

/// Loads, builds and runs `text` with `sets` within [`BUDGET`].
fn load_and_build(text: &str, sets: &[String]) {
    let (text, sets) = (text.to_string(), sets.to_vec());
    within(BUDGET, move || {
        load_build_and_run(&text, &sets);
    });
}

/// Parses, caps the particle count, validates, builds and runs; every failure must be an
/// `Err`. Whether the scene was accepted and ran.
fn load_build_and_run(text: &str, sets: &[String]) -> bool {
    let registry = sph_models::registry();
    let Ok(scene) = parse_str(text, Path::new("fuzz.ron"), &registry) else {
        return false;
    };
    let mut all = vec!["limits.max_particles=5000".to_string()];
    all.extend_from_slice(sets);
    let Ok(scene) = apply_overrides(&scene, &all, &registry) else {
        return false;
    };
    if let Err(e) = validate(&scene) {
        assert!(!e.to_string().is_empty());
        return false;
    }
    match build(&scene, &BuildOptions::default()) {
        Ok(mut sim) => {
            with_sim!(&mut sim, s => run_checked(s));
            true
        }
        Err(e) => {
            assert!(!e.to_string().is_empty());
            false
        }
    }
}

/// The scene with other numbers at some of its numeric fields, `(field, value)`.
fn with_numbers(picks: Vec<(usize, String)>) -> String {
    let spans = number_spans(TEXT);
    let mut text = TEXT.to_string();
    let mut chosen: Vec<(usize, String)> = picks
        .into_iter()
        .map(|(k, v)| (k % spans.len(), v))
        .collect();
    chosen.sort_by_key(|c| std::cmp::Reverse(c.0));
    chosen.dedup_by_key(|c| c.0);
    for (k, value) in chosen {
        let (start, end) = spans[k];
        text.replace_range(start..end, &value);
    }
    text
}

/// Byte spans of the numbers in `text`.
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = vec![];
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit());
        if starts && (i == 0 || !b[i - 1].is_ascii_alphanumeric()) {
            let start = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || b"._eE-".contains(&b[i])) {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    spans
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        (-10.0f64..10.0).prop_map(|x| format!("{x:?}")),
        (0u32..400).prop_map(|k| k.to_string()),
        prop::sample::select(vec![
            "0.0", "-0.0", "1e-300", "1e300", "-1e9", "0.001", "3.0"
        ])
        .prop_map(String::from),
    ]
}

fn set_value() -> impl Strategy<Value = String> {
    let path = prop::sample::select(vec![
        "dimension",
        "resolution.dx",
        "resolution.h_factor",
        "materials.0.density",
        "materials.1.name",
        "materials",
        "tank.max",
        "tank.periodic",
        "blocks.0.max",
        "blocks.1.radius",
        "blocks.0.initial.1.amplitude",
        "blocks.5",
        "walls.0.motion",
        "density",
        "viscosity.nu",
        "boundaries.0.layers",
        "integrator",
        "end_time",
        "probes.2.points",
        "gravity",
        "seed",
        "leaving",
        "nothing.here",
        "",
    ]);
    let value = prop::sample::select(vec![
        "0",
        "-1",
        "1e308",
        "-1e-308",
        "NaN",
        "null",
        "[]",
        "[1]",
        "[1,2,3]",
        "\"x\"",
        "Leapfrog",
        "{\"Fixed\": {\"dt\": 0}}",
        "{\"Nope\": {}}",
        "[\"X\", \"X\"]",
        "true",
        "18446744073709551615",
        "0.000001",
        "{",
        "",
    ]);
    (path, value).prop_map(|(p, v)| format!("{p}={v}"))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: ProptestConfig::default().cases.max(512), ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenes_never_panic(edits in prop::collection::vec(edit(), 1..6)) {
        load_and_build(&mutate(TEXT, &edits), &[]);
    }

    #[test]
    fn scenes_with_other_numbers_never_panic(
        picks in prop::collection::vec((any::<usize>(), number()), 1..5)
    ) {
        load_and_build(&with_numbers(picks), &[]);
    }

    #[test]
    fn random_overrides_never_panic(sets in prop::collection::vec(set_value(), 1..4)) {
        load_and_build(TEXT, &sets);
    }
}

#[test]
fn the_unmutated_scene_is_valid_and_steps() {
    let registry = sph_models::registry();
    let scene = parse_str(TEXT, Path::new("fuzz.ron"), &registry).unwrap();
    let scene = apply_overrides(&scene, &["limits.max_particles=5000".into()], &registry).unwrap();
    validate(&scene).unwrap();
    let mut sim = build(&scene, &BuildOptions::default()).unwrap();
    with_sim!(&mut sim, s => {
        for _ in 0..STEPS {
            s.step().unwrap();
        }
    });
}

/// The checks of the campaign can fail: a non-finite state is found (here a NaN velocity, as
/// a faulty model would leave it), and a case that outlasts its budget fails.
#[test]
fn the_campaign_catches_a_non_finite_state_and_a_hang() {
    let registry = sph_models::registry();
    let scene = parse_str(TEXT, Path::new("fuzz.ron"), &registry).unwrap();
    let scene = apply_overrides(&scene, &["limits.max_particles=5000".into()], &registry).unwrap();
    let mut sim = build(&scene, &BuildOptions::default()).unwrap();
    fn nan_is_found<V: Vector>(s: &mut Simulation<V>) {
        s.step().unwrap();
        assert_eq!(non_finite(s.world().resource::<Particles<V>>()), None);
        s.world_mut().resource_mut::<Particles<V>>().vel[3].set(1, f64::NAN);
        let what = non_finite(s.world().resource::<Particles<V>>()).unwrap();
        assert!(what.contains("is not finite"), "{what}");
    }
    with_sim!(&mut sim, s => nan_is_found(s));
    let hang = std::panic::catch_unwind(|| {
        within(Duration::from_millis(50), || {
            std::thread::sleep(Duration::from_secs(2))
        })
    });
    let msg = hang.unwrap_err().downcast_ref::<String>().cloned().unwrap();
    assert!(msg.contains("past its budget"), "{msg}");
    within(Duration::from_secs(5), || ());
}

/// The campaign reaches the run: of 300 scenes with other numbers (the same strategy as the
/// property above, from a fixed seed), a good share is accepted and runs its steps.
#[test]
fn a_share_of_the_mutated_scenes_is_accepted_and_runs() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let picks = prop::collection::vec((any::<usize>(), number()), 1..5);
    let total = 300;
    let ran = (0..total)
        .filter(|_| {
            let case = picks.new_tree(&mut runner).unwrap().current();
            load_build_and_run(&with_numbers(case), &[])
        })
        .count();
    eprintln!("{ran} of {total} scenes with other numbers accepted and run for {STEPS} steps");
    assert!(ran >= total / 10, "{ran} of {total}");
}
