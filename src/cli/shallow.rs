//! `shaken shallow …`: the shallow-water-like layer model.

use super::Global;
use anyhow::{Result, bail};
use clap::Subcommand;
use shaken::output::{Provenance, check_output_files};
use shaken::registry;
use shaken::scene::SceneFile;
use shaken::shallow::figures::{dispersion_figure, neutral_figure};
use shaken::shallow::run::{DispersionJob, Keys, NeutralJob, dispersion_table, neutral_csv};
use shaken::shallow::{ShallowParams, analysis, linear};
use std::f64::consts::TAU;
use std::path::PathBuf;

/// Shallow-layer subcommands.
#[derive(Debug, Subcommand)]
pub enum Cmd {
    /// Run a scene of model "shallow" (simulate, neutral or dispersion).
    Run {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Directory that relative output paths are resolved against.
        #[arg(long, default_value = ".")]
        out: PathBuf,
    },
    /// Selected wavelength (fastest Floquet mode at Γ) and onset Γc at one f*.
    Wavelength {
        /// Dimensionless frequency f* = f sqrt(h/g).
        #[arg(long, allow_negative_numbers = true)]
        f_star: f64,
        /// Layer depth h/σ (only converts λ to grain diameters).
        #[arg(long, default_value_t = 5.42, allow_negative_numbers = true)]
        depth: f64,
        /// Plate acceleration Γ at which the fastest mode is taken.
        #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
        gamma: f64,
        /// Print JSON (lambda_over_h, gamma_c, …) instead of text.
        #[arg(long)]
        json: bool,
        /// The model's closure (defaults: the module's calibration).
        #[command(flatten)]
        model: ShallowParams,
    },
    /// Neutral curve Γc(λ) at one f*.
    Neutral {
        /// Dimensionless frequency f*.
        #[arg(long, default_value_t = 0.44, allow_negative_numbers = true)]
        f_star: f64,
        /// Wavenumbers on the curve.
        #[arg(long, default_value_t = 120)]
        points: usize,
        /// Largest wavenumber k h.
        #[arg(long, default_value_t = 8.0, allow_negative_numbers = true)]
        k_max: f64,
        /// PNG (or .svg) figure.
        #[arg(long)]
        png: Option<PathBuf>,
        /// CSV: k, lambda_over_h, gamma_c, subharmonic.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// λ(f*) for f* = 0.2 … 0.8 against λ/h = 1 + 1.1 f*^−1.32.
    Dispersion {
        /// Plate acceleration Γ at which the fastest mode is taken.
        #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
        gamma: f64,
        /// Layer depth h/σ.
        #[arg(long, default_value_t = 5.42, allow_negative_numbers = true)]
        depth: f64,
        /// PNG (or .svg) figure.
        #[arg(long)]
        png: Option<PathBuf>,
        /// CSV of the table.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Print JSON rows instead of the table.
        #[arg(long)]
        json: bool,
    },
}

/// Runs a shallow subcommand.
pub fn run(cmd: Cmd, g: Global) -> Result<()> {
    match cmd {
        Cmd::Run { scene: path, out } => {
            let file = SceneFile::read(&path)?;
            if registry::entry(&file)?.name != "shallow" {
                bail!(
                    "{}: not a scene of model \"shallow\" (use `shaken run`)",
                    path.display()
                );
            }
            super::run_scene(&file, out, g.quiet)
        }
        Cmd::Wavelength {
            f_star,
            depth,
            gamma,
            json,
            model,
        } => {
            let p = ShallowParams {
                gamma,
                f_star,
                ..model
            };
            let w = analysis::selected_wavelength(&p, depth)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&w)?);
            } else {
                println!(
                    "f* = {f_star}, gamma = {gamma}: lambda/h = {:.4} ({:.2} sigma at h = {depth} sigma), growth {:.4} per cycle, pattern period {}",
                    w.lambda_over_h,
                    w.lambda_sigma,
                    w.growth_per_cycle,
                    linear::describe_pattern_period(w.pattern_period)
                );
                println!(
                    "onset: gamma_c = {:.4}, lambda_c/h = {:.4}; Umbanhowar-Swinney lambda/h = {:.4}",
                    w.gamma_c, w.lambda_c_over_h, w.law_lambda_over_h
                );
            }
            Ok(())
        }
        Cmd::Neutral {
            f_star,
            points,
            k_max,
            png,
            csv,
        } => {
            let source = format!("shaken shallow neutral --f-star {f_star}");
            let p = ShallowParams {
                f_star,
                gamma: 2.0,
                ..ShallowParams::default()
            };
            let job = NeutralJob::new(p, points, k_max, source.clone(), Keys::Plain)?;
            check_output_files([png.as_deref(), csv.as_deref()])?;
            let curve = job.curve()?;
            println!(
                "{:>10} {:>12} {:>10} {:>12}",
                "k h", "lambda/h", "gamma_c", "subharmonic"
            );
            for q in &curve {
                println!(
                    "{:>10.4} {:>12.4} {:>10.4} {:>12}",
                    q.k,
                    TAU / q.k,
                    q.gamma_c.unwrap_or(f64::NAN),
                    q.subharmonic
                );
            }
            if let Some(path) = csv {
                neutral_csv(&curve).write(
                    &path,
                    &Provenance::new("shallow neutral curve: k in 1/h", &source)
                        .with("f_star", f_star),
                )?;
                println!("wrote {}", path.display());
            }
            if let Some(path) = png {
                neutral_figure(&curve, f_star).save(&path)?;
                println!("wrote {}", path.display());
            }
            Ok(())
        }
        Cmd::Dispersion {
            gamma,
            depth,
            png,
            csv,
            json,
        } => {
            let params = ShallowParams {
                gamma,
                ..ShallowParams::default()
            };
            let job = DispersionJob::new(
                params,
                depth,
                format!("shaken shallow dispersion --gamma {gamma}"),
                Keys::Plain,
            )?;
            check_output_files([png.as_deref(), csv.as_deref()])?;
            let rows = job.rows()?;
            let (table, lines) = dispersion_table(&rows);
            if json {
                println!("{}", serde_json::to_string_pretty(&rows)?);
            } else {
                lines.iter().for_each(|l| println!("{l}"));
            }
            if let Some(path) = csv {
                table.write(
                    &path,
                    &Provenance::new(
                        "shallow dispersion relation: lambda in units of h",
                        &job.source,
                    ),
                )?;
                eprintln!("wrote {}", path.display());
            }
            if let Some(path) = png {
                dispersion_figure(&rows, gamma).save(&path)?;
                eprintln!("wrote {}", path.display());
            }
            Ok(())
        }
    }
}
