//! The clap front end: parse, call the library, print.

mod ball;
mod cost;
mod edmd;
mod lattice;
mod sh;
mod shallow;
mod sweep;
mod validate;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use shaken::registry::{self, MODELS};
use shaken::scene::{Numbers, Override, RunContext, RunReport, SceneError, SceneFile};
use std::path::{Path, PathBuf};

/// Reduced models of vertically vibrated granular layers.
#[derive(Debug, Parser)]
#[command(name = "shaken", version, about, long_about = None)]
pub struct Cli {
    /// Hide progress bars.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Top-level commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scene file (any model): `shaken run models/ball-bifurcation.toml`.
    Run {
        /// The scene files (TOML), run in order.
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
        /// Directory that relative output paths in the scene are resolved against.
        #[arg(long, default_value = ".")]
        out: PathBuf,
        #[command(flatten)]
        set: SetArgs,
        /// Print each run's summary numbers as one JSON object per scene
        /// (`{"scene": …, "numbers": {…}}`) instead of the report lines.
        #[arg(long)]
        json: bool,
    },
    /// Run a scene over a grid of parameter values, one run per point, here or
    /// as a Slurm job array.
    ///
    /// Each --over KEY=VALUES gives an axis, a range a:b:step (b included when it
    /// falls on the grid; integers if a, b and step are) or a list v1,v2,... of
    /// TOML values; the grid is their Cartesian product, the first axis slowest.
    /// Every point is the scene with the --set overrides and then its own values,
    /// run as `shaken run` in its own directory under --out, named from its values
    /// (gamma=2.05_mu=0). The sweep writes DIR/manifest.csv (each point's values,
    /// status pending/running/done/failed, exit code, wall time) and
    /// DIR/summary.csv (the values, then each run's summary numbers, one row per
    /// point). Every point is checked before any runs.
    ///
    /// Run again with the same arguments, a sweep skips the points that are done
    /// and runs the others afresh: one stopped by Ctrl-C, kill -9 or a cancelled
    /// job goes on where it stopped. Other arguments for the same --out are
    /// refused.
    ///
    /// Examples:
    ///   shaken sweep models/ball-orbit.toml --over drive.gamma=2.0:3.0:0.05
    ///   shaken sweep models/edmd-ball-check.toml --over drive.gamma=2.5,3.0 \
    ///       --over effects.friction.mu=0,0.5 --set run.cycles=20 --out runs/mu
    ///   shaken sweep models/edmd-bizon-b.toml --over drive.gamma=2.0:3.0:0.1 \
    ///       --out runs/b --slurm --slurm-opt=--time=04:00:00 --submit
    ///   shaken sweep --collect runs/b
    #[command(verbatim_doc_comment)]
    Sweep(sweep::Args),
    /// Check scene files and list the models and their effects.
    #[command(subcommand)]
    Scene(SceneCmd),
    /// Completely inelastic ball on a vibrating plate: the layer's centre of mass.
    #[command(subcommand)]
    Ball(ball::Cmd),
    /// Event-driven MD of the layer: run scenes, resume runs, benchmarks.
    #[command(subcommand)]
    Edmd(edmd::Cmd),
    /// Cross-validate reduced models against the bundled EDMD reference runs;
    /// with no subcommand, every validation, one line each.
    Validate {
        /// Which validation (default: all of them).
        #[command(subcommand)]
        cmd: Option<validate::Cmd>,
        /// Without a subcommand: the numbers of every line as one JSON object
        /// (`ball.pass`, `ball.rows_passed`, …, in the order of the lines).
        #[arg(long)]
        json: bool,
    },
    /// Oscillon lattice: masses on springs, dispersion, melting, fits of peak tracks.
    #[command(subcommand)]
    Lattice(lattice::Cmd),
    /// Shallow-water-like layer: f/2 waves, neutral curve, wavelength law.
    #[command(subcommand)]
    Shallow(shallow::Cmd),
    /// Stochastic Swift–Hohenberg: pre-onset structure factors, patterns, spectrum fits.
    #[command(subcommand, name = "swift-hohenberg", visible_alias = "sh")]
    Sh(sh::Cmd),
    /// Work-precision: each model's error against wall time over its accuracy knobs.
    #[command(subcommand)]
    Cost(cost::Cmd),
    /// Shell completions on stdout, e.g.
    /// `shaken completions bash > ~/.local/share/bash-completion/completions/shaken`.
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Manual pages (roff) from the command-line definitions: with --out, one
    /// page per command (shaken.1, shaken-edmd-run.1, …) in that directory;
    /// without, the top page on stdout (`shaken man | man -l -`).
    Man {
        /// Directory for the pages of every command.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// Scene subcommands.
#[derive(Debug, Subcommand)]
pub enum SceneCmd {
    /// Validate a scene file without running it.
    Check {
        /// The scene file (TOML).
        file: PathBuf,
        #[command(flatten)]
        set: SetArgs,
        /// Print the effective scene's numbers (booleans as 0 or 1, by dotted
        /// key, in the file's order) as one JSON object `{"scene": …, "model":
        /// …, "numbers": {…}}` on stdout, and the summary on stderr, as `shaken
        /// run --json` does.
        #[arg(long)]
        json: bool,
    },
    /// List the models a scene can name, with the effects each has.
    Models,
    /// Print a scene of MODEL to start from (`shaken scene example ball > my.toml`).
    Example {
        /// The model, as a scene's `model` key names it.
        model: String,
    },
}

/// `--set KEY=VALUE`, for every command that reads a scene.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct SetArgs {
    /// Change a value of the scene before it is checked, as if the file said
    /// so: a dotted key and a TOML value, e.g. `--set drive.gamma=3.2`,
    /// `--set effects.friction.mu=0`, `--set 'layer.box=[100.0, 100.0]'`,
    /// `--set layer.sides=walls` (a bare word is a string). Missing tables
    /// are created; repeatable, later ones win. Errors name the --set.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_set)]
    pub set: Vec<Override>,
}

fn parse_set(s: &str) -> Result<Override, String> {
    s.parse()
}

impl SetArgs {
    /// Reads the scene at `path` with the overrides applied.
    pub fn read(&self, path: &Path) -> Result<SceneFile, SceneError> {
        SceneFile::read(path)?.with_overrides(&self.set)
    }
}

/// `--svg PATH`, for every command that draws a figure: the same figure as
/// SVG, beside its PNG or instead of it.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct SvgArg {
    /// The figure as SVG (vector graphics), with or without --png.
    #[arg(long, value_name = "PATH")]
    pub svg: Option<PathBuf>,
}

