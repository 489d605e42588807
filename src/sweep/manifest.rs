//! The records of a sweep: its arguments (`sweep.json`), each point's
//! status (`NAME/status.json`), and the two tables built from them,
//! `manifest.csv` and `summary.csv`.

use super::{Axis, Grid, Point, show};
use crate::output::{Csv, Provenance, write_atomic};
use crate::scene::{Numbers, Override, SceneFile};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The arguments of a sweep, as `sweep.json` records them.
pub const SPEC_FILE: &str = "sweep.json";
/// The copy of the scene the points run from.
pub const SCENE_FILE: &str = "scene.toml";
/// The table of points and their status.
pub const MANIFEST_FILE: &str = "manifest.csv";
/// The table of the runs' numbers.
pub const SUMMARY_FILE: &str = "summary.csv";
/// A point's status, in its directory.
pub const STATUS_FILE: &str = "status.json";
/// A point's numbers (the stdout of `shaken run --json`), in its directory.
pub const NUMBERS_FILE: &str = "summary.json";
/// A point's stderr, in its directory.
pub const LOG_FILE: &str = "log.txt";

/// What a sweep runs: the scene (by the path given), the overrides every
/// point shares, and the axes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// The scene file as given on the command line (its text is copied to
    /// `DIR/scene.toml`).
    pub scene: String,
    /// The shared `--set` overrides, as `key=value`.
    pub set: Vec<String>,
    /// The `--over` arguments, as given.
    pub over: Vec<String>,
    /// Minutes of wall time between the checkpoints of an EDMD point
    /// (`--checkpoint`, or the default of `shaken edmd run`); `None` for a
    /// scene of another model, whose points do not checkpoint. The interval
    /// changes no result, so a rerun may give another.
    #[serde(default)]
    pub checkpoint: Option<f64>,
}

/// Why a sweep cannot go on.
pub type SweepError = String;

impl SweepSpec {
    /// The spec of `scene` with shared overrides `set` over `axes`, its EDMD
    /// points checkpointing every `checkpoint` minutes.
    pub fn new(scene: &Path, set: &[Override], axes: &[Axis], checkpoint: Option<f64>) -> Self {
        Self {
            scene: scene.display().to_string(),
            set: set.iter().map(Override::to_string).collect(),
            over: axes.iter().map(Axis::to_string).collect(),
            checkpoint,
        }
    }

    /// The shared overrides, parsed back.
    pub fn overrides(&self) -> Result<Vec<Override>, SweepError> {
        self.set.iter().map(|s| s.parse()).collect()
    }

    /// The grid, parsed back.
    pub fn grid(&self) -> Result<Grid, SweepError> {
        Grid::new(
            self.over
                .iter()
                .map(|s| s.parse())
                .collect::<Result<_, _>>()?,
        )
    }

    /// Reads the spec of the sweep in `dir`.
    pub fn read(dir: &Path) -> Result<Self, SweepError> {
        let path = dir.join(SPEC_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            format!(
                "{}: {e} (is {} a sweep directory? `shaken sweep SCENE --over … --out DIR` makes one)",
                path.display(),
                dir.display()
            )
        })?;
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Makes `dir` the sweep directory of this spec: a new one gets
    /// `sweep.json` and the copy of the scene; an existing one must hold the
    /// same arguments and the same scene text, so that its finished points
    /// belong to this sweep, and its `sweep.json` takes this spec's
    /// checkpoint interval.
    pub fn prepare(&self, dir: &Path) -> Result<(), SweepError> {
        let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
        let text =
            std::fs::read_to_string(&self.scene).map_err(|e| io(Path::new(&self.scene), e))?;
        if dir.join(SPEC_FILE).exists() {
            let old = Self::read(dir)?;
            if old.set != self.set || old.over != self.over {
                return Err(format!(
                    "{} holds a sweep with other arguments: it has {}; run it with those to \
                     go on, or give another --out",
                    dir.display(),
                    old.arguments()
                ));
            }
            let copy = dir.join(SCENE_FILE);
            let saved = std::fs::read_to_string(&copy).map_err(|e| io(&copy, e))?;
            if saved != text {
                return Err(format!(
                    "{} has changed since the sweep in {} started (its copy is {}): \
                     give another --out for the new scene",
                    self.scene,
                    dir.display(),
                    copy.display()
                ));
            }
            if old.checkpoint == self.checkpoint {
                return Ok(());
            }
        } else {
            std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
            write_atomic(&dir.join(SCENE_FILE), text.as_bytes()).map_err(|e| io(dir, e))?;
        }
        let json = serde_json::to_string_pretty(self).map_err(|e| e.to_string())?;
        write_atomic(&dir.join(SPEC_FILE), format!("{json}\n").as_bytes()).map_err(|e| io(dir, e))
    }

