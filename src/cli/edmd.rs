//! `shaken edmd …`: run scenes, resume runs, measure speed.

use super::Global;
use anyhow::{Context, Result, bail};
use clap::Subcommand;
use shaken::edmd::bench::{BenchResult, elastic_gas, vibrated};
use shaken::edmd::figures::{last_field_maps, spectrum_figure};
use shaken::edmd::fluctuations::{FluctuationOptions, Fluctuations};
use shaken::edmd::pattern::{HeightFields, HeightSpectrum};
use shaken::edmd::peaks::{PeakOptions, PeakTracks};
use shaken::edmd::run::{Initial, RunOptions};
use shaken::edmd::run_dir;
use shaken::edmd::run_dir::SCENE_FILE;
use shaken::edmd::scene::EdmdScene;
use shaken::output::Provenance;
use shaken::registry;
use shaken::scene::SceneFile;
use shaken::shallow::analysis::law_lambda_over_h;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// EDMD subcommands.
#[derive(Debug, Subcommand)]
pub enum Cmd {
    /// Run an EDMD scene (or resume a run from its output directory).
    ///
    /// The run writes `state.bin` and every output recorded so far every few
    /// minutes (--checkpoint) and at its end. Ctrl-C or SIGTERM finishes the
    /// current cycle, writes them, and exits non-zero with the command that
    /// resumes; a second signal ends the process at once, and the last
    /// checkpoint stays intact. A resumed run makes exactly the events the
    /// uninterrupted run would have made; its outputs go to files marked
    /// `-from-CYCLE`.
    #[command(verbatim_doc_comment)]
    Run {
        /// The scene file (TOML); with --resume, defaults to the saved copy.
        scene: Option<PathBuf>,
        /// Number of cycles (default: the scene's `run.cycles`; with --resume,
        /// the cycles still missing to reach it).
        #[arg(long)]
        cycles: Option<u64>,
        /// Output directory (default: out/<scene name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Resume from the `state.bin` in this directory.
        #[arg(long)]
        resume: Option<PathBuf>,
        /// Minutes of wall time between checkpoints.
        #[arg(long, default_value_t = 5.0, value_name = "MINUTES")]
        checkpoint: f64,
        /// Start afresh in an output directory that holds another run, removing
        /// that run's files first.
        #[arg(long, conflicts_with = "resume")]
        force: bool,
        /// Start from the final particles of the run in this directory (same
        /// particle count) instead of the scene's fresh layer, under this
        /// scene's drive and effects: a sweep that continues in Γ, up or down.
        /// The state is taken at a cycle's start, where the plate is at z = 0.
        #[arg(long, conflicts_with = "resume", value_name = "DIR")]
        initial: Option<PathBuf>,
        /// (Not with --resume: a resumed run goes on with its saved scene.)
        #[command(flatten)]
        set: super::SetArgs,
        /// Print the run's summary numbers as JSON, as `shaken run --json`.
        #[arg(long)]
        json: bool,
    },
    /// The pattern of a finished run: radial spectrum of the top-surface height
    /// field and its dominant wavelength. Reads DIR/height_field.npz (the scene
    /// must record `observe.height_field`); writes DIR/height_spectrum.csv and .png,
    /// and maps of the last field and of its pattern component (the modes of the
    /// dominant band) as DIR/height_field-last.png and DIR/pattern-last.png.
    Pattern {
        /// Output directory of `shaken edmd run`.
        dir: PathBuf,
        /// Average the fields from this cycle on (default: the second half of
        /// the cycles recorded, once the pattern has grown).
        #[arg(long, allow_negative_numbers = true)]
        from_cycle: Option<f64>,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Peaks of a run's height fields tracked from frame to frame, written as
    /// rows `time,id,x,y` (time in drive cycles, positions in σ, unwrapped
    /// across the periodic sides): the input of `shaken lattice fit`.
    ///
    /// Frames are the fields at one recorded phase, one every --every cycles
    /// (2: an f/2 pattern has its peaks on the same sites every other cycle).
    /// Each is smoothed with a Gaussian of --smooth σ; its maxima higher than
    /// --min-height standard deviations are its peaks, each placed at the
    /// maximum of the continuous smoothed surface; a peak is linked to the
    /// nearest track seen within --max-gap frames and --max-step σ. Writes
    /// DIR/peaks.csv and a figure of the long tracks, DIR/peaks.png.
    #[command(verbatim_doc_comment)]
    Peaks {
        /// Output directory of `shaken edmd run` (resumed segments included).
        dir: PathBuf,
        /// The recorded phase to use (default: the first of the scene's phases).
        #[arg(long)]
        phase: Option<f64>,
        /// Cycles between frames.
        #[arg(long, default_value_t = 2)]
        every: u64,
        /// First cycle used (default: the second half of the recorded cycles,
        /// once the pattern has grown).
        #[arg(long, allow_negative_numbers = true)]
        from_cycle: Option<f64>,
        /// Smoothing length in σ (default: λ/8, λ the dominant wavelength).
        #[arg(long, value_name = "SIGMA")]
        smooth: Option<f64>,
        /// Minimum height of a peak above the mean, in standard deviations of
        /// the smoothed field.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        min_height: f64,
        /// Longest move from frame to frame in σ (default: 0.3 λ).
        #[arg(long, value_name = "SIGMA")]
        max_step: Option<f64>,
        /// Frames a track may miss before it ends.
        #[arg(long, default_value_t = 2)]
        max_gap: usize,
        /// The tracks file (default: DIR/peaks.csv).
        #[arg(long)]
        out: Option<PathBuf>,
        /// The figure of the tracks (default: DIR/peaks.png).
        #[arg(long)]
        png: Option<PathBuf>,
        #[command(flatten)]
        svg: super::SvgArg,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// The noisy waves of a run below onset: the structure factor S(k) of the
    /// top-surface height with errors, and the temporal autocorrelation of the
    /// modes at its peak with their decay rate (the input of `shaken sh fit`).
    ///
    /// Uses the fields at one recorded phase, one per cycle (default: the phase
    /// with the most power at the peak). Each shell's S is averaged over the
    /// frames with its error from the shell's integrated autocorrelation time
    /// (successive cycles are correlated). An f/2 wave flips sign every cycle:
    /// when the raw amplitudes one cycle apart anticorrelate, the correlation is
    /// taken of (−1)ⁿ ψ̂_k(n). Writes OUT/fluctuations.csv (k,S,S_err,tau_int,
    /// modes), OUT/autocorrelation.csv (lag,C,C_err), OUT/fluctuations.json and
    /// the figures OUT/fluctuations.png and OUT/autocorrelation.png.
    #[command(verbatim_doc_comment)]
    Fluctuations {
        /// Output directory of `shaken edmd run` (resumed segments included).
        dir: PathBuf,
        /// The recorded phase to use (default: the one with the most power at the peak).
        #[arg(long)]
        phase: Option<f64>,
        /// First cycle used (default: after the first fifth of the recorded cycles).
        #[arg(long, allow_negative_numbers = true)]
        from_cycle: Option<f64>,
        /// Longest lag of the autocorrelation, in cycles.
        #[arg(long, default_value_t = 20)]
        lags: usize,
        /// Least wavenumber of the peak, 1/σ (default: 1.5·2π/L, leaving out the
        /// box's own scale, where the layer heaps and sloshes).
        #[arg(long, value_name = "K")]
        k_min: Option<f64>,
        /// Largest wavenumber of the peak, 1/σ (default: 1, wavelengths of 2π σ
        /// and more; shorter is the grain-scale roughness of the surface).
        #[arg(long, value_name = "K")]
        k_max: Option<f64>,
        /// Directory for the files (default: DIR).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Fresh starts under stress: each scene cut to a small box, run from its
    /// fresh layer for a few cycles at many seeds (and without friction), with
    /// the deepest overlap measured after every collision.
    ///
    /// Each scene keeps its drive, effects and depth; the box becomes
    /// --box × --box σ (the particle count scaled by the area) and its
    /// observers are dropped. After every collision each particle in it is
    /// measured against its neighbours, the plate, walls and lid; at the end
    /// of every cycle every particle is. A run aborts when the engine panics or
    /// a position stops being finite, and stalls when a cycle takes more than
    /// --max-rate collisions per particle. Prints one row per scene and grains
    /// with PASS/FAIL and exits non-zero unless every run passes (no abort, no
    /// stall, deepest overlap below --overlap-limit). Writes OUT/fresh-starts.csv
    /// (one row per run) and the figures OUT/fresh-starts.png (deepest overlap
    /// per run) and OUT/fresh-starts-rate.png (busiest cycle per run); --svg
    /// PATH writes them as PATH and PATH-rate. Runs go on every core; the table
    /// does not depend on how many.
    #[command(verbatim_doc_comment)]
    FreshStarts {
        /// EDMD scene files (e.g. models/edmd-bizon-*.toml).
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
        /// Seeds per scene and grains.
        #[arg(long, default_value_t = 50)]
        seeds: u64,
        /// The first seed (seeds FIRST .. FIRST + SEEDS).
        #[arg(long, default_value_t = 1, value_name = "FIRST")]
        first_seed: u64,
        /// Side of the square box, σ.
        #[arg(long = "box", default_value_t = 20.0, value_name = "SIGMA")]
        side: f64,
        /// Cycles per run.
        #[arg(long, default_value_t = 4)]
        cycles: u64,
        /// Run the scenes as given only, not also without friction.
        #[arg(long)]
        no_smooth: bool,
        /// Collisions per particle in one cycle above which a run stalls.
        #[arg(long, default_value_t = shaken::edmd::fresh::DEFAULT_MAX_RATE)]
        max_rate: f64,
        /// Deepest overlap allowed at any collision or cycle end, σ.
        #[arg(long, default_value_t = shaken::edmd::fresh::DEFAULT_OVERLAP_LIMIT, allow_negative_numbers = true)]
        overlap_limit: f64,
        /// Output directory for fresh-starts.csv and fresh-starts.png.
        #[arg(long, default_value = "out/fresh-starts")]
        out: PathBuf,
        #[command(flatten)]
        svg: super::SvgArg,
        /// Print the result as JSON (every run, the criteria, the verdict).
        #[arg(long)]
        json: bool,
    },
    /// How far runs have come: for each run directory, the cycle reached of
    /// the cycle its latest segment runs to, that segment's pace (seconds per
    /// cycle, collisions per second), the time still to go at that pace, and
    /// how long ago its last checkpoint was written (a run writes one every
    /// --checkpoint minutes, default 5: a much older one means the run has
    /// stopped). Reads only the files a run writes; safe on runs in progress.
    ///
    /// Example:
    ///   shaken edmd status runs/preonset/* runs/lattice/mu-0.5
    #[command(verbatim_doc_comment)]
    Status {
        /// Output directories of `shaken edmd run`.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// One JSON object per run, one per line.
        #[arg(long)]
        json: bool,
    },
    /// A compact reference bundle of a run: scene, provenance, pattern metrics
    /// over time, the time-averaged spectrum, figures and the final snapshot
    /// (float32 NPZ), a few MB, for `shaken validate`. Prints the summary.
    Bundle {
        /// Output directory of `shaken edmd run` (resumed segments included).
        dir: PathBuf,
        /// Directory to write the bundle to.
        #[arg(long)]
        to: PathBuf,
        /// The summary's window starts at this cycle (default: the second half
        /// of the cycles recorded).
        #[arg(long)]
        from_cycle: Option<f64>,
        /// The commit the binary was built from, for the provenance.
        #[arg(long)]
        commit: Option<String>,
        /// Only the scene, provenance, summary, metrics and spectrum: no
        /// figures and no snapshot (for sweeps of many runs).
        #[arg(long)]
        tables_only: bool,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Collisions per second on the standard cases.
    Bench {
        /// One JSON object per line.
        #[arg(long)]
        json: bool,
        /// Smaller cases (seconds instead of minutes).
        #[arg(long)]
        quick: bool,
        /// Run only this case (default: both).
        #[arg(long, value_enum)]
        case: Option<BenchCase>,
    },
}

/// The standard benchmark cases.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchCase {
    /// Elastic smooth spheres, N = 32,000 (4,000 with --quick), φ = 0.30, no gravity.
    Gas,
    /// Bizon et al. Figure 1 case b, 60,000 grains (a 30σ box with --quick), settled.
    Bizon,
}

fn load(path: &Path) -> Result<EdmdScene> {
    scene_of(&SceneFile::read(path)?)
}

/// The EDMD scene of `file`, refusing a scene of another model.
fn scene_of(file: &SceneFile) -> Result<EdmdScene> {
    let entry = registry::entry(file)?;
    if entry.name != "edmd" {
        bail!("{}: model is `{}`, not `edmd`", file.file(), entry.name);
    }
    Ok(EdmdScene::from_file(file)?)
}

/// Runs an EDMD subcommand.
pub fn run(cmd: Cmd, g: Global) -> Result<()> {
    match cmd {
        Cmd::Run {
            scene,
            cycles,
            out,
            resume,
            checkpoint,
            force,
            initial,
            set,
            json,
        } => {
            if resume.is_some() && !set.set.is_empty() {
                bail!(
                    "--set cannot change a resumed run: it goes on with the scene saved in its \
                     directory (start a new run with --initial DIR to continue under another scene)"
                );
            }
            let scene_path = match (&scene, &resume) {
                (Some(s), _) => s.clone(),
                (None, Some(dir)) => dir.join(SCENE_FILE),
                (None, None) => bail!("give a scene file, or --resume DIR"),
            };
            let file = set.read(&scene_path)?;
            let sc = scene_of(&file)?;
            let out = out.or_else(|| resume.clone()).unwrap_or_else(|| {
                let stem = scene_path
                    .file_stem()
                    .map(|s| s.to_string_lossy().to_string())
                    .unwrap_or_else(|| "edmd".into());
                PathBuf::from("out").join(stem)
            });
            if !(checkpoint.is_finite() && checkpoint > 0.0 && checkpoint <= 1440.0) {
                bail!("--checkpoint {checkpoint} is out of range: allowed 0 < minutes <= 1440");
            }
            let cycles = match (cycles, &resume) {
                (Some(c), _) => c,
                (None, None) => sc.cycles(),
                (None, Some(dir)) => {
                    let next = run_dir::next_cycle(dir)?;
                    if next >= sc.cycles() {
                        eprintln!(
                            "{} has reached cycle {next}, the scene's run.cycles = {}: \
                             nothing to run (give --cycles N to run N more)",
                            dir.display(),
                            sc.cycles()
                        );
                        return Ok(());
                    }
                    sc.cycles() - next
                }
            };
            if cycles == 0 {
                bail!("--cycles must be at least 1");
            }
            let initial = match &initial {
                Some(dir) => {
                    let from = load(&dir.join(SCENE_FILE))?;
                    let state = from.saved_state(dir).map_err(|e| anyhow::anyhow!(e))?;
                    Some(Initial {
                        particles: state.particles(),
                        run: dir.display().to_string(),
                        cycle: state.next_cycle,
                    })
                }
                None => None,
            };
            if resume.is_none() {
                run_dir::prepare_fresh(&out, force)?;
            } else {
                run_dir::check_writable(&out)?;
            }
            shaken::output::interrupt::install().context("installing the signal handlers")?;
            eprintln!("{}", shaken::scene::Job::summary(&sc));
            let opts = RunOptions {
                quiet: g.quiet,
                checkpoint_every: Duration::from_secs_f64(60.0 * checkpoint),
                initial,
            };
            let report = match sc.run_with(cycles, &out, resume.as_deref(), &opts) {
                Ok(r) => r,
                // The interruption says how to resume; it needs no context.
                Err(e) if shaken::output::interrupt::requested() => bail!(e),
                Err(e) => {
                    return Err(anyhow::anyhow!(e))
                        .with_context(|| format!("running {}", scene_path.display()));
                }
            };
            super::print_run(&file, &report, json)?;
            Ok(())
        }
        Cmd::Pattern {
            dir,
            from_cycle,
            json,
        } => pattern(&dir, from_cycle, json),
        Cmd::Peaks {
            dir,
            phase,
            every,
            from_cycle,
            smooth,
            min_height,
            max_step,
            max_gap,
            out,
            png,
            svg,
            json,
        } => {
            let opts = PeakOptions {
                phase,
                every,
                from_cycle,
                smooth,
                min_height,
                max_step,
                max_gap,
            };
            let figures = svg.checked(Some(png.unwrap_or_else(|| dir.join("peaks.png"))), &[])?;
            peaks(&dir, &opts, out, figures, json)
        }
        Cmd::Fluctuations {
            dir,
            phase,
            from_cycle,
            lags,
            k_min,
            k_max,
            out,
            json,
        } => {
            let opts = FluctuationOptions {
                phase,
                from_cycle,
                max_lag: lags,
                k_min,
                k_max,
            };
            fluctuations(&dir, &opts, out, json)
        }
        Cmd::FreshStarts {
            scenes,
            seeds,
            first_seed,
            side,
            cycles,
            no_smooth,
            max_rate,
            overlap_limit,
            out,
            svg,
            json,
        } => {
            let opts = shaken::edmd::fresh::FreshOptions {
                seeds,
                first_seed,
                side,
                cycles,
                smooth: !no_smooth,
                max_rate,
                overlap_limit,
            };
            fresh_starts(&scenes, &opts, &out, &svg, json, g)
        }
        Cmd::Bundle {
            dir,
            to,
            from_cycle,
            commit,
            tables_only,
            json,
        } => {
            let (s, cost, files) =
                shaken::edmd::bundle::bundle(&dir, &to, commit.as_deref(), from_cycle, tables_only)
                    .map_err(|e| anyhow::anyhow!(e))?;
            if json {
                println!("{}", serde_json::to_string(&s)?);
            } else {
                let p = &s.pattern;
                println!(
                    "Γ = {}, f* = {}, h = {:.3} σ: {} cycles, {:.0} s, {} collisions ({:.3e}/s)",
                    s.gamma,
                    s.f_star,
                    s.depth,
                    cost.cycles,
                    cost.wall_seconds,
                    cost.collisions,
                    cost.collisions_per_second
                );
                println!(
                    "{} fields at phase {:.2} from cycle {}: {}, period {}, λ/h = {:.3} \
                     ({:.3}..{:.3}; law {:.3})",
                    p.samples,
                    p.phase,
                    p.from_cycle,
                    p.kind.name(),
                    p.period.map_or("none".into(), |n| format!("{n} cycles")),
                    s.lambda_over_h,
                    s.lambda_over_h_range[0],
                    s.lambda_over_h_range[1],
                    s.law_lambda_over_h
                );
                println!(
                    "peak/mean {:.1}, rms {:.3} σ, Q2 {:.2} Q4 {:.2} Q6 {:.2}, correlation 1/2/4 \
                     cycles apart {:+.2} {:+.2} {:+.2}; saturated from cycle {} ({})",
                    p.dominant.contrast,
                    p.rms,
                    p.q[0],
                    p.q[1],
                    p.q[2],
                    p.corr[0],
                    p.corr[1],
                    p.corr[2],
                    p.saturation_cycle.map_or("never".into(), |c| c.to_string()),
                    if p.stationary {
                        "stationary in the window".to_string()
                    } else {
                        format!(
                            "NOT stationary in the window: Q2/Q4/Q6 drift {:+.2} {:+.2} {:+.2} \
                             between its halves",
                            p.order_drift[0], p.order_drift[1], p.order_drift[2]
                        )
                    }
                );
                println!(
                    "dominant shell (k L/2π; stripes in a strip) over the window: {}",
                    p.shells.map_or("none".into(), |c| c.describe())
                );
            }
            for f in &files {
                eprintln!("wrote {}", f.display());
            }
            Ok(())
        }
        Cmd::Status { dirs, json } => {
            let mut unread = 0;
            for dir in &dirs {
                let s = match run_dir::status(dir) {
                    Ok(s) => s,
                    Err(e) => {
                        eprintln!("{e}");
                        unread += 1;
                        continue;
                    }
                };
                if json {
                    println!(
                        "{}",
                        serde_json::json!({
                            "status": s,
                            "finished": s.finished(),
                            "remaining_seconds": s.remaining_seconds(),
                        })
                    );
                } else {
                    println!("{}", status_line(&s));
                }
            }
            if unread > 0 {
                bail!("{unread} of {} directories hold no run", dirs.len());
            }
            Ok(())
        }
        Cmd::Bench { json, quick, case } => {
            let print = |r: &BenchResult| -> Result<()> {
                if json {
                    println!("{}", serde_json::to_string(r)?);
                } else {
                    println!(
                        "{:<20} N = {:>6}  {:>9} collisions in {:>7.3} s  {:.3e} collisions/s{}{}",
                        r.case,
                        r.particles,
                        r.collisions,
                        r.seconds,
                        r.collisions_per_second,
                        r.collisions_per_cpu_second
                            .map(|c| format!(" ({c:.3e} per CPU second)"))
                            .unwrap_or_default(),
                        r.collisions_per_particle_per_cycle
                            .map(|c| format!("  ({c:.1} per particle per cycle)"))
                            .unwrap_or_default()
                    );
                }
                Ok(())
            };
            let (n, timed) = if quick {
                (4000, 2_000_000)
            } else {
                (32_000, 20_000_000)
            };
            if case != Some(BenchCase::Bizon) {
                print(&elastic_gas(n, 0.30, 20 * n as u64, timed, 1)?)?;
            }
            if case == Some(BenchCase::Gas) {
                return Ok(());
            }
            let text = if quick {
                BIZON_B
                    .replace("box = [100.0, 100.0]", "box = [30.0, 30.0]")
                    .replace("particles = 60000", "depth = 5.42")
            } else {
                BIZON_B.to_string()
            };
            let file = SceneFile::from_text(Path::new("bench:bizon-b"), text)?;
            let sc = EdmdScene::from_file(&file)?;
            print(&vibrated(
                "bizon-b-settled",
                &sc,
                if quick { 6 } else { 8 },
                2,
            )?)?;
            Ok(())
        }
    }
}

fn pattern(dir: &Path, from_cycle: Option<f64>, json: bool) -> Result<()> {
    let sc = load(&dir.join(SCENE_FILE))?;
    let fields = HeightFields::read_run(dir).map_err(|e| anyhow::anyhow!(e))?;
    let (sp, from) =
        HeightSpectrum::from_fields(&fields, from_cycle).map_err(|e| anyhow::anyhow!(e))?;
    let d = sp
        .dominant()
        .context("the spectrum has no shell at k > 0 (box too small?)")?;
    let prov = Provenance::new(
        "EDMD radial height-field spectrum",
        dir.display().to_string(),
    )
    .seed(sc.seed())
    .with("from_cycle", from);
    let csv = dir.join("height_spectrum.csv");
    sp.write(&csv, prov)?;
    let png = dir.join("height_spectrum.png");
    spectrum_figure(
        &sp,
        &d,
        format!("height-field spectrum ({} fields)", sp.samples),
    )
    .save(&png)?;
    let [raw, part] = last_field_maps(&fields, d.band);
    let (raw_png, part_png) = (
        dir.join("height_field-last.png"),
        dir.join("pattern-last.png"),
    );
    raw.save(&raw_png)?;
    part.save(&part_png)?;
    let (gamma, f_star) = sc.drive();
    let h = sc.depth;
    let law = law_lambda_over_h(f_star);
    if json {
        let v = serde_json::json!({
            "gamma": gamma,
            "f_star": f_star,
            "depth": h,
            "samples": sp.samples,
            "from_cycle": from,
            "k": d.k,
            "lambda": d.lambda,
            "lambda_range": d.lambda_range,
            "lambda_over_h": d.lambda / h,
            "law_lambda_over_h": law,
            "contrast": d.contrast,
            "corr_one_cycle": sp.corr[0],
            "corr_two_cycles": sp.corr[1],
        });
        println!("{v}");
    } else {
        println!(
            "Γ = {gamma}, f* = {f_star}, h = {h:.3} σ: {} fields from cycle {from}",
            sp.samples
        );
        println!(
            "dominant k* = {:.4}/σ, λ = {:.2} σ (box resolution {:.2}..{:.2}), λ/h = {:.3}; \
             law 1 + 1.1 f*^-1.32 gives {law:.3}",
            d.k,
            d.lambda,
            d.lambda_range[0],
            d.lambda_range[1],
            d.lambda / h
        );
        println!(
            "peak over mean spectrum {:.1} (near 1: no pattern)",
            d.contrast
        );
        println!(
            "same-phase correlation one cycle apart {:+.2}, two cycles apart {:+.2} \
             (f/2 wave: -1, +1)",
            sp.corr[0], sp.corr[1]
        );
    }
    for f in [&csv, &png, &raw_png, &part_png] {
        eprintln!("wrote {}", f.display());
    }
    Ok(())
}

fn fresh_starts(
    scenes: &[PathBuf],
    opts: &shaken::edmd::fresh::FreshOptions,
    out: &Path,
    svg: &super::SvgArg,
    json: bool,
    g: Global,
) -> Result<()> {
    shaken::output::check_output_dir(out)?;
    let csv = out.join("fresh-starts.csv");
    let figures = svg.checked(Some(out.join("fresh-starts.png")), &[Some(csv.as_path())])?;
    let files = scenes
        .iter()
        .map(|p| SceneFile::read(p))
        .collect::<Result<Vec<_>, _>>()?;
    let r = shaken::edmd::fresh::run(&files, opts, g.quiet).map_err(|e| anyhow::anyhow!(e))?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let names: Vec<String> = scenes.iter().map(|p| p.display().to_string()).collect();
    let prov = Provenance::new("EDMD fresh starts", names.join(" "))
        .with("box", format!("{} σ", opts.side))
        .with("cycles", opts.cycles)
        .with(
            "seeds",
            format!("{}..{}", opts.first_seed, opts.first_seed + opts.seeds),
        );
    r.csv()
        .write(&csv, &prov)
        .with_context(|| format!("writing {}", csv.display()))?;
    eprintln!("wrote {}", csv.display());
    for path in &figures {
        let stem = path.file_stem().unwrap_or_default().to_string_lossy();
        let ext = path.extension().unwrap_or_default().to_string_lossy();
        let rate = path.with_file_name(format!("{stem}-rate.{ext}"));
        for (fig, p) in [(r.figure(), path), (r.rate_figure(), &rate)] {
            fig.save(p)
                .with_context(|| format!("writing {}", p.display()))?;
            eprintln!("wrote {}", p.display());
        }
    }
    if json {
        let v = serde_json::json!({
            "runs": r.runs,
            "groups": r.groups(),
            "max_rate": r.max_rate,
            "overlap_limit": r.overlap_limit,
            "box": r.side,
            "cycles": r.cycles,
            "pass": r.pass(),
        });
        println!("{v}");
    } else {
        for line in r.report() {
            println!("{line}");
        }
    }
    if !r.pass() {
        bail!("fresh starts: a run FAILs");
    }
    Ok(())
}

fn peaks(
    dir: &Path,
    opts: &PeakOptions,
    out: Option<PathBuf>,
    figures: Vec<PathBuf>,
    json: bool,
) -> Result<()> {
    let csv = out.unwrap_or_else(|| dir.join("peaks.csv"));
    shaken::output::check_output_files(
        std::iter::once(&csv)
            .chain(&figures)
            .map(|p| Some(p.as_path())),
    )?;
    let sc = load(&dir.join(SCENE_FILE))?;
    let fields = HeightFields::read_run(dir).map_err(|e| anyhow::anyhow!(e))?;
    let t = PeakTracks::of_fields(&fields, opts).map_err(|e| anyhow::anyhow!(e))?;
    let prov = Provenance::new("EDMD peak tracks", dir.display().to_string()).seed(sc.seed());
    t.write(&csv, prov)
        .with_context(|| format!("writing {}", csv.display()))?;
    let fig = t.figure(format!(
        "tracks of the peaks seen in half the frames or more ({} frames)",
        t.frames
    ));
    for path in &figures {
        fig.save(path)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if json {
        let v = serde_json::json!({
            "frames": t.frames,
            "first_cycle": t.first_cycle,
            "every": t.every,
            "phase": t.phase,
            "lambda": t.lambda,
            "smooth": t.smooth,
            "max_step": t.max_step,
            "peaks_per_frame": t.peaks_per_frame(),
            "tracks": t.tracks,
            "long_tracks": t.long_tracks,
        });
        println!("{v}");
    } else {
        println!(
            "{} frames at phase {} every {} cycles from cycle {}: {:.1} peaks per frame \
             (λ = {:.2} σ, smoothing {:.2} σ, links up to {:.2} σ)",
            t.frames,
            t.phase,
            t.every,
            t.first_cycle,
            t.peaks_per_frame(),
            t.lambda,
            t.smooth,
            t.max_step
        );
        println!(
            "{} tracks, {} of them in at least half the frames; fit them with \
             `shaken lattice fit {}`",
            t.tracks,
            t.long_tracks,
            csv.display()
        );
    }
    for f in std::iter::once(&csv).chain(&figures) {
        eprintln!("wrote {}", f.display());
    }
    Ok(())
}

fn fluctuations(
    dir: &Path,
    opts: &FluctuationOptions,
    out: Option<PathBuf>,
    json: bool,
) -> Result<()> {
    let out = out.unwrap_or_else(|| dir.to_path_buf());
    let files: Vec<PathBuf> = [
        "fluctuations.csv",
        "shells.csv",
        "autocorrelation.csv",
        "fluctuations.json",
        "fluctuations.png",
        "autocorrelation.png",
    ]
    .iter()
    .map(|f| out.join(f))
    .collect();
    shaken::output::check_output_dir(&out)?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    shaken::output::check_output_files(files.iter().map(|f| Some(f.as_path())))?;
    let sc = load(&dir.join(SCENE_FILE))?;
    let fields = HeightFields::read_run(dir).map_err(|e| anyhow::anyhow!(e))?;
    let f = Fluctuations::of_fields(&fields, opts).map_err(|e| anyhow::anyhow!(e))?;
    let shell = f.peak_shell();
    let p = shell.power;
    let (gamma, f_star) = sc.drive();
    let prov = Provenance::new("EDMD height fluctuations", dir.display().to_string())
        .seed(sc.seed())
        .with("gamma", gamma)
        .with("f_star", f_star);
    f.write(&out, prov)
        .with_context(|| format!("writing into {}", out.display()))?;
    let summary = serde_json::json!({
        "gamma": gamma,
        "f_star": f_star,
        "depth": sc.depth,
        "phase": f.phase,
        "phase_power": f.phase_power,
        "from_cycle": f.from_cycle,
        "frames": f.frames,
        "box": f.l,
        "dk": f.dk,
        "k_peak": p.k,
        "s_peak": p.s,
        "s_peak_err": p.s_err,
        "s_peak_relative_error": f.peak_relative_error(),
        "tau_int_peak": shell.tau_int,
        "raw_lag1": f.raw_lag1,
        "alternating": f.alternating,
        "decay": shell.decay,
    });
    std::fs::write(&files[3], format!("{summary:#}\n"))
        .with_context(|| format!("writing {}", files[3].display()))?;
    let title = format!(
        "Γ = {gamma}, f* = {f_star}: {} cycles at phase {}",
        f.frames, f.phase
    );
    f.spectrum_figure(format!("height structure factor, {title}"))
        .save(&files[4])
        .with_context(|| format!("writing {}", files[4].display()))?;
    f.autocorrelation_figure(format!("modes at |k| = {:.3}/σ, {title}", p.k))
        .save(&files[5])
        .with_context(|| format!("writing {}", files[5].display()))?;
    if json {
        println!("{summary}");
    } else {
        println!(
            "Γ = {gamma}, f* = {f_star}, h = {:.3} σ: {} cycles from cycle {} at phase {} \
             (peak power by phase: {})",
            sc.depth,
            f.frames,
            f.from_cycle,
            f.phase,
            f.phase_power
                .iter()
                .map(|(p, s)| format!("{p}: {s:.3e}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        println!(
            "peak shell: S = {:.4e} ± {:.1e} σ⁴ ({:.1}%) at k = {:.4}/σ (λ = {:.2} σ), \
             {} modes, τ_int {:.2} cycles",
            p.s,
            p.s_err,
            100.0 * f.peak_relative_error(),
            p.k,
            TAU / p.k,
            p.modes,
            shell.tau_int
        );
        println!(
            "raw amplitudes one cycle apart correlate {:+.3}: {}",
            f.raw_lag1,
            if f.alternating {
                "f/2 waves, correlated as (−1)ⁿ ψ̂_k(n)"
            } else {
                "not alternating, correlated as ψ̂_k(n)"
            }
        );
        match shell.decay {
            Some(d) => println!(
                "C(τ) ≈ {:.3} e^(−rτ) with r = {:.4} ± {:.4} per cycle over {} lags",
                d.amplitude, d.rate, d.error, d.lags
            ),
            None => println!(
                "C(1) = {:.3}: the modes decorrelate within a cycle or two; no decay rate resolved",
                shell.c[1]
            ),
        }
    }
    for p in &files {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

/// Bizon et al. 1998 Figure 1 case b, as the bench runs it.
const BIZON_B: &str = r#"
model = "edmd"
[drive]
gamma = 3.0
f_star = 0.44
[layer]
box = [100.0, 100.0]
particles = 60000
sides = "periodic"
[effects]
friction = { mu = 0.5, beta0 = 0.35 }
restitution = { e0 = 0.7, law = "bizon" }
contact_time = { tc = 1e-4 }
[run]
cycles = 10
seed = 1
"#;

/// Seconds as "42 s", "17 min" or "3.2 h".
fn span(seconds: f64) -> String {
    if seconds < 120.0 {
        format!("{seconds:.0} s")
    } else if seconds < 7200.0 {
        format!("{:.0} min", seconds / 60.0)
    } else {
        format!("{:.1} h", seconds / 3600.0)
    }
}

/// One run's status for people.
fn status_line(s: &run_dir::RunStatus) -> String {
    let pace = match (s.seconds_per_cycle, s.collisions_per_second) {
        (Some(t), Some(c)) => format!(
            "{t:.2} s/cycle, {c:.2e} coll/s over cycles {}..{}",
            s.segment_start, s.next_cycle
        ),
        _ => "no cycle yet in this segment".into(),
    };
    let checkpoint = s
        .since_checkpoint
        .map_or(String::new(), |t| format!("; last written {} ago", span(t)));
    if s.finished() {
        format!(
            "{}: finished, {} cycles, {} grains, {} segment(s), {} of wall time ({pace}){checkpoint}",
            s.dir.display(),
            s.next_cycle,
            s.particles,
            s.segments,
            span(s.wall_seconds)
        )
    } else {
        format!(
            "{}: cycle {} of {} ({:.0}%), {} grains; {pace}; {} to go at that pace{checkpoint}",
            s.dir.display(),
            s.next_cycle,
            s.end_cycle,
            100.0 * s.next_cycle as f64 / s.end_cycle as f64,
            s.particles,
            s.remaining_seconds().map_or("-".into(), span)
        )
    }
}
