//! The one plug-in mechanism for every model, built-in or user-written.
//!
//! A model is a serde parameter type that implements [`Model`]: it names itself, says which
//! slot of a scene it fills (density, equation of state, viscosity, force, boundary,
//! integrator, probe, output, initial condition of a block, particle shifting, motion of a wall), checks its parameters, and in [`Model::build`] adds its
//! components, resources, systems (each in a [`SphSet`](crate::schedule::SphSet)) and
//! time-step limits to a [`SimBuilder`]. A [`Registry`] maps names to models; the scene loader
//! looks names up there and reports unknown ones with the list of known names. The built-ins
//! are registered through the same [`Registry::register`] that user crates call.
//!
//! ```
//! use serde::{Deserialize, Serialize};
//! use sph_core::prelude::*;
//!
//! /// Linear drag `dv/dt = -k v`.
//! #[derive(Clone, Debug, Serialize, Deserialize)]
//! struct Drag { k: f64 }
//!
//! impl Model for Drag {
//!     const NAME: &'static str = "Drag";
//!     const SLOT: Slot = Slot::Force;
//!     fn validate(&self) -> Result<(), ParamError> {
//!         ParamError::check_range("k", self.k, 0.0, f64::INFINITY)
//!     }
//!     fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
//!         b.add_body_force(DragForce { k: self.k });
//!         Ok(())
//!     }
//! }
//!
//! #[derive(Clone, Copy)]
//! struct DragForce { k: f64 }
//! impl<V: Vector> BodyForce<V> for DragForce {
//!     fn acceleration(&self, _x: V, v: V) -> V { v * -self.k }
//! }
//!
//! let mut registry = Registry::empty();
//! registry.register::<Drag>();
//! assert!(registry.names(Slot::Force).contains(&"Drag"));
//! ```

use crate::builder::SimBuilder;
pub use crate::error::{BuildError, ParamError};
use crate::vector::Vector;
use glam::{DVec2, DVec3};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::any::Any;
use std::collections::BTreeMap;
use std::fmt::{self, Debug};

/// The place in a scene a model fills.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Slot {
    /// How density evolves (summation, continuity).
    Density,
    /// Pressure from density.
    EquationOfState,
    /// A viscosity model.
    Viscosity,
    /// A force (body or pair).
    Force,
    /// A wall treatment.
    Boundary,
    /// A time integrator.
    Integrator,
    /// A probe sampled during the run.
    Probe,
    /// An output writer.
    Output,
    /// An initial condition of a fluid block (velocity field, displacement).
    InitialCondition,
    /// Particle shifting, once a step.
    Shifting,
    /// The prescribed motion of a wall solid.
    WallMotion,
}

impl Slot {
    /// Every slot.
    pub const ALL: [Slot; 11] = [
        Slot::Density,
        Slot::EquationOfState,
        Slot::Viscosity,
        Slot::Force,
        Slot::Boundary,
        Slot::Integrator,
        Slot::Probe,
        Slot::Output,
        Slot::InitialCondition,
        Slot::Shifting,
        Slot::WallMotion,
    ];

    /// Human-readable name used in messages.
    pub fn label(self) -> &'static str {
        match self {
            Slot::Density => "density",
            Slot::EquationOfState => "equation-of-state",
            Slot::Viscosity => "viscosity",
            Slot::Force => "force",
            Slot::Boundary => "boundary",
            Slot::Integrator => "integrator",
            Slot::Probe => "probe",
            Slot::Output => "output",
            Slot::InitialCondition => "initial-condition",
            Slot::Shifting => "shifting",
            Slot::WallMotion => "wall-motion",
        }
    }
}

/// A model of the simulation: a serde parameter type that adds systems to a [`SimBuilder`].
pub trait Model: Serialize + DeserializeOwned + Clone + Debug + Send + Sync + 'static {
    /// The name scenes use.
    const NAME: &'static str;
    /// The slot of the scene it fills.
    const SLOT: Slot;
    /// Whether the model takes parameters (`Name(k: 1.0)`) or none (`Name`).
    const HAS_PARAMS: bool = true;
    /// The names of the [fields](crate::field) it declares, so that an error about a
    /// missing field can name the models that would provide it.
    const FIELDS: &'static [&'static str] = &[];
    /// Checks parameter ranges; called before anything is built.
    fn validate(&self) -> Result<(), ParamError> {
        Ok(())
    }
    /// Adds the model's components, resources and systems.
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError>;
}

/// A model's parameters behind a trait object: serialisable, clonable, downcastable.
pub trait ModelParams: erased_serde::Serialize + Any + Debug + Send + Sync {
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn ModelParams>;
    /// For downcasting to the concrete model.
    fn as_any(&self) -> &dyn Any;
}

impl<T: Model> ModelParams for T {
    fn clone_box(&self) -> Box<dyn ModelParams> {
        Box::new(self.clone())
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

erased_serde::serialize_trait_object!(ModelParams);

type DeserializeFn =
    fn(&mut dyn erased_serde::Deserializer) -> Result<Box<dyn ModelParams>, erased_serde::Error>;

type BuildFn<V> = fn(&dyn ModelParams, &mut SimBuilder<V>) -> Result<(), BuildError>;

/// How to read, check and build one registered model.
#[derive(Clone, Copy)]
pub struct Registration {
    /// The name scenes use.
    pub name: &'static str,
    /// Its slot.
    pub slot: Slot,
    /// Whether it takes parameters.
    pub has_params: bool,
    /// The fields it declares.
    pub fields: &'static [&'static str],
    deserialize: DeserializeFn,
    validate: fn(&dyn ModelParams) -> Result<(), ParamError>,
    build2: BuildFn<DVec2>,
    build3: BuildFn<DVec3>,
}

impl Debug for Registration {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ({})", self.name, self.slot.label())
    }
}

