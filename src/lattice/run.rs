//! A measurement run: equilibrate, then advance while recording observables.

use serde::Serialize;

use super::dispersion::Direction;
use super::params::non_negative;
use super::spectrum::{MeasuredPoint, ModeRecorder, ProbeGroup, measure_groups, probe_groups};
use super::structure::{bragg_and_ring, defect_count};
use super::{Langevin, Lattice, LatticeError, LatticeParams, rng};
use crate::error::{ParamError, require, require_memory};

/// How to run the lattice.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Time step `dt > 0` with `ω_max dt < 2`.
    pub dt: f64,
    /// Time spent equilibrating before recording (`≥ 0`).
    pub equilibrate: f64,
    /// Time recorded after equilibration (`> 0`).
    pub duration: f64,
    /// Steps between recorded frames (`≥ 1`).
    pub sample_every: usize,
    /// Seed of the random streams.
    pub seed: u64,
}

/// What to record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Record {
    /// Space–time spectrum along \[10\] and \[11\] and its branch peaks.
    pub dispersion: bool,
    /// Defect count and Bragg/ring intensities each frame.
    pub structure: bool,
    /// Absolute positions of every site each frame (peak tracks).
    pub tracks: bool,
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

impl RunSpec {
    /// Check the fields against the lattice they will drive.
    pub fn validate(&self, p: &LatticeParams) -> Result<(), ParamError> {
        let limit = 2.0 / p.omega_max();
        require(
            "run.dt",
            self.dt,
            &format!("0 < dt < 2/omega_max = {limit:.4}"),
            self.dt > 0.0 && self.dt < limit,
        )?;
        require(
            "run.equilibrate",
            self.equilibrate,
            ">= 0 and at most 1e8 steps",
            self.equilibrate >= 0.0 && self.equilibrate / self.dt <= 1e8,
        )?;
        require(
            "run.duration",
            self.duration,
            "> 0 and at most 1e8 steps",
            self.duration > 0.0 && self.duration / self.dt <= 1e8,
        )?;
        require(
            "run.sample_every",
            self.sample_every as f64,
            "an integer from 1 to the run's steps",
            self.sample_every >= 1
                && self.sample_every as f64 <= (self.duration / self.dt).max(1.0),
        )
    }

    /// What a run of `p` recording `record` will hold, in bytes: the lattice's
    /// state, and per frame its summary, the positions of every site and their
    /// rows in the peaks CSV (tracks), and the probed modes (dispersion).
    pub fn memory_bytes(&self, p: &LatticeParams, record: Record) -> f64 {
        let sites = (p.n * p.n) as f64;
        let frames = ((self.duration / self.dt).round().max(1.0) / self.sample_every as f64).ceil();
        let mut per_frame = 200.0;
        if record.tracks {
            per_frame += sites * (16.0 + 2.0 * 60.0);
        }
        if record.dispersion {
            per_frame += 8.0 * p.n as f64 * 16.0;
        }
        sites * 100.0 + frames * per_frame
    }

    /// Refuses a run whose [`RunSpec::memory_bytes`] is above the limit.
    pub fn check_memory(&self, p: &LatticeParams, record: Record) -> Result<(), ParamError> {
        require_memory(
            &format!(
                "a {n} x {n} lattice run recording {} frames",
                ((self.duration / self.dt).round().max(1.0) / self.sample_every as f64).ceil(),
                n = p.n
            ),
            self.memory_bytes(p, record),
            "sample less often (run.sample_every), run shorter, or use a smaller lattice",
        )
    }
}

/// Run `params` with `bath` (`None`: conservative Verlet from Maxwell velocities at
/// `initial_temperature`). Calls `progress(fraction)` now and then.
pub fn run(
    params: &LatticeParams,
    bath: Option<&Langevin>,
    initial_temperature: f64,
    spec: &RunSpec,
    record: Record,
    mut progress: impl FnMut(f64),
) -> Result<RunResult, LatticeError> {
    params.validate()?;
    spec.validate(params)?;
    if let Some(b) = bath {
        b.validate()?;
    }
    non_negative("initial_temperature", initial_temperature)?;
    spec.check_memory(params, record)?;
    let mut rng = rng(spec.seed, 0);
    let mut lattice = Lattice::new(*params);
    let start_t = bath.map_or(initial_temperature, |b| b.temperature);
    lattice.randomize_velocities(start_t, &mut rng);

    let eq_steps = (spec.equilibrate / spec.dt).round() as usize;
    let steps = ((spec.duration / spec.dt).round() as usize).max(1);
    let total = eq_steps + steps;
    let mut step = |lattice: &mut Lattice| match bath {
        Some(b) => lattice.baoab_step(spec.dt, b, &mut rng),
        None => lattice.verlet_step(spec.dt),
    };
    let tick = (total / 100).max(1);
    for i in 0..eq_steps {
        step(&mut lattice);
        if i % tick == 0 {
            progress(i as f64 / total as f64);
        }
    }

    let n = params.n;
    let groups: Vec<ProbeGroup> = if record.dispersion {
        [Direction::D10, Direction::D11]
            .into_iter()
            .flat_map(|d| probe_groups(d, n))
            .collect()
    } else {
        Vec::new()
    };
    let mut recorder = ModeRecorder::new(
        n,
        groups
            .iter()
            .flat_map(|g| g.probes.iter().copied())
            .collect(),
    );
    let mut frames = Vec::new();
    let mut tracks = Vec::new();
    for i in 0..steps {
        step(&mut lattice);
        if (i + 1) % spec.sample_every == 0 {
            if record.dispersion {
                recorder.record(lattice.displacements());
            }
            if record.tracks {
                tracks.push(lattice.positions());
            }
            let (defect_fraction, bragg, ring) = if record.structure {
                let (b, r) = bragg_and_ring(&lattice.positions(), params.a);
                (
                    Some(defect_count(&lattice) as f64 / (n * n) as f64),
                    Some(b),
                    Some(r),
                )
            } else {
                (None, None, None)
            };
            frames.push(Frame {
                // Step count times dt: exact frame times for the fit's uniform-grid check.
                t: (eq_steps + i + 1) as f64 * spec.dt,
                lindemann: lattice.lindemann(),
                kinetic_temperature: lattice.kinetic_temperature(),
                energy: lattice.energy(),
                defect_fraction,
                bragg,
                ring,
            });
        }
        if (eq_steps + i).is_multiple_of(tick) {
            progress((eq_steps + i) as f64 / total as f64);
        }
    }
    progress(1.0);
    let count = frames.len().max(1) as f64;
    let lindemann = frames.iter().map(|f| f.lindemann).sum::<f64>() / count;
    let kinetic_temperature = frames.iter().map(|f| f.kinetic_temperature).sum::<f64>() / count;
    let dispersion = if record.dispersion {
        measure_groups(
            &groups,
            recorder.series(),
            n,
            params.a,
            spec.dt * spec.sample_every as f64,
        )
    } else {
        Vec::new()
    };
    Ok(RunResult {
        frames,
        lindemann,
        kinetic_temperature,
        dispersion,
        tracks,
    })
}
