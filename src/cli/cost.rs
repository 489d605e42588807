//! `shaken cost …`: work-precision of each model.

use super::Global;
use anyhow::Result;
use clap::Subcommand;
use shaken::cost::{self, Point};
use shaken::output::{Csv, Progress, Provenance, check_output_files};
use std::path::{Path, PathBuf};

/// Cost subcommands.
#[derive(Debug, Subcommand)]
pub enum Cmd {
    /// Ball: root-finding tolerance against the error of landing phases and of
    /// located transitions, and wall time.
    Ball {
        /// Print the points as JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Work-precision figure (error against wall time, log–log).
        #[arg(long, default_value = "cost-ball.png")]
        png: PathBuf,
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
        /// Work-precision figure (error against wall time, log–log).
        #[arg(long, default_value = "cost-shallow.png")]
        png: PathBuf,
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
        /// Work-precision figure (error against wall time, log–log).
        #[arg(long, default_value = "cost-edmd.png")]
        png: PathBuf,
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
        /// Work-precision figure (error against wall time, log–log).
        #[arg(long, default_value = "cost-lattice.png")]
        png: PathBuf,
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
        /// Work-precision figure (error against wall time, log–log).
        #[arg(long, default_value = "cost-sh.png")]
        png: PathBuf,
        /// CSV of the points.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
}

/// Prints, plots and optionally saves a work-precision sweep.
pub fn report(
    points: &[Point],
    title: &str,
    json: bool,
    png: &Path,
    csv: Option<&Path>,
) -> Result<()> {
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
    cost::figure(points, title).save(png)?;
    if let Some(path) = csv {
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
    }
    if !json {
        eprintln!("wrote {}", png.display());
    }
    Ok(())
}

/// Runs a cost subcommand.
pub fn run(cmd: Cmd, g: Global) -> Result<()> {
    let (Cmd::Ball { png, csv, .. }
    | Cmd::Shallow { png, csv, .. }
    | Cmd::Edmd { png, csv, .. }
    | Cmd::Lattice { png, csv, .. }
    | Cmd::Sh { png, csv, .. }) = &cmd;
    check_output_files([Some(png.as_path()), csv.as_deref()])?;
    match cmd {
        Cmd::Ball { json, png, csv } => {
            let progress =
                Progress::new(cost::ball::TOLERANCES.len() as u64, "tolerances", g.quiet);
            let points = cost::ball::sweep(&progress)?;
            progress.finish();
            report(
                &points,
                "Ball: error against wall time over the root tolerance",
                json,
                &png,
                csv.as_deref(),
            )
        }
        Cmd::Shallow { json, png, csv } => {
            let n = (cost::shallow::CELLS.len() + cost::shallow::STEPS.len()) as u64;
            let progress = Progress::new(n, "settings", g.quiet);
            let points = cost::shallow::sweep(|| progress.inc(1))?;
            progress.finish();
            report(
                &points,
                "Shallow layer: error of direct simulation against Floquet, over grid and time step",
                json,
                &png,
                csv.as_deref(),
            )
        }
        Cmd::Edmd { json, png, csv } => {
            let progress = Progress::new(cost::edmd::RUNS, "edmd runs", g.quiet);
            let points = cost::edmd::sweep(&progress).map_err(|e| anyhow::anyhow!(e))?;
            progress.finish();
            report(
                &points,
                "EDMD: SE of the mean flight time (cycles), relative SE of the height-field S(k)",
                json,
                &png,
                csv.as_deref(),
            )
        }
        Cmd::Lattice { json, png, csv } => report(
            &cost::lattice::work_precision(),
            "Lattice: error against wall time over dt (32 × 32)",
            json,
            &png,
            csv.as_deref(),
        ),
        Cmd::Sh { json, png, csv } => {
            let progress = Progress::new(cost::sh::runs(), "sh runs", g.quiet);
            let points = cost::sh::sweep(&progress)?;
            progress.finish();
            report(
                &points,
                "Swift–Hohenberg: error against wall time over dt (per scheme) and grid N",
                json,
                &png,
                csv.as_deref(),
            )
        }
    }
}
