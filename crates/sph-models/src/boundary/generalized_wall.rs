//! The generalised wall boundary of Adami, Hu & Adams 2012 (J. Comput. Phys. 231, 7057):
//! layers of fixed dummy particles whose state is extrapolated from the fluid near them at
//! every evaluation, before the forces are computed. For a wall particle `w` and its fluid
//! neighbours `f` (eq. 27 and 22-23 there, with `r_wf = x_w - x_f`):
//!
//! `p_w = (sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf) / sum_f W_wf`,
//! `rho_w = EOS^-1(p_w)`,
//! and, for the viscous terms, the velocity `v_w = 2 v_wall - sum_f v_f W_wf / sum_f W_wf`
//! (no-slip) or `v_w = sum_f v_f W_wf / sum_f W_wf` (free-slip: no shear with the wall).
//!
//! `v_wall` is the wall particle's own velocity (zero, or that of its prescribed motion, see
//! [`crate::motion`]), `a_w` the acceleration of its prescribed motion (zero for a still wall
//! or one moving at constant velocity; in an accelerating tank it carries the pressure of the
//! fluid's effective gravity `g - a_w` into the wall). The ghost velocities `v_w`
//! live in a field of their own, `ghost_velocity`, which the walls show the pair terms in place
//! of their own velocities from the [`Boundaries`](SphSet::Boundaries) set of each evaluation
//! to its [`Constraints`](SphSet::Constraints) set ([`Particles::pair_velocity`]): the density
//! pass before it sees the walls' own velocities, the force pass the ghost ones, and `vel`
//! holds the walls' own velocities throughout. A wall particle with no fluid near it keeps the
//! background pressure. The pressure includes the body-force term, so the hydrostatic pressure
//! continues into the wall.

use crate::boundary::dynamic_particles::add_wall_particles;
use crate::eos::{TaitEos, TaitTable};
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sph_core::builder::{Gravity, SimBuilder};
use sph_core::clock::SimClock;
use sph_core::components::ArrayIndex;
use sph_core::field::{Column, Field, FieldDecl};
use sph_core::kernel::{Kernel, KernelShape};
use sph_core::model::{BuildError, Model, ParamError, Slot};
use sph_core::motion::{WallMotion, WallMotions};
use sph_core::neighbours::NeighbourList;
use sph_core::particles::Particles;
use sph_core::schedule::SphSet;
use sph_core::vector::Vector;

/// The tangential condition at a generalised wall.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Slip {
    /// The fluid sticks to the wall.
    #[default]
    NoSlip,
    /// No shear stress at the wall.
    FreeSlip,
}

/// Generalised wall boundary particles (Adami et al. 2012) around the tank and wall solids.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeneralizedWall {
    /// Number of particle layers in each wall (enough to fill the kernel support).
    #[serde(default = "default_layers")]
    pub layers: u32,
    /// Tangential condition (default no-slip).
    #[serde(default)]
    pub slip: Slip,
}

fn default_layers() -> u32 {
    3
}

impl Default for GeneralizedWall {
    fn default() -> Self {
        GeneralizedWall {
            layers: default_layers(),
            slip: Slip::NoSlip,
        }
    }
}

/// The velocity each particle shows the force pass's pair terms: a fluid particle's own, a
/// wall particle's ghost velocity `v_w` (see [the module](self)).
pub struct GhostVelocity;
impl Field for GhostVelocity {
    const NAME: &'static str = "ghost_velocity";
    type Value<V: Vector> = V;
}

/// What [`extrapolate_wall_state`] needs besides the arrays, and its reused buffer.
#[derive(Resource, Clone, Debug)]
pub struct WallExtrapolation<V: Vector> {
    /// The reference material's equation of state (walls are made of it).
    pub eos: TaitEos,
    /// The tangential condition.
    pub slip: Slip,
    /// The [`GhostVelocity`] column.
    pub ghost: Column<V>,
    /// Pressure and velocity of each wall particle, before they are written.
    states: Vec<(f64, V)>,
    /// The effective gravity `g - a_w` of each wall particle, in a scene with moving walls
    /// (empty otherwise: every wall then takes `g`).
    gravity: Vec<V>,
}

