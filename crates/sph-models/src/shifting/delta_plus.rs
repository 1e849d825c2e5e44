//! The particle shifting and the tensile-instability control of delta-plus SPH (Sun,
//! Colagrossi, Marrone & Zhang 2017, Comput. Methods Appl. Mech. Eng. 315, 25-49, with the
//! coefficient of Sun, Colagrossi & Zhang 2018, Theor. Appl. Mech. Lett. 8, 115, eq. 9). With
//! `Continuity(diffusion: Antuono(delta))` it makes the delta-plus scheme.
//!
//! ```text
//! lambda_a = smallest eigenvalue of B_a = sum_b V_b (x_b - x_a) (x) grad_a W_ab   (Marrone 2010)
//! n_a      = nu_a / |nu_a|,  nu_a = -B_a^-1 sum_b grad_a W_ab V_b                     (Marrone 2010)
//! dr_a     = -CFL Ma (2h)^2 sum_b [1 + R (W_ab / W(dx))^n] grad_a W_ab m_b / (rho_a + rho_b)
//! CFL Ma   = dt v_max / h,  R = 0.2,  n = 4
//! shift    = 0 if lambda_a < free_surface;  (I - n_a n_a) dr_a if lambda_a <= surface_region;  dr_a otherwise
//! shift   -= n_w,a (n_w,a . shift)  where n_w,a . shift < 0
//! n_w,a    = mu_a / |mu_a|,  mu_a = -sum_{b wall} V_b grad_a W_ab
//! ```
//!
//! `v_max` is the largest fluid speed of the step; the shift is added to each fluid position
//! after the last stage of a step (velocities and densities are not corrected: the shift is
//! small, `O(Ma dx)` per step). On a flat free surface `lambda` is about 0.5, inside the fluid
//! about 1: surface particles are shifted along the surface only, splashes (`lambda` below
//! `free_surface`) not at all, so the shifting does not pull the fluid apart at its surface.
//! The thresholds 0.4 and 0.75 are those of delta-plus SPH implementations (the PST of
//! Sun et al. 2017 as ported to PySPH); both can be set.
//!
//! **Walls.** A shift never moves a particle towards the walls within its support (unless
//! `towards_walls: true`, the scheme of Sun et al.): the part of the shift along `-n_w`
//! (`n_w` the normal of those walls, out of them, from the kernel gradient summed over the
//! wall particles alone; field `wall_normal`) is taken off, the part away from them and along
//! them kept. This is this project's rule, not Sun et al.'s (their
//! walls are ghost particles mirrored from the fluid, which answer a particle's approach; the
//! wall particles here are fixed and do not): without it, on Lobovsky's dam break at 1,800
//! particles with Antuono's diffusion, the wall-pressure noise at sensor 1 was 107 % of
//! `rho g H` with mDBC walls, 20.2 % with dynamic boundary particles and 25 % with the
//! generalised walls; with it 10.5 %, 14.2 % and 7.2 % (no shifting: 21.3 % with mDBC;
//! docs/tradeoffs.md). A shift away from a wall is kept so that a particle crowded by the
//! one between it and the wall is still moved apart from it.
//!
//! **Tensile-instability control** (Sun et al. 2017, section 2.2; Sun et al. 2018, eq. 2): where
//! the pressure of a fluid particle away from the free surface (`lambda_a > surface_region`)
//! is negative, its pressure force uses `|p_a|`,
//! `dv_a/dt = -sum_b m_b (|p_a| / rho_a^2 + p_b / rho_b^2) grad_a W_ab`, so that a region under
//! tension does not clump: a uniform tension exerts no force, where the symmetric form pulls
//! neighbours together. Added to the symmetric pressure term as the difference
//! `2 (p_a / rho_a^2) m_b grad_a W_ab` (a pair term of its own, `tensile_control`); it gives up
//! the exact conservation of momentum where it acts. At the free surface the symmetric form
//! stays: there the negative pressure holds the surface together.
//!
//! Fields: `surface_lambda` (shown in frames), `surface_normal`, `wall_normal` (not with
//! `towards_walls: true`) and `shifting_gradient` (the sum of `dr`; the last three internal),
//! computed by field terms that share one neighbour loop each evaluation (fluid particles
//! with all their neighbours, so that walls complete a neighbourhood). The normal is Marrone
//! et al. 2010's, the renormalised gradient of the kernel sum, where Sun et al. 2017 take the
//! renormalised gradient of `lambda`: the same direction on a flat surface, and one neighbour
//! loop instead of two (the second, which needs every neighbour's `lambda`, made the step 1.6
//! times as long; 2026-12-24).

