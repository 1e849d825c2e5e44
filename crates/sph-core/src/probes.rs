//! Probes: quantities sampled during a run into a [`ProbeLog`] (written out by an output
//! model, e.g. as CSV).
//!
//! - [`FrontProbe`]: the surge front, the largest x of any fluid particle.
//! - [`PointPressureProbe`]: pressure at a point by the Shepard-normalised kernel sum over
//!   fluid particles, `f(x) = sum_b f_b V_b W(x - x_b) / sum_b V_b W(x - x_b)`, `V_b = m_b / rho_b`.
//! - [`KineticEnergyProbe`]: `E_k = 1/2 sum_a m_a |v_a|^2` over fluid particles.
//! - [`MaxSpeedProbe`]: `max_a |v_a|` over fluid particles (the decay of a vortex).
//! - [`VelocityLineProbe`]: the velocity at evenly spaced points of a segment, Shepard-
//!   interpolated as for pressure (velocity profiles).

use crate::builder::{OutputInterval, SimBuilder};
use crate::checkpoint::PersistResource;
use crate::kernel::{Kernel, KernelShape};
use crate::model::{BuildError, Model, ParamError, Slot};
use crate::neighbours::NeighbourGrid;
use crate::particles::Particles;
use crate::schedule::SphSet;
use crate::simulation::SimClock;
use crate::vector::Vector;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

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
        let tol = 1e-9 * self.every;
        let k = |t: f64| ((t + tol) / self.every).floor();
        k(clock.time) > k(previous)
    }
}

pub(crate) fn check_every(every: Option<f64>) -> Result<(), ParamError> {
    match every {
        Some(e) => ParamError::check_range("every", e, 0.0, f64::INFINITY),
        None => Ok(()),
    }
}

pub(crate) fn cadence<V: Vector>(b: &mut SimBuilder<V>, every: Option<f64>) -> Cadence {
    let default = b.world_mut().resource::<OutputInterval>().0;
    Cadence::new(every.unwrap_or(default))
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

pub(crate) fn add_series<V: Vector>(b: &mut SimBuilder<V>, name: &str, columns: &[&str]) -> usize {
    b.persist_resource::<ProbeLog>();
    b.world_mut()
        .get_resource_or_insert_with(ProbeLog::default)
        .add(name, columns)
}

/// The surge front: largest x of the fluid (`front.csv`: `t, x_front`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrontProbe {
    /// Interval (s); default: the scene's output interval.
    #[serde(default)]
    pub every: Option<f64>,
}

impl Model for FrontProbe {
    const NAME: &'static str = "Front";
    const SLOT: Slot = Slot::Probe;
    fn validate(&self) -> Result<(), ParamError> {
        check_every(self.every)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        build_scalar_probe::<V, Self>(b, self.every);
        Ok(())
    }
}

impl ScalarQuantity for FrontProbe {
    const FILE: &'static str = "front";
    const COLUMN: &'static str = "x_front";
    fn value<V: Vector>(parts: &Particles<V>) -> f64 {
        parts.pos[..parts.n_fluid]
            .par_iter()
            .map(|x| x.get(0))
            .reduce(|| f64::NEG_INFINITY, f64::max)
    }
}

/// Total kinetic energy of the fluid (`kinetic_energy.csv`: `t, e_kin`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KineticEnergyProbe {
    /// Interval (s); default: the scene's output interval.
    #[serde(default)]
    pub every: Option<f64>,
}

impl Model for KineticEnergyProbe {
    const NAME: &'static str = "KineticEnergy";
    const SLOT: Slot = Slot::Probe;
    fn validate(&self) -> Result<(), ParamError> {
        check_every(self.every)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        build_scalar_probe::<V, Self>(b, self.every);
        Ok(())
    }
}

