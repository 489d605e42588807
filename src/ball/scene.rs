//! Scenes and jobs of the ball model: bifurcation diagrams, orbits, transitions.
//!
//! ```toml
//! model = "ball"
//! job = "bifurcation"          # or "orbit", "transitions", "map"
//!
//! [drive]
//! gamma_min = 1.0              # bifurcation, transitions
//! gamma_max = 11.0
//! # gamma = 3.0                # orbit
//!
//! [effects]
//! restitution = { e = 0.5 }    # absent: the completely inelastic ball, e = 0
//!
//! [run]
//! steps = 2000                 # bifurcation: Γ values
//! transient = 500              # flights discarded
//! impacts = 64                 # flights recorded (orbit: cycles drawn)
//! basins = { phases = 4, speeds = 3 }  # bifurcation, transitions: scan initial
//!                              # conditions, colour / report coexisting attractors
//!
//! [map]                        # map: the restitution axis (Γ from [drive], steps from [run])
//! e_min = 0.0
//! e_max = 0.9
//! e_steps = 46
//!
//! [accuracy]
//! root_tol = 1e-13             # landing angle tolerance, radians
//!
//! [output]
//! csv = "figures/ball-bifurcation.csv"
//! png = "figures/ball-bifurcation.png"
//! svg = "figures/ball-bifurcation.svg"
//! ```
//!
//! The one effect is finite restitution; an effect of another model (friction,
//! noise, …) is an error naming the effects the ball has.

use super::basins::{BasinOptions, Coexistence, coexistence};
use super::locate::locate;
use super::map::{MapJob, MapOptions};
use super::orbit::describe;
use super::orbit::{Attractor, SearchOptions, find_attractor};
use super::sim::{Ball, Tolerances};
use super::sweep::{CSV_COLUMNS, CSV_COLUMNS_BASINS, SweepOptions, diagram};
use super::transitions::{Transition, TransitionOptions, refine};
use super::{BallError, BallParams};
use crate::error::{ParamError, require, require_count, require_memory};
use crate::output::plot::{Figure, Marker, Series};
use crate::output::{Csv, Progress, Provenance};
use crate::scene::{BoxError, Job, ModelEntry, RunContext, RunReport, SceneError, SceneFile};
use serde::Deserialize;
use std::f64::consts::TAU;
use std::path::PathBuf;

