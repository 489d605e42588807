//! Transitions of the bouncing ball (`0 < e < 1`), where several attractors can
//! coexist.
//!
//! At each point of the coarse Γ grid the attractors reached from the initial
//! conditions of [`super::basins::BasinOptions`] are found ([`super::basins::scan`]). Every
//! periodic attractor whose branch is not seen at the neighbouring grid point is
//! continued that way (through grid points where its basin was missed) until it
//! ends, and the end is bisected to the requested precision (see
//! [`super::transitions`] for the validity of a continued orbit and the names of
//! the ends). The branch is the pair (rests, cycles per period) for an orbit
//! through rest and (flights, cycles per period) for one without. The
//! description of the other side is where the ball goes when the orbit is gone:
//! the attractor reached from the orbit's own start at the first of the next five
//! grid points beyond where it settles on a periodic orbit (`aperiodic` if none).

use super::basins::{Basin, scan};
use super::orbit::{Attractor, Orbit, find_attractor_from};
use super::params::{BallError, BallParams};
use super::sim::Tolerances;
use super::transitions::{
    Axis, Transition, TransitionOptions, describe, end_of_orbit, merge, transition,
};
use crate::output::Progress;
use rayon::prelude::*;

/// The branch an orbit belongs to: (rests, cycles per period, flights per period
/// for an orbit without rest).
fn branch(o: &Orbit) -> (bool, u64, usize) {
    let rests = o.rests();
    (
        rests,
        o.period_cycles,
        if rests { 0 } else { o.flights.len() },
    )
}

fn has_branch(basins: &[Basin], key: (bool, u64, usize)) -> bool {
    basins
        .iter()
        .any(|b| matches!(&b.attractor, Attractor::Periodic(o) if branch(o) == key))
}

/// The attractors found on the grid of `opts`, one scan per grid point.
pub fn scan_grid(
    opts: &TransitionOptions,
    tol: Tolerances,
    progress: &Progress,
) -> Result<(Vec<f64>, Vec<Vec<Basin>>), BallError> {
    let gammas = opts.gammas();
    let scans = gammas
        .par_iter()
        .map(|&gamma| {
            let s = scan(
                BallParams {
                    gamma,
                    restitution: opts.restitution,
                },
                tol,
                opts.search,
                &opts.basins,
            );
            progress.inc(1);
            s
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((gammas, scans))
}

/// The transitions located at `e > 0`, with the grid and its scans.
#[derive(Debug, Clone)]
pub struct Located {
    /// The transitions, sorted by Γ.
    pub transitions: Vec<Transition>,
    /// The coarse grid.
    pub gammas: Vec<f64>,
    /// The attractors found at each grid point.
    pub scans: Vec<Vec<Basin>>,
}

/// Locates the transitions of every attractor found on the grid (`e > 0`).
pub fn locate(
    opts: &TransitionOptions,
    tol: Tolerances,
    progress: &Progress,
) -> Result<Located, BallError> {
    opts.validate()?;
    let (gammas, scans) = scan_grid(opts, tol, progress)?;
    let n = gammas.len();
    let (lo, hi) = (gammas[0], gammas[n - 1]);
    let h = (hi - lo) / (n - 1) as f64;
    let mut ends: Vec<(usize, &Orbit, bool)> = Vec::new();
    for i in 0..n {
        for b in &scans[i] {
            let Attractor::Periodic(o) = &b.attractor else {
                continue;
            };
            let key = branch(o);
            if i + 1 < n && !has_branch(&scans[i + 1], key) {
                ends.push((i, o, true));
            }
            if i > 0 && !has_branch(&scans[i - 1], key) {
                ends.push((i, o, false));
            }
        }
    }
    let found: Vec<Transition> = ends
        .par_iter()
        .filter_map(|&(i, o, upward)| {
            let step = if upward { h } else { -h };
            let (g, end, bad) = end_of_orbit(
                o,
                Axis::Gamma,
                gammas[i],
                step,
                (lo, hi),
                opts.precision,
                tol,
            )?;
            let j = gammas.partition_point(|&x| x < g);
            let beyond: Vec<usize> = if upward {
                (j.min(n - 1)..n).take(5).collect()
            } else {
                (0..j).rev().take(5).collect()
            };
            let start = if end.rests() {
                None
            } else {
                Some((end.flights[0].takeoff_theta, end.flights[0].launch_speed))
            };
            // Next to a period doubling the ball settles slowly: the first grid
            // point beyond where it settles names the other side.
            // From rest the grid's own scan already knows the answer.
            let other = beyond
                .iter()
                .filter_map(|&k| match start {
                    None => scans[k]
                        .iter()
                        .find(|b| b.start.is_none())
                        .map(|b| b.attractor.clone()),
                    Some(_) => {
                        let params = BallParams {
                            gamma: gammas[k],
                            restitution: opts.restitution,
                        };
                        find_attractor_from(params, tol, opts.search, start).ok()
                    }
                })
                .find(|a| matches!(a, Attractor::Periodic(_)))
                .map_or("aperiodic".to_string(), |a| describe(&a));
            Some(transition(&end, other, upward, g, bad, tol))
        })
        .collect();
    Ok(Located {
        transitions: merge(found, opts.precision),
        gammas,
        scans,
    })
}