use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sph_core::builder::SimBuilder;
use sph_core::clock::SimClock;
use sph_core::field::{Column, Field, FieldDecl};
use sph_core::field_pass::FieldTerm;
use sph_core::interaction::{Acceleration, Neighbour, PairStage, PairTerm};
use sph_core::kernel::{Kernel, KernelShape};
use sph_core::model::{BuildError, Model, ParamError, Slot};
use sph_core::neighbours::NeighbourGrid;
use sph_core::particles::Particles;
use sph_core::schedule::SphSet;
use sph_core::simulation::StageCount;
use sph_core::vector::Vector;

use crate::renormalisation::GradientSums;

/// Marrone et al. 2010's free-surface indicator `lambda` (1 inside the fluid, about 0.5 on a
/// flat free surface).
pub struct SurfaceLambda;
impl Field for SurfaceLambda {
    const NAME: &'static str = "surface_lambda";
    type Value<V: Vector> = f64;
}

/// The unit normal to the free surface, out of the fluid.
pub struct SurfaceNormal;
impl Field for SurfaceNormal {
    const NAME: &'static str = "surface_normal";
    type Value<V: Vector> = V;
}

/// The unit normal to the walls within a fluid particle's support, into the fluid (zero
/// where none is near).
pub struct WallNormal;
impl Field for WallNormal {
    const NAME: &'static str = "wall_normal";
    type Value<V: Vector> = V;
}

/// `sum_b [1 + R (W_ab / W(dx))^n] grad_a W_ab m_b / (rho_a + rho_b)` (1/m).
pub struct ShiftingGradient;
impl Field for ShiftingGradient {
    const NAME: &'static str = "shifting_gradient";
    type Value<V: Vector> = V;
}

/// Delta-plus SPH's particle shifting and tensile-instability control (see [the module](self)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeltaPlus {
    /// Particles with `lambda` below this are on the free surface and not shifted (default 0.4).
    #[serde(default = "default_free_surface")]
    pub free_surface: f64,
    /// Particles with `lambda` up to this are near the free surface: shifted along it only,
    /// and the tensile-instability control leaves them alone (default 0.75).
    #[serde(default = "default_surface_region")]
    pub surface_region: f64,
    /// Whether the pressure force of particles under tension away from the surface uses
    /// `|p_a|` (default true).
    #[serde(default = "default_tensile_control")]
    pub tensile_control: bool,
    /// Whether a shift may move a particle towards the walls within its support (default
    /// false: that part is taken off, see [the module](self)).
    #[serde(default)]
    pub towards_walls: bool,
}

fn default_free_surface() -> f64 {
    0.4
}
fn default_surface_region() -> f64 {
    0.75
}
fn default_tensile_control() -> bool {
    true
}

impl Default for DeltaPlus {
    fn default() -> Self {
        DeltaPlus {
            free_surface: default_free_surface(),
            surface_region: default_surface_region(),
            tensile_control: default_tensile_control(),
            towards_walls: false,
        }
    }
}

/// The anti-clumping term `R (W_ab / W(dx))^n` (Monaghan 2000's form).
const R: f64 = 0.2;
const N: i32 = 4;

