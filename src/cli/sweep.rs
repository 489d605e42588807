//! `shaken sweep …`: a scene over a grid of parameter values ([`shaken::sweep`]).

use super::{Global, SetArgs, print_report_as};
use anyhow::{Context, Result, anyhow, bail};
use shaken::edmd::run::DEFAULT_CHECKPOINT;
use shaken::registry;
use shaken::scene::RunReport;
use shaken::sweep::manifest::{LOG_FILE, State, SweepSpec, collect, statuses, write_manifest};
use shaken::sweep::{Axis, local, point, slurm};
use std::path::{Path, PathBuf};

/// The arguments of `shaken sweep` (its help is on [`super::Command::Sweep`]).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scene file (TOML), of any model.
    #[arg(required_unless_present_any = ["collect", "point"])]
    scene: Option<PathBuf>,
    /// An axis of the grid: KEY=a:b:step or KEY=v1,v2,... (repeatable).
    #[arg(long, value_name = "KEY=VALUES", value_parser = parse_axis)]
    over: Vec<Axis>,
    #[command(flatten)]
    set: SetArgs,
    /// The sweep directory (default: out/sweep-<scene name>).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Points run at a time (default: the number of cores).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Write a Slurm job array DIR/sweep.sbatch (one task per point) and the
    /// manifest instead of running; merge with --collect DIR once it has run.
    #[arg(long)]
    slurm: bool,
    /// Also submit the job array with sbatch and print its job id.
    #[arg(long, requires = "slurm")]
    submit: bool,
    /// An #SBATCH option for the script, e.g. --slurm-opt=--time=01:00:00 or
    /// --slurm-opt=--partition=short (repeatable).
    #[arg(
        long,
        value_name = "OPTION",
        requires = "slurm",
        allow_hyphen_values = true
    )]
    slurm_opt: Vec<String>,
    /// Minutes of wall time between the checkpoints of an EDMD point (as
    /// `shaken edmd run --checkpoint`; default 5). A point stopped mid-run
    /// resumes from its last checkpoint when the sweep is run again. Only
    /// EDMD scenes checkpoint.
    #[arg(long, value_name = "MINUTES")]
    checkpoint: Option<f64>,
    /// Print the sweep's counts as one JSON object instead of the text line:
    /// points, skipped (done before), then done, failed, running (or
    /// stopped) and pending, in that order.
    #[arg(long, conflicts_with_all = ["slurm", "point"])]
    json: bool,
    /// Merge the finished points of the sweep in DIR into DIR/summary.csv and
    /// update DIR/manifest.csv (after a Slurm job array, or at any time).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scene", "slurm", "point"])]
    collect: Option<PathBuf>,
    /// Run point K of the sweep in DIR (what a Slurm array task runs).
    #[arg(long, num_args = 2, value_names = ["DIR", "K"], hide = true, conflicts_with_all = ["scene", "slurm"])]
    point: Option<Vec<String>>,
}

fn parse_axis(s: &str) -> Result<Axis, String> {
    s.parse()
}

