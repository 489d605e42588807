//! Exact location of the transitions between attractors of the ball, for any
//! restitution `0 ≤ e < 1`.
//!
//! A coarse grid over the Γ range classifies the attractor at each point
//! ([`find_attractor`]). Wherever two neighbours differ, the periodic orbit of
//! each side is continued towards the other and the end of its validity is
//! bisected to the requested precision. An orbit stays valid while it keeps its
//! itinerary (cycles per flight, rests) and, without a rest, its Newton
//! refinement converges with `|λ| < 1`. What ends it names the transition:
//!
//! | at the end of the orbit | kind (Γ increasing) |
//! |---|---|
//! | a rest-orbit's landing reaches the take-off phase, single flight | `whole_period_flight` |
//! | the same with several flights | `rest_ends` |
//! | a relaunch orbit's landing reaches the take-off phase | `rest_begins` / `rest_ends` |
//! | impact speed → 0 at the gap's inflection `θb` | `soft_landing` |
//! | impact speed → 0 where the gap is convex, or a flight's gap minimum on a convex arc reaches 0 | `grazing` |
//! | `λ → −1` | `period_doubling` (or `period_halving` seen from above) |
//! | `λ → +1` | `window_end` / `window_start` (saddle-node) |
//!
//! A grazing inside an orbit through rest: a flight launched at `θ0` whose gap
//! `G` ([`super::flight`]) has, before its landing, a minimum on a convex arc
//! touches the plate when that minimum reaches zero, `G(m) = G'(m) = 0` with
//! `G''(m) = sin(θ0 + m) − 1/Γ > 0`. Beyond it the flight ends at the new
//! contact, with a speed growing as the square root of the distance in Γ, and
//! the ball (e = 0: taking the plate's velocity where the plate accelerates
//! down faster than g) leaves at once: the orbit gains a flight, its period
//! unchanged. The itinerary changes there, so the bisection finds it; what
//! tells it from the soft landing is the contact's curvature: at `θb` the
//! curvature vanishes too (a triple zero).
//! The flights before the tangency can amplify the change in Γ so much that
//! the new contact is no longer slow at the bisection's far end; the minimum
//! `G(m)` itself is smooth in Γ, so the secant of `G(m)` through the end and
//! a second point of the orbit's range finds the tangency in the bracket.
//!
//! Behind a long chain of flights an orbit through rest can hold its itinerary
//! over less than the requested precision (near Γ = 10.65 a landing moves by
//! 1e-4 rad per 1e-14 in Γ). An end that none of the above names is bisected on
//! to one floating-point step, where a landing that crosses `θa` between the
//! two sides names a rest beginning or ending, and a minimum that reaches zero
//! a grazing.
//!
//! The side beyond an end is named after the attractor the ball settles on
//! there: a periodic orbit, or a ball that comes back to rest, which from then
//! on repeats exactly (`aperiodic` when its period is beyond the search's
//! limits). Beyond an orbit through rest the ball from rest is run first just
//! beyond the end, 100 precisions away (1e-8 at the default), since grid
//! points can lie past windows narrower than a step: the relaunch orbits
//! between a rest ending and a rest beginning 3.4e-4 apart at e = 0, Γ = 7.2201,
//! or at e = 0.5 the orbit that returns to rest every four cycles just below
//! Γ = 4.5736 (where `P2 chatter` begins), with three grid points below whose
//! returns take 24 or 25 cycles. Grid points whose run has not settled are
//! passed over, up to 20 (five for `e > 0`): near a period doubling the
//! simulation settles slowly.
//!
//! Bisection on the validity of a superstable rest orbit is exact (no transient),
//! and relaunch orbits are continued by Newton, so neither suffers the critical
//! slowing down that defeats locating bifurcations by simulation. Every test of
//! validity starts Newton from the orbit at the nearest valid point, and an end
//! counts only if the orbit is lost a precision away from it: Newton started
//! far off can fail where the orbit goes on. Windows narrower than the coarse
//! grid spacing are not seen, unless a doubled orbit seen on the grid leads to
//! its parent (below).
//!
//! For `0 < e < 1` ([`super::bouncing`]) every attractor found from a grid of
//! initial conditions is continued the same way: an orbit through rest (complete
//! chattering) while the ball still comes to rest with the same period, an orbit
//! without rest by Newton on the exact impact map while both multipliers stay
//! inside the unit circle. The kinds added there:
//!
//! | at the end of the orbit | kind (Γ increasing) |
//! |---|---|
//! | the chattering's accumulation point reaches the take-off phase | `chattering_ends` / `chattering_begins` |
//! | a bounce of a bouncing orbit starts a complete chattering | `chattering_begins` / `chattering_ends` |
//! | a flight's gap minimum on a convex arc reaches 0, or an impact speed on a convex arc → 0 | `grazing` |
//! | inside an orbit through rest, a flight before the chattering gains or loses a slow contact on a convex arc | `grazing` |
//! | the same at the gap's inflection `θb` | `soft_landing` |
//!
//! A grazing of a bouncing orbit is where one of its flights touches the plate
//! tangentially, `G(m) = G'(m) = 0` with `G''(m) > 0`: beyond it the flight
//! ends at the new contact and the orbit is gone. Its validity is the sign of
//! `G(m)`, so the bisection locates the zero, and the secant of `G(m)` (or,
//! seen from the orbit that has the contact, of `u²`, which vanishes linearly)
//! through the end and a second point of the orbit confirms it within the
//! bracket; this test comes before the others, since the new contact can also
//! start a chattering. (At small e the period-1 orbit becomes physical at such
//! a grazing: checked to 1e-9 against the tangency of its closed form.)
//!
//! An orbit through rest of the bouncing ball keeps its period across a
//! contact gained or lost before its chattering: the new contact is slow, the
//! ball leaves it with `e` times that speed and flies on much as before, so
//! the orbit changes continuously and its continuation does not end there.
//! What changes is the number of flights its name counts
//! ([`super::orbit::named_flights`]). Inside the range of each orbit through
//! rest seen on the grid ([`super::bouncing`]) wherever that number differs
//! the interval is halved down to one floating-point step;
//! `contact_change` then finds the slow contact on the side with the
//! extra flight (an impact speed of 1e-7 or less there) and names it by the
//! gap's curvature at it, as `classify` does for `e = 0`. The number also
//! changes where a landing slides across `θb`, the start of the concave arc
//! in which the ball chatters to rest, with no slow contact: the bounce
//! launched there changes sides of the count and nothing else happens, so
//! no transition is reported.
//!
//! A doubled orbit continued back towards the period doubling that gave birth
//! to it collapses onto its parent: Newton on its map converges to the parent
//! twice over. That is the doubled orbit's end; the parent, found there, is
//! continued both ways — back to `λ = −1`, which locates the doubling on the
//! orbit whose multiplier crosses −1 transversally, and on to its own other
//! end — so a parent whose whole range falls between two grid points is
//! still found.

