//! The two-parameter map of orbit types over (Γ, e).
//!
//! At each point of an evenly spaced grid the ball starts at rest and the
//! attractor it settles into is named as [`describe`] names it: `P1 rest (1
//! cycle)` (`e = 0`, a rest every period), `chatter (2 cycles)` (`e > 0`, a
//! complete chattering every period), `P2 (2 cycles)` (bouncing without rest),
//! `aperiodic`. The points run in parallel (rayon); the result is in grid order.
//! The figure colours the regions by [`category`]: rest once per period of 1 …
//! 5 cycles (a stick for `e = 0`, a complete chattering for `e > 0`: the same
//! superstable orbit through rest), longer rest periods, periodic orbits
//! without rest, aperiodic.

use super::check_gamma_range;
use super::orbit::describe;
use super::orbit::{Attractor, SearchOptions, find_attractor};
use super::sim::Tolerances;
use super::{BallError, BallParams};
use crate::error::{ParamError, require, require_count};
use crate::output::plot::{Figure, PALETTE, Series};
use crate::output::{Csv, Progress, Provenance};
use crate::scene::{BoxError, Job, RunContext, RunReport};
use rayon::prelude::*;
use std::path::PathBuf;

/// The (Γ, e) grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapOptions {
    /// Lowest Γ (above 1).
    pub gamma_min: f64,
    /// Highest Γ.
    pub gamma_max: f64,
    /// Γ values, both ends included.
    pub gamma_steps: usize,
    /// Lowest restitution.
    pub e_min: f64,
    /// Highest restitution (below 1).
    pub e_max: f64,
    /// Restitution values, both ends included.
    pub e_steps: usize,
}

impl Default for MapOptions {
    fn default() -> Self {
        Self {
            gamma_min: 1.05,
            gamma_max: 11.0,
            gamma_steps: 200,
            e_min: 0.0,
            e_max: 0.9,
            e_steps: 46,
        }
    }
}

impl MapOptions {
    /// Checks the ranges and counts.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_gamma_range(self.gamma_min, self.gamma_max, "")?;
        require(
            "gamma_min",
            self.gamma_min,
            "gamma_min > 1 (the ball flies only for gamma > 1)",
            self.gamma_min > 1.0,
        )?;
        require(
            "e_min",
            self.e_min,
            "0 <= e_min < 1",
            (0.0..1.0).contains(&self.e_min),
        )?;
        require(
            "e_max",
            self.e_max,
            &format!("e_min = {} <= e_max < 1", self.e_min),
            self.e_max >= self.e_min && self.e_max < 1.0,
        )?;
        require_count("gamma_steps", self.gamma_steps as u64, 2, 5000, "")?;
        require_count("e_steps", self.e_steps as u64, 1, 5000, "")?;
        require_count(
            "gamma_steps * e_steps",
            (self.gamma_steps * self.e_steps) as u64,
            2,
            1_000_000,
            " grid points",
        )
    }

    /// The grid points, Γ varying fastest.
    pub fn points(&self) -> Vec<(f64, f64)> {
        let lerp = |a: f64, b: f64, i: usize, n: usize| {
            if n == 1 {
                a
            } else {
                a + (b - a) * i as f64 / (n - 1) as f64
            }
        };
        (0..self.e_steps)
            .flat_map(|j| {
                (0..self.gamma_steps).map(move |i| {
                    (
                        lerp(self.gamma_min, self.gamma_max, i, self.gamma_steps),
                        lerp(self.e_min, self.e_max, j, self.e_steps),
                    )
                })
            })
            .collect()
    }
}

/// The attractor at one grid point.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Γ.
    pub gamma: f64,
    /// Restitution.
    pub restitution: f64,
    /// The attractor's name, e.g. `chatter (1 cycle)`.
    pub kind: String,
    /// Flights per period (0 if aperiodic).
    pub flights: usize,
    /// Cycles per period (0 if aperiodic).
    pub period_cycles: u64,
    /// True if the orbit rests on the plate.
    pub rests: bool,
}

/// The attractor reached from rest at every grid point.
pub fn map(
    opts: &MapOptions,
    tol: Tolerances,
    progress: &Progress,
) -> Result<Vec<Cell>, BallError> {
    opts.validate()?;
    opts.points()
        .par_iter()
        .map(|&(gamma, restitution)| {
            let a = find_attractor(
                BallParams { gamma, restitution },
                tol,
                SearchOptions::default(),
            );
            progress.inc(1);
            let a = a?;
            let (flights, period_cycles, rests) = match &a {
                Attractor::Periodic(o) => (o.flights.len(), o.period_cycles, o.rests()),
                Attractor::Aperiodic(_) => (0, 0, false),
            };
            Ok(Cell {
                gamma,
                restitution,
                kind: describe(&a),
                flights,
                period_cycles,
                rests,
            })
        })
        .collect()
}

/// Longest rest period drawn in a colour of its own; longer ones share one.
const RESTS_DRAWN: u64 = 5;

