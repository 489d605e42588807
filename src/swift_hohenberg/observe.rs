//! What a Swift–Hohenberg run measures: observers of the running [`Solver`]
//! on the shared [`crate::observe::Observer`] trait, and the spectral
//! averages and pattern observables they are made of.
//!
//! The run's interval is one time step; an observer samples at its end.
//! [`SpectrumObserver`] (the time-averaged structure factor, its batch means
//! and the rms of ψ) is always on, since every run reports its peak;
//! [`SnapshotObserver`] is built only when a run keeps field snapshots.

use std::path::PathBuf;

use serde::Serialize;

use super::figures::field_heatmap;
use super::{Grid, Solver, Transform};
use crate::analysis::order::{Orientation, orientational_order};
use crate::analysis::peak::{Peak, PeakError, find_peak};
use crate::analysis::spectrum::{RadialProfile, radial_average};
use crate::observe::{At, Observer, Sink};
use crate::output::npy::{NpyArray, NpyData, write_npy, write_npz};
use crate::scene::BoxError;

/// Running time average of `S_k = |ψ̂(k)|²/V` over the stored modes.
#[derive(Debug, Clone)]
pub struct SpectrumAverage {
    grid: Grid,
    sum: Vec<f64>,
    samples: u64,
}

impl SpectrumAverage {
    /// An empty average for `grid`.
    pub fn new(grid: Grid) -> Self {
        Self {
            grid,
            sum: vec![0.0; grid.n_modes()],
            samples: 0,
        }
    }

    /// Adds the solver's current state.
    pub fn sample(&mut self, solver: &Solver) {
        solver.add_structure_factor(&mut self.sum);
        self.samples += 1;
    }

    /// Number of samples taken.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Mean `S_k` per stored mode (zeros before the first sample).
    pub fn mean(&self) -> Vec<f64> {
        let n = self.samples.max(1) as f64;
        self.sum.iter().map(|s| s / n).collect()
    }

    /// `(kx, ky, S̄)` over the full plane (each stored mode and, where distinct,
    /// its mirror `−k`).
    pub fn full_plane(&self) -> Vec<(f64, f64, f64)> {
        let mean = self.mean();
        let mut out = Vec::with_capacity(2 * mean.len());
        for ((kx, ky, w), s) in self.grid.modes().zip(mean) {
            out.push((kx, ky, s));
            if w == 2.0 {
                out.push((-kx, -ky, s));
            }
        }
        out
    }

    /// Radially averaged spectrum in shells of width `2π/max(lx, ly)`.
    pub fn radial(&self) -> RadialProfile {
        let mean = self.mean();
        let modes = self
            .grid
            .modes()
            .zip(mean)
            .map(|((kx, ky, w), s)| (kx.hypot(ky), s, w));
        radial_average(modes, shell_width(&self.grid))
    }

    /// Radial average of any per-mode function of `|k|` over the same shells,
    /// e.g. a theory curve, so that it is binned exactly as the data are.
    pub fn radial_of(&self, f: impl Fn(f64) -> f64) -> RadialProfile {
        let modes = self.grid.modes().map(|(kx, ky, w)| {
            let k = kx.hypot(ky);
            (k, f(k), w)
        });
        radial_average(modes, shell_width(&self.grid))
    }

    /// Peak of the radial spectrum (the `k = 0` shell excluded).
    pub fn peak(&self) -> Result<Peak, PeakError> {
        let r = self.radial();
        let start = usize::from(r.k.first().is_some_and(|&k| k == 0.0));
        find_peak(&r.k[start..], &r.value[start..])
    }

    /// Orientational order of the shell `|k − k_peak| ≤ half_width` of the mean spectrum.
    pub fn orientation(&self, k_peak: f64, half_width: f64) -> Option<Orientation> {
        orientational_order(self.full_plane(), k_peak - half_width, k_peak + half_width)
    }
}

/// Shell width used for radial averages on `grid`: the mode spacing `2π/max(lx, ly)`.
pub fn shell_width(grid: &Grid) -> f64 {
    let l = if grid.is_1d() {
        grid.lx
    } else {
        grid.lx.max(grid.ly)
    };
    2.0 * std::f64::consts::PI / l
}

/// Pattern observables of one state.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct PatternSummary {
    /// Root-mean-square of ψ.
    pub rms: f64,
    /// Wavenumber of the strongest shell of the instantaneous spectrum.
    pub peak_k: f64,
    /// Orientational order of the shell within `±k0/4` of `peak_k`.
    pub q2: f64,
    /// Fourfold order.
    pub q4: f64,
    /// Sixfold order.
    pub q6: f64,
}

