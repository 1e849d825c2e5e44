//! Dam break (`scenes/dam_break_2d.ron`, a column 1 m wide and 2 m high): the surge front
//! `Z = x/L` against `T = t sqrt(2g/L)` for T in [0.5, 2.5], against Martin & Moyce 1952
//! (within 25 %) and the fronts DualSPHysics and PySPH computed for the same case (within
//! 5 %; `../shared/PEERS.md`, copied into `assets/reference`). PySPH's own run became
//! unstable at t = 0.48 s (T = 2.13), so it is compared up to there. The residual column
//! height `H = eta / 2L` at the back wall (the `column` gauge, 0.05 L from the wall) against
//! Martin & Moyce's Table 6 over the same time (`tau = t sqrt(g/L)` up to 1.77), within 25 %.

use super::{Wall, percent};
use crate::support::{interpolate, reference, run, scene, series};
use crate::{Check, Curve, Floor, Level, Outcome, Plot, timed};

const L: f64 = 1.0;
const G: f64 = 9.81;

/// The front samples `(t, x_front)` as `(T, Z) = (t sqrt(2g/L), x/L)`.
pub fn dimensionless_front(rows: &[Vec<f64>]) -> Vec<(f64, f64)> {
    rows.iter()
        .map(|r| (r[0] * (2.0 * G / L).sqrt(), r[1] / L))
        .collect()
}

/// The largest relative deviation `|Z - Z_ref| / Z_ref` of the front `ours` from a peer's at
/// 41 evenly spaced `T` from 0.5 to 2.5, those up to `t_max` (where the peer's series ends);
/// `None` when `ours` does not cover them.
pub fn front_deviation(ours: &[(f64, f64)], peer: &[(f64, f64)], t_max: f64) -> Option<f64> {
    let mut worst = 0.0f64;
    for k in 0..=40 {
        let t = 0.5 + 2.0 * k as f64 / 40.0;
        if t > t_max + 1e-12 {
            break;
        }
        let z = interpolate(ours, t)?;
        let zp = interpolate(peer, t)?;
        worst = worst.max((z - zp).abs() / zp);
    }
    Some(worst)
}

/// Every wall method: dynamic particles at dx = 0.01 (20,000 fluid particles, as the peers),
/// the others at dx = 0.02; all at 0.04 in the quick run. Repulsive particles miss the 5 %
/// floor against the peers (known misses).
pub fn all(level: Level) -> Outcome {
    let mut out = with_wall(Wall::Dynamic, level.pick(0.04, 0.01));
    out.extend(with_wall(Wall::GeneralizedFreeSlip, level.pick(0.04, 0.02)));
    let mut repulsive = with_wall(Wall::Repulsive(None), level.pick(0.04, 0.02));
    for c in repulsive.checks.iter_mut() {
        let why = if c.metric.contains("residual-height") {
            "the repulsion is uniform over the wall, far stronger than the pressure near the top of the column needs: the column leaves the back wall (the gauge 0.05 L from it reads no water for a while)"
        } else if c.metric.contains("DualSPHysics") || c.metric.contains("PySPH") {
            "the repulsion is uniform over the wall: near the top of the column it pushes far harder than the local pressure needs and the front leads from the start"
        } else {
            continue;
        };
        *c = c.clone().known_miss(why);
    }
    out.extend(repulsive);
    out
}

/// The front of one wall method at one resolution with the scene's integrator (symplectic):
/// four checks (largest front deviation from Martin & Moyce, DualSPHysics, PySPH; largest
/// residual-height deviation from Martin & Moyce).
pub fn with_wall(wall: Wall, dx: f64) -> Outcome {
    with_wall_and_integrator(wall, dx, None)
}

