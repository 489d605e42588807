//! Scenes of the Swift–Hohenberg model.
//!
//! ```toml
//! model = "swift-hohenberg"
//!
//! [params]
//! epsilon = -0.05          # distance from onset
//! k0 = 1.0                 # critical wavenumber (default 1)
//! g3 = 1.0                 # cubic coefficient (default 1)
//! # form = "goldman"       # Goldman's form: needs xi0 and tau0
//! # xi0 = 2.0
//! # tau0 = 1.0
//!
//! [effects]                # each absent effect costs nothing
//! noise = { strength = 0.01 }   # F of <ηη> = 2F δδ (Goldman: 2Fτ0 δδ)
//! quadratic = { g2 = 0.5 }      # + g2 ψ²: hexagons
//! square = { gs = 1.0 }         # + gs ∇·(|∇ψ|²∇ψ): squares
//! dealiasing = {}               # 2/3 rule on the nonlinear term
//!
//! [domain]
//! n = 128                  # n × n grid points
//! periods = 32             # box side in wavelengths 2π/k0
//!
//! [run]
//! time = 3000.0
//! transient = 200.0        # discarded before averaging
//! dt = 1.0
//! scheme = "etdrk2"        # etd1, etdrk2, etdrk4
//! seed = 1
//! initial_amplitude = 0.0  # rms of a white-noise start (0: ψ = 0)
//! snapshots = 4            # field snapshots kept
//!
//! [output]                 # every key optional
//! csv = "sh-spectrum.csv"          # k,S,S_err[,S_linear]
//! png = "sh-spectrum.png"          # S(k), with linear theory below onset
//! svg = "sh-spectrum.svg"
//! field_npz = "sh-field.npz"       # field (snapshots × n × n), time
//! field_png = "sh-field.png"       # last snapshot, diverging colour map
//! spectrum_npy = "sh-s2d.npy"      # time-averaged 2D S, k = 0 at the centre
//! json = "sh-summary.json"
//! ```

use std::path::PathBuf;

use serde::Deserialize;

use super::run::{RunOutput, RunSpec, run};
use super::{Form, Numerics, Params, Scheme};
use crate::error::ParamError;
use crate::output::npy::{NpyArray, NpyData, write_npy, write_npz};
use crate::output::plot::{ColorMap, Figure, Heatmap, Series};
use crate::output::{Csv, Progress, Provenance, write_atomic};
use crate::scene::{BoxError, Job, ModelEntry, RunContext, RunReport, SceneError, SceneFile};