impl ScalarQuantity for KineticEnergyProbe {
    const FILE: &'static str = "kinetic_energy";
    const COLUMN: &'static str = "e_kin";
    fn value<V: Vector>(parts: &Particles<V>) -> f64 {
        kinetic_energy(parts)
    }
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

fn build_scalar_probe<V: Vector, Q: ScalarQuantity>(b: &mut SimBuilder<V>, every: Option<f64>) {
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

/// `1/2 sum m |v|^2` over the fluid, summed in fixed chunks (in parallel) whose sums are
/// added in order, so the value does not depend on the threads or how work was stolen.
pub fn kinetic_energy<V: Vector>(parts: &Particles<V>) -> f64 {
    const CHUNK: usize = 4096;
    let nf = parts.n_fluid;
    let partial: Vec<f64> = parts.vel[..nf]
        .par_chunks(CHUNK)
        .zip(parts.mass[..nf].par_chunks(CHUNK))
        .map(|(v, m)| {
            v.iter()
                .zip(m)
                .map(|(v, m)| 0.5 * m * v.length_squared())
                .sum::<f64>()
        })
        .collect();
    partial.iter().sum()
}

/// Largest fluid speed (`max_speed.csv`: `t, v_max`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaxSpeedProbe {
    /// Interval (s); default: the scene's output interval.
    #[serde(default)]
    pub every: Option<f64>,
}

impl Model for MaxSpeedProbe {
    const NAME: &'static str = "MaxSpeed";
    const SLOT: Slot = Slot::Probe;
    fn validate(&self) -> Result<(), ParamError> {
        check_every(self.every)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        build_scalar_probe::<V, Self>(b, self.every);
        Ok(())
    }
}

impl ScalarQuantity for MaxSpeedProbe {
    const FILE: &'static str = "max_speed";
    const COLUMN: &'static str = "v_max";
    fn value<V: Vector>(parts: &Particles<V>) -> f64 {
        parts.vel[..parts.n_fluid]
            .par_iter()
            .map(|v| v.length_squared())
            .reduce(|| 0.0, f64::max)
            .sqrt()
    }
}

/// Pressure at a fixed point (`NAME.csv`: `t, p`), Shepard-interpolated from the fluid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointPressureProbe {
    /// File stem of the series.
    pub name: String,
    /// The point.
    pub at: Vec<f64>,
    /// Interval (s); default: the scene's output interval.
    #[serde(default)]
    pub every: Option<f64>,
}