use super::basins::BasinOptions;
use super::impact::Multiplier;
pub use super::orbit::describe;
use super::orbit::{
    Attractor, Orbit, SearchOptions, Step, bouncing, find_attractor, named_flights,
    orbit_from_rest, relaunch_orbit, rest_orbit,
};
use super::params::{BallError, BallParams, check_gamma_range};
use super::sim::{Ball, Flight, Tolerances};
use crate::error::{ParamError, require, require_count};
use crate::output::Progress;
use rayon::prelude::*;
use std::f64::consts::TAU;

/// A located transition.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Transition {
    /// What happens as Γ increases through `gamma`.
    pub kind: &'static str,
    /// Where, to the requested precision.
    pub gamma: f64,
    /// The attractor just below, e.g. `"P1 rest (1 flight)"`.
    pub below: String,
    /// The attractor just above.
    pub above: String,
    /// Flight durations (periods) of the continued orbit at its end.
    pub flight_periods: Vec<f64>,
    /// Multiplier of the continued orbit at its end, if defined.
    pub multiplier: Option<f64>,
    /// The two Floquet multipliers of the continued orbit at its end (`e > 0`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub multipliers: Option<[Multiplier; 2]>,
}

/// Transition kinds, most specific first.
pub const KINDS: [&str; 12] = [
    "whole_period_flight",
    "period_doubling",
    "period_halving",
    "soft_landing",
    "rest_begins",
    "rest_ends",
    "window_start",
    "window_end",
    "chattering_begins",
    "chattering_ends",
    "grazing",
    "attractor_change",
];

/// Checks a target precision of a located transition (in Γ or in e).
pub(super) fn check_precision(precision: f64) -> Result<(), ParamError> {
    require(
        "precision",
        precision,
        "0 < precision < 1e-3",
        precision > 0.0 && precision < 1e-3,
    )
}

