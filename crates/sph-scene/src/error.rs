//! Errors of reading, checking and building a scene. Each names where the problem is: the
//! file, line and column for syntax and typing errors, the field, value and accepted range
//! for values out of range.

use std::path::PathBuf;

/// Anything wrong with a scene.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file cannot be read.
    #[error("{}: cannot read the scene: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Malformed RON, a wrong type, an unknown field or an unknown model name.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A value outside its accepted range.
    #[error("{}invalid scene: {field} = {value}: expected {expected}", at.as_ref().map(|(p, l, c)| format!("{}:{l}:{c}: ", p.display())).unwrap_or_default())]
    Invalid {
        /// Where the field is written in the scene file, when it is.
        at: Option<(PathBuf, usize, usize)>,
        /// The field, as a path in the scene.
        field: String,
        /// The value given.
        value: String,
        /// The accepted range.
        expected: String,
    },
    /// A `--set PATH=VALUE` override that cannot be applied.
    #[error("--set {assignment}: {message}")]
    Override {
        /// The override as given.
        assignment: String,
        /// What is wrong.
        message: String,
    },
    /// A model cannot be built into this scene.
    #[error("cannot build the scene: {0}")]
    Build(#[from] sph_core::model::BuildError),
}

impl SceneError {
    /// An [`SceneError::Invalid`] for `field`.
    pub fn invalid(
        field: impl Into<String>,
        value: impl ToString,
        expected: impl Into<String>,
    ) -> Self {
        SceneError::Invalid {
            at: None,
            field: field.into(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }
}

impl SceneError {
    /// Adds the file position of the field of an [`SceneError::Invalid`] found in `text`,
    /// unless one of `overrides` (`PATH=VALUE`) set that field.
    pub fn located(self, path: &std::path::Path, text: &str, overrides: &[String]) -> Self {
        match self {
            SceneError::Invalid {
                at: None,
                field,
                value,
                expected,
            } => {
                let dotted = field.replace('[', ".").replace(']', "");
                let overridden =
                    overrides
                        .iter()
                        .filter_map(|o| o.split_once('='))
                        .any(|(p, _)| {
                            let p = p.trim();
                            dotted.starts_with(p) || p.starts_with(dotted.as_str())
                        });
                let at = if overridden {
                    None
                } else {
                    crate::locate::locate(text, &field).map(|(l, c)| (path.to_path_buf(), l, c))
                };
                SceneError::Invalid {
                    at,
                    field,
                    value,
                    expected,
                }
            }
            other => other,
        }
    }
}

impl From<(String, sph_core::model::ParamError)> for SceneError {
    fn from((prefix, e): (String, sph_core::model::ParamError)) -> Self {
        let e = e.within(&prefix);
        SceneError::Invalid {
            at: None,
            field: e.field,
            value: e.value,
            expected: e.expected,
        }
    }
}
