//! The models a scene file can name: the one list, above the models.
//!
//! Each model's `scene` module defines its [`ModelEntry`] (name, effects, a
//! scene to start from, builder) from the shared types in [`crate::scene`];
//! this module lists the entries and looks a scene's `model` key up in them.
//! The models import nothing from here.
//!
//! # Adding a model
//!
//! A model is a folder `src/<model>/` in the house shape (`mod.rs` with the
//! equations and references, `params.rs`, its stepper, `run.rs`,
//! `observe.rs`, `scene.rs`, `figures.rs`; the README's "Layout"), and outside
//! it:
//!
//! 1. `pub mod <model>;` in `src/lib.rs`, the declaration Rust itself asks
//!    for (without it the line below does not compile);
//! 2. one line in [`MODELS`], `crate::<model>::scene::ENTRY`;
//! 3. its tests in `tests/`, each against an oracle the model did not
//!    produce.
//!
//! Its `scene.rs` defines `ENTRY`: the `model` key, a line on what it
//! computes, its effects, a scene to start from (`example`, usually
//! `include_str!` of a file in the folder) and the function that turns a
//! parsed [`SceneFile`] into a validated [`Job`]. Nothing else names the
//! model: `shaken run` and `shaken scene check` build its scenes (with any
//! `--set` overrides), `shaken sweep` runs them over grids,
//! `shaken scene models` lists it, `shaken scene example <model>` prints its
//! scene, and `tests/registry.rs` checks it with every other model (its
//! example builds, it refuses every other model's effects naming their
//! owners and an unknown effect listing its own). Scenes of its canonical
//! jobs may go to `models/`, where the same test builds every file; a
//! random stream comes from [`crate::seed::rng`].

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
        file: file.origin(&["model"]),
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
                file: file.origin(&["effects"]),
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
                    file: file.origin(&["effects", key]),
                    effect: key.clone(),
                    model: entry.name.to_string(),
                    allowed: list(entry.effects),
                }
            } else {
                SceneError::EffectNotInModel {
                    file: file.origin(&["effects", key]),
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
