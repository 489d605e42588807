//! Helpers shared by the integration tests: run the `shaken` binary in a
//! directory, make a scratch directory, build a scene from text.
//!
//! Each test file compiles this module on its own (`mod common;`) and uses only
//! the helpers it needs, so the others would be reported as dead there.
#![allow(dead_code)]

use shaken::scene::{Job, SceneError, SceneFile};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `shaken` binary with `args` in `dir` and collects its output.
pub fn shaken(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shaken"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run shaken")
}

/// A fresh-or-existing scratch directory `shaken-<name>-<pid>` in the system
/// temporary directory; `name` must be unique within one test file.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("shaken-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Builds a scene from its text, named `test.toml` in error messages.
pub fn scene(text: &str) -> Result<Box<dyn Job>, SceneError> {
    shaken::registry::build(&SceneFile::from_text(
        Path::new("test.toml"),
        text.to_string(),
    )?)
}

/// A small frictional EDMD scene (Bizon's restitution law, contact time 1e-4,
/// Γ = 3, f* = 0.4, periodic) of `side × side` σ and depth `depth` σ, with the
/// given `[observe]` lines.
pub fn small_edmd_scene(side: f64, depth: f64, cycles: u64, seed: u64, observe: &str) -> String {
    format!(
        r#"
model = "edmd"
[drive]
gamma = 3.0
f_star = 0.4
[layer]
box = [{side:?}, {side:?}]
depth = {depth:?}
sides = "periodic"
[effects]
friction = {{ mu = 0.5, beta0 = 0.35 }}
restitution = {{ e0 = 0.7, law = "bizon" }}
contact_time = {{ tc = 1e-4 }}
[run]
cycles = {cycles}
seed = {seed}
[observe]
{observe}
"#
    )
}