/// Options of the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransitionOptions {
    /// Lowest Γ.
    pub gamma_min: f64,
    /// Highest Γ.
    pub gamma_max: f64,
    /// Coarse grid points.
    pub grid: usize,
    /// Target precision in Γ.
    pub precision: f64,
    /// Attractor search settings on the grid.
    pub search: SearchOptions,
    /// Coefficient of restitution, `0 <= e < 1`.
    pub restitution: f64,
    /// Initial conditions scanned at each grid point for `e > 0` (and for the
    /// coexistence report at any `e`).
    pub basins: BasinOptions,
}

impl Default for TransitionOptions {
    fn default() -> Self {
        Self {
            gamma_min: 1.0,
            gamma_max: 11.0,
            grid: 2000,
            precision: 1e-10,
            search: SearchOptions::default(),
            restitution: 0.0,
            basins: BasinOptions::default(),
        }
    }
}

impl TransitionOptions {
    /// The default coarse grid: 2000 points for `e = 0`, 500 for `e > 0`, where
    /// each point scans [`BasinOptions::runs`] initial conditions instead of one.
    pub fn default_grid(restitution: f64) -> usize {
        if restitution > 0.0 { 500 } else { 2000 }
    }

    /// Checks the range.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_gamma_range(self.gamma_min, self.gamma_max, "")?;
        require_count("grid", self.grid as u64, 2, 1_000_000, " points")?;
        check_precision(self.precision)?;
        self.basins.validate()?;
        BallParams {
            gamma: self.gamma_max,
            restitution: self.restitution,
        }
        .validate()
    }

    /// The coarse grid (from just above Γ = 1).
    pub fn gammas(&self) -> Vec<f64> {
        let lo = self.gamma_min.max(1.0 + 1e-6);
        let n = self.grid;
        (0..n)
            .map(|i| lo + (self.gamma_max - lo) * i as f64 / (n - 1) as f64)
            .collect()
    }
}

/// The parameter an orbit is continued in, the other held fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// Γ, at the orbit's restitution.
    Gamma,
    /// The restitution e, at the orbit's Γ (`e > 0` orbits only).
    Restitution,
}

impl Axis {
    /// `base` with this parameter set to `x`.
    pub fn at(self, base: BallParams, x: f64) -> BallParams {
        match self {
            Axis::Gamma => BallParams { gamma: x, ..base },
            Axis::Restitution => BallParams {
                restitution: x,
                ..base
            },
        }
    }
}

/// Whether the orbit `reference` still exists, with its itinerary, at `params`.
pub(super) fn continue_orbit(
    reference: &Orbit,
    params: BallParams,
    tol: Tolerances,
) -> Option<Orbit> {
    if params.restitution > 0.0 {
        return continue_bouncing(reference, params, tol);
    }
    if reference.rests() {
        orbit_from_rest(params, tol, &reference.itinerary, reference.period_cycles)
            .ok()
            .flatten()
    } else {
        let o = relaunch_orbit(
            params,
            tol,
            reference.flights[0].takeoff_theta,
            &reference.itinerary,
            reference.period_cycles,
        )?;
        o.multiplier.filter(|m| m.abs() < 1.0).map(|_| o)
    }
}

/// `e > 0`: an orbit through rest while the ball still rests with the same
/// period; one without rest while Newton converges, to an orbit of as many
/// flights (not its half-period parent, [`half_period_parent`]), with both
/// multipliers inside the unit circle.
fn continue_bouncing(reference: &Orbit, params: BallParams, tol: Tolerances) -> Option<Orbit> {
    if reference.rests() {
        return rest_orbit(params, tol, reference.period_cycles)
            .ok()
            .flatten()
            .filter(|o| o.period_cycles == reference.period_cycles);
    }
    let o = newton_from(reference, params, tol)?;
    (o.flights.len() == reference.flights.len()).then_some(())?;
    o.floquet.filter(|m| m[0].norm() < 1.0).map(|_| o)
}

/// Newton on the impact map for an orbit like `reference` (its flights and
/// cycles), from its first launch, at `params`; [`bouncing`] reports an orbit
/// that repeats a shorter one as the shorter one.
fn newton_from(reference: &Orbit, params: BallParams, tol: Tolerances) -> Option<Orbit> {
    let f0 = reference.flights[0];
    bouncing(
        params,
        tol,
        (f0.takeoff_theta, f0.launch_speed),
        reference.flights.len(),
        reference.period_cycles,
    )
}

