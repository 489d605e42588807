//! A complete run: what to run ([`RunSpec`], validated by
//! [`RunSpec::validate`] alone), the loop ([`run`]: advance, hand each step
//! to the observers, stop on divergence) and the job a scene or the command
//! line makes of it ([`ShJob`], built by [`ShJob::new`]).

use std::path::PathBuf;
use std::time::Instant;

use serde::Serialize;

use super::figures::spectrum_figure;
use super::fit::MeasuredSpectrum;
use super::observe::{BATCHES, SnapshotObserver, SpectrumAverage, SpectrumObserver, shell_width};
use super::{Form, Grid, Numerics, Scheme, ShParams, Solver, SolverError};
use crate::analysis::order::Orientation;
use crate::analysis::peak::find_peak;
use crate::error::{ParamError, require, require_memory};
use crate::observe::{Observer, Sink, sample_at_end};
use crate::output::{Csv, Progress, Provenance, write_atomic};
use crate::scene::{BoxError, Job, RunContext, RunReport};

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Physical parameters.
    pub params: ShParams,
    /// Grid points per side (the box is square, `n × n`).
    pub n: usize,
    /// Box side in wavelengths `2π/k0`.
    pub periods: f64,
    /// Time step, scheme, dealiasing.
    pub numerics: Numerics,
    /// Total simulated time (transient included).
    pub time: f64,
    /// Time discarded before averaging.
    pub transient: f64,
    /// Random seed (noise stream 0, initial field stream 1).
    pub seed: u64,
    /// Standard deviation of a white-noise initial field (0: start from ψ = 0).
    pub initial_amplitude: f64,
    /// Field snapshots kept, evenly spaced over the run, the last at the end.
    pub snapshots: usize,
}

/// Longest simulated time of a run (model time units).
pub const MAX_TIME: f64 = 1e7;

/// Most steps of a run.
pub const MAX_STEPS: f64 = 1e9;

impl RunSpec {
    /// The grid of this run.
    pub fn grid(&self) -> Result<Grid, SolverError> {
        let l = self.periods * 2.0 * std::f64::consts::PI / self.params.k0;
        Ok(Grid::new(self.n, self.n, l, l)?)
    }

    /// Number of steps of the whole run and of the transient.
    pub fn steps(&self) -> (u64, u64) {
        let dt = self.numerics.dt;
        (
            (self.time / dt).round() as u64,
            (self.transient / dt).round() as u64,
        )
    }

    /// Checks every value.
    pub fn validate(&self) -> Result<(), SolverError> {
        self.params.coefficients()?;
        self.numerics.validate()?;
        require(
            "periods",
            self.periods,
            "a finite number >= 1",
            self.periods.is_finite() && self.periods >= 1.0,
        )?;
        let n = self.n as f64;
        if !(self.n >= 8 && self.n.is_multiple_of(2) && self.n <= 4096) {
            return Err(ParamError::OutOfRange {
                key: "n".into(),
                value: self.n.to_string(),
                allowed: "an even number of points, 8 <= n <= 4096".into(),
            }
            .into());
        }
        // k0 must be resolved: at least 4 points per wavelength.
        require(
            "n",
            n,
            "at least 4 points per wavelength: n >= 4·periods",
            n >= 4.0 * self.periods,
        )?;
        require(
            "time",
            self.time,
            "0 < time <= 1e7",
            self.time > 0.0 && self.time <= MAX_TIME,
        )?;
        require(
            "time",
            self.time,
            &format!(
                "time/dt <= {MAX_STEPS:e} steps (dt = {})",
                crate::error::short(self.numerics.dt)
            ),
            self.time / self.numerics.dt <= MAX_STEPS,
        )?;
        require(
            "transient",
            self.transient,
            "0 <= transient < time",
            self.transient >= 0.0 && self.transient < self.time,
        )?;
        let (steps, transient) = self.steps();
        if steps - transient < BATCHES as u64 {
            return Err(ParamError::Inconsistent(format!(
                "time - transient = {} is {} steps of dt = {}: averaging needs at least {BATCHES}",
                self.time - self.transient,
                steps - transient,
                self.numerics.dt
            ))
            .into());
        }
        require(
            "initial_amplitude",
            self.initial_amplitude,
            "0 <= initial_amplitude <= 100",
            self.initial_amplitude >= 0.0 && self.initial_amplitude <= 100.0,
        )?;
        let p = &self.params;
        if p.epsilon > 0.0 && p.g3 == 0.0 && p.gs == 0.0 {
            return Err(ParamError::Inconsistent(format!(
                "epsilon = {} > 0 with g3 = 0 and gs = 0: no nonlinearity saturates the growth, so the modes near k0 grow as exp(epsilon t) without bound (a factor e^{:.0} over the run) and there is no stationary spectrum; set g3 > 0 (or gs > 0), or epsilon <= 0",
                p.epsilon,
                p.epsilon * self.time
            ))
            .into());
        }
        if self.params.noise == 0.0 && self.initial_amplitude == 0.0 {
            return Err(ParamError::Inconsistent(
                "no noise and initial_amplitude = 0: psi stays 0; turn on noise or set an initial amplitude".into(),
            )
            .into());
        }
        if self.snapshots > 1000 {
            return Err(ParamError::OutOfRange {
                key: "snapshots".into(),
                value: self.snapshots.to_string(),
                allowed: "0 to 1000".into(),
            }
            .into());
        }
        require_memory(
            &format!(
                "a {n} x {n} run with {} snapshots",
                self.snapshots,
                n = self.n
            ),
            self.memory_bytes(),
            "use a smaller n or fewer snapshots",
        )?;
        Ok(())
    }