    /// The arguments as a command line shows them.
    pub fn arguments(&self) -> String {
        let mut parts: Vec<String> = self.set.iter().map(|s| format!("--set '{s}'")).collect();
        parts.extend(self.over.iter().map(|s| format!("--over '{s}'")));
        parts.join(" ")
    }

    /// Checks, before anything runs, that the scene with the shared
    /// overrides and each point's values builds, so that a misspelt key
    /// fails at once and not in every point's log.
    pub fn check(&self, dir: &Path) -> Result<(), SweepError> {
        let shared = self.overrides()?;
        let file = SceneFile::read(&dir.join(SCENE_FILE)).map_err(|e| e.to_string())?;
        for p in self.grid()?.points() {
            let all: Vec<Override> = shared.iter().chain(&p.overrides).cloned().collect();
            let f = file
                .clone()
                .with_overrides(&all)
                .map_err(|e| e.to_string())?;
            crate::registry::build(&f)
                .map_err(|e| format!("point {} ({}): {e}", p.index, p.name))?;
        }
        Ok(())
    }
}

/// Where a point is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum State {
    /// Not started, or stopped before it finished and to be run again.
    Pending,
    /// Started; a point still `running` when nothing runs it was stopped.
    Running,
    /// Finished with exit code 0.
    Done,
    /// Finished with a non-zero exit code, or could not start.
    Failed,
}

impl State {
    /// The lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pending => "pending",
            Self::Running => "running",
            Self::Done => "done",
            Self::Failed => "failed",
        }
    }
}

/// A point's `status.json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Status {
    /// Where it is.
    pub status: State,
    /// The exit code of its run, once finished (none if killed by a signal).
    pub exit_code: Option<i32>,
    /// Wall time of its run in seconds, once finished.
    pub wall_seconds: Option<f64>,
}

impl Status {
    /// A point not started.
    pub const PENDING: Self = Self {
        status: State::Pending,
        exit_code: None,
        wall_seconds: None,
    };

    /// The status of point `p` of the sweep in `dir`: pending if its
    /// directory has no readable status.
    pub fn read(dir: &Path, p: &Point) -> Self {
        std::fs::read_to_string(dir.join(&p.name).join(STATUS_FILE))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or(Self::PENDING)
    }

    /// Writes this as the status of the point in `point_dir`.
    pub fn write(&self, point_dir: &Path) -> std::io::Result<()> {
        let json = serde_json::to_string(self).map_err(std::io::Error::other)?;
        write_atomic(&point_dir.join(STATUS_FILE), format!("{json}\n").as_bytes())
    }
}

/// The statuses of every point of the sweep in `dir`.
pub fn statuses(dir: &Path, points: &[Point]) -> Vec<Status> {
    points.iter().map(|p| Status::read(dir, p)).collect()
}

/// Writes `manifest.csv`: one row per point with its index, directory,
/// parameter values, status, exit code and wall time.
pub fn write_manifest(
    dir: &Path,
    spec: &SweepSpec,
    grid: &Grid,
    st: &[Status],
) -> std::io::Result<PathBuf> {
    let mut columns = vec!["point".to_string(), "dir".to_string()];
    columns.extend(grid.columns());
    columns.extend(["status", "exit_code", "wall_seconds"].map(String::from));
    let mut csv = Csv::new(&columns);
    for (p, s) in grid.points().iter().zip(st) {
        let mut row = vec![p.index.to_string(), p.name.clone()];
        row.extend(p.overrides.iter().map(|o| show(&o.value)));
        row.push(s.status.name().to_string());
        row.push(s.exit_code.map_or(String::new(), |c| c.to_string()));
        row.push(s.wall_seconds.map_or(String::new(), |w| format!("{w:.3}")));
        csv.push_fields(&row);
    }
    let path = dir.join(MANIFEST_FILE);
    csv.write(
        &path,
        &provenance("sweep manifest: one row per grid point", spec),
    )?;
    Ok(path)
}