/// `e > 0`: the stable orbit of half the flights and cycles that the orbit
/// `end` (no rest) has collapsed onto at `params`, past its end. Newton from
/// the doubled orbit converges to its parent twice over beyond the period
/// doubling that gave birth to it (the two halves of the doubled orbit meet
/// there, and its multiplier, the square of the parent's, is +1).
pub(super) fn half_period_parent(
    end: &Orbit,
    params: BallParams,
    tol: Tolerances,
) -> Option<Orbit> {
    if end.rests() || params.restitution == 0.0 {
        return None;
    }
    let o = newton_from(end, params, tol)?;
    let half = 2 * o.flights.len() == end.flights.len() && 2 * o.period_cycles == end.period_cycles;
    (half && o.floquet.is_some_and(|m| m[0].norm() < 1.0)).then_some(o)
}

/// Flights just past the end of `end`'s validity, at `params`: from rest, or
/// from its first launch phase.
pub(super) fn probe(end: &Orbit, params: BallParams, tol: Tolerances) -> Vec<Flight> {
    if params.restitution > 0.0 {
        let f0 = end.flights[0];
        let ball = if end.rests() {
            Ball::new(params, tol)
        } else {
            Ball::launched(params, tol, f0.takeoff_theta, f0.launch_speed)
        };
        let Ok(mut ball) = ball else {
            return Vec::new();
        };
        return (0..=end.flights.len())
            .map_while(|_| ball.next_flight().ok())
            .collect();
    }
    let start = if end.rests() {
        None
    } else {
        Some(end.flights[0].takeoff_theta)
    };
    super::orbit::run_e0(params, tol, start, end.flights.len() + 1).unwrap_or_default()
}

/// Smallest relative acceleration `G'' = sin θ − 1/Γ` at a contact of
/// vanishing speed for it to count as a grazing rather than the soft landing
/// at `θb` (where `G''` vanishes with the speed; a transition located to
/// 1e-10 in Γ leaves `G''` there of order 1e-3).
const GRAZING_CURVATURE: f64 = 1e-2;

/// Names what ended the orbit `end`, given the flights just beyond (`beyond`).
pub(super) fn classify(end: &Orbit, beyond: &[Flight], upward: bool) -> &'static str {
    if end.params.restitution > 0.0 {
        return classify_bouncing(end, beyond, upward);
    }
    let arcs = super::flight::Arcs::new(end.params.gamma);
    // A landing at a curvature change of the gap switches between sticking and relaunch.
    let near_takeoff = end.flights.iter().any(|f| {
        [arcs.theta_a, arcs.theta_b].iter().any(|&b| {
            let d = (f.landing_theta - b).rem_euclid(TAU);
            d.min(TAU - d) < 1e-4
        })
    });
    let lambda = end.multiplier.unwrap_or(0.0);
    let soft: Vec<&Flight> = end
        .flights
        .iter()
        .chain(beyond)
        .filter(|f| f.impact_speed < 1e-3)
        .collect();
    // A contact with vanishing speed where the gap is still clearly convex is
    // a tangency inside a flight (grazing); at the gap's inflection θb it is
    // the soft landing.
    let inv_gamma = 1.0 / end.params.gamma;
    let grazes = |f: &&Flight| f.landing_theta.sin() - inv_gamma > GRAZING_CURVATURE;
    if !soft.is_empty() && soft.iter().all(grazes) {
        "grazing"
    } else if !soft.is_empty() {
        "soft_landing"
    } else if near_takeoff {
        match (end.rests() == upward, end.flights.len()) {
            (true, 1) => "whole_period_flight",
            (true, _) => "rest_ends",
            (false, _) => "rest_begins",
        }
    } else if (lambda + 1.0).abs() < 1e-2 {
        if upward {
            "period_doubling"
        } else {
            "period_halving"
        }
    } else if (lambda - 1.0).abs() < 1e-2 {
        if upward { "window_end" } else { "window_start" }
    } else {
        "attractor_change"
    }
}