impl Model for GeneralizedWall {
    const NAME: &'static str = "GeneralizedWall";
    const SLOT: Slot = Slot::Boundary;
    const FIELDS: &'static [&'static str] = &[GhostVelocity::NAME];
    fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_range("layers", self.layers as f64, 1.0, 10.0)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        let eos = b
            .world_mut()
            .get_resource::<TaitTable>()
            .map(|t| t.0[0])
            .ok_or_else(|| BuildError::Requires {
                model: Self::NAME.into(),
                needs: "the Tait equation of state".into(),
            })?;
        add_wall_particles(b, self.layers as usize, Self::NAME)?;
        let ghost =
            b.declare_field::<GhostVelocity>(FieldDecl::new(Self::NAME, V::ZERO).internal());
        b.insert_resource(WallExtrapolation::<V> {
            eos,
            slip: self.slip,
            ghost,
            states: Vec::new(),
            gravity: Vec::new(),
        });
        b.declare_access(
            Self::NAME,
            SphSet::Boundaries,
            &["position", "velocity", "density", "pressure"],
            &[GhostVelocity::NAME, "density", "pressure"],
        );
        b.use_neighbour_list();
        sph_core::with_kernel!(b.kernel(), K => b.add_systems(SphSet::Boundaries, extrapolate_wall_state::<V, K>));
        b.add_systems(SphSet::Constraints, show_own_velocity::<V>);
        Ok(())
    }
}

/// The prescribed motions (present in a scene with moving walls), the clock they are
/// evaluated at, and each moving wall particle's slot and motion.
pub type MovingWalls<'w, 's, V> = (
    Option<Res<'w, WallMotions<V>>>,
    Res<'w, SimClock>,
    Query<'w, 's, (&'static ArrayIndex, &'static WallMotion<V>)>,
);

/// Sets every wall particle's pressure, density and ghost velocity from the fluid near it,
/// copies the fluid's velocities into the ghost-velocity column, and shows that column to the
/// pair terms.
pub fn extrapolate_wall_state<V: Vector, K: KernelShape>(
    mut parts: ResMut<Particles<V>>,
    list: Res<NeighbourList>,
    kernel: Res<Kernel<K>>,
    gravity: Res<Gravity<V>>,
    mut wall: ResMut<WallExtrapolation<V>>,
    (motions, clock, moving): MovingWalls<V>,
) {
    let p = &mut *parts;
    let nf = p.n_fluid;
    let (pos, rho, vel, pf) = (&p.pos, &p.rho, &p.vel, &p.p);
    let g = gravity.0;
    let WallExtrapolation {
        eos,
        slip,
        ghost,
        states,
        gravity: effective,
    } = &mut *wall;
    let (eos, slip, ghost) = (*eos, *slip, *ghost);
    if let Some(motions) = motions {
        effective.clear();
        effective.resize(p.len() - nf, g);
        for (slot, m) in &moving {
            effective[slot.0 as usize - nf] = g - motions.acceleration(m.motion, &clock);
        }
    }
    let effective = &effective[..];
    // The fluid state is read while the wall states are computed, then they are written.
    states.resize(p.len() - nf, (0.0, V::ZERO));
    states
        .par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(i, out)| {
            let w = nf + i;
            let (mut sw, mut sp, mut sv, mut srho_r) = (0.0, 0.0, V::ZERO, V::ZERO);
            list.for_each(pos, w, |f, r_wf, _| {
                if f < nf {
                    let wk = kernel.w(r_wf.length());
                    sw += wk;
                    sp += pf[f] * wk;
                    sv += vel[f] * wk;
                    srho_r += r_wf * (rho[f] * wk);
                }
            });
            *out = if sw > 0.0 {
                let g = effective.get(i).copied().unwrap_or(g);
                let pressure = (sp + g.dot(srho_r)) / sw;
                let mean = sv * (1.0 / sw);
                let v = match slip {
                    Slip::NoSlip => vel[w] * 2.0 - mean,
                    Slip::FreeSlip => mean,
                };
                (pressure, v)
            } else {
                (eos.background, V::ZERO)
            };
        });
    for (i, (pressure, _)) in states.iter().enumerate() {
        p.p[nf + i] = *pressure;
        p.rho[nf + i] = eos.density(*pressure);
    }
    show_ghost_velocities(p, ghost, states.iter().map(|s| s.1));
}

/// Fills the ghost-velocity column `ghost` with each fluid particle's own velocity and each
/// wall particle's ghost velocity (`walls`, in order), and shows it to the pair terms
/// ([`Particles::show_velocity`]); shared by the wall models that show ghost velocities.
pub fn show_ghost_velocities<V: Vector>(
    p: &mut Particles<V>,
    ghost: Column<V>,
    walls: impl Iterator<Item = V>,
) {
    let nf = p.n_fluid;
    let vel = std::mem::take(&mut p.vel);
    let shown = p.field_mut(ghost);
    shown[..nf].copy_from_slice(&vel[..nf]);
    for (v, ghost_v) in shown[nf..].iter_mut().zip(walls) {
        *v = ghost_v;
    }
    p.vel = vel;
    p.show_velocity(ghost);
}

/// Shows the pair terms the particles' own velocities again once the forces have read the
/// ghost velocities, so that the next evaluation's density pass starts from them.
pub fn show_own_velocity<V: Vector>(mut parts: ResMut<Particles<V>>) {
    parts.show_own_velocity();
}
