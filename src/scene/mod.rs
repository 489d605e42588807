//! Scene files: one TOML file names a model, its parameters, the effects that are
//! on, the run length, the observables and the outputs.
//!
//! This module holds what every model shares: the file ([`SceneFile`]), the
//! job it becomes ([`Job`], [`RunContext`], [`RunReport`]), the entry a model
//! registers ([`ModelEntry`]) and the errors. The list of models sits above
//! the models, in [`crate::registry`].
//!
//! Loading is strict. The top-level key `model` picks a [`ModelEntry`] from
//! [`crate::registry::MODELS`]; the keys of the `[effects]` table must be effects that model has
//! (an effect known to another model is reported as one this model lacks); then
//! the model deserialises the whole file with unknown keys denied and validates
//! every value. Every error names the file, the key, the value and what is
//! allowed — there are no silent defaults for misspelt keys.
//!
//! `--set key=value` on the command line ([`Override`], in [`overrides`])
//! changes the parsed document before any of this, so an overridden value
//! goes through the same checks; its errors name the `--set` instead of a
//! line of the file.

pub mod overrides;

pub use overrides::Override;

use crate::error::ParamError;
use crate::output::plot::Figure;
use serde::de::DeserializeOwned;
use std::fmt;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A model that scenes can name.
pub struct ModelEntry {
    /// The value of the scene's `model` key.
    pub name: &'static str,
    /// One line on what the model computes.
    pub about: &'static str,
    /// The effects the model has: the allowed keys of `[effects]`.
    pub effects: &'static [&'static str],
    /// A scene of this model a user can start from (TOML text), printed by
    /// `shaken scene example`; every model's is checked to build.
    pub example: &'static str,
    /// Deserialises and validates a scene of this model into a runnable job.
    pub build: fn(&SceneFile) -> Result<Box<dyn Job>, SceneError>,
}

impl fmt::Debug for ModelEntry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ModelEntry")
            .field("name", &self.name)
            .finish()
    }
}

/// Where a job writes and how loudly.
#[derive(Debug, Clone)]
pub struct RunContext {
    /// Directory for outputs whose path the scene leaves relative.
    pub out_dir: PathBuf,
    /// Suppress progress bars.
    pub quiet: bool,
}

impl RunContext {
    /// Resolves an output path from a scene against `out_dir`.
    pub fn path(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.out_dir.join(p)
        }
    }

    /// Checks, before the run, that `job` can write every file it will
    /// ([`Job::outputs`], resolved with [`RunContext::path`]) and that
    /// `out_dir` takes new files, so that a bad path fails at once, naming
    /// itself, instead of after the work and beside the files already written.
    pub fn check_outputs(&self, job: &dyn Job) -> std::io::Result<()> {
        crate::output::check_output_dir(&self.out_dir)?;
        job.outputs()
            .iter()
            .try_for_each(|p| crate::output::check_output_file(&self.path(p)))
    }

    /// Saves `fig` to each path given (PNG or SVG by extension, resolved with
    /// [`RunContext::path`]) and appends the paths written to `files`.
    pub fn save_figure(
        &self,
        fig: &Figure,
        paths: [&Option<PathBuf>; 2],
        files: &mut Vec<PathBuf>,
    ) -> std::io::Result<()> {
        for p in paths.into_iter().flatten() {
            let path = self.path(p);
            fig.save(&path)?;
            files.push(path);
        }
        Ok(())
    }
}

/// What a finished job reports.
#[derive(Debug, Clone, Default)]
pub struct RunReport {
    /// Human-readable summary lines.
    pub lines: Vec<String>,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// The run's result as named scalars, in the order the run reports them
    /// (`shaken run --json` prints them as an object in that order; `shaken
    /// sweep` tabulates them in it, one row per run).
    pub numbers: Vec<(String, f64)>,
}

impl RunReport {
    /// Appends the scalar `name` = `value` to [`RunReport::numbers`].
    pub fn number(&mut self, name: &str, value: impl Into<f64>) {
        self.numbers.push((name.to_string(), value.into()));
    }
}

