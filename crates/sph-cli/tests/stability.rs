//! Numerical stability at the extremes, as `sph run` behaves (issue 5's list). Every run
//! here sets `limits.max_steps`, so none can run unbounded, and `.config/nextest.toml` kills
//! any test of this file that passes three minutes. Two behaviours of the list are tested
//! in `cli.rs`: particles leaving through an open top follow the scene's policy and are
//! counted (`particles_leaving_the_domain_follow_the_scenes_policy`), and zero, one and two
//! fluid particles are defined (`zero_one_and_two_particles_are_defined`).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scene(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes")
        .join(name)
}

struct Run {
    _tmp: tempfile::TempDir,
    out: PathBuf,
    output: Output,
    summary: Value,
}

impl Run {
    fn stderr(&self) -> String {
        String::from_utf8_lossy(&self.output.stderr).into_owned()
    }
    fn code(&self) -> Option<i32> {
        self.output.status.code()
    }
    fn f64(&self, key: &str) -> f64 {
        self.summary[key].as_f64().unwrap_or(f64::NAN)
    }
}

/// `sph run` on a shipped scene with overrides; every run gets a step cap.
fn run(name: &str, sets: &[&str], max_steps: u64) -> Run {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_sph"));
    cmd.arg("run")
        .arg(scene(name))
        .arg("--out")
        .arg(&out)
        .args(["--set", &format!("limits.max_steps={max_steps}")]);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let output = cmd.output().unwrap();
    let summary = std::fs::read_to_string(out.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(Value::Null);
    Run {
        _tmp: tmp,
        out,
        output,
        summary,
    }
}

/// The rows of the last CSV frame: (kind, x, y).
fn last_csv_frame(out: &Path) -> Vec<(u8, f64, f64)> {
    let mut frames: Vec<PathBuf> = std::fs::read_dir(out.join("frames_csv"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    frames.sort();
    let text = std::fs::read_to_string(frames.last().expect("a CSV frame")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (
                c[1].parse().unwrap(),
                c[3].parse().unwrap(),
                c[4].parse().unwrap(),
            )
        })
        .collect()
}

/// Every number in every output file is finite (VTK frames read back through sph-io's reader
/// of them, CSV files as text).
fn assert_no_nan_written(out: &Path) {
    let mut stack = vec![out.to_path_buf()];
    let mut files = 0;
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            files += 1;
            let name = p.display().to_string();
            match p.extension().and_then(|e| e.to_str()) {
                Some("vtu") => {
                    for field in ["pressure", "density", "speed"] {
                        let f = sph_io::vtk::read_frame(&p, 0.0, field)
                            .unwrap_or_else(|e| panic!("{e}"));
                        assert!(f.value.iter().all(|v| v.is_finite()), "{name}: {field}");
                        assert!(f.pos.iter().flatten().all(|v| v.is_finite()), "{name}");
                    }
                }
                Some("csv") => {
                    let text = std::fs::read_to_string(&p).unwrap();
                    for line in text.lines().skip(1) {
                        for cell in line.split(',') {
                            let x: f64 = cell.parse().unwrap_or_else(|e| panic!("{name}: {e}"));
                            assert!(x.is_finite(), "{name}: {line}");
                        }
                    }
                }
                _ => {}
            }
        }
    }
    assert!(files > 3, "the run wrote its outputs");
}

const FRAMES: &str = r#"outputs=[{"Vtk":{"every":0.01}},{"Csv":{"every":0.01}}]"#;

/// Behaviour 1: The dam break at dx = 0.05 has `h / (c0 + v) = 0.0707 / 88.6 = 8.0e-4 s`; a fixed step
/// of twice that diverges, and the run says where and why, keeping only finite outputs.
#[test]
fn a_fixed_step_twice_the_cfl_limit_is_detected_and_reported() {
    let r = run(
        "dam_break_2d.ron",
        &[
            "resolution.dx=0.05",
            r#"time_step={"Fixed":{"dt":1.6e-3}}"#,
            FRAMES,
        ],
        5_000,
    );
    let err = r.stderr();
    assert_eq!(r.code(), Some(1), "{err}");
    assert!(
        err.contains("diverged at step") && err.contains("particle"),
        "{err}"
    );
    assert_eq!(r.summary["status"], "diverged");
    let d = &r.summary["divergence"];
    assert!(d["step"].as_u64().unwrap() > 0 && d["time"].as_f64().unwrap() > 0.0);
    assert!(d["particle"].is_u64() && d["quantity"].is_string(), "{d}");
    assert_no_nan_written(&r.out);
}

