//! Impact-by-impact simulation of the ball, with restitution and chattering.
//!
//! Time is kept as a whole number of drive cycles plus a phase `θ ∈ [0, 2π)`, so
//! the phase never drifts however long the run.
//!
//! **Landing rules.** With `e = 0` the ball takes the plate's velocity. If the
//! plate's acceleration is then below `−g` (`sin θ > 1/Γ`, a convex point of the
//! gap) it leaves at once; otherwise it rides the plate to the next take-off
//! phase `θa`. With `0 < e < 1` the relative velocity is reversed and multiplied
//! by `e`.
//!
//! **Chattering.** A bounce with small relative launch speed `w` where the gap's
//! curvature is `a0 = sin θ − 1/Γ < 0` (and `a1 = cos θ`) starts a geometric
//! sequence of ever shorter bounces. Expanding each flight in the small parameter
//! `ε = a1 w / a0²` — flight `τ = (2w/|a0|)(1 + 2ε/3)`, next launch speed
//! `e w (1 − 2ε/3)`, curvature at the next bounce `a0 + a1 τ` — and summing the
//! series gives the time to the accumulation point
//!
//! ```text
//! T = 2w / (|a0| (1 − e)) · [1 + (2/3) ε / (1 − e)] + O(T ε²/(1 − e)²),
//! ```
//!
//! after which the ball rests on the plate until `θa`. The closed form is used as
//! soon as its error estimate `T (ε/(1 − e))²` is below the chatter tolerance and
//! the sequence ends well before the next take-off; until then bounces are
//! followed one by one.

use super::flight::{Arcs, Contact, Gap, first_contact};
use super::params::{BallError, BallParams};
use std::f64::consts::TAU;

/// Accuracy knobs of the ball simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Root-finding tolerance on landing angles, radians.
    pub root: f64,
    /// Largest accepted error estimate of the chattering closed form, radians.
    pub chatter: f64,
    /// How chattering sequences end.
    pub chatter_mode: ChatterMode,
}

impl Default for Tolerances {
    /// The default root tolerance sits at the knee of `shaken cost ball`.
    fn default() -> Self {
        Self {
            root: 1e-13,
            chatter: 1e-13,
            chatter_mode: ChatterMode::ClosedForm,
        }
    }
}

/// How a chattering sequence is ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChatterMode {
    /// Sum the remaining bounces in closed form (the default).
    ClosedForm,
    /// Follow every bounce until the next flight is too short to move the phase
    /// (for checking the closed form; slow).
    BounceByBounce,
}

/// What happened at a landing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// The ball left again at once (plate accelerating down faster than g, or a bounce).
    Relaunch,
    /// The ball stays on the plate until the next take-off phase.
    Stick,
    /// A chattering sequence, summed in closed form, ends on the plate at
    /// `cycle`, `theta`.
    Chatter {
        /// Cycle of the accumulation point.
        cycle: u64,
        /// Phase of the accumulation point, radians.
        theta: f64,
    },
}

/// One flight from launch to contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flight {
    /// Cycle of launch.
    pub takeoff_cycle: u64,
    /// Launch phase, radians in `[0, 2π)`.
    pub takeoff_theta: f64,
    /// Cycle of contact.
    pub landing_cycle: u64,
    /// Contact phase, radians in `[0, 2π)`.
    pub landing_theta: f64,
    /// Flight duration, radians.
    pub tau: f64,
    /// Impact speed relative to the plate, units of `Aω`.
    pub impact_speed: f64,
    /// Launch speed relative to the plate (0 for `e = 0`).
    pub launch_speed: f64,
    /// What followed.
    pub outcome: Outcome,
}

impl Flight {
    /// Flight duration in drive periods.
    pub fn periods(&self) -> f64 {
        self.tau / TAU
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    Resting,
    Flying { w: f64 },
}

/// Adds `tau` to a (cycle, phase) time, keeping the phase in `[0, 2π)`.
pub fn advance(cycle: u64, theta: f64, tau: f64) -> (u64, f64) {
    let total = theta + tau;
    let k = (total / TAU).floor();
    let mut th = total - k * TAU;
    let mut c = cycle as i64 + k as i64;
    if th >= TAU {
        th -= TAU;
        c += 1;
    }
    if th < 0.0 {
        th += TAU;
        c -= 1;
    }
    (c.max(0) as u64, th)
}

/// The ball on its plate, advanced one flight at a time.
#[derive(Debug, Clone)]
pub struct Ball {
    params: BallParams,
    arcs: Arcs,
    tol: Tolerances,
    state: State,
    cycle: u64,
    theta: f64,
}

impl Ball {
    /// A ball resting on the plate at phase 0 of cycle 0.
    pub fn new(params: BallParams, tol: Tolerances) -> Result<Self, BallError> {
        params.validate()?;
        Ok(Self {
            arcs: Arcs::new(params.gamma),
            params,
            tol,
            state: State::Resting,
            cycle: 0,
            theta: 0.0,
        })
    }

