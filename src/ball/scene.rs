//! The ball's scene schema, turned into one of its jobs ([`super::run`]).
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
//! basins = { phases = 4, speeds = 3 }  # scan initial conditions: colour (bifurcation)
//!                              # or report (transitions, orbit) coexisting attractors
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

use super::basins::BasinOptions;
use super::map::MapOptions;
use super::params::{BallParams, check_restitution, check_root_tol};
use super::run::{BifurcationJob, Files, MapJob, OrbitJob, Setup, TransitionsJob};
use super::sim::Tolerances;
use super::sweep::SweepOptions;
use super::transitions::TransitionOptions;
use crate::error::ParamError;
use crate::scene::{Job, ModelEntry, SceneError, SceneFile};
use serde::Deserialize;

/// The ball's entry in the scene registry.
pub const ENTRY: ModelEntry = ModelEntry {
    name: "ball",
    about: "completely inelastic (or bouncing) ball on a sinusoidally moving plate",
    effects: &["restitution"],
    example: include_str!("../../models/ball-bifurcation.toml"),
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
    output: Files,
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

impl JobKind {
    /// The scene's name of the job, for messages.
    fn name(self) -> &'static str {
        match self {
            JobKind::Bifurcation => "job = \"bifurcation\"",
            JobKind::Orbit => "job = \"orbit\"",
            JobKind::Transitions => "job = \"transitions\"",
            JobKind::Map => "job = \"map\"",
        }
    }

    /// The keys of the schema this job does not read.
    fn unused(self) -> &'static [&'static str] {
        match self {
            JobKind::Bifurcation => &["drive.gamma", "map", "output.json"],
            JobKind::Orbit => &[
                "drive.gamma_min",
                "drive.gamma_max",
                "run.steps",
                "run.transient",
                "map",
                "output.json",
            ],
            JobKind::Transitions => &[
                "drive.gamma",
                "run.transient",
                "run.impacts",
                "map",
                "output.png",
                "output.svg",
            ],
            JobKind::Map => &[
                "drive.gamma",
                "run.transient",
                "run.impacts",
                "run.basins",
                "output.json",
            ],
        }
    }
}

fn build(file: &SceneFile) -> Result<Box<dyn Job>, SceneError> {
    let spec: SceneSpec = file.parse()?;
    file.refuse_unused(spec.job.name(), spec.job.unused())?;
    let perr = |p: ParamError| file.param_error(p);
    let e = spec.effects.restitution.map_or(0.0, |r| r.e);
    check_restitution(e).map_err(perr)?;
    let mut tol = Tolerances::default();
    if let Some(t) = spec.accuracy.root_tol {
        check_root_tol(t).map_err(perr)?;
        tol.root = t;
    }
    let setup = Setup {
        tol,
        source: file.file(),
        files: spec.output,
    };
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
            Box::new(BifurcationJob::new(sweep, setup).map_err(perr)?)
        }
        JobKind::Orbit => {
            let gamma = spec.drive.gamma.ok_or_else(|| {
                perr(ParamError::Inconsistent(
                    "job `orbit` needs `drive.gamma`".to_string(),
                ))
            })?;
            let params = BallParams {
                gamma,
                restitution: e,
            };
            let cycles = spec.run.impacts.unwrap_or(6);
            Box::new(OrbitJob::new(params, cycles, spec.run.basins, setup).map_err(perr)?)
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
            let coexistence = spec.run.basins.is_some();
            Box::new(TransitionsJob::new(opts, coexistence, setup).map_err(perr)?)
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
            Box::new(MapJob::new(opts, setup).map_err(perr)?)
        }
    };
    Ok(job)
}
