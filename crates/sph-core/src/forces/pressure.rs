//! Symmetric pressure gradient (Monaghan 1992, eq. 3.1):
//! `dv_a/dt = - sum_b m_b (P_a / rho_a^2 + P_b / rho_b^2) grad_a W_ab`.
//!
//! Antisymmetric in a and b, so it conserves linear momentum exactly (to round-off).

use crate::builder::SimBuilder;
use crate::interaction::{Neighbour, PairStage, PairSum, PairTerm};
use crate::model::{BuildError, Model, Slot};
use crate::particles::Particles;
use crate::vector::Vector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The pressure force of the momentum equation; every scene has it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PressureGradient;

impl Model for PressureGradient {
    const NAME: &'static str = "PressureGradient";
    const SLOT: Slot = Slot::Force;
    const HAS_PARAMS: bool = false;
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        b.add_pair_term(PairStage::Forces, PressureTerm::default());
        Ok(())
    }
}

/// The pressure term of the pair pass; keeps `P_b / rho_b^2` of every particle for the pass
/// under way.
#[derive(Default)]
struct PressureTerm {
    p_rho2: Vec<f64>,
}

impl<V: Vector> PairTerm<V> for PressureTerm {
    fn name(&self) -> String {
        "pressure_gradient".into()
    }

    fn reads(&self) -> Vec<&'static str> {
        vec!["position", "mass", "density", "pressure"]
    }

    fn writes(&self) -> Vec<&'static str> {
        vec!["acceleration"]
    }

    fn prepare(&mut self, parts: &Particles<V>) {
        self.p_rho2.resize(parts.len(), 0.0);
        self.p_rho2
            .par_iter_mut()
            .zip(parts.p.par_iter().zip(parts.rho.par_iter()))
            .with_min_len(1024)
            .for_each(|(q, (p, rho))| *q = p / (rho * rho));
    }

    #[inline(always)]
    fn add(&self, p: &Particles<V>, a: usize, nbrs: &[Neighbour<V>], sum: &mut PairSum<V>) {
        if !p.is_fluid(a) {
            return;
        }
        // Cut to one length, so that one bounds check on `b` serves both.
        let (mass, q) = (&p.mass[..p.len()], &self.p_rho2[..p.len()]);
        let qa = q[a];
        let mut s = V::ZERO;
        for n in nbrs {
            s -= n.r * (n.f * mass[n.b] * (qa + q[n.b]));
        }
        sum.acc += s;
    }

    fn symmetric(&self) -> bool {
        true
    }

    /// Walls take no acceleration.
    fn wall_pairs(&self) -> bool {
        false
    }

    #[inline(always)]
    fn add_pairs(
        &self,
        p: &Particles<V>,
        a: usize,
        nbrs: &[Neighbour<V>],
        sum: &mut PairSum<V>,
        reaction: &mut [PairSum<V>],
    ) {
        // Cut to one length, so that one bounds check on `b` serves both.
        let (mass, q) = (&p.mass[..p.len()], &self.p_rho2[..p.len()]);
        let (qa, m_a) = (q[a], mass[a]);
        let mut s = V::ZERO;
        for (n, r) in nbrs.iter().zip(reaction) {
            // The same factor both ways; grad_b W_ba = -grad_a W_ab. (Walls' shares are
            // dropped with their accelerations.)
            let fq = n.f * (qa + q[n.b]);
            s -= n.r * (fq * mass[n.b]);
            r.acc += n.r * (fq * m_a);
        }
        sum.acc += s;
    }
}