/// Behaviour 2: The adaptive step at safety 0.4 keeps the dam break stable to t = 2 s.
#[test]
fn safety_0_4_keeps_the_dam_break_stable_to_2_s() {
    let r = run(
        "dam_break_2d.ron",
        &[
            "resolution.dx=0.05",
            r#"time_step={"Adaptive":{"safety":0.4}}"#,
            "end_time=2.0",
            "outputs=[]",
        ],
        50_000,
    );
    assert_eq!(r.code(), Some(0), "{}", r.stderr());
    assert_eq!(r.summary["status"], "completed");
    assert_eq!(r.summary["particles_outside_domain"], 0);
    assert!((r.f64("simulated_time") - 2.0).abs() < 1e-9);
}

/// Velocity Verlet (`Leapfrog`, one evaluation a step) keeps the shipped dam break stable
/// past the surge's impact on the far wall, to t = 1 s. Evaluating its velocity-dependent
/// rates at the half-kicked velocity (the scheme before session 15) diverged at t = 0.798 s
/// (step 10,672, rho/rho0 = 0.499), and at t = 0.433 s at dx = 0.02.
#[test]
fn velocity_verlet_keeps_the_shipped_dam_break_stable_to_1_s() {
    let r = run(
        "dam_break_2d.ron",
        &["integrator=Leapfrog", "end_time=1.0", "outputs=[]"],
        20_000,
    );
    assert_eq!(r.code(), Some(0), "{}", r.stderr());
    assert_eq!(r.summary["status"], "completed");
    assert!((r.f64("simulated_time") - 1.0).abs() < 1e-9);
}

/// Behaviour 3: A column ten particles across (dx = 0.1 for the 1 m column) runs to its end.
#[test]
fn a_column_ten_particles_across_runs_to_the_end() {
    let r = run(
        "dam_break_2d.ron",
        &["resolution.dx=0.1", "outputs=[]"],
        20_000,
    );
    assert_eq!(r.code(), Some(0), "{}", r.stderr());
    assert_eq!(r.summary["fluid_particles"], 10 * 20);
    assert!((r.f64("simulated_time") - 0.6).abs() < 1e-9);
}

