//! The peaks of a run's height fields, tracked from frame to frame: the rows
//! `time,id,x,y` that `shaken lattice fit` reads from experiments.
//!
//! Frames are the fields recorded at one phase, one every `every` cycles (2 by
//! default: an f/2 pattern puts its peaks on the same sublattice every other
//! cycle). Each frame is smoothed over `λ/8` and its peaks higher than one
//! standard deviation are linked to the tracks of the frames before within
//! `0.3 λ`, `λ` the run's dominant wavelength (see [`crate::analysis::tracks`]).
//! Time is in drive cycles, so frequencies fitted to the tracks are in units of
//! the drive frequency `f`.

use super::pattern::{HeightFields, HeightSpectrum};
use crate::analysis::tracks::{Frame, TrackPoint, Tracker};
use crate::output::plot::{Figure, Series};
use crate::output::{Csv, Provenance};
use crate::scene::BoxError;
use std::collections::BTreeMap;
use std::path::Path;

/// How to pick and track the peaks; `None` takes the default named.
#[derive(Debug, Clone, PartialEq)]
pub struct PeakOptions {
    /// Phase of the fields to use (default: the first phase recorded).
    pub phase: Option<f64>,
    /// Cycles between frames.
    pub every: u64,
    /// First cycle used (default: the middle of the recorded cycles).
    pub from_cycle: Option<f64>,
    /// Smoothing length, σ (default `λ/8`).
    pub smooth: Option<f64>,
    /// Minimum peak height above the mean, in standard deviations.
    pub min_height: f64,
    /// Longest link from frame to frame, σ (default `0.3 λ`).
    pub max_step: Option<f64>,
    /// Frames a track may miss.
    pub max_gap: usize,
}

impl Default for PeakOptions {
    fn default() -> Self {
        Self {
            phase: None,
            every: 2,
            from_cycle: None,
            smooth: None,
            min_height: 1.0,
            max_step: None,
            max_gap: 2,
        }
    }
}

/// The tracked peaks of a run.
#[derive(Debug, Clone)]
pub struct PeakTracks {
    /// `(cycle, point)` rows in frame order.
    pub rows: Vec<(f64, TrackPoint)>,
    /// Frames used.
    pub frames: usize,
    /// Cycle of the first frame.
    pub first_cycle: f64,
    /// Phase of the fields used.
    pub phase: f64,
    /// Cycles between frames.
    pub every: u64,
    /// The dominant wavelength the defaults are scaled on, σ.
    pub lambda: f64,
    /// Smoothing length used, σ.
    pub smooth: f64,
    /// Longest link used, σ.
    pub max_step: f64,
    /// Tracks started.
    pub tracks: u64,
    /// Tracks present in at least half the frames.
    pub long_tracks: usize,
}

impl PeakTracks {
    /// Tracks the peaks of `fields`.
    pub fn of_fields(fields: &HeightFields, opts: &PeakOptions) -> Result<Self, BoxError> {
        let name = fields.name();
        if opts.every == 0 {
            return Err("--every must be at least 1 cycle".into());
        }
        for (what, v) in [("smoothing length", opts.smooth), ("step", opts.max_step)] {
            if let Some(v) = v
                && !(v.is_finite() && v >= 0.0)
            {
                return Err(format!("the {what} must be a finite length ≥ 0 σ, not {v}").into());
            }
        }
        if !opts.min_height.is_finite() {
            return Err(format!(
                "the minimum peak height must be finite, not {}",
                opts.min_height
            )
            .into());
        }
        let phase = opts.phase.unwrap_or(fields.phase[0]);
        let at_phase: Vec<usize> = (0..fields.cycle.len())
            .filter(|&s| (fields.phase[s] - phase).abs() < 1e-9)
            .collect();
        if at_phase.is_empty() {
            let mut phases = fields.phase.clone();
            phases.sort_by(f64::total_cmp);
            phases.dedup();
            return Err(format!(
                "{name}: no field recorded at phase {phase}; recorded: {phases:?}"
            )
            .into());
        }
        let (spectrum, from) = HeightSpectrum::from_fields(fields, opts.from_cycle)?;
        let lambda = spectrum
            .dominant()
            .map(|d| d.lambda)
            .ok_or_else(|| format!("{name}: no dominant wavelength: the fields are flat"))?;
        let smooth = opts.smooth.unwrap_or(lambda / 8.0);
        let max_step = opts.max_step.unwrap_or(0.3 * lambda);
        let chosen: Vec<usize> = at_phase
            .into_iter()
            .filter(|&s| fields.cycle[s] >= from)
            .collect();
        let Some(&first) = chosen.first() else {
            return Err(format!("{name}: no field at phase {phase} from cycle {from} on").into());
        };
        let first_cycle = fields.cycle[first];
        let frames: Vec<usize> = chosen
            .into_iter()
            .filter(|&s| ((fields.cycle[s] - first_cycle) as u64).is_multiple_of(opts.every))
            .collect();
        let frame = Frame {
            nx: fields.nx,
            ny: fields.ny,
            l: fields.l,
        };
        let mut tracker = Tracker::new(frame, max_step, opts.max_gap);
        let mut rows = Vec::new();
        for &s in &frames {
            let peaks = frame.find(fields.field(s), smooth, opts.min_height);
            let cycle = fields.cycle[s];
            rows.extend(tracker.push(&peaks).into_iter().map(|p| (cycle, p)));
        }
        let mut seen: BTreeMap<u64, usize> = BTreeMap::new();
        for (_, p) in &rows {
            *seen.entry(p.id).or_default() += 1;
        }
        let long_tracks = seen.values().filter(|&&n| 2 * n >= frames.len()).count();
        Ok(Self {
            rows,
            frames: frames.len(),
            first_cycle,
            phase,
            every: opts.every,
            lambda,
            smooth,
            max_step,
            tracks: tracker.tracks_started(),
            long_tracks,
        })
    }

    /// The rows `time,id,x,y` (time in cycles).
    pub fn csv(&self) -> Csv {
        let mut csv = Csv::new(&["time", "id", "x", "y"]);
        for (t, p) in &self.rows {
            csv.push(&[*t, p.id as f64, p.x, p.y]);
        }
        csv
    }

    /// Writes the rows to `path` with `prov`'s header and the tracking settings.
    pub fn write(&self, path: &Path, prov: Provenance) -> std::io::Result<()> {
        let prov = prov
            .with("time", "drive cycles")
            .with("phase", self.phase)
            .with("every", format!("{} cycles", self.every))
            .with("dominant wavelength", format!("{:.3} σ", self.lambda))
            .with("smoothing", format!("{:.3} σ", self.smooth))
            .with("max step", format!("{:.3} σ", self.max_step));
        self.csv().write(path, &prov)
    }

    /// Mean number of peaks per frame.
    pub fn peaks_per_frame(&self) -> f64 {
        self.rows.len() as f64 / self.frames.max(1) as f64
    }

    /// The paths of the tracks present in at least half the frames.
    pub fn figure(&self, title: String) -> Figure {
        let mut paths: BTreeMap<u64, Vec<(f64, f64)>> = BTreeMap::new();
        for (_, p) in &self.rows {
            paths.entry(p.id).or_default().push((p.x, p.y));
        }
        let mut fig = Figure::new(title, "x (σ)", "y (σ)");
        fig.size = (800, 800);
        for (k, (_, pts)) in paths
            .into_iter()
            .filter(|(_, p)| 2 * p.len() >= self.frames)
            .enumerate()
        {
            // Dots: a thick polyline folding back on itself draws miter spikes.
            fig.push(Series::dots("", pts, k, 2).unlabelled());
        }
        fig
    }
}
