//! The event loop: particles with own clocks, one predicted event per particle,
//! a tournament-tree calendar, a cell grid, plate, walls and lid.
//!
//! Invariant (Smallenburg 2022): every particle's slot holds the earliest of its
//! events as predicted the last time its trajectory changed or its slot fell due.
//! Whenever a trajectory changes the particle rescans its whole neighbourhood, so
//! any collision between `i` and `j` is held by whichever of them predicted last.
//! A pair event names its partner's collision counter; when the slot falls due
//! and the partner has collided since, the event is stale and the particle is
//! simply re-predicted. No event costs O(N) work.
//!
//! Each particle also keeps its earliest pair collision apart (`Held`), found
//! with pruning against earlier pairs only, so it bounds the collisions with
//! every particle scanned. A cell crossing leaves the trajectory unchanged: the
//! particle scans only the 9 cells newly in reach and keeps the held pair for
//! the 18 it kept (a third of a full scan; crossings are about 0.5 events per
//! collision in a gas).
//!
//! The engine's methods are split by role: `build` (from particles, checked),
//! `predict` (the neighbourhood scan and the plate, wall and face searches),
//! `events` (the calendar loop, [`Engine::step`]), `collide` (the collision
//! rules applied), `boundary` (plate landings and take-offs, cell crossings,
//! re-sorting) and `measure` (read-only views of the state). The records
//! they work on are in [`super::particle`].
//!
//! What makes it fast, each measured on the 60,000-grain Bizon layer and a
//! gas: the scan evaluates its candidates' contact times in one branch-free
//! batch (`scan`, compiled for AVX2 where the CPU has it, with the
//! same bits), the cells keep their first three members in place, each event
//! fetches the records of the calendar's runner-up (the next event for 98% of
//! the layer's events) while it is processed, and storage is re-sorted by
//! cell every `20 N` events. Each of these, how it was measured and the ideas
//! that did not pay are in `docs/edmd-performance.md`.

use super::EdmdConfig;
use super::calendar::Tournament;
use super::cells::Grid;
use super::particle::{Cold, Held, Particle, Slot};
use super::plate::Plate;
use super::rules::Spin;
use super::scan::Batch;

mod boundary;
mod build;
mod collide;
mod events;
mod measure;
mod predict;

/// Storage is re-sorted by cell every `SORT_EVERY · N` events.
const SORT_EVERY: u64 = 20;

/// Counts of processed events and accumulated sums.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Pair collisions.
    pub pair: u64,
    /// Plate collisions.
    pub plate: u64,
    /// Side-wall collisions.
    pub wall: u64,
    /// Lid collisions.
    pub lid: u64,
    /// Cell crossings.
    pub cell: u64,
    /// Stale events discarded.
    pub stale: u64,
    /// Take-offs of riding particles.
    pub takeoff: u64,
    /// `Σ |r_ab| J_n` over pair collisions (collision virial).
    pub virial: f64,
}

impl Stats {
    /// All collisions (pair, plate, wall, lid).
    pub fn collisions(&self) -> u64 {
        self.pair + self.plate + self.wall + self.lid
    }
}

/// What a particle touches: another particle, the plate, a side wall or the lid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contact {
    /// Another particle.
    Pair,
    /// The vibrating plate.
    Plate,
    /// A side wall.
    Wall,
    /// The lid.
    Lid,
}

impl Contact {
    /// Lower-case name, for tables.
    pub fn name(self) -> &'static str {
        match self {
            Contact::Pair => "pair",
            Contact::Plate => "plate",
            Contact::Wall => "wall",
            Contact::Lid => "lid",
        }
    }
}

/// The event-driven engine, generic over the rotational state `S`
/// (`()` for smooth spheres, [`super::rules::Omega`] for rough ones).
#[derive(Clone, Debug)]
pub struct Engine<S: Spin> {
    pub(crate) cfg: EdmdConfig,
    pub(crate) p: Vec<Particle>,
    pub(crate) q: Vec<Cold<S>>,
    pub(crate) slot: Vec<Slot>,
    pub(crate) held: Vec<Held>,
    pub(crate) cal: Tournament,
    pub(crate) grid: Grid,
    pub(crate) now: f64,
    pub(crate) stats: Stats,
    pub(crate) riding: Vec<bool>,
    /// Original index (as given to [`Engine::new`]) of the particle in each slot.
    pub(crate) id: Vec<u32>,
    /// Events processed since the storage was last sorted by cell.
    pub(crate) since_sort: u64,
    plate: Option<Plate>,
    lid: Option<f64>,
    /// Layers `k < plate_layers` can touch the plate.
    plate_layers: u32,
    /// Layers `k ≥ lid_layer` can touch the lid.
    lid_layer: u32,
    walls: bool,
    rmax: f64,
    /// The present time and the plate's height and velocity then (a cache,
    /// not state).
    plate_now: (f64, f64, f64),
    /// Scratch columns for neighbour scans (not state).
    batch: Box<Batch>,
    /// The calendar's runner-up at this event's start, the likely next event
    /// (a hint for fetching ahead, not state). If it is next, `warm_next`
    /// fetched its candidates.
    guess: usize,
}

