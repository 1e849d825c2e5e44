//! What can be wrong with a model's parameters or a scene's build, reported before any step.

/// A parameter of a model outside its accepted range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value} is out of range: expected {expected}")]
pub struct ParamError {
    /// The field, as a path inside the model's parameters.
    pub field: String,
    /// The value given.
    pub value: String,
    /// The accepted range.
    pub expected: String,
}

impl ParamError {
    /// Checks `lo <= value <= hi` (and that the value is finite when both bounds are).
    pub fn check_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
        if value.is_nan() || value < lo || value > hi {
            let expected = match (lo.is_finite(), hi.is_finite()) {
                (true, true) => format!("{lo} <= {field} <= {hi}"),
                (true, false) => format!("{field} >= {lo}"),
                (false, true) => format!("{field} <= {hi}"),
                (false, false) => "a number".to_string(),
            };
            return Err(ParamError {
                field: field.to_string(),
                value: value.to_string(),
                expected,
            });
        }
        Ok(())
    }

    /// Checks that `value` is finite.
    pub fn check_finite(field: &str, value: f64) -> Result<(), ParamError> {
        if !value.is_finite() {
            return Err(ParamError {
                field: field.to_string(),
                value: value.to_string(),
                expected: "a finite number".into(),
            });
        }
        Ok(())
    }

    /// Checks `value > lo`.
    pub fn check_above(field: &str, value: f64, lo: f64) -> Result<(), ParamError> {
        if value.is_nan() || value <= lo || value.is_infinite() {
            return Err(ParamError {
                field: field.to_string(),
                value: value.to_string(),
                expected: format!("a finite {field} > {lo}"),
            });
        }
        Ok(())
    }

    /// The same error with `prefix.` in front of the field path.
    pub fn within(mut self, prefix: &str) -> Self {
        self.field = format!("{prefix}.{}", self.field);
        self
    }
}

/// A model cannot be built into this simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// The model needs another model that the scene does not name.
    #[error("the {model} model needs {needs}")]
    Requires {
        /// The model that cannot be built.
        model: String,
        /// What it needs.
        needs: String,
    },
    /// What the models read and write does not hold together: a field read that nothing
    /// provides, two models writing one field in one pass, passes that depend on each other.
    #[error("{0}")]
    DataFlow(String),
    /// A model reads a field that nothing in the scene provides.
    #[error("{reader} reads the field `{field}`, which no model of this scene provides")]
    MissingField {
        /// The field.
        field: String,
        /// The model or term that reads it.
        reader: String,
    },
    /// A fluid particle starts closer to another particle than
    /// [`MIN_SEPARATION`](crate::spacing::MIN_SEPARATION) spacings.
    #[error(
        "fluid particle {index} at {at:?} starts {distance:.3e} m from {other} at {other_at:?}, closer than {fraction} dx = {limit:.3e} m: blocks that overlap, a particle file that repeats a point, or an initial condition that moved particles onto others"
    )]
    TooClose {
        /// The fluid particle's index (fluid particles in the order they were added).
        index: usize,
        /// Its position.
        at: Vec<f64>,
        /// The other particle: `fluid particle N` or `wall particle N`.
        other: String,
        /// The other particle's position.
        other_at: Vec<f64>,
        /// Their distance (m).
        distance: f64,
        /// The least distance accepted, as a fraction of the spacing.
        fraction: f64,
        /// The least distance accepted (m).
        limit: f64,
    },
    /// The model does not support this configuration.
    #[error("the {model} model: {reason}")]
    Unsupported {
        /// The model.
        model: String,
        /// Why.
        reason: String,
    },
}
