//! Reading a scene from RON text, with the file, line and column of any error.

use crate::error::SceneError;
use crate::schema::Scene;
use crate::slots::with_registry;
use ron::extensions::Extensions;
use sph_core::model::Registry;
use std::path::Path;

/// RON options of scene files: `Some(..)` may be omitted, and a model's parameters are
/// written `Name(a: 1, b: 2)` rather than `Name((a: 1, b: 2))`.
pub fn ron_options() -> ron::Options {
    ron::Options::default()
        .with_default_extension(Extensions::IMPLICIT_SOME | Extensions::UNWRAP_VARIANT_NEWTYPES)
}

/// Parses scene text; `path` is only used in messages.
pub fn parse_str(text: &str, path: &Path, registry: &Registry) -> Result<Scene, SceneError> {
    with_registry(registry, || ron_options().from_str::<Scene>(text)).map_err(|e| {
        SceneError::Parse {
            path: path.to_path_buf(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        }
    })
}

/// Reads and parses a scene file.
pub fn parse_file(path: &Path, registry: &Registry) -> Result<Scene, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_str(&text, path, registry)
}

/// The scene as RON text, readable by [`parse_str`].
pub fn to_ron(scene: &Scene) -> String {
    let pretty = ron::ser::PrettyConfig::new()
        .struct_names(false)
        .compact_arrays(true)
        .extensions(Extensions::IMPLICIT_SOME | Extensions::UNWRAP_VARIANT_NEWTYPES);
    ron::ser::to_string_pretty(scene, pretty).expect("every scene value serialises")
}
