//! A run's output directory: what is in it, whether a new run may write there,
//! and the segments that a run and its resumes leave.
//!
//! A fresh run writes `scene.toml`, `state.bin` and its outputs (`flight.csv`,
//! `height_field.npz`, …). A run resumed at cycle `c` writes its outputs as
//! `NAME-from-00000c.EXT` beside them, so that each segment's files cover the
//! cycles from its start to its last checkpoint; [`segments`] lists them in order.

use super::EdmdError;
use super::state::{STATE_FILE, next_cycle as state_cycle};
use std::path::{Path, PathBuf};

/// Copy of the scene in an output directory.
pub const SCENE_FILE: &str = "scene.toml";

fn err(m: String) -> EdmdError {
    EdmdError::RunDir(m)
}

/// Stems of the files a run writes (each followed by `.EXT`, `-from-…` or
/// `-phase…`).
const RUN_STEMS: &[&str] = &[
    "run",
    "flight",
    "com",
    "energies",
    "collisions",
    "profiles",
    "height_field",
    "height_spectrum",
    "pattern-last",
    "snapshot-",
];

fn is_run_file(name: &str) -> bool {
    name == STATE_FILE
        || name == SCENE_FILE
        || RUN_STEMS.iter().any(|s| {
            name.strip_prefix(s).is_some_and(|rest| {
                s.ends_with('-') || rest.starts_with('.') || rest.starts_with('-')
            })
        }) && [".csv", ".npz", ".png", ".svg", ".json"]
            .iter()
            .any(|e| name.ends_with(e))
}

/// The next cycle of the run in `dir`, from its `state.bin`.
pub fn next_cycle(dir: &Path) -> Result<u64, EdmdError> {
    let path = dir.join(STATE_FILE);
    let bytes = std::fs::read(&path).map_err(|e| err(format!("{}: {e}", path.display())))?;
    state_cycle(&bytes).map_err(|e| err(format!("{}: {e}", path.display())))
}

/// Makes `dir` ready for a fresh run: creates it, and refuses one that holds
/// another run unless `force`, in which case that run's files are removed
/// (only files a run writes; anything else in the directory is left alone).
pub fn prepare_fresh(dir: &Path, force: bool) -> Result<(), EdmdError> {
    if dir.join(STATE_FILE).exists() || dir.join(SCENE_FILE).exists() {
        if !force {
            let at = next_cycle(dir)
                .map(|c| format!(" (its state is at cycle {c})"))
                .unwrap_or_default();
            return Err(err(format!(
                "{} holds another run{at}: resume it with `--resume {}`, choose another \
                 --out, or pass --force to replace it",
                dir.display(),
                dir.display()
            )));
        }
        let entries = std::fs::read_dir(dir).map_err(|e| err(format!("{}: {e}", dir.display())))?;
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().to_string();
            if is_run_file(&name) {
                std::fs::remove_file(entry.path())
                    .map_err(|e| err(format!("{}: {e}", entry.path().display())))?;
            }
        }
    }
    check_writable(dir)
}

/// Creates `dir` if needed and checks that files can be written there, before
/// any work is done.
pub fn check_writable(dir: &Path) -> Result<(), EdmdError> {
    std::fs::create_dir_all(dir).map_err(|e| err(format!("{}: {e}", dir.display())))?;
    let probe = dir.join(format!(".shaken-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .and_then(|()| std::fs::remove_file(&probe))
        .map_err(|e| err(format!("{}: cannot write there: {e}", dir.display())))
}

/// The files `STEM.EXT` and `STEM-from-CYCLE.EXT` in `dir`, with the cycle each
/// segment starts at, in order of that cycle.
pub fn segments(dir: &Path, stem: &str, ext: &str) -> Result<Vec<(u64, PathBuf)>, EdmdError> {
    let entries = std::fs::read_dir(dir).map_err(|e| err(format!("{}: {e}", dir.display())))?;
    let mut out = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        let Some(rest) = name.strip_prefix(stem) else {
            continue;
        };
        let Some(mid) = rest.strip_suffix(&format!(".{ext}")) else {
            continue;
        };
        let start = if mid.is_empty() {
            0
        } else if let Some(c) = mid.strip_prefix("-from-").and_then(|c| c.parse().ok()) {
            c
        } else {
            continue;
        };
        out.push((start, entry.path()));
    }
    out.sort();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_files_are_recognised_and_segments_ordered() {
        assert!(is_run_file("flight-from-000040.csv"));
        assert!(is_run_file("height_field-phase0.50.png"));
        assert!(is_run_file("snapshot-000050.npz"));
        assert!(!is_run_file("notes.txt"));
        assert!(!is_run_file("flightplan.txt"));
        let dir = std::env::temp_dir().join(format!("shaken-run-dir-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for f in [
            "height_field-from-000120.npz",
            "height_field.npz",
            "height_field-from-000040.npz",
            "height_field-phase0.00.png",
            "height_fieldx.npz",
        ] {
            std::fs::write(dir.join(f), b"").unwrap();
        }
        let s = segments(&dir, "height_field", "npz").unwrap();
        let starts: Vec<u64> = s.iter().map(|(c, _)| *c).collect();
        assert_eq!(starts, [0, 40, 120]);
        std::fs::write(dir.join(STATE_FILE), b"x").unwrap();
        std::fs::write(dir.join("keep.txt"), b"x").unwrap();
        let e = prepare_fresh(&dir, false).unwrap_err().to_string();
        assert!(
            e.contains("holds another run") && e.contains("--force"),
            "{e}"
        );
        prepare_fresh(&dir, true).unwrap();
        assert!(dir.join("keep.txt").exists() && dir.join("height_fieldx.npz").exists());
        assert!(!dir.join("height_field.npz").exists() && !dir.join(STATE_FILE).exists());
        std::fs::remove_dir_all(dir).unwrap();
    }
}
