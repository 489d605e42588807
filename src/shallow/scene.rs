//! Scene files of the shallow-layer model (`model = "shallow"`).
//!
//! ```toml
//! model = "shallow"
//! job = "simulate"                 # or "neutral", "dispersion"
//! [drive]    gamma = 3.0, f_star = 0.44
//! [layer]    depth = 5.42, box = [60.0, 60.0], cells = [192, 192]   # box in units of h
//! [params]   lateral = 1.0, viscosity = 0.1, temperature = 0.02, friction = 2.0, impact_memory = 0.0
//! [effects]  noise = { amplitude = 1e-3 }   # simulate: initial noise (absent: a flat layer)
//! [run]      cycles = 40, seed = 7
//! [accuracy] cfl = 0.4, min_steps = 200
//! [output]   csv = "...", npz = "...", png = "..."
//! ```
//!
//! `neutral` writes the neutral curve Γc(k) at the scene's f*; `dispersion`
//! writes λ(f*) at the scene's Γ for f* = 0.2 … 0.8 against Umbanhowar–Swinney.

use super::analysis::MAX_POINTS;
use super::analysis::{self, Wavelength};
use super::linear::NeutralPoint;
use super::scheme::Field;
use super::sim::{self, Layer, Numerics};
use super::{Cycle, Params, linear};
use crate::error::{ParamError, require, require_at_least, require_count};
use crate::output::npy::{NpyArray, NpyData, write_npz};
use crate::output::plot::{ColorMap, Figure, Heatmap, Series};
use crate::output::{Csv, Progress, Provenance};
use crate::scene::{BoxError, Job, ModelEntry, RunContext, RunReport, SceneError, SceneFile};
use serde::Deserialize;
use std::f64::consts::TAU;
use std::path::PathBuf;

