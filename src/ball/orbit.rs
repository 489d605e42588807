//! Periodic attractors of the ball and their stability.
//!
//! The attractor is found by simulation: after a transient, the smallest `p` for
//! which the landing phases and landing outcomes repeat with period `p` flights.
//! For `e = 0` the orbit is then made exact:
//!
//! - an orbit that includes a rest restarts from the take-off phase `θa` every
//!   period, so one period simulated from rest *is* the orbit, and it is
//!   superstable (multiplier 0: the rest forgets every perturbation);
//! - an orbit without rest is a fixed point of the `p`-fold map of launch phases,
//!   refined by Newton's method. For a flight launched at `θk` (with the plate's
//!   velocity) that lands after `τk` with relative speed `uk`, implicit
//!   differentiation of the landing condition gives
//!   `dθ(k+1)/dθk = τk (1/Γ − sin θk) / uk`, and the multiplier is the product over
//!   one period. It is undefined at a soft landing (`uk → 0`).
//!
//! For `0 < e < 1` the same two cases hold with the state `(θ, w)` of launch
//! phase and speed ([`super::impact`]): an orbit that rests (after a complete
//! chattering sequence) restarts at `θa` every period and is superstable (both
//! Floquet multipliers 0), and since every rest ends at `θa` the ball has at most
//! one such orbit; an orbit without rest is refined by Newton's method on the
//! exact impact map and carries the two multipliers of its monodromy matrix.

use super::impact::{Multiplier, bouncing_orbit};
use super::params::{BallError, BallParams};
use super::sim::{Ball, Flight, Outcome, Tolerances, advance};
use std::f64::consts::TAU;

/// One flight's place in an orbit: whether it ended on the plate (stick or
/// chatter). Together with the period in cycles this is what a transition changes;
/// which cycle a landing falls in depends on the phase origin and is not compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Step {
    /// True if the flight ended on the plate.
    pub rests: bool,
}

/// A periodic attractor.
#[derive(Debug, Clone, PartialEq)]
pub struct Orbit {
    /// Parameters.
    pub params: BallParams,
    /// The flights of one period, starting after a rest if there is one.
    pub flights: Vec<Flight>,
    /// Period in drive cycles.
    pub period_cycles: u64,
    /// The itinerary, one step per flight.
    pub itinerary: Vec<Step>,
    /// Stability multiplier of the launch-phase map (`e = 0` only): 0 for orbits
    /// with a rest, `None` where undefined.
    pub multiplier: Option<f64>,
    /// Floquet multipliers of the map of launch phase and speed (`e > 0` only),
    /// largest modulus first: both 0 for an orbit with a rest.
    pub floquet: Option<[Multiplier; 2]>,
}

impl Orbit {
    /// True if the orbit includes a rest on the plate.
    pub fn rests(&self) -> bool {
        self.itinerary.iter().any(|s| s.rests)
    }

    /// The smallest impact speed along the orbit.
    pub fn min_impact_speed(&self) -> f64 {
        self.flights
            .iter()
            .map(|f| f.impact_speed)
            .fold(f64::INFINITY, f64::min)
    }
}

/// What the ball settles into.
#[derive(Debug, Clone, PartialEq)]
pub enum Attractor {
    /// A periodic orbit.
    Periodic(Orbit),
    /// No period up to the search limit: chaos or a very long cycle. Holds the
    /// flights sampled.
    Aperiodic(Vec<Flight>),
}

/// Options of the attractor search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchOptions {
    /// Flights discarded before looking for a period.
    pub transient: usize,
    /// Longest period looked for, in flights.
    pub max_period: usize,
    /// Phase agreement required for a repeat, radians.
    pub repeat_tol: f64,
}

impl SearchOptions {
    /// Flights to record after the transient to detect the longest period.
    pub fn flights_needed(&self) -> usize {
        2 * self.max_period + 2
    }
}

impl Default for SearchOptions {
    fn default() -> Self {
        Self {
            transient: 400,
            max_period: 48,
            repeat_tol: 1e-8,
        }
    }
}

fn step_of(f: &Flight) -> Step {
    Step {
        rests: !matches!(f.outcome, Outcome::Relaunch),
    }
}

fn circular_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

/// Finds the attractor reached from rest at phase 0.
pub fn find_attractor(
    params: BallParams,
    tol: Tolerances,
    opts: SearchOptions,
) -> Result<Attractor, BallError> {
    find_attractor_from(params, tol, opts, None)
}