    /// A ball leaving the plate at phase `theta` (radians) with relative speed `w`.
    pub fn launched(
        params: BallParams,
        tol: Tolerances,
        theta: f64,
        w: f64,
    ) -> Result<Self, BallError> {
        let mut ball = Self::new(params, tol)?;
        ball.theta = theta.rem_euclid(TAU);
        ball.state = State::Flying { w: w.max(0.0) };
        Ok(ball)
    }

    /// The parameters.
    pub fn params(&self) -> BallParams {
        self.params
    }

    /// Take-off and curvature-change phases.
    pub fn arcs(&self) -> Arcs {
        self.arcs
    }

    /// True while the ball rides the plate.
    pub fn is_resting(&self) -> bool {
        self.state == State::Resting
    }

    /// Current (cycle, phase).
    pub fn time(&self) -> (u64, f64) {
        (self.cycle, self.theta)
    }

    /// Flies to the next contact and applies the landing rule.
    pub fn next_flight(&mut self) -> Result<Flight, BallError> {
        if self.state == State::Resting {
            // Take off exactly at θa: the cycle advances if θa has passed this cycle.
            if self.theta > self.arcs.theta_a {
                self.cycle += 1;
            }
            self.theta = self.arcs.theta_a;
            self.state = State::Flying { w: 0.0 };
        }
        let State::Flying { w } = self.state else {
            unreachable!("resting handled above")
        };
        let gap = Gap::new(self.theta, w, self.params.gamma);
        let Contact { tau, speed, .. } =
            first_contact(&gap, &self.arcs, self.tol.root).map_err(|_| BallError::Flight {
                gamma: self.params.gamma,
                theta: self.theta,
            })?;
        let (lc, lth) = advance(self.cycle, self.theta, tau);
        let mut flight = Flight {
            takeoff_cycle: self.cycle,
            takeoff_theta: self.theta,
            landing_cycle: lc,
            landing_theta: lth,
            tau,
            impact_speed: speed,
            launch_speed: w,
            outcome: Outcome::Relaunch,
        };
        self.cycle = lc;
        self.theta = lth;
        let e = self.params.restitution;
        let convex = self.arcs.convex_at(lth);
        if e == 0.0 {
            if convex {
                self.state = State::Flying { w: 0.0 };
            } else {
                self.state = State::Resting;
                flight.outcome = Outcome::Stick;
            }
            return Ok(flight);
        }
        let w_next = e * speed;
        if convex {
            self.state = State::Flying { w: w_next };
            return Ok(flight);
        }
        let a0 = lth.sin() - 1.0 / self.params.gamma;
        if w_next <= 0.0 {
            self.state = State::Resting;
            flight.outcome = Outcome::Stick;
            return Ok(flight);
        }
        match self.tol.chatter_mode {
            ChatterMode::ClosedForm => {
                if let Some(t) = self.closed_form_chatter(lth, w_next) {
                    let (cc, cth) = advance(lc, lth, t);
                    self.cycle = cc;
                    self.theta = cth;
                    self.state = State::Resting;
                    flight.outcome = Outcome::Chatter {
                        cycle: cc,
                        theta: cth,
                    };
                    return Ok(flight);
                }
            }
            ChatterMode::BounceByBounce => {
                // The next flight lasts about 2w/|a0|; once that cannot move the
                // phase the sequence has converged.
                if a0 < 0.0 && 2.0 * w_next / -a0 < f64::EPSILON * TAU {
                    self.state = State::Resting;
                    flight.outcome = Outcome::Stick;
                    return Ok(flight);
                }
            }
        }
        self.state = State::Flying { w: w_next };
        Ok(flight)
    }

    /// Closed-form time to the end of a chattering sequence starting with a bounce
    /// of launch speed `w` at phase `theta`, if the series is accurate enough there
    /// (the solver's own decision).
    pub fn closed_form_chatter(&self, theta: f64, w: f64) -> Option<f64> {
        let a0 = theta.sin() - 1.0 / self.params.gamma;
        if a0 >= 0.0 {
            return None;
        }
        let e = self.params.restitution;
        let a1 = theta.cos();
        let abs_a0 = -a0;
        let eps = a1 * w / (a0 * a0) / (1.0 - e);
        let t = 2.0 * w / (abs_a0 * (1.0 - e)) * (1.0 + 2.0 / 3.0 * eps);
        let error = t * eps * eps;
        let fits = t > 0.0 && (a1 * t).abs() < 0.05 * abs_a0 && t < self.arcs.to_takeoff(theta);
        (error < self.tol.chatter && fits).then_some(t)
    }
}