impl SvgArg {
    /// The figure's paths: the PNG if given, then the SVG if given.
    pub fn with(&self, png: Option<PathBuf>) -> Vec<PathBuf> {
        png.into_iter().chain(self.svg.clone()).collect()
    }

    /// The figure's paths, checked with the command's `other` outputs before
    /// any work: the PNG must not name an SVG file, the SVG must end in
    /// `.svg` ([`figure_kinds`]), and every path must be writable.
    pub fn checked(
        &self,
        png: Option<PathBuf>,
        other: &[Option<&Path>],
    ) -> std::io::Result<Vec<PathBuf>> {
        figure_kinds("--png", png.as_deref(), "--svg", self.svg.as_deref())?;
        let figures = self.with(png);
        shaken::output::check_output_files(
            figures
                .iter()
                .map(|p| Some(p.as_path()))
                .chain(other.iter().copied()),
        )?;
        Ok(figures)
    }
}

/// Checks that a figure's PNG path (given as the flag `png_flag`) does not
/// end in `.svg` and its SVG path (`svg_flag`) does: a figure is written in
/// the format its path names, so `--png x.svg` would write an SVG and
/// `--svg x` a PNG.
pub fn figure_kinds(
    png_flag: &str,
    png: Option<&Path>,
    svg_flag: &str,
    svg: Option<&Path>,
) -> std::io::Result<()> {
    let is_svg = |p: &Path| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    let bad = |msg: String| Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, msg));
    if let Some(p) = png.filter(|p| is_svg(p)) {
        return bad(format!(
            "`{png_flag} {}`: {png_flag} writes a PNG; give an SVG path to {svg_flag}",
            p.display()
        ));
    }
    if let Some(p) = svg.filter(|p| !is_svg(p)) {
        return bad(format!(
            "`{svg_flag} {}`: {svg_flag} writes an SVG, so its path must end in .svg",
            p.display()
        ));
    }
    Ok(())
}