impl Model for DeltaPlus {
    const NAME: &'static str = "DeltaPlus";
    const SLOT: Slot = Slot::Shifting;
    const FIELDS: &'static [&'static str] = &[
        "surface_lambda",
        "surface_normal",
        "wall_normal",
        "shifting_gradient",
    ];
    fn validate(&self) -> Result<(), ParamError> {
        ParamError::check_range("surface_region", self.surface_region, 0.0, 1.0)?;
        ParamError::check_range("free_surface", self.free_surface, 0.0, self.surface_region)
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        let (dx, h) = (b.config().dx, b.config().h);
        let lambda = b.declare_field::<SurfaceLambda>(FieldDecl::new(Self::NAME, 0.0));
        let normal =
            b.declare_field::<SurfaceNormal>(FieldDecl::new(Self::NAME, V::ZERO).internal());
        let wall = (!self.towards_walls)
            .then(|| b.declare_field::<WallNormal>(FieldDecl::new(Self::NAME, V::ZERO).internal()));
        let gradient =
            b.declare_field::<ShiftingGradient>(FieldDecl::new(Self::NAME, V::ZERO).internal());
        b.add_field_term(Lambda);
        b.add_field_term(Normal);
        if wall.is_some() {
            b.add_field_term(WallSide);
        }
        sph_core::with_kernel!(b.kernel(), K => {
            let kernel = Kernel::<K>::new(h, V::DIM);
            b.add_field_term(Concentration { w_dx: kernel.w(dx), kernel });
        });
        if self.tensile_control {
            b.add_pair_term(
                PairStage::Forces,
                TensileControl {
                    lambda,
                    interior: self.surface_region,
                    q: Vec::new(),
                },
            );
        }
        b.insert_resource(Shifting::<V> {
            lambda,
            normal,
            wall,
            gradient,
            params: *self,
            h,
            shifts: Vec::new(),
        });
        let mut reads = vec!["velocity", "surface_lambda", "surface_normal"];
        reads.extend(wall.is_some().then_some("wall_normal"));
        reads.push("shifting_gradient");
        b.declare_access(Self::NAME, SphSet::Constraints, &reads, &["position"]);
        b.add_systems(SphSet::Constraints, delta_plus_shift::<V>);
        Ok(())
    }
}

/// `lambda_a`: the smallest eigenvalue of `B_a`, over all neighbours.
struct Lambda;

impl<V: Vector> FieldTerm<V> for Lambda {
    type Out = f64;
    type Sum = GradientSums<V>;
    fn writes(&self) -> &'static str {
        "surface_lambda"
    }
    fn reads(&self) -> Vec<&'static str> {
        vec!["position", "mass", "density"]
    }
    #[inline]
    fn pair(&self, p: &Particles<V>, _a: usize, n: &Neighbour<V>) -> GradientSums<V> {
        GradientSums::pair(n, p.mass[n.b] / p.rho[n.b], 0.0)
    }
    fn finish(&self, _: &Particles<V>, _a: usize, s: GradientSums<V>) -> f64 {
        s.smallest_eigenvalue()
    }
}

/// `n_a`: minus the renormalised gradient of the kernel sum, over all neighbours,
/// normalised (zero where it vanishes).
struct Normal;

impl<V: Vector> FieldTerm<V> for Normal {
    type Out = V;
    type Sum = GradientSums<V>;
    fn writes(&self) -> &'static str {
        "surface_normal"
    }
    fn reads(&self) -> Vec<&'static str> {
        vec!["position", "mass", "density"]
    }
    #[inline]
    fn pair(&self, p: &Particles<V>, _a: usize, n: &Neighbour<V>) -> GradientSums<V> {
        GradientSums::pair(n, p.mass[n.b] / p.rho[n.b], -1.0)
    }
    fn finish(&self, _: &Particles<V>, _a: usize, s: GradientSums<V>) -> V {
        s.renormalised().unit_or_zero()
    }
}

/// `n_w,a`: minus the kernel gradient summed over the wall particles alone, normalised
/// (zero where no wall particle is within the support).
struct WallSide;

impl<V: Vector> FieldTerm<V> for WallSide {
    type Out = V;
    type Sum = V;
    fn writes(&self) -> &'static str {
        "wall_normal"
    }
    fn reads(&self) -> Vec<&'static str> {
        vec!["position", "mass", "density"]
    }
    #[inline]
    fn pair(&self, p: &Particles<V>, _a: usize, n: &Neighbour<V>) -> V {
        if n.b < p.n_fluid {
            return V::ZERO;
        }
        n.r * (-n.f * p.mass[n.b] / p.rho[n.b])
    }
    fn finish(&self, _: &Particles<V>, _a: usize, g: V) -> V {
        g.unit_or_zero()
    }
}

/// The sum of `dr_a` without its coefficient, over all neighbours.
struct Concentration<K: KernelShape> {
    kernel: Kernel<K>,
    w_dx: f64,
}

impl<V: Vector, K: KernelShape> FieldTerm<V> for Concentration<K> {
    type Out = V;
    type Sum = V;
    fn writes(&self) -> &'static str {
        "shifting_gradient"
    }
    fn reads(&self) -> Vec<&'static str> {
        vec!["position", "mass", "density"]
    }
    #[inline]
    fn pair(&self, p: &Particles<V>, a: usize, n: &Neighbour<V>) -> V {
        let w = self.kernel.w(n.r2.sqrt());
        let clump = 1.0 + R * (w / self.w_dx).powi(N);
        n.r * (n.f * clump * p.mass[n.b] / (p.rho[a] + p.rho[n.b]))
    }
    fn finish(&self, _: &Particles<V>, _a: usize, sum: V) -> V {
        sum
    }
}

