//! The validation report: `report.md` (a table of every check: case, method, metric, value,
//! floor, pass or fail, wall time; then the known misses with their reasons) and one PNG per
//! plot, drawn with `plotters` and the DejaVu Sans font shipped in `assets/fonts`
//! ([`sph_io::picture::register_font`]).

use crate::{Case, Check, Floor, Level, Outcome, Plot, Style};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// A check on one line: case, method, metric, value, floor, verdict.
pub fn line(c: &Check) -> String {
    format!(
        "{} | {} | {} | {} | {} | {}",
        c.case,
        c.method,
        c.metric,
        value(c.value, c.unit),
        floor(c),
        verdict(c)
    )
}

fn value(v: f64, unit: &str) -> String {
    let digits = if v != 0.0 && v.abs() < 0.01 { 4 } else { 2 };
    let number = if v.abs() >= 1e5 {
        format!("{v:.3e}")
    } else {
        format!("{v:.digits$}")
    };
    if unit.is_empty() {
        number
    } else {
        format!("{number} {unit}")
    }
}

fn floor(c: &Check) -> String {
    match c.floor {
        Floor::Below(f) => format!("< {}", value(f, c.unit)),
        Floor::Above(f) => format!("> {}", value(f, c.unit)),
    }
}

fn verdict(c: &Check) -> &'static str {
    match (c.passed(), c.known_miss.is_some()) {
        (true, _) => "pass",
        (false, false) => "**fail**",
        (false, true) => "fail (known)",
    }
}

/// Whether every check that is not a known miss passed.
pub fn all_passed(results: &[(Case, Outcome)]) -> bool {
    results
        .iter()
        .flat_map(|(_, o)| &o.checks)
        .all(|c| c.passed() || c.known_miss.is_some())
}

/// Writes `dir/report.md` and the plots; returns the number of checks that failed without
/// being known misses.
pub fn write(
    dir: &Path,
    level: Level,
    results: &[(Case, Outcome)],
    command: &str,
) -> io::Result<usize> {
    std::fs::create_dir_all(dir)?;
    let mut md = String::new();
    let checks: Vec<&Check> = results.iter().flat_map(|(_, o)| &o.checks).collect();
    let failed = checks
        .iter()
        .filter(|c| !c.passed() && c.known_miss.is_none())
        .count();
    let known = checks
        .iter()
        .filter(|c| !c.passed() && c.known_miss.is_some())
        .count();
    let total: f64 = results
        .iter()
        .map(|(_, o)| {
            let mut runs: Vec<f64> = o.checks.iter().map(|c| c.wall_seconds).collect();
            runs.dedup();
            runs.iter().sum::<f64>()
        })
        .sum();
    let _ = writeln!(md, "# Validation report\n");
    let _ = writeln!(
        md,
        "`{command}` ({} level): {} checks, {} passed, {failed} failed, {known} known misses; \
         about {:.0} s of runs.\n",
        match level {
            Level::Quick => "quick",
            Level::Full => "full",
        },
        checks.len(),
        checks.iter().filter(|c| c.passed()).count(),
        total
    );
    let _ = writeln!(
        md,
        "| case | method | metric | value | floor | result | wall s |\n|---|---|---|---|---|---|---|"
    );
    for c in &checks {
        let _ = writeln!(md, "| {} | {:.1} |", line(c), c.wall_seconds);
    }
    let misses: Vec<&&Check> = checks
        .iter()
        .filter(|c| !c.passed() && c.known_miss.is_some())
        .collect();
    if !misses.is_empty() {
        let _ = writeln!(md, "\n## Known misses\n");
        for c in misses {
            let _ = writeln!(
                md,
                "- {} ({}), {}: {} against {}: {}.",
                c.case,
                c.method,
                c.metric,
                value(c.value, c.unit),
                floor(c),
                c.known_miss.unwrap_or_default()
            );
        }
    }
    let _ = writeln!(md, "\n## Cases\n");
    for (case, outcome) in results {
        let _ = writeln!(md, "### {}\n\n{}\n", case.name, case.description);
        for plot in &outcome.plots {
            draw(&dir.join(&plot.file), plot).map_err(io::Error::other)?;
            let _ = writeln!(md, "![{}]({})\n", plot.title, plot.file);
        }
    }
    sph_io::atomic::write_atomic(&dir.join("report.md"), md.as_bytes())?;
    Ok(failed)
}

/// A curve ready to draw: its index (colour), the curve, its finite points.
type Drawn<'a> = (usize, &'a crate::Curve, Vec<(f64, f64)>);

/// Draws one plot as a PNG.
pub fn draw(path: &Path, plot: &Plot) -> Result<(), String> {
    // Registering again replaces the same font; plotters keeps it for the process.
    sph_io::picture::register_font()?;
    let y_of = |y: f64| if plot.log_y { y.log10() } else { y };
    let curves: Vec<Drawn> = plot
        .curves
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let pts = c
                .points
                .iter()
                .map(|(x, y)| (*x, y_of(*y)))
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            (i, c, pts)
        })
        .collect();
    let all = curves.iter().flat_map(|(_, _, p)| p.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in all {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |a: f64, b: f64| {
        let d = if b > a { 0.05 * (b - a) } else { 0.5 };
        (a - d, b + d)
    };
    let (x0, x1) = pad(x0, x1);
    let (y0, y1) = pad(y0, y1);
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let root = BitMapBackend::new(path, (960, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(&plot.title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    let y_label = if plot.log_y {
        format!("log10 {}", plot.y_label)
    } else {
        plot.y_label.clone()
    };
    chart
        .configure_mesh()
        .x_desc(plot.x_label.as_str())
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| err(&e))?;
    for (i, curve, pts) in curves {
        let color = Palette99::pick(i).to_rgba();
        match curve.style {
            Style::Line => chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(|e| err(&e))?
                .label(curve.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color)),
            Style::Markers => chart
                .draw_series(pts.into_iter().map(|p| Circle::new(p, 4, color.filled())))
                .map_err(|e| err(&e))?
                .label(curve.label.as_str())
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled())),
        };
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Curve;

    #[test]
    fn a_plot_is_a_png() {
        let dir = std::env::temp_dir().join(format!("sph-validate-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.png");
        let plot = Plot {
            file: "p.png".into(),
            title: "decay".into(),
            x_label: "t".into(),
            y_label: "v".into(),
            curves: vec![
                Curve::line(
                    "exact",
                    (0..10).map(|i| (i as f64, (-(i as f64)).exp())).collect(),
                ),
                Curve::markers("samples", vec![(1.0, 0.3), (2.0, f64::NAN)]),
            ],
            log_y: true,
        };
        draw(&path, &plot).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_check_reads_as_a_table_row() {
        let c = Check {
            case: "c",
            method: "m".into(),
            metric: "err".into(),
            value: 1.234,
            floor: Floor::Below(2.0),
            unit: "%",
            known_miss: None,
            wall_seconds: 1.0,
        };
        assert_eq!(line(&c), "c | m | err | 1.23 % | < 2.00 % | pass");
        let miss = Check {
            value: 3.0,
            ..c.clone()
        };
        assert!(line(&miss).ends_with("**fail**"));
        assert!(line(&miss.known_miss("why")).ends_with("fail (known)"));
    }
}
