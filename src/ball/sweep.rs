//! Bifurcation diagrams: the ball's flights sampled over a range of Γ.
//!
//! For each Γ on an evenly spaced grid the ball starts at rest, a transient of
//! flights is discarded, and the next flights are recorded. The Γ values run in
//! parallel (rayon) a chunk at a time, and [`stream`] hands each Γ's samples
//! on in grid order whatever the thread count, so that a diagram of millions
//! of flights is written and histogrammed without ever being held whole.
//!
//! With `basins` set, each Γ instead scans a grid of initial conditions
//! ([`super::basins`]) and records the flights of every attractor found, each
//! tagged with its rank (0 for the largest basin) and basin fraction, so that a
//! figure can colour coexisting attractors apart.

use super::basins::{BasinOptions, scan};
use super::orbit::{Attractor, SearchOptions, classify_flights};
use super::params::{BallError, BallParams, check_gamma_range};
use super::sim::{Ball, Tolerances};
use crate::error::{ParamError, require_count, require_memory};
use crate::output::Progress;
use rayon::prelude::*;
use std::f64::consts::TAU;

/// What to sweep.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepOptions {
    /// Lowest Γ (values ≤ 1 give no flights and are skipped).
    pub gamma_min: f64,
    /// Highest Γ, above `gamma_min` and above 1.
    pub gamma_max: f64,
    /// Number of Γ values, including both ends.
    pub steps: usize,
    /// Flights discarded at each Γ.
    pub transient: usize,
    /// Flights recorded at each Γ.
    pub impacts: usize,
    /// Coefficient of restitution.
    pub restitution: f64,
    /// Scan these initial conditions at each Γ and record every attractor found
    /// (`None`: from rest only).
    #[serde(default)]
    pub basins: Option<BasinOptions>,
}

impl SweepOptions {
    /// The attractor search of a sweep: the default, after its transient.
    pub fn search(&self) -> SearchOptions {
        SearchOptions {
            transient: self.transient,
            ..SearchOptions::default()
        }
    }
}

impl Default for SweepOptions {
    fn default() -> Self {
        Self {
            gamma_min: 1.0,
            gamma_max: 11.0,
            steps: 2000,
            transient: 500,
            impacts: 64,
            restitution: 0.0,
            basins: None,
        }
    }
}

/// Bytes [`diagram`] holds per recorded flight (the streamed job holds only
/// a chunk of Γ values): the sample and its CSV row.
const BYTES_PER_SAMPLE: f64 = 64.0 + 110.0;

/// Γ values computed in parallel per thread before their samples are handed on.
const CHUNK_PER_THREAD: usize = 4;

impl SweepOptions {
    /// Checks the range and counts.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_gamma_range(
            self.gamma_min,
            self.gamma_max,
            " (the ball flies only for gamma > 1)",
        )?;
        require_count("steps", self.steps as u64, 2, 1_000_000, "")?;
        require_count("transient", self.transient as u64, 0, 1_000_000, " flights")?;
        require_count("impacts", self.impacts as u64, 1, 100_000, " flights")?;
        let runs = self.basins.map_or(1, |b| b.runs());
        if let Some(b) = &self.basins {
            b.validate()?;
        }
        let samples = self.steps as f64 * self.impacts as f64 * runs as f64;
        require_memory(
            &format!(
                "a diagram of {} Γ values × {} flights",
                self.steps, self.impacts
            ),
            samples * BYTES_PER_SAMPLE,
            "record fewer flights (impacts) or fewer Γ values (steps)",
        )?;
        BallParams {
            gamma: self.gamma_max,
            restitution: self.restitution,
        }
        .validate()
    }

    /// The Γ grid.
    pub fn gammas(&self) -> Vec<f64> {
        let n = self.steps;
        (0..n)
            .map(|i| self.gamma_min + (self.gamma_max - self.gamma_min) * i as f64 / (n - 1) as f64)
            .collect()
    }
}

/// One recorded flight of a bifurcation diagram.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Sample {
    /// Γ.
    pub gamma: f64,
    /// Index of the flight among those recorded at this Γ.
    pub sample: usize,
    /// Flight duration in drive periods.
    pub flight_periods: f64,
    /// Take-off phase in cycles, `[0, 1)`.
    pub takeoff_phase: f64,
    /// Landing phase in cycles, `[0, 1)`.
    pub landing_phase: f64,
    /// Impact speed relative to the plate in units of `Aω`.
    pub impact_velocity: f64,
    /// Rank of the attractor at this Γ, 0 for the largest basin (always 0
    /// without a basin scan).
    pub attractor: usize,
    /// Fraction of the scanned initial conditions reaching it (1 without a scan).
    pub basin_fraction: f64,
}

/// Column names of the diagram's CSV, in order.
pub const CSV_COLUMNS: [&str; 6] = [
    "gamma",
    "sample",
    "flight_periods",
    "takeoff_phase",
    "landing_phase",
    "impact_velocity",
];

/// Column names of the diagram's CSV with a basin scan, in order.
pub const CSV_COLUMNS_BASINS: [&str; 8] = [
    "gamma",
    "sample",
    "flight_periods",
    "takeoff_phase",
    "landing_phase",
    "impact_velocity",
    "attractor",
    "basin_fraction",
];

impl Sample {
    /// The CSV row, in [`CSV_COLUMNS`] order.
    pub fn row(&self) -> [f64; 6] {
        [
            self.gamma,
            self.sample as f64,
            self.flight_periods,
            self.takeoff_phase,
            self.landing_phase,
            self.impact_velocity,
        ]
    }

    /// The CSV row, in [`CSV_COLUMNS_BASINS`] order.
    pub fn row_basins(&self) -> [f64; 8] {
        let [a, b, c, d, e, f] = self.row();
        [a, b, c, d, e, f, self.attractor as f64, self.basin_fraction]
    }
}

