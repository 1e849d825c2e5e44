//! `sph sweep SCENE --vary PATH=V1,V2,... [--vary ...] --out DIR [--jobs N]`: runs the
//! cartesian product of the overrides, each as its own `sph run` process (so that its wall
//! time and peak memory are its own), and records for each run its cost (wall seconds, steps,
//! particle-steps per second, bytes per particle, peak memory) and its accuracy (the error of
//! its validation metric, [`sph_validate::metrics`]) in `DIR/sweep.csv`, rewritten after every
//! run. `DIR/pareto.png` plots error against wall time (log-log) with the Pareto front; for a
//! sweep over `resolution.dx` alone the observed convergence order is fitted and printed. A
//! run that diverges or is refused is a row with its diagnosis.

use crate::progress::Progress;
use crate::{EXIT_DIVERGED, EXIT_OK, SceneArgs, bad_input};
use clap::Args;
use sph_validate::{Curve, Plot};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

/// Arguments of `sph sweep`.
#[derive(Args, Debug, Clone)]
pub struct SweepArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// A field and its values: PATH=V1,V2,... (repeatable; the sweep runs every combination).
    #[arg(long = "vary", value_name = "PATH=V1,V2,...", required = true)]
    vary: Vec<String>,
    /// The folder of sweep.csv, pareto.png and runs/NNN.
    #[arg(long)]
    out: PathBuf,
    /// Runs at a time (each gets cores / jobs threads).
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Simulated time to stop every run at, instead of the scene's end_time (s).
    #[arg(long)]
    end: Option<f64>,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
}

/// One varied field and its values (as `--set` writes them).
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The dotted path.
    pub path: String,
    /// The values.
    pub values: Vec<String>,
}

/// Splits `PATH=V1,V2,...` at the commas outside brackets, braces and quotes, so that
/// values may be lists or models: `boundaries=[{"A":{}}],[{"B":{}}]`.
pub fn parse_axis(text: &str) -> Result<Axis, String> {
    let (path, values) = text
        .split_once('=')
        .ok_or_else(|| format!("--vary {text}: expected PATH=V1,V2,..."))?;
    let (mut depth, mut quoted, mut start) = (0i32, false, 0usize);
    let mut out = Vec::new();
    for (i, c) in values.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '[' | '{' | '(' if !quoted => depth += 1,
            ']' | '}' | ')' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                out.push(values[start..i].trim().to_string());
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(values[start..].trim().to_string());
    if path.trim().is_empty() || out.iter().any(String::is_empty) || depth != 0 || quoted {
        return Err(format!(
            "--vary {text}: expected PATH=V1,V2,... with non-empty values and balanced brackets"
        ));
    }
    Ok(Axis {
        path: path.trim().to_string(),
        values: out,
    })
}

/// Every combination of the axes' values, the first axis slowest.
pub fn combinations(axes: &[Axis]) -> Vec<Vec<String>> {
    axes.iter().fold(vec![vec![]], |acc, axis| {
        acc.iter()
            .flat_map(|prefix| {
                axis.values.iter().map(move |v| {
                    let mut c = prefix.clone();
                    c.push(v.clone());
                    c
                })
            })
            .collect()
    })
}

/// The record of one run.
#[derive(Clone, Debug, Default)]
struct Row {
    values: Vec<String>,
    status: String,
    fluid_particles: u64,
    steps: u64,
    wall_seconds: f64,
    particle_steps_per_second: f64,
    bytes_per_particle: f64,
    heap_bytes_per_particle: Option<f64>,
    peak_memory_mib: Option<f64>,
    metric: String,
    error: Option<f64>,
    diagnosis: String,
}

/// A CSV cell: quoted when it holds a comma or a quote.
fn cell(s: &str) -> String {
    if s.contains(',') || s.contains('"') || s.contains('\n') {
        format!("\"{}\"", s.replace('"', "\"\"").replace('\n', " "))
    } else {
        s.to_string()
    }
}

