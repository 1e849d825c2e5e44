//! Wall treatments.

pub mod adami2012;
pub mod dynamic;

pub use adami2012::{GeneralizedWall, Slip};
pub use dynamic::DynamicBoundary;
