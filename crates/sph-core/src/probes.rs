//! Probes: quantities sampled during a run into a [`ProbeLog`] (written out by an output
//! model, e.g. as CSV), on a [`Cadence`]. The probe models (front, kinetic energy, maximum
//! speed, point pressure, velocity lines, fields, height gauges) are in `sph-models`; this
//! module has what they share: the log and its series, the cadence, the checks of a probe's
//! parameters, the Shepard interpolation
//! `f(x) = sum_b f_b V_b W(x - x_b) / sum_b V_b W(x - x_b)`, `V_b = m_b / rho_b`, and scalar
//! probes ([`ScalarQuantity`]).

use crate::builder::SimBuilder;
use crate::clock::SimClock;
use crate::config::OutputInterval;
use crate::error::{BuildError, ParamError};
use crate::kernel::{Kernel, KernelShape};
use crate::neighbours::NeighbourGrid;
use crate::particles::Particles;
use crate::persist::PersistResource;
use crate::schedule::SphSet;
use crate::vector::Vector;
use bevy_ecs::prelude::*;

/// One sampled series: a header and rows, time first.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeSeries {
    /// File stem.
    pub name: String,
    /// Column names, `t` first.
    pub columns: Vec<String>,
    /// Samples.
    pub rows: Vec<Vec<f64>>,
}

/// Every probe's samples so far.
#[derive(Resource, Clone, Debug, Default)]
pub struct ProbeLog {
    /// The series, in the order the probes were added.
    pub series: Vec<ProbeSeries>,
}

impl ProbeLog {
    fn add(&mut self, name: &str, columns: &[&str]) -> usize {
        self.series.push(ProbeSeries {
            name: name.to_string(),
            columns: columns.iter().map(|c| c.to_string()).collect(),
            rows: Vec::new(),
        });
        self.series.len() - 1
    }
}

/// Samples every `every` seconds of simulated time, starting at t = 0.
///
/// A sample is due in the step that crosses a multiple of `every`: with
/// `k(t) = floor((t + tol) / every)`, at the start (`t = 0`) and whenever `k(time) > k(previous)`.
/// The decision depends on the [`SimClock`] alone, so a run resumed from a checkpoint samples
/// exactly where the uninterrupted run did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cadence {
    every: f64,
}

impl Cadence {
    /// A cadence of `every` seconds (every step when 0).
    pub fn new(every: f64) -> Self {
        Cadence { every }
    }

    /// Whether a sample is due in the step that ended at `clock.time`.
    pub fn due(&self, clock: &SimClock) -> bool {
        let Some(previous) = clock.previous else {
            return true;
        };
        if self.every <= 0.0 {
            return true;
        }
        let tol = crate::timestep::Landmarks::TOLERANCE * self.every;
        let k = |t: f64| ((t + tol) / self.every).floor();
        k(clock.time) > k(previous)
    }
}

pub fn check_every(every: Option<f64>) -> Result<(), ParamError> {
    match every {
        Some(e) => ParamError::check_range("every", e, 0.0, f64::INFINITY),
        None => Ok(()),
    }
}

pub fn cadence<V: Vector>(b: &mut SimBuilder<V>, every: Option<f64>) -> Cadence {
    let default = b.world_mut().resource::<OutputInterval>().0;
    let every = every.unwrap_or(default);
    b.land_on_multiples_of(every);
    Cadence::new(every)
}

impl PersistResource for ProbeLog {
    /// The rows of each series.
    type State = Vec<Vec<Vec<f64>>>;
    fn state(&self) -> Self::State {
        self.series.iter().map(|s| s.rows.clone()).collect()
    }
    fn restore(&mut self, state: Self::State) {
        for (series, rows) in self.series.iter_mut().zip(state) {
            series.rows = rows;
        }
    }
}

pub fn add_series<V: Vector>(b: &mut SimBuilder<V>, name: &str, columns: &[&str]) -> usize {
    b.persist_resource::<ProbeLog>();
    b.world_mut()
        .get_resource_or_insert_with(ProbeLog::default)
        .add(name, columns)
}

/// A probe of one number computed from the particle arrays (`FILE.csv`: `t, COLUMN`).
pub trait ScalarQuantity: Send + Sync + 'static {
    /// File stem of the series.
    const FILE: &'static str;
    /// Name of the value's column.
    const COLUMN: &'static str;
    /// The value for the current state.
    fn value<V: Vector>(parts: &Particles<V>) -> f64;
}