/// `e > 0`: what ended `end` (see the module docs).
fn classify_bouncing(end: &Orbit, beyond: &[Flight], upward: bool) -> &'static str {
    let theta_a = super::flight::Arcs::new(end.params.gamma).theta_a;
    let near = |a: f64, b: f64| {
        let d = (a - b).rem_euclid(TAU);
        d.min(TAU - d) < 1e-2
    };
    let jumped = end
        .flights
        .iter()
        .zip(beyond)
        .any(|(a, b)| (a.tau - b.tau).abs() > 1e-3);
    let soft = end.min_impact_speed() < 1e-3;
    if end.rests() {
        let rest_theta = end.flights.last().map_or(0.0, |f| match f.outcome {
            super::sim::Outcome::Chatter { theta, .. } => theta,
            _ => f.landing_theta,
        });
        return if near(rest_theta, theta_a) {
            if upward {
                "chattering_ends"
            } else {
                "chattering_begins"
            }
        } else if jumped || soft {
            "grazing"
        } else {
            "attractor_change"
        };
    }
    let lambda = end.floquet.map_or(0.0, |m| m[0].re);
    let rests_beyond = beyond
        .iter()
        .any(|f| f.outcome != super::sim::Outcome::Relaunch);
    if (lambda + 1.0).abs() < 1e-2 {
        if upward {
            "period_doubling"
        } else {
            "period_halving"
        }
    } else if (lambda - 1.0).abs() < 1e-2 {
        if upward { "window_end" } else { "window_start" }
    } else if rests_beyond {
        if upward {
            "chattering_begins"
        } else {
            "chattering_ends"
        }
    } else if jumped || soft {
        "grazing"
    } else {
        "attractor_change"
    }
}

/// Continues `orbit` (valid at `from`) along `axis` in steps of `step` (signed)
/// until it stops being valid or leaves `[lo, hi]`, then bisects where it ends;
/// `None` if it is valid over the whole range in that direction. Each test
/// starts Newton from the orbit at the nearest valid point; a loss that the
/// orbit a precision away does not confirm was Newton's, not the orbit's, and
/// the continuation goes on from there with half the step.
pub(super) fn end_of_orbit(
    orbit: &Orbit,
    axis: Axis,
    from: f64,
    step: f64,
    (lo, hi): (f64, f64),
    precision: f64,
    tol: Tolerances,
) -> Option<(f64, Orbit, f64)> {
    let mut good = from;
    let mut last = orbit.clone();
    let mut step = step;
    loop {
        let mut bad = loop {
            let next = good + step;
            if next < lo || next > hi {
                return None;
            }
            match continue_orbit(&last, axis.at(last.params, next), tol) {
                Some(o) => {
                    good = next;
                    last = o;
                }
                None => break next,
            }
        };
        while (bad - good).abs() > precision {
            let mid = 0.5 * (good + bad);
            match continue_orbit(&last, axis.at(last.params, mid), tol) {
                Some(o) => {
                    good = mid;
                    last = o;
                }
                None => bad = mid,
            }
        }
        // `bad` may have failed from an orbit far from it (Newton started
        // outside its basin while the orbit goes on): the end is only where
        // the orbit is lost from a precision away.
        match continue_orbit(&last, axis.at(last.params, bad), tol) {
            None => return Some((0.5 * (good + bad), last, bad)),
            Some(o) => {
                good = bad;
                last = o;
                step *= 0.5;
            }
        }
    }
}

/// Locates every transition of the `e = 0` attractor in the range (the
/// options validated by the caller, [`super::locate::locate`]).
pub fn locate_inelastic(
    opts: &TransitionOptions,
    tol: Tolerances,
    progress: &Progress,
) -> Result<Vec<Transition>, BallError> {
    let gammas = opts.gammas();
    let attractors: Vec<Attractor> = gammas
        .par_iter()
        .map(|&gamma| {
            let a = find_attractor(
                BallParams {
                    gamma,
                    restitution: 0.0,
                },
                tol,
                opts.search,
            );
            progress.inc(1);
            a
        })
        .collect::<Result<_, _>>()?;
    Ok(refine(
        &gammas,
        &attractors,
        opts.precision,
        tol,
        opts.search,
    ))
}

/// Distance beyond a located end, in target precisions, at which the ball from
/// rest is run to name the other side of an orbit through rest
/// ([`from_rest_beyond`]): 1e-8 in Γ at the default precision, far outside the
/// bisection's bracket and inside the narrowest windows met (7.4e-8 at e = 0
/// near Γ = 10.6048).
const BEYOND: f64 = 100.0;

/// Whether the run that found `a` has settled: a periodic orbit, or a ball that
/// came back to rest, which from there repeats exactly (only its period is
/// beyond the search's limits). Anything else may be a slow transient.
pub(super) fn settled(a: &Attractor) -> bool {
    match a {
        Attractor::Periodic(_) => true,
        Attractor::Aperiodic(flights) => flights
            .iter()
            .any(|f| f.outcome != super::sim::Outcome::Relaunch),
    }
}

