//! The two-parameter map of orbit types over (Γ, e).
//!
//! At each point of an evenly spaced grid the ball starts at rest and the
//! attractor it settles into is named as [`describe`] names it, by its period in cycles: `P1 rest (1
//! flight)` (`e = 0`, a rest every period), `P2 chatter (1 flight)` (`e > 0`, a complete
//! chattering every period), `P2 (2 flights)` (bouncing without rest),
//! `aperiodic`. The points run in parallel (rayon); the result is in grid order.
//! The figure ([`super::figures::map_figure`]) colours the regions by
//! [`category`]: rest once per period of 1 … 5 cycles (a stick for `e = 0`, a
//! complete chattering for `e > 0`: the same superstable orbit through rest),
//! longer rest periods, periodic orbits without rest, aperiodic.

use super::orbit::describe;
use super::orbit::{Attractor, SearchOptions, find_attractor};
use super::params::{BallError, BallParams, check_gamma_range};
use super::sim::Tolerances;
use crate::error::{ParamError, require, require_count};
use crate::output::Progress;
use rayon::prelude::*;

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
    /// The attractor's name, e.g. `P1 chatter (1 flight)`.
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

/// Column names of the map's CSV.
pub const MAP_COLUMNS: [&str; 6] = [
    "gamma",
    "restitution",
    "attractor",
    "flights",
    "period_cycles",
    "rests",
];