/// The model's entry in the scene registry.
pub const ENTRY: ModelEntry = ModelEntry {
    name: "swift-hohenberg",
    about: "stochastic Swift–Hohenberg equation: pre-onset structure factors and patterns",
    effects: &["noise", "quadratic", "square", "dealiasing"],
    build,
};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneSpec {
    #[serde(rename = "model")]
    _model: String,
    params: ParamsSpec,
    #[serde(default)]
    effects: EffectsSpec,
    #[serde(default)]
    domain: DomainSpec,
    run: RunSection,
    #[serde(default)]
    output: OutputSpec,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ParamsSpec {
    epsilon: f64,
    #[serde(default = "one")]
    k0: f64,
    #[serde(default = "one")]
    g3: f64,
    #[serde(default)]
    form: FormName,
    xi0: Option<f64>,
    tau0: Option<f64>,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum FormName {
    #[default]
    Standard,
    Goldman,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct EffectsSpec {
    noise: Option<NoiseSpec>,
    quadratic: Option<QuadraticSpec>,
    square: Option<SquareSpec>,
    dealiasing: Option<DealiasSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table like { strength = 0.01 }")]
struct NoiseSpec {
    strength: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table like { g2 = 0.5 }")]
struct QuadraticSpec {
    g2: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table like { gs = 1.0 }")]
struct SquareSpec {
    gs: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "an empty table, dealiasing = {}")]
struct DealiasSpec {}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DomainSpec {
    #[serde(default = "default_n")]
    n: usize,
    #[serde(default = "default_periods")]
    periods: f64,
}

impl Default for DomainSpec {
    fn default() -> Self {
        Self {
            n: default_n(),
            periods: default_periods(),
        }
    }
}

fn default_n() -> usize {
    128
}

fn default_periods() -> f64 {
    32.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RunSection {
    time: f64,
    #[serde(default)]
    transient: f64,
    dt: f64,
    #[serde(default)]
    scheme: Scheme,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    initial_amplitude: f64,
    #[serde(default)]
    snapshots: usize,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputSpec {
    csv: Option<PathBuf>,
    png: Option<PathBuf>,
    svg: Option<PathBuf>,
    field_npz: Option<PathBuf>,
    field_png: Option<PathBuf>,
    spectrum_npy: Option<PathBuf>,
    json: Option<PathBuf>,
}

/// Where a run's outputs go; every path optional.
#[derive(Debug, Clone, Default)]
pub struct Outputs {
    /// Radial spectrum CSV `k,S,S_err[,S_linear]`.
    pub csv: Option<PathBuf>,
    /// Spectrum figure (PNG).
    pub png: Option<PathBuf>,
    /// Spectrum figure (SVG).
    pub svg: Option<PathBuf>,
    /// Field snapshots (NPZ: `field`, `time`).
    pub field_npz: Option<PathBuf>,
    /// Last snapshot as a diverging heat map.
    pub field_png: Option<PathBuf>,
    /// Time-averaged 2D structure factor (NPY).
    pub spectrum_npy: Option<PathBuf>,
    /// Summary JSON.
    pub json: Option<PathBuf>,
}

fn build(file: &SceneFile) -> Result<Box<dyn Job>, SceneError> {
    let spec: SceneSpec = file.parse()?;
    let p = &spec.params;
    let form = match (&p.form, p.xi0, p.tau0) {
        (FormName::Standard, None, None) => Form::Standard,
        (FormName::Goldman, Some(xi0), Some(tau0)) => Form::Goldman { xi0, tau0 },
        (FormName::Standard, _, _) => {
            return Err(file.param_error(ParamError::Inconsistent(
                "`params.xi0` and `params.tau0` belong to Goldman's form: add form = \"goldman\" or remove them".into(),
            )));
        }
        (FormName::Goldman, _, _) => {
            return Err(file.param_error(ParamError::Inconsistent(
                "form = \"goldman\" needs both `params.xi0` and `params.tau0`".into(),
            )));
        }
    };
    let e = &spec.effects;
    let params = Params {
        epsilon: p.epsilon,
        k0: p.k0,
        g2: e.quadratic.as_ref().map_or(0.0, |q| q.g2),
        g3: p.g3,
        gs: e.square.as_ref().map_or(0.0, |s| s.gs),
        noise: e.noise.as_ref().map_or(0.0, |n| n.strength),
        form,
    };
    // An effect that is switched on must do something.
    for (on, key, v) in [
        (e.noise.is_some(), "effects.noise.strength", params.noise),
        (e.quadratic.is_some(), "effects.quadratic.g2", params.g2),
        (e.square.is_some(), "effects.square.gs", params.gs),
    ] {
        if on && v == 0.0 {
            return Err(file.param_error(ParamError::OutOfRange {
                key: key.into(),
                value: "0".into(),
                allowed: "non-zero (remove the effect to switch it off)".into(),
            }));
        }
    }
    let r = &spec.run;
    let run_spec = RunSpec {
        params,
        n: spec.domain.n,
        periods: spec.domain.periods,
        numerics: Numerics {
            dt: r.dt,
            scheme: r.scheme,
            dealias: e.dealiasing.is_some(),
        },
        time: r.time,
        transient: r.transient,
        seed: r.seed,
        initial_amplitude: r.initial_amplitude,
        snapshots: r.snapshots,
    };
    run_spec.validate().map_err(|err| match err {
        super::SolverError::Param(p) => file.param_error(scene_key(p)),
        other => file.param_error(ParamError::Inconsistent(other.to_string())),
    })?;
    let o = spec.output;
    Ok(Box::new(ShJob {
        spec: run_spec,
        source: file.file(),
        outputs: Outputs {
            csv: o.csv,
            png: o.png,
            svg: o.svg,
            field_npz: o.field_npz,
            field_png: o.field_png,
            spectrum_npy: o.spectrum_npy,
            json: o.json,
        },
    }))
}

/// Renames a parameter key to where it lives in a scene file.
fn scene_key(err: ParamError) -> ParamError {
    match err {
        ParamError::OutOfRange {
            key,
            value,
            allowed,
        } => {
            let key = match key.as_str() {
                "noise" => "effects.noise.strength".to_string(),
                "g2" => "effects.quadratic.g2".to_string(),
                "gs" => "effects.square.gs".to_string(),
                "epsilon" | "k0" | "g3" | "xi0" | "tau0" => format!("params.{key}"),
                "n" | "periods" => format!("domain.{key}"),
                _ => format!("run.{key}"),
            };
            ParamError::OutOfRange {
                key,
                value,
                allowed,
            }
        }
        other => other,
    }
}

/// A validated Swift–Hohenberg run and where its outputs go.
#[derive(Debug, Clone)]
pub struct ShJob {
    /// The run.
    pub spec: RunSpec,
    /// Scene file or command line, for provenance.
    pub source: String,
    /// Output paths.
    pub outputs: Outputs,
}

impl ShJob {
    /// Runs the solver with a progress bar.
    pub fn compute(&self, quiet: bool) -> Result<RunOutput, BoxError> {
        let (steps, _) = self.spec.steps();
        let progress = Progress::new(steps, "swift-hohenberg", quiet);
        let out = run(&self.spec, &progress)?;
        progress.finish();
        Ok(out)
    }

    fn provenance(&self, what: &str) -> Provenance {
        let s = &self.spec;
        let p = &s.params;
        let mut prov = Provenance::new(what, &self.source)
            .seed(s.seed)
            .with("epsilon", p.epsilon)
            .with("k0", p.k0)
            .with("g2", p.g2)
            .with("g3", p.g3)
            .with("gs", p.gs)
            .with("noise_F", p.noise);
        if let Form::Goldman { xi0, tau0 } = p.form {
            prov = prov
                .with("form", "goldman")
                .with("xi0", xi0)
                .with("tau0", tau0);
        }
        prov.with("grid", format!("{0} x {0}", s.n))
            .with("periods", s.periods)
            .with("dt", s.numerics.dt)
            .with("scheme", s.numerics.scheme.name())
            .with("dealias", s.numerics.dealias)
            .with("time", s.time)
            .with("transient", s.transient)
    }

    /// Writes every requested output of `out`; returns the paths written.
    pub fn write(&self, out: &RunOutput, ctx: &RunContext) -> Result<Vec<PathBuf>, BoxError> {
        let o = &self.outputs;
        let mut files = Vec::new();
        if let Some(p) = &o.csv {
            let path = ctx.path(p);
            spectrum_csv(out).write(
                &path,
                &self.provenance("time-averaged radially averaged structure factor S(k) = <|psi_hat|^2>/L^2; S_err: batch-means standard error")
                    .with("samples", out.summary.samples),
            )?;
            files.push(path);
        }
        let fig = spectrum_figure(out, &self.spec);
        ctx.save_figure(&fig, [&o.png, &o.svg], &mut files)?;
        let n = out.grid.nx;
        if let Some(p) = &o.field_npz {
            let path = ctx.path(p);
            let field: Vec<f64> = out
                .snapshots
                .iter()
                .flat_map(|(_, f)| f.iter().copied())
                .collect();
            let time: Vec<f64> = out.snapshots.iter().map(|(t, _)| *t).collect();
            let shape = [out.snapshots.len(), out.grid.ny, n];
            let tshape = [time.len()];
            write_npz(
                &path,
                &[
                    NpyArray {
                        name: "field",
                        shape: &shape,
                        data: NpyData::F64(&field),
                    },
                    NpyArray {
                        name: "time",
                        shape: &tshape,
                        data: NpyData::F64(&time),
                    },
                ],
            )?;
            files.push(path);
        }
        if let (Some(p), Some((t, f))) = (&o.field_png, out.snapshots.last()) {
            let path = ctx.path(p);
            Heatmap {
                title: format!("psi at t = {t}"),
                values: f.clone(),
                nx: n,
                ny: out.grid.ny,
                colormap: ColorMap::Diverging,
                scale: (512 / n as u32).max(1),
            }
            .save(&path)?;
            files.push(path);
        }
        if let Some(p) = &o.spectrum_npy {
            let path = ctx.path(p);
            write_npy(&path, &[out.grid.ny, n], NpyData::F64(&out.spectrum_2d))?;
            files.push(path);
        }
        if let Some(p) = &o.json {
            let path = ctx.path(p);
            write_atomic(
                &path,
                serde_json::to_string_pretty(&out.summary)?.as_bytes(),
            )?;
            files.push(path);
        }
        Ok(files)
    }
}

/// `k,S,S_err[,S_linear]` table of a run.
pub fn spectrum_csv(out: &RunOutput) -> Csv {
    let mut csv = if out.s_linear.is_some() {
        Csv::new(&["k", "S", "S_err", "S_linear"])
    } else {
        Csv::new(&["k", "S", "S_err"])
    };
    for i in 0..out.k.len() {
        match &out.s_linear {
            Some(l) => csv.push(&[out.k[i], out.s[i], out.s_err[i], l[i]]),
            None => csv.push(&[out.k[i], out.s[i], out.s_err[i]]),
        }
    }
    csv
}

/// S(k) on a log axis, with the binned linear theory below onset.
pub fn spectrum_figure(out: &RunOutput, spec: &RunSpec) -> Figure {
    let p = &spec.params;
    let mut fig = Figure::new(
        format!(
            "Swift–Hohenberg structure factor: ε = {}, F = {}",
            p.epsilon, p.noise
        ),
        "wavenumber k",
        "S(k)",
    );
    fig.y_log = true;
    let pts = |v: &[f64]| -> Vec<(f64, f64)> {
        out.k
            .iter()
            .copied()
            .zip(v.iter().copied())
            .filter(|(_, s)| *s > 0.0)
            .collect()
    };
    fig.push(Series::dots("simulation", pts(&out.s), 0, 3));
    if let Some(l) = &out.s_linear {
        fig.push(Series::line(
            "linear theory F/(−ε + ξ0²(k² − k0²)²/4k0²)",
            pts(l),
            1,
        ));
    }
    fig
}

impl Job for ShJob {
    fn summary(&self) -> String {
        let s = &self.spec;
        let p = &s.params;
        format!(
            "swift-hohenberg: epsilon = {}, F = {}, g2 = {}, g3 = {}, gs = {}; {n} x {n} grid over {} wavelengths; t = {} (transient {}), dt = {}, {}{}",
            p.epsilon,
            p.noise,
            p.g2,
            p.g3,
            p.gs,
            s.periods,
            s.time,
            s.transient,
            s.numerics.dt,
            s.numerics.scheme.name(),
            if s.numerics.dealias {
                ", dealiased"
            } else {
                ""
            },
            n = s.n,
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        let o = &self.outputs;
        [
            &o.csv,
            &o.png,
            &o.svg,
            &o.field_npz,
            &o.field_png,
            &o.spectrum_npy,
            &o.json,
        ]
        .into_iter()
        .flatten()
        .cloned()
        .collect()
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let out = self.compute(ctx.quiet)?;
        let mut report = RunReport::default();
        report.lines.push(summary_line(&out));
        report.files = self.write(&out, ctx)?;
        Ok(report)
    }
}

/// One line with the peak, width, order and cost of a run.
pub fn summary_line(out: &RunOutput) -> String {
    let s = &out.summary;
    let width = s.width.map_or("n/a".to_string(), |w| format!("{w:.4}"));
    let order = s.order.map_or(String::new(), |o| {
        format!(
            ", order q2 = {:.3}, q4 = {:.3}, q6 = {:.3}",
            o.q2, o.q4, o.q6
        )
    });
    let linear = match (s.linear_peak_s, s.linear_width) {
        (Some(h), Some(w)) => format!(" (linear theory {h:.4e}, width {w:.4})"),
        _ => String::new(),
    };
    format!(
        "peak k = {:.4}, S = {:.4e}, width = {width}{linear}; rms = {:.4}{order}; {} steps in {:.2} s",
        s.peak_k, s.peak_s, s.rms, s.steps, s.wall_seconds
    )
}