fn to_sample(gamma: f64, sample: usize, f: &super::sim::Flight) -> Sample {
    Sample {
        gamma,
        sample,
        flight_periods: f.periods(),
        takeoff_phase: f.takeoff_theta / TAU,
        landing_phase: f.landing_theta / TAU,
        impact_velocity: f.impact_speed,
        attractor: 0,
        basin_fraction: 1.0,
    }
}

/// The flights of every attractor found by a basin scan at `gamma`, largest
/// basin first, `impacts` of each after a transient from its first start.
fn basin_samples(
    gamma: f64,
    opts: &SweepOptions,
    basins: &BasinOptions,
    tol: Tolerances,
) -> Result<Vec<Sample>, BallError> {
    let params = BallParams {
        gamma,
        restitution: opts.restitution,
    };
    let search = opts.search();
    let mut out = Vec::new();
    for (rank, b) in scan(params, tol, search, basins)?.iter().enumerate() {
        let mut ball = match b.start {
            None => Ball::new(params, tol)?,
            Some((theta, w)) => Ball::launched(params, tol, theta, w)?,
        };
        for _ in 0..opts.transient {
            ball.next_flight()?;
        }
        for sample in 0..opts.impacts {
            let f = ball.next_flight()?;
            out.push(Sample {
                attractor: rank,
                basin_fraction: b.fraction,
                ..to_sample(gamma, sample, &f)
            });
        }
    }
    Ok(out)
}

/// Samples the flights at one Γ (none if Γ ≤ 1) and, for `e = 0`, classifies the
/// attractor from the same run.
pub fn sample_gamma(
    gamma: f64,
    opts: &SweepOptions,
    tol: Tolerances,
) -> Result<(Vec<Sample>, Option<Attractor>), BallError> {
    if gamma <= 1.0 {
        return Ok((Vec::new(), None));
    }
    let params = BallParams {
        gamma,
        restitution: opts.restitution,
    };
    let mut ball = Ball::new(params, tol)?;
    for _ in 0..opts.transient {
        ball.next_flight()?;
    }
    let basin = match &opts.basins {
        Some(b) => Some(basin_samples(gamma, opts, b, tol)?),
        None => None,
    };
    let search = opts.search();
    let classify = opts.restitution == 0.0;
    let n = if classify {
        opts.impacts.max(search.flights_needed())
    } else {
        opts.impacts
    };
    let flights = (0..n)
        .map(|_| ball.next_flight())
        .collect::<Result<Vec<_>, _>>()?;
    let samples = basin.unwrap_or_else(|| {
        flights
            .iter()
            .take(opts.impacts)
            .enumerate()
            .map(|(sample, f)| to_sample(gamma, sample, f))
            .collect()
    });
    let attractor = if classify {
        Some(classify_flights(params, tol, flights, search)?)
    } else {
        None
    };
    Ok((samples, attractor))
}

/// A bifurcation diagram: the samples in grid order, and for `e = 0` the
/// attractor at each Γ > 1 of the grid.
#[derive(Debug, Clone)]
pub struct Diagram {
    /// Recorded flights, in grid order.
    pub samples: Vec<Sample>,
    /// The Γ values > 1 of the grid.
    pub gammas: Vec<f64>,
    /// The attractor at each of `gammas` (empty for `e > 0`).
    pub attractors: Vec<Attractor>,
}

/// The diagram Γ by Γ: `prepare` turns one Γ's samples into what the caller
/// keeps (run in parallel, beside the simulation), `each` receives the samples
/// and that, in grid order. Returns the Γ values > 1 with, for `e = 0`, their
/// attractors ([`Diagram::gammas`], [`Diagram::attractors`]).
pub fn stream<T: Send, E: From<BallError>>(
    opts: &SweepOptions,
    tol: Tolerances,
    progress: &Progress,
    prepare: impl Fn(&[Sample]) -> T + Sync,
    mut each: impl FnMut(Vec<Sample>, T) -> Result<(), E>,
) -> Result<(Vec<f64>, Vec<Attractor>), E> {
    opts.validate().map_err(BallError::from)?;
    let grid = opts.gammas();
    let chunk = CHUNK_PER_THREAD * rayon::current_num_threads().max(1);
    let (mut gammas, mut attractors) = (Vec::new(), Vec::new());
    for part in grid.chunks(chunk) {
        let done: Vec<(Vec<Sample>, Option<Attractor>, T)> = part
            .par_iter()
            .map(|&g| {
                let (samples, attractor) = sample_gamma(g, opts, tol)?;
                let kept = prepare(&samples);
                progress.inc(1);
                Ok((samples, attractor, kept))
            })
            .collect::<Result<_, BallError>>()?;
        for (&g, (samples, attractor, kept)) in part.iter().zip(done) {
            if let Some(a) = attractor {
                gammas.push(g);
                attractors.push(a);
            }
            each(samples, kept)?;
        }
    }
    Ok((gammas, attractors))
}

/// The whole diagram, held in memory.
pub fn diagram(
    opts: &SweepOptions,
    tol: Tolerances,
    progress: &Progress,
) -> Result<Diagram, BallError> {
    let mut samples = Vec::new();
    let (gammas, attractors) = stream(
        opts,
        tol,
        progress,
        |_| (),
        |s, ()| {
            samples.extend(s);
            Ok::<(), BallError>(())
        },
    )?;
    Ok(Diagram {
        samples,
        gammas,
        attractors,
    })
}

/// The diagram's samples alone.
pub fn bifurcation(
    opts: &SweepOptions,
    tol: Tolerances,
    progress: &Progress,
) -> Result<Vec<Sample>, BallError> {
    Ok(diagram(opts, tol, progress)?.samples)
}
