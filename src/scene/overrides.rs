//! `--set key=value`: changes to a scene given on the command line.
//!
//! An [`Override`] is a dotted key path and a TOML value. It is applied to the
//! parsed document ([`SceneFile::with_overrides`]) before the model
//! deserialises and validates it, so an overridden value is checked exactly
//! like one in the file: an unknown key, a wrong type or a value out of range
//! give the file's message, with the `--set` that caused it in place of the
//! line of the file. A path creates the tables it names that are missing
//! (`effects.friction.mu=0` when the scene has no friction). The scene text of
//! a file with overrides is the effective document, written out again, so a
//! run directory that saves its scene saves what was run.

use super::{SceneError, SceneFile};
use std::fmt;
use std::str::FromStr;

/// One `--set key=value`.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The key path, one element per table: `["drive", "gamma"]`.
    pub path: Vec<String>,
    /// The value.
    pub value: toml::Value,
}

impl Override {
    /// The key path as written: `drive.gamma`.
    pub fn key(&self) -> String {
        self.path.join(".")
    }

    /// Sets the value in `table`, creating the tables on the path that are
    /// missing; a path through a value that is not a table is an error.
    pub fn apply(&self, table: &mut toml::Table) -> Result<(), String> {
        let (last, parents) = self.path.split_last().expect("a key path is never empty");
        let mut t = table;
        for (i, k) in parents.iter().enumerate() {
            let entry = t
                .entry(k.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            t = match entry {
                toml::Value::Table(inner) => inner,
                other => {
                    return Err(format!(
                        "`{}` is {} in the scene, not a table, so it has no key `{}`",
                        self.path[..=i].join("."),
                        kind(other),
                        self.path[i + 1]
                    ));
                }
            };
        }
        t.insert(last.clone(), self.value.clone());
        Ok(())
    }

    /// Whether this override set the value at `key` (or a table around it, or
    /// a key inside it); a short key (`cycles`, as a range check names it)
    /// matches the end of the path.
    fn touches(&self, key: &[&str]) -> bool {
        let p: Vec<&str> = self.path.iter().map(String::as_str).collect();
        p.starts_with(key) || key.starts_with(&p) || (!key.is_empty() && p.ends_with(key))
    }
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.key(), self.value)
    }
}

impl FromStr for Override {
    type Err = String;

    /// Parses `key=value`: the key a dotted path of bare keys, the value a
    /// TOML value, or a bare word (no spaces or quotes) taken as a string.
    fn from_str(s: &str) -> Result<Self, String> {
        let (key, value) = s.split_once('=').ok_or_else(|| {
            format!(
                "`{s}` has no `=`: give KEY=VALUE, e.g. drive.gamma=3.2 or effects.friction.mu=0"
            )
        })?;
        Ok(Self {
            path: parse_key(key.trim())?,
            value: parse_value(value.trim())?,
        })
    }
}

/// Parses a dotted key path of bare keys (letters, digits, `_`, `-`).
pub fn parse_key(key: &str) -> Result<Vec<String>, String> {
    let bare = |k: &str| {
        !k.is_empty()
            && k.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    };
    let path: Vec<String> = key.split('.').map(str::to_string).collect();
    if path.iter().all(|k| bare(k)) {
        Ok(path)
    } else {
        Err(format!(
            "`{key}` is not a key path: allowed keys of letters, digits, `_` and `-` joined by \
             dots, e.g. drive.gamma or effects.friction.mu"
        ))
    }
}

/// Parses a value as TOML (`3.2`, `true`, `"walls"`, `[1, 2]`,
/// `{ mu = 0.5 }`); a word that is not TOML but has no spaces, quotes or
/// brackets (`walls`, `figures/out.png`) is taken as a string.
pub fn parse_value(value: &str) -> Result<toml::Value, String> {
    if let Ok(mut doc) = toml::from_str::<toml::Table>(&format!("v = {value}"))
        && doc.len() == 1
        && let Some(v) = doc.remove("v")
    {
        return Ok(v);
    }
    let word = !value.is_empty()
        && value
            .chars()
            .all(|c| c.is_alphanumeric() || "_-./+:@%".contains(c));
    if word {
        Ok(toml::Value::String(value.to_string()))
    } else if value.is_empty() {
        Err("the value is empty: give a TOML value after `=`, e.g. drive.gamma=3.2".to_string())
    } else {
        Err(format!(
            "`{value}` is not a TOML value: allowed a number, true or false, a \"string\", an \
             [array] or a {{ key = value }} table (a word without spaces is taken as a string)"
        ))
    }
}

fn kind(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) | toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