/// The attractor from rest just beyond the end at `gamma` of an orbit through
/// rest, at `gamma ± BEYOND·precision` (up or down), if that is inside
/// `[lo, hi]` and within half the grid step `h`. The ball from rest has no
/// transient to outlast once it rests again; the grid points beyond can lie
/// past windows narrower than a step.
pub(super) fn from_rest_beyond(
    at: BallParams,
    upward: bool,
    (precision, h): (f64, f64),
    (lo, hi): (f64, f64),
    tol: Tolerances,
    search: SearchOptions,
) -> Option<Attractor> {
    let d = (BEYOND * precision).min(0.5 * h);
    let gamma = if upward { at.gamma + d } else { at.gamma - d };
    (lo..=hi).contains(&gamma).then_some(())?;
    find_attractor(BallParams { gamma, ..at }, tol, search).ok()
}

/// Locates the transitions between neighbouring attractors of an evenly spaced
/// grid `gammas` (all > 1) to `precision` in Γ, the attractors found from rest
/// with `search`.
pub fn refine(
    gammas: &[f64],
    attractors: &[Attractor],
    precision: f64,
    tol: Tolerances,
    search: SearchOptions,
) -> Vec<Transition> {
    let n = gammas.len();
    if n < 2 {
        return Vec::new();
    }
    let (lo, hi) = (gammas[0], gammas[n - 1]);
    let key = |a: &Attractor| -> Option<(Vec<Step>, u64)> {
        match a {
            Attractor::Periodic(o) => Some((o.itinerary.clone(), o.period_cycles)),
            Attractor::Aperiodic(_) => None,
        }
    };
    let pairs: Vec<usize> = (0..n - 1)
        .filter(|&i| key(&attractors[i]) != key(&attractors[i + 1]))
        .collect();
    let h = (hi - lo) / (n - 1) as f64;
    // Each periodic orbit next to a change is continued outwards (through grid
    // points where the simulation had not yet settled, as near a period doubling)
    // until it ends.
    let ends: Vec<(usize, bool)> = pairs
        .iter()
        .flat_map(|&i| [(i, true), (i + 1, false)])
        .collect();
    let found: Vec<Transition> = ends
        .par_iter()
        .filter_map(|&(i, upward)| {
            let Attractor::Periodic(o) = &attractors[i] else {
                return None;
            };
            let step = if upward { h } else { -h };
            let (g, end, bad) =
                end_of_orbit(o, Axis::Gamma, gammas[i], step, (lo, hi), precision, tol)?;
            // This side is the continued orbit; the other is the first settled
            // attractor from rest just beyond an orbit through rest, else on
            // the grid beyond (near a period doubling the simulation settles
            // slowly, so the nearest points may look aperiodic).
            let j = gammas.partition_point(|&x| x < g);
            let beyond: Box<dyn Iterator<Item = usize>> = if upward {
                Box::new(j.min(n - 1)..n)
            } else {
                Box::new((0..j).rev())
            };
            let near = o
                .rests()
                .then(|| {
                    let at = Axis::Gamma.at(end.params, g);
                    from_rest_beyond(at, upward, (precision, h), (lo, hi), tol, search)
                })
                .flatten();
            let other = near
                .iter()
                .chain(beyond.take(20).map(|k| &attractors[k]))
                .find(|a| settled(a))
                .map_or("aperiodic".to_string(), describe);
            Some(transition(&end, other, upward, g, bad, tol))
        })
        .collect();
    merge(found, precision)
}

/// Largest distance in Γ, inside the orbit's range, of the second point
/// through which [`grazing_ends`] follows the gap's minima.
const GRAZING_SECANT_STEP: f64 = 1e-7;