/// Checks that a probe's name makes a safe file stem.
pub(crate) fn check_name(name: &str) -> Result<(), ParamError> {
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
pub(crate) fn check_point(field: &str, p: &[f64]) -> Result<(), ParamError> {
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
pub(crate) fn point_in_dimension<V: Vector>(
    kind: &str,
    name: &str,
    at: &[f64],
) -> Result<(), BuildError> {
    if at.len() != V::DIM {
        return Err(BuildError::Unsupported {
            model: format!("{kind} probe `{name}`"),
            reason: format!("`at` has {} coordinates in a {}D scene", at.len(), V::DIM),
        });
    }
    Ok(())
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

impl Model for PointPressureProbe {
    const NAME: &'static str = "Pressure";
    const SLOT: Slot = Slot::Probe;
    fn validate(&self) -> Result<(), ParamError> {
        check_every(self.every)?;
        check_name(&self.name)?;
        check_point("at", &self.at)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        point_in_dimension::<V>("Pressure", &self.name, &self.at)?;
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
            crate::with_kernel!(b.kernel(), K => b.add_systems(SphSet::Output, sample_point_pressure::<V, K>));
        }
        Ok(())
    }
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

/// A probe's own grid on the current positions (the shared grid was built before the
/// integrator moved the particles): copied from `shared` once, rebuilt once per sampling.
pub(crate) fn current_grid<'a, V: Vector>(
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

/// The velocity at `points` evenly spaced points from `from` to `to` (both included), each
/// Shepard-interpolated from the fluid (`NAME.csv`: `t`, then `u_i, v_i` (and `w_i` in 3D)
/// for every point `i`; NaN where no fluid is within the kernel support).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VelocityLineProbe {
    /// File stem of the series.
    pub name: String,
    /// First point of the segment.
    pub from: Vec<f64>,
    /// Last point of the segment.
    pub to: Vec<f64>,
    /// Number of points (2 to 10,000).
    pub points: usize,
    /// Interval (s); default: the scene's output interval.
    #[serde(default)]
    pub every: Option<f64>,
}

/// State of a velocity line probe.
#[derive(Resource, Debug)]
pub struct VelocityLines<V: Vector> {
    lines: Vec<(Vec<V>, usize, Cadence)>,
    grid: Option<NeighbourGrid<V>>,
}

impl Model for VelocityLineProbe {
    const NAME: &'static str = "VelocityLine";
    const SLOT: Slot = Slot::Probe;
    fn validate(&self) -> Result<(), ParamError> {
        check_every(self.every)?;
        check_name(&self.name)?;
        ParamError::check_range("points", self.points as f64, 2.0, 10_000.0)?;
        check_point("from", &self.from)?;
        check_point("to", &self.to)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        if self.from.len() != V::DIM || self.to.len() != V::DIM {
            return Err(BuildError::Unsupported {
                model: format!("VelocityLine probe `{}`", self.name),
                reason: format!("`from` and `to` need {} coordinates", V::DIM),
            });
        }
        let axes = ["u", "v", "w"];
        let mut columns = vec!["t".to_string()];
        for i in 0..self.points {
            columns.extend(axes[..V::DIM].iter().map(|a| format!("{a}_{i}")));
        }
        let columns: Vec<&str> = columns.iter().map(String::as_str).collect();
        let series = add_series(b, &self.name, &columns);
        let cadence = cadence(b, self.every);
        let (from, to) = (V::from_slice(&self.from), V::from_slice(&self.to));
        let points = (0..self.points)
            .map(|i| from + (to - from) * (i as f64 / (self.points - 1) as f64))
            .collect();
        let world = b.world_mut();
        if let Some(mut lines) = world.get_resource_mut::<VelocityLines<V>>() {
            lines.lines.push((points, series, cadence));
        } else {
            world.insert_resource(VelocityLines {
                lines: vec![(points, series, cadence)],
                grid: None,
            });
            crate::with_kernel!(b.kernel(), K => b.add_systems(SphSet::Output, sample_velocity_lines::<V, K>));
        }
        Ok(())
    }
}

/// Samples every velocity line probe that is due.
pub fn sample_velocity_lines<V: Vector, K: KernelShape>(
    parts: Res<Particles<V>>,
    shared: Res<NeighbourGrid<V>>,
    kernel: Res<Kernel<K>>,
    clock: Res<SimClock>,
    mut lines: ResMut<VelocityLines<V>>,
    mut log: ResMut<ProbeLog>,
) {
    let VelocityLines { lines, grid } = &mut *lines;
    let mut built = false;
    for (points, series, cadence) in lines.iter_mut() {
        if !cadence.due(&clock) {
            continue;
        }
        let grid = current_grid(grid, &mut built, &shared, &parts.pos);
        let mut row = Vec::with_capacity(1 + points.len() * V::DIM);
        row.push(clock.time);
        for x in points.iter() {
            for axis in 0..V::DIM {
                row.push(shepard(&parts, grid, &kernel, *x, |b| {
                    parts.vel[b].get(axis)
                }));
            }
        }
        log.series[*series].rows.push(row);
    }
}

/// A field sampled at a point (`at`) or at `points` evenly spaced points from `from` to `to`
/// (both included), each Shepard-interpolated from the fluid. `field` is a model-owned
/// field of the scene ([`field`](crate::field)) or a built-in one (`density`, `pressure`,
/// `velocity`). `NAME.csv`: `t`, then for a point `FIELD` (a vector field: `FIELD_x`,
/// `FIELD_y`, ...), for a line `FIELD_i` (`FIELD_x_i`, ...) for every point `i`; NaN where no
/// fluid is within the kernel support.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldProbe {
    /// File stem of the series.
    pub name: String,
    /// The field sampled.
    pub field: String,
    /// The point, for a point probe.
    #[serde(default)]
    pub at: Option<Vec<f64>>,
    /// First point of the segment, for a line probe.
    #[serde(default)]
    pub from: Option<Vec<f64>>,
    /// Last point of the segment, for a line probe.
    #[serde(default)]
    pub to: Option<Vec<f64>>,
    /// Number of points of a line probe (2 to 10,000).
    #[serde(default)]
    pub points: Option<usize>,
    /// Interval (s); default: the scene's output interval.
    #[serde(default)]
    pub every: Option<f64>,
}

/// Where a [`FieldProbe`] reads its field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FieldSource {
    Density,
    Pressure,
    Velocity,
    Scalar(usize),
    Vector(usize),
}

impl FieldSource {
    /// Component `c` of the field at particle `b`.
    #[inline]
    fn get<V: Vector>(self, parts: &Particles<V>, b: usize, c: usize) -> f64 {
        match self {
            FieldSource::Density => parts.rho[b],
            FieldSource::Pressure => parts.p[b],
            FieldSource::Velocity => parts.vel[b].get(c),
            FieldSource::Scalar(col) => parts.fields.scalars[col][b],
            FieldSource::Vector(col) => parts.fields.vectors[col][b].get(c),
        }
    }
}

/// Every field probe: points, source, components, series and cadence; and their grid.
#[derive(Resource, Debug)]
pub struct FieldProbes<V: Vector> {
    probes: Vec<(Vec<V>, FieldSource, usize, usize, Cadence)>,
    grid: Option<NeighbourGrid<V>>,
}