/// Ask the cache for the lines holding `x` (a record of at most 64 bytes): the
/// line of its first byte and, for a record larger than its alignment (the
/// 48-byte cold record lies across two lines for one index in two), that of
/// its last. A hint only: results do not change.
#[inline(always)]
fn prefetch<T>(x: &T) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let first = (x as *const T).cast::<i8>();
        // SAFETY: a prefetch reads nothing into the program and never faults;
        // both addresses lie inside the referenced record.
        unsafe {
            _mm_prefetch::<_MM_HINT_T0>(first);
            if size_of::<T>() > align_of::<T>() {
                _mm_prefetch::<_MM_HINT_T0>(first.add(size_of::<T>() - 1));
            }
        }
    }
}

#[inline(always)]
fn advance(r: &mut [f64; 3], v: &mut [f64; 3], dt: f64, g: f64) {
    r[0] += v[0] * dt;
    r[1] += v[1] * dt;
    r[2] += dt * (v[2] - 0.5 * g * dt);
    v[2] -= g * dt;
}

/// The next representable number above `x` (finite `x`).
fn next_up(x: f64) -> f64 {
    if x == 0.0 {
        f64::from_bits(1)
    } else if x > 0.0 {
        f64::from_bits(x.to_bits() + 1)
    } else {
        f64::from_bits(x.to_bits() - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::edmd::ParticleInit;
    use crate::edmd::bench::elastic_gas_engine;

    #[test]
    fn diameters_are_rounded_to_single_precision_radii_and_cells_fit_them() {
        let cfg = *elastic_gas_engine(64, 0.3, 1).unwrap().config();
        // None of these is twice a single-precision number; the last rounds
        // up, to 1 + 1.19e-7.
        let d = [1.0 + 1e-9, 1.0 - 3e-8, 1.0 + 7e-8];
        let init: Vec<ParticleInit> = d
            .iter()
            .enumerate()
            .map(|(k, &diameter)| ParticleInit {
                r: [1.0 + 1.5 * k as f64, 1.0, 1.0],
                v: [0.3, -0.2, 0.1],
                w: [0.0; 3],
                diameter,
            })
            .collect();
        let e = Engine::<()>::new(cfg, &init, 0.0).unwrap();
        for (i, &di) in d.iter().enumerate() {
            let want = 2.0 * (0.5 * di) as f32 as f64;
            assert_eq!(e.diameter(i), want);
            assert!((want / di - 1.0).abs() < 6e-8);
            assert_eq!(e.mass(i), want * want * want);
        }
        // Cells and plate layers are sized from the largest rounded radius.
        assert_eq!(e.max_radius(), 0.5 * e.diameter(2));
    }

    #[test]
    fn deepest_overlap_measures_pairs_and_the_plate() {
        use crate::edmd::{Restitution, Sides, Vertical};
        let cfg = EdmdConfig {
            size: [6.0, 6.0],
            sides: Sides::Periodic,
            vertical: Vertical::Plate {
                amplitude: 0.1,
                omega: 1.0,
                lid: None,
                cell_top: 10.0,
            },
            gravity: 1.0,
            pair_restitution: Restitution::Constant(1.0),
            wall_restitution: Restitution::Constant(1.0),
            friction: None,
            plate_tol: 1e-12,
            contact_time: 0.0,
            elastic_below: 0.0,
        };
        let at = |x: f64| ParticleInit {
            r: [x, 3.0, 3.0],
            v: [0.0; 3],
            w: [0.0; 3],
            diameter: 1.0,
        };
        let mut e = Engine::<()>::new(cfg, &[at(2.0), at(3.25)], 0.0).unwrap();
        // Apart by 1.25: a clearance of 0.25 to the other, 2.5 above the plate.
        let (d, what) = e.deepest_overlap(0);
        assert!(
            (d + 0.25).abs() < 1e-12 && what == Contact::Pair,
            "{d} {what:?}"
        );
        // Moved (within its cell) to overlap the other by 0.01.
        let slot = e.slot_of(0).unwrap();
        e.p[slot].r[0] += 0.26;
        let (d, what) = e.deepest_overlap(slot);
        assert!(
            (d - 0.01).abs() < 1e-12 && what == Contact::Pair,
            "{d} {what:?}"
        );
        // Sunk 0.02 into the plate (at z = 0 at t = 0).
        let other = e.slot_of(1).unwrap();
        e.p[other].r[2] = 0.48;
        let (d, what) = e.deepest_overlap(other);
        assert!(
            (d - 0.02).abs() < 1e-12 && what == Contact::Plate,
            "{d} {what:?}"
        );
    }
}
