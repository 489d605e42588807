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
//! # job = "melt" instead takes [sweep] mu = [0.0, 0.05, …] and the friction form of
//! # langevin (without `mu`), and writes output.csv / output.png.
//! ```

use serde::Deserialize;
use std::path::PathBuf;

use super::dispersion::{Direction, branch, lindemann_analytic};
use super::melt::{LINDEMANN_MELT, MeltResult, MeltSweep};
use super::params::non_negative;
use super::run::{Record, RunResult, RunSpec, run};
use super::spectrum::fit_dispersion;
use super::{FrictionMap, Langevin, LatticeParams, Modulation};
use crate::error::{ParamError, require};
use crate::output::plot::{Figure, Marker, Series};
use crate::output::{Csv, Progress, Provenance};
use crate::scene::{BoxError, Job, ModelEntry, RunContext, RunReport, SceneError, SceneFile};

/// The lattice's entry in the scene registry.
pub const ENTRY: ModelEntry = ModelEntry {
    name: "lattice",
    about: "oscillon lattice: masses on K1/K2 springs, Verlet or Langevin, dispersion and melting",
    effects: &["langevin", "k2", "anharmonic", "modulation"],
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
    observe: ObserveSpec,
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
    expecting = "a table like { gamma = 0.01, temperature = 1e-3 } or { gamma_floor = 0.05, gamma_per_mu = 1.0, noise = 0.02, mu = 0.3 }"
)]
struct LangevinSpec {
    gamma: Option<f64>,
    temperature: Option<f64>,
    mu: Option<f64>,
    gamma_floor: Option<f64>,
    gamma_per_mu: Option<f64>,
    noise: Option<f64>,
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
}