/// Global flags every command sees.
#[derive(Debug, Clone, Copy)]
pub struct Global {
    /// Hide progress bars.
    pub quiet: bool,
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    let g = Global { quiet: cli.quiet };
    match cli.command {
        Command::Run {
            scenes,
            out,
            set,
            json,
        } => {
            // Check every scene before running any, so a typo in the last one does
            // not surface after minutes of work.
            let files = scenes
                .iter()
                .map(|s| set.read(s))
                .collect::<Result<Vec<_>, _>>()?;
            let ctx = RunContext {
                out_dir: out.clone(),
                quiet: g.quiet,
            };
            for f in &files {
                let job = registry::build(f)?;
                ctx.check_outputs(job.as_ref())
                    .with_context(|| format!("cannot write the outputs of {}", f.path.display()))?;
            }
            for f in &files {
                print_run(f, &run_scene(f, out.clone(), g.quiet)?, json)?;
            }
            Ok(())
        }
        Command::Sweep(args) => sweep::run(args, g),
        Command::Scene(SceneCmd::Check { file, set, json }) => {
            let scene = set.read(&file)?;
            let job = registry::build(&scene)?;
            if json {
                #[derive(serde::Serialize)]
                struct Record<'a> {
                    scene: String,
                    model: &'a str,
                    numbers: Numbers,
                }
                let record = Record {
                    scene: scene.file(),
                    model: registry::entry(&scene)?.name,
                    numbers: Numbers(shaken::scene::scalars(&scene.table)?),
                };
                eprintln!("{}", job.summary());
                println!("{}", serde_json::to_string(&record)?);
            } else {
                println!("{}: ok: {}", file.display(), job.summary());
            }
            Ok(())
        }
        Command::Scene(SceneCmd::Models) => {
            for m in MODELS {
                let effects = if m.effects.is_empty() {
                    "(none)".to_string()
                } else {
                    m.effects.join(", ")
                };
                println!(
                    "{:<16} {}\n{:<16} effects: {}",
                    m.name, m.about, "", effects
                );
            }
            Ok(())
        }
        Command::Scene(SceneCmd::Example { model }) => {
            let entry = MODELS.iter().find(|m| m.name == model).ok_or_else(|| {
                let names: Vec<&str> = MODELS.iter().map(|m| m.name).collect();
                anyhow::anyhow!("no model `{model}`: the models are {}", names.join(", "))
            })?;
            print!("{}", entry.example);
            Ok(())
        }
        Command::Completions { shell } => {
            let mut cmd = <Cli as clap::CommandFactory>::command();
            clap_complete::generate(shell, &mut cmd, "shaken", &mut std::io::stdout());
            Ok(())
        }
        Command::Man { out } => {
            let cmd = <Cli as clap::CommandFactory>::command();
            match out {
                Some(dir) => {
                    std::fs::create_dir_all(&dir)
                        .with_context(|| format!("creating {}", dir.display()))?;
                    clap_mangen::generate_to(cmd, &dir).with_context(|| {
                        format!("writing the manual pages into {}", dir.display())
                    })?;
                    eprintln!("wrote the manual pages into {}", dir.display());
                }
                None => clap_mangen::Man::new(cmd)
                    .render(&mut std::io::stdout())
                    .context("writing the manual page")?,
            }
            Ok(())
        }
        Command::Ball(cmd) => ball::run(cmd, g),
        Command::Lattice(cmd) => lattice::run(cmd, g),
        Command::Shallow(cmd) => shallow::run(cmd, g),
        Command::Sh(cmd) => sh::run(cmd, g),
        Command::Cost(cmd) => cost::run(cmd, g),
        Command::Edmd(cmd) => edmd::run(cmd, g),
        Command::Validate {
            cmd: Some(cmd),
            json: false,
        } => validate::run(cmd, g),
        Command::Validate {
            cmd: Some(_),
            json: true,
        } => anyhow::bail!(
            "give --json after the validation's name (`shaken validate ball --json`): each \
             validation has its own"
        ),
        Command::Validate { cmd: None, json } => validate::run_all(json),
    }
}

