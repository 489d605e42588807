//! `shaken lattice …`: the oscillon lattice — runs, dispersion, melting, fits.

use super::Global;
use anyhow::{Context, Result, bail};
use clap::Subcommand;
use shaken::lattice::LatticeParams;
use shaken::lattice::crystal::crystal_modes;
use shaken::lattice::dispersion::{BranchPoint, Direction, branch, zone_path};
use shaken::lattice::figures::{crystal_figure, dispersion_figure, fit_figure, zone_figure};
use shaken::lattice::fit::{fit_tracks, parse_tracks};
use shaken::lattice::melt::MeltJob;
use shaken::output::{Csv, Provenance};
use shaken::scene::RunContext;
use std::path::PathBuf;

/// Lattice subcommands.
#[derive(Debug, Subcommand)]
pub enum Cmd {
    /// Run a lattice scene (`models/lattice-*.toml`).
    Run {
        /// The scene file.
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
    /// Analytic branches along [10] and [11] (f = ω/2π; m = a = 1 unless given).
    Dispersion {
        /// The lattice (its size and the anharmonic and modulation effects do not
        /// enter the analytic branches).
        #[command(flatten)]
        lattice: LatticeParams,
        /// Points per direction, Γ to the zone edge.
        #[arg(long, default_value_t = 11)]
        points: usize,
        /// Figure of the branches.
        #[arg(long)]
        png: Option<PathBuf>,
        #[command(flatten)]
        svg: super::SvgArg,
        /// CSV: direction,k,f_transverse,f_longitudinal.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Print the closed path Γ → X → M → Γ (lower and upper branch) instead.
        #[arg(long)]
        zone: bool,
        /// Print JSON instead of the table: f_bz and the points, each with its
        /// direction ("10", "11"; none on the zone path), s (|k| or the arc
        /// length on the zone path), k ([kx, ky]), f_t and f_l (transverse and
        /// longitudinal, or lower and upper on the zone path).
        #[arg(long)]
        json: bool,
    },
    /// Sweep friction μ through melting (24 × 24, the friction map measured on
    /// the bundled EDMD crystals at μ = 0.35 and 0.5, ln γ and ln T linear in μ
    /// beyond them; as models/lattice-melt.toml).
    Melt {
        /// Print the sweep as JSON.
        #[arg(long)]
        json: bool,
        /// Figure: Lindemann ratio against μ with the 0.1 line.
        #[arg(long, default_value = "lattice-melt.png")]
        png: PathBuf,
        /// CSV of the sweep.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Fit measured peak tracks (CSV rows time,id,x,y): lattice constant, orientation,
    /// dispersion, f_BZ, Lindemann ratio.
    ///
    /// Without --periodic the tracks are an open field of view (an experiment's
    /// camera): a square block of sites, its space–time spectrum and the [11]
    /// branch's f_BZ. With --periodic SIDE they come from a periodic SIDE × SIDE
    /// box (a simulation), whose peaks tile it as one tilted square crystal: the
    /// crystal's own normal modes are analysed instead — each mode's variance
    /// against the harmonic springs K1, K2 (with white detection noise), every
    /// mode's autocorrelation against damped oscillators of those springs in one
    /// bath (√(K1/m), damping, K2/K1; f_BZ = √(K1/m)/π) with each mode's own
    /// frequency, and the Lindemann ratio measured and from the fitted springs.
    Fit {
        /// The peak tracks.
        peaks: PathBuf,
        /// The tracks come from a periodic box of this side (in the tracks' length
        /// unit): analyse the crystal's normal modes.
        #[arg(long, value_name = "SIDE", allow_negative_numbers = true)]
        periodic: Option<f64>,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
        /// Figure of the measured branch points and the fitted [11] branch.
        #[arg(long)]
        png: Option<PathBuf>,
        #[command(flatten)]
        svg: super::SvgArg,
    },
}

/// Runs a lattice subcommand.
pub fn run(cmd: Cmd, g: Global) -> Result<()> {
    match cmd {
        Cmd::Run {
            scene,
            out,
            set,
            json,
        } => super::run_model_scene("lattice", "lattice", &scene, &set, out, json, g),
        Cmd::Dispersion {
            lattice: p,
            points,
            png,
            svg,
            csv,
            zone,
            json,
        } => {
            p.validate()?;
            if !(2..=100_000).contains(&points) {
                bail!("`--points` = {points}: allowed 2 <= points <= 100000");
            }
            let figures = svg.checked(png, &[csv.as_deref()])?;
            let (k1, k2, m, a) = (p.k1, p.k2, p.m, p.a);
            let scale = a / std::f64::consts::PI;
            if zone {
                let path = zone_path(&p, points);
                if json {
                    let v = serde_json::json!({ "f_bz": p.f_bz(), "points": path });
                    println!("{v}");
                } else {
                    println!("f_BZ = sqrt(K1/m)/pi = {:.6}", p.f_bz());
                    println!(
                        "{:>10} {:>10} {:>10} {:>12} {:>12}",
                        "s a/pi", "kx a/pi", "ky a/pi", "f_lower", "f_upper"
                    );
                    for b in &path {
                        println!(
                            "{:>10.4} {:>10.4} {:>10.4} {:>12.6} {:>12.6}",
                            b.s * scale,
                            b.k[0] * scale,
                            b.k[1] * scale,
                            b.f_t,
                            b.f_l
                        );
                    }
                }
                if let Some(csv) = csv {
                    let mut table = Csv::new(&["s", "kx", "ky", "f_lower", "f_upper"]);
                    for b in &path {
                        table.push(&[b.s, b.k[0], b.k[1], b.f_t, b.f_l]);
                    }
                    let source = format!(
                        "shaken lattice dispersion --zone --k1 {k1} --k2 {k2} --m {m} --a {a}"
                    );
                    table.write(
                        &csv,
                        &Provenance::new("oscillon lattice branches on Γ-X-M-Γ", &source),
                    )?;
                    eprintln!("wrote {}", csv.display());
                }
                for path in &figures {
                    zone_figure(&zone_path(&p, points.max(50)), a).save(path)?;
                    eprintln!("wrote {}", path.display());
                }
                return Ok(());
            }
            let rows: Vec<(Direction, BranchPoint)> = [Direction::D10, Direction::D11]
                .into_iter()
                .flat_map(|dir| branch(&p, dir, points).into_iter().map(move |b| (dir, b)))
                .collect();
            if json {
                let points: Vec<serde_json::Value> = rows
                    .iter()
                    .map(|(dir, b)| {
                        serde_json::json!({
                            "direction": dir.label(), "s": b.s, "k": b.k, "f_t": b.f_t, "f_l": b.f_l,
                        })
                    })
                    .collect();
                println!(
                    "{}",
                    serde_json::json!({ "f_bz": p.f_bz(), "points": points })
                );
            } else {
                println!("f_BZ = sqrt(K1/m)/pi = {:.6}", p.f_bz());
                println!("{:<6} {:>10} {:>12} {:>12}", "dir", "k a/pi", "f_T", "f_L");
                for (dir, b) in &rows {
                    println!(
                        "[{}]   {:>10.4} {:>12.6} {:>12.6}",
                        dir.label(),
                        b.s * scale,
                        b.f_t,
                        b.f_l
                    );
                }
            }
            let source = format!("shaken lattice dispersion --k1 {k1} --k2 {k2} --m {m} --a {a}");
            if let Some(path) = csv {
                let mut table = Csv::new(&["direction", "k", "f_transverse", "f_longitudinal"]);
                for (dir, b) in &rows {
                    table.push_fields(&[
                        format!("[{}]", dir.label()),
                        b.s.to_string(),
                        b.f_t.to_string(),
                        b.f_l.to_string(),
                    ]);
                }
                table.write(
                    &path,
                    &Provenance::new("oscillon lattice dispersion (analytic)", &source),
                )?;
                eprintln!("wrote {}", path.display());
            }
            for path in &figures {
                dispersion_figure(&p, &[], &format!("dispersion, K1 = {k1}, K2 = {k2}"), None)
                    .save(path)?;
                eprintln!("wrote {}", path.display());
            }
            Ok(())
        }
        Cmd::Melt { json, png, csv } => {
            let job = MeltJob::seed_defaults(csv, Some(png), "shaken lattice melt");
            let ctx = RunContext {
                out_dir: PathBuf::from("."),
                quiet: g.quiet,
            };
            ctx.check_outputs(&job)?;
            let (result, report) = job.execute(&ctx).map_err(|e| anyhow::anyhow!(e))?;
            if json {
                println!("{}", serde_json::to_string_pretty(&result)?);
            } else {
                super::print_report(&report);
            }
            Ok(())
        }
        Cmd::Fit {
            peaks,
            periodic,
            json,
            png,
            svg,
        } => {
            let figures = svg.checked(png, &[])?;
            let text = std::fs::read_to_string(&peaks)
                .with_context(|| format!("reading {}", peaks.display()))?;
            let rows = parse_tracks(&text).with_context(|| peaks.display().to_string())?;
            if let Some(side) = periodic {
                let r = crystal_modes(&rows, side).with_context(|| peaks.display().to_string())?;
                if json {
                    println!("{}", serde_json::to_string_pretty(&r)?);
                } else {
                    print!("{}", r.summary());
                }
                for path in &figures {
                    crystal_figure(&r).save(path)?;
                    eprintln!("wrote {}", path.display());
                }
                return Ok(());
            }
            let r = fit_tracks(&rows).with_context(|| peaks.display().to_string())?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                println!(
                    "{} sites ({} dropped), {} frames every {:.6}, block {}×{}, {:.1}% rows missing",
                    r.sites,
                    r.dropped_ids,
                    r.frames,
                    r.dt,
                    r.block,
                    r.block,
                    100.0 * r.missing_fraction
                );
                println!(
                    "lattice constant {:.5}, orientation {:.3}°, psi4 {:.3}, psi6 {:.3}",
                    r.lattice_constant, r.orientation_deg, r.psi4, r.psi6
                );
                println!("f_BZ = {:.6} ± {:.6}", r.f_bz, r.f_bz_err);
                if let (Some(k), Some(e)) = (r.k2_over_k1, r.k2_over_k1_err) {
                    println!("K2/K1 = {k:.4} ± {e:.4}");
                }
                println!("Lindemann ratio {:.5}", r.lindemann);
            }
            for path in &figures {
                fit_figure(&r).save(path)?;
                eprintln!("wrote {}", path.display());
            }
            Ok(())
        }
    }
}