fn one() -> usize {
    1
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObserveSpec {
    #[serde(default)]
    dispersion: bool,
    #[serde(default)]
    structure: bool,
    #[serde(default)]
    tracks: bool,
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
    let friction = spec.gamma_floor.is_some()
        || spec.gamma_per_mu.is_some()
        || spec.noise.is_some()
        || spec.mu.is_some();
    match (direct, friction) {
        (true, false) => match (spec.gamma, spec.temperature) {
            (Some(gamma), Some(temperature)) => Ok(Bath::Direct(Langevin { gamma, temperature })),
            _ => Err(ParamError::Inconsistent(
                "`effects.langevin` needs both `gamma` and `temperature`".into(),
            )),
        },
        (false, true) => match (spec.gamma_floor, spec.gamma_per_mu, spec.noise) {
            (Some(gamma_floor), Some(gamma_per_mu), Some(noise)) => Ok(Bath::Friction(
                FrictionMap {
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
            "`effects.langevin` takes either `gamma` and `temperature`, or `gamma_floor`, `gamma_per_mu`, `noise` (and `mu`)".into(),
        )),
    }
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
    params.validate().map_err(perr)?;
    let run_spec = RunSpec {
        dt: spec.run.dt,
        equilibrate: spec.run.equilibrate,
        duration: spec.run.duration,
        sample_every: spec.run.sample_every,
        seed: spec.run.seed,
    };
    run_spec.validate(&params).map_err(perr)?;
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
            if spec.sweep.is_some() {
                return Err(perr(ParamError::Inconsistent(
                    "`[sweep]` belongs to `job = \"melt\"`".into(),
                )));
            }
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
            if let Some(b) = &bath {
                b.validate().map_err(perr)?;
            }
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
            non_negative("run.initial_temperature", initial_temperature).map_err(perr)?;
            let record = Record {
                dispersion: spec.observe.dispersion,
                structure: spec.observe.structure,
                tracks: spec.observe.tracks,
            };
            run_spec.check_memory(&params, record).map_err(perr)?;
            if spec.output.csv.is_some() {
                return Err(perr(ParamError::Inconsistent(
                    "`output.csv` is the sweep table of `job = \"melt\"`; a run writes `frames`, `dispersion`, `peaks`".into(),
                )));
            }
            Ok(Box::new(RunJob {
                params,
                bath,
                initial_temperature,
                spec: run_spec,
                record,
                output: spec.output,
                source,
            }))
        }
        JobKind::Melt => {
            let Some(Bath::Friction(friction, None)) = bath else {
                return Err(perr(ParamError::Inconsistent(
                    "`job = \"melt\"` needs `effects.langevin = { gamma_floor, gamma_per_mu, noise }` (no `mu`: the sweep sets it)".into(),
                )));
            };
            let sweep = MeltSweep {
                lattice: params,
                friction,
                mu: spec.sweep.map(|s| s.mu).unwrap_or_default(),
                run: run_spec,
            };
            sweep.validate().map_err(perr)?;
            Ok(Box::new(MeltJob {
                sweep,
                csv: spec.output.csv,
                png: spec.output.png,
                source,
            }))
        }
    }
}

/// A single lattice run with its recorded observables.
#[derive(Debug, Clone)]
pub struct RunJob {
    params: LatticeParams,
    bath: Option<Langevin>,
    initial_temperature: f64,
    spec: RunSpec,
    record: Record,
    output: OutputSpec,
    source: String,
}

impl RunJob {
    fn provenance(&self, what: &str) -> Provenance {
        let p = &self.params;
        let mut prov = Provenance::new(what, &self.source)
            .seed(self.spec.seed)
            .with("n", p.n)
            .with("a", p.a)
            .with("m", p.m)
            .with("k1", p.k1)
            .with("k2", p.k2)
            .with("dt", self.spec.dt);
        if let Some(b) = p.beta {
            prov = prov.with("beta", b);
        }
        if let Some(m) = p.modulation {
            prov = prov.with("modulation", format!("{} at {}", m.amplitude, m.frequency));
        }
        if let Some(b) = self.bath {
            prov = prov
                .with("gamma", b.gamma)
                .with("temperature", b.temperature);
        }
        prov
    }
}

impl Job for RunJob {
    fn summary(&self) -> String {
        let p = &self.params;
        let bath = match self.bath {
            Some(b) => format!("Langevin γ = {}, T = {}", b.gamma, b.temperature),
            None => format!("Verlet from T = {}", self.initial_temperature),
        };
        format!(
            "lattice {n}×{n}, K1 = {k1}, K2 = {k2} (f_BZ = {f:.4}), {bath}, {t} time units at dt = {dt}",
            n = p.n,
            k1 = p.k1,
            k2 = p.k2,
            f = p.f_bz(),
            t = self.spec.duration,
            dt = self.spec.dt
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        let o = &self.output;
        let dispersion =
            [&o.dispersion, &o.png].map(|p| p.as_ref().filter(|_| self.record.dispersion));
        let peaks = o.peaks.as_ref().filter(|_| self.record.tracks);
        [o.frames.as_ref(), o.lindemann_png.as_ref(), peaks]
            .into_iter()
            .chain(dispersion)
            .flatten()
            .cloned()
            .collect()
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let bar = Progress::new(1000, "lattice", ctx.quiet);
        let mut done = 0u64;
        let r = run(
            &self.params,
            self.bath.as_ref(),
            self.initial_temperature,
            &self.spec,
            self.record,
            |x| {
                let now = (x * 1000.0) as u64;
                if now > done {
                    bar.inc(now - done);
                    done = now;
                }
            },
        )?;
        bar.finish();
        let mut report = RunReport::default();
        self.summarise(&r, &mut report);
        self.write(&r, ctx, &mut report)?;
        Ok(report)
    }
}

impl RunJob {
    /// The exact Lindemann ratio when the run is a harmonic lattice in a bath.
    fn harmonic_lindemann(&self) -> Option<f64> {
        let p = &self.params;
        match (self.bath, p.beta, p.modulation) {
            (Some(b), None, None) => lindemann_analytic(p, b.temperature),
            _ => None,
        }
    }

    fn summarise(&self, r: &RunResult, report: &mut RunReport) {
        let p = &self.params;
        report.lines.push(format!(
            "kinetic temperature {:.6e}, Lindemann ratio {:.6e}",
            r.kinetic_temperature, r.lindemann
        ));
        if let Some(h) = self.harmonic_lindemann() {
            report
                .lines
                .push(format!("harmonic mode sum at T: Lindemann {h:.6e}"));
        }
        if !r.dispersion.is_empty() {
            match fit_dispersion(&r.dispersion, p.a) {
                Ok(fit) => {
                    report.lines.push(format!(
                        "f_BZ fitted {:.6} ± {:.6} (sqrt(K1/m)/π = {:.6})",
                        fit.f_bz.value,
                        fit.f_bz.err,
                        p.f_bz()
                    ));
                    if let Some((ratio, err)) = fit.k2_over_k1 {
                        report.lines.push(format!(
                            "K2/K1 fitted {ratio:.4} ± {err:.4} (set {:.4})",
                            p.k2 / p.k1
                        ));
                    }
                }
                Err(e) => report.lines.push(format!("dispersion fit: {e}")),
            }
        }
        if self.record.structure && !r.frames.is_empty() {
            let c = r.frames.len() as f64;
            let mean = |f: fn(&super::run::Frame) -> Option<f64>| {
                r.frames.iter().filter_map(f).sum::<f64>() / c
            };
            report.lines.push(format!(
                "defect fraction {:.4}, Bragg S(G) {:.3}, ring S(q) {:.3}",
                mean(|f| f.defect_fraction),
                mean(|f| f.bragg),
                mean(|f| f.ring)
            ));
        }
    }

    fn write(
        &self,
        r: &RunResult,
        ctx: &RunContext,
        report: &mut RunReport,
    ) -> Result<(), BoxError> {
        let out = &self.output;
        if let Some(path) = &out.frames {
            let path = ctx.path(path);
            let mut cols = vec!["t", "lindemann", "kinetic_temperature", "energy"];
            if self.record.structure {
                cols.extend(["defect_fraction", "bragg", "ring"]);
            }
            let mut csv = Csv::new(&cols);
            for f in &r.frames {
                let mut row = vec![f.t, f.lindemann, f.kinetic_temperature, f.energy];
                if self.record.structure {
                    row.extend([
                        f.defect_fraction.unwrap_or(f64::NAN),
                        f.bragg.unwrap_or(f64::NAN),
                        f.ring.unwrap_or(f64::NAN),
                    ]);
                }
                csv.push(&row);
            }
            csv.write(&path, &self.provenance("oscillon lattice frames"))?;
            report.files.push(path);
        }
        if let Some(path) = &out.lindemann_png {
            let path = ctx.path(path);
            let mut fig = Figure::new("Lindemann ratio", "time", "<|u_m - u_n|²>/a²");
            fig.push(Series::line(
                "nearest-neighbour pairs",
                r.frames.iter().map(|f| (f.t, f.lindemann)).collect(),
                0,
            ));
            if let (Some(first), Some(last)) = (r.frames.first(), r.frames.last()) {
                fig.push(Series::line(
                    "time average",
                    vec![(first.t, r.lindemann), (last.t, r.lindemann)],
                    1,
                ));
                if let Some(h) = self.harmonic_lindemann() {
                    fig.push(Series::line(
                        "harmonic mode sum",
                        vec![(first.t, h), (last.t, h)],
                        2,
                    ));
                }
            }
            fig.save(&path)?;
            report.files.push(path);
        }
        if self.record.dispersion {
            if let Some(path) = &out.dispersion {
                let path = ctx.path(path);
                let mut csv = Csv::new(&["direction", "branch", "k", "f_measured", "f_analytic"]);
                for m in &r.dispersion {
                    let exact = m.analytic_frequency(&self.params);
                    csv.push_fields(&[
                        format!("[{}]", m.dir),
                        (if m.transverse { "T" } else { "L" }).to_string(),
                        m.k.to_string(),
                        m.f.to_string(),
                        exact.to_string(),
                    ]);
                }
                csv.write(
                    &path,
                    &self.provenance("oscillon lattice dispersion, measured and analytic"),
                )?;
                report.files.push(path);
            }
            if let Some(path) = &out.png {
                let path = ctx.path(path);
                dispersion_figure(&self.params, &r.dispersion, "oscillon lattice dispersion")
                    .save(&path)?;
                report.files.push(path);
            }
        }
        if let (true, Some(path)) = (self.record.tracks, &out.peaks) {
            let path = ctx.path(path);
            let mut csv = Csv::new(&["time", "id", "x", "y"]);
            for (f, frame) in r.tracks.iter().enumerate() {
                let t = r.frames.get(f).map_or(f64::NAN, |fr| fr.t);
                for (id, p) in frame.iter().enumerate() {
                    csv.push(&[t, id as f64, p[0], p[1]]);
                }
            }
            csv.write(
                &path,
                &self.provenance(
                    "oscillon peak tracks (time,id,x,y), input of `shaken lattice fit`",
                ),
            )?;
            report.files.push(path);
        }
        Ok(())
    }
}

/// Analytic branches along \[10\] and \[11\] (lines) with measured points (dots);
/// `|k|` in units of `π/a` on the x axis.
pub fn dispersion_figure(
    p: &LatticeParams,
    measured: &[super::spectrum::MeasuredPoint],
    title: &str,
) -> Figure {
    let mut fig = Figure::new(title, "|k| a / π", "frequency");
    let scale = p.a / std::f64::consts::PI;
    let mut color = 0;
    for dir in [Direction::D11, Direction::D10] {
        let b = branch(p, dir, 101);
        fig.push(Series::line(
            format!("[{}] T", dir.label()),
            b.iter().map(|x| (x.s * scale, x.f_t)).collect(),
            color,
        ));
        fig.push(Series::line(
            format!("[{}] L", dir.label()),
            b.iter().map(|x| (x.s * scale, x.f_l)).collect(),
            color + 1,
        ));
        for (transverse, c) in [(true, color), (false, color + 1)] {
            let pts: Vec<(f64, f64)> = measured
                .iter()
                .filter(|m| m.dir == dir.label() && m.transverse == transverse)
                .map(|m| (m.k * scale, m.f))
                .collect();
            if !pts.is_empty() {
                fig.push(Series::dots("measured", pts, c, 5).unlabelled());
            }
        }
        color += 2;
    }
    fig
}

/// A friction sweep through melting.
#[derive(Debug, Clone)]
pub struct MeltJob {
    sweep: MeltSweep,
    csv: Option<PathBuf>,
    png: Option<PathBuf>,
    source: String,
}

impl MeltJob {
    /// The shipped sweep ([`MeltSweep::seed_defaults`]) writing to `csv` and `png`.
    pub fn seed_defaults(csv: Option<PathBuf>, png: Option<PathBuf>, source: &str) -> Self {
        Self {
            sweep: MeltSweep::seed_defaults(),
            csv,
            png,
            source: source.to_string(),
        }
    }

    /// Run the sweep and write its outputs, returning the result too.
    pub fn execute(&self, ctx: &RunContext) -> Result<(MeltResult, RunReport), BoxError> {
        let r = self.sweep.run()?;
        let mut report = RunReport::default();
        report.lines.push(format!(
            "{:>6} {:>8} {:>11} {:>11} {:>11} {:>8} {:>9} {:>7}",
            "mu", "gamma", "T", "lindemann", "harmonic", "defects", "S(G)", "S(ring)"
        ));
        // One row per point, in the CSV's column order.
        let rows: Vec<[f64; 8]> = r
            .points
            .iter()
            .map(|p| {
                [
                    p.mu,
                    p.gamma,
                    p.temperature,
                    p.lindemann,
                    p.lindemann_harmonic.unwrap_or(f64::NAN),
                    p.defect_fraction,
                    p.bragg,
                    p.ring,
                ]
            })
            .collect();
        for &[mu, gamma, t, lindemann, harmonic, defects, bragg, ring] in &rows {
            report.lines.push(format!(
                "{mu:>6.3} {gamma:>8.3} {t:>11.4e} {lindemann:>11.4e} {harmonic:>11.4e} {defects:>8.3} {bragg:>9.3} {ring:>7.3}"
            ));
        }
        report.lines.push(match r.mu_melt {
            Some(mu) => format!("Lindemann ratio crosses {LINDEMANN_MELT} at mu = {mu:.4}"),
            None => format!("Lindemann ratio does not cross {LINDEMANN_MELT} in the sweep"),
        });
        let prov = Provenance::new(
            "oscillon lattice friction sweep through melting",
            &self.source,
        )
        .seed(self.sweep.run.seed)
        .with("n", self.sweep.lattice.n)
        .with("k1", self.sweep.lattice.k1)
        .with("k2", self.sweep.lattice.k2)
        .with("beta", self.sweep.lattice.beta.unwrap_or(0.0))
        .with("gamma_floor", self.sweep.friction.gamma_floor)
        .with("gamma_per_mu", self.sweep.friction.gamma_per_mu)
        .with("noise", self.sweep.friction.noise);
        if let Some(path) = &self.csv {
            let path = ctx.path(path);
            let mut csv = Csv::new(&[
                "mu",
                "gamma",
                "temperature",
                "lindemann",
                "lindemann_harmonic",
                "defect_fraction",
                "bragg",
                "ring",
            ]);
            for row in &rows {
                csv.push(row);
            }
            csv.write(&path, &prov)?;
            report.files.push(path);
        }
        if let Some(path) = &self.png {
            let path = ctx.path(path);
            let mut fig = Figure::new(
                "melting of the oscillon lattice",
                "friction μ",
                "Lindemann ratio γ",
            );
            fig.push(
                Series::line(
                    "simulated",
                    r.points.iter().map(|p| (p.mu, p.lindemann)).collect(),
                    0,
                )
                .with_dots(4),
            );
            fig.push(Series::line(
                "harmonic mode sum",
                r.points
                    .iter()
                    .filter_map(|p| p.lindemann_harmonic.map(|h| (p.mu, h)))
                    .collect(),
                1,
            ));
            fig.push(Series::line(
                "defect fraction",
                r.points.iter().map(|p| (p.mu, p.defect_fraction)).collect(),
                2,
            ));
            let (lo, hi) = (r.points[0].mu, r.points[r.points.len() - 1].mu);
            fig.push(Series::line(
                "γ = 0.1",
                vec![(lo, LINDEMANN_MELT), (hi, LINDEMANN_MELT)],
                3,
            ));
            if let Some(mu) = r.mu_melt {
                fig.markers.push(Marker {
                    x: mu,
                    label: format!("melts at μ = {mu:.3}"),
                    color: 3,
                    height: 1.0,
                });
            }
            fig.save(&path)?;
            report.files.push(path);
        }
        Ok((r, report))
    }
}

impl Job for MeltJob {
    fn summary(&self) -> String {
        format!(
            "lattice {n}×{n} friction sweep, {k} values of μ in [{lo}, {hi}], γ(μ) = {g0} + {g1} μ, noise {q:.4e}",
            n = self.sweep.lattice.n,
            k = self.sweep.mu.len(),
            lo = self.sweep.mu.iter().copied().fold(f64::INFINITY, f64::min),
            hi = self
                .sweep
                .mu
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max),
            g0 = self.sweep.friction.gamma_floor,
            g1 = self.sweep.friction.gamma_per_mu,
            q = self.sweep.friction.noise
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        crate::scene::given(&[&self.csv, &self.png])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        Ok(self.execute(ctx)?.1)
    }
}