fn csv(axes: &[Axis], rows: &[Option<Row>]) -> String {
    let mut text = String::from("run");
    for a in axes {
        text.push(',');
        text.push_str(&cell(&a.path));
    }
    text.push_str(",status,fluid_particles,steps,wall_seconds,particle_steps_per_second,bytes_per_particle,heap_bytes_per_particle,peak_memory_mib,metric,error,diagnosis\n");
    for (i, row) in rows.iter().enumerate() {
        let Some(r) = row else { continue };
        let _ = write!(text, "{i:03}");
        for v in &r.values {
            let _ = write!(text, ",{}", cell(v));
        }
        let opt = |x: Option<f64>| x.map_or(String::new(), |x| format!("{x:.6e}"));
        let _ = writeln!(
            text,
            ",{},{},{},{:.3},{:.4e},{:.1},{},{},{},{},{}",
            r.status,
            r.fluid_particles,
            r.steps,
            r.wall_seconds,
            r.particle_steps_per_second,
            r.bytes_per_particle,
            r.heap_bytes_per_particle
                .map_or(String::new(), |b| format!("{b:.1}")),
            r.peak_memory_mib
                .map_or(String::new(), |m| format!("{m:.1}")),
            cell(&r.metric),
            opt(r.error),
            cell(&r.diagnosis)
        );
    }
    text
}

/// Runs one combination as `sph run` and reads its summary and probes.
fn run_one(args: &SweepArgs, axes: &[Axis], values: &[String], dir: &Path, threads: usize) -> Row {
    let mut cmd = Command::new(std::env::current_exe().expect("the running command"));
    cmd.arg("run")
        .arg(&args.scene.scene)
        .arg("--out")
        .arg(dir)
        .args(["--quiet", "--overwrite", "--threads", &threads.to_string()]);
    if let Some(end) = args.end {
        cmd.args(["--end", &end.to_string()]);
    }
    for s in &args.scene.set {
        cmd.args(["--set", s]);
    }
    for (a, v) in axes.iter().zip(values) {
        cmd.args(["--set", &format!("{}={v}", a.path)]);
    }
    let mut row = Row {
        values: values.to_vec(),
        ..Row::default()
    };
    let output = match cmd.output() {
        Ok(o) => o,
        Err(e) => {
            row.status = "not-run".into();
            row.diagnosis = format!("cannot start sph run: {e}");
            return row;
        }
    };
    let stderr = String::from_utf8_lossy(&output.stderr).trim().to_string();
    let summary = std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
    let Some(s) = summary else {
        row.status = "refused".into();
        row.diagnosis = stderr;
        return row;
    };
    row.status = s["status"].as_str().unwrap_or("unknown").to_string();
    row.fluid_particles = s["fluid_particles"].as_u64().unwrap_or(0);
    row.steps = s["steps"].as_u64().unwrap_or(0);
    row.wall_seconds = s["wall_seconds"].as_f64().unwrap_or(0.0);
    row.particle_steps_per_second = s["particle_steps_per_second"].as_f64().unwrap_or(0.0);
    row.bytes_per_particle = s["bytes_per_particle"].as_f64().unwrap_or(0.0);
    row.heap_bytes_per_particle = s["heap_bytes_per_particle"].as_f64();
    row.peak_memory_mib = s["peak_memory_bytes"]
        .as_f64()
        .map(|b| b / (1024.0 * 1024.0));
    if row.status != "completed" {
        row.diagnosis = s["divergence"]["message"]
            .as_str()
            .map_or(stderr, str::to_string);
        return row;
    }
    let stem = args
        .scene
        .scene
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or_default();
    match sph_validate::metrics::read_probes(dir)
        .and_then(|log| sph_validate::metrics::accuracy(stem, &log))
    {
        Ok(a) => {
            row.metric = a.metric;
            row.error = Some(a.error);
        }
        Err(e) => row.diagnosis = e,
    }
    row
}

/// The indices of the rows on the Pareto front: no other run is both faster and more accurate.
fn pareto_front(points: &[(usize, f64, f64)]) -> Vec<usize> {
    let mut sorted: Vec<&(usize, f64, f64)> = points.iter().collect();
    sorted.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.2.total_cmp(&b.2)));
    let mut best = f64::INFINITY;
    let mut front = Vec::new();
    for &&(i, _, e) in &sorted {
        if e < best {
            best = e;
            front.push(i);
        }
    }
    front
}

