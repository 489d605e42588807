//! The bouncing ball's orbits continued in the restitution `e` at fixed Γ.
//!
//! Every periodic attractor found at `(Γ, e_from)` from the initial conditions
//! of [`BasinOptions`] is followed in steps of `e` towards `e_to` with the same
//! validity as the continuation in Γ ([`super::transitions`]): an orbit through
//! rest while the ball still comes to rest with the same period, an orbit
//! without rest while Newton on the exact impact map converges with both
//! multipliers inside the unit circle. Where it stops being valid the end is
//! bisected to `precision` in `e` and named as a transition is named, with
//! "increasing" meaning `e` increasing.
//!
//! At fixed Γ the period-n orbit with one impact every n cycles
//! ([`super::impact`]) is born in a saddle-node at
//! `e_n = (nπ − Γ)/(nπ + Γ)` (from `Γ = nπ(1 − e)/(1 + e)`) and doubles where
//! `Γpd(n, e) = Γ`; `Γpd` falls from `sqrt(4 + n²π²)` at `e = 0` to 1 as
//! `e → 1`, so raising `e` at fixed Γ drives the orbit towards its period
//! doubling and lowering it towards its birth. The tests check both ends to
//! 1e-9 against these closed forms.

use super::basins::{BasinOptions, scan};
use super::impact::Multiplier;
use super::orbit::{Attractor, Orbit, SearchOptions, find_attractor_from};
use super::params::{BallError, BallParams};
use super::sim::Tolerances;
use super::transitions::{
    Axis, check_precision, classify, continue_orbit, describe, end_of_orbit, probe,
};
use crate::error::{ParamError, require, require_count};
use crate::output::Csv;

/// What to continue, and how finely.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuationOptions {
    /// The fixed Γ.
    pub gamma: f64,
    /// The restitution the orbits are found at, `0 < e < 1`.
    pub e_from: f64,
    /// The restitution they are continued towards, `0 < e < 1`.
    pub e_to: f64,
    /// Steps from `e_from` to `e_to` (each a sample of the branch).
    pub steps: usize,
    /// Target precision of an end, in `e`.
    pub precision: f64,
    /// Initial conditions scanned at `e_from`.
    pub basins: BasinOptions,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        Self {
            gamma: 1.4,
            e_from: 0.5,
            e_to: 0.9,
            steps: 200,
            precision: 1e-10,
            basins: BasinOptions::default(),
        }
    }
}

impl ContinuationOptions {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (key, e) in [("e_from", self.e_from), ("e_to", self.e_to)] {
            require(key, e, "0 < e < 1", e > 0.0 && e < 1.0)?;
        }
        if self.e_from == self.e_to {
            return Err(ParamError::Inconsistent(format!(
                "e_from = e_to = {}: give two different restitutions",
                self.e_from
            )));
        }
        require_count("steps", self.steps as u64, 1, 1_000_000, "")?;
        check_precision(self.precision)?;
        self.basins.validate()?;
        BallParams {
            gamma: self.gamma,
            restitution: self.e_from,
        }
        .validate()
    }
}

/// One sample of a continued branch.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sample {
    /// The restitution.
    pub restitution: f64,
    /// Flight durations of the orbit, in drive periods.
    pub flight_periods: Vec<f64>,
    /// Its Floquet multipliers (an orbit through rest: both 0).
    pub multipliers: [Multiplier; 2],
}

/// Where a branch stops being valid.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct End {
    /// What happens there as `e` increases (see [`super::transitions`]).
    pub kind: &'static str,
    /// Where, to the requested precision.
    pub restitution: f64,
    /// The attractor the ball goes to beyond the end (from the orbit's own
    /// start, at the first of the next five steps where it settles).
    pub beyond: String,
    /// The orbit's multipliers at the end.
    pub multipliers: [Multiplier; 2],
}

/// One attractor followed in `e`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Branch {
    /// Its name at `e_from`.
    pub orbit: String,
    /// Basin fraction at `e_from`.
    pub basin: f64,
    /// The samples, from `e_from` on.
    pub samples: Vec<Sample>,
    /// Where it ends (`None`: valid all the way to `e_to`).
    pub end: Option<End>,
}

fn sample(o: &Orbit) -> Sample {
    Sample {
        restitution: o.params.restitution,
        flight_periods: o.flights.iter().map(|f| f.periods()).collect(),
        multipliers: o.floquet.unwrap_or_default(),
    }
}

