//! The models a scene file can name: the one list, above the models.
//!
//! Each model's `scene` module defines its [`ModelEntry`] (name, effects,
//! builder) from the shared types in [`crate::scene`]; this module lists the
//! entries and looks a scene's `model` key up in them. A new model adds one
//! line to [`MODELS`].

use crate::scene::{Job, ModelEntry, SceneError, SceneFile};
use std::path::Path;

/// Every model a scene can name.
pub static MODELS: &[ModelEntry] = &[
    crate::ball::scene::ENTRY,
    crate::lattice::scene::ENTRY,
    crate::shallow::scene::ENTRY,
    crate::swift_hohenberg::scene::ENTRY,
    crate::edmd::scene::ENTRY,
];

/// Looks up the model `file` names and checks its `[effects]` keys against
/// that model's.
pub fn entry(file: &SceneFile) -> Result<&'static ModelEntry, SceneError> {
    let names: Vec<&str> = MODELS.iter().map(|m| m.name).collect();
    let unknown = |value: String| SceneError::UnknownModel {
        file: file.file(),
        value,
        allowed: list(&names),
    };
    let value = match file.table.get("model") {
        Some(toml::Value::String(s)) => s.clone(),
        Some(other) => return Err(unknown(other.to_string())),
        None => return Err(unknown("(missing)".to_string())),
    };
    let entry = MODELS
        .iter()
        .find(|m| m.name == value)
        .ok_or_else(|| unknown(format!("\"{value}\"")))?;
    if let Some(effects) = file.table.get("effects") {
        let Some(effects) = effects.as_table() else {
            return Err(SceneError::Parse {
                file: file.file(),
                message: "`effects` must be a table of effect names".to_string(),
            });
        };
        for key in effects.keys() {
            if entry.effects.contains(&key.as_str()) {
                continue;
            }
            let owners: Vec<&str> = MODELS
                .iter()
                .filter(|m| m.effects.contains(&key.as_str()))
                .map(|m| m.name)
                .collect();
            return Err(if owners.is_empty() {
                SceneError::UnknownEffect {
                    file: file.file(),
                    effect: key.clone(),
                    model: entry.name.to_string(),
                    allowed: list(entry.effects),
                }
            } else {
                SceneError::EffectNotInModel {
                    file: file.file(),
                    effect: key.clone(),
                    model: entry.name.to_string(),
                    owners: list(&owners),
                    allowed: list(entry.effects),
                }
            });
        }
    }
    Ok(entry)
}

/// Looks up the model `file` names and builds the validated job.
pub fn build(file: &SceneFile) -> Result<Box<dyn Job>, SceneError> {
    (entry(file)?.build)(file)
}

/// Reads, checks and builds the scene at `path`.
pub fn load(path: &Path) -> Result<Box<dyn Job>, SceneError> {
    build(&SceneFile::read(path)?)
}

fn list(items: &[&str]) -> String {
    if items.is_empty() {
        "no effects".to_string()
    } else {
        items
            .iter()
            .map(|s| format!("`{s}`"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}
