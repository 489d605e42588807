//! The completely inelastic ball on an oscillating plate, and its finite-restitution
//! relative: the centre-of-mass model of a vibrated granular layer.
//!
//! The plate moves as `z_p = A sin ωt`; gravity pulls the ball down. In units of
//! `A` and `1/ω` the plate is `sin θ` and gravity is `1/Γ`. A ball resting on the
//! plate leaves when the plate's acceleration falls to `−g`, i.e. at `sin θ = 1/Γ`
//! with the plate moving up (Mehta & Luck, PRL 65, 393, 1990). It then flies freely
//! until it meets the plate again ([`flight`]); with `e = 0` it takes the plate's
//! velocity and either leaves at once (when `sin θ > 1/Γ`) or rides the plate to the
//! next take-off. With `0 < e < 1` it bounces, and sequences of bounces can
//! accumulate in finite time — chattering — which [`sim`] sums in closed form
//! (Luck & Mehta, PRE 48, 3988, 1993).
//!
//! On top of the flights: periodic attractors and their stability ([`orbit`];
//! for `e > 0` Newton on the exact impact map, [`impact`]), bifurcation diagrams
//! over Γ ([`sweep`]), exact location of the transitions between attractors
//! ([`transitions`], and [`bouncing`] for `e > 0`), coexisting attractors and
//! their basins ([`basins`]) and the map of orbit types over (Γ, e) ([`map`]).
//!
//! In the granular layer (Melo, Umbanhowar & Swinney, PRL 75, 3838, 1995; Moon et
//! al., PRE 65, 011301, 2001) these transitions line up with the pattern
//! sequence: f/2 squares and stripes while the flight is shorter than a period,
//! hexagons near the period doubling, flat layers near the soft landing, and f/4
//! patterns when the flight passes two periods.
//!
//! # References
//! - A. Mehta and J. M. Luck, Phys. Rev. Lett. 65, 393 (1990).
//! - J. M. Luck and A. Mehta, Phys. Rev. E 48, 3988 (1993).
//! - S. J. Moon et al., Phys. Rev. E 65, 011301 (2001).

pub mod basins;
pub mod bouncing;
pub mod flight;
pub mod impact;
pub mod locate;
pub mod map;
pub mod orbit;
pub mod scene;
pub mod sim;
pub mod sweep;
pub mod transitions;

pub use orbit::{Attractor, Orbit, find_attractor};
pub use sim::{Ball, ChatterMode, Flight, Outcome, Tolerances};

use crate::error::{ParamError, require, short};
use thiserror::Error;

/// Largest plate acceleration Γ accepted: vibrated layers are driven at a few g,
/// and at Γ = 100 a flight already lasts about 30 drive periods.
pub const MAX_GAMMA: f64 = 100.0;

/// The two physical parameters of the ball.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BallParams {
    /// Dimensionless plate acceleration `Γ = Aω²/g`.
    pub gamma: f64,
    /// Coefficient of restitution `e` against the plate, `0 ≤ e < 1`.
    pub restitution: f64,
}

impl BallParams {
    /// Checks the restitution and that Γ is finite.
    pub fn validate(&self) -> Result<(), ParamError> {
        let e = self.restitution;
        require(
            "restitution",
            e,
            "0 <= restitution < 1",
            (0.0..1.0).contains(&e),
        )?;
        require(
            "gamma",
            self.gamma,
            "a finite gamma >= 0, at most 100",
            (0.0..=MAX_GAMMA).contains(&self.gamma),
        )
    }

    /// As [`validate`](Self::validate), and Γ > 1 so that the ball leaves the plate.
    pub fn validate_flying(&self) -> Result<(), ParamError> {
        require(
            "gamma",
            self.gamma,
            "a finite gamma > 1, at most 100 (at gamma <= 1 the plate never accelerates down faster than g, so the ball never leaves it)",
            self.gamma > 1.0 && self.gamma <= MAX_GAMMA,
        )?;
        self.validate()
    }
}

/// Errors of the ball model.
#[derive(Debug, Error)]
pub enum BallError {
    /// A parameter out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A flight whose contact could not be bracketed (non-finite state).
    #[error("no contact found for a flight launched at phase {theta} rad at gamma = {gamma}")]
    Flight {
        /// Γ of the run.
        gamma: f64,
        /// Launch phase.
        theta: f64,
    },
}

/// Checks a Γ range: a finite `gamma_min >= 0`, and a finite `gamma_max` above
/// both `gamma_min` and 1. `note` is appended to the allowed range of `gamma_max`
/// in the error message.
pub(crate) fn check_gamma_range(
    gamma_min: f64,
    gamma_max: f64,
    note: &str,
) -> Result<(), ParamError> {
    require(
        "gamma_min",
        gamma_min,
        "a finite gamma_min >= 0, at most 100",
        (0.0..=MAX_GAMMA).contains(&gamma_min),
    )?;
    require(
        "gamma_max",
        gamma_max,
        &format!(
            "gamma_max > gamma_min = {} and gamma_max > 1, at most 100{note}",
            short(gamma_min)
        ),
        gamma_max > gamma_min && gamma_max > 1.0 && gamma_max <= MAX_GAMMA,
    )
}