fn provenance(what: &str, spec: &SweepSpec) -> Provenance {
    Provenance::new(
        what,
        format!("shaken sweep {} {}", spec.scene, spec.arguments()),
    )
}

/// The numbers a finished point's run reported (`summary.json`), in order;
/// empty if the file is missing or unreadable.
pub fn numbers(point_dir: &Path) -> Vec<(String, Option<f64>)> {
    #[derive(Deserialize)]
    struct Record {
        numbers: Numbers,
    }
    std::fs::read_to_string(point_dir.join(NUMBERS_FILE))
        .ok()
        .and_then(|t| serde_json::from_str::<Record>(&t).ok())
        .map(|r| {
            r.numbers
                .0
                .into_iter()
                .map(|(k, v)| (k, v.is_finite().then_some(v)))
                .collect()
        })
        .unwrap_or_default()
}

/// Writes `summary.csv`: one row per point, the parameter columns first,
/// then its status and the numbers of its run (every name any finished run
/// reported, in the order first seen; empty where a run has none).
pub fn write_summary(
    dir: &Path,
    spec: &SweepSpec,
    grid: &Grid,
    st: &[Status],
) -> std::io::Result<PathBuf> {
    let points = grid.points();
    let found: Vec<Vec<(String, Option<f64>)>> = points
        .iter()
        .zip(st)
        .map(|(p, s)| {
            if s.status == State::Done {
                numbers(&dir.join(&p.name))
            } else {
                Vec::new()
            }
        })
        .collect();
    let mut names: Vec<String> = Vec::new();
    for (k, _) in found.iter().flatten() {
        if !names.contains(k) {
            names.push(k.clone());
        }
    }
    let mut columns = grid.columns();
    columns.push("status".to_string());
    columns.extend(names.iter().cloned());
    let mut csv = Csv::new(&columns);
    for ((p, s), nums) in points.iter().zip(st).zip(&found) {
        let mut row: Vec<String> = p.overrides.iter().map(|o| show(&o.value)).collect();
        row.push(s.status.name().to_string());
        for n in &names {
            let v = nums.iter().find(|(k, _)| k == n).and_then(|(_, v)| *v);
            row.push(v.map_or(String::new(), |x| x.to_string()));
        }
        csv.push_fields(&row);
    }
    let path = dir.join(SUMMARY_FILE);
    csv.write(
        &path,
        &provenance("sweep summary: one row per grid point", spec),
    )?;
    Ok(path)
}

/// How many points are in each state.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// Finished with exit code 0.
    pub done: usize,
    /// Finished otherwise.
    pub failed: usize,
    /// Started and not finished (running now, or stopped).
    pub running: usize,
    /// Not started.
    pub pending: usize,
}

impl Counts {
    /// The counts of `st`.
    pub fn of(st: &[Status]) -> Self {
        let mut c = Self::default();
        for s in st {
            match s.status {
                State::Done => c.done += 1,
                State::Failed => c.failed += 1,
                State::Running => c.running += 1,
                State::Pending => c.pending += 1,
            }
        }
        c
    }
}

impl Counts {
    /// The counts as named numbers: `done`, `failed`, `running` (or stopped)
    /// and `pending`, in that order.
    pub fn numbers(&self) -> Vec<(String, f64)> {
        [
            ("done", self.done),
            ("failed", self.failed),
            ("running", self.running),
            ("pending", self.pending),
        ]
        .map(|(k, v)| (k.to_string(), v as f64))
        .to_vec()
    }
}

impl std::fmt::Display for Counts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} done, {} failed, {} running or stopped, {} pending",
            self.done, self.failed, self.running, self.pending
        )
    }
}

/// `shaken sweep --collect DIR`: reads every point's status, rewrites the
/// manifest and the summary, and returns the counts and the files written.
pub fn collect(dir: &Path) -> Result<(Counts, Vec<PathBuf>), SweepError> {
    let spec = SweepSpec::read(dir)?;
    let grid = spec.grid()?;
    let st = statuses(dir, &grid.points());
    let io = |e: std::io::Error| format!("{}: {e}", dir.display());
    let files = vec![
        write_manifest(dir, &spec, &grid, &st).map_err(io)?,
        write_summary(dir, &spec, &grid, &st).map_err(io)?,
    ];
    Ok((Counts::of(&st), files))
}
