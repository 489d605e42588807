//! Work-precision of the ball: the root-finding tolerance against the error of
//! landing phases and of located transitions, and the wall time each costs.
//!
//! The reference is the same computation at the tightest tolerance (`1e-16`,
//! where Newton stops only when a step no longer moves the root). Landing angles
//! are compared over many flights from launches spread over Γ ∈ (1, 11), launch
//! phase and launch speed (a fixed pseudo-random set), so the error is that of the
//! root finder over the whole range rather than of one lucky orbit; transitions over
//! Γ ∈ [3.5, 4.1], which holds the whole-period flight and the first period doubling.

use super::Point;
use crate::ball::BallError;
use crate::ball::flight::{Arcs, Gap, first_contact};
use crate::ball::locate::locate;
use crate::ball::sim::Tolerances;
use crate::ball::transitions::TransitionOptions;
use crate::output::Progress;
use std::time::Instant;

/// Root tolerances swept, radians.
pub const TOLERANCES: [f64; 9] = [1e-4, 1e-6, 1e-8, 1e-10, 1e-11, 1e-12, 1e-13, 1e-14, 1e-15];

const LAUNCHES: usize = 200_000;

/// Flight durations from a fixed spread of launches at root tolerance `root`.
fn landing_angles(root: f64) -> Result<(Vec<f64>, f64), BallError> {
    use rand::RngExt;
    let mut rng = crate::seed::frozen::expanded(2);
    let launches: Vec<(f64, f64, f64)> = (0..LAUNCHES)
        .map(|_| {
            let gamma = rng.random_range(1.05..11.0);
            let arcs = Arcs::new(gamma);
            // Resting launches leave at the take-off phase; bounces anywhere.
            if rng.random_bool(0.5) {
                (gamma, arcs.theta_a, 0.0)
            } else {
                (
                    gamma,
                    rng.random_range(0.0..std::f64::consts::TAU),
                    rng.random_range(0.01..1.0),
                )
            }
        })
        .collect();
    let start = Instant::now();
    let out = launches
        .iter()
        .map(|&(gamma, theta, w)| {
            first_contact(&Gap::new(theta, w, gamma), &Arcs::new(gamma), root)
                .map(|c| c.tau)
                .map_err(|_| BallError::Flight { gamma, theta })
        })
        .collect::<Result<Vec<f64>, _>>()?;
    Ok((out, start.elapsed().as_secs_f64()))
}

fn transition_gammas(root: f64) -> Result<(Vec<f64>, f64), BallError> {
    let tol = Tolerances {
        root,
        ..Tolerances::default()
    };
    let opts = TransitionOptions {
        gamma_min: 3.5,
        gamma_max: 4.1,
        grid: 60,
        ..TransitionOptions::default()
    };
    let start = Instant::now();
    let found = locate(&opts, tol, &Progress::new(0, "", true))?;
    Ok((
        found.iter().map(|t| t.gamma).collect(),
        start.elapsed().as_secs_f64(),
    ))
}

/// Largest distance between corresponding values (same length), else from each
/// reference value to the nearest value found.
fn max_error(found: &[f64], reference: &[f64]) -> f64 {
    if found.len() == reference.len() {
        return found
            .iter()
            .zip(reference)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
    }
    reference
        .iter()
        .map(|r| {
            found
                .iter()
                .map(|f| (f - r).abs())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// Runs the sweep: one curve for landing phases (radians), one for transitions (Γ).
pub fn sweep(progress: &Progress) -> Result<Vec<Point>, BallError> {
    let (ref_phases, _) = landing_angles(1e-16)?;
    let (ref_gammas, _) = transition_gammas(1e-16)?;
    let mut points = Vec::new();
    for &tol in &TOLERANCES {
        let (phases, t1) = landing_angles(tol)?;
        points.push(Point {
            curve: "landing angle (rad)".into(),
            setting: tol,
            error: max_error(&phases, &ref_phases),
            stat: None,
            seconds: t1,
        });
        let (gammas, t2) = transition_gammas(tol)?;
        points.push(Point {
            curve: "transition gamma".into(),
            setting: tol,
            error: max_error(&gammas, &ref_gammas),
            stat: None,
            seconds: t2,
        });
        progress.inc(1);
    }
    Ok(points)
}
