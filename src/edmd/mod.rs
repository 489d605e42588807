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
pub mod init;
pub mod metrics;
pub mod observe;
pub mod particle;
pub mod pattern;
pub mod plate;
pub mod rules;
pub mod run;
pub mod run_dir;
mod scan;
pub mod scene;
pub mod state;

pub use engine::{Engine, Stats};
pub use particle::{Event, EventKind};
pub use rules::{Friction, Omega, Restitution, Spin};

use crate::error::short;

/// Horizontal side boundaries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sides {
    /// Periodic in x and y.
    Periodic,
    /// Stationary walls at `x = 0, Lx` and `y = 0, Ly`.
    Walls,
}

/// Vertical boundaries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Vertical {
    /// Periodic in z with the given period (no gravity; bulk tests).
    Periodic {
        /// Period along z.
        height: f64,
    },
    /// A plate `z_p = A sin(ωt)` below, open above or closed by a stationary lid.
    Plate {
        /// Amplitude `A` (0 for a still plate).
        amplitude: f64,
        /// Angular frequency `ω`.
        omega: f64,
        /// Height of a stationary lid, if any.
        lid: Option<f64>,
        /// Height up to which cells are stacked without a lid; particles above
        /// share the top layer of cells of their column.
        cell_top: f64,
    },
}

/// Everything the engine needs besides the particles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Horizontal box size `[Lx, Ly]`.
    pub size: [f64; 2],
    /// Horizontal boundaries.
    pub sides: Sides,
    /// Vertical boundaries.
    pub vertical: Vertical,
    /// Gravity `g` (0 or positive; 1 in engine units).
    pub gravity: f64,
    /// Restitution between particles.
    pub pair_restitution: Restitution,
    /// Restitution against plate, walls and lid.
    pub wall_restitution: Restitution,
    /// Coulomb friction (rough spheres) or `None` (smooth).
    pub friction: Option<Friction>,
    /// Relative time tolerance of the plate root finder.
    pub plate_tol: f64,
    /// Contact duration `t_c` of the TC model (Luding & McNamara 1998): a collision
    /// of a particle that already collided less than `t_c` ago is elastic and
    /// smooth. Without it a layer at rest collapses: any restitution law with
    /// `e < 1` at small speeds — Bizon's included, under which a bouncing grain
    /// slows as `dv/dt ∝ -v^{3/4}` — stops in finite time through infinitely many
    /// collisions. With it a particle's dissipative collisions are at least `t_c`
    /// apart. The elastic ones are not capped by the rule but by the weight: at
    /// rest the plate's impulse carries it and the pair virial `Σ J n_z² σ` its
    /// moment `N m g (z̄ - R)`, so the rates per particle are `g/⟨J/m⟩` (plate) and
    /// `g (z̄ - R)/(σ ⟨(J/m) n_z²⟩)` (pairs). Grains stop dissipating once their
    /// flights under gravity are shorter than `t_c`, so impact speeds settle near
    /// `g t_c/2` and a resting layer makes `≈ (2(z̄ - R)/(σ⟨n_z²⟩) + 1)/t_c`
    /// collisions per particle per unit time — with `⟨n_z²⟩ ≈ 1/3`, 12/t_c for a
    /// 5σ layer. Grains that idle for `t_c` still dissipate at their next impact,
    /// cooling the layer further, so the rate keeps creeping up, late on by about
    /// 3/t_c per e-fold of time: measured on a still plate 13/t_c after 300 time
    /// units and 18/t_c after 1500 (`t_c = 10⁻²`), 24/t_c after 300 at Γ = 0.8
    /// (`t_c = 10⁻³`, `⟨n_z²⟩ = 0.29`). With `t_c = 10⁻⁴` the layer was still
    /// compacting after 150 time units, 10–17% of its collisions dissipative and
    /// about 0.5/t_c of them per particle per unit time. 0 switches it off.
    pub contact_time: f64,
}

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

