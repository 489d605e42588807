//! A complete run: transient, time-averaged structure factor with batch-means
//! errors, snapshots and pattern observables. Shared by scenes and the CLI.

use std::time::Instant;

use serde::Serialize;

use super::observe::{SpectrumAverage, shell_width};
use super::{Grid, Numerics, Params, Scheme, Solver, SolverError};
use crate::analysis::order::Orientation;
use crate::analysis::peak::find_peak;
use crate::error::{ParamError, require, require_memory};
use crate::output::Progress;

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Physical parameters.
    pub params: Params,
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

/// Number of batches for the batch-means standard error of the spectrum.
pub const BATCHES: usize = 10;

impl RunSpec {
    /// The grid of this run.
    pub fn grid(&self) -> Result<Grid, SolverError> {
        let l = self.periods * 2.0 * std::f64::consts::PI / self.params.k0;
        Grid::new(self.n, self.n, l, l)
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
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The grid.
    pub grid: Grid,
    /// Shell wavenumbers (k = 0 shell excluded).
    pub k: Vec<f64>,
    /// Time-averaged radial S(k).
    pub s: Vec<f64>,
    /// Batch-means standard error of `s`.
    pub s_err: Vec<f64>,
    /// Linear theory binned into the same shells (below onset with noise only).
    pub s_linear: Option<Vec<f64>>,
    /// Time-averaged full-plane S, `ny × nx`, zero wavenumber at `(ny/2, nx/2)`.
    pub spectrum_2d: Vec<f64>,
    /// Snapshots `(time, field)`.
    pub snapshots: Vec<(f64, Vec<f64>)>,
    /// Summary numbers.
    pub summary: Summary,
}

/// Runs `spec`, advancing `progress` by one unit per step.
pub fn run(spec: &RunSpec, progress: &Progress) -> Result<RunOutput, SolverError> {
    spec.validate()?;
    let grid = spec.grid()?;
    let mut solver = Solver::new(grid, &spec.params, spec.numerics, spec.seed)?;
    if spec.initial_amplitude > 0.0 {
        solver.set_random_field(spec.initial_amplitude, spec.seed);
    }
    let (steps, transient) = spec.steps();
    let per_batch = (steps - transient) / BATCHES as u64;
    let snap_every = if spec.snapshots > 0 {
        (steps / spec.snapshots as u64).max(1)
    } else {
        0
    };
    let mut snapshots = Vec::new();
    let mut total = SpectrumAverage::new(grid);
    let mut batches: Vec<Vec<f64>> = Vec::with_capacity(BATCHES);
    let mut batch = SpectrumAverage::new(grid);
    let mut rms2 = 0.0;
    let start = Instant::now();
    for step in 1..=steps {
        solver.step();
        if step > transient {
            total.sample(&solver);
            batch.sample(&solver);
            rms2 += solver.rms().powi(2);
            if batch.samples() == per_batch && batches.len() < BATCHES {
                batches.push(batch.radial().value);
                batch = SpectrumAverage::new(grid);
            }
        }
        if snap_every > 0
            && (step % snap_every == 0 || step == steps)
            && snapshots.len() < spec.snapshots
        {
            snapshots.push((solver.time(), solver.field()));
        }
        if step % 64 == 0 || step == steps {
            check_finite(&solver, spec.numerics.dt)?;
        }
        if step % 64 == 0 {
            progress.inc(64);
        }
    }
    let wall_seconds = start.elapsed().as_secs_f64();
    if spec.snapshots > 0 && snapshots.last().is_none_or(|(t, _)| *t < solver.time()) {
        if snapshots.len() == spec.snapshots {
            snapshots.pop();
        }
        snapshots.push((solver.time(), solver.field()));
    }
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
        rms: (rms2 / samples.max(1) as f64).sqrt(),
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
        s_linear,
        spectrum_2d: full_plane_array(&grid, &total.mean()),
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

/// Unfolds a half-plane per-mode array into the full `ny × nx` plane with the
/// zero wavenumber at `(ny/2, nx/2)`.
pub fn full_plane_array(grid: &Grid, half: &[f64]) -> Vec<f64> {
    let (nx, ny) = (grid.nx, grid.ny);
    let mut out = vec![0.0; nx * ny];
    let wrap = |m: i64, n: usize| ((m + (n / 2) as i64).rem_euclid(n as i64)) as usize;
    for ikx in 0..grid.nkx() {
        for iy in 0..ny {
            let v = half[grid.index(ikx, iy)];
            let (mx, my) = (ikx as i64, grid.my(iy));
            out[wrap(my, ny) * nx + wrap(mx, nx)] = v;
            out[wrap(-my, ny) * nx + wrap(-mx, nx)] = v;
        }
    }
    out
}
