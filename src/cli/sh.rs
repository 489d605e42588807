//! `shaken swift-hohenberg …` (alias `shaken sh …`): the stochastic
//! Swift–Hohenberg model.

use super::Global;
use anyhow::{Context, Result, bail};
use clap::Subcommand;
use shaken::output::check_output_file;
use shaken::registry;
use shaken::scene::{RunContext, SceneFile};
use shaken::swift_hohenberg::figures::fit_figure;
use shaken::swift_hohenberg::fit::{FitForm, MeasuredSpectrum, fit_spectrum};
use shaken::swift_hohenberg::run::{Outputs, RunSpec, ShJob, summary_line};
use shaken::swift_hohenberg::{FormName, Numerics, ShParams};
use std::path::PathBuf;

/// Swift–Hohenberg subcommands.
#[derive(Debug, Subcommand)]
pub enum Cmd {
    /// Run a Swift–Hohenberg scene file (models/sh-*.toml).
    Run {
        /// The scene file (TOML, model = "swift-hohenberg").
        scene: PathBuf,
        /// Directory that relative output paths are resolved against.
        #[arg(long, default_value = ".")]
        out: PathBuf,
    },
    /// Time-averaged, radially averaged structure factor of a noisy run
    /// started from ψ = 0; the first fifth of the run (or --transient) is discarded.
    Spectrum {
        /// The equation (standard form).
        #[command(flatten)]
        params: ShParams,
        /// Grid points per side (N × N).
        #[arg(long, default_value_t = 128)]
        n: usize,
        /// Box side in wavelengths 2π/k0.
        #[arg(long, default_value_t = 32.0, allow_negative_numbers = true)]
        periods: f64,
        /// Total simulated time.
        #[arg(long, default_value_t = 2000.0, allow_negative_numbers = true)]
        time: f64,
        /// Time discarded before averaging [default: time/5].
        #[arg(long, allow_negative_numbers = true)]
        transient: Option<f64>,
        /// Time step, scheme, dealiasing.
        #[command(flatten)]
        numerics: Numerics,
        /// Random seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// CSV of the spectrum: k,S,S_err[,S_linear].
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Figure of S(k) (PNG or SVG by extension).
        #[arg(long)]
        png: Option<PathBuf>,
        /// Print a JSON summary (peak_k, peak_s, width, wall_seconds, steps, …).
        #[arg(long)]
        json: bool,
    },
    /// Fit the linear SH structure factor to a measured spectrum CSV (columns
    /// k,S and optionally S_err).
    Fit {
        /// The spectrum (CSV with a header; `#` lines are skipped).
        spectrum: PathBuf,
        /// standard: fit ε, k0, F of F/(−ε + (k² − k0²)²); goldman: fit k0, ξ0, F of
        /// F/(−ε + ξ0²(k² − k0²)²/(4k0²)) at the known ε given by --epsilon.
        #[arg(long, value_enum, default_value_t = FormName::Standard)]
        form: FormName,
        /// The known distance from onset (< 0) for --form goldman.
        #[arg(long, allow_hyphen_values = true)]
        epsilon: Option<f64>,
        /// Figure of data against fit (PNG or SVG).
        #[arg(long, default_value = "sh-fit.png")]
        png: PathBuf,
        /// Print the fit as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// Runs a `swift-hohenberg` subcommand.
pub fn run(cmd: Cmd, g: Global) -> Result<()> {
    match cmd {
        Cmd::Run { scene, out } => {
            let file = SceneFile::read(&scene)?;
            let entry = registry::entry(&file)?;
            if entry.name != "swift-hohenberg" {
                bail!(
                    "{}: model = \"{}\"; `shaken sh run` runs model = \"swift-hohenberg\" scenes (use `shaken run` for others)",
                    scene.display(),
                    entry.name
                );
            }
            super::run_scene(&file, out, g.quiet)
        }
        Cmd::Spectrum {
            params,
            n,
            periods,
            time,
            transient,
            numerics,
            seed,
            csv,
            png,
            json,
        } => {
            let spec = RunSpec {
                params,
                n,
                periods,
                numerics,
                time,
                transient: transient.unwrap_or(time / 5.0),
                seed,
                initial_amplitude: 0.0,
                snapshots: 0,
            };
            let job = ShJob::new(
                spec,
                std::env::args().collect::<Vec<_>>().join(" "),
                Outputs {
                    csv,
                    png,
                    ..Outputs::default()
                },
            )?;
            let ctx = RunContext {
                out_dir: PathBuf::from("."),
                quiet: g.quiet,
            };
            ctx.check_outputs(&job)?;
            let out = job.compute(g.quiet).map_err(|e| anyhow::anyhow!(e))?;
            let files = job.write(&out, &ctx).map_err(|e| anyhow::anyhow!(e))?;
            if json {
                println!("{}", serde_json::to_string_pretty(&out.summary)?);
            } else {
                println!("{}", summary_line(&out));
                for f in files {
                    eprintln!("wrote {}", f.display());
                }
            }
            Ok(())
        }
        Cmd::Fit {
            spectrum,
            form,
            epsilon,
            png,
            json,
        } => {
            check_output_file(&png)?;
            let data = MeasuredSpectrum::read(&spectrum)
                .with_context(|| format!("reading {}", spectrum.display()))?;
            let form = match (form, epsilon) {
                (FormName::Goldman, Some(epsilon)) => FitForm::Goldman { epsilon },
                (FormName::Goldman, None) => {
                    bail!("--form goldman needs --epsilon E (the known distance from onset, < 0)")
                }
                (_, Some(_)) => {
                    bail!("--epsilon is the fixed ε of --form goldman; the standard form fits ε")
                }
                _ => FitForm::Standard,
            };
            let fit = fit_spectrum(&data, form)
                .with_context(|| format!("fitting {}", spectrum.display()))?;
            let fig = fit_figure(&spectrum.display().to_string(), &data, &fit);
            fig.save(&png)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&fit)?);
            } else {
                let e = |name: &str, v: shaken::swift_hohenberg::fit::Estimate| {
                    if v.error == 0.0 {
                        println!("{name:<8} = {} (fixed)", v.value);
                    } else {
                        println!("{name:<8} = {:.6e} ± {:.2e}", v.value, v.error);
                    }
                };
                println!(
                    "{} form, {} points, weights: {}",
                    fit.form, fit.points, fit.weights
                );
                e("epsilon", fit.epsilon);
                e("k0", fit.k0);
                e("F", fit.noise);
                if let Some(x) = fit.xi0 {
                    e("xi0", x);
                }
                println!("chi2/dof = {:.4} ({} dof)", fit.reduced_chi2, fit.dof);
                eprintln!("wrote {}", png.display());
            }
            Ok(())
        }
    }
}
