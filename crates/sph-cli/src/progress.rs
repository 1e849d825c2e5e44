//! Progress of a long command: an indicatif bar on a terminal (simulated time and steps of a
//! run, or items done, and the ETA), plain log lines every 10 % elsewhere, nothing with
//! `--quiet`.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::Instant;

/// Reports progress of a run towards `end` seconds of simulated time.
pub enum Progress {
    /// A terminal bar.
    Bar(ProgressBar, f64),
    /// Plain lines.
    Lines { end: f64, next: f64, start: Instant },
    /// Nothing.
    Quiet,
}

const TICKS: u64 = 1000;

impl Progress {
    /// Chooses the form for the current stderr.
    pub fn new(end: f64, quiet: bool) -> Self {
        if quiet {
            Progress::Quiet
        } else if std::io::stderr().is_terminal() {
            let bar = ProgressBar::with_draw_target(Some(TICKS), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:40} {percent:>3}% {msg} [{elapsed_precise}, ETA {eta_precise}]",
                )
                .expect("valid template"),
            );
            Progress::Bar(bar, end)
        } else {
            Progress::Lines {
                end,
                next: 0.1,
                start: Instant::now(),
            }
        }
    }

    /// Progress over `total` items (frames, runs): `count(done)` after each.
    pub fn counting(total: usize, quiet: bool) -> Self {
        Progress::new(total.max(1) as f64, quiet)
    }

    /// A bar over `total` items on a terminal, nothing elsewhere (for commands that print
    /// their own line per item).
    pub fn bar_only(total: usize) -> Self {
        if std::io::stderr().is_terminal() {
            Progress::counting(total, false)
        } else {
            Progress::Quiet
        }
    }

    /// Prints a line above the bar (or plainly without one).
    pub fn println(&self, line: &str) {
        match self {
            Progress::Bar(bar, _) => bar.println(line),
            _ => eprintln!("{line}"),
        }
    }

    /// Called after each item of a [`Self::counting`] progress.
    pub fn count(&mut self, done: usize, noun: &str) {
        let done_f = done as f64;
        match self {
            Progress::Bar(bar, end) => {
                bar.set_position(((done_f / *end) * TICKS as f64) as u64);
                bar.set_message(format!("{done} of {end} {noun}"));
            }
            Progress::Lines { end, next, start } => {
                if done_f >= *next * *end * (1.0 - 1e-9) {
                    eprintln!(
                        "{done} of {end} {noun} ({:.0} %), {:.1} s elapsed",
                        100.0 * done_f / *end,
                        start.elapsed().as_secs_f64()
                    );
                    *next = ((done_f / *end) * 10.0).floor() / 10.0 + 0.1;
                }
            }
            Progress::Quiet => {}
        }
    }

    /// Called after each step.
    pub fn update(&mut self, time: f64, steps: u64) {
        match self {
            Progress::Bar(bar, end) => {
                bar.set_position(((time / *end) * TICKS as f64) as u64);
                bar.set_message(format!("t = {time:.4} s, {steps} steps"));
            }
            Progress::Lines { end, next, start } => {
                if time >= *next * *end * (1.0 - 1e-9) {
                    eprintln!(
                        "t = {time:.4} s of {end} s ({:.0} %), {steps} steps, {:.1} s elapsed",
                        100.0 * time / *end,
                        start.elapsed().as_secs_f64()
                    );
                    *next = ((time / *end) * 10.0).floor() / 10.0 + 0.1;
                }
            }
            Progress::Quiet => {}
        }
    }

    /// Ends the bar.
    pub fn finish(&self) {
        if let Progress::Bar(bar, _) = self {
            bar.finish();
        }
    }
}