/// The shallow model's entry in the scene registry.
pub const ENTRY: ModelEntry = ModelEntry {
    name: "shallow",
    about: "shallow-water-like layer driven by impacts: f/2 waves, neutral curve, wavelength law",
    effects: &["noise"],
    build,
};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneSpec {
    #[serde(rename = "model")]
    _model: String,
    job: JobKind,
    drive: DriveSpec,
    #[serde(default)]
    layer: LayerSpec,
    #[serde(default)]
    params: ModelSpec,
    #[serde(default)]
    effects: EffectsSpec,
    #[serde(default)]
    run: RunSpec,
    #[serde(default)]
    accuracy: AccuracySpec,
    #[serde(default)]
    output: OutputSpec,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum JobKind {
    Simulate,
    Neutral,
    Dispersion,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DriveSpec {
    gamma: f64,
    f_star: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LayerSpec {
    #[serde(default = "default_depth")]
    depth: f64,
    #[serde(rename = "box", default = "default_box")]
    size: Vec<f64>,
    #[serde(default = "default_cells")]
    cells: Vec<usize>,
}

fn default_depth() -> f64 {
    5.42
}
fn default_box() -> Vec<f64> {
    vec![40.0, 40.0]
}
fn default_cells() -> Vec<usize> {
    vec![128, 128]
}

impl Default for LayerSpec {
    fn default() -> Self {
        LayerSpec {
            depth: default_depth(),
            size: default_box(),
            cells: default_cells(),
        }
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelSpec {
    lateral: Option<f64>,
    viscosity: Option<f64>,
    temperature: Option<f64>,
    friction: Option<f64>,
    impact_memory: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct EffectsSpec {
    noise: Option<NoiseSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table like { amplitude = 0.01 }")]
struct NoiseSpec {
    amplitude: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RunSpec {
    cycles: Option<u64>,
    seed: Option<u64>,
    points: Option<usize>,
    k_max: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct AccuracySpec {
    cfl: Option<f64>,
    min_steps: Option<usize>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputSpec {
    csv: Option<PathBuf>,
    npz: Option<PathBuf>,
    png: Option<PathBuf>,
    svg: Option<PathBuf>,
}

/// Checks the numerics knobs.
pub fn check_numerics(n: &Numerics) -> Result<(), ParamError> {
    require("cfl", n.cfl, "0 < cfl <= 0.5", n.cfl > 0.0 && n.cfl <= 0.5)?;
    require_count(
        "min_steps",
        n.min_steps as u64,
        10,
        1_000_000,
        " steps per cycle",
    )
}

fn build(file: &SceneFile) -> Result<Box<dyn Job>, SceneError> {
    let spec: SceneSpec = file.parse()?;
    let err = |p: ParamError| file.param_error(p);
    let d = Params::default();
    let m = &spec.params;
    let params = Params {
        gamma: spec.drive.gamma,
        f_star: spec.drive.f_star,
        lateral: m.lateral.unwrap_or(d.lateral),
        viscosity: m.viscosity.unwrap_or(d.viscosity),
        temperature: m.temperature.unwrap_or(d.temperature),
        friction: m.friction.unwrap_or(d.friction),
        impact_memory: m.impact_memory.unwrap_or(d.impact_memory),
    };
    params.validate().map_err(err)?;
    let depth = spec.layer.depth;
    require(
        "layer.depth",
        depth,
        "0 < depth <= 1000 (grain diameters)",
        depth > 0.0 && depth <= 1000.0,
    )
    .map_err(err)?;
    let source = file.file();
    let out = spec.output;
    let job: Box<dyn Job> = match spec.job {
        JobKind::Simulate => {
            let l = &spec.layer;
            if l.size.is_empty() || l.size.len() > 2 || l.cells.len() != l.size.len() {
                return Err(err(ParamError::Inconsistent(format!(
                    "`layer.box` ({} values) and `layer.cells` ({} values) must both have 1 (1D) or 2 (2D) entries",
                    l.size.len(),
                    l.cells.len()
                ))));
            }
            for &s in &l.size {
                require(
                    "layer.box",
                    s,
                    "0 < box <= 10000 (units of h)",
                    s > 0.0 && s <= 1e4,
                )
                .map_err(err)?;
            }
            for &c in &l.cells {
                require_at_least("layer.cells", c as u64, 8).map_err(err)?;
                require("layer.cells", c as f64, "cells <= 4096", c <= 4096).map_err(err)?;
            }
            let dn = Numerics::default();
            let numerics = Numerics {
                cfl: spec.accuracy.cfl.unwrap_or(dn.cfl),
                min_steps: spec.accuracy.min_steps.unwrap_or(dn.min_steps),
            };
            check_numerics(&numerics).map_err(err)?;
            let noise = spec.effects.noise.map(|n| n.amplitude);
            if let Some(a) = noise {
                require(
                    "effects.noise.amplitude",
                    a,
                    "0 < amplitude < 0.5",
                    a > 0.0 && a < 0.5,
                )
                .map_err(err)?;
            }
            let cycles = spec.run.cycles.unwrap_or(40);
            require_count("run.cycles", cycles, 2, 1_000_000, "").map_err(err)?;
            let (nx, ny) = (l.cells[0], *l.cells.get(1).unwrap_or(&1));
            let (lx, ly) = (l.size[0], *l.size.get(1).unwrap_or(&1.0));
            Box::new(SimulateJob {
                params,
                depth,
                nx,
                ny,
                lx,
                ly,
                noise,
                seed: spec.run.seed.unwrap_or(1),
                cycles,
                numerics,
                source,
                csv: out.csv,
                npz: out.npz,
                png: out.png,
                svg: out.svg,
            })
        }
        JobKind::Neutral => {
            let points = spec.run.points.unwrap_or(120);
            let k_max = spec.run.k_max.unwrap_or(8.0);
            require_count("run.points", points as u64, 2, MAX_POINTS as u64, "").map_err(err)?;
            require(
                "run.k_max",
                k_max,
                "0 < k_max <= 100",
                k_max > 0.0 && k_max <= 100.0,
            )
            .map_err(err)?;
            Box::new(NeutralJob {
                params,
                points,
                k_max,
                source,
                csv: out.csv,
                png: out.png,
                svg: out.svg,
            })
        }
        JobKind::Dispersion => Box::new(DispersionJob {
            params,
            depth,
            f_stars: analysis::standard_f_stars(),
            source,
            csv: out.csv,
            png: out.png,
            svg: out.svg,
        }),
    };
    Ok(job)
}

fn provenance(what: &str, source: &str, p: &Params) -> Provenance {
    Provenance::new(what, source)
        .with("gamma", p.gamma)
        .with("f_star", p.f_star)
        .with("lateral", p.lateral)
        .with("viscosity", p.viscosity)
        .with("temperature", p.temperature)
        .with("friction", p.friction)
        .with("impact_memory", p.impact_memory)
        .with("crate_version", env!("CARGO_PKG_VERSION"))
}

/// Direct simulation of the nonlinear model from noise (or from flat).
#[derive(Debug, Clone)]
pub struct SimulateJob {
    /// Model parameters.
    pub params: Params,
    /// Depth h/σ (for λ in grain diameters).
    pub depth: f64,
    /// Cells in x.
    pub nx: usize,
    /// Cells in y (1: a 1D layer).
    pub ny: usize,
    /// Box length in x, units of h.
    pub lx: f64,
    /// Box length in y, units of h.
    pub ly: f64,
    /// Initial noise amplitude, if the effect is on.
    pub noise: Option<f64>,
    /// Seed of the noise.
    pub seed: u64,
    /// Drive cycles to run (rounded up to whole orbit periods).
    pub cycles: u64,
    /// Accuracy knobs.
    pub numerics: Numerics,
    /// Scene file or command line, for provenance.
    pub source: String,
    /// Per-period observables.
    pub csv: Option<PathBuf>,
    /// Final field and the one a period earlier.
    pub npz: Option<PathBuf>,
    /// Figure of the final field.
    pub png: Option<PathBuf>,
    /// The same as SVG.
    pub svg: Option<PathBuf>,
}

/// Columns of the simulation CSV.
pub const SIM_COLUMNS: [&str; 7] = [
    "cycle",
    "mass_rel_error",
    "h_min",
    "h_max",
    "h_rms",
    "dominant_lambda_over_h",
    "correlation_with_previous",
];

impl Job for SimulateJob {
    fn summary(&self) -> String {
        format!(
            "shallow layer: gamma = {}, f* = {}, {} x {} cells on {} x {} h, {} cycles, noise {}",
            self.params.gamma,
            self.params.f_star,
            self.nx,
            self.ny,
            self.lx,
            self.ly,
            self.cycles,
            self.noise
                .map_or("off".to_string(), |a| format!("{a} (seed {})", self.seed))
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        crate::scene::given(&[&self.csv, &self.npz, &self.png, &self.svg])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let cycle = Cycle::new(&self.params)?;
        let (k_lin, mu) = linear::most_unstable(&cycle, analysis::K_MAX);
        let mut field = Field::flat(self.nx, self.ny, self.lx, self.ly);
        if let Some(a) = self.noise {
            sim::add_noise(&mut field, a, self.seed);
        }
        let m0 = field.mass();
        let period = cycle.period_cycles;
        let periods = self.cycles.div_ceil(period);
        let mut layer = Layer::new(cycle, field, self.numerics);
        let progress = Progress::new(periods, "periods", ctx.quiet);
        let mut csv = Csv::new(&SIM_COLUMNS);
        let mut previous = layer.field.clone();
        for _ in 0..periods {
            previous.clone_from(&layer.field);
            layer.advance_period();
            let f = &layer.field;
            let rms =
                (f.h.iter().map(|h| (h - 1.0) * (h - 1.0)).sum::<f64>() / f.h.len() as f64).sqrt();
            csv.push(&[
                layer.cycles_done as f64,
                (f.mass() - m0) / m0,
                f.min_h(),
                f.h.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                rms,
                if rms > 0.0 {
                    sim::dominant_wavelength(f)
                } else {
                    f64::NAN
                },
                if rms > 0.0 {
                    sim::correlation(&previous, f)
                } else {
                    f64::NAN
                },
            ]);
            progress.inc(1);
        }
        progress.finish();
        let f = &layer.field;
        let mut report = RunReport::default();
        let lam_lin = TAU / k_lin;
        report.lines.push(format!(
            "Floquet: fastest mode lambda/h = {lam_lin:.4} ({:.2} sigma), multiplier {:.4} per {} cycle(s), pattern period {}",
            lam_lin * self.depth,
            mu.re,
            mu.period,
            linear::describe_pattern_period(mu.pattern_period())
        ));
        let rms =
            (f.h.iter().map(|h| (h - 1.0) * (h - 1.0)).sum::<f64>() / f.h.len() as f64).sqrt();
        if rms > 0.0 {
            let lam = sim::dominant_wavelength(f);
            report.lines.push(format!(
                "simulation after {} cycles: dominant lambda/h = {lam:.4} ({:.2} sigma), h in [{:.4}, {:.4}], rms {rms:.3e}, correlation with one period earlier {:.4}",
                layer.cycles_done,
                lam * self.depth,
                f.min_h(),
                f.h.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                sim::correlation(&previous, f)
            ));
        } else {
            report.lines.push(format!(
                "simulation after {} cycles: the layer is exactly flat",
                layer.cycles_done
            ));
        }
        report.lines.push(format!(
            "mass relative error {:.3e}, smallest depth seen {:.3e}, {} time steps",
            (f.mass() - m0) / m0,
            layer.min_h_seen,
            layer.steps
        ));
        let mut prov = provenance(
            "shallow layer simulation: lengths in h, time in drive cycles",
            &self.source,
            &self.params,
        )
        .with("cells", format!("{}x{}", self.nx, self.ny))
        .with("box", format!("{}x{}", self.lx, self.ly))
        .with("cfl", self.numerics.cfl)
        .with("min_steps", self.numerics.min_steps);
        if let Some(a) = self.noise {
            prov = prov.seed(self.seed).with("noise", a);
        }
        if let Some(p) = &self.csv {
            let path = ctx.path(p);
            csv.write(&path, &prov)?;
            report.files.push(path);
        }
        if let Some(p) = &self.npz {
            let path = ctx.path(p);
            let shape = [self.ny, self.nx];
            write_npz(
                &path,
                &[
                    NpyArray {
                        name: "h",
                        shape: &shape,
                        data: NpyData::F64(&f.h),
                    },
                    NpyArray {
                        name: "h_previous_period",
                        shape: &shape,
                        data: NpyData::F64(&previous.h),
                    },
                    NpyArray {
                        name: "hu",
                        shape: &shape,
                        data: NpyData::F64(&f.mx),
                    },
                    NpyArray {
                        name: "hv",
                        shape: &shape,
                        data: NpyData::F64(&f.my),
                    },
                ],
            )?;
            report.files.push(path);
        }
        for p in [&self.png, &self.svg].into_iter().flatten() {
            let path = ctx.path(p);
            if self.ny > 1 {
                Heatmap {
                    title: format!(
                        "Layer thickness h/h0 after {} cycles (Γ = {}, f* = {})",
                        layer.cycles_done, self.params.gamma, self.params.f_star
                    ),
                    values: f.h.clone(),
                    nx: self.nx,
                    ny: self.ny,
                    colormap: ColorMap::Sequential,
                    scale: (768 / self.nx.max(self.ny)).max(1) as u32,
                }
                .save(&path)?;
            } else {
                let xs = |fl: &Field| {
                    fl.h.iter()
                        .enumerate()
                        .map(|(i, &h)| ((i as f64 + 0.5) * fl.dx, h))
                        .collect::<Vec<_>>()
                };
                let mut fig = Figure::new(
                    format!(
                        "Layer thickness, two successive periods (Γ = {}, f* = {})",
                        self.params.gamma, self.params.f_star
                    ),
                    "x / h",
                    "h / h0",
                );
                fig.push(Series::line(
                    format!("cycle {}", layer.cycles_done - period),
                    xs(&previous),
                    0,
                ));
                fig.push(Series::line(
                    format!("cycle {}", layer.cycles_done),
                    xs(f),
                    1,
                ));
                fig.save(&path)?;
            }
            report.files.push(path);
        }
        Ok(report)
    }
}

/// The neutral curve at the scene's f*.
#[derive(Debug, Clone)]
pub struct NeutralJob {
    /// Model parameters (Γ unused).
    pub params: Params,
    /// Wavenumbers on the curve.
    pub points: usize,
    /// Largest wavenumber, units 1/h.
    pub k_max: f64,
    /// Scene file or command line, for provenance.
    pub source: String,
    /// CSV output: k, lambda_over_h, gamma_c, subharmonic.
    pub csv: Option<PathBuf>,
    /// PNG figure.
    pub png: Option<PathBuf>,
    /// SVG figure.
    pub svg: Option<PathBuf>,
}

/// Figure of a neutral curve, Γc against λ/h.
pub fn neutral_figure(curve: &[NeutralPoint], f_star: f64) -> Figure {
    let mut fig = Figure::new(
        format!("Shallow-layer model: neutral curve at f* = {f_star}"),
        "wavelength λ / h",
        "Γc (onset of the mode)",
    );
    let pts: Vec<(f64, f64)> = curve
        .iter()
        .filter_map(|p| p.gamma_c.map(|g| (TAU / p.k, g)))
        .collect();
    fig.push(Series::line("Γc(λ), Floquet multiplier −1", pts, 0).with_dots(2));
    fig
}

/// CSV of a neutral curve.
pub fn neutral_csv(curve: &[NeutralPoint]) -> Csv {
    let mut csv = Csv::new(&["k", "lambda_over_h", "gamma_c", "subharmonic"]);
    for p in curve {
        csv.push(&[
            p.k,
            TAU / p.k,
            p.gamma_c.unwrap_or(f64::NAN),
            if p.subharmonic { 1.0 } else { 0.0 },
        ]);
    }
    csv
}

impl NeutralJob {
    /// Computes the curve.
    pub fn curve(&self) -> Result<Vec<NeutralPoint>, BoxError> {
        Ok(analysis::neutral(&self.params, self.k_max, self.points)?)
    }
}

impl Job for NeutralJob {
    fn summary(&self) -> String {
        format!(
            "shallow neutral curve at f* = {}: {} wavenumbers up to k h = {}",
            self.params.f_star, self.points, self.k_max
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        crate::scene::given(&[&self.csv, &self.png, &self.svg])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let curve = self.curve()?;
        let mut report = RunReport::default();
        if let Some(best) = curve
            .iter()
            .filter_map(|p| p.gamma_c.map(|g| (p, g)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
        {
            report.lines.push(format!(
                "minimum on the grid: gamma_c = {:.4} at lambda/h = {:.4} (subharmonic: {})",
                best.1,
                TAU / best.0.k,
                best.0.subharmonic
            ));
        }
        let prov = provenance(
            "shallow neutral curve: k in 1/h",
            &self.source,
            &self.params,
        );
        if let Some(p) = &self.csv {
            let path = ctx.path(p);
            neutral_csv(&curve).write(&path, &prov)?;
            report.files.push(path);
        }
        let fig = neutral_figure(&curve, self.params.f_star);
        ctx.save_figure(&fig, [&self.png, &self.svg], &mut report.files)?;
        Ok(report)
    }
}

/// The dispersion relation λ(f*) against the Umbanhowar–Swinney law.
#[derive(Debug, Clone)]
pub struct DispersionJob {
    /// Model parameters (f* replaced by each of `f_stars`).
    pub params: Params,
    /// Depth h/σ.
    pub depth: f64,
    /// The f* values.
    pub f_stars: Vec<f64>,
    /// Scene file or command line, for provenance.
    pub source: String,
    /// CSV output.
    pub csv: Option<PathBuf>,
    /// PNG figure.
    pub png: Option<PathBuf>,
    /// SVG figure.
    pub svg: Option<PathBuf>,
}

/// Columns of the dispersion CSV.
pub const DISPERSION_COLUMNS: [&str; 6] = [
    "f_star",
    "lambda_over_h",
    "law_lambda_over_h",
    "growth_per_cycle",
    "gamma_c",
    "lambda_c_over_h",
];

/// Table, figure and summary of a dispersion sweep.
pub fn dispersion_outputs(rows: &[Wavelength], gamma: f64) -> (Csv, Figure, Vec<String>) {
    let mut csv = Csv::new(&DISPERSION_COLUMNS);
    let mut lines = vec![format!(
        "{:>6} {:>12} {:>12} {:>10} {:>9} {:>12}",
        "f*", "lambda/h", "law", "growth", "gamma_c", "lambda_c/h"
    )];
    for r in rows {
        csv.push(&[
            r.f_star,
            r.lambda_over_h,
            r.law_lambda_over_h,
            r.growth_per_cycle,
            r.gamma_c,
            r.lambda_c_over_h,
        ]);
        lines.push(format!(
            "{:>6.3} {:>12.4} {:>12.4} {:>10.4} {:>9.4} {:>12.4}",
            r.f_star,
            r.lambda_over_h,
            r.law_lambda_over_h,
            r.growth_per_cycle,
            r.gamma_c,
            r.lambda_c_over_h
        ));
    }
    lines.push(format!(
        "rms of ln(lambda/law) = {:.4}",
        analysis::rms_log_error(rows)
    ));
    let mut fig = Figure::new(
        format!("Shallow-layer model: selected wavelength against f* (Γ = {gamma})"),
        "f* = f sqrt(h/g)",
        "λ / h",
    );
    let fine: Vec<(f64, f64)> = (0..=60)
        .map(|i| {
            let f = 0.2 + 0.01 * i as f64;
            (f, analysis::law_lambda_over_h(f))
        })
        .collect();
    fig.push(Series::line(
        "Umbanhowar & Swinney: 1 + 1.1 f*^-1.32",
        fine,
        0,
    ));
    fig.push(
        Series::line(
            format!("model, fastest mode at Γ = {gamma}"),
            rows.iter()
                .filter(|r| r.lambda_over_h.is_finite())
                .map(|r| (r.f_star, r.lambda_over_h))
                .collect(),
            1,
        )
        .with_dots(4),
    );
    fig.push(
        Series::line(
            "model, critical mode at onset",
            rows.iter()
                .filter(|r| r.lambda_c_over_h.is_finite())
                .map(|r| (r.f_star, r.lambda_c_over_h))
                .collect(),
            2,
        )
        .with_dots(3),
    );
    (csv, fig, lines)
}

impl Job for DispersionJob {
    fn summary(&self) -> String {
        format!(
            "shallow dispersion relation at gamma = {}: {} values of f* from {} to {}",
            self.params.gamma,
            self.f_stars.len(),
            self.f_stars.first().copied().unwrap_or(f64::NAN),
            self.f_stars.last().copied().unwrap_or(f64::NAN)
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        crate::scene::given(&[&self.csv, &self.png, &self.svg])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let rows = analysis::dispersion(&self.params, &self.f_stars, self.depth)?;
        let (csv, fig, lines) = dispersion_outputs(&rows, self.params.gamma);
        let mut report = RunReport {
            lines,
            ..RunReport::default()
        };
        let prov = provenance(
            "shallow dispersion relation: lambda in units of h",
            &self.source,
            &self.params,
        )
        .with("depth_sigma", self.depth);
        if let Some(p) = &self.csv {
            let path = ctx.path(p);
            csv.write(&path, &prov)?;
            report.files.push(path);
        }
        ctx.save_figure(&fig, [&self.png, &self.svg], &mut report.files)?;
        Ok(report)
    }
}