/// The tensile-instability control: to a fluid particle `a` with `p_a < 0` and
/// `lambda_a > surface_region`, `-2 m_b (p_a / rho_a^2) F_ab r_ab` more than the symmetric
/// pressure term gives (so that its pressure enters as `|p_a|`); likewise to `b`.
struct TensileControl {
    lambda: Column<f64>,
    interior: f64,
    /// `p / rho^2` where the control acts, zero elsewhere.
    q: Vec<f64>,
}

impl<V: Vector> PairTerm<V> for TensileControl {
    type Rate = Acceleration<V>;

    fn name(&self) -> String {
        "tensile_control".into()
    }

    fn reads(&self) -> Vec<&'static str> {
        vec!["position", "mass", "density", "pressure", "surface_lambda"]
    }

    fn prepare(&mut self, parts: &Particles<V>) {
        let lambda = parts.field(self.lambda);
        let (nf, interior) = (parts.n_fluid, self.interior);
        self.q.resize(parts.len(), 0.0);
        self.q
            .par_iter_mut()
            .enumerate()
            .with_min_len(1024)
            .for_each(|(a, q)| {
                let (p, rho) = (parts.p[a], parts.rho[a]);
                *q = if a < nf && p < 0.0 && lambda[a] > interior {
                    p / (rho * rho)
                } else {
                    0.0
                };
            });
    }

    #[inline(always)]
    fn pair(&self, p: &Particles<V>, a: usize, n: &Neighbour<V>) -> Self::Rate {
        self.both(p, a, n).0
    }

    #[inline(always)]
    fn both(&self, p: &Particles<V>, a: usize, n: &Neighbour<V>) -> (Self::Rate, Self::Rate) {
        let (qa, qb) = (self.q[a], self.q[n.b]);
        let g = n.r * (2.0 * n.f);
        (
            Acceleration(g * (qa * p.mass[n.b])),
            Acceleration(g * -(qb * p.mass[a])),
        )
    }
}

/// The model's columns and parameters.
#[derive(Resource, Debug)]
pub struct Shifting<V: Vector> {
    lambda: Column<f64>,
    normal: Column<V>,
    /// `wall_normal`, unless `towards_walls`.
    wall: Option<Column<V>>,
    gradient: Column<V>,
    params: DeltaPlus,
    h: f64,
    shifts: Vec<V>,
}

/// After the last stage of a step: each fluid particle moves by its shift (see [the
/// module](self)), wrapped across periodic seams.
pub fn delta_plus_shift<V: Vector>(
    mut parts: ResMut<Particles<V>>,
    mut model: ResMut<Shifting<V>>,
    (clock, stages, grid): (Res<SimClock>, Res<StageCount>, Res<NeighbourGrid<V>>),
) {
    if clock.stage + 1 != stages.0 {
        return;
    }
    let p = &mut *parts;
    let nf = p.n_fluid;
    let Shifting {
        lambda,
        normal,
        wall,
        gradient,
        params,
        h,
        shifts,
    } = &mut *model;
    let v_max = p.vel[..nf]
        .par_iter()
        .map(|v| v.length_squared())
        .reduce(|| 0.0, f64::max)
        .sqrt();
    let k = -4.0 * clock.dt * v_max * *h;
    let (lambda, normal, gradient) = (p.field(*lambda), p.field(*normal), p.field(*gradient));
    let wall = wall.map(|w| p.field(w));
    shifts.resize(nf, V::ZERO);
    shifts
        .par_iter_mut()
        .enumerate()
        .with_min_len(1024)
        .for_each(|(a, s)| {
            let dr = gradient[a] * k;
            // Towards a wall, only along it.
            let dr = match wall {
                Some(n_w) if n_w[a].dot(dr) < 0.0 => dr - n_w[a] * n_w[a].dot(dr),
                _ => dr,
            };
            *s = if lambda[a] < params.free_surface {
                V::ZERO
            } else if lambda[a] <= params.surface_region {
                dr - normal[a] * normal[a].dot(dr)
            } else {
                dr
            };
        });
    let per = grid.periodicity();
    p.pos[..nf]
        .par_iter_mut()
        .zip(shifts.par_iter())
        .with_min_len(1024)
        .for_each(|(x, s)| *x = per.wrap(*x + *s));
}
