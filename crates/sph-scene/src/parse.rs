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

/// Reads a scene file, applies `overrides` (`PATH=VALUE`) and validates it: the one entry
/// point of the command line. Errors carry the file, line and column where the file has them.
pub fn load(path: &Path, registry: &Registry, overrides: &[String]) -> Result<Scene, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut scene = parse_str(&text, path, registry)?;
    scene.base_dir = path.parent().map(Path::to_path_buf);
    let scene = crate::overrides::apply_overrides(&scene, overrides, registry)?;
    crate::validate::validate(&scene).map_err(|e| e.located(path, &text, overrides))?;
    Ok(scene)
}

/// The scene as RON text, readable by [`parse_str`].
pub fn to_ron(scene: &Scene) -> String {
    let pretty = ron::ser::PrettyConfig::new()
        .struct_names(false)
        .compact_arrays(true)
        .extensions(Extensions::IMPLICIT_SOME | Extensions::UNWRAP_VARIANT_NEWTYPES);
    ron::ser::to_string_pretty(scene, pretty).expect("every scene value serialises")
}
