//! Scenes and jobs of the oscillon lattice.
//!
//! ```toml
//! model = "lattice"
//! job = "run"                  # or "melt" (a friction sweep through melting)
//!
//! [lattice]
//! n = 16                       # n × n sites, periodic
//! a = 1.0                      # lattice constant
//! m = 1.0                      # oscillon mass
//! k1 = 1.0                     # nearest-neighbour spring; or f_bz = … (k1 = m (π f_bz)²)
//!
//! [effects]                    # each absent effect is off and costs nothing
//! k2 = { k2 = 0.5 }            # next-nearest springs (absent: K2 = 0, no shear rigidity)
//! langevin = { gamma = 0.01, temperature = 1e-3 }
//! # langevin = { gamma_floor = 0.05, gamma_per_mu = 1.0, noise = 0.02, mu = 0.3 }
//! # langevin = { measured = { mu = [0.35, 0.5], gamma = [5.78, 2.31],
//! #              temperature = [1.59e-3, 1.06e-3] }, mu = 0.4 }   # ln γ, ln T linear in μ
//! anharmonic = { beta = 1.0 }  # quartic bond term β s⁴/4
//! modulation = { amplitude = 0.1, frequency = 0.2 }
//!
//! [run]
//! dt = 0.05
//! equilibrate = 100.0          # time before recording
//! duration = 4096.0            # time recorded
//! sample_every = 20            # steps between frames
//! seed = 7
//! initial_temperature = 1e-3   # Maxwell velocities of a run without langevin
//! time_unit = "s"              # optional: the unit of dt and the durations ("s" or
//!                              # "ms"), named on figures and CSV headers (t (s), f (Hz))
//!
//! [observe]
//! dispersion = true            # space–time spectrum along \[10\], \[11\], fit of f_BZ
//! structure = true             # defects, Bragg peaks and ring
//! tracks = true                # peak positions, the input format of `lattice fit`
//!
//! [output]                     # paths relative to --out
//! frames = "frames.csv"
//! dispersion = "dispersion.csv"
//! peaks = "peaks.csv"
//! png = "dispersion.png"
//! lindemann_png = "lindemann.png"
//!
//! # job = "melt" instead takes [sweep] mu = [0.0, 0.05, …] and a friction map in
//! # langevin (either form, without `mu`), and writes output.csv / output.png.
//! ```

use serde::Deserialize;
use std::path::PathBuf;

use super::fit::MIN_SIDE;
use super::melt::{MeltJob, MeltSweep};
use super::observe::RunFiles;
use super::run::{LatticeRun, Record, RunJob, RunSpec};
use super::{FrictionMap, Langevin, LatticeParams, Modulation, TimeUnit};
use crate::error::{ParamError, require};
use crate::scene::{Job, ModelEntry, SceneError, SceneFile};

/// The lattice's entry in the scene registry.
pub const ENTRY: ModelEntry = ModelEntry {
    name: "lattice",
    about: "oscillon lattice: masses on K1/K2 springs, Verlet or Langevin, dispersion and melting",
    effects: &["langevin", "k2", "anharmonic", "modulation"],
    example: include_str!("../../models/lattice-seed.toml"),
    build,
};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneSpec {
    #[serde(rename = "model")]
    _model: String,
    #[serde(default)]
    job: JobKind,
    lattice: LatticeSpec,
    #[serde(default)]
    effects: EffectsSpec,
    run: RunSpecToml,
    #[serde(default)]
    observe: Record,
    #[serde(default)]
    sweep: Option<SweepSpec>,
    #[serde(default)]
    output: OutputSpec,
}

