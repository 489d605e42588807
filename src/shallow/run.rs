//! The jobs of the shallow-layer model: a direct simulation (its loop:
//! advance one orbit period, hand it to the observers the scene asked for),
//! the neutral curve and the dispersion relation. The command line and the
//! scenes build the neutral and dispersion jobs through the same
//! constructors, which validate them.

use super::analysis::{self, MAX_POINTS, Wavelength};
use super::figures::{dispersion_figure, neutral_figure};
use super::linear::NeutralPoint;
use super::observe::{FieldsObserver, Period, SeriesObserver};
use super::scheme::Field;
use super::sim::{self, Layer};
use super::{Cycle, Numerics, ShallowError, ShallowParams, linear};
use crate::error::{ParamError, require, require_count};
use crate::observe::{Observer, Sink, sample_at_end};
use crate::output::{Csv, Progress, Provenance};
use crate::scene::{BoxError, Job, RunContext, RunReport};
use std::f64::consts::TAU;
use std::path::PathBuf;

/// How a caller names the keys in its error messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Keys {
    /// As the library and the command line name them (`depth`, `points`, …).
    Plain,
    /// As a scene file places them (`layer.depth`, `run.points`, …).
    Scene,
}

impl Keys {
    /// The name of `key` for this caller.
    pub fn name(self, key: &str) -> String {
        match (self, key) {
            (Keys::Scene, "depth" | "box" | "cells") => format!("layer.{key}"),
            (Keys::Scene, "cycles" | "points" | "k_max") => format!("run.{key}"),
            (Keys::Scene, "amplitude") => "effects.noise.amplitude".to_string(),
            _ => key.to_string(),
        }
    }
}

/// Checks the layer depth h/σ.
pub fn check_depth(depth: f64, keys: Keys) -> Result<(), ParamError> {
    require(
        &keys.name("depth"),
        depth,
        "0 < depth <= 1000 (grain diameters)",
        depth > 0.0 && depth <= 1000.0,
    )
}

fn provenance(what: &str, source: &str, p: &ShallowParams) -> Provenance {
    Provenance::new(what, source)
        .with("gamma", p.gamma)
        .with("f_star", p.f_star)
        .with("lateral", p.lateral)
        .with("viscosity", p.viscosity)
        .with("temperature", p.temperature)
        .with("mu", p.mu)
        .with("slip", p.slip)
        .with("impact_memory", p.impact_memory)
        .with("crate_version", env!("CARGO_PKG_VERSION"))
}

