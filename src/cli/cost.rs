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
    /// EDMD: the systematic error of the layer's mean flight time that each
    /// accuracy knob leaves (contact time t_c, plate root tolerance, box side,
    /// cycles averaged), against a run's CPU time, with its statistical error
    /// over 8 seeds; a point within 2 standard errors of zero is marked not
    /// resolved. About three minutes of CPU time, run over the cores.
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

/// How a sweep timed its runs.
#[derive(Clone, Copy)]
enum Clock {
    /// Wall time (CSV column `seconds`).
    Wall,
    /// CPU time of the thread that ran each run (CSV column `cpu_seconds`).
    Cpu,
}

impl Clock {
    fn axis(self) -> &'static str {
        match self {
            Clock::Wall => "wall time (s)",
            Clock::Cpu => "CPU time of a run (s)",
        }
    }

    fn column(self) -> &'static str {
        match self {
            Clock::Wall => "seconds",
            Clock::Cpu => "cpu_seconds",
        }
    }
}

/// Prints, plots and optionally saves a work-precision sweep. A sweep of
/// stochastic runs has a statistical error on each point: the table and the CSV
/// show it and whether the point is resolved.
fn report(points: &[Point], title: &str, clock: Clock, json: bool, out: &Outputs) -> Result<()> {
    let stats = points.iter().any(|p| p.stat.is_some());
    let stat = |p: &Point| p.stat.map_or(String::new(), |s| format!("{s:.3e}"));
    let resolved = |p: &Point| if p.resolved() { "yes" } else { "no" };
    if json {
        println!("{}", serde_json::to_string_pretty(points)?);
    } else {
        let w = points
            .iter()
            .map(|p| p.curve.chars().count())
            .max()
            .unwrap_or(0)
            .max(5);
        let mut head = format!("{:<w$} {:>12} {:>14}", "curve", "setting", "error");
        if stats {
            head.push_str(&format!(" {:>12} {:>8}", "stat. error", "resolved"));
        }
        println!("{head} {:>12}", clock.column());
        for p in points {
            let mut row = format!("{:<w$} {:>12.3e} {:>14.3e}", p.curve, p.setting, p.error);
            if stats {
                row.push_str(&format!(" {:>12} {:>8}", stat(p), resolved(p)));
            }
            println!("{row} {:>12.4}", p.seconds);
        }
    }
    let fig = cost::figure(points, title, clock.axis());
    for path in &out.figures {
        fig.save(path)?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &out.csv {
        let mut columns = vec!["curve", "setting", "error"];
        if stats {
            columns.extend(["stat_error", "resolved"]);
        }
        columns.push(clock.column());
        let mut table = Csv::new(&columns);
        for p in points {
            let mut row = vec![p.curve.clone(), p.setting.to_string(), p.error.to_string()];
            if stats {
                row.extend([
                    p.stat.map_or(String::new(), |s| s.to_string()),
                    u8::from(p.resolved()).to_string(),
                ]);
            }
            row.push(p.seconds.to_string());
            table.push_fields(&row);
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
                Clock::Wall,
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
                Clock::Wall,
                json,
                &out,
            )
        }
        Cmd::Edmd { json, .. } => {
            let plan = cost::edmd::Plan::default();
            let progress = Progress::new(plan.runs(), "edmd runs", g.quiet);
            let points = plan.sweep(&progress).map_err(|e| anyhow::anyhow!(e))?;
            progress.finish();
            report(
                &points,
                &format!(
                    "EDMD: systematic error of the mean flight time (cycles) per knob, ± 1 SE over {} seeds",
                    plan.seeds.len()
                ),
                Clock::Cpu,
                json,
                &out,
            )
        }
        Cmd::Lattice { json, .. } => report(
            &cost::lattice::work_precision(),
            "Lattice: error against wall time over dt (32 × 32)",
            Clock::Wall,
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
                Clock::Wall,
                json,
                &out,
            )
        }
    }
}
