//! `sph sweep`: a small sweep end to end, its CSV (cost and accuracy per run, a diverged run
//! as a row with its diagnosis), the Pareto plot and the convergence order.

use std::path::PathBuf;
use std::process::Command;

fn taylor_green() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/taylor_green_2d.ron")
}

/// The rows of a CSV with a quoted-field-aware split.
fn rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .map(|l| {
            let (mut cells, mut cur, mut quoted) = (vec![], String::new(), false);
            for c in l.chars() {
                match c {
                    '"' => quoted = !quoted,
                    ',' if !quoted => cells.push(std::mem::take(&mut cur)),
                    _ => cur.push(c),
                }
            }
            cells.push(cur);
            cells
        })
        .collect()
}

#[test]
fn a_sweep_records_cost_and_accuracy_of_every_combination() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sweep");
    let o = Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(["sweep", taylor_green().to_str().unwrap()])
        .args(["--vary", "resolution.dx=0.05,0.04"])
        .args([
            "--vary",
            r#"time_step={"Adaptive":{"safety":0.2}},{"Fixed":{"dt":0.02}}"#,
        ])
        .args([
            "--out",
            out.to_str().unwrap(),
            "--end",
            "0.35",
            "--jobs",
            "2",
        ])
        .args(["--set", "outputs=[]"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "two runs diverge: {err}");
    assert!(err.contains("4 of 4 runs"), "{err}");
    let table = rows(&std::fs::read_to_string(out.join("sweep.csv")).unwrap());
    let header = &table[0];
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(header[1], "resolution.dx");
    assert_eq!(header[2], "time_step");
    assert_eq!(table.len(), 5, "a row per run");
    for row in &table[1..] {
        let fixed = row[2].contains("Fixed");
        if fixed {
            assert_eq!(row[col("status")], "diverged", "{row:?}");
            let d = &row[col("diagnosis")];
            assert!(
                d.contains("step") && d.contains("particle") && d.contains("|v|"),
                "{d}"
            );
            assert!(row[col("error")].is_empty());
        } else {
            assert_eq!(row[col("status")], "completed", "{row:?}");
            let e: f64 = row[col("error")].parse().unwrap();
            assert!(e.is_finite() && e > 0.0);
            assert!(row[col("metric")].starts_with("kinetic-energy decay-rate error"));
            assert!(row[col("wall_seconds")].parse::<f64>().unwrap() > 0.0);
            assert!(
                row[col("particle_steps_per_second")]
                    .parse::<f64>()
                    .unwrap()
                    > 0.0
            );
            let bytes: f64 = row[col("bytes_per_particle")].parse().unwrap();
            assert!(bytes > 50.0);
            // Measured by the allocator: the components and arrays, and more.
            let heap: f64 = row[col("heap_bytes_per_particle")].parse().unwrap();
            assert!(heap > bytes, "{heap} {bytes}");
            assert!(row[col("peak_memory_mib")].parse::<f64>().unwrap() > 1.0);
        }
        let n: u64 = row[col("fluid_particles")].parse().unwrap();
        assert_eq!(n, if row[1] == "0.05" { 400 } else { 625 });
    }
    assert!(out.join("pareto.png").exists());
    assert!(err.contains("Pareto front: run"), "{err}");
}

#[test]
fn a_resolution_sweep_prints_the_observed_convergence_order() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sweep");
    let o = Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(["sweep", taylor_green().to_str().unwrap()])
        .args(["--vary", "resolution.dx=0.05,0.04"])
        .args(["--out", out.to_str().unwrap(), "--end", "0.35", "--quiet"])
        .args(["--set", "outputs=[]"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    let text = std::fs::read_to_string(out.join("convergence.txt")).unwrap();
    assert!(
        err.contains(&text) && text.starts_with("observed convergence order"),
        "{err}"
    );
    let p: f64 = text.split_whitespace().nth(3).unwrap().parse().unwrap();
    assert!(p.is_finite(), "{text}");
}

#[test]
fn a_combination_that_makes_a_bad_scene_is_refused_before_any_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sweep");
    let o = Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(["sweep", taylor_green().to_str().unwrap()])
        .args(["--vary", "resolution.dx=0.05,-1"])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("resolution.dx=-1"), "{err}");
    assert!(!out.exists());
}