/// Direct simulation of the nonlinear model from noise (or from flat).
#[derive(Debug, Clone)]
pub struct SimulateJob {
    /// Model parameters.
    pub params: ShallowParams,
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

/// The friction effect as a summary names it.
fn friction(mu: f64) -> String {
    if mu > 0.0 {
        format!("friction μ = {mu}")
    } else {
        "friction off (smooth grains)".to_string()
    }
}

impl Job for SimulateJob {
    fn summary(&self) -> String {
        format!(
            "shallow layer: gamma = {}, f* = {}, {}, {} x {} cells on {} x {} h, {} cycles, noise {}",
            self.params.gamma,
            self.params.f_star,
            friction(self.params.mu),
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
        let periods = self.cycles.div_ceil(cycle.period_cycles);
        let mut series = self.csv.clone().map(|p| SeriesObserver::new(m0, p));
        let figures = [self.png.clone(), self.svg.clone()];
        let mut fields = (self.npz.is_some() || figures.iter().any(Option::is_some)).then(|| {
            FieldsObserver::new(
                periods - 1,
                self.params.gamma,
                self.params.f_star,
                self.npz.clone(),
                figures,
            )
        });
        let mut layer = Layer::new(cycle, field, self.numerics);
        let progress = Progress::new(periods, "periods", ctx.quiet);
        let mut previous = layer.field.clone();
        for interval in 0..periods {
            previous.clone_from(&layer.field);
            layer.advance_period();
            let view = Period {
                layer: &layer,
                previous: &previous,
            };
            if let Some(o) = series.as_mut() {
                sample_at_end(o, &view, interval)?;
            }
            if let Some(o) = fields.as_mut() {
                sample_at_end(o, &view, interval)?;
            }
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
        let rms = f.deviation_rms();
        if rms > 0.0 {
            let lam = sim::dominant_wavelength(f);
            report.lines.push(format!(
                "simulation after {} cycles: dominant lambda/h = {lam:.4} ({:.2} sigma), h in [{:.4}, {:.4}], rms {rms:.3e}, correlation with one period earlier {:.4}",
                layer.cycles_done,
                lam * self.depth,
                f.min_h(),
                f.max_h(),
                sim::correlation(&previous, f)
            ));
        } else {
            report.lines.push(format!(
                "simulation after {} cycles: the layer is exactly flat",
                layer.cycles_done
            ));
        }
        report.number("floquet_lambda_over_h", lam_lin);
        report.number("floquet_multiplier", mu.re);
        report.number("rms", rms);
        if rms > 0.0 {
            report.number("lambda_over_h", sim::dominant_wavelength(f));
        }
        report.number("mass_error", (f.mass() - m0) / m0);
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
        let sink = Sink {
            dir: &ctx.out_dir,
            suffix: "",
            provenance: &prov,
        };
        if let Some(o) = &series {
            report.files.extend(o.write(&sink)?);
        }
        if let Some(o) = &fields {
            report.files.extend(o.write(&sink)?);
        }
        Ok(report)
    }
}

/// The neutral curve at the scene's f*.
#[derive(Debug, Clone)]
pub struct NeutralJob {
    /// Model parameters (Γ unused).
    pub params: ShallowParams,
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
    /// The one way in: checks the parameters, the number of wavenumbers and
    /// the largest one (named in errors as `keys` says).
    pub fn new(
        params: ShallowParams,
        points: usize,
        k_max: f64,
        source: String,
        keys: Keys,
    ) -> Result<Self, ParamError> {
        params.validate()?;
        require_count(
            &keys.name("points"),
            points as u64,
            2,
            MAX_POINTS as u64,
            "",
        )?;
        require(
            &keys.name("k_max"),
            k_max,
            "0 < k_max <= 100",
            k_max > 0.0 && k_max <= 100.0,
        )?;
        Ok(Self {
            params,
            points,
            k_max,
            source,
            csv: None,
            png: None,
            svg: None,
        })
    }

    /// Computes the curve.
    pub fn curve(&self) -> Result<Vec<NeutralPoint>, ShallowError> {
        analysis::neutral(&self.params, self.k_max, self.points)
    }
}

impl Job for NeutralJob {
    fn summary(&self) -> String {
        format!(
            "shallow neutral curve at f* = {}, {}: {} wavenumbers up to k h = {}",
            self.params.f_star,
            friction(self.params.mu),
            self.points,
            self.k_max
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        crate::scene::given(&[&self.csv, &self.png, &self.svg])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        self.report(&self.curve()?, ctx)
    }
}

impl NeutralJob {
    /// The report of a computed `curve`: its minimum on the grid (numbers
    /// `gamma_c`, `lambda_c_over_h`, and a line), and the CSV and figures
    /// the job was given, written.
    pub fn report(&self, curve: &[NeutralPoint], ctx: &RunContext) -> Result<RunReport, BoxError> {
        let mut report = RunReport::default();
        if let Some(best) = curve
            .iter()
            .filter_map(|p| p.gamma_c.map(|g| (p, g)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
        {
            report.number("gamma_c", best.1);
            report.number("lambda_c_over_h", TAU / best.0.k);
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
            neutral_csv(curve).write(&path, &prov)?;
            report.files.push(path);
        }
        let fig = neutral_figure(curve, self.params.f_star, self.params.mu);
        ctx.save_figure(&fig, [&self.png, &self.svg], &mut report.files)?;
        Ok(report)
    }
}

/// The dispersion relation λ(f*) against the Umbanhowar–Swinney law.
#[derive(Debug, Clone)]
pub struct DispersionJob {
    /// Model parameters (f* replaced by each of `f_stars`).
    pub params: ShallowParams,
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

impl DispersionJob {
    /// The one way in: checks the parameters and the depth (named in errors
    /// as `keys` says); the sweep is over [`analysis::standard_f_stars`].
    pub fn new(
        params: ShallowParams,
        depth: f64,
        source: String,
        keys: Keys,
    ) -> Result<Self, ParamError> {
        params.validate()?;
        check_depth(depth, keys)?;
        Ok(Self {
            params,
            depth,
            f_stars: analysis::standard_f_stars(),
            source,
            csv: None,
            png: None,
            svg: None,
        })
    }

    /// The model's wavelength at each f* of the sweep.
    pub fn rows(&self) -> Result<Vec<Wavelength>, ShallowError> {
        analysis::dispersion(&self.params, &self.f_stars, self.depth)
    }
}

/// Table and summary lines of a dispersion sweep.
pub fn dispersion_table(rows: &[Wavelength]) -> (Csv, Vec<String>) {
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
    (csv, lines)
}

impl Job for DispersionJob {
    fn summary(&self) -> String {
        format!(
            "shallow dispersion relation at gamma = {}, {}: {} values of f* from {} to {}",
            self.params.gamma,
            friction(self.params.mu),
            self.f_stars.len(),
            self.f_stars.first().copied().unwrap_or(f64::NAN),
            self.f_stars.last().copied().unwrap_or(f64::NAN)
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        crate::scene::given(&[&self.csv, &self.png, &self.svg])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let rows = self.rows()?;
        let (csv, lines) = dispersion_table(&rows);
        let fig = dispersion_figure(&rows, self.params.gamma, self.params.mu);
        let mut report = RunReport {
            lines,
            ..RunReport::default()
        };
        report.number("rms_log_error", analysis::rms_log_error(&rows));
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

/// One Γ of a hysteresis sweep of the direct simulation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SweepPoint {
    /// Γ.
    pub gamma: f64,
    /// True on the leg of rising Γ.
    pub up: bool,
    /// Root-mean-square thickness deviation at take-off, averaged over the
    /// second half of the Γ's cycles (units h₀).
    pub rms: f64,
    /// Correlation of the thickness with one orbit period earlier at the end
    /// (−1: an f/2 standing wave on a period-1 orbit).
    pub correlation: f64,
}

/// Smallest rms counted as a pattern in a [`gamma_sweep`]: a thousand times
/// the noise floor it re-seeds at each Γ.
pub const PATTERN_RMS: f64 = 1e3 * SWEEP_NOISE;

/// Noise amplitude added to the thickness at each Γ of a [`gamma_sweep`]
/// (the model has no fluctuations of its own).
pub const SWEEP_NOISE: f64 = 1e-7;

/// Γ raised through `gammas` and lowered back, the direct simulation of a 1D
/// layer of `cells` cells on `lx` h₀ continuing at each Γ from the state the
/// one before left, `periods` orbit periods per Γ, with noise of amplitude
/// [`SWEEP_NOISE`] (PCG-64 stream `seed + i` at the i-th Γ) added at each Γ.
/// Each Γ's layer starts at its own take-off phase.
pub fn gamma_sweep(
    params: &ShallowParams,
    gammas: &[f64],
    lx: f64,
    cells: usize,
    periods: u64,
    seed: u64,
) -> Result<Vec<SweepPoint>, ShallowError> {
    let mut field = Field::flat(cells, 1, lx, 1.0);
    let legs = gammas
        .iter()
        .map(|&g| (g, true))
        .chain(gammas.iter().rev().skip(1).map(|&g| (g, false)));
    let mut out = Vec::new();
    for (i, (gamma, up)) in legs.enumerate() {
        let cycle = Cycle::new(&ShallowParams { gamma, ..*params })?;
        sim::add_noise(&mut field, SWEEP_NOISE, seed.wrapping_add(i as u64));
        let mut layer = Layer::new(cycle, field, Numerics::default());
        let (mut sum, mut n) = (0.0, 0);
        let mut previous = layer.field.clone();
        for p in 0..periods {
            previous.clone_from(&layer.field);
            layer.advance_period();
            if 2 * p >= periods {
                sum += layer.field.deviation_rms();
                n += 1;
            }
        }
        out.push(SweepPoint {
            gamma,
            up,
            rms: sum / n.max(1) as f64,
            correlation: sim::correlation(&previous, &layer.field),
        });
        field = layer.field;
    }
    Ok(out)
}

/// The onset of each leg of a [`gamma_sweep`]: on the way up the first Γ with
/// rms ≥ [`PATTERN_RMS`], on the way down the last (smallest) Γ still above
/// it; `None` for a leg that never (or, going down, always) shows a pattern.
pub fn sweep_onsets(points: &[SweepPoint]) -> (Option<f64>, Option<f64>) {
    let up = points
        .iter()
        .find(|p| p.up && p.rms >= PATTERN_RMS)
        .map(|p| p.gamma);
    let down = points
        .iter()
        .filter(|p| !p.up)
        .take_while(|p| p.rms >= PATTERN_RMS)
        .last()
        .map(|p| p.gamma);
    (up, down)
}
