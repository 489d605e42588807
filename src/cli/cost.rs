//! `shaken cost …`: work-precision of each model.

use super::Global;
use anyhow::Result;
use clap::Subcommand;
use shaken::cost::{self, Point};
use shaken::output::{Csv, Progress, Provenance};
use std::path::PathBuf;

/// Cost subcommands.
#[derive(Debug, Subcommand)]
pub enum Cmd {
    /// Ball: root-finding tolerance against the error of landing phases and of
    /// located transitions, and wall time.
    Ball {
        /// Print the points as JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Work-precision figure (error against wall time, log–log; PNG).
        #[arg(long, default_value = "cost-ball.png")]
        png: PathBuf,
        #[command(flatten)]
        svg: super::SvgArg,
        /// CSV of the points.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Shallow layer: error of the directly simulated λ and Γc against the
    /// Floquet values, and wall time, over grid size and time step.
    Shallow {
        /// Print the points as JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Work-precision figure (error against wall time, log–log; PNG).
        #[arg(long, default_value = "cost-shallow.png")]
        png: PathBuf,
        #[command(flatten)]
        svg: super::SvgArg,
        /// CSV of the points.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// EDMD: statistical errors of the layer's mean flight time and of its
    /// height-field structure factor against wall time over cycles averaged and
    /// box size, and the plate root tolerance.
    Edmd {
        /// Print the points as JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Work-precision figure (error against wall time, log–log; PNG).
        #[arg(long, default_value = "cost-edmd.png")]
        png: PathBuf,
        #[command(flatten)]
        svg: super::SvgArg,
        /// CSV of the points.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Lattice: time step against the Verlet trajectory error and the BAOAB
    /// kinetic-temperature bias, and wall time.
    Lattice {
        /// Print the points as JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Work-precision figure (error against wall time, log–log; PNG).
        #[arg(long, default_value = "cost-lattice.png")]
        png: PathBuf,
        #[command(flatten)]
        svg: super::SvgArg,
        /// CSV of the points.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Swift–Hohenberg: error against wall time for each ETD scheme over dt, and
    /// for the grid resolution.
    #[command(name = "swift-hohenberg", visible_alias = "sh")]
    Sh {
        /// Print the points as JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Work-precision figure (error against wall time, log–log; PNG).
        #[arg(long, default_value = "cost-sh.png")]
        png: PathBuf,
        #[command(flatten)]
        svg: super::SvgArg,
        /// CSV of the points.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
}

/// Where a sweep's figure and table go, checked before the sweep.
struct Outputs {
    figures: Vec<PathBuf>,
    csv: Option<PathBuf>,
}

/// Prints, plots and optionally saves a work-precision sweep.
fn report(points: &[Point], title: &str, json: bool, out: &Outputs) -> Result<()> {
    if json {
        println!("{}", serde_json::to_string_pretty(points)?);
    } else {
        let w = points
            .iter()
            .map(|p| p.curve.chars().count())
            .max()
            .unwrap_or(0)
            .max(5);
        println!(
            "{:<w$} {:>12} {:>14} {:>12}",
            "curve", "setting", "error", "seconds"
        );
        for p in points {
            println!(
                "{:<w$} {:>12.3e} {:>14.3e} {:>12.4}",
                p.curve, p.setting, p.error, p.seconds
            );
        }
    }
    let fig = cost::figure(points, title);
    for path in &out.figures {
        fig.save(path)?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &out.csv {
        let mut table = Csv::new(&["curve", "setting", "error", "seconds"]);
        for p in points {
            table.push_fields(&[
                p.curve.clone(),
                p.setting.to_string(),
                p.error.to_string(),
                p.seconds.to_string(),
            ]);
        }
        table.write(path, &Provenance::new(title, "shaken cost"))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

/// Runs a cost subcommand.
pub fn run(cmd: Cmd, g: Global) -> Result<()> {
    let (Cmd::Ball { png, svg, csv, .. }
    | Cmd::Shallow { png, svg, csv, .. }
    | Cmd::Edmd { png, svg, csv, .. }
    | Cmd::Lattice { png, svg, csv, .. }
    | Cmd::Sh { png, svg, csv, .. }) = &cmd;
    let out = Outputs {
        figures: svg.checked(Some(png.clone()), &[csv.as_deref()])?,
        csv: csv.clone(),
    };
    match cmd {
        Cmd::Ball { json, .. } => {
            let progress =
                Progress::new(cost::ball::TOLERANCES.len() as u64, "tolerances", g.quiet);
            let points = cost::ball::sweep(&progress)?;
            progress.finish();
            report(
                &points,
                "Ball: error against wall time over the root tolerance",
                json,
                &out,
            )
        }
        Cmd::Shallow { json, .. } => {
            let n = (cost::shallow::CELLS.len() + cost::shallow::STEPS.len()) as u64;
            let progress = Progress::new(n, "settings", g.quiet);
            let points = cost::shallow::sweep(|| progress.inc(1))?;
            progress.finish();
            report(
                &points,
                "Shallow layer: error of direct simulation against Floquet, over grid and time step",
                json,
                &out,
            )
        }
        Cmd::Edmd { json, .. } => {
            let progress = Progress::new(cost::edmd::RUNS, "edmd runs", g.quiet);
            let points = cost::edmd::sweep(&progress).map_err(|e| anyhow::anyhow!(e))?;
            progress.finish();
            report(
                &points,
                "EDMD: SE of the mean flight time (cycles), relative SE of the height-field S(k)",
                json,
                &out,
            )
        }
        Cmd::Lattice { json, .. } => report(
            &cost::lattice::work_precision(),
            "Lattice: error against wall time over dt (32 × 32)",
            json,
            &out,
        ),
        Cmd::Sh { json, .. } => {
            let progress = Progress::new(cost::sh::runs(), "sh runs", g.quiet);
            let points = cost::sh::sweep(&progress)?;
            progress.finish();
            report(
                &points,
                "Swift–Hohenberg: error against wall time over dt (per scheme) and grid N",
                json,
                &out,
            )
        }
    }
}
