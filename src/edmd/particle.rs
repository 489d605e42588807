//! The per-particle records the engine keeps, and the events it reports.
//!
//! A particle's flight (`Particle`) is exactly one cache line, the data a
//! neighbour scan reads; the rest of its state (`Cold`) is read only when it
//! collides; its slot in the calendar (`Slot`) and its earliest pair
//! collision as last predicted (`Held`) sit in their own columns.

use super::rules::{Outcome, Spin};

/// What an event was.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EventKind {
    /// Nothing predicted (e.g. a particle at rest in a box without gravity).
    None,
    /// Collision with another particle.
    Pair,
    /// Collision with the plate.
    Plate,
    /// Collision with the lid.
    Lid,
    /// Collision with a side wall: `axis` (0 = x, 1 = y), `side` (0 = low, 1 = high).
    Wall {
        /// Axis of the wall normal.
        axis: u8,
        /// Low (0) or high (1) wall.
        side: u8,
    },
    /// Crossing into the neighbouring cell along `axis`, `dir` 0 = down, 1 = up.
    Cell {
        /// Axis crossed.
        axis: u8,
        /// Direction: 0 towards lower coordinates, 1 towards higher.
        dir: u8,
    },
    /// A completely inelastic particle riding the plate leaves it.
    TakeOff,
}

/// One processed event, reported to the caller of
/// [`Engine::step`](super::Engine::step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Event {
    /// Time of the event.
    pub t: f64,
    /// Kind (stale events are not reported).
    pub kind: EventKind,
    /// Particle.
    pub i: usize,
    /// Partner for pair collisions.
    pub j: usize,
    /// Collision outcome (pair, plate, wall, lid).
    pub outcome: Option<Outcome>,
}

/// A particle's earliest pair collision as last predicted: a lower bound on
/// its collisions with every particle in its 27 cells (the partner may have
/// collided since, which makes the event stale but keeps the bound).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Held {
    pub(crate) t: f64,
    pub(crate) partner: u32,
    pub(crate) pcount: u32,
}

impl Held {
    pub(crate) const NONE: Held = Held {
        t: f64::INFINITY,
        partner: 0,
        pcount: 0,
    };
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct Slot {
    pub(crate) kind: EventKind,
    pub(crate) partner: u32,
    /// The partner's [`Particle::tag`] when predicted.
    pub(crate) pcount: u32,
}

/// A particle's flight: state at its own clock `t`. Exactly one cache line, the
/// data a neighbour scan reads, so the radius is kept in single precision
/// (diameters are rounded to it when the engine is built).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Particle {
    pub(crate) r: [f64; 3],
    pub(crate) v: [f64; 3],
    pub(crate) t: f64,
    pub(crate) rad: f32,
    /// The low 32 bits of the collision count ([`Cold::count`]): a pair
    /// event is stale when its partner's tag has moved on. Kept here so that
    /// a scan that finds a partner reads no other record.
    pub(crate) tag: u32,
}

impl Particle {
    #[inline(always)]
    pub(crate) fn rad(&self) -> f64 {
        self.rad as f64
    }
}

/// The rest of a particle's state, read only when it collides.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cold<S: Spin> {
    pub(crate) m: f64,
    pub(crate) count: u64,
    /// Time of the last collision (for the TC model).
    pub(crate) last: f64,
    pub(crate) s: S,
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