fn param(key: &str, value: impl std::fmt::Display, allowed: &str) -> EdmdError {
    EdmdError::Param {
        key: key.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

fn check_law(key: &str, law: &Restitution) -> Result<(), EdmdError> {
    match *law {
        Restitution::Constant(e) => {
            if !(0.0..=1.0).contains(&e) {
                return Err(param(key, e, "0 ≤ e ≤ 1"));
            }
        }
        Restitution::Bizon { e0, v0 } => {
            if !(0.0..=1.0).contains(&e0) {
                return Err(param(&format!("{key}.e0"), e0, "0 ≤ e0 ≤ 1"));
            }
            if !(v0 > 0.0 && v0.is_finite()) {
                return Err(param(&format!("{key}.v0"), v0, "v0 > 0, finite"));
            }
        }
    }
    Ok(())
}

impl Config {
    /// Check ranges and combinations; errors name the key, value and allowed range.
    pub fn validate(&self) -> Result<(), EdmdError> {
        for (k, &l) in self.size.iter().enumerate() {
            if !(l > 0.0 && l.is_finite()) {
                return Err(param(&format!("layer.box[{k}]"), l, "> 0, finite"));
            }
        }
        if !(self.gravity >= 0.0 && self.gravity.is_finite()) {
            return Err(param("gravity", self.gravity, "≥ 0, finite"));
        }
        check_law("restitution", &self.pair_restitution)?;
        check_law("wall_restitution", &self.wall_restitution)?;
        if let Some(f) = self.friction {
            if !(0.0..=10.0).contains(&f.mu) {
                return Err(param("effects.friction.mu", short(f.mu), "0 ≤ μ ≤ 10"));
            }
            if !(-1.0..=1.0).contains(&f.beta0) {
                return Err(param(
                    "effects.friction.beta0",
                    short(f.beta0),
                    "-1 ≤ β0 ≤ 1 (+1 perfectly rough)",
                ));
            }
        }
        if !(self.contact_time >= 0.0 && self.contact_time.is_finite()) {
            return Err(param("contact_time", self.contact_time, "t_c ≥ 0, finite"));
        }
        if !(self.plate_tol > 0.0 && self.plate_tol < 1e-3) {
            return Err(param("plate_tol", self.plate_tol, "0 < tol < 1e-3"));
        }
        match self.vertical {
            Vertical::Periodic { height } => {
                if !(height > 0.0 && height.is_finite()) {
                    return Err(param("layer.height", height, "> 0, finite"));
                }
                if self.gravity != 0.0 {
                    return Err(param(
                        "gravity",
                        self.gravity,
                        "0 with a periodic vertical axis",
                    ));
                }
            }
            Vertical::Plate {
                amplitude,
                omega,
                lid,
                cell_top,
            } => {
                if !(amplitude >= 0.0 && amplitude.is_finite()) {
                    return Err(param("drive.amplitude", amplitude, "A ≥ 0, finite"));
                }
                if !(omega >= 0.0 && omega.is_finite()) {
                    return Err(param("drive.omega", omega, "ω ≥ 0, finite"));
                }
                if self.gravity <= 0.0 {
                    return Err(param("gravity", self.gravity, "> 0 above a plate"));
                }
                if !(cell_top > 0.0 && cell_top.is_finite()) {
                    return Err(param("layer.cell_top", cell_top, "> 0, finite"));
                }
                if let Some(h) = lid {
                    if !(h > amplitude && h.is_finite()) {
                        return Err(param(
                            "layer.lid",
                            h,
                            "a finite height above the plate's highest point",
                        ));
                    }
                }
                if let Restitution::Constant(e) = self.wall_restitution {
                    if e > 0.0 && e < 1.0 {
                        return Err(param(
                            "wall_restitution",
                            e,
                            "1, 0 (completely inelastic, one particle), or the Bizon law: a \
                             constant 0 < e < 1 against a plate under gravity ends in \
                             inelastic collapse (infinitely many bounces in finite time)",
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

/// Initial state of one particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleInit {
    /// Position of the centre.
    pub r: [f64; 3],
    /// Velocity.
    pub v: [f64; 3],
    /// Angular velocity (ignored for smooth spheres).
    pub w: [f64; 3],
    /// Diameter (σ = 1 for the mean). The engine keeps radii in single
    /// precision: a diameter is rounded to the nearest such radius (relative
    /// change below 6e-8), and mass and cells follow the rounded value.
    pub diameter: f64,
}
