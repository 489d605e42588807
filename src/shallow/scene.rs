//! Scene files of the shallow-layer model (`model = "shallow"`): the TOML
//! schema and the job it becomes ([`super::run`]).
//!
//! ```toml
//! model = "shallow"
//! job = "simulate"                 # or "neutral", "dispersion"
//! [drive]    gamma = 3.0, f_star = 0.44
//! [layer]    depth = 5.42, box = [60.0, 60.0], cells = [192, 192]   # box in units of h
//! [params]   lateral = 0.61, viscosity = 0.119, temperature = 0.02, slip = 1.57, impact_memory = 0.0
//! [effects]  noise = { amplitude = 1e-3 }   # simulate: initial noise (absent: a flat layer)
//!            friction = { mu = 0.5 }        # grain friction (absent: smooth grains, mu = 0)
//! [run]      cycles = 40, seed = 7
//! [accuracy] cfl = 0.4, min_steps = 200
//! [output]   csv = "...", npz = "...", png = "..."
//! ```
//!
//! `neutral` writes the neutral curve Γc(k) at the scene's f*; `dispersion`
//! writes λ(f*) at the scene's Γ for f* = 0.2 … 0.8 against Umbanhowar–Swinney.

use super::params::check_mu;
use super::run::{DispersionJob, Keys, NeutralJob, SimulateJob, check_depth};
use super::{Numerics, ShallowParams};
use crate::error::{ParamError, require, require_at_least, require_count};
use crate::scene::{Job, ModelEntry, SceneError, SceneFile};
use serde::Deserialize;
use std::path::PathBuf;

/// The shallow model's entry in the scene registry.
pub const ENTRY: ModelEntry = ModelEntry {
    name: "shallow",
    about: "shallow-water-like layer driven by impacts: f/2 waves, neutral curve, wavelength law",
    effects: &["noise", "friction"],
    example: include_str!("../../models/shallow-pattern.toml"),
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
    params: ShallowParams,
    #[serde(default)]
    effects: EffectsSpec,
    #[serde(default)]
    run: RunSpec,
    #[serde(default)]
    accuracy: Numerics,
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
struct EffectsSpec {
    noise: Option<NoiseSpec>,
    friction: Option<FrictionSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table like { mu = 0.5 }")]
struct FrictionSpec {
    mu: f64,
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
struct OutputSpec {
    csv: Option<PathBuf>,
    npz: Option<PathBuf>,
    png: Option<PathBuf>,
    svg: Option<PathBuf>,
}

fn build(file: &SceneFile) -> Result<Box<dyn Job>, SceneError> {
    let spec: SceneSpec = file.parse()?;
    let err = |p: ParamError| file.param_error(p);
    let mu = spec.effects.friction.as_ref().map_or(0.0, |f| f.mu);
    check_mu(mu, "effects.friction.mu").map_err(err)?;
    let params = ShallowParams {
        gamma: spec.drive.gamma,
        f_star: spec.drive.f_star,
        mu,
        ..spec.params
    };
    let depth = spec.layer.depth;
    let source = file.file();
    let out = spec.output;
    let (name, unused): (&str, &[&str]) = match spec.job {
        JobKind::Simulate => ("job = \"simulate\"", &["run.points", "run.k_max"]),
        JobKind::Neutral => (
            "job = \"neutral\"",
            &[
                "layer.box",
                "layer.cells",
                "effects.noise",
                "run.cycles",
                "run.seed",
                "accuracy",
                "output.npz",
            ],
        ),
        JobKind::Dispersion => (
            "job = \"dispersion\"",
            &[
                "layer.box",
                "layer.cells",
                "effects.noise",
                "run",
                "accuracy",
                "output.npz",
            ],
        ),
    };
    file.refuse_unused(name, unused)?;
    let job: Box<dyn Job> = match spec.job {
        JobKind::Simulate => {
            params.validate().map_err(err)?;
            check_depth(depth, Keys::Scene).map_err(err)?;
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
            let numerics = spec.accuracy;
            numerics.validate().map_err(err)?;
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
            // The neutral curve does not use the depth, but a scene's
            // `[layer]` is checked whatever the job, in the order of the file.
            params.validate().map_err(err)?;
            check_depth(depth, Keys::Scene).map_err(err)?;
            let job = NeutralJob::new(
                params,
                spec.run.points.unwrap_or(120),
                spec.run.k_max.unwrap_or(8.0),
                source,
                Keys::Scene,
            )
            .map_err(err)?;
            Box::new(NeutralJob {
                csv: out.csv,
                png: out.png,
                svg: out.svg,
                ..job
            })
        }
        JobKind::Dispersion => {
            let job = DispersionJob::new(params, depth, source, Keys::Scene).map_err(err)?;
            Box::new(DispersionJob {
                csv: out.csv,
                png: out.png,
                svg: out.svg,
                ..job
            })
        }
    };
    Ok(job)
}