/// Finds the attractor reached from rest (`start = None`) or from a launch at
/// phase `θ` with relative speed `w` (`start = Some((θ, w))`).
pub fn find_attractor_from(
    params: BallParams,
    tol: Tolerances,
    opts: SearchOptions,
    start: Option<(f64, f64)>,
) -> Result<Attractor, BallError> {
    let mut ball = match start {
        None => Ball::new(params, tol)?,
        Some((theta, w)) => Ball::launched(params, tol, theta, w)?,
    };
    for _ in 0..opts.transient {
        ball.next_flight()?;
    }
    let n = opts.flights_needed();
    let flights = (0..n)
        .map(|_| ball.next_flight())
        .collect::<Result<Vec<_>, _>>()?;
    classify_flights(params, tol, flights, opts)
}

/// The attractor shown by `flights` recorded after a transient (at least
/// [`SearchOptions::flights_needed`] of them): periodic if the landings repeat.
pub fn classify_flights(
    params: BallParams,
    tol: Tolerances,
    flights: Vec<Flight>,
    opts: SearchOptions,
) -> Result<Attractor, BallError> {
    let n = flights.len();
    // A bouncing ball that rests once is on the one orbit through rest for good,
    // however many chattering bounces its period holds; a return to rest
    // longer than `MAX_REST_CYCLES` counts as aperiodic.
    if params.restitution > 0.0 && flights.iter().any(|f| step_of(f).rests) {
        return Ok(match rest_orbit(params, tol, MAX_REST_CYCLES)? {
            Some(o) => Attractor::Periodic(o),
            None => Attractor::Aperiodic(flights),
        });
    }
    let period = (1..=opts.max_period.min(n.saturating_sub(2) / 2)).find(|&p| {
        (0..n - p).all(|i| {
            let (a, b) = (&flights[i], &flights[i + p]);
            step_of(a) == step_of(b)
                && circular_distance(a.landing_theta, b.landing_theta) < opts.repeat_tol
        })
    });
    let Some(p) = period else {
        return Ok(Attractor::Aperiodic(flights));
    };
    let start = canonical_start(&flights[..2 * p]);
    let one: Vec<Flight> = flights[start..start + p].to_vec();
    let period_cycles = flights[start + p].takeoff_cycle - flights[start].takeoff_cycle;
    let orbit = if params.restitution == 0.0 {
        exact_orbit(params, tol, &one, period_cycles)?
    } else {
        bouncing(
            params,
            tol,
            (one[0].takeoff_theta, one[0].launch_speed),
            p,
            period_cycles,
        )
    };
    Ok(Attractor::Periodic(orbit.unwrap_or_else(|| Orbit {
        params,
        itinerary: one.iter().map(step_of).collect(),
        flights: one,
        period_cycles,
        multiplier: None,
        floquet: None,
    })))
}

/// Where one period of a periodic flight sequence (`flights` holds two periods)
/// starts: after a rest if there is one, else at the smallest launch phase.
fn canonical_start(flights: &[Flight]) -> usize {
    let p = flights.len() / 2;
    if let Some(i) = (0..p).find(|&i| step_of(&flights[i]).rests) {
        return (i + 1) % p;
    }
    (0..p)
        .min_by(|&a, &b| {
            flights[a]
                .takeoff_theta
                .total_cmp(&flights[b].takeoff_theta)
        })
        .unwrap_or(0)
}

/// Runs `p` flights of the `e = 0` ball from rest (`theta = None`) or launched at
/// `theta` with the plate's velocity.
pub fn run_e0(
    params: BallParams,
    tol: Tolerances,
    theta: Option<f64>,
    p: usize,
) -> Result<Vec<Flight>, BallError> {
    let mut ball = match theta {
        None => Ball::new(params, tol)?,
        Some(th) => Ball::launched(params, tol, th, 0.0)?,
    };
    (0..p).map(|_| ball.next_flight()).collect()
}

/// The exact `e = 0` orbit with the itinerary of `approx` (one period), or `None`
/// if it cannot be made exact with that itinerary.
pub fn exact_orbit(
    params: BallParams,
    tol: Tolerances,
    approx: &[Flight],
    period_cycles: u64,
) -> Result<Option<Orbit>, BallError> {
    let itinerary: Vec<Step> = approx.iter().map(step_of).collect();
    if itinerary.iter().any(|s| s.rests) {
        return orbit_from_rest(params, tol, &itinerary, period_cycles);
    }
    Ok(relaunch_orbit(
        params,
        tol,
        approx[0].takeoff_theta,
        &itinerary,
        period_cycles,
    ))
}

