//! The ball's parameters ([`BallParams`]) and the checks of every knob a job
//! takes beside them: the restitution alone, a Γ range, the root tolerance and
//! the cycles an orbit draws. Each is checked by one function, whether a
//! scene, the command line or a program filled it. A check fails with a
//! [`ParamError`]; the model's own error, [`BallError`], carries it.

use crate::error::{ParamError, require, require_count, require_memory, short};
use thiserror::Error;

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
    /// Checks that 1 < Γ ≤ 100, so that the ball leaves the plate, and then
    /// the restitution ([`check_restitution`]).
    pub fn validate(&self) -> Result<(), ParamError> {
        require(
            "gamma",
            self.gamma,
            "a finite gamma > 1, at most 100 (at gamma <= 1 the plate never accelerates down faster than g, so the ball never leaves it)",
            self.gamma > 1.0 && self.gamma <= MAX_GAMMA,
        )?;
        check_restitution(self.restitution)
    }
}

/// Checks a coefficient of restitution: `0 ≤ e < 1`.
pub fn check_restitution(e: f64) -> Result<(), ParamError> {
    require(
        "restitution",
        e,
        "0 <= restitution < 1",
        (0.0..1.0).contains(&e),
    )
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

/// Checks a root tolerance.
pub fn check_root_tol(tol: f64) -> Result<(), ParamError> {
    require(
        "root_tol",
        tol,
        "1e-16 <= root_tol <= 1e-2 (radians)",
        (1e-16..=1e-2).contains(&tol),
    )
}

/// Bytes an orbit drawing holds per drive cycle: about 200 trajectory rows, each
/// three numbers, its CSV row (built, then rendered into the file's text) and
/// two figure points.
const ORBIT_BYTES_PER_CYCLE: f64 = 200.0 * (2.0 * 24.0 + 2.0 * 60.0 + 32.0);

/// Checks the number of cycles an orbit draws: what the trajectory will hold
/// first (refused above [`crate::error::MEMORY_LIMIT`] with the estimate), then
/// 1 to 100000 cycles.
pub fn check_orbit_cycles(cycles: usize) -> Result<(), ParamError> {
    require_memory(
        &format!("the trajectory of {cycles} cycles"),
        cycles as f64 * ORBIT_BYTES_PER_CYCLE,
        "draw fewer cycles",
    )?;
    require_count("cycles", cycles as u64, 1, 100_000, " (cycles drawn)")
}
