//! The completely inelastic ball on an oscillating plate, and its finite-restitution
//! relative: the centre-of-mass model of a vibrated granular layer.
//!
//! The plate moves as `z_p = A sin ωt`; gravity pulls the ball down. In units of
//! `A` and `1/ω` the plate is `sin θ` and gravity is `1/Γ`. A ball resting on the
//! plate leaves when the plate's acceleration falls to `−g`, i.e. at `sin θ = 1/Γ`
//! with the plate moving up (Mehta & Luck, PRL 65, 393, 1990). It then flies freely
//! until it meets the plate again ([`flight`]); with `e = 0` it takes the plate's
//! velocity and either leaves at once (when `sin θ > 1/Γ`) or rides the plate to the
//! next take-off. With `0 < e < 1` it bounces, and sequences of bounces can
//! accumulate in finite time — chattering — which [`sim`] sums in closed form
//! (Luck & Mehta, PRE 48, 3988, 1993).
//!
//! On top of the flights: periodic attractors and their stability ([`orbit`];
//! for `e > 0` Newton on the exact impact map, [`impact`]), bifurcation diagrams
//! over Γ ([`sweep`]), exact location of the transitions between attractors
//! ([`transitions`], and [`bouncing`] for `e > 0`), coexisting attractors and
//! their basins ([`basins`]), the continuation of orbits in e at fixed Γ
//! ([`continuation`]) and the map of orbit types over (Γ, e) ([`map`]).
//!
//! # Layout
//! - [`params`]: [`BallParams`] and its one validation, the checks of the
//!   jobs' other knobs (restitution, Γ range, root tolerance, cycles drawn)
//!   and the model's error, [`BallError`];
//! - [`flight`], [`sim`]: the stepper — exact flights and the ball that
//!   advances flight by flight ([`Ball`]);
//! - [`orbit`], [`impact`], [`sweep`], [`transitions`], [`bouncing`],
//!   [`continuation`], [`basins`], [`map`], [`locate`]: the analysis over the
//!   flights;
//! - [`run`]: the loop ([`run::drive`]) and the jobs, each validated by its
//!   `new`, for scenes and the command line alike;
//! - [`observe`]: the observers of a run on the crate's observer trait (the
//!   drawn trajectory);
//! - [`scene`]: the TOML schema, turned into a job;
//! - [`figures`]: the plots.
//!
//! In the granular layer (Melo, Umbanhowar & Swinney, PRL 75, 3838, 1995; Moon et
//! al., PRE 65, 011301, 2001) these transitions line up with the pattern
//! sequence: f/2 squares and stripes while the flight is shorter than a period,
//! hexagons near the period doubling, flat layers near the soft landing, and f/4
//! patterns when the flight passes two periods.
//!
//! # References
//! - A. Mehta and J. M. Luck, Phys. Rev. Lett. 65, 393 (1990).
//! - J. M. Luck and A. Mehta, Phys. Rev. E 48, 3988 (1993).
//! - S. J. Moon et al., Phys. Rev. E 65, 011301 (2001).

pub mod basins;
pub mod bouncing;
pub mod continuation;
pub mod figures;
pub mod flight;
pub mod impact;
pub mod locate;
pub mod map;
pub mod observe;
pub mod orbit;
pub mod params;
pub mod run;
pub mod scene;
pub mod sim;
pub mod sweep;
pub mod transitions;

pub use orbit::{Attractor, Orbit, find_attractor};
pub use params::{BallError, BallParams, MAX_GAMMA};
pub use sim::{Ball, ChatterMode, Flight, Outcome, Tolerances};
