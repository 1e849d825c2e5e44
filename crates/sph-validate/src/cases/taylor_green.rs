//! The Taylor-Green vortex at Re = 100 (`scenes/taylor_green_2d.ron`, doubly periodic): the
//! largest speed decays as `exp(-8 pi^2 t / Re)` (Taylor & Green 1937). The decay rate
//! fitted to `ln max|v|` over `t` in [0.1, 1] s must be within 5 % of `8 pi^2 / Re` at
//! 100 x 100 particles, and the error must fall as the resolution rises (50, 100, 200 in the
//! full run; 50, 100 in the quick one: at 25 x 25 the error is 136 %, and between 40 and
//! 60 it changes sign, so no coarser pair shows the trend).
//!
//! The kinetic energy decays as `exp(-16 pi^2 t / Re)`; half the rate fitted to its
//! logarithm is held to the same 5 %, a known miss: the particles' energy decays faster than
//! their largest speed (see [`KINETIC_MISS`]). Its error, unlike the largest speed's, falls
//! with resolution, and a check holds that.
//!
//! With the transport-velocity formulation (Adami, Hu & Adams 2013;
//! `scenes/taylor_green_tvf_2d.ron`) the kinetic energy's rate at 100 x 100 must be within
//! 2 % (at both levels: the floor is at that resolution), and the largest speed's within the
//! 5 % of the shifted runs.

use super::percent;
use crate::support::{scene, series};
use crate::{Check, Curve, Floor, Level, Outcome, Plot, timed};

/// The exact decay rate `8 pi^2 / Re` (1/s).
pub const RATE: f64 = 8.0 * std::f64::consts::PI * std::f64::consts::PI / 100.0;

/// Least-squares decay rate `k` of `v = v0 exp(-k t)` over the samples (t, v) with `t` in
/// `[t0, t1]`.
///
/// ```
/// let rows: Vec<Vec<f64>> = (0..11).map(|i| {
///     let t = 0.1 * i as f64;
///     vec![t, 2.0 * (-0.5 * t).exp()]
/// }).collect();
/// let k = sph_validate::cases::taylor_green::decay_rate(&rows, 0.0, 1.0);
/// assert!((k - 0.5).abs() < 1e-12);
/// ```
pub fn decay_rate(rows: &[Vec<f64>], t0: f64, t1: f64) -> f64 {
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r[0] >= t0 - 1e-9 && r[0] <= t1 + 1e-9)
        .map(|r| (r[0], r[1].ln()))
        .collect();
    -crate::slope(&pts).unwrap_or(f64::NAN)
}

/// Least-squares decay rate `k` of the speed from kinetic-energy samples (t, E), with
/// `E = E0 exp(-2 k t)`, over `t` in `[t0, t1]`.
pub fn energy_decay_rate(rows: &[Vec<f64>], t0: f64, t1: f64) -> f64 {
    decay_rate(rows, t0, t1) / 2.0
}

/// The metric of the kinetic-energy checks.
pub const KINETIC_METRIC: &str =
    "kinetic-energy decay-rate error |k_E/2 - 8 pi^2/Re| / (8 pi^2/Re)";

/// Why the kinetic-energy checks miss their floor, with the figures measured on 2026-12-21.
pub const KINETIC_MISS: &str = "the kinetic energy decays faster than the largest speed: +10.6 % at 50 x 50, +7.5 % at 100 x 100, +5.4 % at 200 x 200 (the largest speed: +2.1 %, -1.6 %, +3.6 %); the excess falls by 1.4x each time dx halves, about as dx^0.5. At 50 x 50 the excess grows with the sound speed (+35.8 % with c0 = 20 m/s) and with the background pressure (600, 2000, 5000 Pa: +9.3, +18.7, +52.4 %), and falls as the shifting grows (A = 2: +40.4 %, 4: +14.2 %, 6: +10.6 %; none: +108 %) and with a wider kernel (h = 2 dx: +5.2 %): the marks of the pressure gradient's error on disordered particles, proportional to the absolute pressure. Correcting each velocity to its shifted position leaves it at +10.8 %. The transport-velocity formulation (Adami, Hu & Adams 2013; scenes/taylor_green_tvf_2d.ron, checked in the rows below) keeps the background pressure out of the momentum equation: +1.07 % at 100 x 100";

/// The resolution (particles per side) of the transport-velocity rows.
pub const TRANSPORT_SIDE: usize = 100;

/// The energy floor of the transport-velocity rows.
pub const TRANSPORT_FLOOR: f64 = 0.02;

/// The transport-velocity rows: the kinetic energy's decay rate against 2 % and the largest
/// speed's against 5 %, at [`TRANSPORT_SIDE`] particles per side.
pub fn transport_velocity() -> Vec<Check> {
    let n = TRANSPORT_SIDE;
    let scene = scene(
        "taylor_green_tvf_2d.ron",
        &[&format!("resolution.dx={}", 1.0 / n as f64)],
    );
    let ((_, log), wall_seconds) = timed(|| crate::support::run(&scene));
    let check = |metric: &str, error: f64, floor: f64| Check {
        case: "taylor_green",
        method: format!("{n} x {n}, TransportVelocity"),
        metric: metric.into(),
        value: percent(error.abs()),
        floor: Floor::Below(percent(floor)),
        unit: "%",
        known_miss: None,
        wall_seconds,
    };
    let energy = (energy_decay_rate(series(&log, "kinetic_energy"), 0.1, 1.0) - RATE) / RATE;
    let speed = (decay_rate(series(&log, "max_speed"), 0.1, 1.0) - RATE) / RATE;
    vec![
        check(KINETIC_METRIC, energy, TRANSPORT_FLOOR),
        check(
            "decay-rate error |k - 8 pi^2/Re| / (8 pi^2/Re)",
            speed,
            0.05,
        ),
    ]
}

