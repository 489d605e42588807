//! The lattice's observers, on the crate's one observer trait
//! ([`crate::observe::Observer`]).
//!
//! A run hands its [`State`] to each observer at the end of every frame (one
//! interval of `run.sample_every` steps, moment 1.0). The frame log is always
//! kept — the run reports its time averages — and adds the structure columns
//! only when `observe.structure` asks for them; the space–time spectrum
//! ([`DispersionLog`]) and the peak tracks ([`TrackLog`]) are built only when
//! `observe.dispersion` and `observe.tracks` ask for them. Each writes the files
//! its scene names, under [`Sink::dir`], with the run's provenance; the run
//! reads their records back typed through [`LatticeObservers`].

use std::path::PathBuf;
use std::sync::OnceLock;

use super::dispersion::Direction;
use super::figures::{dispersion_figure, lindemann_figure};
use super::params::{Record, RunSpec};
use super::spectrum::{MeasuredPoint, ModeRecorder, ProbeGroup, measure_groups, probe_groups};
use super::structure::{bragg_and_ring, defect_count};
use super::{Lattice, LatticeParams, TimeUnit};
use crate::observe::{At, Observer, Sink};
use crate::output::Csv;
use crate::scene::BoxError;
use serde::Serialize;

/// What a lattice observer sees: the lattice and the time of the sample,
/// counted in steps times `dt` (exact on the frame grid, which the fit of peak
/// tracks checks).
#[derive(Debug, Clone)]
pub struct State {
    /// The lattice.
    pub lattice: Lattice,
    /// The time.
    pub t: f64,
}

/// One recorded frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Frame {
    /// Time.
    pub t: f64,
    /// Instantaneous Lindemann ratio.
    pub lindemann: f64,
    /// Kinetic temperature.
    pub kinetic_temperature: f64,
    /// Total energy.
    pub energy: f64,
    /// Fraction of sites whose neighbour count is not 4 (if recorded).
    pub defect_fraction: Option<f64>,
    /// Mean structure factor `S(G)` at the four Bragg vectors (if recorded).
    pub bragg: Option<f64>,
    /// Mean `S(q)` on the ring `|q| = 2π/a` away from the Bragg directions.
    pub ring: Option<f64>,
}

/// Result of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunResult {
    /// Recorded frames.
    pub frames: Vec<Frame>,
    /// Time-averaged Lindemann ratio.
    pub lindemann: f64,
    /// Time-averaged kinetic temperature.
    pub kinetic_temperature: f64,
    /// Measured branch peaks (empty unless recorded).
    pub dispersion: Vec<MeasuredPoint>,
    /// Positions `R + u` of every site (index `y n + x`) at every frame, if recorded.
    #[serde(skip)]
    pub tracks: Vec<Vec<[f64; 2]>>,
}

/// The files a run's observers write, as its scene names them (relative
/// paths resolve against the run directory).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunFiles {
    /// The frame log (CSV).
    pub frames: Option<PathBuf>,
    /// The measured and analytic branch points (CSV).
    pub dispersion: Option<PathBuf>,
    /// The peak tracks (CSV rows `time,id,x,y`, the input of `lattice fit`).
    pub peaks: Option<PathBuf>,
    /// The dispersion figure.
    pub png: Option<PathBuf>,
    /// The figure of the Lindemann ratio against time.
    pub lindemann_png: Option<PathBuf>,
    /// The unit of the scene's times, named on the figures and in the CSV
    /// headers (`None`: the neutral wording).
    pub time_unit: Option<TimeUnit>,
}

fn resolve(sink: &Sink<'_>, path: &Option<PathBuf>) -> Option<PathBuf> {
    path.as_ref().map(|p| sink.dir.join(p))
}

/// The frame log: time, Lindemann ratio, kinetic temperature and energy of
/// every frame, and the defect fraction and Bragg/ring intensities when asked.
#[derive(Debug, Clone)]
pub struct FrameLog {
    structure: bool,
    frames: Vec<Frame>,
    csv: Option<PathBuf>,
    png: Option<PathBuf>,
    harmonic: Option<f64>,
    unit: Option<TimeUnit>,
}

impl FrameLog {
    /// A log with the structure columns if `structure`, writing `csv` and the
    /// Lindemann figure `png` (with the harmonic mode sum `harmonic`, if known;
    /// times in `unit`).
    pub fn new(
        structure: bool,
        csv: Option<PathBuf>,
        png: Option<PathBuf>,
        harmonic: Option<f64>,
        unit: Option<TimeUnit>,
    ) -> Self {
        Self {
            structure,
            frames: Vec::new(),
            csv,
            png,
            harmonic,
            unit,
        }
    }