/// Follows every periodic attractor found at `(Γ, e_from)` towards `e_to`.
pub fn continue_in_restitution(
    opts: &ContinuationOptions,
    tol: Tolerances,
) -> Result<Vec<Branch>, BallError> {
    opts.validate()?;
    let search = SearchOptions::default();
    let start = BallParams {
        gamma: opts.gamma,
        restitution: opts.e_from,
    };
    let found = scan(start, tol, search, &opts.basins)?;
    let step = (opts.e_to - opts.e_from) / opts.steps as f64;
    let range = (opts.e_from.min(opts.e_to), opts.e_from.max(opts.e_to));
    let branches = found
        .iter()
        .filter_map(|b| match &b.attractor {
            Attractor::Periodic(o) => Some((b.fraction, o)),
            Attractor::Aperiodic(_) => None,
        })
        .map(|(basin, o)| {
            let mut samples = vec![sample(o)];
            let mut last = o.clone();
            let mut end = None;
            for k in 1..=opts.steps {
                let e = opts.e_from + step * k as f64;
                if let Some(next) = continue_orbit(&last, Axis::Restitution.at(last.params, e), tol)
                {
                    samples.push(sample(&next));
                    last = next;
                    continue;
                }
                let from = last.params.restitution;
                if let Some((at, end_orbit, bad)) = end_of_orbit(
                    &last,
                    Axis::Restitution,
                    from,
                    step,
                    range,
                    opts.precision,
                    tol,
                ) {
                    end = Some(name_end(&end_orbit, at, bad, step, opts, tol));
                }
                break;
            }
            Branch {
                orbit: describe(&Attractor::Periodic(o.clone())),
                basin,
                samples,
                end,
            }
        })
        .collect();
    Ok(branches)
}

fn name_end(
    end: &Orbit,
    at: f64,
    bad: f64,
    step: f64,
    opts: &ContinuationOptions,
    tol: Tolerances,
) -> End {
    let upward = step > 0.0;
    let kind = classify(
        end,
        &probe(end, Axis::Restitution.at(end.params, bad), tol),
        upward,
    );
    let start = if end.rests() {
        None
    } else {
        Some((end.flights[0].takeoff_theta, end.flights[0].launch_speed))
    };
    let beyond = (1..=5)
        .map(|k| at + step * k as f64)
        .filter(|e| *e > 0.0 && *e < 1.0)
        .filter_map(|e| {
            let params = BallParams {
                gamma: opts.gamma,
                restitution: e,
            };
            find_attractor_from(params, tol, SearchOptions::default(), start).ok()
        })
        .find(|a| matches!(a, Attractor::Periodic(_)))
        .map_or("aperiodic".to_string(), |a| describe(&a));
    End {
        kind,
        restitution: at,
        beyond,
        multipliers: end.floquet.unwrap_or_default(),
    }
}

/// The printed report: each branch, where it ends and what lies beyond.
pub fn report_lines(opts: &ContinuationOptions, branches: &[Branch]) -> Vec<String> {
    let mut lines = vec![format!(
        "orbits at gamma = {}, e = {} continued towards e = {} ({} steps):",
        opts.gamma, opts.e_from, opts.e_to, opts.steps
    )];
    if branches.is_empty() {
        lines.push("  no periodic attractor found at the start".to_string());
    }
    for b in branches {
        let m = |ms: &[Multiplier; 2]| format!("{}, {}", ms[0], ms[1]);
        match &b.end {
            Some(end) => lines.push(format!(
                "  {} (basin {:.2}): {} at e = {:.10} (multipliers {}); beyond: {}",
                b.orbit,
                b.basin,
                end.kind,
                end.restitution,
                m(&end.multipliers),
                end.beyond
            )),
            None => {
                let last = b.samples.last().map_or(opts.e_from, |s| s.restitution);
                lines.push(format!(
                    "  {} (basin {:.2}): valid up to e = {last} (multipliers {})",
                    b.orbit,
                    b.basin,
                    b.samples
                        .last()
                        .map_or(String::new(), |s| m(&s.multipliers))
                ));
            }
        }
    }
    lines
}

/// Columns of the branch table.
pub const CSV_COLUMNS: [&str; 8] = [
    "orbit",
    "restitution",
    "flights",
    "first_flight_periods",
    "lambda1_re",
    "lambda1_im",
    "lambda2_re",
    "lambda2_im",
];

/// Every sample of every branch as a table, one row per sample.
pub fn table(branches: &[Branch]) -> Csv {
    let mut csv = Csv::new(&CSV_COLUMNS);
    for b in branches {
        for s in &b.samples {
            let [l1, l2] = s.multipliers;
            csv.push_fields(&[
                b.orbit.clone(),
                s.restitution.to_string(),
                s.flight_periods.len().to_string(),
                s.flight_periods.first().copied().unwrap_or(0.0).to_string(),
                l1.re.to_string(),
                l1.im.to_string(),
                l2.re.to_string(),
                l2.im.to_string(),
            ]);
        }
    }
    csv
}