/// [`with_wall`] with another integrator (`Some("Leapfrog")`), named in the checks and
/// the plots' files.
pub fn with_wall_and_integrator(wall: Wall, dx: f64, integrator: Option<&str>) -> Outcome {
    // A little past T = 2.5 so that the front is sampled on both sides of it.
    let t_end = 2.55 / (2.0 * G / L).sqrt();
    let mut sets = vec![
        wall.set(),
        format!("resolution.dx={dx}"),
        format!("end_time={t_end}"),
    ];
    sets.extend(integrator.map(|i| format!("integrator={i}")));
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let scene = scene("dam_break_2d.ron", &sets);
    let ((_, log), wall_seconds) = timed(|| run(&scene));
    let ours = dimensionless_front(series(&log, "front"));
    let mm = reference("martin_moyce_1952_front.csv", "T", "Z");
    let dsph = reference("dualsphysics_dam_break_2d_front.csv", "T", "Z");
    let pysph = reference("pysph_dam_break_2d_front.csv", "T", "Z");
    let mut worst_mm = 0.0f64;
    for &(t_exp, z_exp) in mm.iter().filter(|(t, _)| (0.5..=2.5).contains(t)) {
        let z = interpolate(&ours, t_exp).expect("front sampled over the whole range");
        worst_mm = worst_mm.max((z - z_exp).abs() / z_exp);
    }
    let worst_dsph = front_deviation(&ours, &dsph, 2.5).expect("front sampled");
    let worst_pysph = front_deviation(&ours, &pysph, 2.13).expect("front sampled");
    let column: Vec<(f64, f64)> = series(&log, "column")
        .iter()
        .map(|r| (r[0] * (G / L).sqrt(), r[1] / (2.0 * L)))
        .collect();
    let mm_height = reference("martin_moyce_1952_height.csv", "tau", "H");
    let tau_end = 2.5 / 2.0f64.sqrt();
    let worst_height = mm_height
        .iter()
        .filter(|(tau, _)| *tau > 0.0 && *tau <= tau_end)
        .map(|&(tau, h)| {
            let ours = interpolate(&column, tau).expect("column height sampled");
            (ours - h).abs() / h
        })
        .fold(0.0f64, f64::max);
    let method = match integrator {
        Some(i) => format!("{}, dx = {dx}, {i}", wall.name()),
        None => format!("{}, dx = {dx}", wall.name()),
    };
    let check = |metric: &str, value: f64, floor: f64| Check {
        case: "dam_break",
        method: method.clone(),
        metric: metric.into(),
        value: percent(value),
        floor: Floor::Below(percent(floor)),
        unit: "%",
        known_miss: None,
        wall_seconds,
    };
    let tag = match integrator {
        Some(i) => format!("{}_{}", wall.tag(), i.to_lowercase()),
        None => wall.tag(),
    };
    let in_range = |t: &[(f64, f64)]| -> Vec<(f64, f64)> {
        t.iter().copied().filter(|(t, _)| *t <= 2.6).collect()
    };
    Outcome {
        checks: vec![
            check(
                "largest front deviation from Martin & Moyce, T in [0.5, 2.5]",
                worst_mm,
                0.25,
            ),
            check(
                "largest front deviation from DualSPHysics, T in [0.5, 2.5]",
                worst_dsph,
                0.05,
            ),
            check(
                "largest front deviation from PySPH, T in [0.5, 2.13]",
                worst_pysph,
                0.05,
            ),
            check(
                "largest residual-height deviation from Martin & Moyce, tau <= 1.77",
                worst_height,
                0.25,
            ),
        ],
        plots: vec![
            Plot {
                file: format!("dam_break_front_{tag}.png"),
                title: format!("Dam break surge front, {method}"),
                x_label: "T = t sqrt(2g/L)".into(),
                y_label: "Z = x/L".into(),
                curves: vec![
                    Curve::markers("Martin & Moyce 1952", in_range(&mm)),
                    Curve::line("DualSPHysics", in_range(&dsph)),
                    Curve::line("PySPH", in_range(&pysph)),
                    Curve::line("sph", ours),
                ],
                log_y: false,
            },
            Plot {
                file: format!("dam_break_column_{tag}.png"),
                title: format!("Dam break residual column height, {method}"),
                x_label: "tau = t sqrt(g/L)".into(),
                y_label: "H = eta / 2L".into(),
                curves: vec![
                    Curve::markers(
                        "Martin & Moyce 1952",
                        mm_height
                            .iter()
                            .copied()
                            .filter(|(t, _)| *t <= 2.0)
                            .collect(),
                    ),
                    Curve::line("sph", column),
                ],
                log_y: false,
            },
        ],
    }
}
