//! Scene fields that name a model: `density: Continuity(diffusion: None)`,
//! `integrator: Symplectic`. Each slot is a newtype over [`ModelEntry`] whose serde
//! implementation looks the name up in the [`Registry`] of the current parse, so an unknown
//! name or a bad parameter is reported by the parser with its line and column.

use serde::de::{self, DeserializeSeed, EnumAccess, VariantAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use sph_core::model::{ModelEntry, ModelParams, Registration, Registry, Slot};
use std::cell::RefCell;
use std::fmt;

thread_local! {
    static REGISTRY: RefCell<Option<Registry>> = const { RefCell::new(None) };
}

/// Runs `f` with `registry` as the one model names are looked up in.
pub fn with_registry<T>(registry: &Registry, f: impl FnOnce() -> T) -> T {
    let previous = REGISTRY.with(|r| r.replace(Some(registry.clone())));
    let out = f();
    REGISTRY.with(|r| *r.borrow_mut() = previous);
    out
}

fn lookup(slot: Slot, name: &str) -> Result<Registration, String> {
    REGISTRY.with(|r| {
        let r = r.borrow();
        let registry = r
            .as_ref()
            .ok_or("model names can only be read through sph_scene::with_registry")?;
        registry.get(slot, name).ok_or_else(|| {
            let renamed = match registry.renamed(slot, name) {
                Some(new) => format!(" (it is now called `{new}`)"),
                None => String::new(),
            };
            format!(
                "unknown {} model `{name}`{renamed}; known {} models: {}",
                slot.label(),
                slot.label(),
                registry.names(slot).join(", ")
            )
        })
    })
}

struct ParamsSeed(Registration);

impl<'de> DeserializeSeed<'de> for ParamsSeed {
    type Value = Box<dyn ModelParams>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        let mut erased = <dyn erased_serde::Deserializer>::erase(d);
        self.0.deserialize(&mut erased).map_err(de::Error::custom)
    }
}

/// A variant name, read as an identifier (RON) or a string (JSON).
struct Ident(String);

impl<'de> Deserialize<'de> for Ident {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct IdentVisitor;
        impl Visitor<'_> for IdentVisitor {
            type Value = Ident;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a model name")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Ident, E> {
                Ok(Ident(v.to_string()))
            }
        }
        d.deserialize_identifier(IdentVisitor)
    }
}

struct EntryVisitor(Slot);

impl<'de> Visitor<'de> for EntryVisitor {
    type Value = ModelEntry;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(
            f,
            "a {} model, as `Name` or `Name(parameter: value, ...)`",
            self.0.label()
        )
    }
    fn visit_enum<A: EnumAccess<'de>>(self, data: A) -> Result<ModelEntry, A::Error> {
        let (Ident(name), variant): (Ident, A::Variant) = data.variant()?;
        let reg = lookup(self.0, &name).map_err(de::Error::custom)?;
        let params = if reg.has_params {
            variant.newtype_variant_seed(ParamsSeed(reg))?
        } else {
            variant.unit_variant()?;
            let unit = de::value::UnitDeserializer::<A::Error>::new();
            ParamsSeed(reg).deserialize(unit)?
        };
        Ok(ModelEntry::from_parts(reg, params))
    }
}

fn deserialize_entry<'de, D: Deserializer<'de>>(d: D, slot: Slot) -> Result<ModelEntry, D::Error> {
    d.deserialize_enum("Model", &[], EntryVisitor(slot))
}

fn serialize_entry<S: Serializer>(entry: &ModelEntry, s: S) -> Result<S::Ok, S::Error> {
    if entry.has_params() {
        s.serialize_newtype_variant("Model", 0, entry.name(), entry.params())
    } else {
        s.serialize_unit_variant("Model", 0, entry.name())
    }
}

macro_rules! slot_type {
    ($(#[$doc:meta])* $name:ident, $slot:expr) => {
        $(#[$doc])*
        #[derive(Clone, Debug)]
        pub struct $name(pub ModelEntry);

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                deserialize_entry(d, $slot).map($name)
            }
        }

        impl Serialize for $name {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                serialize_entry(&self.0, s)
            }
        }

        impl<M: sph_core::model::Model> From<M> for $name {
            fn from(m: M) -> Self {
                assert_eq!(M::SLOT, $slot, "{} is not a {} model", M::NAME, $slot.label());
                $name(ModelEntry::new(m))
            }
        }
    };
}

slot_type!(
    /// The density model (`Summation`, `Continuity(...)`).
    DensityModel,
    Slot::Density
);
slot_type!(
    /// The equation of state (`Tait(gamma: 7.0)`).
    EosModel,
    Slot::EquationOfState
);
slot_type!(
    /// A viscosity model (`Artificial(alpha: 0.02)`, `Laminar(nu: 1e-6)`).
    ViscosityModel,
    Slot::Viscosity
);
slot_type!(
    /// A force model.
    ForceModel,
    Slot::Force
);
slot_type!(
    /// A boundary model (`DynamicParticles(layers: 3)`).
    BoundaryModel,
    Slot::Boundary
);
slot_type!(
    /// An integrator (`Symplectic`, `Leapfrog`, `Euler`).
    IntegratorModel,
    Slot::Integrator
);
slot_type!(
    /// A probe (`Front()`, `PointPressure(name: "p", at: [0.5, 0.1])`, `KineticEnergy()`).
    ProbeModel,
    Slot::Probe
);
slot_type!(
    /// An output (`Vtk(every: 0.05)`).
    OutputModel,
    Slot::Output
);
slot_type!(
    /// An initial condition of a block (`Uniform([1.0, 0.0])`, `TaylorGreen(u0: 1.0, length: 1.0)`,
    /// `Jitter(amplitude: 0.05)`).
    InitialConditionModel,
    Slot::InitialCondition
);
slot_type!(
    /// Particle shifting (`Fickian(coefficient: 2.0)`).
    ShiftingModel,
    Slot::Shifting
);
slot_type!(
    /// The motion of a wall solid (`Sliding([1.0, 0.0])`, `Translating([0.1, 0.0])`,
    /// `Sinusoidal(amplitude: [0.05, 0.0], period: 2.0)`).
    WallMotionModel,
    Slot::WallMotion
);