    /// The frames recorded.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// Time averages of the Lindemann ratio and the kinetic temperature.
    pub fn means(&self) -> (f64, f64) {
        let count = self.frames.len().max(1) as f64;
        let lindemann = self.frames.iter().map(|f| f.lindemann).sum::<f64>() / count;
        let kinetic = self
            .frames
            .iter()
            .map(|f| f.kinetic_temperature)
            .sum::<f64>()
            / count;
        (lindemann, kinetic)
    }
}

impl Observer<State> for FrameLog {
    fn moments(&self, _: u64) -> Vec<f64> {
        vec![1.0]
    }

    fn sample(&mut self, s: &State, _: At) -> Result<(), BoxError> {
        let l = &s.lattice;
        let (defect_fraction, bragg, ring) = if self.structure {
            let (b, r) = bragg_and_ring(&l.positions(), l.params().a);
            let sites = (l.n() * l.n()) as f64;
            (Some(defect_count(l) as f64 / sites), Some(b), Some(r))
        } else {
            (None, None, None)
        };
        self.frames.push(Frame {
            t: s.t,
            lindemann: l.lindemann(),
            kinetic_temperature: l.kinetic_temperature(),
            energy: l.energy(),
            defect_fraction,
            bragg,
            ring,
        });
        Ok(())
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        let mut files = Vec::new();
        if let Some(path) = resolve(sink, &self.csv) {
            let mut cols = vec!["t", "lindemann", "kinetic_temperature", "energy"];
            if self.structure {
                cols.extend(["defect_fraction", "bragg", "ring"]);
            }
            let mut csv = Csv::new(&cols);
            for f in &self.frames {
                let mut row = vec![f.t, f.lindemann, f.kinetic_temperature, f.energy];
                if self.structure {
                    row.extend([
                        f.defect_fraction.unwrap_or(f64::NAN),
                        f.bragg.unwrap_or(f64::NAN),
                        f.ring.unwrap_or(f64::NAN),
                    ]);
                }
                csv.push(&row);
            }
            csv.write(&path, &sink.provenance("oscillon lattice frames"))?;
            files.push(path);
        }
        if let Some(path) = resolve(sink, &self.png) {
            let series = self.frames.iter().map(|f| (f.t, f.lindemann)).collect();
            lindemann_figure(series, self.means().0, self.harmonic, self.unit).save(&path)?;
            files.push(path);
        }
        Ok(files)
    }
}

/// The space–time spectrum along \[10\] and \[11\]: the chosen Fourier modes
/// of the displacements every frame, and their branch peaks at the end.
pub struct DispersionLog {
    params: LatticeParams,
    groups: Vec<ProbeGroup>,
    recorder: ModeRecorder,
    dt_frame: f64,
    points: OnceLock<Vec<MeasuredPoint>>,
    csv: Option<PathBuf>,
    png: Option<PathBuf>,
    unit: Option<TimeUnit>,
}

impl DispersionLog {
    /// The probes of both directions on `params`' lattice, frames `dt_frame`
    /// apart, writing the branch points to `csv` and their figure to `png`
    /// (frequencies in cycles per `unit`).
    pub fn new(
        params: &LatticeParams,
        dt_frame: f64,
        csv: Option<PathBuf>,
        png: Option<PathBuf>,
        unit: Option<TimeUnit>,
    ) -> Self {
        let groups: Vec<ProbeGroup> = [Direction::D10, Direction::D11]
            .into_iter()
            .flat_map(|d| probe_groups(d, params.n))
            .collect();
        let probes = groups
            .iter()
            .flat_map(|g| g.probes.iter().copied())
            .collect();
        Self {
            params: *params,
            recorder: ModeRecorder::new(params.n, probes),
            groups,
            dt_frame,
            points: OnceLock::new(),
            csv,
            png,
            unit,
        }
    }

    /// The measured branch points (computed once, from the frames so far).
    pub fn points(&self) -> &[MeasuredPoint] {
        self.points.get_or_init(|| {
            measure_groups(
                &self.groups,
                self.recorder.series(),
                self.params.n,
                self.params.a,
                self.dt_frame,
            )
        })
    }
}

impl Observer<State> for DispersionLog {
    fn moments(&self, _: u64) -> Vec<f64> {
        vec![1.0]
    }

