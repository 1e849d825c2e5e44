//! The Taylor-Green vortex at Re = 100 (`scenes/taylor_green_2d.ron`): the decay rate of the
//! largest speed within 5 % of `8 pi^2 / Re` at 50 x 50 and 100 x 100, and the kinetic
//! energy's error falling from 50 to 100 (`sph_validate::cases::taylor_green`; `sph validate`
//! adds 200 x 200). Those checks, and the transport-velocity rows (energy within 2 %, speed
//! within 5 % at 100 x 100), are held to their floors by the quick validation report
//! (`crates/sph-cli/tests/validate.rs`): its quick level runs the same resolutions with the same
//! floors, so a test here would run the same 340 s again. That the speed's error falls with
//! resolution is a known miss, tested by the ignored test below, and so is the decay of the
//! kinetic energy (`KINETIC_MISS`), faster than the largest speed's.

use sph_validate::cases::taylor_green::{KINETIC_METRIC, at};

#[test]
#[ignore = "misses: the error does not fall from 50 to 200 (+2.10 % at 50 x 50, -1.59 % at \
            100 x 100, +3.62 % at 200 x 200, measured 2026-12-21; +3.17, -0.83, +3.3 % on \
            2026-12-15): with h/dx fixed the SPH error does not vanish as dx falls; about \
            fifteen minutes"]
fn the_decay_error_falls_from_50_to_200_particles_per_side() {
    let mut out = at(&[50, 100, 200]);
    out.checks.retain(|c| c.metric != KINETIC_METRIC);
    out.checks.iter_mut().for_each(|c| c.known_miss = None);
    out.assert_passed();
}

#[test]
#[ignore = "misses: the kinetic energy decays faster than exp(-16 pi^2 t / Re), by +10.6 % \
            of the rate at 50 x 50, +7.5 % at 100 x 100 and +5.4 % at 200 x 200 (measured \
            2026-12-21; the largest speed: +2.1 %, -1.6 %, +3.6 %): falling about as \
            dx^0.5, the dissipation of particle disorder (see `KINETIC_MISS`); about two \
            minutes"]
fn the_kinetic_energy_decays_at_the_viscous_rate() {
    let mut out = at(&[50, 100]);
    out.checks.retain(|c| c.metric == KINETIC_METRIC);
    assert_eq!(out.checks.len(), 2, "one energy check per resolution");
    out.checks.iter_mut().for_each(|c| c.known_miss = None);
    out.assert_passed();
}
