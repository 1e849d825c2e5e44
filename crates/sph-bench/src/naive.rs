//! The naive all-pairs evaluation of the notes the project started from: every particle
//! tests every other, `O(N^2)` distance checks per step, with the pair sums of
//! [`reference`](crate::reference). It shows what the cell grid saves.

use crate::reference::{Pairs, Reference};
use rayon::prelude::*;

/// Pressures, then every particle's density rate and acceleration, testing all pairs.
pub fn evaluate(r: &mut Reference) {
    r.pressures();
    let (mut drho, mut acc) = (
        std::mem::take(&mut r.state.drho),
        std::mem::take(&mut r.state.acc),
    );
    let pair = Pairs::new(r);
    let n = r.state.pos.len();
    drho.par_iter_mut()
        .zip(acc.par_iter_mut())
        .enumerate()
        .with_min_len(64)
        .for_each(|(a, out)| pair.sum(a, 0..n, out));
    r.state.drho = drho;
    r.state.acc = acc;
}
