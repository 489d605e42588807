//! `shaken ball …`: bifurcation diagrams, orbits and transitions of the ball.

use super::{Global, print_report};
use anyhow::{Result, bail};
use clap::Subcommand;
use shaken::ball::scene::{
    BifurcationJob, OrbitJob, TransitionsJob, check_orbit_cycles, check_root_tol, transitions_table,
};
use shaken::ball::sweep::SweepOptions;
use shaken::ball::transitions::TransitionOptions;
use shaken::ball::{BallParams, Tolerances};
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
    },
    /// Locate every transition of the attractor in a Γ range (e = 0), to |ΔΓ| ≤ 1e-9.
    Transitions {
        /// Lowest Γ.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        gamma_min: f64,
        /// Highest Γ.
        #[arg(long, default_value_t = 11.0, allow_negative_numbers = true)]
        gamma_max: f64,
        /// Coefficient of restitution; only 0 is supported for transitions.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        restitution: f64,
        /// Coarse grid points (windows narrower than its spacing are not seen).
        #[arg(long, default_value_t = 2000)]
        grid: usize,
        /// Print a JSON array of {kind, gamma, below, above, ...}, sorted by gamma.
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
        } => {
            let sweep = SweepOptions {
                gamma_min,
                gamma_max,
                steps,
                transient,
                impacts,
                restitution,
            };
            sweep.validate()?;
            check_root_tol(root_tol)?;
            let tol = Tolerances {
                root: root_tol,
                ..Tolerances::default()
            };
            let job = BifurcationJob {
                sweep,
                tol,
                source,
                csv: Some(csv),
                png: Some(png),
                svg,
            };
            ctx.check_outputs(&job)?;
            print_report(&job.run(&ctx).map_err(|e| anyhow::anyhow!(e))?);
        }
        Cmd::Transitions {
            gamma_min,
            gamma_max,
            restitution,
            grid,
            json,
        } => {
            BallParams {
                gamma: 2.0,
                restitution,
            }
            .validate()?;
            if restitution != 0.0 {
                bail!(
                    "transitions are located for the completely inelastic ball only (restitution = 0); got {restitution}"
                );
            }
            let opts = TransitionOptions {
                gamma_min,
                gamma_max,
                grid,
                ..TransitionOptions::default()
            };
            opts.validate()?;
            let job = TransitionsJob {
                opts,
                tol: Tolerances::default(),
                source,
                json: None,
                csv: None,
            };
            let found = job.locate(g.quiet)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&found)?);
            } else {
                transitions_table(&found)
                    .iter()
                    .for_each(|l| println!("{l}"));
            }
        }
        Cmd::Orbit {
            gamma,
            cycles,
            restitution,
            csv,
            png,
        } => {
            let params = BallParams { gamma, restitution };
            params.validate_flying()?;
            check_orbit_cycles(cycles)?;
            let job = OrbitJob {
                params,
                cycles,
                tol: Tolerances::default(),
                source,
                csv,
                png: Some(png),
                svg: None,
            };
            ctx.check_outputs(&job)?;
            print_report(&job.run(&ctx).map_err(|e| anyhow::anyhow!(e))?);
        }
    }
    Ok(())
}
