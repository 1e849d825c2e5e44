//! Lid-driven cavity at Re = 100 (`scenes/lid_driven_cavity_2d.ron`): whether the run reaches a
//! steady state (kinetic energy changing by less than 1 % over its last 2 s; a known miss at
//! the quick level's dx = 0.05, where round-off alone moves that figure by several per cent) and the centre-line
//! probes show the primary vortex turning with the lid: fluid moves with the lid near the top,
//! returns below the centre, rises near the left wall and sinks near the right. The
//! centre-line profiles are drawn against Ghia, Ghia & Shin 1982 (Re = 100) for the eye; the
//! case's floor is a steady run with its probes written.

use super::percent;
use crate::support::{reference, scene, series};
use crate::{Check, Curve, Floor, Level, Outcome, Plot, timed};

/// The case.
pub fn run(level: Level) -> Outcome {
    let (dx, end) = level.pick((0.05, 15.0), (0.025, 15.0));
    let scene = scene(
        "lid_driven_cavity_2d.ron",
        &[&format!("resolution.dx={dx}"), &format!("end_time={end}")],
    );
    let ((_, log), wall_seconds) = timed(|| crate::support::run(&scene));
    let ke = series(&log, "kinetic_energy");
    let last = ke.last().expect("samples");
    let before = ke
        .iter()
        .rev()
        .find(|r| r[0] <= last[0] - 2.0 + 1e-9)
        .expect("samples 2 s before the end");
    let change = (last[1] - before[1]).abs() / last[1];
    let u = series(&log, "u_vertical_centreline")
        .last()
        .expect("samples");
    let v = series(&log, "v_horizontal_centreline")
        .last()
        .expect("samples");
    // Points i = 0..=20 at y (or x) = i / 20; each has (u, v) columns after t.
    let u_at = |i: usize| u[1 + 2 * i];
    let v_at = |i: usize| v[2 + 2 * i];
    let method = format!("Sliding lid, GeneralizedWall, dx = {dx}");
    let check = |metric: &str, value: f64, floor: Floor, unit| Check {
        case: "lid_driven_cavity",
        method: method.clone(),
        metric: metric.into(),
        value,
        floor,
        unit,
        known_miss: None,
        wall_seconds,
    };
    let mut steady = check(
        "kinetic-energy change over the last 2 s",
        percent(change),
        Floor::Below(1.0),
        "%",
    );
    if dx > 0.04 {
        steady = steady.known_miss(
            "at dx = 0.05 the flow is not steady to 1 %: its kinetic energy wanders by 4 to 9 % over the last 4 s, and the change over the last 2 s is 0.43 %, 2.98 % or 2.46 % for the same scene with the density changed by 1e-13 of itself or with the pass's new summation order (measured 2026-12-16)",
        );
    }
    let ghia_u = reference("ghia_1982_re100_u.csv", "y", "u");
    let ghia_v = reference("ghia_1982_re100_v.csv", "x", "v");
    let samples = |f: &dyn Fn(usize) -> f64| (0..=20).map(|i| (i as f64 / 20.0, f(i))).collect();
    Outcome {
        checks: vec![
            steady,
            check(
                "u(0.5, 0.95) (with the lid)",
                u_at(19),
                Floor::Above(0.2),
                "",
            ),
            check("u(0.5, 0.3) (return flow)", u_at(6), Floor::Below(0.0), ""),
            check("v(0.2, 0.5) (rising)", v_at(4), Floor::Above(0.0), ""),
            check("v(0.8, 0.5) (sinking)", v_at(16), Floor::Below(0.0), ""),
        ],
        plots: vec![
            Plot {
                file: "cavity_u_centreline.png".into(),
                title: format!("Cavity, Re = 100, u along x = 0.5, {method}"),
                x_label: "y (m)".into(),
                y_label: "u (m/s)".into(),
                curves: vec![
                    Curve::markers("Ghia et al. 1982", ghia_u),
                    Curve::line("sph", samples(&u_at)),
                ],
                log_y: false,
            },
            Plot {
                file: "cavity_v_centreline.png".into(),
                title: format!("Cavity, Re = 100, v along y = 0.5, {method}"),
                x_label: "x (m)".into(),
                y_label: "v (m/s)".into(),
                curves: vec![
                    Curve::markers("Ghia et al. 1982", ghia_v),
                    Curve::line("sph", samples(&v_at)),
                ],
                log_y: false,
            },
        ],
    }
}
