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
//! the attractor reached from the orbit's own start where that run settles,
//! first just beyond the end for an orbit through rest, then at the next five
//! grid points beyond (`aperiodic` if none; see [`super::transitions`]).
//! A doubled orbit that ends by collapsing onto its parent hands over to the
//! parent, which is continued both ways ([`super::transitions`]).
//!
//! The contacts that an orbit through rest gains or loses before its
//! chattering do not end it ([`super::transitions`]); they are found apart,
//! inside the range of each orbit through rest on the grid: between
//! neighbouring grid points that see it, and from a grid point to the
//! orbit's end where the next point does not (`split`).

use super::basins::{Basin, scan};
use super::orbit::{Attractor, Orbit, find_attractor_from, named_flights};
use super::params::{BallError, BallParams};
use super::sim::Tolerances;
use super::transitions::{
    Axis, Transition, TransitionOptions, contact_change, continue_orbit, describe, end_of_orbit,
    from_rest_beyond, half_period_parent, merge, settled, transition,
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
    let grid = Grid {
        gammas: &gammas,
        scans: &scans,
        opts,
        tol,
    };
    let mut found: Vec<Transition> = ends
        .par_iter()
        .flat_map_iter(|&(i, o, upward)| grid.follow(o, gammas[i], upward))
        .collect();
    found.par_extend((0..n).into_par_iter().flat_map_iter(|i| grid.contacts(i)));
    Ok(Located {
        transitions: merge(found, opts.precision),
        gammas,
        scans,
    })
}

/// The scanned grid an orbit is continued over.
struct Grid<'a> {
    gammas: &'a [f64],
    scans: &'a [Vec<Basin>],
    opts: &'a TransitionOptions,
    tol: Tolerances,
}

