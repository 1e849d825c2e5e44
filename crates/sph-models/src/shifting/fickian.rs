//! Particle shifting: at the end of every step each fluid particle moves a little down the
//! gradient of the particle concentration, which keeps the distribution regular where the flow
//! stretches it (Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231, 1499; with the
//! anti-clumping term and the velocity-scaled coefficient of Skillen et al. 2013, Comput.
//! Methods Appl. Mech. Eng. 265, 163):
//!
//! `dr_a = -D_a grad C_a`, `grad C_a = sum_b V_b (1 + R (W_ab / W(dx))^n) grad_a W_ab`,
//! `D_a = A h |v_a| dt`, with `V_b = m_b / rho_b`, `R = 0.2`, `n = 4`.
//!
//! Near a free surface the concentration gradient points out of the fluid, so particles whose
//! position divergence `div r_a = -sum_b V_b r_ab . grad_a W_ab` is below `surface_threshold`
//! (about `d` inside the fluid) are not shifted. Each shift is limited to `max_shift dx`.
//! Velocities and densities are not corrected to the new positions (first-order accurate in
//! the shift, as in Lind et al.).
//!
//! **Walls.** With `towards_walls: false` a shift never moves a particle towards the walls
//! within its support, as in [`DeltaPlus`](super::delta_plus): `dr_a -= n_w (n_w . dr_a)`
//! where `n_w . dr_a < 0`, with `n_w = mu_a / |mu_a|`, `mu_a = -sum_{b wall} V_b grad_a W_ab`
//! (this project's rule, not Lind et al.'s). Measured 2026-12-25 (docs/tradeoffs.md): on
//! Lobovsky's dam break at 1,800 particles with mDBC walls it takes the wall-pressure noise
//! at sensor 1 from 27.5 % to 6.71 % of `rho g H` (13.7 % without shifting), with dynamic
//! boundary particles from 5.81 % to 6.30 %; but it moves the lid-driven cavity's centre-line
//! `v` from 13.4 % to 20.7 % off Ghia et al. 1982 (a closed box, where the shifting then only
//! ever pushes the fluid off the walls) and the dam-break front from 4.41 % to 4.84 % off
//! DualSPHysics. So it is off by default (Lind et al.'s scheme); set it for wall loads with mDBC.

use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sph_core::builder::{FluidProperties, SimBuilder};
use sph_core::clock::SimClock;
use sph_core::kernel::{Kernel, KernelShape};
use sph_core::model::{BuildError, Model, ParamError, Slot};
use sph_core::neighbours::{NeighbourGrid, NeighbourList};
use sph_core::particles::Particles;
use sph_core::schedule::SphSet;
use sph_core::simulation::StageCount;
use sph_core::vector::Vector;

/// Fickian particle shifting.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fickian {
    /// The coefficient `A` of `D = A h |v| dt` (default 2).
    #[serde(default = "default_coefficient")]
    pub coefficient: f64,
    /// Particles with `div r` below this are taken as at a free surface and not shifted
    /// (default 1.5 in 2D, 2.4 in 3D when left out).
    #[serde(default)]
    pub surface_threshold: Option<f64>,
    /// Largest shift per step, as a fraction of `dx` (default 0.1).
    #[serde(default = "default_max_shift")]
    pub max_shift: f64,
    /// Whether a shift may move a particle towards the walls within its support (default
    /// true; `false` takes that part off, see [the module](self)).
    #[serde(default = "default_towards_walls")]
    pub towards_walls: bool,
}

fn default_towards_walls() -> bool {
    true
}

fn default_coefficient() -> f64 {
    2.0
}

fn default_max_shift() -> f64 {
    0.1
}

impl Default for Fickian {
    fn default() -> Self {
        Fickian {
            coefficient: default_coefficient(),
            surface_threshold: None,
            max_shift: default_max_shift(),
            towards_walls: default_towards_walls(),
        }
    }
}

impl Model for Fickian {
    const NAME: &'static str = "Fickian";
    const SLOT: Slot = Slot::Shifting;
    fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_range("coefficient", self.coefficient, 0.0, 100.0)?;
        if let Some(t) = self.surface_threshold {
            ParamError::check_range("surface_threshold", t, 0.0, 3.0)?;
        }
        ParamError::check_range("max_shift", self.max_shift, 0.0, 0.5)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        let threshold = self
            .surface_threshold
            .unwrap_or(if V::DIM == 2 { 1.5 } else { 2.4 });
        b.insert_resource(ShiftingState::<V> {
            params: *self,
            threshold,
            shifts: Vec::new(),
        });
        b.use_neighbour_list();
        sph_core::with_kernel!(b.kernel(), K => b.add_systems(SphSet::Constraints, shift_particles::<V, K>));
        Ok(())
    }
}

/// Parameters and the reused buffer of [`shift_particles`].
#[derive(Resource, Debug)]
pub struct ShiftingState<V: Vector> {
    params: Fickian,
    threshold: f64,
    shifts: Vec<V>,
}

/// Anti-clumping term of Skillen et al. 2013: `R (W_ab / W(dx))^n`.
const ANTI_CLUMP_R: f64 = 0.2;
const ANTI_CLUMP_N: i32 = 4;

/// Shifts the fluid particles after the last stage of a step.
pub fn shift_particles<V: Vector, K: KernelShape>(
    mut parts: ResMut<Particles<V>>,
    mut state: ResMut<ShiftingState<V>>,
    list: Res<NeighbourList>,
    kernel: Res<Kernel<K>>,
    props: Res<FluidProperties>,
    (clock, stages, grid): (Res<SimClock>, Res<StageCount>, Res<NeighbourGrid<V>>),
) {
    if clock.stage + 1 != stages.0 {
        return;
    }
    let p = &mut *parts;
    let nf = p.n_fluid;
    let (pos, vel, mass, rho) = (&p.pos, &p.vel, &p.mass, &p.rho);
    let ShiftingState {
        params,
        threshold,
        shifts,
    } = &mut *state;
    let w_dx = kernel.w(props.dx);
    let limit = params.max_shift * props.dx;
    let scale = params.coefficient * props.h * clock.dt;
    let keep_off = !params.towards_walls;
    shifts.resize(nf, V::ZERO);
    shifts
        .par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(a, out)| {
            let (mut grad, mut div, mut wall) = (V::ZERO, 0.0, V::ZERO);
            list.for_each(pos, a, |b, r_ab, f| {
                let volume = mass[b] / rho[b];
                let w = kernel.w(r_ab.length());
                let clump = 1.0 + ANTI_CLUMP_R * (w / w_dx).powi(ANTI_CLUMP_N);
                grad += r_ab * (volume * clump * f);
                div -= volume * f * r_ab.length_squared();
                if keep_off && b >= nf {
                    wall -= r_ab * (volume * f);
                }
            });
            *out = if div < *threshold {
                V::ZERO
            } else {
                let d = grad * -(scale * vel[a].length());
                // Towards a wall, only along it (`wall`, zero unless `keep_off`, need not be
                // normalised here).
                let off = wall.dot(d);
                let d = if off < 0.0 {
                    d - wall * (off / wall.length_squared())
                } else {
                    d
                };
                let len = d.length();
                if len > limit { d * (limit / len) } else { d }
            };
        });
    let per = grid.periodicity();
    p.pos[..nf]
        .par_iter_mut()
        .zip(shifts.par_iter())
        .for_each(|(x, d)| *x = per.wrap(*x + *d));
}
