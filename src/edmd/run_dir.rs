//! A run's output directory: what is in it, whether a new run may write there,
//! and the segments that a run and its resumes leave.
//!
//! A fresh run writes `scene.toml`, `state.bin` and its outputs (`flight.csv`,
//! `height_field.npz`, …). A run resumed at cycle `c` writes its outputs as
//! `NAME-from-00000c.EXT` beside them, so that each segment's files cover the
//! cycles from its start to its last checkpoint; [`segments`] lists them in order.
//! Each segment's `run.json` (or `run-from-…json`), rewritten at every
//! checkpoint, says how far it has come; [`status`] reads the latest.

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

/// How far the run in a directory has come, from its latest segment's
/// `run.json` (rewritten at every checkpoint) and its saved scene.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RunStatus {
    /// The run directory.
    pub dir: PathBuf,
    /// Grains.
    pub particles: u64,
    /// The next cycle to run (cycles done).
    pub next_cycle: u64,
    /// The cycle the latest segment runs to: its own `end_cycle`, or (runs
    /// that do not record it) the scene's `run.cycles`.
    pub end_cycle: u64,
    /// Segments (the fresh run and each resume).
    pub segments: usize,
    /// The latest segment's first cycle.
    pub segment_start: u64,
    /// Wall seconds per cycle over the latest segment (None: no cycle yet).
    pub seconds_per_cycle: Option<f64>,
    /// Collisions per wall second over the latest segment.
    pub collisions_per_second: Option<f64>,
    /// Wall seconds of every segment together.
    pub wall_seconds: f64,
    /// Seconds since the latest `run.json` was written.
    pub since_checkpoint: Option<f64>,
}

impl RunStatus {
    /// Whether the latest segment has reached its end.
    pub fn finished(&self) -> bool {
        self.next_cycle >= self.end_cycle
    }

    /// Wall seconds still to go at the latest segment's pace.
    pub fn remaining_seconds(&self) -> Option<f64> {
        self.seconds_per_cycle
            .map(|s| s * self.end_cycle.saturating_sub(self.next_cycle) as f64)
    }
}

/// The [`RunStatus`] of the run in `dir`.
pub fn status(dir: &Path) -> Result<RunStatus, EdmdError> {
    let logs = segments(dir, "run", "json")?;
    let Some((_, latest)) = logs.last() else {
        return Err(err(format!(
            "{}: no run.json: not the output directory of `shaken edmd run`, or its \
             run has not reached its first checkpoint",
            dir.display()
        )));
    };
    let read = |path: &Path| -> Result<serde_json::Value, EdmdError> {
        let text =
            std::fs::read_to_string(path).map_err(|e| err(format!("{}: {e}", path.display())))?;
        serde_json::from_str(&text).map_err(|e| err(format!("{}: {e}", path.display())))
    };
    let field = |v: &serde_json::Value, path: &Path, key: &str| -> Result<f64, EdmdError> {
        v.get(key)
            .and_then(serde_json::Value::as_f64)
            .ok_or_else(|| err(format!("{}: no number `{key}`", path.display())))
    };
    let mut wall = 0.0;
    for (_, path) in &logs {
        wall += field(&read(path)?, path, "wall_seconds")?;
    }
    let last = read(latest)?;
    let start = field(&last, latest, "start_cycle")? as u64;
    let next = field(&last, latest, "next_cycle")? as u64;
    let seconds = field(&last, latest, "wall_seconds")?;
    let collisions = field(&last, latest, "collisions")?;
    let end = match last.get("end_cycle").and_then(serde_json::Value::as_u64) {
        Some(e) => e,
        None => {
            let path = dir.join(SCENE_FILE);
            let text = std::fs::read_to_string(&path)
                .map_err(|e| err(format!("{}: {e}", path.display())))?;
            let scene: toml::Value =
                toml::from_str(&text).map_err(|e| err(format!("{}: {e}", path.display())))?;
            scene
                .get("run")
                .and_then(|r| r.get("cycles"))
                .and_then(toml::Value::as_integer)
                .and_then(|c| u64::try_from(c).ok())
                .ok_or_else(|| err(format!("{}: no run.cycles", path.display())))?
        }
    };
    let done = next.saturating_sub(start);
    let since = std::fs::metadata(latest)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.elapsed().ok())
        .map(|d| d.as_secs_f64());
    Ok(RunStatus {
        dir: dir.to_path_buf(),
        particles: field(&last, latest, "particles")? as u64,
        next_cycle: next,
        end_cycle: end,
        segments: logs.len(),
        segment_start: start,
        seconds_per_cycle: (done > 0).then(|| seconds / done as f64),
        collisions_per_second: (seconds > 0.0).then(|| collisions / seconds),
        wall_seconds: wall,
        since_checkpoint: since,
    })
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

    #[test]
    fn status_reads_the_latest_segment() {
        let dir = std::env::temp_dir().join(format!("shaken-run-status-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        assert!(
            status(&dir)
                .unwrap_err()
                .to_string()
                .contains("no run.json")
        );
        // A fresh run that stopped at cycle 40 without recording its end,
        // resumed to 100 and now at 70.
        std::fs::write(dir.join(SCENE_FILE), "[run]\ncycles = 60\n").unwrap();
        std::fs::write(
            dir.join("run.json"),
            r#"{"particles": 500, "start_cycle": 0, "next_cycle": 40, "wall_seconds": 80.0, "collisions": 4e6}"#,
        )
        .unwrap();
        let s = status(&dir).unwrap();
        assert_eq!((s.next_cycle, s.end_cycle, s.segments), (40, 60, 1));
        assert_eq!(s.seconds_per_cycle, Some(2.0));
        assert_eq!(s.remaining_seconds(), Some(40.0));
        std::fs::write(
            dir.join("run-from-000040.json"),
            r#"{"particles": 500, "start_cycle": 40, "next_cycle": 70, "end_cycle": 100, "wall_seconds": 90.0, "collisions": 6e6}"#,
        )
        .unwrap();
        let s = status(&dir).unwrap();
        assert_eq!(
            (s.next_cycle, s.end_cycle, s.segments, s.segment_start),
            (70, 100, 2, 40)
        );
        assert_eq!(s.seconds_per_cycle, Some(3.0));
        assert_eq!(s.remaining_seconds(), Some(90.0));
        assert_eq!(s.collisions_per_second, Some(6e6 / 90.0));
        assert_eq!(s.wall_seconds, 170.0);
        assert!(!s.finished() && s.since_checkpoint.is_some_and(|t| t < 60.0));
        std::fs::remove_dir_all(dir).unwrap();
    }
}