impl SceneFile {
    /// The scene with `overrides` applied in order: the document changed, its
    /// text the effective document (headed by a comment naming the file and
    /// the overrides). Without overrides the file is returned as read.
    pub fn with_overrides(mut self, overrides: &[Override]) -> Result<Self, SceneError> {
        if overrides.is_empty() {
            return Ok(self);
        }
        for o in overrides {
            o.apply(&mut self.table)
                .map_err(|message| SceneError::Parse {
                    file: format!("{}: --set {o}", self.path.display()),
                    message,
                })?;
        }
        self.overrides = overrides.to_vec();
        let body = toml::to_string(&self.table).map_err(|e| SceneError::Parse {
            file: self.file(),
            message: e.to_string(),
        })?;
        self.text = format!("# The effective scene: {}\n{body}", self.file());
        Ok(self)
    }

    /// Where the value at `key` came from, for an error about it: the file
    /// and the `--set` that set it, or, if none did, [`SceneFile::file`].
    pub fn origin(&self, key: &[&str]) -> String {
        match self.overrides.iter().rev().find(|o| o.touches(key)) {
            Some(o) => format!("{}: --set {o}", self.path.display()),
            None => self.file(),
        }
    }

    /// A deserialiser's error in the effective document of a file with
    /// overrides: the message without the effective text's line (which is in
    /// no file), named by [`SceneFile::origin`] of the key at its span.
    pub(super) fn override_parse_error(&self, e: &toml::de::Error) -> SceneError {
        let key = e
            .span()
            .map(|s| key_at(&self.text, s.start))
            .unwrap_or_default();
        let key: Vec<&str> = key.iter().map(String::as_str).collect();
        let origin = self.origin(&key);
        let mut message = super::plain_types(e.message());
        if origin == self.file() && !key.is_empty() {
            message = format!("at `{}`: {message}", key.join("."));
        }
        SceneError::Parse {
            file: origin,
            message,
        }
    }
}

/// The key path of the key or value at byte `at` of a TOML document (empty
/// if none is there).
fn key_at(text: &str, at: usize) -> Vec<String> {
    let Ok(doc) = toml::de::DeTable::parse(text) else {
        return Vec::new();
    };
    let mut path = Vec::new();
    find(doc.get_ref(), at, &mut path);
    path
}

fn find(t: &toml::de::DeTable<'_>, at: usize, path: &mut Vec<String>) -> bool {
    let inside = |s: std::ops::Range<usize>| s.start <= at && at < s.end.max(s.start + 1);
    for (k, v) in t {
        path.push(k.get_ref().to_string());
        if inside(k.span()) {
            return true;
        }
        if let toml::de::DeValue::Table(inner) = v.get_ref()
            && find(inner, at, path)
        {
            return true;
        }
        if inside(v.span()) {
            return true;
        }
        path.pop();
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn set(s: &str) -> Override {
        s.parse().unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn values_parse_as_toml_and_bare_words_as_strings() {
        assert_eq!(set("drive.gamma=3.2").value, toml::Value::Float(3.2));
        assert_eq!(set("run.cycles=20").value, toml::Value::Integer(20));
        assert_eq!(set("a=true").value, toml::Value::Boolean(true));
        assert_eq!(
            set("layer.sides=walls").value,
            toml::Value::String("walls".into())
        );
        assert_eq!(
            set("layer.sides=\"walls\"").value,
            set("layer.sides=walls").value
        );
        let t = set("effects.friction={ mu = 0.5, beta0 = 0.35 }");
        assert_eq!(t.value.get("mu"), Some(&toml::Value::Float(0.5)));
        assert_eq!(
            set("layer.box=[100.0, 100.0]")
                .value
                .as_array()
                .map(Vec::len),
            Some(2)
        );
        for bad in [
            "gamma",
            "drive..gamma=1",
            "drive.gamma=",
            "a=b c",
            "a=[1,",
            "a=1\nb=2",
        ] {
            assert!(bad.parse::<Override>().is_err(), "{bad}");
        }
    }

    #[test]
    fn a_path_creates_missing_tables_and_refuses_to_pass_through_a_value() {
        let mut t: toml::Table = toml::from_str("model = \"edmd\"\n[effects]\n").unwrap();
        set("effects.friction.mu=0").apply(&mut t).unwrap();
        assert_eq!(t["effects"]["friction"]["mu"], toml::Value::Integer(0));
        let e = set("model.x=1").apply(&mut t).unwrap_err();
        assert!(e.contains("`model` is a string"), "{e}");
    }

    #[test]
    fn errors_name_the_override_that_set_the_key() {
        let text = "model = \"ball\"\njob = \"orbit\"\n[drive]\ngamma = 3.0\n".to_string();
        let f = SceneFile::from_text(Path::new("s.toml"), text)
            .unwrap()
            .with_overrides(&[set("run.impacts=3"), set("drive.gama=2")])
            .unwrap();
        assert_eq!(f.origin(&["drive", "gama"]), "s.toml: --set drive.gama=2");
        assert_eq!(f.origin(&["impacts"]), "s.toml: --set run.impacts=3");
        assert_eq!(
            f.origin(&["drive", "gamma"]),
            "s.toml with --set run.impacts=3 --set drive.gama=2"
        );
        assert_eq!(
            key_at(&f.text, f.text.find("gama =").unwrap()),
            ["drive", "gama"]
        );
    }
}
