//! Wall treatments.

pub mod dynamic;

pub use dynamic::DynamicBoundary;