/// Least-squares slope of `ln error` against `ln dx`: the observed order of convergence.
pub fn convergence_order(points: &[(f64, f64)]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(dx, e)| *dx > 0.0 && *e > 0.0)
        .map(|(dx, e)| (dx.ln(), e.ln()))
        .collect();
    sph_validate::slope(&pts)
}

fn label(axes: &[Axis], values: &[String]) -> String {
    axes.iter()
        .zip(values)
        .map(|(a, v)| format!("{}={v}", a.path))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Runs the sweep; see the module documentation.
pub fn sweep(args: &SweepArgs) -> u8 {
    match sweep_all(args) {
        Ok(code) => code,
        Err(e) => bad_input(e),
    }
}

fn sweep_all(args: &SweepArgs) -> Result<u8, String> {
    let axes = args
        .vary
        .iter()
        .map(|v| parse_axis(v))
        .collect::<Result<Vec<_>, _>>()?;
    if args.jobs == 0 {
        return Err("--jobs 0: expected at least 1 run at a time".into());
    }
    // Every combination must make a valid scene before anything runs.
    let registry = crate::default_registry();
    let runs = combinations(&axes);
    for values in &runs {
        let mut sets = args.scene.set.clone();
        sets.extend(
            axes.iter()
                .zip(values)
                .map(|(a, v)| format!("{}={v}", a.path)),
        );
        sph_scene::load(&args.scene.scene, &registry, &sets)
            .map_err(|e| format!("the run {}: {e}", label(&axes, values)))?;
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = (cores / args.jobs).max(1);
    std::fs::create_dir_all(&args.out)
        .map_err(|e| format!("cannot create {}: {e}", args.out.display()))?;
    let rows: Mutex<Vec<Option<Row>>> = Mutex::new(vec![None; runs.len()]);
    let next = Mutex::new(0usize);
    let progress = Mutex::new(Progress::counting(runs.len(), args.quiet));
    let write_error: Mutex<Option<String>> = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..args.jobs.min(runs.len()) {
            scope.spawn(|| {
                loop {
                    let i = {
                        let mut n = next.lock().expect("no panic holds it");
                        let i = *n;
                        *n += 1;
                        i
                    };
                    if i >= runs.len() {
                        return;
                    }
                    let dir = args.out.join(format!("runs/{i:03}"));
                    let row = run_one(args, &axes, &runs[i], &dir, threads);
                    let line = format!(
                        "run {i:03} {}: {}, {:.1} s{}",
                        label(&axes, &runs[i]),
                        row.status,
                        row.wall_seconds,
                        row.error
                            .map_or(String::new(), |e| format!(", error {:.3} %", 100.0 * e))
                    );
                    let mut all = rows.lock().expect("no panic holds it");
                    all[i] = Some(row);
                    let path = args.out.join("sweep.csv");
                    if let Err(e) = sph_io::atomic::write_atomic(&path, csv(&axes, &all).as_bytes())
                    {
                        *write_error.lock().expect("no panic holds it") =
                            Some(format!("cannot write {}: {e}", path.display()));
                    }
                    let done = all.iter().filter(|r| r.is_some()).count();
                    drop(all);
                    let mut p = progress.lock().expect("no panic holds it");
                    if !args.quiet {
                        p.println(&line);
                    }
                    p.count(done, "runs");
                }
            });
        }
    });
    progress.into_inner().expect("no panic holds it").finish();
    if let Some(e) = write_error.into_inner().expect("no panic holds it") {
        return Err(e);
    }
    let rows: Vec<Row> = rows
        .into_inner()
        .expect("no panic holds it")
        .into_iter()
        .flatten()
        .collect();
    let measured: Vec<(usize, f64, f64)> = rows
        .iter()
        .enumerate()
        .filter_map(|(i, r)| r.error.map(|e| (i, r.wall_seconds, e)))
        .filter(|(_, w, e)| *w > 0.0 && *e > 0.0)
        .collect();
    let front = pareto_front(&measured);
    if !measured.is_empty() {
        let point = |i: usize| {
            let r = &rows[i];
            (r.wall_seconds.log10(), r.error.unwrap_or(f64::NAN) * 100.0)
        };
        let mut curves = vec![Curve::line(
            "Pareto front",
            front.iter().map(|&i| point(i)).collect(),
        )];
        for (i, ..) in &measured {
            curves.push(Curve::markers(
                format!("{i:03} {}", label(&axes, &rows[*i].values)),
                vec![point(*i)],
            ));
        }
        let plot = Plot {
            file: "pareto.png".into(),
            title: format!("sph sweep {}", args.scene.scene.display()),
            x_label: "log10 wall seconds".into(),
            y_label: format!("error (%): {}", rows[measured[0].0].metric),
            curves,
            log_y: true,
        };
        sph_validate::report::draw(&args.out.join("pareto.png"), &plot)?;
    }
    if !args.quiet {
        for &i in &front {
            eprintln!(
                "Pareto front: run {i:03} {} ({:.1} s, error {:.3} %)",
                label(&axes, &rows[i].values),
                rows[i].wall_seconds,
                100.0 * rows[i].error.unwrap_or(f64::NAN)
            );
        }
    }
    if axes.len() == 1 && axes[0].path == "resolution.dx" {
        let points: Vec<(f64, f64)> = rows
            .iter()
            .filter_map(|r| Some((r.values[0].parse::<f64>().ok()?, r.error?)))
            .collect();
        let text = match convergence_order(&points) {
            Some(p) => format!(
                "observed convergence order {p:.2} (error ~ dx^p, least squares over {} resolutions)\n",
                points.len()
            ),
            None => "observed convergence order: fewer than two resolutions with an error\n".into(),
        };
        eprint!("{text}");
        std::fs::write(args.out.join("convergence.txt"), &text)
            .map_err(|e| format!("cannot write convergence.txt: {e}"))?;
    }
    let failed = rows.iter().filter(|r| r.status != "completed").count();
    if !args.quiet {
        eprintln!(
            "{} runs, {failed} not completed; {}",
            rows.len(),
            args.out.join("sweep.csv").display()
        );
    }
    Ok(if failed > 0 { EXIT_DIVERGED } else { EXIT_OK })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_split_at_top_level_commas_only() {
        let a = parse_axis(r#"boundaries=[{"A":{}}],[{"B":{"x":[1,2]}}]"#).unwrap();
        assert_eq!(a.path, "boundaries");
        assert_eq!(a.values, vec![r#"[{"A":{}}]"#, r#"[{"B":{"x":[1,2]}}]"#]);
        assert!(parse_axis("dx").is_err());
        assert!(parse_axis("dx=0.1,,0.2").is_err());
        assert!(parse_axis("dx=[0.1").is_err());
    }

    #[test]
    fn combinations_are_the_cartesian_product() {
        let axes = [parse_axis("a=1,2").unwrap(), parse_axis("b=x,y,z").unwrap()];
        let c = combinations(&axes);
        assert_eq!(c.len(), 6);
        assert_eq!(c[0], vec!["1", "x"]);
        assert_eq!(c[5], vec!["2", "z"]);
    }

    #[test]
    fn the_pareto_front_keeps_runs_nothing_beats() {
        // (index, seconds, error): 1 is beaten by 0 (slower and less accurate).
        let pts = [(0, 1.0, 0.1), (1, 2.0, 0.2), (2, 3.0, 0.05), (3, 0.5, 0.3)];
        assert_eq!(pareto_front(&pts), vec![3, 0, 2]);
    }

    #[test]
    fn the_order_of_a_power_law_is_recovered() {
        let pts: Vec<(f64, f64)> = [0.1, 0.05, 0.025]
            .iter()
            .map(|dx| (*dx, 3.0 * dx * dx))
            .collect();
        assert!((convergence_order(&pts).unwrap() - 2.0).abs() < 1e-12);
    }
}