/// Runs `shaken sweep`.
pub fn run(args: Args, g: Global) -> Result<()> {
    if let Some(dir) = &args.collect {
        let (counts, files) = collect(dir).map_err(|e| anyhow!(e))?;
        let total = counts.done + counts.failed + counts.running + counts.pending;
        let mut report = RunReport {
            lines: vec![format!("{}: {counts}", dir.display())],
            files,
            numbers: vec![("points".into(), total as f64)],
        };
        report.numbers.extend(counts.numbers());
        return print_report_as(&report, args.json);
    }
    if let Some(p) = &args.point {
        return run_one(Path::new(&p[0]), &p[1]);
    }
    let Some(scene) = &args.scene else {
        bail!("give a scene file, --collect DIR or --point DIR K");
    };
    if args.over.is_empty() {
        bail!("give at least one --over KEY=VALUES, e.g. --over drive.gamma=2.0:3.0:0.05");
    }
    let model = registry::entry(&args.set.read(scene)?)?.name;
    let checkpoint = edmd_checkpoint(model, args.checkpoint)?;
    let spec = SweepSpec::new(scene, &args.set.set, &args.over, checkpoint);
    let dir = args.out.clone().unwrap_or_else(|| {
        let stem = scene
            .file_stem()
            .map_or("scene".into(), |s| s.to_string_lossy());
        PathBuf::from("out").join(format!("sweep-{stem}"))
    });
    spec.prepare(&dir).map_err(|e| anyhow!(e))?;
    spec.check(&dir).map_err(|e| anyhow!(e))?;
    let exe = std::env::current_exe().context("finding the shaken binary")?;
    let grid = spec.grid().map_err(|e| anyhow!(e))?;
    if args.slurm {
        let st = statuses(&dir, &grid.points());
        let manifest = write_manifest(&dir, &spec, &grid, &st)
            .with_context(|| format!("writing the manifest in {}", dir.display()))?;
        let script =
            slurm::write_script(&exe, &dir, &spec, &args.slurm_opt).map_err(|e| anyhow!(e))?;
        eprintln!("wrote {}", manifest.display());
        eprintln!("wrote {}", script.display());
        if args.submit {
            let id = slurm::submit(&script).map_err(|e| anyhow!(e))?;
            println!("submitted job array {id}: {} tasks", grid.len());
            eprintln!("when it has run: shaken sweep --collect {}", dir.display());
        }
        return Ok(());
    }
    let jobs = match args.jobs {
        Some(0) => bail!("--jobs must be at least 1"),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let out = local::run_local(&exe, &dir, &spec, jobs, g.quiet).map_err(|e| anyhow!(e))?;
    let mut report = RunReport {
        lines: vec![format!(
            "{}: {} points, {} done before and skipped; now {}",
            dir.display(),
            grid.len(),
            out.skipped,
            out.counts
        )],
        files: out.files.clone(),
        numbers: vec![
            ("points".into(), grid.len() as f64),
            ("skipped".into(), out.skipped as f64),
        ],
    };
    report.numbers.extend(out.counts.numbers());
    print_report_as(&report, args.json)?;
    if out.interrupted {
        bail!(
            "interrupted: the points not finished are left pending; run the same command \
             again to go on"
        );
    }
    if !out.failed.is_empty() {
        for d in out.failed.iter().take(5) {
            eprintln!("failed: {}: {}", d.display(), last_error(&d.join(LOG_FILE)));
        }
        bail!(
            "{} of {} points failed (their logs are DIR/NAME/{LOG_FILE}); run the same command \
             again to retry them",
            out.failed.len(),
            grid.len()
        );
    }
    Ok(())
}

/// `--point DIR K`: runs one point, exits non-zero unless it is done.
fn run_one(dir: &Path, k: &str) -> Result<()> {
    let spec = SweepSpec::read(dir).map_err(|e| anyhow!(e))?;
    let points = spec.grid().map_err(|e| anyhow!(e))?.points();
    let p = k
        .parse::<usize>()
        .ok()
        .and_then(|k| points.get(k))
        .ok_or_else(|| anyhow!("--point {k}: allowed a point 0 to {}", points.len() - 1))?;
    shaken::output::interrupt::install().context("installing the signal handlers")?;
    let exe = std::env::current_exe().context("finding the shaken binary")?;
    let st = point::run_point(&exe, dir, &spec, p, &shaken::output::interrupt::requested)
        .map_err(|e| anyhow!(e))?;
    println!("{}: {}", dir.join(&p.name).display(), st.status.name());
    if st.status != State::Done {
        bail!(
            "point {} ({}) is {}: {}",
            p.index,
            p.name,
            st.status.name(),
            last_error(&dir.join(&p.name).join(LOG_FILE))
        );
    }
    Ok(())
}

/// The minutes between an EDMD point's checkpoints (`given`, or the
/// default of `edmd run`), `None` for a sweep of another `model`; `given` for
/// one of those, or out of range, is an error.
fn edmd_checkpoint(model: &str, given: Option<f64>) -> Result<Option<f64>> {
    if model != shaken::edmd::scene::ENTRY.name {
        if let Some(m) = given {
            bail!(
                "--checkpoint {m}: only EDMD scenes checkpoint (this sweep's scene is model = \"{model}\")"
            );
        }
        return Ok(None);
    }
    let minutes = given.unwrap_or(DEFAULT_CHECKPOINT.as_secs_f64() / 60.0);
    if !(minutes.is_finite() && minutes > 0.0 && minutes <= 1440.0) {
        bail!("--checkpoint {minutes} is out of range: allowed 0 < minutes <= 1440");
    }
    Ok(Some(minutes))
}

/// The last line of a point's log that says `error`, or its last line.
fn last_error(log: &Path) -> String {
    let text = std::fs::read_to_string(log).unwrap_or_default();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines
        .iter()
        .rev()
        .find(|l| l.contains("error"))
        .or(lines.last())
        .map_or("(empty log)".to_string(), |l| l.trim().to_string())
}
