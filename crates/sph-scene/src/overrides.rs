//! `--set PATH=VALUE` overrides of any scene field.
//!
//! The scene is turned into a JSON tree (every field present, defaults included), the value
//! is put at the dotted path (`resolution.dx`, `blocks.0.max`, `viscosity.alpha`; the name of
//! a model or enum variant may be skipped), and the tree is read back as a typed scene, so an
//! override is checked exactly like the file. A path that does not exist is an error listing
//! the fields valid at that level.

use crate::error::SceneError;
use crate::schema::Scene;
use crate::slots::with_registry;
use serde_json::Value;
use sph_core::model::Registry;

/// Applies `assignments` (`PATH=VALUE`, VALUE in JSON syntax or a bare name) in order.
pub fn apply_overrides(
    scene: &Scene,
    assignments: &[String],
    registry: &Registry,
) -> Result<Scene, SceneError> {
    let mut scene = scene.clone();
    for assignment in assignments {
        let err = |message: String| SceneError::Override {
            assignment: assignment.clone(),
            message,
        };
        let (path, text) = assignment
            .split_once('=')
            .ok_or_else(|| err("expected PATH=VALUE, e.g. resolution.dx=0.005".into()))?;
        let value = parse_value(text.trim()).map_err(err)?;
        let mut tree = serde_json::to_value(&scene).expect("scenes serialise to JSON");
        set_path(&mut tree, path.trim(), value).map_err(err)?;
        scene = with_registry(registry, || serde_json::from_value::<Scene>(tree))
            .map_err(|e| err(e.to_string()))?;
    }
    Ok(scene)
}

fn parse_value(text: &str) -> Result<Value, String> {
    if let Ok(v) = serde_json::from_str::<Value>(text) {
        return Ok(v);
    }
    if !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_alphanumeric() || c == '_' || c == '-' || c == '.' || c == '/')
    {
        return Ok(Value::String(text.to_string()));
    }
    Err(format!(
        "cannot read the value `{text}`: write a number, true/false, [1.0, 2.0], \"text\", {{\"Name\": {{...}}}} or a bare name"
    ))
}

fn is_variant(key: &str) -> bool {
    key.chars().next().is_some_and(|c| c.is_ascii_uppercase())
}

fn set_path(tree: &mut Value, path: &str, value: Value) -> Result<(), String> {
    let mut node = tree;
    let keys: Vec<&str> = path.split('.').collect();
    let mut walked = String::new();
    for (i, key) in keys.iter().enumerate() {
        let last = i + 1 == keys.len();
        // Step into an enum variant or model whose name the path skips.
        let skip = match &*node {
            Value::Object(map) if !map.contains_key(*key) && map.len() == 1 => {
                map.keys().next().filter(|k| is_variant(k)).cloned()
            }
            _ => None,
        };
        if let Some(variant) = skip {
            walked = join(&walked, &variant);
            node = node.get_mut(&variant).expect("present");
        }
        let here = if walked.is_empty() {
            "the scene".to_string()
        } else {
            format!("`{walked}`")
        };
        node = match node {
            Value::Object(map) => {
                if !map.contains_key(*key) {
                    let fields: Vec<&str> = map.keys().map(String::as_str).collect();
                    return Err(format!(
                        "unknown field `{key}` in {here}; valid fields: {}",
                        fields.join(", ")
                    ));
                }
                map.get_mut(*key).expect("present")
            }
            Value::Array(items) => {
                let n = items.len();
                let idx: usize = key
                    .parse()
                    .map_err(|_| format!("{here} is a list: use an index 0..{n}, not `{key}`"))?;
                items.get_mut(idx).ok_or_else(|| {
                    format!("index {idx} is out of range in {here}: it has {n} entries")
                })?
            }
            other => {
                return Err(format!("{here} is {other}, which has no field `{key}`"));
            }
        };
        walked = join(&walked, key);
        if last {
            *node = value;
            return Ok(());
        }
    }
    Err("empty path".into())
}

fn join(a: &str, b: &str) -> String {
    if a.is_empty() {
        b.to_string()
    } else {
        format!("{a}.{b}")
    }
}