/// The series and cadence of the scalar probe `Q`.
#[derive(Resource, Debug)]
pub struct ScalarProbeState<Q> {
    series: usize,
    cadence: Cadence,
    _quantity: std::marker::PhantomData<Q>,
}

pub fn build_scalar_probe<V: Vector, Q: ScalarQuantity>(b: &mut SimBuilder<V>, every: Option<f64>) {
    let series = add_series(b, Q::FILE, &["t", Q::COLUMN]);
    let cadence = cadence(b, every);
    b.insert_resource(ScalarProbeState::<Q> {
        series,
        cadence,
        _quantity: std::marker::PhantomData,
    });
    b.add_systems(SphSet::Output, sample_scalar::<V, Q>);
}

/// Samples the scalar probe `Q` when it is due.
pub fn sample_scalar<V: Vector, Q: ScalarQuantity>(
    parts: Res<Particles<V>>,
    clock: Res<SimClock>,
    state: Res<ScalarProbeState<Q>>,
    mut log: ResMut<ProbeLog>,
) {
    if state.cadence.due(&clock) {
        let value = Q::value(&parts);
        log.series[state.series].rows.push(vec![clock.time, value]);
    }
}

/// Checks that a probe's name makes a safe file stem.
pub fn check_name(name: &str) -> Result<(), ParamError> {
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_alphanumeric() || c == '_' || c == '-')
    {
        return Err(ParamError {
            field: "name".into(),
            value: format!("{name:?}"),
            expected: "a non-empty file stem of letters, digits, '_' and '-'".into(),
        });
    }
    Ok(())
}

/// Checks that `field` is a point: 2 or 3 finite coordinates.
pub fn check_point(field: &str, p: &[f64]) -> Result<(), ParamError> {
    if p.iter().any(|x| !x.is_finite()) || !(2..=3).contains(&p.len()) {
        return Err(ParamError {
            field: field.into(),
            value: format!("{p:?}"),
            expected: "a point with one finite coordinate per dimension".into(),
        });
    }
    Ok(())
}

/// Checks that the point `at` of the `kind` probe `name` has one coordinate per dimension.
pub fn point_in_dimension<V: Vector>(kind: &str, name: &str, at: &[f64]) -> Result<(), BuildError> {
    if at.len() != V::DIM {
        return Err(BuildError::Unsupported {
            model: format!("{kind} probe `{name}`"),
            reason: format!("`at` has {} coordinates in a {}D scene", at.len(), V::DIM),
        });
    }
    Ok(())
}

/// `sum_b f_b V_b W(x - x_b) / sum_b V_b W(x - x_b)` over fluid particles near `x`, or NaN
/// when no fluid particle is within the kernel support.
pub fn shepard<V: Vector, K: KernelShape>(
    parts: &Particles<V>,
    grid: &NeighbourGrid<V>,
    kernel: &Kernel<K>,
    x: V,
    f: impl Fn(usize) -> f64,
) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    grid.for_each_near(&parts.pos, usize::MAX, x, |b, _, r2| {
        if b < parts.n_fluid {
            let vw = parts.mass[b] / parts.rho[b] * kernel.w(r2.sqrt());
            num += f(b) * vw;
            den += vw;
        }
    });
    if den > 0.0 { num / den } else { f64::NAN }
}

/// A probe's own grid on the current positions (the shared grid was built before the
/// integrator moved the particles): copied from `shared` once, rebuilt once per sampling.
pub fn current_grid<'a, V: Vector>(
    own: &'a mut Option<NeighbourGrid<V>>,
    built: &mut bool,
    shared: &NeighbourGrid<V>,
    pos: &[V],
) -> &'a NeighbourGrid<V> {
    let grid = own.get_or_insert_with(|| shared.clone());
    if !*built {
        grid.build(pos);
        *built = true;
    }
    grid
}

#[cfg(test)]
mod tests {
    use super::Cadence;
    use crate::clock::SimClock;

    #[test]
    fn cadence_samples_at_multiples_of_its_interval() {
        let c = Cadence::new(0.1);
        let times: Vec<f64> = (0..=100).map(|i| i as f64 * 0.013).collect();
        let sampled: Vec<f64> = times
            .iter()
            .enumerate()
            .filter(|(i, t)| {
                let previous = (*i > 0).then(|| times[i - 1]);
                c.due(&SimClock {
                    time: **t,
                    previous,
                    ..Default::default()
                })
            })
            .map(|(_, t)| *t)
            .collect();
        assert_eq!(sampled.len(), 13 + 1);
        assert_eq!(sampled[0], 0.0);
        assert!((sampled[1] - 0.104).abs() < 1e-12);
    }
}