    /// What the run will hold, in bytes, by the sizes of its arrays: per Fourier
    /// mode the growth rates, the scheme's coefficients, the noise amplitudes,
    /// the state and stage buffers, the transform's and the nonlinear term's
    /// work arrays and the spectrum averages; and every field snapshot.
    pub fn memory_bytes(&self) -> f64 {
        let n = self.n as f64;
        let modes = n * (n / 2.0 + 1.0);
        let linear = self.params.g2 == 0.0 && self.params.g3 == 0.0 && self.params.gs == 0.0;
        let (coefficients, stages) = match (self.numerics.scheme, linear) {
            (Scheme::Etd1, l) => (2.0, if l { 0.0 } else { 1.0 }),
            (Scheme::Etdrk2, l) => (3.0, if l { 0.0 } else { 3.0 }),
            (Scheme::Etdrk4, l) => (6.0, if l { 0.0 } else { 7.0 }),
        };
        let nonlinear = if linear { 0.0 } else { 80.0 };
        let per_mode = 8.0 * (2.0 + coefficients) + 16.0 * (1.0 + stages) + 80.0 + nonlinear;
        modes * per_mode + self.snapshots as f64 * n * n * 8.0
    }
}

/// Summary numbers of a run (the `--json` output).
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Position of the peak of the time-averaged radial spectrum.
    pub peak_k: f64,
    /// Its height.
    pub peak_s: f64,
    /// Its full width at half maximum (`null` if S does not fall to half on both sides).
    pub width: Option<f64>,
    /// Linear-theory peak height `F/|ε|` (below onset with noise only).
    pub linear_peak_s: Option<f64>,
    /// Linear-theory width of the binned spectrum (below onset with noise only).
    pub linear_width: Option<f64>,
    /// Time-averaged root-mean-square of ψ.
    pub rms: f64,
    /// Orientational order of the final state's dominant shell.
    pub order: Option<Orientation>,
    /// Steps taken.
    pub steps: u64,
    /// Samples in the time average.
    pub samples: u64,
    /// Wall-clock seconds of the time stepping.
    pub wall_seconds: f64,
}

/// Everything a run produces.
pub struct RunOutput {
    /// The grid.
    pub grid: Grid,
    /// Shell wavenumbers (k = 0 shell excluded).
    pub k: Vec<f64>,
    /// Time-averaged radial S(k).
    pub s: Vec<f64>,
    /// Batch-means standard error of `s`.
    pub s_err: Vec<f64>,
    /// Fourier modes of each shell per unit box area (`<ψ²> = Σ mode_density·S`).
    pub mode_density: Vec<f64>,
    /// Linear theory binned into the same shells (below onset with noise only).
    pub s_linear: Option<Vec<f64>>,
    /// The structure-factor observer (its time average, batches and files).
    pub spectrum: SpectrumObserver,
    /// The snapshot observer, if the run kept snapshots or writes them.
    pub snapshots: Option<SnapshotObserver>,
    /// Summary numbers.
    pub summary: Summary,
}

