//! `sph validate [--quick] --out DIR [--only CASE]...`: runs the validation suite of
//! `sph-validate` and writes `DIR/report.md` with its PNG plots. Exit code 1 when a check
//! that is not a documented known miss fails (a case that panics is such a failure).

use crate::progress::Progress;
use crate::{EXIT_BAD_INPUT, EXIT_DIVERGED, EXIT_OK, bad_input};
use clap::Args;
use sph_validate::{Case, Check, Floor, Level, Outcome};
use std::path::PathBuf;

/// Arguments of `sph validate`.
#[derive(Args, Debug, Clone)]
pub struct ValidateArgs {
    /// Coarse versions of the cases (a few minutes; what CI runs).
    #[arg(long)]
    quick: bool,
    /// Folder of report.md and the plots.
    #[arg(long)]
    out: PathBuf,
    /// Run only this case (repeatable).
    #[arg(long = "only", value_name = "CASE")]
    only: Vec<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

/// Runs the command.
pub fn validate(args: &ValidateArgs) -> u8 {
    let all = sph_validate::cases();
    let known: Vec<&str> = all.iter().map(|c| c.name).collect();
    if let Some(bad) = args.only.iter().find(|n| !known.contains(&n.as_str())) {
        return bad_input(format!(
            "--only {bad}: no such case; the cases are {}",
            known.join(", ")
        ));
    }
    if let Some(n) = args.threads {
        if n == 0 {
            return bad_input("--threads 0: give at least 1");
        }
        // Fails only when the pool already exists, which it does not in this process.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global();
    }
    let level = if args.quick {
        Level::Quick
    } else {
        Level::Full
    };
    let chosen: Vec<Case> = all
        .into_iter()
        .filter(|c| args.only.is_empty() || args.only.iter().any(|n| n == c.name))
        .collect();
    let mut results = Vec::new();
    // A case that panics is reported as a failed check with its message, not by the hook.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut progress = Progress::bar_only(chosen.len());
    for (i, case) in chosen.iter().enumerate() {
        progress.println(&format!("[{}/{}] {} ...", i + 1, chosen.len(), case.name));
        let start = std::time::Instant::now();
        let run = case.run;
        let outcome = std::panic::catch_unwind(move || run(level)).unwrap_or_else(|panic| {
            let message = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "a panic".into());
            crashed(case.name, &message, start.elapsed().as_secs_f64())
        });
        let passed = outcome.checks.iter().filter(|c| c.passed()).count();
        progress.println(&format!(
            "[{}/{}] {}: {} of {} checks passed in {:.0} s",
            i + 1,
            chosen.len(),
            case.name,
            passed,
            outcome.checks.len(),
            start.elapsed().as_secs_f64()
        ));
        for c in outcome.checks.iter().filter(|c| !c.passed()) {
            progress.println(&format!("    {}", sph_validate::report::line(c)));
        }
        results.push((*case, outcome));
        progress.count(i + 1, "cases");
    }
    progress.finish();
    std::panic::set_hook(hook);
    let mut command = String::from("sph validate");
    if args.quick {
        command.push_str(" --quick");
    }
    for n in &args.only {
        command.push_str(&format!(" --only {n}"));
    }
    match sph_validate::report::write(&args.out, level, &results, &command) {
        Ok(0) => {
            eprintln!("report: {}", args.out.join("report.md").display());
            EXIT_OK
        }
        Ok(failed) => {
            eprintln!(
                "{failed} checks failed; report: {}",
                args.out.join("report.md").display()
            );
            EXIT_DIVERGED
        }
        Err(e) => {
            eprintln!("error: writing the report into {}: {e}", args.out.display());
            EXIT_BAD_INPUT
        }
    }
}

/// The outcome of a case that panicked: one failed check carrying the message.
fn crashed(case: &'static str, message: &str, wall_seconds: f64) -> Outcome {
    Outcome {
        checks: vec![Check {
            case,
            method: "-".into(),
            metric: format!("the case ran to its end (it stopped: {message})"),
            value: 0.0,
            floor: Floor::Above(0.0),
            unit: "",
            known_miss: None,
            wall_seconds,
        }],
        plots: vec![],
    }
}