impl Model for FieldProbe {
    const NAME: &'static str = "Field";
    const SLOT: Slot = Slot::Probe;
    fn validate(&self) -> Result<(), ParamError> {
        check_every(self.every)?;
        check_name(&self.name)?;
        match (&self.at, &self.from, &self.to, self.points) {
            (Some(at), None, None, None) => check_point("at", at),
            (None, Some(from), Some(to), Some(points)) => {
                ParamError::check_range("points", points as f64, 2.0, 10_000.0)?;
                check_point("from", from)?;
                check_point("to", to)
            }
            _ => Err(ParamError {
                field: "at".into(),
                value: "this combination of at, from, to and points".into(),
                expected: "either `at` (a point) or `from`, `to` and `points` (a line)".into(),
            }),
        }
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        let model = format!("Field probe `{}`", self.name);
        let fields = b.fields();
        let source = match self.field.as_str() {
            "density" => FieldSource::Density,
            "pressure" => FieldSource::Pressure,
            "velocity" => FieldSource::Velocity,
            name => match fields.get(name) {
                Some(spec) if spec.kind == crate::field::FieldKind::Scalar => {
                    FieldSource::Scalar(spec.column)
                }
                Some(spec) => FieldSource::Vector(spec.column),
                None => {
                    return Err(BuildError::MissingField {
                        field: name.to_string(),
                        reader: model,
                    });
                }
            },
        };
        b.declare_access(&model, SphSet::Output, &[self.field.as_str()], &[]);
        let components = match source {
            FieldSource::Velocity | FieldSource::Vector(_) => V::DIM,
            _ => 1,
        };
        let points: Vec<V> = match (&self.at, &self.from, &self.to, self.points) {
            (Some(at), ..) => {
                point_in_dimension::<V>("Field", &self.name, at)?;
                vec![V::from_slice(at)]
            }
            (None, Some(from), Some(to), Some(n)) => {
                if from.len() != V::DIM || to.len() != V::DIM {
                    return Err(BuildError::Unsupported {
                        model,
                        reason: format!("`from` and `to` need {} coordinates", V::DIM),
                    });
                }
                let (from, to) = (V::from_slice(from), V::from_slice(to));
                (0..n)
                    .map(|i| from + (to - from) * (i as f64 / (n - 1) as f64))
                    .collect()
            }
            _ => unreachable!("checked by validate"),
        };
        let axes = ["x", "y", "z"];
        let mut columns = vec!["t".to_string()];
        for i in 0..points.len() {
            for axis in &axes[..components] {
                let mut name = self.field.clone();
                if components > 1 {
                    name = format!("{name}_{axis}");
                }
                if self.at.is_none() {
                    name = format!("{name}_{i}");
                }
                columns.push(name);
            }
        }
        let columns: Vec<&str> = columns.iter().map(String::as_str).collect();
        let series = add_series(b, &self.name, &columns);
        let cadence = cadence(b, self.every);
        let probe = (points, source, components, series, cadence);
        let world = b.world_mut();
        if let Some(mut probes) = world.get_resource_mut::<FieldProbes<V>>() {
            probes.probes.push(probe);
        } else {
            world.insert_resource(FieldProbes {
                probes: vec![probe],
                grid: None,
            });
            crate::with_kernel!(b.kernel(), K => b.add_systems(SphSet::Output, sample_fields::<V, K>));
        }
        Ok(())
    }
}

/// Samples every field probe that is due.
pub fn sample_fields<V: Vector, K: KernelShape>(
    parts: Res<Particles<V>>,
    shared: Res<NeighbourGrid<V>>,
    kernel: Res<Kernel<K>>,
    clock: Res<SimClock>,
    mut probes: ResMut<FieldProbes<V>>,
    mut log: ResMut<ProbeLog>,
) {
    let FieldProbes { probes, grid } = &mut *probes;
    let mut built = false;
    for (points, source, components, series, cadence) in probes.iter_mut() {
        if !cadence.due(&clock) {
            continue;
        }
        let grid = current_grid(grid, &mut built, &shared, &parts.pos);
        let mut row = Vec::with_capacity(1 + points.len() * *components);
        row.push(clock.time);
        for x in points.iter() {
            for c in 0..*components {
                row.push(shepard(&parts, grid, &kernel, *x, |b| {
                    source.get(&parts, b, c)
                }));
            }
        }
        log.series[*series].rows.push(row);
    }
}

#[cfg(test)]
mod tests {
    use super::Cadence;
    use crate::simulation::SimClock;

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