impl RunOutput {
    /// The radial spectrum as a fit reads it (`k`, `S`, `S_err`, `mode_density`).
    pub fn measured(&self) -> MeasuredSpectrum {
        MeasuredSpectrum {
            k: self.k.clone(),
            s: self.s.clone(),
            s_err: Some(self.s_err.clone()),
            mode_density: Some(self.mode_density.clone()),
        }
    }
}

/// Runs `spec`, advancing `progress` by one unit per step; `outputs` says
/// which observers' files are wanted (the snapshot observer is built only
/// when the run keeps snapshots or writes them).
///
/// ```
/// use shaken::output::Progress;
/// use shaken::swift_hohenberg::run::{Outputs, RunSpec, run};
/// use shaken::swift_hohenberg::{Numerics, Scheme, ShParams};
///
/// let spec = RunSpec {
///     params: ShParams { noise: 0.01, ..ShParams::standard(-0.1) },
///     n: 16,
///     periods: 4.0,
///     numerics: Numerics { dt: 1.0, scheme: Scheme::Etdrk2, dealias: false },
///     time: 60.0,
///     transient: 10.0,
///     seed: 1,
///     initial_amplitude: 0.0,
///     snapshots: 0,
/// };
/// let out = run(&spec, &Outputs::default(), &Progress::new(60, "sh", true)).unwrap();
/// assert_eq!(out.summary.steps, 60);
/// assert_eq!(out.summary.samples, 50);
/// assert!(out.summary.peak_s > 0.0);
/// ```
pub fn run(spec: &RunSpec, outputs: &Outputs, progress: &Progress) -> Result<RunOutput, BoxError> {
    spec.validate()?;
    let grid = spec.grid()?;
    let mut solver = Solver::new(grid, &spec.params, spec.numerics, spec.seed)?;
    if spec.initial_amplitude > 0.0 {
        solver.set_random_field(spec.initial_amplitude, spec.seed);
    }
    let (steps, transient) = spec.steps();
    let mut spectrum = SpectrumObserver::new(grid, steps, transient, outputs.spectrum_npy.clone());
    let mut snapshots = (spec.snapshots > 0
        || outputs.field_npz.is_some()
        || outputs.field_png.is_some())
    .then(|| {
        SnapshotObserver::new(
            grid,
            steps,
            spec.snapshots,
            outputs.field_npz.clone(),
            outputs.field_png.clone(),
        )
    });
    let start = Instant::now();
    for step in 1..=steps {
        solver.step();
        sample_at_end(&mut spectrum, &solver, step - 1)?;
        if let Some(s) = snapshots.as_mut() {
            sample_at_end(s, &solver, step - 1)?;
        }
        if step % 64 == 0 || step == steps {
            check_finite(&solver, spec.numerics.dt)?;
        }
        if step % 64 == 0 {
            progress.inc(64);
        }
    }
    let wall_seconds = start.elapsed().as_secs_f64();
    if let Some(s) = snapshots.as_mut() {
        s.finish(&solver);
    }
    let total = spectrum.average();
    let batches = spectrum.batches();
    let radial = total.radial();
    let skip = usize::from(radial.k.first().is_some_and(|&k| k == 0.0));
    let nb = batches.len() as f64;
    let s_err: Vec<f64> = (skip..radial.k.len())
        .map(|i| {
            let m = batches.iter().map(|b| b[i]).sum::<f64>() / nb;
            let var = batches.iter().map(|b| (b[i] - m).powi(2)).sum::<f64>() / (nb - 1.0);
            (var / nb).sqrt()
        })
        .collect();
    let k = radial.k[skip..].to_vec();
    let s = radial.value[skip..].to_vec();
    let mode_density: Vec<f64> = radial.weight[skip..]
        .iter()
        .map(|w| w / grid.volume())
        .collect();
    let below = spec.params.epsilon < 0.0 && spec.params.noise > 0.0;
    let s_linear = below.then(|| {
        total
            .radial_of(|k| spec.params.linear_structure_factor(k))
            .value[skip..]
            .to_vec()
    });
    let peak = find_peak(&k, &s).ok();
    let linear_peak = s_linear.as_ref().and_then(|l| find_peak(&k, l).ok());
    let mut last = SpectrumAverage::new(grid);
    last.sample(&solver);
    let order = last
        .peak()
        .ok()
        .and_then(|p| last.orientation(p.x, (0.25 * spec.params.k0).max(shell_width(&grid))));
    let samples = total.samples();
    let summary = Summary {
        peak_k: peak.map_or(f64::NAN, |p| p.x),
        peak_s: peak.map_or(f64::NAN, |p| p.height),
        width: peak.and_then(|p| p.fwhm),
        linear_peak_s: below.then(|| spec.params.noise / spec.params.epsilon.abs()),
        linear_width: linear_peak.and_then(|p| p.fwhm),
        rms: spectrum.rms(),
        order,
        steps,
        samples,
        wall_seconds,
    };
    Ok(RunOutput {
        grid,
        k,
        s,
        s_err,
        mode_density,
        s_linear,
        spectrum,
        snapshots,
        summary,
    })
}