/// The figure's category of a cell: rest on the plate once per period of `m`
/// cycles (a stick for `e = 0`, a complete chattering for `e > 0`), a bouncing
/// orbit without rest, or aperiodic.
pub fn category(c: &Cell) -> (usize, String) {
    let m = c.period_cycles;
    if c.rests && m <= RESTS_DRAWN {
        (
            m as usize - 1,
            format!("rest, period {m} cycle{}", if m == 1 { "" } else { "s" }),
        )
    } else if c.rests {
        (
            RESTS_DRAWN as usize,
            format!("rest, period > {RESTS_DRAWN} cycles"),
        )
    } else if c.flights > 0 {
        (RESTS_DRAWN as usize + 1, "periodic, no rest".to_string())
    } else {
        (RESTS_DRAWN as usize + 2, "aperiodic".to_string())
    }
}

/// A category's index, label and grid points.
type CategoryPoints = (usize, String, Vec<(f64, f64)>);

/// The map as a scatter of grid points, one colour per [`category`].
pub fn map_figure(cells: &[Cell], opts: &MapOptions) -> Figure {
    let mut fig = Figure::new(
        "Ball on a plate: attractor reached from rest over (Γ, e)",
        "plate acceleration Γ = Aω²/g",
        "coefficient of restitution e",
    );
    fig.size = (1400, 800);
    let pad_g = 0.5 * (opts.gamma_max - opts.gamma_min) / opts.gamma_steps.max(2) as f64;
    let pad_e = 0.5 * (opts.e_max - opts.e_min).max(0.02) / opts.e_steps.max(2) as f64;
    fig.x_range = Some((opts.gamma_min - pad_g, opts.gamma_max + pad_g));
    fig.y_range = Some((opts.e_min - pad_e, opts.e_max + pad_e));
    let radius = (600 / opts.gamma_steps.max(1)).clamp(1, 6) as u32;
    let mut series: Vec<CategoryPoints> = Vec::new();
    for c in cells {
        let (idx, label) = category(c);
        match series.iter_mut().find(|(i, _, _)| *i == idx) {
            Some((_, _, pts)) => pts.push((c.gamma, c.restitution)),
            None => series.push((idx, label, vec![(c.gamma, c.restitution)])),
        }
    }
    series.sort_by_key(|(i, _, _)| *i);
    for (idx, label, pts) in series {
        fig.push(Series::dots(label, pts, idx % PALETTE.len(), radius));
    }
    fig
}

/// Column names of the map's CSV.
pub const MAP_COLUMNS: [&str; 6] = [
    "gamma",
    "restitution",
    "attractor",
    "flights",
    "period_cycles",
    "rests",
];

/// The map job: CSV and figure.
#[derive(Debug, Clone)]
pub struct MapJob {
    /// The grid.
    pub opts: MapOptions,
    /// Accuracy knobs.
    pub tol: Tolerances,
    /// Provenance.
    pub source: String,
    /// CSV output.
    pub csv: Option<PathBuf>,
    /// PNG output.
    pub png: Option<PathBuf>,
    /// SVG output.
    pub svg: Option<PathBuf>,
}

impl Job for MapJob {
    fn summary(&self) -> String {
        let o = &self.opts;
        format!(
            "ball orbit-type map: gamma {}..{} ({} values) × e {}..{} ({} values), from rest",
            o.gamma_min, o.gamma_max, o.gamma_steps, o.e_min, o.e_max, o.e_steps
        )
    }

    fn outputs(&self) -> Vec<PathBuf> {
        crate::scene::given(&[&self.csv, &self.png, &self.svg])
    }

    fn run(&self, ctx: &RunContext) -> Result<RunReport, BoxError> {
        let total = (self.opts.gamma_steps * self.opts.e_steps) as u64;
        let progress = Progress::new(total, "map", ctx.quiet);
        let cells = map(&self.opts, self.tol, &progress)?;
        progress.finish();
        let mut report = RunReport::default();
        report.lines.push(format!(
            "{} grid points; share of the map by category:",
            cells.len()
        ));
        let mut counts: Vec<(usize, String, usize)> = Vec::new();
        for c in &cells {
            let (idx, label) = category(c);
            match counts.iter_mut().find(|(i, _, _)| *i == idx) {
                Some((_, _, n)) => *n += 1,
                None => counts.push((idx, label, 1)),
            }
        }
        counts.sort_by_key(|(i, _, _)| *i);
        for (_, label, n) in counts {
            report.lines.push(format!(
                "  {:<26} {:>5.1}%",
                label,
                100.0 * n as f64 / cells.len() as f64
            ));
        }
        if let Some(p) = &self.csv {
            let path = ctx.path(p);
            let mut csv = Csv::new(&MAP_COLUMNS);
            for c in &cells {
                csv.push_fields(&[
                    format!("{}", c.gamma),
                    format!("{}", c.restitution),
                    c.kind.clone(),
                    c.flights.to_string(),
                    c.period_cycles.to_string(),
                    c.rests.to_string(),
                ]);
            }
            let prov = Provenance::new(
                "ball attractor from rest over (gamma, restitution)",
                &self.source,
            )
            .with("root_tol", self.tol.root);
            csv.write(&path, &prov)?;
            report.files.push(path);
        }
        let fig = map_figure(&cells, &self.opts);
        ctx.save_figure(&fig, [&self.png, &self.svg], &mut report.files)?;
        Ok(report)
    }
}
