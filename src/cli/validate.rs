//! `shaken validate …`: reduced models against the bundled EDMD reference runs.

use super::Global;
use anyhow::Result;
use clap::Subcommand;
use shaken::validate::{ball, shallow};
use std::path::PathBuf;

/// Validation subcommands.
#[derive(Debug, Subcommand)]
pub enum Cmd {
    /// The layer's take-off phase and flight time against the inelastic ball.
    Ball {
        /// Print the rows as JSON.
        #[arg(long)]
        json: bool,
        /// Reference directory (default: the reference compiled into the binary,
        /// a copy of models/reference/edmd-ball; with --regenerate, that directory).
        #[arg(long)]
        reference: Option<PathBuf>,
        /// Re-run the EDMD reference (minutes) before comparing.
        #[arg(long)]
        regenerate: bool,
    },
    /// The pattern of a full-size EDMD layer (Bizon et al. case b: wavelength and
    /// period) against the shallow-layer model and the dispersion law.
    Shallow {
        /// Print the comparison as JSON.
        #[arg(long)]
        json: bool,
        /// Reference directory holding scene.toml and height_spectrum.csv, as
        /// `shaken edmd run` then `shaken edmd pattern` leave them (default: the
        /// reference compiled into the binary, a copy of models/reference/edmd-bizon-b).
        #[arg(long)]
        reference: Option<PathBuf>,
    },
}

/// Runs a validation subcommand.
pub fn run(cmd: Cmd, g: Global) -> Result<()> {
    match cmd {
        Cmd::Shallow { json, reference } => {
            let c = shallow::compare(reference.as_deref()).map_err(|e| anyhow::anyhow!(e))?;
            if json {
                println!("{}", serde_json::to_string_pretty(&c)?);
                return Ok(());
            }
            let period = |p: Option<u64>| p.map_or("none".to_string(), |p| format!("{p} cycles"));
            println!(
                "Γ = {}, f* = {}, h = {:.2} σ; EDMD: {} height fields",
                c.gamma, c.f_star, c.depth, c.samples
            );
            println!(
                "{:<16} {:>7} {:>15} {:>11}",
                "", "λ/h", "box resolution", "period"
            );
            println!(
                "{:<16} {:>7.3} {:>7.3}..{:<7.3} {:>11}",
                "EDMD layer",
                c.edmd_lambda_over_h,
                c.edmd_lambda_over_h_range[0],
                c.edmd_lambda_over_h_range[1],
                period(c.edmd_pattern_period)
            );
            println!(
                "{:<16} {:>7.3} {:>15} {:>11}",
                "shallow model",
                c.shallow_lambda_over_h,
                "",
                period(c.shallow_pattern_period)
            );
            println!("{:<16} {:>7.3}", "dispersion law", c.law_lambda_over_h);
            println!(
                "EDMD spectral peak / mean {:.1}; same-phase correlation one cycle apart {:+.2}, \
                 two apart {:+.2}; shallow-model onset Γc = {:.2}",
                c.edmd_contrast, c.edmd_corr[0], c.edmd_corr[1], c.shallow_gamma_c
            );
            Ok(())
        }
        Cmd::Ball {
            json,
            reference,
            regenerate,
        } => {
            let reference = match (reference, regenerate) {
                (None, true) => Some(PathBuf::from("models/reference/edmd-ball")),
                (r, _) => r,
            };
            if regenerate && let Some(dir) = &reference {
                for f in ball::regenerate(dir, g.quiet).map_err(|e| anyhow::anyhow!(e))? {
                    eprintln!("wrote {}", f.display());
                }
            }
            let rows = ball::compare(reference.as_deref()).map_err(|e| anyhow::anyhow!(e))?;
            if json {
                println!("{}", serde_json::to_string_pretty(&rows)?);
                return Ok(());
            }
            println!(
                "{:>5} {:>6} {:>4} {:>7} {:>15} {:>6} {:>15} {:>6} {:>8} {:>11}",
                "Γ",
                "period",
                "rank",
                "flights",
                "take-off layer",
                "ball",
                "flight layer",
                "ball",
                "Δflight",
                "flights/cyc"
            );
            for r in &rows {
                println!(
                    "{:>5.2} {:>6} {:>4} {:>7} {:>7.3} ± {:<5.3} {:>6.3} {:>7.3} ± {:<5.3} {:>6.3} {:>+8.3} {:>6.2}/{:.2}",
                    r.gamma,
                    if r.ball_period_cycles > 0 {
                        r.ball_period_cycles.to_string()
                    } else {
                        "aper.".to_string()
                    },
                    format!("{}/{}", r.rank, r.ranks),
                    r.flights,
                    r.layer_takeoff,
                    r.layer_takeoff_sd,
                    r.ball_takeoff,
                    r.layer_flight,
                    r.layer_flight_sd,
                    r.ball_flight,
                    r.layer_flight - r.ball_flight,
                    r.layer_flights_per_cycle,
                    r.ball_flights_per_cycle,
                );
            }
            println!(
                "phases and flight times in cycles; period: the ball's, in cycles; layer: mean ± sd\n\
                 rank k/p: the ball's k-th shortest of its p flights per period against the k-th \
                 of p equal groups\nof the layer's flights (take-off at cycle {}.. of each run) \
                 sorted by flight time; flights/cyc: layer/ball",
                ball::TRANSIENT
            );
            Ok(())
        }
    }
}