/// Observables of the solver's current state.
pub fn pattern_summary(solver: &Solver) -> Option<PatternSummary> {
    let mut avg = SpectrumAverage::new(*solver.grid());
    avg.sample(solver);
    let peak = avg.peak().ok()?;
    let o = avg.orientation(peak.x, 0.25 * solver.coefficients().k0)?;
    Some(PatternSummary {
        rms: solver.rms(),
        peak_k: peak.x,
        q2: o.q2,
        q4: o.q4,
        q6: o.q6,
    })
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

/// Number of batches for the batch-means standard error of the spectrum.
pub const BATCHES: usize = 10;

/// The time-averaged structure factor after the transient, the radial
/// spectra of [`BATCHES`] consecutive batches of it (for its standard
/// error) and the mean square of ψ; writes the time-averaged 2D structure
/// factor (NPY, `ny × nx`, `k = 0` at the centre) when a path is given.
#[derive(Debug, Clone)]
pub struct SpectrumObserver {
    transient: u64,
    per_batch: u64,
    total: SpectrumAverage,
    batch: SpectrumAverage,
    batches: Vec<Vec<f64>>,
    rms2: f64,
    npy: Option<PathBuf>,
}

impl SpectrumObserver {
    /// Samples every step after the first `transient` of `steps`.
    pub fn new(grid: Grid, steps: u64, transient: u64, npy: Option<PathBuf>) -> Self {
        Self {
            transient,
            per_batch: (steps - transient) / BATCHES as u64,
            total: SpectrumAverage::new(grid),
            batch: SpectrumAverage::new(grid),
            batches: Vec::with_capacity(BATCHES),
            rms2: 0.0,
            npy,
        }
    }

    /// The average over every sample.
    pub fn average(&self) -> &SpectrumAverage {
        &self.total
    }

    /// The radial spectrum of each completed batch.
    pub fn batches(&self) -> &[Vec<f64>] {
        &self.batches
    }

    /// Root-mean-square of ψ over the samples.
    pub fn rms(&self) -> f64 {
        (self.rms2 / self.total.samples().max(1) as f64).sqrt()
    }
}

impl Observer<Solver> for SpectrumObserver {
    fn moments(&self, interval: u64) -> Vec<f64> {
        if interval >= self.transient {
            vec![1.0]
        } else {
            Vec::new()
        }
    }

    fn sample(&mut self, solver: &Solver, _at: At) -> Result<(), BoxError> {
        self.total.sample(solver);
        self.batch.sample(solver);
        self.rms2 += solver.rms().powi(2);
        if self.batch.samples() == self.per_batch && self.batches.len() < BATCHES {
            self.batches.push(self.batch.radial().value);
            self.batch = SpectrumAverage::new(*solver.grid());
        }
        Ok(())
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        let Some(p) = &self.npy else {
            return Ok(Vec::new());
        };
        let path = sink.dir.join(p);
        let g = self.total.grid;
        let map = full_plane_array(&g, &self.total.mean());
        write_npy(&path, &[g.ny, g.nx], NpyData::F64(&map))?;
        Ok(vec![path])
    }
}

/// Field snapshots `(time, ψ)`, evenly spaced over the run, the last at its
/// end; writes them (NPZ: `field`, snapshots × ny × nx, and `time`) and the
/// last as a diverging heat map when paths are given.
pub struct SnapshotObserver {
    steps: u64,
    every: u64,
    keep: usize,
    tr: Transform,
    snapshots: Vec<(f64, Vec<f64>)>,
    npz: Option<PathBuf>,
    png: Option<PathBuf>,
}

impl SnapshotObserver {
    /// Keeps `keep` snapshots of a run of `steps` steps on `grid`.
    pub fn new(
        grid: Grid,
        steps: u64,
        keep: usize,
        npz: Option<PathBuf>,
        png: Option<PathBuf>,
    ) -> Self {
        Self {
            steps,
            every: if keep > 0 {
                (steps / keep as u64).max(1)
            } else {
                0
            },
            keep,
            tr: Transform::new(grid),
            snapshots: Vec::new(),
            npz,
            png,
        }
    }

    /// The snapshots taken.
    pub fn snapshots(&self) -> &[(f64, Vec<f64>)] {
        &self.snapshots
    }

    fn field(&mut self, solver: &Solver) -> Vec<f64> {
        let mut out = vec![0.0; solver.grid().n_points()];
        self.tr.inverse(solver.spectrum(), &mut out);
        out
    }

    /// At the end of the run: makes the last snapshot the final state.
    pub fn finish(&mut self, solver: &Solver) {
        if self.keep > 0
            && self
                .snapshots
                .last()
                .is_none_or(|(t, _)| *t < solver.time())
        {
            if self.snapshots.len() == self.keep {
                self.snapshots.pop();
            }
            let f = self.field(solver);
            self.snapshots.push((solver.time(), f));
        }
    }
}

impl Observer<Solver> for SnapshotObserver {
    fn moments(&self, interval: u64) -> Vec<f64> {
        let step = interval + 1;
        if self.every > 0
            && (step.is_multiple_of(self.every) || step == self.steps)
            && self.snapshots.len() < self.keep
        {
            vec![1.0]
        } else {
            Vec::new()
        }
    }

    fn sample(&mut self, solver: &Solver, _at: At) -> Result<(), BoxError> {
        let f = self.field(solver);
        self.snapshots.push((solver.time(), f));
        Ok(())
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        let g = self.tr.grid();
        let mut files = Vec::new();
        if let Some(p) = &self.npz {
            let path = sink.dir.join(p);
            let field: Vec<f64> = self
                .snapshots
                .iter()
                .flat_map(|(_, f)| f.iter().copied())
                .collect();
            let time: Vec<f64> = self.snapshots.iter().map(|(t, _)| *t).collect();
            let shape = [self.snapshots.len(), g.ny, g.nx];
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
        if let (Some(p), Some((t, f))) = (&self.png, self.snapshots.last()) {
            let path = sink.dir.join(p);
            field_heatmap(*t, f, g).save(&path)?;
            files.push(path);
        }
        Ok(files)
    }
}
