//! Coexisting attractors: which attractors the ball reaches from a grid of
//! initial launches at one Γ, and the fraction of the grid each one takes (its
//! basin fraction).
//!
//! The initial conditions are rest on the plate plus launches at `phases` evenly
//! spaced phases with `speeds` relative speeds `w = jπ/Γ`, `j = 0 … speeds − 1`
//! (a free flight from the plate's mid-point lasts about `2Γ(w + cos θ)`, so the
//! speeds span flights up to about `speeds` periods). Two runs reach the same
//! attractor if both are aperiodic (chaotic bands are not told apart), or both
//! rest (the orbit through rest is unique: every rest ends at the take-off phase),
//! or both are periodic without rest with the same flights per period, cycles per
//! period and landing phases (to 1e-6 rad, in any cyclic order).
//!
//! A ball that comes to rest forgets where it started: from then on it flies
//! the flights of the ball started at rest, only some cycles later. The scan
//! therefore records the run from rest once ([`RestRecord`]) and ends every
//! other run at its first rest, taking the rest of its flights from the
//! record. The attractors are exactly those of separate runs
//! ([`super::orbit::find_attractor_from`]); only the work is shared.

use super::orbit::describe;
use super::orbit::{Attractor, SearchOptions, classify_flights};
use super::params::{BallError, BallParams};
use super::sim::{Ball, Flight, Outcome, Tolerances};
use crate::error::{ParamError, require_count};
use std::f64::consts::{PI, TAU};

/// The grid of initial conditions.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BasinOptions {
    /// Launch phases, evenly spaced over a cycle.
    pub phases: usize,
    /// Launch speeds `jπ/Γ`, `j = 0 … speeds − 1`.
    pub speeds: usize,
}

impl Default for BasinOptions {
    fn default() -> Self {
        Self {
            phases: 4,
            speeds: 3,
        }
    }
}

impl BasinOptions {
    /// Checks the counts.
    pub fn validate(&self) -> Result<(), ParamError> {
        require_count("phases", self.phases as u64, 1, 1000, " launch phases")?;
        require_count("speeds", self.speeds as u64, 1, 1000, " launch speeds")
    }

    /// Initial conditions at `gamma`: `None` is rest on the plate.
    pub fn starts(&self, gamma: f64) -> Vec<Option<(f64, f64)>> {
        let mut v = vec![None];
        for i in 0..self.phases {
            for j in 0..self.speeds {
                let theta = TAU * i as f64 / self.phases as f64;
                v.push(Some((theta, j as f64 * PI / gamma)));
            }
        }
        v
    }

    /// Runs per Γ.
    pub fn runs(&self) -> usize {
        1 + self.phases * self.speeds
    }
}

/// One attractor found at a Γ and the share of initial conditions reaching it.
#[derive(Debug, Clone, PartialEq)]
pub struct Basin {
    /// The attractor (as reached from the first initial condition that found it).
    pub attractor: Attractor,
    /// Fraction of the initial conditions that reach it.
    pub fraction: f64,
    /// The first initial condition that reached it (`None`: rest).
    pub start: Option<(f64, f64)>,
}

fn circular_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

/// True if `a` and `b` are the same attractor (see the module docs).
pub fn same_attractor(a: &Attractor, b: &Attractor) -> bool {
    match (a, b) {
        (Attractor::Aperiodic(_), Attractor::Aperiodic(_)) => true,
        (Attractor::Periodic(x), Attractor::Periodic(y)) => {
            if x.rests() || y.rests() {
                return x.rests() && y.rests() && x.period_cycles == y.period_cycles;
            }
            x.flights.len() == y.flights.len()
                && x.period_cycles == y.period_cycles
                && x.flights.iter().all(|f| {
                    y.flights
                        .iter()
                        .any(|g| circular_distance(f.landing_theta, g.landing_theta) < 1e-6)
                })
        }
        _ => false,
    }
}

/// The transient and recorded flights of the ball started at rest at phase 0
/// of cycle 0, as [`super::orbit::find_attractor_from`] flies them.
#[derive(Debug, Clone)]
pub struct RestRecord {
    flights: Vec<Flight>,
}

/// `f` flown `offset` cycles later.
fn later(f: &Flight, offset: u64) -> Flight {
    let outcome = match f.outcome {
        Outcome::Chatter { cycle, theta } => Outcome::Chatter {
            cycle: cycle + offset,
            theta,
        },
        other => other,
    };
    Flight {
        takeoff_cycle: f.takeoff_cycle + offset,
        landing_cycle: f.landing_cycle + offset,
        outcome,
        ..*f
    }
}

impl RestRecord {
    /// Flies the `search.transient + search.flights_needed()` flights from rest.
    pub fn new(
        params: BallParams,
        tol: Tolerances,
        search: SearchOptions,
    ) -> Result<Self, BallError> {
        let mut ball = Ball::new(params, tol)?;
        let flights = (0..search.transient + search.flights_needed())
            .map(|_| ball.next_flight())
            .collect::<Result<_, _>>()?;
        Ok(Self { flights })
    }

