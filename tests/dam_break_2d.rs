//! Dam break: the surge front `Z = x/L` against `T = t sqrt(2g/L)` for T in [0.5, 2.5],
//! against Martin & Moyce 1952 (within 25 %) and the fronts DualSPHysics and PySPH computed for
//! the same case (within 5 %), with each wall method: dynamic boundary particles at dx = 0.01
//! (20,000 fluid particles, as the peers), generalised walls at dx = 0.02 (5,000, to keep the
//! test suite within its time). PySPH's own run became unstable at t = 0.48 s (T = 2.13), so
//! it is compared up to there.

use sph_tests::*;

const L: f64 = 1.0;
const G: f64 = 9.81;

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: about 5 minutes in release mode, far longer in debug"
)]
fn surge_front_matches_experiment_and_peer_codes() {
    front_within_floors(&["resolution.dx=0.01"]);
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: about a minute in release mode, far longer in debug"
)]
fn surge_front_with_generalized_walls_matches_experiment_and_peer_codes() {
    front_within_floors(&[
        "resolution.dx=0.02",
        r#"boundaries=[{"GeneralizedWall": {"slip": "FreeSlip"}}]"#,
    ]);
}

fn front_within_floors(overrides: &[&str]) {
    // A little past T = 2.5 so that the front is sampled on both sides of it.
    let t_end = 2.55 / (2.0 * G / L).sqrt();
    let end = format!("end_time={t_end}");
    let mut sets = overrides.to_vec();
    sets.push(&end);
    let scene = scene("dam_break_2d.ron", &sets);
    let (_, log) = run(&scene);
    let ours: Vec<(f64, f64)> = series(&log, "front")
        .iter()
        .map(|r| (r[0] * (2.0 * G / L).sqrt(), r[1] / L))
        .collect();
    let mm = reference("martin_moyce_1952_front.csv", "T", "Z");
    let dsph = reference("dualsphysics_dam_break_2d_front.csv", "T", "Z");
    let pysph = reference("pysph_dam_break_2d_front.csv", "T", "Z");
    let (mut worst_mm, mut worst_dsph, mut worst_pysph) = (0.0f64, 0.0f64, 0.0f64);
    for &(t_exp, z_exp) in mm.iter().filter(|(t, _)| (0.5..=2.5).contains(t)) {
        let z = interpolate(&ours, t_exp).expect("front sampled over the whole range");
        worst_mm = worst_mm.max((z - z_exp).abs() / z_exp);
    }
    for k in 0..=40 {
        let t = 0.5 + 2.0 * k as f64 / 40.0;
        let z = interpolate(&ours, t).expect("front sampled");
        let zd = interpolate(&dsph, t).expect("DualSPHysics front covers T <= 2.5");
        worst_dsph = worst_dsph.max((z - zd).abs() / zd);
        if t <= 2.13 {
            let zp = interpolate(&pysph, t).expect("PySPH front covers T <= 2.13");
            worst_pysph = worst_pysph.max((z - zp).abs() / zp);
        }
    }
    println!(
        "{overrides:?}: largest front deviation for T in [0.5, 2.5]: Martin & Moyce {:.1} %, DualSPHysics {:.1} %, PySPH {:.1} % (T <= 2.13)",
        100.0 * worst_mm,
        100.0 * worst_dsph,
        100.0 * worst_pysph
    );
    assert!(
        worst_mm < 0.25,
        "front deviates {:.1} % from Martin & Moyce",
        100.0 * worst_mm
    );
    assert!(
        worst_dsph < 0.05,
        "front deviates {:.1} % from DualSPHysics",
        100.0 * worst_dsph
    );
    assert!(
        worst_pysph < 0.05,
        "front deviates {:.1} % from PySPH",
        100.0 * worst_pysph
    );
}
