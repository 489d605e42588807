//! Event-driven molecular dynamics (EDMD) of inelastic, optionally rough, hard
//! spheres on a vibrating plate — the project's ground truth.
//!
//! # Units
//! Lengths in the mean diameter σ, masses in the mass of a sphere of diameter σ,
//! times in `sqrt(σ/g)`: σ = m = g = 1. A sphere of diameter `d` has mass `d³`
//! (uniform density) and moment of inertia `I = K m d²/4`, `K = 2/5`. Gravity is
//! `-g ẑ` with `g = 1` or, for bulk gas tests, 0.
//!
//! # Dynamics
//! Between events a particle flies freely: `r(t) = r0 + v0 (t-t0) - ½ g (t-t0)² ẑ`.
//! Under uniform gravity the relative motion of two particles is uniform, so pair
//! contacts `|Δr + Δv s| = (R_a + R_b)` solve a quadratic in `s`; only cell
//! crossings in z and plate or lid contacts see the parabola.
//! The plate moves as `z_p = A sin(ωt)` with `Γ = Aω²/g`; its first contact with a
//! particle is found exactly and robustly (see [`plate`]). Collisions follow
//! [`rules`]: smooth inelastic spheres or Walton's rough rule with Coulomb friction,
//! restitution constant or Bizon's velocity-dependent law (Bizon et al., PRL 80,
//! 57, 1998; Walton, Mech. Mater. 16, 239, 1993); the same rule applies against the
//! plate, the side walls and the lid, which are infinitely massive.
//!
//! # Engine
//! [`engine::Engine`] keeps particles with their own clocks, one predicted event
//! per particle in a tournament-tree calendar ([`calendar`]), stale events caught by
//! collision counters, and a 3D cell list ([`cells`]). Rotation is a compile-time
//! choice: `Engine<()>` carries no angular state at all, `Engine<Omega>` does.
//!
//! # References
//! - C. Bizon, M. D. Shattuck, J. B. Swift, W. D. McCormick, H. L. Swinney,
//!   *Patterns in 3D vertically oscillated granular layers: simulation and
//!   experiment*, PRL 80, 57 (1998).
//! - O. R. Walton, *Numerical simulation of inclined chute flows of monodisperse,
//!   inelastic, frictional spheres*, Mech. Mater. 16, 239 (1993).
//! - F. Smallenburg, *Efficient event-driven simulations of hard spheres*,
//!   Eur. Phys. J. E 45, 22 (2022).
//! - A. Mehta, J. M. Luck, *Novel temporal behavior of a nonlinear dynamical
//!   system: the completely inelastic bouncing ball*, PRL 65, 393 (1990).

// Vector components are indexed by axis throughout; loops over axes read better
// with the index than with zipped iterators.
#![allow(clippy::needless_range_loop)]

pub mod bench;
pub mod bundle;
pub mod calendar;
pub mod cells;
pub mod checkpoint;
pub mod engine;
pub mod figures;
pub mod fluctuations;
pub mod fresh;
pub mod impacts;
pub mod init;
pub mod metrics;
pub mod observe;
pub mod params;
pub mod particle;
pub mod pattern;
pub mod peaks;
pub mod plate;
pub mod rules;
pub mod run;
pub mod run_dir;
mod scan;
pub mod scene;
pub mod state;

pub use engine::{Contact, Engine, Stats};
pub use params::{EdmdConfig, Sides, Vertical};
pub use particle::{Event, EventKind, ParticleInit};
pub use rules::{Friction, Omega, Restitution, Spin};

/// Errors of the EDMD engine.
#[derive(Debug, thiserror::Error)]
pub enum EdmdError {
    /// A parameter out of range.
    #[error("invalid value for `{key}`: {value} (allowed: {allowed})")]
    Param {
        /// Key of the parameter.
        key: String,
        /// The value given.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A particle that cannot be placed.
    #[error("particle {index}: {reason}")]
    Particle {
        /// Index of the particle.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// Two particles overlap initially.
    #[error("particles {i} and {j} overlap (centre distance {distance})")]
    Overlap {
        /// First particle.
        i: usize,
        /// Second particle.
        j: usize,
        /// Their centre distance.
        distance: f64,
    },
    /// A checkpoint that cannot be read.
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    /// An output directory that cannot take the run.
    #[error("{0}")]
    RunDir(String),
    /// Inconsistent use of the library.
    #[error("internal: {0}")]
    Internal(String),
}
