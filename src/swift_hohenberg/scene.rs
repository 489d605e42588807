//! Scenes of the Swift–Hohenberg model: the TOML schema, and the
//! [`ShJob`] it becomes (through [`ShJob::new`], the command line's way in too).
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
//! csv = "sh-spectrum.csv"          # k,S,S_err[,S_linear],mode_density
//! png = "sh-spectrum.png"          # S(k), with linear theory below onset
//! svg = "sh-spectrum.svg"
//! field_npz = "sh-field.npz"       # field (snapshots × n × n), time
//! field_png = "sh-field.png"       # last snapshot, diverging colour map
//! spectrum_npy = "sh-s2d.npy"      # time-averaged 2D S, k = 0 at the centre
//! json = "sh-summary.json"
//! ```

use std::path::PathBuf;

use serde::Deserialize;

use super::run::{Outputs, RunSpec, ShJob};
use super::{Form, FormName, Numerics, Scheme, ShParams};
use crate::error::ParamError;
use crate::scene::{Job, ModelEntry, SceneError, SceneFile};

/// The model's entry in the scene registry.
pub const ENTRY: ModelEntry = ModelEntry {
    name: "swift-hohenberg",
    about: "stochastic Swift–Hohenberg equation: pre-onset structure factors and patterns",
    effects: &["noise", "quadratic", "square", "dealiasing"],
    example: include_str!("../../models/sh-preonset.toml"),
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
    let params = ShParams {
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
    let o = spec.output;
    let outputs = Outputs {
        csv: o.csv,
        png: o.png,
        svg: o.svg,
        field_npz: o.field_npz,
        field_png: o.field_png,
        spectrum_npy: o.spectrum_npy,
        json: o.json,
    };
    let job = ShJob::new(run_spec, file.file(), outputs).map_err(|err| match err {
        super::SolverError::Param(p) => file.param_error(scene_key(p)),
        other => file.param_error(ParamError::Inconsistent(other.to_string())),
    })?;
    Ok(Box::new(job))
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