/// Stops a run whose field is no longer a finite number, or so large that its
/// structure factor `|ψ̂|²` would overflow.
fn check_finite(solver: &Solver, dt: f64) -> Result<(), SolverError> {
    let rms = solver.rms();
    if (rms * rms).is_finite() {
        Ok(())
    } else {
        Err(SolverError::Diverged {
            rms,
            time: solver.time(),
            step: solver.steps(),
            dt,
        })
    }
}

/// Where a run's outputs go; every path optional.
#[derive(Debug, Clone, Default)]
pub struct Outputs {
    /// Radial spectrum CSV `k,S,S_err[,S_linear],mode_density`.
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

/// A validated Swift–Hohenberg run and where its outputs go.
#[derive(Debug, Clone)]
pub struct ShJob {
    spec: RunSpec,
    source: String,
    outputs: Outputs,
}

impl ShJob {
    /// The one way in, for scenes and the command line alike: checks `spec`
    /// ([`RunSpec::validate`]); `source` (scene file or command line) goes
    /// into every file's provenance.
    pub fn new(spec: RunSpec, source: String, outputs: Outputs) -> Result<Self, SolverError> {
        spec.validate()?;
        Ok(Self {
            spec,
            source,
            outputs,
        })
    }

    /// The run.
    pub fn spec(&self) -> &RunSpec {
        &self.spec
    }

    /// Runs the solver with a progress bar.
    pub fn compute(&self, quiet: bool) -> Result<RunOutput, BoxError> {
        let (steps, _) = self.spec.steps();
        let progress = Progress::new(steps, "swift-hohenberg", quiet);
        let out = run(&self.spec, &self.outputs, &progress)?;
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
                &self.provenance("time-averaged radially averaged structure factor S(k) = <|psi_hat|^2>/L^2; S_err: batch-means standard error; mode_density: Fourier modes of the shell per unit area, <psi^2> = sum of mode_density*S")
                    .with("samples", out.summary.samples),
            )?;
            files.push(path);
        }
        let fig = spectrum_figure(&out.k, &out.s, out.s_linear.as_deref(), &self.spec.params);
        ctx.save_figure(&fig, [&o.png, &o.svg], &mut files)?;
        let provenance = self.provenance("Swift–Hohenberg run");
        let sink = Sink {
            dir: &ctx.out_dir,
            suffix: "",
            provenance: &provenance,
        };
        if let Some(s) = &out.snapshots {
            files.extend(s.write(&sink)?);
        }
        files.extend(out.spectrum.write(&sink)?);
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

/// `k,S,S_err[,S_linear],mode_density` table of a run.
pub fn spectrum_csv(out: &RunOutput) -> Csv {
    let mut csv = if out.s_linear.is_some() {
        Csv::new(&["k", "S", "S_err", "S_linear", "mode_density"])
    } else {
        Csv::new(&["k", "S", "S_err", "mode_density"])
    };
    for i in 0..out.k.len() {
        let (k, s, e, m) = (out.k[i], out.s[i], out.s_err[i], out.mode_density[i]);
        match &out.s_linear {
            Some(l) => csv.push(&[k, s, e, l[i], m]),
            None => csv.push(&[k, s, e, m]),
        }
    }
    csv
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
        crate::scene::given(&[
            &o.csv,
            &o.png,
            &o.svg,
            &o.field_npz,
            &o.field_png,
            &o.spectrum_npy,
            &o.json,
        ])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let out = self.compute(ctx.quiet)?;
        let mut report = RunReport::default();
        report.lines.push(summary_line(&out));
        report.numbers = crate::scene::scalars(&out.summary)?;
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
