//! Helpers shared by the cross-crate tests: those of the validation suite (reference data,
//! scenes, runs), re-exported.

pub use sph_validate::support::*;