fn downcast<M: Model>(p: &dyn ModelParams) -> &M {
    p.as_any()
        .downcast_ref::<M>()
        .expect("model parameters are always stored with their own registration")
}

fn deserialize_erased<M: Model>(
    d: &mut dyn erased_serde::Deserializer,
) -> Result<Box<dyn ModelParams>, erased_serde::Error> {
    let m: M = erased_serde::deserialize(d)?;
    Ok(Box::new(m))
}

fn build_erased<M: Model, V: Vector>(
    p: &dyn ModelParams,
    b: &mut SimBuilder<V>,
) -> Result<(), BuildError> {
    downcast::<M>(p).build(b)
}

impl Registration {
    /// The registration of model type `M`.
    pub fn of<M: Model>() -> Self {
        Registration {
            name: M::NAME,
            slot: M::SLOT,
            has_params: M::HAS_PARAMS,
            fields: M::FIELDS,
            deserialize: deserialize_erased::<M>,
            validate: |p| downcast::<M>(p).validate(),
            build2: build_erased::<M, DVec2>,
            build3: build_erased::<M, DVec3>,
        }
    }

    /// Reads the model's parameters from any serde deserializer.
    pub fn deserialize(
        &self,
        d: &mut dyn erased_serde::Deserializer,
    ) -> Result<Box<dyn ModelParams>, erased_serde::Error> {
        (self.deserialize)(d)
    }
}

/// A model chosen by a scene: its registration and its parameters.
pub struct ModelEntry {
    reg: Registration,
    params: Box<dyn ModelParams>,
}

impl ModelEntry {
    /// An entry for a model value built in code.
    pub fn new<M: Model>(model: M) -> Self {
        ModelEntry {
            reg: Registration::of::<M>(),
            params: Box::new(model),
        }
    }

    /// An entry from a registration and parameters read for it.
    pub fn from_parts(reg: Registration, params: Box<dyn ModelParams>) -> Self {
        ModelEntry { reg, params }
    }

    /// The model's name.
    pub fn name(&self) -> &'static str {
        self.reg.name
    }

    /// The model's slot.
    pub fn slot(&self) -> Slot {
        self.reg.slot
    }

    /// Whether the model takes parameters.
    pub fn has_params(&self) -> bool {
        self.reg.has_params
    }

    /// The parameters, for serialisation.
    pub fn params(&self) -> &dyn ModelParams {
        &*self.params
    }

    /// The parameters as model type `M`, if this entry is an `M`.
    pub fn get<M: Model>(&self) -> Option<&M> {
        self.params.as_any().downcast_ref::<M>()
    }

    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), ParamError> {
        (self.reg.validate)(&*self.params)
    }

    /// Builds the model into a 2D or 3D simulation.
    pub fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        let any: &mut dyn Any = b;
        if let Some(b2) = any.downcast_mut::<SimBuilder<DVec2>>() {
            return (self.reg.build2)(&*self.params, b2);
        }
        let any: &mut dyn Any = b;
        let b3 = any
            .downcast_mut::<SimBuilder<DVec3>>()
            .expect("simulations are 2D (DVec2) or 3D (DVec3)");
        (self.reg.build3)(&*self.params, b3)
    }
}

impl Clone for ModelEntry {
    fn clone(&self) -> Self {
        ModelEntry {
            reg: self.reg,
            params: self.params.clone_box(),
        }
    }
}

impl Debug for ModelEntry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}", self.params)
    }
}

/// Names to models, per slot.
#[derive(Clone, Debug, Default)]
pub struct Registry {
    entries: BTreeMap<(Slot, &'static str), Registration>,
    /// Names models were known by before, to the names they carry now.
    renamed: BTreeMap<(Slot, &'static str), &'static str>,
}

impl Registry {
    /// A registry with no models.
    pub fn empty() -> Self {
        Self::default()
    }

    /// Registers model `M` under [`Model::NAME`] in [`Model::SLOT`], replacing any model of
    /// that name in that slot.
    pub fn register<M: Model>(&mut self) -> &mut Self {
        self.entries
            .insert((M::SLOT, M::NAME), Registration::of::<M>());
        self
    }

    /// Records that the model now called `new` in `slot` was called `old` before, so that a
    /// scene still using `old` is told the new name (the old one is not accepted: one name
    /// per model).
    pub fn rename(&mut self, slot: Slot, old: &'static str, new: &'static str) -> &mut Self {
        self.renamed.insert((slot, old), new);
        self
    }

    /// The name the model called `old` in `slot` carries now, if it was renamed.
    pub fn renamed(&self, slot: Slot, old: &str) -> Option<&'static str> {
        self.renamed
            .iter()
            .find(|((s, n), _)| *s == slot && *n == old)
            .map(|(_, new)| *new)
    }

    /// The model called `name` in `slot`.
    pub fn get(&self, slot: Slot, name: &str) -> Option<Registration> {
        self.entries
            .iter()
            .find(|((s, n), _)| *s == slot && *n == name)
            .map(|(_, r)| *r)
    }

    /// The models that declare field `field`, as `Name (slot)`.
    pub fn providers(&self, field: &str) -> Vec<String> {
        self.entries
            .values()
            .filter(|r| r.fields.contains(&field))
            .map(|r| format!("{} ({})", r.name, r.slot.label()))
            .collect()
    }

    /// The names registered in `slot`, sorted.
    pub fn names(&self, slot: Slot) -> Vec<&'static str> {
        self.entries
            .keys()
            .filter(|(s, _)| *s == slot)
            .map(|(_, n)| *n)
            .collect()
    }
}
