//! One point of a sweep, run as its own process.
//!
//! A point of an EDMD sweep runs as `shaken edmd run`, checkpointing every
//! few minutes ([`Launch::Edmd`]); one whose directory holds a checkpoint
//! (`state.bin`) from an earlier, stopped run goes on from it as `shaken
//! edmd run --resume` does ([`Launch::Resume`]), making exactly the events
//! the uninterrupted run would have made. A point of any other model runs
//! as `shaken run` and, stopped, is run again from the start.

use super::Point;
use super::manifest::{LOG_FILE, NUMBERS_FILE, SCENE_FILE, State, Status, SweepError, SweepSpec};
use crate::edmd::run_dir;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How a point's run starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Launch {
    /// `shaken run` of the scene (models without checkpoints).
    Run,
    /// `shaken edmd run` of the scene, checkpointing every `minutes` of wall time.
    Edmd {
        /// Minutes between checkpoints.
        minutes: f64,
    },
    /// `shaken edmd run --resume` of the point's directory, from its checkpoint.
    Resume {
        /// Minutes between checkpoints.
        minutes: f64,
    },
}

/// The command that runs point `p` of the sweep in `dir` as `launch` says:
/// the `shaken` binary `exe` running the sweep's copy of the scene with the
/// shared overrides, then the point's, into the point's directory (or
/// resuming the run there), its numbers as JSON on stdout.
pub fn command(exe: &Path, dir: &Path, spec: &SweepSpec, p: &Point, launch: Launch) -> Command {
    let mut cmd = Command::new(exe);
    let pdir = dir.join(&p.name);
    cmd.arg("-q");
    match launch {
        Launch::Run => {
            cmd.arg("run")
                .arg(dir.join(SCENE_FILE))
                .arg("--out")
                .arg(&pdir);
        }
        Launch::Edmd { minutes } => {
            cmd.args(["edmd", "run"])
                .arg(dir.join(SCENE_FILE))
                .arg("--out")
                .arg(&pdir)
                .arg("--checkpoint")
                .arg(minutes.to_string());
        }
        Launch::Resume { minutes } => {
            // The saved scene already holds the overrides.
            cmd.args(["edmd", "run", "--resume"])
                .arg(&pdir)
                .arg("--checkpoint")
                .arg(minutes.to_string())
                .arg("--json");
            return cmd;
        }
    }
    cmd.arg("--json");
    for s in spec
        .set
        .iter()
        .cloned()
        .chain(p.overrides.iter().map(ToString::to_string))
    {
        cmd.arg("--set").arg(s);
    }
    cmd
}

/// Runs point `p` of the sweep in `dir` with the binary `exe` and returns
/// its final status, which it has also written to the point's
/// `status.json`. A point already done is left as it is. An EDMD point
/// (one whose spec has a [`SweepSpec::checkpoint`] interval) whose directory
/// holds a checkpoint resumes from it, its log
/// appended to; any other point's directory is emptied. The point is marked
/// running, and the run's stdout and stderr go to `summary.json` and
/// `log.txt` there. `stop` is polled while the run goes on: once it says
/// so, the run is sent SIGTERM (an EDMD run checkpoints first), and the
/// point is left pending, to be run again.
pub fn run_point(
    exe: &Path,
    dir: &Path,
    spec: &SweepSpec,
    p: &Point,
    stop: &dyn Fn() -> bool,
) -> Result<Status, SweepError> {
    let before = Status::read(dir, p);
    if before.status == State::Done {
        return Ok(before);
    }
    let pdir = dir.join(&p.name);
    let io = |e: std::io::Error| format!("{}: {e}", pdir.display());
    let launch = match spec.checkpoint {
        None => Launch::Run,
        Some(minutes) if run_dir::next_cycle(&pdir).is_ok() => Launch::Resume { minutes },
        Some(minutes) => Launch::Edmd { minutes },
    };
    if !matches!(launch, Launch::Resume { .. }) && pdir.exists() {
        std::fs::remove_dir_all(&pdir).map_err(io)?;
    }
    std::fs::create_dir_all(&pdir).map_err(io)?;
    let running = Status {
        status: State::Running,
        ..Status::PENDING
    };
    running.write(&pdir).map_err(io)?;
    let stdout = std::fs::File::create(pdir.join(NUMBERS_FILE)).map_err(io)?;
    let stderr = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(pdir.join(LOG_FILE))
        .map_err(io)?;
    let mut cmd = command(exe, dir, spec, p, launch);
    cmd.stdin(Stdio::null()).stdout(stdout).stderr(stderr);
    die_with_parent(&mut cmd);
    let clock = Instant::now();
    let status = match cmd.spawn() {
        Ok(child) => match wait(child, stop).map_err(io)? {
            None => Status::PENDING,
            Some(code) => Status {
                status: if code == Some(0) {
                    State::Done
                } else {
                    State::Failed
                },
                exit_code: code,
                wall_seconds: Some(clock.elapsed().as_secs_f64()),
            },
        },
        Err(e) => {
            std::fs::write(
                pdir.join(LOG_FILE),
                format!("cannot start {}: {e}\n", exe.display()),
            )
            .map_err(io)?;
            Status {
                status: State::Failed,
                ..Status::PENDING
            }
        }
    };
    status.write(&pdir).map_err(io)?;
    Ok(status)
}

/// Waits for `child`: `Some(exit code)` when it finished (the code `None`
/// when a signal ended it), `None` when it failed once `stop` said to stop.
fn wait(mut child: Child, stop: &dyn Fn() -> bool) -> std::io::Result<Option<Option<i32>>> {
    let mut asked = false;
    loop {
        if let Some(s) = child.try_wait()? {
            // Ctrl-C reaches the run too, which may end before `stop` is polled.
            let stopped = (asked || stop()) && !s.success();
            return Ok((!stopped).then_some(s.code()));
        }
        if !asked && stop() {
            asked = true;
            terminate(&child);
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Sends SIGTERM (the run stops at its next safe point).
fn terminate(child: &Child) {
    #[cfg(unix)]
    if let Ok(pid) = i32::try_from(child.id()) {
        // SAFETY: kill(2) with the id of a child not yet reaped.
        unsafe {
            libc::kill(pid, libc::SIGTERM);
        }
    }
    #[cfg(not(unix))]
    let _ = child;
}

/// On Linux, has the kernel kill the run if the thread that started it dies
/// (the sweep killed with `kill -9`), so that no orphan writes into a point
/// directory that a rerun of the sweep is running again.
fn die_with_parent(cmd: &mut Command) {
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::process::CommandExt;
        // SAFETY: prctl is async-signal-safe, as pre_exec requires.
        unsafe {
            cmd.pre_exec(|| {
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
                Ok(())
            });
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = cmd;
}