/// The orbit through a rest: one period simulated from rest, checked against the
/// itinerary, whose last flight must end on the plate.
pub fn orbit_from_rest(
    params: BallParams,
    tol: Tolerances,
    itinerary: &[Step],
    expected_cycles: u64,
) -> Result<Option<Orbit>, BallError> {
    let flights = run_e0(params, tol, None, itinerary.len())?;
    let steps: Vec<Step> = flights.iter().map(step_of).collect();
    if steps != itinerary || !steps.last().is_some_and(|s| s.rests) {
        return Ok(None);
    }
    let last = flights[flights.len() - 1];
    // The period ends at the next take-off after the last landing.
    let theta_a = super::flight::Arcs::new(params.gamma).theta_a;
    let period_cycles =
        last.landing_cycle - flights[0].takeoff_cycle + u64::from(last.landing_theta > theta_a);
    if period_cycles != expected_cycles {
        return Ok(None);
    }
    Ok(Some(Orbit {
        params,
        flights,
        period_cycles,
        itinerary: steps,
        multiplier: Some(0.0),
        floquet: None,
    }))
}

/// Most flights a bouncing ball may take from rest to its next rest for the
/// orbit through rest to count as one ([`rest_orbit`]).
pub const MAX_REST_FLIGHTS: usize = 20_000;

/// Longest period, in cycles, of an orbit through rest of the bouncing ball that
/// the attractor search calls periodic. Longer returns to rest follow chaotic
/// excursions whose period changes at a dense set of Γ; like the periods beyond
/// [`SearchOptions::max_period`] flights they count as aperiodic, whatever the
/// number of bounces (which depends on where the chattering is summed).
pub const MAX_REST_CYCLES: u64 = 12;

/// The orbit through rest of the bouncing ball (`e > 0`): from rest at `θa` to
/// the next rest, if the ball comes to rest within `max_cycles` cycles of its
/// take-off (and [`MAX_REST_FLIGHTS`] flights).
pub fn rest_orbit(
    params: BallParams,
    tol: Tolerances,
    max_cycles: u64,
) -> Result<Option<Orbit>, BallError> {
    let mut ball = Ball::new(params, tol)?;
    let mut flights: Vec<Flight> = Vec::new();
    while flights.len() < MAX_REST_FLIGHTS {
        let f = ball.next_flight()?;
        let start = flights.first().map_or(f.takeoff_cycle, |g| g.takeoff_cycle);
        if f.landing_cycle > start + max_cycles {
            return Ok(None);
        }
        flights.push(f);
        if step_of(&f).rests {
            let (rest_cycle, rest_theta) = ball.time();
            let theta_a = ball.arcs().theta_a;
            let period_cycles =
                rest_cycle - flights[0].takeoff_cycle + u64::from(rest_theta > theta_a);
            let zero = Multiplier { re: 0.0, im: 0.0 };
            let orbit = Orbit {
                params,
                itinerary: flights.iter().map(step_of).collect(),
                flights,
                period_cycles,
                multiplier: None,
                floquet: Some([zero, zero]),
            };
            return Ok((period_cycles <= max_cycles).then_some(orbit));
        }
    }
    Ok(None)
}

/// The bouncing (`e > 0`, no rest) orbit of `p` flights and `period_cycles`
/// cycles refined by Newton's method from the guess `(θ, w)`.
pub fn bouncing(
    params: BallParams,
    tol: Tolerances,
    guess: (f64, f64),
    p: usize,
    period_cycles: u64,
) -> Option<Orbit> {
    let b = bouncing_orbit(params, tol, guess, p, period_cycles)?;
    // Near a period doubling the simulation settles so slowly that an orbit of
    // q flights can pass for one of p = kq: Newton then finds the shorter orbit
    // k times over, which is reported as itself.
    let repeats = |q: usize| {
        (0..p - q).all(|k| {
            circular_distance(b.flights[k].landing_theta, b.flights[k + q].landing_theta) < 1e-9
        })
    };
    if let Some(q) = (1..p).find(|&q| {
        p.is_multiple_of(q) && (period_cycles * q as u64).is_multiple_of(p as u64) && repeats(q)
    }) {
        return bouncing(params, tol, guess, q, period_cycles * q as u64 / p as u64);
    }
    Some(Orbit {
        params,
        itinerary: b.flights.iter().map(step_of).collect(),
        flights: b.flights,
        period_cycles,
        multiplier: None,
        floquet: Some(b.multipliers),
    })
}