    /// The attractor reached from `start` (`None`: rest), the same as
    /// [`super::orbit::find_attractor_from`] finds with the options of the record: a run
    /// that comes to rest continues with the recorded flights.
    pub fn attractor(
        &self,
        params: BallParams,
        tol: Tolerances,
        search: SearchOptions,
        start: Option<(f64, f64)>,
    ) -> Result<Attractor, BallError> {
        let skip = search.transient;
        let total = self.flights.len();
        let Some((theta, w)) = start else {
            return classify_flights(params, tol, self.flights[skip..].to_vec(), search);
        };
        let mut ball = Ball::launched(params, tol, theta, w)?;
        let mut kept = Vec::with_capacity(total - skip);
        for i in 0..total {
            let f = ball.next_flight()?;
            if i >= skip {
                kept.push(f);
            }
            if ball.is_resting() {
                // The next take-off is the record's first, `offset` cycles on.
                let (cycle, phase) = ball.time();
                let offset = cycle + u64::from(phase > ball.arcs().theta_a);
                let from = skip.saturating_sub(i + 1);
                let to = total - (i + 1);
                kept.extend(self.flights[from..to].iter().map(|f| later(f, offset)));
                break;
            }
        }
        classify_flights(params, tol, kept, search)
    }
}

/// The attractors reached at `params.gamma` from the grid of `opts`, largest
/// basin first (ties: in the order found).
pub fn scan(
    params: BallParams,
    tol: Tolerances,
    search: SearchOptions,
    opts: &BasinOptions,
) -> Result<Vec<Basin>, BallError> {
    let starts = opts.starts(params.gamma);
    let share = 1.0 / starts.len() as f64;
    let record = RestRecord::new(params, tol, search)?;
    let mut found: Vec<Basin> = Vec::new();
    for start in starts {
        let a = record.attractor(params, tol, search, start)?;
        match found.iter_mut().find(|b| same_attractor(&b.attractor, &a)) {
            Some(b) => b.fraction += share,
            None => found.push(Basin {
                attractor: a,
                fraction: share,
                start,
            }),
        }
    }
    found.sort_by(|a, b| b.fraction.total_cmp(&a.fraction));
    Ok(found)
}

/// A Γ range of the grid where two or more attractors coexist.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Coexistence {
    /// First grid Γ of the range.
    pub gamma_min: f64,
    /// Last grid Γ of the range.
    pub gamma_max: f64,
    /// The attractors found at every point of the range with their mean basin
    /// fraction over it, largest first.
    pub attractors: Vec<(String, f64)>,
}

/// The attractor names found in one scan, sorted.
fn names(scan: &[Basin]) -> Vec<String> {
    let mut v: Vec<String> = scan.iter().map(|b| describe(&b.attractor)).collect();
    v.sort();
    v
}

/// Groups consecutive grid points where the same two or more attractors are
/// found into ranges.
pub fn coexistence(gammas: &[f64], scans: &[Vec<Basin>]) -> Vec<Coexistence> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < scans.len() {
        if scans[i].len() < 2 {
            i += 1;
            continue;
        }
        let set = names(&scans[i]);
        let j = (i..scans.len())
            .find(|&k| names(&scans[k]) != set)
            .unwrap_or(scans.len());
        let mut shares: Vec<(String, f64)> = set.iter().map(|n| (n.clone(), 0.0)).collect();
        for b in scans[i..j].iter().flatten() {
            let name = describe(&b.attractor);
            if let Some((_, f)) = shares.iter_mut().find(|(n, _)| *n == name) {
                *f += b.fraction;
            }
        }
        let count = (j - i) as f64;
        shares.iter_mut().for_each(|(_, f)| *f /= count);
        shares.sort_by(|a, b| b.1.total_cmp(&a.1));
        out.push(Coexistence {
            gamma_min: gammas[i],
            gamma_max: gammas[j - 1],
            attractors: shares,
        });
        i = j;
    }
    out
}

/// Lines reporting coexistence ranges, e.g.
/// `coexist 1.0500 .. 1.5200  P1 chatter (1 flight) 0.69, P1 (1 flight) 0.31`.
pub fn coexistence_table(ranges: &[Coexistence]) -> Vec<String> {
    if ranges.is_empty() {
        return vec!["no coexisting attractors on the grid".to_string()];
    }
    let mut lines = vec!["coexisting attractors (mean basin fraction over the range):".to_string()];
    for r in ranges {
        let list: Vec<String> = r
            .attractors
            .iter()
            .map(|(n, f)| format!("{n} {f:.2}"))
            .collect();
        lines.push(format!(
            "  gamma {:.4} .. {:.4}  {}",
            r.gamma_min,
            r.gamma_max,
            list.join(", ")
        ));
    }
    lines
}