/// The resolutions (particles per side) of a level.
pub fn resolutions(level: Level) -> &'static [usize] {
    level.pick(&[50, 100], &[50, 100, 200])
}

/// The case: one check per resolution of the largest speed's decay against the 5 % floor
/// (at both levels: each resolution is held to the floor of the issue, and the quick level
/// runs 50 and 100 per side, as the full one) and one of the kinetic energy's (a known miss,
/// [`KINETIC_MISS`]); one that the speed's error falls from the coarsest to the finest, a
/// known miss (from 50 to 200 the error changes sign between 50 and 100 and is as large at
/// 200 as at 50, and at 50 and 100 both errors are of the size of their sensitivity to
/// round-off); and one that the energy's error falls.
pub fn run(level: Level) -> Outcome {
    let mut out = at(resolutions(level));
    out.checks.extend(transport_velocity());
    out
}

/// The case at the given resolutions (particles per side, coarsest first).
pub fn at(sides: &[usize]) -> Outcome {
    let mut checks = vec![];
    let mut curves = vec![];
    let mut energies = vec![];
    let mut errors = vec![];
    let mut energy_errors = vec![];
    let mut total = 0.0;
    for &n in sides {
        let scene = scene(
            "taylor_green_2d.ron",
            &[&format!("resolution.dx={}", 1.0 / n as f64)],
        );
        let ((_, log), wall_seconds) = timed(|| crate::support::run(&scene));
        total += wall_seconds;
        let decay = |metric: &str, error: f64| Check {
            case: "taylor_green",
            method: format!("{n} x {n}"),
            metric: metric.into(),
            value: percent(error.abs()),
            floor: Floor::Below(percent(0.05)),
            unit: "%",
            known_miss: None,
            wall_seconds,
        };
        let rows = series(&log, "max_speed");
        let error = (decay_rate(rows, 0.1, 1.0) - RATE) / RATE;
        errors.push(error.abs());
        checks.push(decay(
            "decay-rate error |k - 8 pi^2/Re| / (8 pi^2/Re)",
            error,
        ));
        curves.push(Curve::markers(
            format!("{n} x {n}"),
            rows.iter().map(|r| (r[0], r[1])).collect(),
        ));
        let energy = series(&log, "kinetic_energy");
        let error = (energy_decay_rate(energy, 0.1, 1.0) - RATE) / RATE;
        energy_errors.push(error.abs());
        checks.push(decay(KINETIC_METRIC, error).known_miss(KINETIC_MISS));
        let e0 = energy.first().map_or(1.0, |r| r[1]);
        energies.push(Curve::markers(
            format!("{n} x {n}"),
            energy.iter().map(|r| (r[0], r[1] / e0)).collect(),
        ));
    }
    energies.insert(0, exponential("exp(-16 pi^2 t / Re)", 1.0, 2.0 * RATE));
    let v0 = curves[0].points.first().map_or(1.0, |p| p.1);
    curves.insert(0, exponential("exp(-8 pi^2 t / Re)", v0, RATE));
    let trend = |metric: &str, errors: &[f64]| Check {
        case: "taylor_green",
        method: format!("{} to {}", sides[0], sides[sides.len() - 1]),
        metric: metric.into(),
        value: errors[errors.len() - 1] / errors[0],
        floor: Floor::Below(1.0),
        unit: "",
        known_miss: None,
        wall_seconds: total,
    };
    checks.push(
        trend(
            "finest error / coarsest error (falls with resolution)",
            &errors,
        )
        .known_miss(if sides.contains(&200) {
            "with h/dx fixed at 1.414 the SPH error does not vanish as dx falls (Quinlan, Basa & Lastiwka 2006): +2.10 % at 50 x 50, -1.59 % at 100 x 100, +3.62 % at 200 x 200 (2026-12-21; +3.17, -0.83 and +3.3 % on 2026-12-15, before the pair pass's summation order changed); the kinetic energy's error falls (10.6, 7.5, 5.4 %)"
        } else {
            "at 50 x 50 and finer the error is a few per cent and sensitive to round-off: a change of the density by 1e-13 of itself moves it at 50 x 50 from 3.17 % to 1.66 %, and the new summation order of the pair pass from 3.17 % to 0.59 % (and at 100 x 100 from 0.83 % to 1.32 %), so the ratio of two such errors does not measure convergence"
        }),
    );
    checks.push(trend(
        "kinetic-energy error, finest / coarsest (falls with resolution)",
        &energy_errors,
    ));
    Outcome {
        checks,
        plots: vec![
            Plot {
                file: "taylor_green_decay.png".into(),
                title: "Taylor-Green vortex, Re = 100: largest speed".into(),
                x_label: "t (s)".into(),
                y_label: "max |v| (m/s)".into(),
                curves,
                log_y: true,
            },
            Plot {
                file: "taylor_green_energy.png".into(),
                title: "Taylor-Green vortex, Re = 100: kinetic energy".into(),
                x_label: "t (s)".into(),
                y_label: "E / E(0)".into(),
                curves: energies,
                log_y: true,
            },
        ],
    }
}

/// `v0 exp(-rate t)` for t in [0, 1] s, as a line to draw the samples against.
fn exponential(label: &str, v0: f64, rate: f64) -> Curve {
    Curve::line(
        label,
        (0..=50)
            .map(|i| {
                let t = i as f64 / 50.0;
                (t, v0 * (-rate * t).exp())
            })
            .collect(),
    )
}
