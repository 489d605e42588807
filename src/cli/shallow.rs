//! `shaken shallow …`: the shallow-water-like layer model.

use super::Global;
use anyhow::Result;
use clap::Subcommand;
use shaken::output::Provenance;
use shaken::scene::RunContext;
use shaken::shallow::figures::dispersion_figure;
use shaken::shallow::run::{
    DispersionJob, Keys, NeutralJob, PATTERN_RMS, dispersion_table, gamma_sweep, sweep_onsets,
};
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
        #[command(flatten)]
        set: super::SetArgs,
        /// Print the run's summary numbers as JSON, as `shaken run --json`.
        #[arg(long)]
        json: bool,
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
        /// PNG figure.
        #[arg(long)]
        png: Option<PathBuf>,
        #[command(flatten)]
        svg: super::SvgArg,
        /// CSV: k, lambda_over_h, gamma_c, subharmonic.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Grain friction μ (0.5: Bizon's Figure 1; 0: smooth grains).
        #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
        mu: f64,
        /// Print JSON instead of the table: the minimum on the grid (gamma_c,
        /// lambda_c_over_h) and the curve (k, lambda_over_h, gamma_c, subharmonic).
        #[arg(long)]
        json: bool,
    },
    /// λ(f*) for f* = 0.2 … 0.8 against λ/h = 1 + 1.1 f*^−1.32.
    Dispersion {
        /// Plate acceleration Γ at which the fastest mode is taken.
        #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
        gamma: f64,
        /// Layer depth h/σ.
        #[arg(long, default_value_t = 5.42, allow_negative_numbers = true)]
        depth: f64,
        /// PNG figure.
        #[arg(long)]
        png: Option<PathBuf>,
        #[command(flatten)]
        svg: super::SvgArg,
        /// CSV of the table.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Print JSON rows instead of the table.
        #[arg(long)]
        json: bool,
        /// Grain friction μ (0.5: Bizon's Figure 1; 0: smooth grains).
        #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
        mu: f64,
    },
    /// Hysteresis of the direct simulation at onset: Γ raised in steps and
    /// lowered back on a 1D layer, each Γ continuing from the last state.
    Hysteresis {
        /// Dimensionless frequency f*.
        #[arg(long, default_value_t = 0.4, allow_negative_numbers = true)]
        f_star: f64,
        /// Grain friction μ (0.5: Bizon's Figure 1; 0: smooth grains).
        #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
        mu: f64,
        /// Half-width of the sweep around the linear onset Γc.
        #[arg(long, default_value_t = 0.3, allow_negative_numbers = true)]
        span: f64,
        /// Step in Γ.
        #[arg(long, default_value_t = 0.02, allow_negative_numbers = true)]
        step: f64,
        /// Orbit periods at each Γ.
        #[arg(long, default_value_t = 300)]
        periods: u64,
        /// Box length in critical wavelengths (the box holds λc exactly).
        #[arg(long, default_value_t = 4)]
        wavelengths: usize,
        /// Cells per critical wavelength.
        #[arg(long, default_value_t = 32)]
        cells: usize,
        /// Seed of the noise re-seeded at each Γ.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Print JSON instead of the table.
        #[arg(long)]
        json: bool,
    },
}

