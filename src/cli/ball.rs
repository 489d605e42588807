//! `shaken ball …`: bifurcation diagrams, orbits and transitions of the ball.

use super::{Global, print_report_as};
use anyhow::Result;
use clap::Subcommand;
use shaken::ball::basins::BasinOptions;
use shaken::ball::continuation::{
    ContinuationOptions, continue_in_restitution, report_lines, table,
};
use shaken::ball::map::MapOptions;
use shaken::ball::run::{BifurcationJob, Files, MapJob, OrbitJob, Setup, TransitionsJob};
use shaken::ball::sweep::SweepOptions;
use shaken::ball::transitions::TransitionOptions;
use shaken::ball::{BallParams, Tolerances};
use shaken::output::{Provenance, check_output_files};
use shaken::scene::{Job, RunContext};
use std::path::PathBuf;

/// Ball subcommands.
#[derive(Debug, Subcommand)]
pub enum Cmd {
    /// Flight time against Γ: sweep Γ, drop a transient, record flights (CSV + PNG/SVG
    /// with the located transitions marked).
    Bifurcation {
        /// Lowest Γ (values ≤ 1 have no flights).
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        gamma_min: f64,
        /// Highest Γ.
        #[arg(long, default_value_t = 11.0, allow_negative_numbers = true)]
        gamma_max: f64,
        /// Number of Γ values.
        #[arg(long, default_value_t = 2000)]
        steps: usize,
        /// Flights discarded at each Γ.
        #[arg(long, default_value_t = 500)]
        transient: usize,
        /// Flights recorded at each Γ.
        #[arg(long, default_value_t = 64)]
        impacts: usize,
        /// Coefficient of restitution, 0 ≤ e < 1 (0: completely inelastic).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        restitution: f64,
        /// Landing-angle tolerance of the root finder, radians.
        #[arg(long, default_value_t = Tolerances::default().root, allow_negative_numbers = true)]
        root_tol: f64,
        /// CSV output: gamma,sample,flight_periods,takeoff_phase,landing_phase,impact_velocity.
        #[arg(long, default_value = "ball-bifurcation.csv")]
        csv: PathBuf,
        /// PNG figure.
        #[arg(long, default_value = "ball-bifurcation.png")]
        png: PathBuf,
        /// SVG figure (optional).
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Scan initial conditions at each Γ (rest plus launch phases × speeds) and
        /// colour coexisting attractors apart; adds columns attractor,basin_fraction.
        #[arg(long)]
        basins: bool,
        /// Print the run's summary numbers as one JSON object (samples, transitions) instead of
        /// the report lines.
        #[arg(long)]
        json: bool,
    },
    /// Locate every transition of the attractors in a Γ range, to |ΔΓ| ≤ 1e-9: from rest
    /// for e = 0, from a scan of initial conditions for 0 < e < 1.
    Transitions {
        /// Lowest Γ.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        gamma_min: f64,
        /// Highest Γ.
        #[arg(long, default_value_t = 11.0, allow_negative_numbers = true)]
        gamma_max: f64,
        /// Coefficient of restitution, 0 ≤ e < 1 (0: completely inelastic).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        restitution: f64,
        /// Coarse grid points (windows narrower than its spacing are not seen);
        /// default 2000 for e = 0, 500 for e > 0 (each point then scans several starts).
        #[arg(long)]
        grid: Option<usize>,
        /// Also report the Γ ranges where two or more attractors coexist, with their
        /// basin fractions (a scan of initial conditions at every grid point).
        #[arg(long)]
        basins: bool,
        /// Launch phases of the scan of initial conditions.
        #[arg(long, default_value_t = BasinOptions::default().phases)]
        phases: usize,
        /// Launch speeds jπ/Γ (j = 0 … speeds − 1) of the scan.
        #[arg(long, default_value_t = BasinOptions::default().speeds)]
        speeds: usize,
        /// Print a JSON array of {kind, gamma, below, above, ...}, sorted by gamma
        /// (with --basins an object {transitions, coexistence}).
        #[arg(long)]
        json: bool,
    },
    /// Ball and plate trajectories at one Γ, and the attractor's period and stability.
    Orbit {
        /// Plate acceleration Γ > 1.
        #[arg(long, allow_negative_numbers = true)]
        gamma: f64,
        /// Drive cycles drawn.
        #[arg(long, default_value_t = 6)]
        cycles: usize,
        /// Coefficient of restitution, 0 ≤ e < 1.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        restitution: f64,
        /// CSV of time, ball and plate heights.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// PNG figure.
        #[arg(long, default_value = "ball-orbit.png")]
        png: PathBuf,
        /// SVG figure (optional).
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Also list every attractor reached from rest and from launches at 4 phases
        /// × 3 speeds, with its basin fraction and multipliers.
        #[arg(long)]
        basins: bool,
        /// Print the run's summary numbers as one JSON object (periodic, period_cycles, flights, rests,
        /// multiplier_modulus) instead of
        /// the report lines.
        #[arg(long)]
        json: bool,
    },
    /// Follow every periodic attractor found at one (Γ, e) in the restitution e at
    /// fixed Γ, and locate where each ends (period doubling, saddle-node, grazing,
    /// start or end of chattering) to |Δe| ≤ 1e-9.
    ///
    /// Example: `shaken ball continue --gamma 1.4 --e-from 0.5 --e-to 0.9` takes
    /// the period-1 bouncing orbit to its period doubling in e; `--e-to 0.3` to its
    /// birth at e = (π − Γ)/(π + Γ).
    Continue {
        /// Plate acceleration Γ > 1, held fixed.
        #[arg(long, allow_negative_numbers = true)]
        gamma: f64,
        /// Restitution where the attractors are found (0 < e < 1).
        #[arg(long, allow_negative_numbers = true)]
        e_from: f64,
        /// Restitution they are continued towards (0 < e < 1; below or above e-from).
        #[arg(long, allow_negative_numbers = true)]
        e_to: f64,
        /// Continuation steps between e-from and e-to (each a row of the CSV).
        #[arg(long, default_value_t = ContinuationOptions::default().steps)]
        steps: usize,
        /// Launch phases of the scan of initial conditions at e-from.
        #[arg(long, default_value_t = BasinOptions::default().phases)]
        phases: usize,
        /// Launch speeds jπ/Γ (j = 0 … speeds − 1) of the scan.
        #[arg(long, default_value_t = BasinOptions::default().speeds)]
        speeds: usize,
        /// CSV of every step of every branch:
        /// orbit,restitution,flights,first_flight_periods,lambda1_re,lambda1_im,lambda2_re,lambda2_im.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Print the branches as JSON (name, basin, samples, end) instead of the report.
        #[arg(long)]
        json: bool,
    },
    /// Map of the attractor reached from rest over (Γ, e): the regions of each orbit
    /// type as a figure and a CSV (gamma,restitution,attractor,flights,period_cycles,rests).
    Map {
        /// Lowest Γ (> 1).
        #[arg(long, default_value_t = MapOptions::default().gamma_min, allow_negative_numbers = true)]
        gamma_min: f64,
        /// Highest Γ.
        #[arg(long, default_value_t = MapOptions::default().gamma_max, allow_negative_numbers = true)]
        gamma_max: f64,
        /// Number of Γ values.
        #[arg(long, default_value_t = MapOptions::default().gamma_steps)]
        gamma_steps: usize,
        /// Lowest restitution.
        #[arg(long, default_value_t = MapOptions::default().e_min, allow_negative_numbers = true)]
        e_min: f64,
        /// Highest restitution (< 1).
        #[arg(long, default_value_t = MapOptions::default().e_max, allow_negative_numbers = true)]
        e_max: f64,
        /// Number of restitution values.
        #[arg(long, default_value_t = MapOptions::default().e_steps)]
        e_steps: usize,
        /// CSV output.
        #[arg(long, default_value = "ball-map.csv")]
        csv: PathBuf,
        /// PNG figure.
        #[arg(long, default_value = "ball-map.png")]
        png: PathBuf,
        /// SVG figure (optional).
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Print the run's summary numbers as one JSON object (grid_points) instead of
        /// the report lines.
        #[arg(long)]
        json: bool,
    },
}