/// Behaviour 4: A stiff equation of state, c0 = 100 sqrt(gH), is stable, and costs what the acoustic
/// limit `dt = safety h / (c0 + v_max)` predicts against c0 = 20 sqrt(gH): the ratio of the
/// steps is the ratio of `c0 + v_max`, within 10 %.
#[test]
fn a_stiff_equation_of_state_is_stable_and_costs_what_the_cfl_limit_predicts() {
    let sets = |k: &str| {
        vec![
            "resolution.dx=0.05".to_string(),
            "end_time=0.2".into(),
            "outputs=[]".into(),
            format!(r#"materials.0.sound_speed={{"SqrtGH":{k}}}"#),
        ]
    };
    let go = |k: &str| {
        let s = sets(k);
        let refs: Vec<&str> = s.iter().map(String::as_str).collect();
        run("dam_break_2d.ron", &refs, 100_000)
    };
    let (soft, stiff) = (go("20.0"), go("100.0"));
    for r in [&soft, &stiff] {
        assert_eq!(r.code(), Some(0), "{}", r.stderr());
    }
    let c = (9.81f64 * 2.0).sqrt();
    // The column falls at most sqrt(2 g H) = 6.3 m/s in this time.
    let v = 0.5 * (2.0 * 9.81f64 * 2.0).sqrt();
    let predicted = (100.0 * c + v) / (20.0 * c + v);
    let measured = stiff.f64("steps") / soft.f64("steps");
    eprintln!("steps ratio stiff/usual {measured:.3}, predicted {predicted:.3}");
    assert!(
        (measured / predicted - 1.0).abs() < 0.1,
        "steps ratio {measured:.3}, predicted {predicted:.3}"
    );
    assert!(stiff.f64("max_density_deviation") < soft.f64("max_density_deviation"));
}

/// Behaviour 5: A soft equation of state, c0 = 3 sqrt(gH): the run warns that the density varied by more
/// than 1 % and `summary.json` records the largest deviation and Mach number.
#[test]
fn a_soft_equation_of_state_warns_and_records_density_deviation_and_mach() {
    let soft = run(
        "dam_break_2d.ron",
        &[
            "resolution.dx=0.05",
            "end_time=0.3",
            "outputs=[]",
            r#"materials.0.sound_speed={"SqrtGH":3.0}"#,
        ],
        100_000,
    );
    let err = soft.stderr();
    eprintln!(
        "c0 = 3 sqrt(gH): density deviation {:.4}, Mach {:.3}",
        soft.f64("max_density_deviation"),
        soft.f64("max_mach")
    );
    assert!(
        err.contains("warning: the fluid density varied by up to"),
        "{err}"
    );
    assert!(soft.f64("max_density_deviation") > 0.01, "{}", soft.summary);
    assert!(soft.f64("max_mach") > 0.1, "{}", soft.summary);
    let usual = run(
        "dam_break_2d.ron",
        &["resolution.dx=0.05", "end_time=0.3", "outputs=[]"],
        100_000,
    );
    assert!(!usual.stderr().contains("warning"), "{}", usual.stderr());
    let d = usual.f64("max_density_deviation");
    eprintln!(
        "c0 = 20 sqrt(gH): density deviation {d:.4}, Mach {:.3}",
        usual.f64("max_mach")
    );
    assert!(
        d > 0.0 && d < 0.01,
        "c0 = 20 sqrt(gH) keeps density within 1 %: {d}"
    );
}

/// Behaviour 6: Still water 1 m deep for 20 s (dx = 0.1): kinetic energy below 1e-4 M g H, no particle
/// outside the tank, the pressure 0.1 m above the bottom within 3 % of `rho0 g (H - y)`.
#[test]
fn still_water_stays_still_for_20_s() {
    let r = run(
        "hydrostatic_2d.ron",
        &[
            "resolution.dx=0.1",
            "end_time=20.0",
            r#"outputs=[{"Csv":{"every":10.0}}]"#,
        ],
        200_000,
    );
    assert_eq!(r.code(), Some(0), "{}", r.stderr());
    let (m, g, h) = (1000.0 * 1.0 * 1.0, 9.81, 1.0);
    let ke = std::fs::read_to_string(r.out.join("probes/kinetic_energy.csv")).unwrap();
    let last = |text: &str| -> Vec<f64> {
        text.lines()
            .last()
            .unwrap()
            .split(',')
            .map(|c| c.parse().unwrap())
            .collect()
    };
    let ke = last(&ke);
    eprintln!("still water at t = 20 s: kinetic energy {:.3e} J/m", ke[1]);
    assert!((ke[0] - 20.0).abs() < 1e-9);
    assert!(ke[1] < 1e-4 * m * g * h, "kinetic energy {} J/m", ke[1]);
    for (kind, x, y) in last_csv_frame(&r.out) {
        if kind == 0 {
            assert!((0.0..=1.0).contains(&x) && y >= 0.0, "fluid at ({x}, {y})");
        }
    }
    let p = last(&std::fs::read_to_string(r.out.join("probes/p_bottom.csv")).unwrap());
    let expected = 1000.0 * g * (h - 0.1);
    eprintln!(
        "bottom pressure {:.1} Pa, hydrostatic {expected:.1} Pa",
        p[1]
    );
    assert!(
        ((p[1] - expected) / expected).abs() < 0.03,
        "bottom pressure {} Pa, hydrostatic {expected} Pa",
        p[1]
    );
}

/// Behaviour 7: Tensile instability: the Taylor-Green vortex without background pressure (its pressure
/// is negative in places). With the documented remedy, particle shifting (the shipped
/// scene's), it stays stable; without shifting either, the run itself either completes or
/// reports the instability (exit 1 with a diagnosis) and writes no NaN.
#[test]
fn negative_pressures_are_stable_with_shifting_or_reported() {
    let base = [
        "resolution.dx=0.05",
        "end_time=0.5",
        r#"equation_of_state={"Tait":{"gamma":7.0,"background":0.0}}"#,
        r#"outputs=[{"Csv":{"every":0.1}}]"#,
    ];
    let remedied = run("taylor_green_2d.ron", &base, 100_000);
    assert_eq!(remedied.code(), Some(0), "{}", remedied.stderr());
    let mut bare = base.to_vec();
    bare.push("shifting=null");
    let bare = run("taylor_green_2d.ron", &bare, 100_000);
    match bare.code() {
        Some(0) => assert_eq!(bare.summary["status"], "completed"),
        Some(1) => {
            assert_eq!(bare.summary["status"], "diverged");
            assert!(bare.stderr().contains("diverged at step"));
        }
        other => panic!("exit {other:?}: {}", bare.stderr()),
    }
    assert_no_nan_written(&bare.out);
}

/// Behaviour 8: A violent impact: a column four times taller (8 m in a 4 m tank) hits the far wall;
/// no fluid particle ends inside or behind a wall.
#[test]
fn a_column_four_times_taller_leaves_no_particle_inside_or_behind_a_wall() {
    let r = run(
        "dam_break_2d.ron",
        &[
            "resolution.dx=0.1",
            "tank.max=[4.0,9.0]",
            r#"blocks=[{"Box":{"min":[0,0],"max":[1,8]}}]"#,
            "end_time=1.0",
            r#"outputs=[{"Csv":{"every":0.5}}]"#,
        ],
        100_000,
    );
    assert_eq!(r.code(), Some(0), "{}", r.stderr());
    assert_eq!(r.summary["particles_outside_domain"], 0);
    let frame = last_csv_frame(&r.out);
    let fluid: Vec<&(u8, f64, f64)> = frame.iter().filter(|p| p.0 == 0).collect();
    assert_eq!(fluid.len(), 10 * 80);
    for (_, x, y) in fluid {
        assert!((0.0..=4.0).contains(x) && *y >= 0.0, "fluid at ({x}, {y})");
    }
}

/// Behaviour 11: The dam break 10 km from the origin gives the front of the dam break at the origin
/// within 0.1 % of the particle spacing (5e-5 m at dx = 0.05): positions are f64, 1.8e-12 m
/// apart at 1e4 m, and the round-off differences that grows into over 0.3 s measured 4.4e-6 m
/// (2026-12-16).
#[test]
fn a_scene_10_km_from_the_origin_gives_the_same_flow() {
    let front = |shift: f64| -> Vec<(f64, f64)> {
        let sets = [
            "resolution.dx=0.05".to_string(),
            "end_time=0.3".into(),
            "outputs=[]".into(),
            format!("tank.min=[{shift},{shift}]"),
            format!("tank.max=[{},{}]", shift + 4.0, shift + 3.0),
            format!(
                r#"blocks=[{{"Box":{{"min":[{shift},{shift}],"max":[{},{}]}}}}]"#,
                shift + 1.0,
                shift + 2.0
            ),
            r#"probes=[{"Front":{"every":0.01}}]"#.into(),
        ];
        let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
        let r = run("dam_break_2d.ron", &refs, 100_000);
        assert_eq!(r.code(), Some(0), "{}", r.stderr());
        std::fs::read_to_string(r.out.join("probes/front.csv"))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                let c: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
                (c[0], c[1] - shift)
            })
            .collect()
    };
    let (here, far) = (front(0.0), front(1.0e4));
    assert_eq!(here.len(), far.len());
    let worst = here
        .iter()
        .zip(&far)
        .map(|(a, b)| (a.1 - b.1).abs())
        .fold(0.0, f64::max);
    eprintln!("largest front difference 10 km from the origin: {worst:.3e} m");
    assert!(worst < 1e-3 * 0.05, "the fronts differ by up to {worst} m");
}

