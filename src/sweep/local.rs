//! A sweep run here: `jobs` points at a time, each its own process.

use super::manifest::{
    Counts, State, Status, SweepError, SweepSpec, statuses, write_manifest, write_summary,
};
use super::point::run_point;
use crate::output::{Progress, interrupt};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::mpsc;

/// What a local sweep did.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Points done before this run of the sweep, and skipped.
    pub skipped: usize,
    /// The counts at the end.
    pub counts: Counts,
    /// Stopped by Ctrl-C or SIGTERM before every point ran.
    pub interrupted: bool,
    /// The manifest and the summary.
    pub files: Vec<PathBuf>,
    /// The directories of the points that failed.
    pub failed: Vec<PathBuf>,
}

/// Runs every point of the sweep in `dir` (already prepared, see
/// [`SweepSpec::prepare`]) that is not done, `jobs` at a time, with the
/// binary `exe` (EDMD points checkpointing as the spec says, see
/// [`run_point`]); rewrites the manifest as points start and finish, and
/// the summary at the end. Ctrl-C or SIGTERM stops the runs (each is sent
/// SIGTERM), leaves their points pending and returns with `interrupted`.
pub fn run_local(
    exe: &Path,
    dir: &Path,
    spec: &SweepSpec,
    jobs: usize,
    quiet: bool,
) -> Result<Outcome, SweepError> {
    let grid = spec.grid()?;
    let points = grid.points();
    let mut st = statuses(dir, &points);
    let todo: VecDeque<usize> = (0..points.len())
        .filter(|&i| st[i].status != State::Done)
        .collect();
    let skipped = points.len() - todo.len();
    let io = |e: std::io::Error| format!("{}: {e}", dir.display());
    write_manifest(dir, spec, &grid, &st).map_err(io)?;
    interrupt::install().map_err(|e| format!("installing the signal handlers: {e}"))?;
    let progress = Progress::new(todo.len() as u64, "sweep", quiet);
    let queue = Mutex::new(todo);
    let (tx, rx) = mpsc::channel::<(usize, Result<Status, SweepError>)>();
    let stop = || interrupt::requested();
    let mut first_error = None;
    std::thread::scope(|s| {
        for _ in 0..jobs.max(1) {
            let tx = tx.clone();
            let (queue, points) = (&queue, &points);
            s.spawn(move || {
                while !stop() {
                    let Some(i) = queue.lock().map_or(None, |mut q| q.pop_front()) else {
                        break;
                    };
                    let _ = tx.send((
                        i,
                        Ok(Status {
                            status: State::Running,
                            ..Status::PENDING
                        }),
                    ));
                    let r = run_point(exe, dir, spec, &points[i], &stop);
                    let _ = tx.send((i, r));
                }
            });
        }
        drop(tx);
        for (i, r) in rx {
            match r {
                Ok(status) => {
                    if status.status != State::Running {
                        progress.inc(1);
                    }
                    st[i] = status;
                }
                Err(e) => {
                    progress.inc(1);
                    first_error.get_or_insert(e);
                }
            }
            if let Err(e) = write_manifest(dir, spec, &grid, &st) {
                first_error.get_or_insert(io(e));
            }
        }
    });
    progress.finish();
    if let Some(e) = first_error {
        return Err(e);
    }
    let files = vec![
        write_manifest(dir, spec, &grid, &st).map_err(io)?,
        write_summary(dir, spec, &grid, &st).map_err(io)?,
    ];
    let failed = points
        .iter()
        .zip(&st)
        .filter(|(_, s)| s.status == State::Failed)
        .map(|(p, _)| dir.join(&p.name))
        .collect();
    Ok(Outcome {
        skipped,
        counts: Counts::of(&st),
        interrupted: interrupt::requested(),
        files,
        failed,
    })
}