/// Whether a grazing ends `end` (valid at its Γ, lost at `bad`): the minimum
/// of one of its flights' gaps on a convex arc ([`super::flight::convex_minima`]:
/// above zero before a tangency, below it past a contact that is about to
/// vanish) reaches zero within the bisection's bracket. `G(m)` is smooth in Γ,
/// so the secant through the end and a second point of the orbit's range
/// locates its zero to far better than the bracket. This names the grazings
/// whose contact speed, amplified by the flights before it, is no longer
/// small at the bracket's far end, which [`classify`] cannot tell.
fn grazing_ends(end: &Orbit, bad: f64, tol: Tolerances) -> bool {
    let good = end.params.gamma;
    let bracket = (bad - good).abs();
    // The second point: the farthest of 1e-7, 1e-8, … 1e-12 inside where the
    // orbit still holds (behind long chains of flights its range can be
    // shorter).
    let Some((inside, other)) = (0..6)
        .map(|k| good - GRAZING_SECANT_STEP * 0.1f64.powi(k) * (bad - good).signum())
        .take_while(|&x| (x - good).abs() > 4.0 * bracket)
        .find_map(|x| continue_orbit(end, Axis::Gamma.at(end.params, x), tol).map(|o| (x, o)))
    else {
        return false;
    };
    let minima = |o: &Orbit, f: &Flight| {
        let arcs = super::flight::Arcs::new(o.params.gamma);
        let gap = super::flight::Gap::new(f.takeoff_theta, f.launch_speed, o.params.gamma);
        super::flight::convex_minima(&gap, &arcs, f.tau, tol.root)
    };
    let vanishes = |at_end: f64, at_inside: f64| {
        let zero = good + at_end * (good - inside) / (at_inside - at_end);
        (zero - good).abs() <= 2.0 * bracket
    };
    let tangency = end.flights.iter().zip(&other.flights).any(|(f, g)| {
        let near = minima(&other, g);
        minima(end, f).iter().any(|&(arc, _, at_end)| {
            near.iter()
                .any(|&(arc2, _, at_inside)| arc == arc2 && vanishes(at_end, at_inside))
        })
    });
    // `e > 0`, seen from the other side: the orbit whose flight is cut in two
    // by the new contact ends where that contact's speed `u` vanishes, on a
    // convex arc (at `θb` it is the soft landing), as `u² ∝ Γ − Γg`.
    let convex =
        |o: &Orbit, f: &Flight| f.landing_theta.sin() - 1.0 / o.params.gamma > GRAZING_CURVATURE;
    let touch = end.params.restitution > 0.0
        && !end.rests()
        && end.flights.iter().zip(&other.flights).any(|(f, g)| {
            convex(end, f)
                && f.impact_speed < 1e-2
                && vanishes(f.impact_speed.powi(2), g.impact_speed.powi(2))
        });
    tangency || touch
}

/// Largest impact speed of the contact that a flight of an orbit through rest
/// gains or loses ([`contact_change`]); at a bracket of one floating-point
/// step the new contact's speed is of order 1e-7 at a grazing (it grows as
/// the square root of the distance in Γ) and 1e-9 at a soft landing.
const SLOW_CONTACT: f64 = 1e-3;

/// `e > 0`: the transition between two orbits through rest of one period one
/// floating-point step apart in Γ (`a` below, `b` above) whose names count
/// different numbers of flights ([`named_flights`]), if it is one: the side
/// with more flights has, before its chattering, a contact slower than
/// [`SLOW_CONTACT`], which the other side's flight passes over. Where the gap
/// is clearly convex at that contact it is a `grazing`, at the inflection
/// `θb` a `soft_landing` (as for `e = 0`). Otherwise a landing has slid across
/// `θb` and only the count of the chattering's bounces has changed: `None`.
pub(super) fn contact_change(a: &Orbit, b: &Orbit) -> Option<Transition> {
    let more = if named_flights(a) > named_flights(b) {
        a
    } else {
        b
    };
    let slow = more.flights[..named_flights(more)]
        .iter()
        .min_by(|f, g| f.impact_speed.total_cmp(&g.impact_speed))
        .filter(|f| f.impact_speed < SLOW_CONTACT)?;
    let curvature = slow.landing_theta.sin() - 1.0 / more.params.gamma;
    Some(Transition {
        kind: if curvature > GRAZING_CURVATURE {
            "grazing"
        } else {
            "soft_landing"
        },
        gamma: 0.5 * (a.params.gamma + b.params.gamma),
        below: describe(&Attractor::Periodic(a.clone())),
        above: describe(&Attractor::Periodic(b.clone())),
        flight_periods: more.flights.iter().map(|f| f.periods()).collect(),
        multiplier: None,
        multipliers: more.floquet,
    })
}

