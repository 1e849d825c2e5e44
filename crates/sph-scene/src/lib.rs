//! # sph-scene
//!
//! The RON scene format ([`Scene`]), reading it with the file, line and column of every error
//! ([`parse_file`]), checking it before any step ([`validate()`]), `--set` overrides
//! ([`apply_overrides`]) and building a simulation from it ([`build()`]).
//!
//! ```
//! use sph_core::model::Registry;
//! use std::path::Path;
//!
//! let text = r#"(
//!     dimension: 2,
//!     resolution: (dx: 0.05),
//!     fluid: (density: 1000.0, sound_speed: SqrtGH(20.0)),
//!     gravity: [0.0, -9.81],
//!     tank: (min: [0.0, 0.0], max: [1.0, 1.0]),
//!     blocks: [Box(min: [0.0, 0.0], max: [1.0, 0.5])],
//!     density: Continuity(diffusion: Fourtakas(delta: 0.1)),
//!     viscosity: Artificial(alpha: 0.02),
//!     boundaries: [DynamicParticles(layers: 3)],
//!     integrator: Symplectic,
//!     end_time: 0.01,
//! )"#;
//! let registry = Registry::with_builtins();
//! let scene = sph_scene::parse_str(text, Path::new("tank.ron"), &registry).unwrap();
//! let scene = sph_scene::apply_overrides(&scene, &["end_time=0.002".into()], &registry).unwrap();
//! let mut sim = sph_scene::build(&scene, &Default::default()).unwrap();
//! sph_scene::with_sim!(&mut sim, s => s.run_until(scene.end_time, |_| {}).unwrap());
//! assert!((sph_scene::with_sim!(&sim, s => s.time()) - 0.002).abs() < 1e-12);
//! ```

pub mod build;
pub mod error;
pub mod locate;
pub mod overrides;
pub mod parse;
pub mod schema;
pub mod slots;
pub mod validate;

pub use build::{AnySimulation, BuildOptions, Derived, build, build_dim, derive};
pub use error::SceneError;
pub use overrides::apply_overrides;
pub use parse::{load, parse_file, parse_str, ron_options, to_ron};
pub use schema::*;
pub use slots::with_registry;
pub use validate::validate;