/// Named numbers as one JSON object `{"name": value, …}` in their order, a
/// value that is not finite written as `null` (and read back as NaN): how
/// `--json` prints [`RunReport::numbers`] and how `shaken sweep` reads them
/// back. Read into a `serde_json::Value`, an object's keys come out sorted by
/// name; through this type they keep the order the run reported them in
/// (and [`scalars`] collects a summary's numbers in its own order).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Numbers(pub Vec<(String, f64)>);

impl serde::Serialize for Numbers {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, &v.is_finite().then_some(*v))?;
        }
        map.end()
    }
}

impl<'de> serde::Deserialize<'de> for Numbers {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct InOrder;
        impl<'de> serde::de::Visitor<'de> for InOrder {
            type Value = Numbers;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an object of numbers (or nulls)")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut m: A,
            ) -> Result<Numbers, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = m.next_entry::<String, Option<f64>>()? {
                    out.push((k, v.unwrap_or(f64::NAN)));
                }
                Ok(Numbers(out))
            }
        }
        d.deserialize_map(InOrder)
    }
}

/// The scalars of `value` as [`RunReport::numbers`], in the order it
/// serialises them (a struct's field order, a table's key order): every number
/// (and boolean, as 0 or 1) in nested maps, named by its dotted path; strings,
/// arrays and nulls are left out. The value goes through its JSON text and is
/// walked as it is read, so no map on the way sorts the keys (a
/// `serde_json::Value` would).
pub fn scalars<T: serde::Serialize + ?Sized>(
    value: &T,
) -> Result<Vec<(String, f64)>, serde_json::Error> {
    use serde::de::{DeserializeSeed, IgnoredAny, MapAccess, SeqAccess, Visitor};
    struct Flat<'a> {
        name: String,
        out: &'a mut Vec<(String, f64)>,
    }
    impl<'de> DeserializeSeed<'de> for Flat<'_> {
        type Value = ();
        fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
            d.deserialize_any(self)
        }
    }
    impl<'de> Visitor<'de> for Flat<'_> {
        type Value = ();
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("any JSON value")
        }
        fn visit_bool<E: serde::de::Error>(self, b: bool) -> Result<(), E> {
            self.out.push((self.name, f64::from(u8::from(b))));
            Ok(())
        }
        fn visit_f64<E: serde::de::Error>(self, x: f64) -> Result<(), E> {
            self.out.push((self.name, x));
            Ok(())
        }
        fn visit_i64<E: serde::de::Error>(self, x: i64) -> Result<(), E> {
            self.visit_f64(x as f64)
        }
        fn visit_u64<E: serde::de::Error>(self, x: u64) -> Result<(), E> {
            self.visit_f64(x as f64)
        }
        fn visit_str<E: serde::de::Error>(self, _: &str) -> Result<(), E> {
            Ok(())
        }
        fn visit_unit<E: serde::de::Error>(self) -> Result<(), E> {
            Ok(())
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
            while seq.next_element::<IgnoredAny>()?.is_some() {}
            Ok(())
        }
        fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<(), A::Error> {
            while let Some(k) = m.next_key::<String>()? {
                let name = if self.name.is_empty() {
                    k
                } else {
                    format!("{}.{k}", self.name)
                };
                m.next_value_seed(Flat {
                    name,
                    out: &mut *self.out,
                })?;
            }
            Ok(())
        }
    }
    let text = serde_json::to_string(value)?;
    let mut out = Vec::new();
    let mut d = serde_json::Deserializer::from_str(&text);
    Flat {
        name: String::new(),
        out: &mut out,
    }
    .deserialize(&mut d)?;
    Ok(out)
}

/// The error of a failed run: any error, sendable between threads.
pub type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// A validated scene, ready to run.
pub trait Job: Send + Sync {
    /// A one-paragraph description of what the run will do.
    fn summary(&self) -> String;
    /// Runs the scene.
    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError>;
    /// The files the run will write, as the scene gives them (relative paths
    /// resolve against [`RunContext::out_dir`]); checked before the run by
    /// [`RunContext::check_outputs`]. A job that writes a run directory of its
    /// own leaves this empty.
    fn outputs(&self) -> Vec<PathBuf> {
        Vec::new()
    }
}