/// The transition where the continued orbit `end` ends at `gamma` (first
/// lost at `bad`), going up in Γ or down, with `other` the attractor beyond.
pub(super) fn transition(
    end: &Orbit,
    other: String,
    upward: bool,
    gamma: f64,
    bad: f64,
    tol: Tolerances,
) -> Transition {
    let this = describe(&Attractor::Periodic(end.clone()));
    let (below, above) = if upward { (this, other) } else { (other, this) };
    // For a bouncing orbit (e > 0, no rest) the defining conditions of a
    // grazing come first: the contact that appears there can also start a
    // chattering. (In a chattering the soft bounces near θa are many, and
    // its accumulation point reaching θa is what ends the orbit.)
    let (mut gamma, mut end) = (gamma, end.clone());
    let kind = if end.params.restitution > 0.0 && !end.rests() && grazing_ends(&end, bad, tol) {
        "grazing"
    } else {
        match classify(
            &end,
            &probe(&end, Axis::Gamma.at(end.params, bad), tol),
            upward,
        ) {
            "attractor_change" if grazing_ends(&end, bad, tol) => "grazing",
            "attractor_change" if end.params.restitution == 0.0 && end.rests() => {
                let (fine, fine_bad) = refine_exact(&end, bad, tol);
                let kind = crossing_kind(&fine, fine_bad, upward, tol);
                gamma = 0.5 * (fine.params.gamma + fine_bad);
                end = fine;
                kind
            }
            kind => kind,
        }
    };
    Transition {
        kind,
        gamma,
        below,
        above,
        flight_periods: end.flights.iter().map(|f| f.periods()).collect(),
        multiplier: end.multiplier,
        multipliers: end.floquet,
    }
}

/// An `e = 0` orbit through rest (exact, no Newton) bisected from `end` towards
/// `bad` until the bracket is one floating-point step: the orbit at the last
/// valid Γ and the first lost Γ. Behind a long chain of flights a landing can
/// move by 1e-4 rad per 1e-14 in Γ, and windows of an itinerary narrower than
/// the requested precision are bounded by events that only this shows.
fn refine_exact(end: &Orbit, mut bad: f64, tol: Tolerances) -> (Orbit, f64) {
    let mut good = end.clone();
    loop {
        let mid = 0.5 * (good.params.gamma + bad);
        if mid == good.params.gamma || mid == bad {
            return (good, bad);
        }
        match continue_orbit(&good, Axis::Gamma.at(good.params, mid), tol) {
            Some(o) => good = o,
            None => bad = mid,
        }
    }
}

/// What ends the `e = 0` orbit through rest `end` at a floating-point bracket
/// (`bad` the first lost Γ): a landing that crosses the take-off phase `θa`
/// between the two (the same flight on the plate on one side, relaunched on
/// the other: rest begins or ends), or a grazing ([`grazing_ends`]); else
/// `attractor_change`.
fn crossing_kind(end: &Orbit, bad: f64, upward: bool, tol: Tolerances) -> &'static str {
    let beyond = probe(end, Axis::Gamma.at(end.params, bad), tol);
    let theta_a = |g: f64| super::flight::Arcs::new(g).theta_a;
    // Signed distance of a landing from θa, in (−π, π].
    let from_a = |f: &Flight, g: f64| {
        let d = (f.landing_theta - theta_a(g)).rem_euclid(TAU);
        if d > std::f64::consts::PI { d - TAU } else { d }
    };
    let crosses = end.flights.iter().zip(&beyond).any(|(f, b)| {
        let (x, y) = (from_a(f, end.params.gamma), from_a(b, bad));
        x * y <= 0.0 && x.abs() < 1e-2 && y.abs() < 1e-2 && f.outcome != b.outcome
    });
    if crosses {
        match (end.rests() == upward, end.flights.len()) {
            (true, 1) => "whole_period_flight",
            (true, _) => "rest_ends",
            (false, _) => "rest_begins",
        }
    } else if grazing_ends(end, bad, tol) {
        "grazing"
    } else {
        "attractor_change"
    }
}

/// The same bifurcation reached from several grid points, or from both sides, is
/// reported once, under its most specific name.
pub(super) fn merge(mut found: Vec<Transition>, precision: f64) -> Vec<Transition> {
    let rank = |k: &str| KINDS.iter().position(|&x| x == k).unwrap_or(KINDS.len());
    found.sort_by(|a, b| a.gamma.total_cmp(&b.gamma));
    let mut merged: Vec<Transition> = Vec::with_capacity(found.len());
    for t in found {
        match merged.last_mut() {
            Some(prev) if (prev.gamma - t.gamma).abs() < 10.0 * precision => {
                if rank(t.kind) < rank(prev.kind) {
                    *prev = t;
                }
            }
            _ => merged.push(t),
        }
    }
    merged
}
