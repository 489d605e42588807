//! `shaken swift-hohenberg …` (alias `shaken sh …`): the stochastic
//! Swift–Hohenberg model.

use super::Global;
use anyhow::{Context, Result, bail};
use clap::Subcommand;
use shaken::scene::RunContext;
use shaken::swift_hohenberg::figures::fit_figure;
use shaken::swift_hohenberg::fit::{Estimate, FitForm, FitReport, MeasuredSpectrum, fit_report};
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
        #[command(flatten)]
        set: super::SetArgs,
        /// Print the run's summary numbers as JSON, as `shaken run --json`.
        #[arg(long)]
        json: bool,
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
        /// CSV of the spectrum: k,S,S_err[,S_linear],mode_density.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Figure of S(k) (PNG).
        #[arg(long)]
        png: Option<PathBuf>,
        #[command(flatten)]
        svg: super::SvgArg,
        /// Print a JSON summary (peak_k, peak_s, width, wall_seconds, steps, …).
        #[arg(long)]
        json: bool,
    },
    /// Fit the linear SH structure factor to a measured spectrum CSV (columns
    /// k,S and optionally S_err, mode_density); with --g3, the bare ε as well.
    ///
    /// The fitted form is exact for the linear equation. With the cubic term
    /// -g3 ψ³ the fluctuations renormalise ε: to one loop (Hartree, ψ³ → 3<ψ²>ψ)
    /// the spectrum is the linear one at
    ///
    ///     ε_R = ε − 3 g3 <ψ²>,   <ψ²> = ∫ d²k/(2π)² S(k),
    ///
    /// so the fitted ε is ε_R, further from onset than the ε in the equation.
    /// <ψ²> is summed over the file's shells: with a mode_density column (the
    /// modes of each shell per unit area, as `sh spectrum` writes it) exactly,
    /// else with each shell's annulus in k. Its error comes from S_err (or the
    /// fit's scatter). Without --g3 only ε_R is reported. With --g3 G, the cubic
    /// coefficient the data are assumed to have, the output adds the shift
    /// 3 G <ψ²> and the bare ε = ε_R + 3 G <ψ²> (--json: epsilon_renormalised,
    /// mean_square, g3, hartree_shift, epsilon_bare); in Goldman's form the
    /// given --epsilon is then the bare ε and the fit holds ε_R fixed.
    ///
    /// Example (the README's run):
    ///
    ///     shaken sh spectrum --epsilon -0.1 --noise 0.001 --n 64 --periods 16 \
    ///         --time 2000 --dt 1 --seed 2 --csv s.csv
    ///     shaken sh fit s.csv --g3 1
    ///
    /// gives ε_R = −0.1021 ± 0.0005, 3 g3 <ψ²> = 0.00205 and the bare
    /// ε = −0.1000 ± 0.0005. The same `sh spectrum` run with --g3 0 (no
    /// cubic term) fits −0.1007 ± 0.0005.
    ///
    /// The relation is that of the continuous-time equation, for spectra from
    /// anywhere. This crate's own runs at dt = 1 hold only about 0.7 of the
    /// shift (the cubic term is stepped on states that lack the step's noise),
    /// so a bare ε from them comes out high by about 0.3 of the shift; at
    /// dt = 0.1 they hold 0.94 of it.
    #[command(verbatim_doc_comment)]
    Fit {
        /// The spectrum (CSV with a header; `#` lines are skipped).
        spectrum: PathBuf,
        /// standard: fit ε, k0, F of F/(−ε + (k² − k0²)²); goldman: fit k0, ξ0, F of
        /// F/(−ε + ξ0²(k² − k0²)²/(4k0²)) at the known ε given by --epsilon.
        #[arg(long, value_enum, default_value_t = FormName::Standard)]
        form: FormName,
        /// The known distance from onset (< 0) for --form goldman (the bare
        /// one when --g3 is given).
        #[arg(long, allow_hyphen_values = true)]
        epsilon: Option<f64>,
        /// The cubic coefficient g3 (>= 0) the data are assumed to have: report the
        /// bare ε = ε_R + 3 g3 <ψ²> beside the fitted, renormalised ε_R.
        #[arg(long, allow_negative_numbers = true)]
        g3: Option<f64>,
        /// Figure of data against fit (PNG).
        #[arg(long, default_value = "sh-fit.png")]
        png: PathBuf,
        #[command(flatten)]
        svg: super::SvgArg,
        /// Print the fit as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// Runs a `swift-hohenberg` subcommand.
pub fn run(cmd: Cmd, g: Global) -> Result<()> {
    match cmd {
        Cmd::Run {
            scene,
            out,
            set,
            json,
        } => super::run_model_scene("swift-hohenberg", "sh", &scene, &set, out, json, g),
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
            svg,
            json,
        } => {
            super::figure_kinds("--png", png.as_deref(), "--svg", svg.svg.as_deref())?;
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
                    svg: svg.svg,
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
            }
            for f in files {
                eprintln!("wrote {}", f.display());
            }
            Ok(())
        }
        Cmd::Fit {
            spectrum,
            form,
            epsilon,
            g3,
            png,
            svg,
            json,
        } => {
            let figures = svg.checked(Some(png), &[])?;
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
            let report = fit_report(&data, form, g3)
                .with_context(|| format!("fitting {}", spectrum.display()))?;
            let fit = &report.fit;
            let fig = fit_figure(&spectrum.display().to_string(), &data, fit);
            for path in &figures {
                fig.save(path)?;
            }
            if json {
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                print_report(&report);
                for path in &figures {
                    eprintln!("wrote {}", path.display());
                }
            }
            Ok(())
        }
    }
}

/// The text output of `sh fit`.
fn print_report(report: &FitReport) {
    let fit = &report.fit;
    let fixed = fit.xi0.is_some();
    let e = |name: &str, v: Estimate, fixed: bool, note: &str| {
        if fixed {
            println!("{name:<8} = {} (fixed){note}", v.value);
        } else {
            println!("{name:<8} = {:.6e} ± {:.2e}{note}", v.value, v.error);
        }
    };
    println!(
        "{} form, {} points, weights: {}",
        fit.form, fit.points, fit.weights
    );
    let renormalised = match report.g3 {
        Some(_) => " (renormalised, eps_R)",
        None => " (renormalised by the fluctuations; --g3 G gives the bare epsilon)",
    };
    e("epsilon", fit.epsilon, fixed, renormalised);
    e("k0", fit.k0, false, "");
    e("F", fit.noise, false, "");
    if let Some(x) = fit.xi0 {
        e("xi0", x, false, "");
    }
    println!("chi2/dof = {:.4} ({} dof)", fit.reduced_chi2, fit.dof);
    let note = " (the spectrum summed over its shells)";
    e("<psi^2>", report.mean_square, false, note);
    if let (Some(g3), Some(shift), Some(bare)) =
        (report.g3, report.hartree_shift, report.epsilon_bare)
    {
        let note = format!(" (3 g3 <psi^2>, g3 = {g3}; one loop)");
        e("shift", shift, false, &note);
        e("eps_bare", bare, fixed, " (eps_R + shift)");
    }
}