    fn sample(&mut self, s: &State, _: At) -> Result<(), BoxError> {
        self.recorder.record(s.lattice.displacements());
        self.points.take();
        Ok(())
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        let mut files = Vec::new();
        if let Some(path) = resolve(sink, &self.csv) {
            let mut csv = Csv::new(&["direction", "branch", "k", "f_measured", "f_analytic"]);
            for m in self.points() {
                let exact = m.analytic_frequency(&self.params);
                csv.push_fields(&[
                    format!("[{}]", m.dir.label()),
                    (if m.transverse { "T" } else { "L" }).to_string(),
                    m.k.to_string(),
                    m.f.to_string(),
                    exact.to_string(),
                ]);
            }
            csv.write(
                &path,
                &sink.provenance("oscillon lattice dispersion, measured and analytic"),
            )?;
            files.push(path);
        }
        if let Some(path) = resolve(sink, &self.png) {
            dispersion_figure(
                &self.params,
                self.points(),
                "oscillon lattice dispersion",
                self.unit,
            )
            .save(&path)?;
            files.push(path);
        }
        Ok(files)
    }
}

/// Peak tracks: the position `R + u` of every site at every frame.
#[derive(Debug, Clone, Default)]
pub struct TrackLog {
    times: Vec<f64>,
    positions: Vec<Vec<[f64; 2]>>,
    csv: Option<PathBuf>,
}

impl TrackLog {
    /// A log writing its rows `time,id,x,y` to `csv`.
    pub fn new(csv: Option<PathBuf>) -> Self {
        Self {
            csv,
            ..Self::default()
        }
    }
}

impl Observer<State> for TrackLog {
    fn moments(&self, _: u64) -> Vec<f64> {
        vec![1.0]
    }

    fn sample(&mut self, s: &State, _: At) -> Result<(), BoxError> {
        self.times.push(s.t);
        self.positions.push(s.lattice.positions());
        Ok(())
    }

    fn write(&self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        let Some(path) = resolve(sink, &self.csv) else {
            return Ok(Vec::new());
        };
        let mut csv = Csv::new(&["time", "id", "x", "y"]);
        for (&t, frame) in self.times.iter().zip(&self.positions) {
            for (id, p) in frame.iter().enumerate() {
                csv.push(&[t, id as f64, p[0], p[1]]);
            }
        }
        csv.write(
            &path,
            &sink.provenance("oscillon peak tracks (time,id,x,y), input of `shaken lattice fit`"),
        )?;
        Ok(vec![path])
    }
}

/// The observers of one run, typed so that the run reads their records back:
/// the frame log always, the others only when recorded.
pub struct LatticeObservers {
    /// The frame log.
    pub frames: FrameLog,
    /// The space–time spectrum, if recorded.
    pub dispersion: Option<DispersionLog>,
    /// The peak tracks, if recorded.
    pub tracks: Option<TrackLog>,
}

impl LatticeObservers {
    /// The observers `record` asks for on `params` run by `spec`, writing
    /// `files` (the frame log's figure shows the harmonic mode sum `harmonic`).
    pub fn new(
        params: &LatticeParams,
        spec: &RunSpec,
        record: Record,
        files: &RunFiles,
        harmonic: Option<f64>,
    ) -> Self {
        let dt_frame = spec.dt * spec.sample_every as f64;
        Self {
            frames: FrameLog::new(
                record.structure,
                files.frames.clone(),
                files.lindemann_png.clone(),
                harmonic,
                files.time_unit,
            ),
            dispersion: record.dispersion.then(|| {
                DispersionLog::new(
                    params,
                    dt_frame,
                    files.dispersion.clone(),
                    files.png.clone(),
                    files.time_unit,
                )
            }),
            tracks: record.tracks.then(|| TrackLog::new(files.peaks.clone())),
        }
    }

    /// Every observer built, in the order they write.
    pub fn list(&mut self) -> Vec<&mut dyn Observer<State>> {
        let mut list: Vec<&mut dyn Observer<State>> = vec![&mut self.frames];
        if let Some(d) = &mut self.dispersion {
            list.push(d);
        }
        if let Some(t) = &mut self.tracks {
            list.push(t);
        }
        list
    }

    /// Has every observer write its files; returns the files written.
    pub fn write(&mut self, sink: &Sink<'_>) -> Result<Vec<PathBuf>, BoxError> {
        let mut files = Vec::new();
        for o in self.list() {
            files.extend(o.write(sink)?);
        }
        Ok(files)
    }

    /// The records as one result.
    pub fn into_result(self) -> RunResult {
        let (lindemann, kinetic_temperature) = self.frames.means();
        RunResult {
            dispersion: self
                .dispersion
                .as_ref()
                .map_or_else(Vec::new, |d| d.points().to_vec()),
            tracks: self.tracks.map_or_else(Vec::new, |t| t.positions),
            frames: self.frames.frames,
            lindemann,
            kinetic_temperature,
        }
    }
}