/// Newton refinement of a relaunching (no-rest) orbit of the `e = 0` ball from a
/// guess of its first launch phase.
pub fn relaunch_orbit(
    params: BallParams,
    tol: Tolerances,
    guess: f64,
    itinerary: &[Step],
    period_cycles: u64,
) -> Option<Orbit> {
    let p = itinerary.len();
    let mut theta = guess;
    for _ in 0..60 {
        let flights = run_e0(params, tol, Some(theta), p).ok()?;
        if flights.iter().map(step_of).collect::<Vec<_>>() != itinerary {
            return None;
        }
        let lambda = multiplier(params.gamma, &flights)?;
        let last = flights[p - 1];
        let residual =
            (last.landing_cycle as f64 - period_cycles as f64) * TAU + last.landing_theta - theta;
        if residual.abs() < 1e-13 {
            return Some(Orbit {
                params,
                flights,
                period_cycles,
                itinerary: itinerary.to_vec(),
                multiplier: Some(lambda),
                floquet: None,
            });
        }
        if (lambda - 1.0).abs() < 1e-14 {
            return None;
        }
        let (_, th) = advance(0, theta, -residual / (lambda - 1.0));
        theta = th;
    }
    None
}

/// Product of `dθ(k+1)/dθk = τk (1/Γ − sin θk)/uk` over relaunching flights.
pub fn multiplier(gamma: f64, flights: &[Flight]) -> Option<f64> {
    let mut m = 1.0;
    for f in flights {
        if f.impact_speed <= 0.0 {
            return None;
        }
        m *= f.tau * (1.0 / gamma - f.takeoff_theta.sin()) / f.impact_speed;
    }
    m.is_finite().then_some(m)
}

/// A short description of an attractor, named by its period in drive cycles
/// with its flights counted apart: `P1 (1 flight)`, `P2 (2 flights)`,
/// `P2 rest (1 flight)` (`e = 0`: one flight, then a rest on the plate, every
/// two cycles), `P1 chatter (1 flight)` (`e > 0`: a flight, then a complete
/// chattering back to rest, every cycle; the bounces of the chattering are
/// not counted, [`chattering_bounces`]), `aperiodic`.
pub fn describe(a: &Attractor) -> String {
    match a {
        Attractor::Aperiodic(_) => "aperiodic".to_string(),
        Attractor::Periodic(o) => {
            let chatter = o.params.restitution > 0.0 && o.rests();
            let n = named_flights(o);
            format!(
                "P{}{} ({n} flight{})",
                o.period_cycles,
                match (chatter, o.rests()) {
                    (true, _) => " chatter",
                    (false, true) => " rest",
                    (false, false) => "",
                },
                if n == 1 { "" } else { "s" }
            )
        }
    }
}

/// The flights counted in an orbit's name ([`describe`]): all of them, less
/// the bounces of the complete chattering that ends an orbit through rest of
/// the bouncing ball ([`chattering_bounces`]). Along an orbit through rest
/// the count changes where a flight gains or loses a slow contact (a grazing
/// or a soft landing, [`super::transitions`]) and also where a landing slides
/// across the phase `θb` at which the concave arc holding the rest begins:
/// the bounce launched there then changes sides of the count, and nothing
/// else happens.
pub fn named_flights(o: &Orbit) -> usize {
    let chatter = o.params.restitution > 0.0 && o.rests();
    o.flights.len() - if chatter { chattering_bounces(o) } else { 0 }
}

/// The bounces of the complete chattering that ends an orbit through rest of
/// the bouncing ball: the last flights, those launched inside the concave arc
/// of the gap (`sin θ < 1/Γ`, the plate pressing the ball) in which the ball
/// comes to rest. The flight that lands there first is not one of them. How
/// many the simulation follows one by one before it sums the rest in closed
/// form depends on its tolerances, not on the orbit.
pub fn chattering_bounces(o: &Orbit) -> usize {
    let Some(last) = o.flights.last() else {
        return 0;
    };
    let (cycle, theta) = match last.outcome {
        Outcome::Chatter { cycle, theta } => (cycle, theta),
        _ => (last.landing_cycle, last.landing_theta),
    };
    let theta_b = super::flight::Arcs::new(o.params.gamma).theta_b;
    // Where the concave arc holding the rest begins, in radians from cycle 0.
    let arc_start = if theta >= theta_b {
        cycle as f64 * TAU + theta_b
    } else {
        (cycle as f64 - 1.0) * TAU + theta_b
    };
    o.flights
        .iter()
        .rev()
        .take_while(|f| f.takeoff_cycle as f64 * TAU + f.takeoff_theta >= arc_start)
        .count()
}
