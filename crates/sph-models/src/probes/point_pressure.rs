//! Pressure at a point by the Shepard-normalised kernel sum over fluid particles,
//! `p(x) = sum_b p_b V_b W(x - x_b) / sum_b V_b W(x - x_b)`, `V_b = m_b / rho_b`.

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};
use sph_core::builder::SimBuilder;
use sph_core::clock::SimClock;
use sph_core::kernel::{Kernel, KernelShape};
use sph_core::model::{BuildError, Model, ParamError, Slot};
use sph_core::neighbours::NeighbourGrid;
use sph_core::particles::Particles;
use sph_core::probes::{
    Cadence, ProbeLog, add_series, cadence, check_every, check_name, check_point, current_grid,
    point_in_dimension, shepard,
};
use sph_core::schedule::SphSet;
use sph_core::vector::Vector;

/// Pressure at a fixed point (`NAME.csv`: `t, p`), Shepard-interpolated from the fluid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointPressure {
    /// File stem of the series.
    pub name: String,
    /// The point.
    pub at: Vec<f64>,
    /// Interval (s); default: the scene's output interval.
    #[serde(default)]
    pub every: Option<f64>,
}

/// One configured point probe.
#[derive(Debug, Clone)]
struct PointProbe<V: Vector> {
    at: V,
    series: usize,
    cadence: Cadence,
}

/// Every point-pressure probe and the grid they search.
#[derive(Resource, Debug)]
pub struct PointProbes<V: Vector> {
    probes: Vec<PointProbe<V>>,
    grid: Option<NeighbourGrid<V>>,
}

impl Model for PointPressure {
    const NAME: &'static str = "PointPressure";
    const SLOT: Slot = Slot::Probe;
    fn validate(&self) -> Result<(), ParamError> {
        check_every(self.every)?;
        check_name(&self.name)?;
        check_point("at", &self.at)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        point_in_dimension::<V>("PointPressure", &self.name, &self.at)?;
        let series = add_series(b, &self.name, &["t", "p"]);
        let cadence = cadence(b, self.every);
        let probe = PointProbe {
            at: V::from_slice(&self.at),
            series,
            cadence,
        };
        let world = b.world_mut();
        if let Some(mut probes) = world.get_resource_mut::<PointProbes<V>>() {
            probes.probes.push(probe);
        } else {
            world.insert_resource(PointProbes {
                probes: vec![probe],
                grid: None,
            });
            sph_core::with_kernel!(b.kernel(), K => b.add_systems(SphSet::Output, sample_point_pressure::<V, K>));
        }
        Ok(())
    }
}

/// Samples every point-pressure probe that is due, on a grid of the current positions.
pub fn sample_point_pressure<V: Vector, K: KernelShape>(
    parts: Res<Particles<V>>,
    shared: Res<NeighbourGrid<V>>,
    kernel: Res<Kernel<K>>,
    clock: Res<SimClock>,
    mut probes: ResMut<PointProbes<V>>,
    mut log: ResMut<ProbeLog>,
) {
    let PointProbes { probes, grid } = &mut *probes;
    let mut built = false;
    for probe in probes.iter_mut() {
        if !probe.cadence.due(&clock) {
            continue;
        }
        let grid = current_grid(grid, &mut built, &shared, &parts.pos);
        let p = shepard(&parts, grid, &kernel, probe.at, |b| parts.p[b]);
        log.series[probe.series].rows.push(vec![clock.time, p]);
    }
}
