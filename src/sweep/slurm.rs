//! A sweep as a Slurm job array: one array task per grid point.
//!
//! `shaken sweep --slurm` writes `DIR/sweep.sbatch` and the manifest instead
//! of running anything. Task `K` runs `shaken -q sweep --point DIR K`, which
//! runs point K as a local sweep would ([`super::point::run_point`]) and
//! writes its own directory and status, so tasks never write a shared file;
//! a task whose point is already done does nothing. `shaken sweep --collect
//! DIR` then builds the manifest and `summary.csv` from what the tasks left.

use super::manifest::{SweepError, SweepSpec};
use crate::output::write_atomic;
use std::path::{Path, PathBuf};

/// The job-array script, in the sweep directory.
pub const SCRIPT_FILE: &str = "sweep.sbatch";

/// `s` quoted for a POSIX shell.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// Checks a `--slurm-opt`: an option of `sbatch` on one line, such as
/// `--time=01:00:00` or `--partition=short`.
pub fn check_option(opt: &str) -> Result<(), SweepError> {
    if opt.starts_with('-') && !opt.contains(['\n', '\r']) && opt.len() > 1 {
        Ok(())
    } else {
        Err(format!(
            "--slurm-opt `{opt}` is not an sbatch option: allowed one option on one line, \
             starting with `-`, e.g. --slurm-opt=--time=01:00:00 or --slurm-opt=--partition=short"
        ))
    }
}

/// The script of a job array of `points` tasks over the sweep in `dir`
/// (absolute), each running `exe` (absolute), with the extra `#SBATCH`
/// options `opts`. Each task's Slurm log is `DIR/slurm-JOB_TASK.out`.
pub fn script(exe: &Path, dir: &Path, points: usize, opts: &[String]) -> String {
    let name = dir
        .file_name()
        .map_or("sweep".into(), |n| n.to_string_lossy().to_string());
    let mut s = String::from("#!/bin/bash\n");
    s.push_str(&format!(
        "# shaken sweep: one array task per grid point ({points} points).\n\
         # Written by `shaken sweep --slurm`; submit with `sbatch {}`,\n\
         # merge the finished points with `shaken sweep --collect {}`.\n",
        dir.join(SCRIPT_FILE).display(),
        dir.display()
    ));
    s.push_str(&format!(
        "#SBATCH --job-name=shaken-{}\n",
        name.replace(char::is_whitespace, "-")
    ));
    s.push_str(&format!("#SBATCH --array=0-{}\n", points - 1));
    s.push_str(&format!(
        "#SBATCH --output={}\n",
        dir.join("slurm-%A_%a.out").display()
    ));
    s.push_str("#SBATCH --ntasks=1\n");
    for o in opts {
        s.push_str(&format!("#SBATCH {o}\n"));
    }
    s.push_str(&format!(
        "exec {} -q sweep --point {} \"$SLURM_ARRAY_TASK_ID\"\n",
        quote(&exe.display().to_string()),
        quote(&dir.display().to_string())
    ));
    s
}

/// Writes the script for the sweep in `dir` and returns its path; inside it
/// `dir` and `exe` are absolute, as the tasks start elsewhere.
pub fn write_script(
    exe: &Path,
    dir: &Path,
    spec: &SweepSpec,
    opts: &[String],
) -> Result<PathBuf, SweepError> {
    opts.iter().try_for_each(|o| check_option(o))?;
    let abs = |p: &Path| std::path::absolute(p).map_err(|e| format!("{}: {e}", p.display()));
    let points = spec.grid()?.len();
    let path = dir.join(SCRIPT_FILE);
    write_atomic(
        &path,
        script(&abs(exe)?, &abs(dir)?, points, opts).as_bytes(),
    )
    .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

/// Submits `script` with `sbatch --parsable` and returns the job id.
pub fn submit(script: &Path) -> Result<String, SweepError> {
    let out = std::process::Command::new("sbatch")
        .arg("--parsable")
        .arg(script)
        .output()
        .map_err(|e| format!("cannot run sbatch (is Slurm installed and on PATH?): {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "sbatch {} failed ({}): {}",
            script.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    // `--parsable` prints `jobid` or `jobid;cluster`.
    let id = text
        .trim()
        .split(';')
        .next()
        .unwrap_or_default()
        .to_string();
    if id.is_empty() {
        return Err(format!("sbatch printed no job id: {}", text.trim()));
    }
    Ok(id)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_script_has_one_task_per_point_and_quotes_its_paths() {
        let s = script(
            Path::new("/bin/sh aken"),
            Path::new("/r/it's"),
            21,
            &["--time=01:00:00".into()],
        );
        assert!(s.contains("#SBATCH --array=0-20\n"), "{s}");
        assert!(s.contains("#SBATCH --time=01:00:00\n"), "{s}");
        assert!(
            s.ends_with(
                "exec '/bin/sh aken' -q sweep --point '/r/it'\\''s' \"$SLURM_ARRAY_TASK_ID\"\n"
            ),
            "{s}"
        );
        assert!(check_option("--partition=short").is_ok());
        assert!(check_option("time=1").is_err());
        assert!(check_option("--x\n#SBATCH --y").is_err());
    }
}