/// A scene file read from disk, its `model` key looked up.
#[derive(Debug, Clone)]
pub struct SceneFile {
    /// Path as given.
    pub path: PathBuf,
    /// The file's text.
    pub text: String,
    /// The parsed document.
    pub table: toml::Table,
    /// The `--set` overrides applied to the document, in order
    /// ([`SceneFile::with_overrides`]).
    pub overrides: Vec<Override>,
}

/// Why a scene could not be loaded or validated.
#[derive(Debug, Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The scene file.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not valid TOML, or does not match the model's schema
    /// (unknown key, wrong type, missing key). The message names the key and line.
    #[error("{file}: {message}")]
    Parse {
        /// The scene file.
        file: String,
        /// The parser's message.
        message: String,
    },
    /// No `model` key, or one naming no model.
    #[error("{file}: `model` = {value}: allowed one of {allowed}")]
    UnknownModel {
        /// The scene file.
        file: String,
        /// What the file says, or `(missing)`.
        value: String,
        /// The model names.
        allowed: String,
    },
    /// An `[effects]` key that no model has.
    #[error("{file}: unknown effect `{effect}`: model `{model}` has {allowed}")]
    UnknownEffect {
        /// The scene file.
        file: String,
        /// The effect key.
        effect: String,
        /// The scene's model.
        model: String,
        /// The model's effects.
        allowed: String,
    },
    /// An effect that exists in another model but not in this one.
    #[error(
        "{file}: model `{model}` does not have the effect `{effect}` (it is an effect of {owners}); `{model}` has {allowed}"
    )]
    EffectNotInModel {
        /// The scene file.
        file: String,
        /// The effect key.
        effect: String,
        /// The scene's model.
        model: String,
        /// Models that do have it.
        owners: String,
        /// The model's effects.
        allowed: String,
    },
    /// Keys the scene's job does not use (they would be silently ignored).
    #[error("{file}: {job} does not use {keys}: remove {them}, or choose a job that uses {them}")]
    Unused {
        /// The scene file.
        file: String,
        /// The job, e.g. `job = "orbit"`.
        job: String,
        /// The keys found, as dotted paths.
        keys: String,
        /// "it" or "them".
        them: &'static str,
    },
    /// A value out of range.
    #[error("{file}: {source}")]
    Param {
        /// The scene file.
        file: String,
        /// The parameter error.
        source: ParamError,
    },
}

/// Rewrites the Rust type names in a deserialiser's message as what a scene
/// writer types: `expected f64` becomes `expected a number`, `expected usize` a
/// whole number, `expected struct RestitutionSpec` a table, and the value found
/// is named plainly (`the number 0.7`). Schema types that say what they expect
/// themselves (`#[serde(expecting = …)]`) pass through unchanged.
pub fn plain_types(message: &str) -> String {
    let mut out = message
        .replace("expected f64", "expected a number")
        .replace("expected f32", "expected a number")
        .replace("expected a sequence", "expected an array [ ... ]")
        .replace("invalid type: string", "invalid type: the string");
    for int in ["usize", "u64", "u32", "u16", "u8"] {
        out = out.replace(
            &format!("expected {int}"),
            "expected a whole number >= 0 (no decimal point)",
        );
    }
    for int in ["i64", "i32"] {
        out = out.replace(&format!("expected {int}"), "expected a whole number");
    }
    // `expected struct Name`: the name is the schema's, not the scene's.
    while let Some(at) = out.find("expected struct ") {
        let name = &out[at + "expected struct ".len()..];
        let len = name
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(name.len());
        let end = at + "expected struct ".len() + len;
        out.replace_range(at..end, "expected a table { key = value, ... }");
    }
    // ``floating point `0.7` `` and ``integer `3` ``: the value as written.
    for (rust, plain) in [
        ("floating point `", "the number "),
        ("integer `", "the number "),
    ] {
        while let Some(at) = out.find(rust) {
            let start = at + rust.len();
            let Some(len) = out[start..].find('`') else {
                break;
            };
            let value = out[start..start + len].to_string();
            out.replace_range(at..start + len + 1, &format!("{plain}{value}"));
        }
    }
    out
}