/// Runs a shallow subcommand.
pub fn run(cmd: Cmd, g: Global) -> Result<()> {
    match cmd {
        Cmd::Run {
            scene: path,
            out,
            set,
            json,
        } => super::run_model_scene("shallow", "shallow", &path, &set, out, json, g),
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
            svg,
            csv,
            mu,
            json,
        } => {
            super::figure_kinds("--png", png.as_deref(), "--svg", svg.svg.as_deref())?;
            let source = format!("shaken shallow neutral --f-star {f_star} --mu {mu}");
            let p = ShallowParams {
                f_star,
                gamma: 2.0,
                mu,
                ..ShallowParams::default()
            };
            let job = NeutralJob {
                csv,
                png,
                svg: svg.svg,
                ..NeutralJob::new(p, points, k_max, source, Keys::Plain)?
            };
            let ctx = RunContext {
                out_dir: PathBuf::from("."),
                quiet: g.quiet,
            };
            ctx.check_outputs(&job)?;
            let curve = job.curve()?;
            let report = job.report(&curve, &ctx).map_err(|e| anyhow::anyhow!(e))?;
            if json {
                #[derive(serde::Serialize)]
                struct Out {
                    #[serde(flatten)]
                    numbers: shaken::scene::Numbers,
                    curve: Vec<serde_json::Value>,
                }
                let curve = curve
                    .iter()
                    .map(|q| {
                        serde_json::json!({
                            "k": q.k,
                            "lambda_over_h": TAU / q.k,
                            "gamma_c": q.gamma_c,
                            "subharmonic": q.subharmonic,
                        })
                    })
                    .collect();
                let numbers = super::numbers_json(&report);
                println!("{}", serde_json::to_string(&Out { numbers, curve })?);
                super::print_wrote(&report);
            } else {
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
                super::print_report(&report);
            }
            Ok(())
        }
        Cmd::Dispersion {
            gamma,
            depth,
            png,
            svg,
            csv,
            json,
            mu,
        } => {
            let params = ShallowParams {
                gamma,
                mu,
                ..ShallowParams::default()
            };
            let job = DispersionJob::new(
                params,
                depth,
                format!("shaken shallow dispersion --gamma {gamma} --mu {mu}"),
                Keys::Plain,
            )?;
            let figures = svg.checked(png, &[csv.as_deref()])?;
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
            for path in &figures {
                dispersion_figure(&rows, gamma, mu).save(path)?;
                eprintln!("wrote {}", path.display());
            }
            Ok(())
        }
        Cmd::Hysteresis {
            f_star,
            mu,
            span,
            step,
            periods,
            wavelengths,
            cells,
            seed,
            json,
        } => {
            let p = ShallowParams {
                f_star,
                mu,
                ..ShallowParams::default()
            };
            p.validate()?;
            shaken::error::require("span", span, "0 < span <= 2", span > 0.0 && span <= 2.0)?;
            shaken::error::require("step", step, "0 < step <= span", step > 0.0 && step <= span)?;
            shaken::error::require_count("periods", periods, 2, 100_000, "")?;
            shaken::error::require_count("wavelengths", wavelengths as u64, 1, 64, "")?;
            shaken::error::require_count("cells", cells as u64, 8, 512, " per wavelength")?;
            let on = linear::onset(&p, analysis::K_MAX, analysis::D_GAMMA)?.ok_or_else(|| {
                anyhow::anyhow!("no linear onset below gamma = {}", linear::GAMMA_MAX)
            })?;
            let n = (2.0 * span / step).round() as usize;
            let gammas: Vec<f64> = (0..=n)
                .map(|i| on.gamma_c - span + step * i as f64)
                .filter(|&g| g > 1.0 && g < linear::GAMMA_MAX)
                .collect();
            let lx = wavelengths as f64 * TAU / on.k_c;
            let pts = gamma_sweep(&p, &gammas, lx, wavelengths * cells, periods, seed)?;
            let (up, down) = sweep_onsets(&pts);
            if json {
                let v = serde_json::json!({
                    "f_star": f_star, "mu": mu, "linear_gamma_c": on.gamma_c,
                    "box_over_h": lx, "pattern_rms": PATTERN_RMS,
                    "gamma_up": up, "gamma_down": down,
                    "coexistence": up.zip(down).map(|(u, d)| u - d),
                    "points": pts,
                });
                println!("{}", serde_json::to_string_pretty(&v)?);
                return Ok(());
            }
            println!(
                "f* = {f_star}, mu = {mu}: linear onset gamma_c = {:.4}, lambda_c/h = {:.4}; \
                 1D box {lx:.3} h ({wavelengths} lambda_c), {} cells, {periods} periods per gamma",
                on.gamma_c,
                TAU / on.k_c,
                wavelengths * cells
            );
            println!("{:>4} {:>8} {:>12} {:>12}", "leg", "gamma", "rms", "corr");
            for q in &pts {
                println!(
                    "{:>4} {:>8.4} {:>12.4e} {:>+12.4}",
                    if q.up { "up" } else { "down" },
                    q.gamma,
                    q.rms,
                    q.correlation
                );
            }
            let show = |g: Option<f64>| g.map_or("none".to_string(), |g| format!("{g:.4}"));
            println!(
                "pattern (rms >= {PATTERN_RMS:.0e}) from gamma = {} going up, down to gamma = {} going down; \
                 coexistence {}",
                show(up),
                show(down),
                up.zip(down).map_or("-".to_string(), |(u, d)| format!(
                    "{:.4} (up - down)",
                    u - d
                ))
            );
            Ok(())
        }
    }
}