/// Runs a ball subcommand.
pub fn run(cmd: Cmd, g: Global) -> Result<()> {
    let ctx = RunContext {
        out_dir: PathBuf::from("."),
        quiet: g.quiet,
    };
    let source = std::env::args().collect::<Vec<_>>().join(" ");
    match cmd {
        Cmd::Bifurcation {
            gamma_min,
            gamma_max,
            steps,
            transient,
            impacts,
            restitution,
            root_tol,
            csv,
            png,
            svg,
            basins,
            json,
        } => {
            super::figure_kinds("--png", Some(&png), "--svg", svg.as_deref())?;
            let sweep = SweepOptions {
                gamma_min,
                gamma_max,
                steps,
                transient,
                impacts,
                restitution,
                basins: basins.then(BasinOptions::default),
            };
            let tol = Tolerances {
                root: root_tol,
                ..Tolerances::default()
            };
            let files = Files {
                csv: Some(csv),
                png: Some(png),
                svg,
                json: None,
            };
            let job = BifurcationJob::new(sweep, Setup { tol, source, files })?;
            ctx.check_outputs(&job)?;
            print_report_as(&job.run(&ctx).map_err(|e| anyhow::anyhow!(e))?, json)?;
        }
        Cmd::Transitions {
            gamma_min,
            gamma_max,
            restitution,
            grid,
            basins,
            phases,
            speeds,
            json,
        } => {
            let opts = TransitionOptions {
                gamma_min,
                gamma_max,
                grid: grid.unwrap_or(TransitionOptions::default_grid(restitution)),
                restitution,
                basins: BasinOptions { phases, speeds },
                ..TransitionOptions::default()
            };
            let setup = Setup {
                source,
                ..Setup::default()
            };
            let job = TransitionsJob::new(opts, basins, setup)?;
            let found = job.locate(g.quiet)?;
            if json {
                println!("{}", found.to_json()?);
            } else {
                found.lines().iter().for_each(|l| println!("{l}"));
            }
        }
        Cmd::Map {
            gamma_min,
            gamma_max,
            gamma_steps,
            e_min,
            e_max,
            e_steps,
            csv,
            png,
            svg,
            json,
        } => {
            super::figure_kinds("--png", Some(&png), "--svg", svg.as_deref())?;
            let opts = MapOptions {
                gamma_min,
                gamma_max,
                gamma_steps,
                e_min,
                e_max,
                e_steps,
            };
            let files = Files {
                csv: Some(csv),
                png: Some(png),
                svg,
                json: None,
            };
            let setup = Setup {
                source,
                files,
                ..Setup::default()
            };
            let job = MapJob::new(opts, setup)?;
            ctx.check_outputs(&job)?;
            print_report_as(&job.run(&ctx).map_err(|e| anyhow::anyhow!(e))?, json)?;
        }
        Cmd::Continue {
            gamma,
            e_from,
            e_to,
            steps,
            phases,
            speeds,
            csv,
            json,
        } => {
            let opts = ContinuationOptions {
                gamma,
                e_from,
                e_to,
                steps,
                basins: BasinOptions { phases, speeds },
                ..ContinuationOptions::default()
            };
            opts.validate()?;
            check_output_files([csv.as_deref()])?;
            let branches = continue_in_restitution(&opts, Tolerances::default())?;
            if json {
                println!("{}", serde_json::to_string_pretty(&branches)?);
            } else {
                report_lines(&opts, &branches)
                    .iter()
                    .for_each(|l| println!("{l}"));
            }
            if let Some(path) = csv {
                let what = format!("ball orbits at gamma = {gamma} continued in e");
                table(&branches).write(&path, &Provenance::new(what, &source))?;
                eprintln!("wrote {}", path.display());
            }
        }
        Cmd::Orbit {
            gamma,
            cycles,
            restitution,
            csv,
            png,
            svg,
            basins,
            json,
        } => {
            super::figure_kinds("--png", Some(&png), "--svg", svg.as_deref())?;
            let params = BallParams { gamma, restitution };
            let files = Files {
                csv,
                png: Some(png),
                svg,
                json: None,
            };
            let setup = Setup {
                source,
                files,
                ..Setup::default()
            };
            let job = OrbitJob::new(params, cycles, basins.then(BasinOptions::default), setup)?;
            ctx.check_outputs(&job)?;
            print_report_as(&job.run(&ctx).map_err(|e| anyhow::anyhow!(e))?, json)?;
        }
    }
    Ok(())
}