/// Behaviour 12: Wall-clock safety: `limits.max_steps` stops a run that would take too long, with exit 1,
/// a message and status `step-limit`; the frames written before it stay.
#[test]
fn a_step_cap_bounds_every_run() {
    let r = run(
        "dam_break_2d.ron",
        &["resolution.dx=0.05", r#"outputs=[{"Vtk":{"every":0.001}}]"#],
        50,
    );
    let err = r.stderr();
    assert_eq!(r.code(), Some(1), "{err}");
    assert!(err.contains("step limit limits.max_steps = 50"), "{err}");
    assert_eq!(r.summary["status"], "step-limit");
    assert_eq!(r.summary["steps"], 50);
    assert!(r.out.join("frames/frame_000001.vtu").exists());
}

/// Particles piled into one neighbour cell (here 400 fluid particles of a file, 0.11 dx
/// apart, so that no two are close enough to be refused when the scene is built) stop the
/// run before its first pair loop, which would grow as the square of the pile, with the
/// cell's count and where it is.
#[test]
fn a_pile_of_particles_in_one_cell_stops_the_run_before_the_pair_loop() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("pile.csv");
    let points: String = (0..400)
        .map(|k| {
            let (i, j) = (k % 20, k / 20);
            format!("{},{}\n", 3.0 + 0.0022 * i as f64, 0.5 + 0.0022 * j as f64)
        })
        .collect();
    std::fs::write(&file, points).unwrap();
    let r = run(
        "dam_break_2d.ron",
        &[
            "resolution.dx=0.02",
            &format!(
                r#"blocks=[{{"Box":{{"min":[0.0,0.0],"max":[1.0,2.0]}}}},{{"Particles":{{"file":{:?}}}}}]"#,
                file.to_str().unwrap()
            ),
            FRAMES,
        ],
        100,
    );
    let err = r.stderr();
    assert_eq!(r.code(), Some(1), "{err}");
    assert!(
        err.contains("diverged at step 0")
            && err.contains("fluid particle")
            && err.contains("particles in its neighbour cell = ")
            && err.contains("at most 32 (8 times the 4 of a lattice of spacing dx = 0.02 m"),
        "{err}"
    );
    assert_eq!(r.summary["status"], "diverged");
    let d = &r.summary["divergence"];
    assert!(d["value"].as_f64().unwrap() > 32.0, "{d}");
    assert_eq!(d["step"], 0, "{d}");
}
