//! The transitions of the ball's attractor over a range of Γ, for any
//! restitution: the completely inelastic ball's by continuing its orbits
//! ([`super::transitions`]), a bouncing ball's from its impact map
//! ([`super::bouncing`]).

use super::params::BallError;
use super::sim::Tolerances;
use super::transitions::{Transition, TransitionOptions, locate_inelastic};
use crate::output::Progress;

/// Locates every transition of the attractor in the range of `opts`.
pub fn locate(
    opts: &TransitionOptions,
    tol: Tolerances,
    progress: &Progress,
) -> Result<Vec<Transition>, BallError> {
    opts.validate()?;
    if opts.restitution > 0.0 {
        Ok(super::bouncing::locate(opts, tol, progress)?.transitions)
    } else {
        locate_inelastic(opts, tol, progress)
    }
}