impl SceneFile {
    /// Reads and parses a scene file (TOML) without interpreting it.
    pub fn read(path: &Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            file: path.display().to_string(),
            source,
        })?;
        Self::from_text(path, text)
    }

    /// Parses scene text; `path` names it in errors.
    pub fn from_text(path: &Path, text: String) -> Result<Self, SceneError> {
        let table: toml::Table = toml::from_str(&text).map_err(|e| SceneError::Parse {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        Ok(Self {
            path: path.to_path_buf(),
            text,
            table,
            overrides: Vec::new(),
        })
    }

    /// The file name for messages and provenance, followed by the overrides
    /// if there are any: `s.toml with --set drive.gamma=3.2`.
    pub fn file(&self) -> String {
        let path = self.path.display().to_string();
        if self.overrides.is_empty() {
            return path;
        }
        let sets: Vec<String> = self
            .overrides
            .iter()
            .map(|o| format!("--set {o}"))
            .collect();
        format!("{path} with {}", sets.join(" "))
    }

    /// Deserialises the whole document into a model's scene type. Use
    /// `#[serde(deny_unknown_fields)]` on it so a misspelt key is an error.
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, SceneError> {
        toml::from_str(&self.text).map_err(|e| {
            if self.overrides.is_empty() {
                SceneError::Parse {
                    file: self.file(),
                    message: plain_types(&e.to_string()),
                }
            } else {
                self.override_parse_error(&e)
            }
        })
    }

    /// Whether the document has the key at the dotted path `key`
    /// (`"drive.gamma"`, `"map"`).
    pub fn has(&self, key: &str) -> bool {
        let mut table = &self.table;
        let mut parts = key.split('.').peekable();
        while let Some(part) = parts.next() {
            match (table.get(part), parts.peek()) {
                (Some(_), None) => return true,
                (Some(toml::Value::Table(t)), Some(_)) => table = t,
                _ => return false,
            }
        }
        false
    }

    /// Refuses the keys among `keys` (dotted paths) that the file sets although
    /// `job` does not use them: a key that does nothing is an error, not
    /// silently ignored.
    pub fn refuse_unused(&self, job: &str, keys: &[&str]) -> Result<(), SceneError> {
        let found: Vec<String> = keys
            .iter()
            .filter(|k| self.has(k))
            .map(|k| format!("`{k}`"))
            .collect();
        if found.is_empty() {
            return Ok(());
        }
        Err(SceneError::Unused {
            file: self.file(),
            job: job.to_string(),
            them: if found.len() == 1 { "it" } else { "them" },
            keys: found.join(", "),
        })
    }

    /// Wraps a parameter error with this file's name, or with the `--set`
    /// that gave the key it names.
    pub fn param_error(&self, source: ParamError) -> SceneError {
        let file = match &source {
            ParamError::OutOfRange { key, .. } => self.origin(&key.split('.').collect::<Vec<_>>()),
            _ => self.file(),
        };
        SceneError::Param { file, source }
    }
}

/// The output paths a job was given, out of its optional ones, for
/// [`Job::outputs`].
pub fn given(paths: &[&Option<PathBuf>]) -> Vec<PathBuf> {
    paths.iter().copied().flatten().cloned().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rust_type_names_become_what_a_scene_writer_types() {
        let m = plain_types(
            "invalid type: floating point `0.7`, expected struct RestitutionSpec\ninvalid type: string \"3\", expected f64\ninvalid type: floating point `2.5`, expected usize",
        );
        assert!(
            !m.contains("struct") && !m.contains("f64") && !m.contains("usize"),
            "{m}"
        );
        assert!(
            m.contains("the number 0.7, expected a table { key = value, ... }"),
            "{m}"
        );
        assert!(m.contains("the string \"3\", expected a number"), "{m}");
        assert!(
            m.contains("the number 2.5, expected a whole number >= 0"),
            "{m}"
        );
        assert_eq!(plain_types("unknown field `gama`"), "unknown field `gama`");
    }
}