/// Prints a finished job's report: its lines on stdout, then `wrote <path>` for
/// each file on stderr (with every other command's "wrote" lines).
pub fn print_report(report: &RunReport) {
    for line in &report.lines {
        println!("{line}");
    }
    print_wrote(report);
}

/// `wrote <path>` on stderr for each file of a report.
pub fn print_wrote(report: &RunReport) {
    for f in &report.files {
        eprintln!("wrote {}", f.display());
    }
}

/// A finished job's summary numbers as one JSON object, in the order the job
/// reported them ([`Numbers`]).
pub fn numbers_json(report: &RunReport) -> Numbers {
    Numbers(report.numbers.clone())
}

/// Prints a finished job's report, as [`print_report`] or, with `json`, its
/// numbers ([`numbers_json`]) as one line on stdout and the "wrote" lines on
/// stderr: the `--json` of every command that runs a job.
pub fn print_report_as(report: &RunReport, json: bool) -> Result<()> {
    if json {
        println!("{}", serde_json::to_string(&numbers_json(report))?);
        print_wrote(report);
    } else {
        print_report(report);
    }
    Ok(())
}

/// Prints the report of a scene's run, as [`print_report`] or, with `json`,
/// as one JSON object `{"scene": …, "numbers": {…}}` on stdout (what
/// `shaken run --json` prints and `shaken sweep` reads).
pub fn print_run(file: &SceneFile, report: &RunReport, json: bool) -> Result<()> {
    #[derive(serde::Serialize)]
    struct Record {
        scene: String,
        numbers: Numbers,
    }
    if json {
        let record = Record {
            scene: file.file(),
            numbers: numbers_json(report),
        };
        println!("{}", serde_json::to_string(&record)?);
        print_wrote(report);
    } else {
        print_report(report);
    }
    Ok(())
}

/// Builds and runs a scene read from disk, its summary on stderr, and returns
/// its report; relative output paths resolve against `out_dir`.
/// `shaken COMMAND run SCENE`: runs a scene of `model` only (others are
/// refused, pointing to `shaken run`) and prints its report.
pub fn run_model_scene(
    model: &str,
    command: &str,
    scene: &Path,
    set: &SetArgs,
    out: PathBuf,
    json: bool,
    g: Global,
) -> Result<()> {
    let file = set.read(scene)?;
    let found = registry::entry(&file)?.name;
    if found != model {
        anyhow::bail!(
            "{}: model = \"{found}\"; `shaken {command} run` runs model = \"{model}\" scenes (use `shaken run` for others)",
            scene.display()
        );
    }
    print_run(&file, &run_scene(&file, out, g.quiet)?, json)
}

pub fn run_scene(file: &SceneFile, out_dir: PathBuf, quiet: bool) -> Result<RunReport> {
    let job = registry::build(file)?;
    let ctx = RunContext { out_dir, quiet };
    ctx.check_outputs(job.as_ref())
        .with_context(|| format!("cannot write the outputs of {}", file.path.display()))?;
    eprintln!("{}", job.summary());
    let report = job
        .run(&ctx)
        .map_err(|e| anyhow::anyhow!(e))
        .with_context(|| format!("running {}", file.path.display()))?;
    Ok(report)
}