#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum JobKind {
    #[default]
    Run,
    Melt,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LatticeSpec {
    n: usize,
    a: f64,
    m: f64,
    k1: Option<f64>,
    f_bz: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct EffectsSpec {
    k2: Option<K2Spec>,
    langevin: Option<LangevinSpec>,
    anharmonic: Option<AnharmonicSpec>,
    modulation: Option<Modulation>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table like { k2 = 0.5 }")]
struct K2Spec {
    k2: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table like { beta = 1.0 }")]
struct AnharmonicSpec {
    beta: f64,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table like { gamma = 0.01, temperature = 1e-3 }, { gamma_floor = 0.05, gamma_per_mu = 1.0, noise = 0.02, mu = 0.3 } or { measured = { mu = [0.35, 0.5], gamma = [5.78, 2.31], temperature = [1.6e-3, 1.1e-3] }, mu = 0.4 }"
)]
struct LangevinSpec {
    gamma: Option<f64>,
    temperature: Option<f64>,
    mu: Option<f64>,
    gamma_floor: Option<f64>,
    gamma_per_mu: Option<f64>,
    noise: Option<f64>,
    measured: Option<MeasuredSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table like { mu = [0.35, 0.5], gamma = [5.78, 2.31], temperature = [1.6e-3, 1.1e-3] }"
)]
struct MeasuredSpec {
    mu: Vec<f64>,
    gamma: Vec<f64>,
    temperature: Vec<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RunSpecToml {
    dt: f64,
    #[serde(default)]
    equilibrate: f64,
    duration: f64,
    #[serde(default = "one")]
    sample_every: usize,
    #[serde(default)]
    seed: u64,
    initial_temperature: Option<f64>,
    time_unit: Option<TimeUnit>,
}

fn one() -> usize {
    1
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepSpec {
    mu: Vec<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputSpec {
    frames: Option<PathBuf>,
    dispersion: Option<PathBuf>,
    peaks: Option<PathBuf>,
    png: Option<PathBuf>,
    lindemann_png: Option<PathBuf>,
    csv: Option<PathBuf>,
}

/// The bath a scene's `langevin` table describes.
enum Bath {
    Direct(Langevin),
    Friction(FrictionMap, Option<f64>),
}

fn bath_of(spec: &LangevinSpec) -> Result<Bath, ParamError> {
    let direct = spec.gamma.is_some() || spec.temperature.is_some();
    let linear = spec.gamma_floor.is_some() || spec.gamma_per_mu.is_some() || spec.noise.is_some();
    if let Some(m) = &spec.measured {
        if direct || linear {
            return Err(ParamError::Inconsistent(
                "`effects.langevin.measured` is a friction map of its own: give it alone (and `mu` in a run), \
                 without `gamma`, `temperature`, `gamma_floor`, `gamma_per_mu` or `noise`"
                    .into(),
            ));
        }
        return Ok(Bath::Friction(
            FrictionMap::Measured {
                mu: m.mu.clone(),
                gamma: m.gamma.clone(),
                temperature: m.temperature.clone(),
            },
            spec.mu,
        ));
    }
    let friction = linear || spec.mu.is_some();
    match (direct, friction) {
        (true, false) => match (spec.gamma, spec.temperature) {
            (Some(gamma), Some(temperature)) => Ok(Bath::Direct(Langevin { gamma, temperature })),
            _ => Err(ParamError::Inconsistent(
                "`effects.langevin` needs both `gamma` and `temperature`".into(),
            )),
        },
        (false, true) => match (spec.gamma_floor, spec.gamma_per_mu, spec.noise) {
            (Some(gamma_floor), Some(gamma_per_mu), Some(noise)) => Ok(Bath::Friction(
                FrictionMap::Linear {
                    gamma_floor,
                    gamma_per_mu,
                    noise,
                },
                spec.mu,
            )),
            _ => Err(ParamError::Inconsistent(
                "the friction form of `effects.langevin` needs `gamma_floor`, `gamma_per_mu` and `noise`".into(),
            )),
        },
        _ => Err(ParamError::Inconsistent(
            "`effects.langevin` takes either `gamma` and `temperature`, or `gamma_floor`, `gamma_per_mu`, `noise` (and `mu`), or `measured` (and `mu`)".into(),
        )),
    }
}

/// A run's outputs need the observations that make them, and the lattice
/// must be big enough for what it observes: two branch points along each
/// direction for the dispersion fit (`k = 2πj/(na)`, `j ≤ n/2`: `n ≥ 4`), and
/// a patch `lattice fit` accepts as square for the peak tracks
/// ([`MIN_SIDE`]).
fn check_observed(record: &Record, out: &OutputSpec, n: usize) -> Result<(), ParamError> {
    let needs = |key: &str, given: bool, observed: bool, flag: &str| {
        if given && !observed {
            Err(ParamError::Inconsistent(format!(
                "`output.{key}` needs `observe.{flag} = true` (without it nothing writes the file)"
            )))
        } else {
            Ok(())
        }
    };
    needs("peaks", out.peaks.is_some(), record.tracks, "tracks")?;
    needs(
        "dispersion",
        out.dispersion.is_some(),
        record.dispersion,
        "dispersion",
    )?;
    needs("png", out.png.is_some(), record.dispersion, "dispersion")?;
    if record.dispersion && n < 4 {
        return Err(ParamError::Inconsistent(format!(
            "`observe.dispersion` needs `lattice.n` >= 4 (two wavenumbers along each direction to fit f_BZ and K2); n = {n}"
        )));
    }
    if record.tracks && n < MIN_SIDE {
        return Err(ParamError::Inconsistent(format!(
            "`observe.tracks` needs `lattice.n` >= {MIN_SIDE}: `lattice fit` takes the tracks as an open patch, which is square only when its median site has four neighbours; n = {n}"
        )));
    }
    Ok(())
}

fn build(file: &SceneFile) -> Result<Box<dyn Job>, SceneError> {
    let spec: SceneSpec = file.parse()?;
    let perr = |p: ParamError| file.param_error(p);
    let l = &spec.lattice;
    let k1 = match (l.k1, l.f_bz) {
        (Some(k1), None) => k1,
        (None, Some(f)) => {
            require(
                "lattice.f_bz",
                f,
                "0 < f_bz <= 1000",
                f > 0.0 && f <= 1000.0,
            )
            .map_err(perr)?;
            l.m * (std::f64::consts::PI * f).powi(2)
        }
        _ => {
            return Err(perr(ParamError::Inconsistent(
                "`[lattice]` needs exactly one of `k1` and `f_bz`".into(),
            )));
        }
    };
    let params = LatticeParams {
        n: l.n,
        a: l.a,
        m: l.m,
        k1,
        k2: spec.effects.k2.as_ref().map_or(0.0, |k| k.k2),
        beta: spec.effects.anharmonic.as_ref().map(|b| b.beta),
        modulation: spec.effects.modulation,
    };
    let run_spec = RunSpec {
        dt: spec.run.dt,
        equilibrate: spec.run.equilibrate,
        duration: spec.run.duration,
        sample_every: spec.run.sample_every,
        seed: spec.run.seed,
    };
    let bath = spec
        .effects
        .langevin
        .as_ref()
        .map(bath_of)
        .transpose()
        .map_err(perr)?;
    let source = file.file();
    match spec.job {
        JobKind::Run => {
            file.refuse_unused(
                "job = \"run\" (`[sweep]` and `output.csv` belong to `job = \"melt\"`)",
                &["sweep", "output.csv"],
            )?;
            check_observed(&spec.observe, &spec.output, l.n).map_err(perr)?;
            let bath = match bath {
                None => None,
                Some(Bath::Direct(b)) => Some(b),
                Some(Bath::Friction(map, mu)) => {
                    map.validate().map_err(perr)?;
                    let mu = mu.ok_or_else(|| {
                        perr(ParamError::Inconsistent(
                            "the friction form of `effects.langevin` in a run needs `mu`".into(),
                        ))
                    })?;
                    require(
                        "effects.langevin.mu",
                        mu,
                        "0 <= mu <= 2",
                        (0.0..=2.0).contains(&mu),
                    )
                    .map_err(perr)?;
                    Some(map.bath(mu, params.m))
                }
            };
            let initial_temperature = match (bath, spec.run.initial_temperature) {
                (Some(b), None) => b.temperature,
                (None, Some(t)) => t,
                (Some(_), Some(_)) => {
                    return Err(perr(ParamError::Inconsistent(
                        "`run.initial_temperature` is for runs without `effects.langevin` (the bath sets it)".into(),
                    )));
                }
                (None, None) => {
                    return Err(perr(ParamError::Inconsistent(
                        "a run without `effects.langevin` needs `run.initial_temperature`".into(),
                    )));
                }
            };
            let run = LatticeRun {
                params,
                bath,
                initial_temperature,
                spec: run_spec,
                record: spec.observe,
            };
            run.validate().map_err(perr)?;
            let o = spec.output;
            let files = RunFiles {
                frames: o.frames,
                dispersion: o.dispersion,
                peaks: o.peaks,
                png: o.png,
                lindemann_png: o.lindemann_png,
                time_unit: spec.run.time_unit,
            };
            Ok(Box::new(RunJob::new(run, files, source)))
        }
        JobKind::Melt => {
            file.refuse_unused(
                "job = \"melt\" (it writes `output.csv` and `output.png`)",
                &[
                    "observe",
                    "run.initial_temperature",
                    "run.time_unit",
                    "output.frames",
                    "output.dispersion",
                    "output.peaks",
                    "output.lindemann_png",
                ],
            )?;
            let Some(Bath::Friction(friction, None)) = bath else {
                return Err(perr(ParamError::Inconsistent(
                    "`job = \"melt\"` needs a friction map in `effects.langevin`, `{ gamma_floor, gamma_per_mu, noise }` or `{ measured = { mu, gamma, temperature } }` (no `mu`: the sweep sets it)".into(),
                )));
            };
            let sweep = MeltSweep {
                lattice: params,
                friction,
                mu: spec.sweep.map(|s| s.mu).unwrap_or_default(),
                run: run_spec,
            };
            sweep.validate().map_err(perr)?;
            Ok(Box::new(MeltJob::new(
                sweep,
                spec.output.csv,
                spec.output.png,
                &source,
            )))
        }
    }
}