impl Grid<'_> {
    /// The transitions that end `o` (valid at `from`) going up or down in Γ:
    /// its own end, or, for a doubled orbit that ends where it was born, the
    /// ends of its parent ([`half_period_parent`]): continued back, the parent
    /// reaches `λ = −1` where the doubled orbit ended (the doubling, located on
    /// the parent, whose multiplier crosses −1 transversally, where the doubled
    /// orbit's touches +1); continued on, its own other end.
    fn follow(&self, o: &Orbit, from: f64, upward: bool) -> Vec<Transition> {
        let step = self.step(upward);
        let end_of = |o: &Orbit, from: f64, step: f64| self.end_of(o, from, step);
        let Some((g, end, bad)) = end_of(o, from, step) else {
            return Vec::new();
        };
        let Some(parent) = half_period_parent(&end, Axis::Gamma.at(end.params, bad), self.tol)
        else {
            let other = self.other_side(&end, g, upward);
            return vec![transition(&end, other, upward, g, bad, self.tol)];
        };
        let child = describe(&Attractor::Periodic(end.clone()));
        let mut out = match end_of(&parent, bad, -step) {
            Some((g2, p_end, bad2)) => vec![transition(&p_end, child, !upward, g2, bad2, self.tol)],
            None => Vec::new(),
        };
        out.extend(self.follow(&parent, bad, upward));
        out
    }

    /// The grid spacing, signed by the direction.
    fn step(&self, upward: bool) -> f64 {
        let n = self.gammas.len();
        let h = (self.gammas[n - 1] - self.gammas[0]) / (n - 1) as f64;
        if upward { h } else { -h }
    }

    /// [`end_of_orbit`] over the grid's range.
    fn end_of(&self, o: &Orbit, from: f64, step: f64) -> Option<(f64, Orbit, f64)> {
        let range = (self.gammas[0], self.gammas[self.gammas.len() - 1]);
        end_of_orbit(
            o,
            Axis::Gamma,
            from,
            step,
            range,
            self.opts.precision,
            self.tol,
        )
    }

    /// The orbit through rest found at grid point `i`, if any (there is at
    /// most one, [`super::orbit`]).
    fn rest_orbit_at(&self, i: usize) -> Option<&Orbit> {
        self.scans[i].iter().find_map(|b| match &b.attractor {
            Attractor::Periodic(o) if o.rests() => Some(o),
            _ => None,
        })
    }

    /// The contacts gained or lost inside the range of the orbit through rest
    /// at grid point `i`, if it has one ([`split`]): up to the next grid point,
    /// or to the orbit's end if that point's orbit through rest is not of its
    /// period, and down to its end if the point below has none of its period
    /// (else that point's own search covers the interval).
    fn contacts(&self, i: usize) -> Vec<Transition> {
        let n = self.gammas.len();
        let Some(o) = self.rest_orbit_at(i) else {
            return Vec::new();
        };
        let same = |k: usize| {
            self.rest_orbit_at(k)
                .filter(|p| p.period_cycles == o.period_cycles)
                .cloned()
        };
        let end = |upward: bool| {
            self.end_of(o, self.gammas[i], self.step(upward))
                .map(|(_, end, _)| end)
        };
        let up = (i + 1 < n)
            .then(|| same(i + 1).or_else(|| end(true)))
            .flatten();
        let down = (i > 0 && same(i - 1).is_none())
            .then(|| end(false))
            .flatten();
        let mut out = down.map_or_else(Vec::new, |d| split(&d, o, self.tol));
        out.extend(up.map_or_else(Vec::new, |u| split(o, &u, self.tol)));
        out
    }

    /// Where the ball goes when the orbit `end` (ended at `g`) is gone: the
    /// first settled attractor ([`settled`]) reached from the orbit's own
    /// start, for an orbit through rest just beyond `g` ([`from_rest_beyond`]),
    /// else at the next five grid points beyond (from rest: the grid's
    /// scan). Next to a period doubling the ball settles slowly, hence the
    /// five.
    fn other_side(&self, end: &Orbit, g: f64, upward: bool) -> String {
        let (gammas, n) = (self.gammas, self.gammas.len());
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
        let near = end
            .rests()
            .then(|| {
                from_rest_beyond(
                    Axis::Gamma.at(end.params, g),
                    upward,
                    (self.opts.precision, self.step(upward).abs()),
                    (gammas[0], gammas[n - 1]),
                    self.tol,
                    self.opts.search,
                )
            })
            .flatten();
        let on_grid = beyond.iter().filter_map(|&k| match start {
            None => self.scans[k]
                .iter()
                .find(|b| b.start.is_none())
                .map(|b| b.attractor.clone()),
            Some(_) => {
                let params = BallParams {
                    gamma: gammas[k],
                    restitution: self.opts.restitution,
                };
                find_attractor_from(params, self.tol, self.opts.search, start).ok()
            }
        });
        near.into_iter()
            .chain(on_grid)
            .find(settled)
            .map_or("aperiodic".to_string(), |a| describe(&a))
    }
}

/// The contacts gained or lost between two orbits through rest of one period,
/// `a` below `b` in Γ: wherever the numbers of flights their names count
/// differ ([`named_flights`]), the interval is halved, the orbit continued to
/// its middle, down to one floating-point step, where [`contact_change`]
/// names what changed. The orbit through rest is simulated exactly from rest,
/// so the halving has no transient and no Newton to fail; changes that
/// cancel within a half are not seen.
fn split(a: &Orbit, b: &Orbit, tol: Tolerances) -> Vec<Transition> {
    if named_flights(a) == named_flights(b) {
        return Vec::new();
    }
    let (ga, gb) = (a.params.gamma, b.params.gamma);
    let mid = 0.5 * (ga + gb);
    if mid <= ga || mid >= gb {
        return contact_change(a, b).into_iter().collect();
    }
    match continue_orbit(a, Axis::Gamma.at(a.params, mid), tol) {
        Some(m) => {
            let mut out = split(a, &m, tol);
            out.extend(split(&m, b, tol));
            out
        }
        None => Vec::new(),
    }
}