/// The ball's entry in the scene registry.
pub const ENTRY: ModelEntry = ModelEntry {
    name: "ball",
    about: "completely inelastic (or bouncing) ball on a sinusoidally moving plate",
    effects: &["restitution"],
    build,
};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneSpec {
    #[serde(rename = "model")]
    _model: String,
    job: JobKind,
    #[serde(default)]
    drive: DriveSpec,
    #[serde(default)]
    effects: EffectsSpec,
    #[serde(default)]
    run: RunSpec,
    #[serde(default)]
    accuracy: AccuracySpec,
    #[serde(default)]
    output: OutputSpec,
    #[serde(default)]
    map: MapSpec,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapSpec {
    e_min: Option<f64>,
    e_max: Option<f64>,
    e_steps: Option<usize>,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum JobKind {
    Bifurcation,
    Orbit,
    Transitions,
    Map,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct DriveSpec {
    gamma: Option<f64>,
    gamma_min: Option<f64>,
    gamma_max: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct EffectsSpec {
    restitution: Option<RestitutionSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table like { e = 0.5 }")]
struct RestitutionSpec {
    e: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RunSpec {
    steps: Option<usize>,
    transient: Option<usize>,
    impacts: Option<usize>,
    basins: Option<BasinOptions>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct AccuracySpec {
    root_tol: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputSpec {
    csv: Option<PathBuf>,
    png: Option<PathBuf>,
    svg: Option<PathBuf>,
    json: Option<PathBuf>,
}

/// Checks a root tolerance.
pub fn check_root_tol(tol: f64) -> Result<(), ParamError> {
    require(
        "root_tol",
        tol,
        "1e-16 <= root_tol <= 1e-2 (radians)",
        (1e-16..=1e-2).contains(&tol),
    )
}

/// Bytes an orbit drawing holds per drive cycle: about 200 trajectory rows, each
/// three numbers, its CSV row (built, then rendered into the file's text) and
/// two figure points.
const ORBIT_BYTES_PER_CYCLE: f64 = 200.0 * (2.0 * 24.0 + 2.0 * 60.0 + 32.0);

/// Checks the number of cycles an orbit draws: what the trajectory will hold
/// first (refused above [`crate::error::MEMORY_LIMIT`] with the estimate), then
/// 1 to 100000 cycles.
pub fn check_orbit_cycles(cycles: usize) -> Result<(), ParamError> {
    require_memory(
        &format!("the trajectory of {cycles} cycles"),
        cycles as f64 * ORBIT_BYTES_PER_CYCLE,
        "draw fewer cycles",
    )?;
    require_count("cycles", cycles as u64, 1, 100_000, " (cycles drawn)")
}

fn build(file: &SceneFile) -> Result<Box<dyn Job>, SceneError> {
    let spec: SceneSpec = file.parse()?;
    let source = file.file();
    let e = spec.effects.restitution.map_or(0.0, |r| r.e);
    BallParams {
        gamma: 2.0,
        restitution: e,
    }
    .validate()
    .map_err(|p| file.param_error(p))?;
    let mut tol = Tolerances::default();
    if let Some(t) = spec.accuracy.root_tol {
        check_root_tol(t).map_err(|p| file.param_error(p))?;
        tol.root = t;
    }
    let missing = |key: &str, job: &str| {
        file.param_error(ParamError::Inconsistent(format!(
            "job `{job}` needs `drive.{key}`"
        )))
    };
    let out = spec.output;
    let job: Box<dyn Job> = match spec.job {
        JobKind::Bifurcation => {
            let d = SweepOptions::default();
            let sweep = SweepOptions {
                gamma_min: spec.drive.gamma_min.unwrap_or(d.gamma_min),
                gamma_max: spec.drive.gamma_max.unwrap_or(d.gamma_max),
                steps: spec.run.steps.unwrap_or(d.steps),
                transient: spec.run.transient.unwrap_or(d.transient),
                impacts: spec.run.impacts.unwrap_or(d.impacts),
                restitution: e,
                basins: spec.run.basins,
            };
            sweep.validate().map_err(|p| file.param_error(p))?;
            Box::new(BifurcationJob {
                sweep,
                tol,
                source,
                csv: out.csv,
                png: out.png,
                svg: out.svg,
            })
        }
        JobKind::Orbit => {
            let gamma = spec.drive.gamma.ok_or_else(|| missing("gamma", "orbit"))?;
            let params = BallParams {
                gamma,
                restitution: e,
            };
            params.validate_flying().map_err(|p| file.param_error(p))?;
            let cycles = spec.run.impacts.unwrap_or(6);
            check_orbit_cycles(cycles).map_err(|p| file.param_error(p))?;
            Box::new(OrbitJob {
                params,
                cycles,
                tol,
                source,
                basins: spec.run.basins,
                csv: out.csv,
                png: out.png,
                svg: out.svg,
            })
        }
        JobKind::Transitions => {
            let d = TransitionOptions::default();
            let opts = TransitionOptions {
                gamma_min: spec.drive.gamma_min.unwrap_or(d.gamma_min),
                gamma_max: spec.drive.gamma_max.unwrap_or(d.gamma_max),
                grid: spec.run.steps.unwrap_or(TransitionOptions::default_grid(e)),
                restitution: e,
                basins: spec.run.basins.unwrap_or(d.basins),
                ..d
            };
            opts.validate().map_err(|p| file.param_error(p))?;
            Box::new(TransitionsJob {
                opts,
                tol,
                source,
                coexistence: spec.run.basins.is_some(),
                json: out.json,
                csv: out.csv,
            })
        }
        JobKind::Map => {
            let d = MapOptions::default();
            let opts = MapOptions {
                gamma_min: spec.drive.gamma_min.unwrap_or(d.gamma_min),
                gamma_max: spec.drive.gamma_max.unwrap_or(d.gamma_max),
                gamma_steps: spec.run.steps.unwrap_or(d.gamma_steps),
                e_min: spec.map.e_min.unwrap_or(d.e_min),
                e_max: spec.map.e_max.unwrap_or(d.e_max),
                e_steps: spec.map.e_steps.unwrap_or(d.e_steps),
            };
            opts.validate().map_err(|p| file.param_error(p))?;
            Box::new(MapJob {
                opts,
                tol,
                source,
                csv: out.csv,
                png: out.png,
                svg: out.svg,
            })
        }
    };
    Ok(job)
}

/// A bifurcation diagram with its transitions marked.
#[derive(Debug, Clone)]
pub struct BifurcationJob {
    /// What to sweep.
    pub sweep: SweepOptions,
    /// Accuracy knobs.
    pub tol: Tolerances,
    /// Scene file or command line, for provenance.
    pub source: String,
    /// CSV output.
    pub csv: Option<PathBuf>,
    /// PNG output.
    pub png: Option<PathBuf>,
    /// SVG output.
    pub svg: Option<PathBuf>,
}

impl Job for BifurcationJob {
    fn summary(&self) -> String {
        format!(
            "ball bifurcation diagram: gamma {}..{} ({} values), e = {}, {} flights recorded after {}",
            self.sweep.gamma_min,
            self.sweep.gamma_max,
            self.sweep.steps,
            self.sweep.restitution,
            self.sweep.impacts,
            self.sweep.transient
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        crate::scene::given(&[&self.csv, &self.png, &self.svg])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let progress = Progress::new(self.sweep.steps as u64, "bifurcation", ctx.quiet);
        let d = diagram(&self.sweep, self.tol, &progress)?;
        progress.finish();
        // For e = 0 the same runs classify the attractors, and the transitions
        // between them are refined from there.
        let precision = TransitionOptions::default().precision;
        let transitions = refine(&d.gammas, &d.attractors, precision, self.tol);
        let samples = d.samples;
        let mut report = RunReport::default();
        report.lines.push(format!(
            "{} samples at {} values of gamma",
            samples.len(),
            self.sweep.steps
        ));
        if let Some(p) = &self.csv {
            let path = ctx.path(p);
            let csv = if self.sweep.basins.is_some() {
                let mut csv = Csv::new(&CSV_COLUMNS_BASINS);
                samples.iter().for_each(|s| csv.push(&s.row_basins()));
                csv
            } else {
                let mut csv = Csv::new(&CSV_COLUMNS);
                samples.iter().for_each(|s| csv.push(&s.row()));
                csv
            };
            let prov = Provenance::new(
                "ball bifurcation diagram: phases in cycles, velocities in units of A*omega",
                &self.source,
            )
            .with("restitution", self.sweep.restitution)
            .with("transient_flights", self.sweep.transient)
            .with("root_tol", self.tol.root);
            csv.write(&path, &prov)?;
            report.files.push(path);
        }
        let fig = bifurcation_figure(&samples, &transitions, &self.sweep);
        ctx.save_figure(&fig, [&self.png, &self.svg], &mut report.files)?;
        for t in &transitions {
            report
                .lines
                .push(format!("  {:<20} gamma = {:.10}", t.kind, t.gamma));
        }
        Ok(report)
    }
}

/// Flight time against Γ with the transitions as labelled vertical lines.
pub fn bifurcation_figure(
    samples: &[super::sweep::Sample],
    transitions: &[Transition],
    sweep: &SweepOptions,
) -> Figure {
    let mut fig = Figure::new(
        format!(
            "Inelastic ball (e = {}): flight time against plate acceleration",
            sweep.restitution
        ),
        "plate acceleration Γ = Aω²/g",
        "flight time / drive period",
    );
    fig.x_range = Some((sweep.gamma_min, sweep.gamma_max));
    fig.size = (1400, 800);
    // Coexisting attractors (a basin scan) are coloured apart by basin rank.
    let ranks = samples
        .iter()
        .map(|s| s.attractor)
        .max()
        .map_or(1, |m| m + 1);
    for rank in 0..ranks {
        let pts = samples
            .iter()
            .filter(|s| s.attractor == rank)
            .map(|s| (s.gamma, s.flight_periods))
            .collect();
        let series = if sweep.basins.is_some() {
            let label = match rank {
                0 => "largest basin".to_string(),
                r => format!("attractor {} by basin size", r + 1),
            };
            Series::dots(label, pts, [0, 5, 6, 7][rank.min(3)], 1)
        } else {
            Series::dots("flights", pts, 0, 1).unlabelled()
        };
        fig.push(series);
    }
    // The main sequence gets labelled lines; the many window edges inside the
    // chaotic bands get ticks along the bottom.
    let main = |t: &Transition| {
        matches!(
            t.kind,
            "whole_period_flight" | "period_doubling" | "soft_landing"
        ) && !transitions
            .iter()
            .any(|u| u.gamma < t.gamma && u.gamma > t.gamma - 0.05 && u.kind == "soft_landing")
    };
    for t in transitions {
        let (color, height, label) = if main(t) {
            let color = match t.kind {
                "period_doubling" => 1,
                "soft_landing" => 2,
                _ => 3,
            };
            (color, 1.0, format!("{} {:.4}", short(t.kind), t.gamma))
        } else {
            (4, 0.025, String::new())
        };
        fig.markers.push(Marker {
            x: t.gamma,
            label,
            color,
            height,
        });
    }
    fig
}

fn short(kind: &str) -> &str {
    match kind {
        "period_doubling" => "period doubling",
        "soft_landing" => "soft landing",
        "whole_period_flight" => "flight = n periods",
        other => other,
    }
}

/// Ball and plate trajectories over a few cycles after the transient.
#[derive(Debug, Clone)]
pub struct OrbitJob {
    /// Parameters.
    pub params: BallParams,
    /// Drive cycles drawn.
    pub cycles: usize,
    /// Accuracy knobs.
    pub tol: Tolerances,
    /// Provenance.
    pub source: String,
    /// Also list every attractor reached from this grid of initial conditions,
    /// with its basin fraction.
    pub basins: Option<BasinOptions>,
    /// CSV of the trajectory.
    pub csv: Option<PathBuf>,
    /// PNG figure.
    pub png: Option<PathBuf>,
    /// SVG figure.
    pub svg: Option<PathBuf>,
}

/// The sampled trajectory: (time in cycles, ball height, plate height) in units of A.
pub fn trajectory(
    params: BallParams,
    tol: Tolerances,
    transient: usize,
    cycles: usize,
) -> Result<Vec<[f64; 3]>, BallError> {
    let mut ball = Ball::new(params, tol)?;
    for _ in 0..transient {
        ball.next_flight()?;
    }
    let (c0, _) = ball.time();
    let t_end = cycles as f64;
    let per_cycle = 200usize;
    let mut rows = Vec::new();
    let mut t_done = 0.0f64;
    let g = 1.0 / params.gamma;
    while t_done < t_end {
        let resting_from = ball.time();
        let f = ball.next_flight()?;
        let to_t = |c: u64, th: f64| (c as f64 - c0 as f64) + th / TAU;
        // Rest on the plate before this take-off.
        let (t_rest, t_off) = (
            to_t(resting_from.0, resting_from.1),
            to_t(f.takeoff_cycle, f.takeoff_theta),
        );
        let mut t = t_rest.max(0.0);
        while t < t_off && t < t_end {
            let z = (t * TAU).sin();
            rows.push([t, z, z]);
            t += 1.0 / per_cycle as f64;
        }
        let v0 = f.takeoff_theta.cos() + f.launch_speed;
        let z0 = f.takeoff_theta.sin();
        let n = ((f.tau / TAU) * per_cycle as f64).ceil().max(2.0) as usize;
        for k in 0..=n {
            let s = f.tau * k as f64 / n as f64;
            let t = t_off + s / TAU;
            if t < 0.0 || t > t_end {
                continue;
            }
            rows.push([
                t,
                z0 + v0 * s - 0.5 * g * s * s,
                (f.takeoff_theta + s).sin(),
            ]);
        }
        t_done = to_t(f.landing_cycle, f.landing_theta);
    }
    Ok(rows)
}

impl Job for OrbitJob {
    fn summary(&self) -> String {
        format!(
            "ball orbit at gamma = {}, e = {}, {} cycles drawn",
            self.params.gamma, self.params.restitution, self.cycles
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        crate::scene::given(&[&self.csv, &self.png, &self.svg])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let attractor = find_attractor(self.params, self.tol, SearchOptions::default())?;
        let mut report = RunReport::default();
        report.lines.push(orbit_summary(&attractor));
        if let Some(b) = &self.basins {
            let found = super::basins::scan(self.params, self.tol, SearchOptions::default(), b)?;
            report.lines.push(format!(
                "attractors from rest and {} launches (basin fraction: attractor):",
                b.runs() - 1
            ));
            for basin in &found {
                report.lines.push(format!(
                    "  {:.3}: {}",
                    basin.fraction,
                    orbit_summary(&basin.attractor)
                ));
            }
        }
        let rows = trajectory(
            self.params,
            self.tol,
            SearchOptions::default().transient,
            self.cycles,
        )?;
        if let Some(p) = &self.csv {
            let path = ctx.path(p);
            let mut csv = Csv::new(&["time_cycles", "ball_z", "plate_z"]);
            rows.iter().for_each(|r| csv.push(r));
            csv.write(
                &path,
                &Provenance::new("ball and plate heights in units of A", &self.source)
                    .with("gamma", self.params.gamma),
            )?;
            report.files.push(path);
        }
        let fig = orbit_figure(self.params, &rows);
        ctx.save_figure(&fig, [&self.png, &self.svg], &mut report.files)?;
        Ok(report)
    }
}

/// One line describing an attractor: period, flights, rest and multiplier.
pub fn orbit_summary(a: &Attractor) -> String {
    match a {
        Attractor::Aperiodic(f) => format!(
            "no period up to {} flights (chaotic or very long cycle)",
            f.len() / 2 - 1
        ),
        Attractor::Periodic(o) if o.floquet.is_some() => {
            let shown: Vec<String> = o
                .flights
                .iter()
                .take(8)
                .map(|f| format!("{:.6}", f.periods()))
                .collect();
            let more = o.flights.len().saturating_sub(8);
            let more = if more > 0 {
                format!(", … {more} more")
            } else {
                String::new()
            };
            let m = o.floquet.unwrap_or_default();
            format!(
                "{}: period {} cycle(s), {} flight(s) of [{}{}] periods, rest on plate: {}, multipliers: {}, {} (largest modulus {:.6})",
                describe(a),
                o.period_cycles,
                o.flights.len(),
                shown.join(", "),
                more,
                if o.rests() {
                    "yes (complete chattering)"
                } else {
                    "no"
                },
                m[0],
                m[1],
                m[0].norm()
            )
        }
        Attractor::Periodic(o) => {
            let flights: Vec<String> = o
                .flights
                .iter()
                .map(|f| format!("{:.6}", f.periods()))
                .collect();
            let m = o
                .multiplier
                .map_or("undefined".to_string(), |m| format!("{m:.6}"));
            format!(
                "{}: period {} cycle(s), {} flight(s) of [{}] periods, rest on plate: {}, multiplier: {}",
                describe(a),
                o.period_cycles,
                o.flights.len(),
                flights.join(", "),
                if o.rests() { "yes" } else { "no" },
                m
            )
        }
    }
}

/// The seed's trajectory figure: plate sine, ball flights, and the height where
/// the plate's acceleration is −g.
pub fn orbit_figure(params: BallParams, rows: &[[f64; 3]]) -> Figure {
    let mut fig = Figure::new(
        format!(
            "Ball on a plate at Γ = {} (e = {})",
            params.gamma, params.restitution
        ),
        "time / drive period",
        "height / A",
    );
    fig.push(Series::line(
        "plate",
        rows.iter().map(|r| (r[0], r[2])).collect(),
        0,
    ));
    fig.push(Series::line(
        "ball",
        rows.iter().map(|r| (r[0], r[1])).collect(),
        1,
    ));
    let (t0, t1) = (
        rows.first().map_or(0.0, |r| r[0]),
        rows.last().map_or(1.0, |r| r[0]),
    );
    let z = 1.0 / params.gamma;
    fig.push(Series::line(
        "plate acceleration = -g",
        vec![(t0, z), (t1, z)],
        2,
    ));
    fig
}

/// Located transitions written as JSON and/or CSV.
#[derive(Debug, Clone)]
pub struct TransitionsJob {
    /// Range and precision.
    pub opts: TransitionOptions,
    /// Accuracy knobs.
    pub tol: Tolerances,
    /// Provenance.
    pub source: String,
    /// Also report the Γ ranges where attractors coexist (a basin scan).
    pub coexistence: bool,
    /// JSON output.
    pub json: Option<PathBuf>,
    /// CSV output.
    pub csv: Option<PathBuf>,
}

/// Located transitions and, if asked for, the coexistence ranges.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TransitionsReport {
    /// The transitions, sorted by Γ.
    pub transitions: Vec<Transition>,
    /// Γ ranges of the grid where two or more attractors were found.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coexistence: Option<Vec<Coexistence>>,
}

impl TransitionsReport {
    /// JSON: the array of transitions alone, or with a basin scan an object
    /// `{transitions, coexistence}`.
    pub fn to_json(&self) -> serde_json::Result<String> {
        if self.coexistence.is_some() {
            serde_json::to_string_pretty(self)
        } else {
            serde_json::to_string_pretty(&self.transitions)
        }
    }

    /// The readable table, then the coexistence ranges if scanned.
    pub fn lines(&self) -> Vec<String> {
        let mut lines = transitions_table(&self.transitions);
        if let Some(c) = &self.coexistence {
            lines.extend(super::basins::coexistence_table(c));
        }
        lines
    }
}

impl TransitionsJob {
    /// Locates the transitions (and the coexistence ranges if asked for).
    pub fn locate(&self, quiet: bool) -> Result<TransitionsReport, BallError> {
        let progress = Progress::new(self.opts.grid as u64, "transitions", quiet);
        if self.opts.restitution > 0.0 {
            let found = super::bouncing::locate(&self.opts, self.tol, &progress)?;
            progress.finish();
            return Ok(TransitionsReport {
                coexistence: self
                    .coexistence
                    .then(|| coexistence(&found.gammas, &found.scans)),
                transitions: found.transitions,
            });
        }
        let transitions = locate(&self.opts, self.tol, &progress);
        progress.finish();
        let transitions = transitions?;
        let coexistence = if self.coexistence {
            let progress = Progress::new(self.opts.grid as u64, "basins", quiet);
            let (gammas, scans) = super::bouncing::scan_grid(&self.opts, self.tol, &progress)?;
            progress.finish();
            Some(coexistence(&gammas, &scans))
        } else {
            None
        };
        Ok(TransitionsReport {
            transitions,
            coexistence,
        })
    }
}

impl Job for TransitionsJob {
    fn summary(&self) -> String {
        format!(
            "ball transitions for gamma in {}..{}{}",
            self.opts.gamma_min,
            self.opts.gamma_max,
            if self.opts.restitution > 0.0 {
                format!(", e = {}", self.opts.restitution)
            } else {
                String::new()
            }
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        crate::scene::given(&[&self.json, &self.csv])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let all = self.locate(ctx.quiet)?;
        let mut report = RunReport::default();
        report.lines.extend(all.lines());
        if let Some(p) = &self.json {
            let path = ctx.path(p);
            crate::output::write_atomic(&path, all.to_json()?.as_bytes())?;
            report.files.push(path);
        }
        let found = all.transitions;
        if let Some(p) = &self.csv {
            let path = ctx.path(p);
            let mut csv = Csv::new(&["kind", "gamma", "below", "above"]);
            for t in &found {
                csv.push_fields(&[
                    t.kind.to_string(),
                    format!("{}", t.gamma),
                    t.below.clone(),
                    t.above.clone(),
                ]);
            }
            csv.write(
                &path,
                &Provenance::new(
                    format!("ball transitions (e = {})", self.opts.restitution),
                    &self.source,
                ),
            )?;
            report.files.push(path);
        }
        Ok(report)
    }
}

/// A readable table of transitions.
pub fn transitions_table(found: &[Transition]) -> Vec<String> {
    let mut lines = vec![format!(
        "{:<20} {:>16}  {:<22} {:<22}",
        "kind", "gamma", "below", "above"
    )];
    for t in found {
        lines.push(format!(
            "{:<20} {:>16.10}  {:<22} {:<22}",
            t.kind, t.gamma, t.below, t.above
        ));
    }
    lines
}
