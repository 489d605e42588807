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
//! collision in a gas). Away from the seams the 9 cells come from a table
//! (`Grid::face_cells`): by cachegrind's count, the gas of 4,000 (2.4e5
//! collisions) ran 1.94e9 instructions with the cells listed one by one and
//! 1.88e9 with the table, and 10.5e6 and 10.0e6 mispredicted branches.
//!
//! Speed. Counted by `valgrind --tool=cachegrind shaken edmd bench --quick
//! --case gas|bizon` (deterministic, unlike the wall clock of a shared VM), the
//! 27-offset table for interior cells, the held pair, the early-stopping
//! tournament and the plate changes (clearance test, cached plate height, search
//! cut at the bound) took the gas (4,000 spheres, 2.0e6 collisions) from 15.35e9
//! to 13.62e9 instructions and the quick Bizon layer (5,403 grains, about 1.0e6
//! collisions) from 43.7e9 to 35.5e9. What did not pay, by the same count:
//! cell members stored as contiguous index ranges with overflow lists (more
//! instructions and misses, whatever the re-sort interval), scanning the
//! nearest cells first (pruning gained nothing), tournament nodes that carry
//! their winner's time, fat LTO, and re-sorting storage more often than every
//! 20 N events. There are 16 (gas) to 25 (dense layer) candidates per scan.
//! Neighbour lists with a thin shell would not cut that for the vibrated
//! layer, because the whole layer flies every cycle. In settled Bizon b,
//! sampled 400 times over the cycle after 8 of settling, a particle leaves a
//! box of half-width 0.15σ around its last centre 0.89 times per collision
//! (1.30 at 0.1σ, 0.44 at 0.3σ). Each exit would need a rebuild scan of wider
//! cells, which costs more than the shorter lists save (8.4 neighbours within
//! 1.3σ).
//!
//! Scans. Tested one at a time along the cell lists, a candidate cost about 45
//! instructions and two branches no predictor can learn (approaching or not;
//! earlier than the best or not), and a mispredicted branch also throws away
//! the loads of the candidates after it. The scan now copies the candidates'
//! flights into columns and evaluates every contact time in a branch-free
//! loop (`scan::Batch`), with the same arithmetic, so trajectories are the
//! same to the bit. It runs more instructions (gas of 4,000, 4.0e5 collisions:
//! 3.13e9 before, 3.64e9 after) in less time. The partner's collision count,
//! which the held pair records, was a read of a second record for every scan;
//! it now shares the particle's cache line (`Particle::tag`), which costs the
//! radius its double precision. Both changes together, in collisions per CPU
//! second with the two builds side by side on the two cores (swapped every
//! round; median of four rounds): the gas of 32,000 ran 1.17 times as fast
//! (rounds from 1.02 to 1.34), the Bizon layer of 60,000, 0.3 cycles after 8
//! of settling, 1.39 times (1.00 to 1.68). What did not pay, side by side or
//! interleaved: the kernel built for AVX2 at run time (7% fewer instructions, but
//! 0.99 of the time per collision on the gas and 1.02 on the layer, side by
//! side; with the cells it pays, see AVX2 below) or for AVX-512 (0.94 and 1.01, interleaved), the whole record copied
//! instead of columns (the loop no longer vectorises; slower), tournament
//! nodes that carry their winner's time (0.92 on the gas, interleaved), the
//! winner's path replayed with the siblings read ahead (0.82 and, without a
//! branch, 0.89, side by side), and a cold record without mass and 64-bit
//! count (0.97 on the layer, interleaved). The small cases, whose state fits
//! in the cache, now reach 9.3e5 (gas) and 8.7e5 (layer): at full size the
//! loads of the candidates' records are what the scan waits on, and a smaller
//! record for the scan to read (a single-precision copy that only filters,
//! with exact times for the few it keeps) is the lever left.
//!
//! Cells. With the kernel branch-free, the walk along a linked list per cell
//! was what mispredicted: a branch at every member and at every cell's end
//! (cells hold 0 to 4 particles, no pattern a predictor learns), and each
//! member's link was a load that waited for the one before. Cells now keep
//! their first three members in place, with the count, in one 16-byte record
//! (`cells::Cell`); the scan copies each record whole and advances by the
//! count, and the rare further members sit on an overflow list that is
//! walked only when a flag says so. (Members as contiguous index ranges,
//! tried under the branching scan, did not pay.) The minimum over the
//! contact times is taken with selects, earliest time then lowest index,
//! where a branch per new best mispredicted. Ties go to the lower index, so
//! that no result depends on the order a cell holds its members in, and
//! checkpoints no longer store it. The trajectories of the benches are
//! unchanged (the same 11,299,951 collisions in `shaken edmd bench`'s layer).
//! By cachegrind's count (its branch model, not this CPU's): the gas of
//! 4,000, 2.4e5 collisions, ran 1.83e9 instructions before and 1.97e9 after,
//! with 18.7e6 mispredicted branches before and 10.0e6 after; 60,000 grains
//! of Bizon b, 0.02 cycles (8.7e5 collisions) from a settled state, 7.36e9
//! and 7.41e9 instructions, 43.3e6 and 23.1e6 mispredictions. One build after
//! the other on one core (see Measuring below; five pairs): the gas of 32,000
//! ran 1.20 times as fast (pairs from 0.91 to 1.24), the Bizon layer 1.09
//! times (1.04 to 1.32). In a `perf` profile of
//! the layer, half of the scan's samples now fall on the first use of a
//! candidate's record or of a cell's: the layer waits on memory. So each
//! event, once done, starts fetching the cell records of the next event's
//! particle (`warm_next`), and that event first lists its candidates from
//! them and fetches their records while it computes the collision; a cell
//! crossing scans other cells, so neither is done for one. One after the
//! other: the layer ran 1.056 times as fast (six pairs, 1.02 to 1.08), the
//! gas 1.016 (eight pairs, 0.99 to 1.04). On the layer, these gained
//! nothing: fetching the next event's partner's records at the same point
//! (1.004); fetching the runner-up's cell records in the middle of a pair
//! event, between the two scans, for more lead (1.005); and re-sorting the
//! storage every 5 N or 80 N events instead of 20 N (1.016 and 1.006, four
//! pairs each).
//!
//! AVX2. The gather, the kernel and the minimum are compiled a second time
//! for AVX2 and chosen at run time (`scan::Batch::evaluate`), four candidates
//! per vector instruction. The operations and their order are the same and
//! there is no fused multiply-add, so the bits do not depend on the CPU (the
//! layer makes the same collisions). One after the other, five pairs: the
//! layer ran 1.056 times as fast (1.04 to 1.13), the gas 1.021 (0.98 to
//! 1.02). Built for AVX-512 instead: 0.95 (layer) and 0.90 (gas) of the AVX2
//! build. Before the cells, an AVX2 build of the kernel alone had measured
//! 0.99 and 1.02, side by side (below).
//!
//! Session 7, one after the other on one core, the Bizon layer of 60,000
//! (eight pairs each). Large blocks on 2 MiB pages (`crate::memory`, which
//! the binary installs): 1.038 (0.99 to 1.06); with blocks from 1 MiB up
//! only, which leaves the slots, held pairs, coordinates and calendar on 4 KiB
//! pages, no gain (1.000). The partner's candidates fetched before the
//! particle's own scan (`fetch_candidates`), so that they arrive while it
//! runs: 1.037 (1.00 to 1.36). The likely next event (the runner-up, whose
//! cell is asked for at the event's start) has its cell records fetched in
//! the middle of the event, before the scans, and at the event's end, if it
//! is indeed next, its candidates (`fetch_guess_midway`, `warm_next`): the
//! stale and plate events, which scan at once, then find their candidates
//! on the way. Layer 1.030 and 1.016 (two rounds of eight pairs), gas 1.068
//! (six pairs, 1.01 to 1.40). In a profile after that, a fifth of the
//! event's own samples waited on the two cold records (spins) the pair
//! collision reads first, the partner's asked for only at the event's start:
//! fetched at the end of the event before (`warm_next`), the layer ran 1.081
//! times as fast (eight pairs, all above 1.01), the gas 1.005 (six pairs,
//! 0.95 to 1.08). No gain, eight pairs each, from also fetching there the
//! particle's own cold record (0.997), the partner's cell coordinate (1.001)
//! or the partner's path in the calendar (0.975), nor from fetching the
//! guessed event's partner's records midway (1.010).
//! (Session 6 had measured the partner's records fetched at that point at
//! 1.004, before the huge pages and the candidate fetches.) What did not pay: the candidates fetched into
//! L2 only (`_MM_HINT_T1`), to spare the L1 fill buffers on which the
//! fetching loop waits: 0.965; the tournament with each winner's time in a
//! column beside it, so that an update's loads no longer wait level after
//! level on a winner's index: 0.906 (all eight pairs below 0.93); and the
//! 3/4 power of Bizon's law as two square roots (1.04), which changes the
//! trajectories at the last bit, and with them, chaotically, the settling
//! test's residual energy (2.2e-3 of the initial, over its bound of 1e-3).
//!
//! Session 8, the same way (eight pairs each unless stated). The scan on AVX2
//! in one pass in registers (`scan::Batch::fused_avx2`): layer 1.054 (0.95 to
//! 1.28), gas 1.026. A prefetch of a record larger than its alignment also
//! asks for the line of its last byte (`prefetch`): the 48-byte cold record
//! lies across two lines for half the indices, and the spin, read first by
//! the collision, was often on the line not fetched: layer 1.046 (all pairs
//! above 1.01), gas 1.035. The times the likely next event's calendar update
//! will compare with, fetched midway (`Tournament::rivals`): layer 1.017 and
//! 1.050, two rounds. A plate search skipped when the gap stays above a
//! parabola from the plate's tangent at the present (see `schedule`): 1%
//! fewer instructions, layer 0.966 and 1.015, two rounds. The runner-up taken
//! over the seven subtrees nearest the root instead of four
//! (`calendar::RIVAL_SUBTREES`): layer 1.021 and 1.057, gas 1.005. None
//! changes the trajectories. What did not pay: the partner's cell records
//! fetched at the start of a pair event (1.010); the guessed event's
//! partner's records midway, now that both lines of the cold record are
//! fetched (1.009); a calendar update that carries the subtree winner's time
//! up instead of reading both sides (0.896, six pairs); the partner's
//! candidates fetched only where its block differs from the particle's (none
//! when they share a cell, one face when side by side): 2% fewer
//! instructions, layer 1.024, but gas 0.925, 0.933 and 0.972 in three rounds;
//! the scans across a seam taken into the same AVX2 pass, their image shifts
//! put together in registers: 2.5% fewer instructions on the gas, but layer
//! 0.990, gas 0.970 and 0.972, and going back gained 1.13 on the gas (twelve
//! pairs); and only the candidates that meet (18.5% of the kernel's lanes in
//! the layer; 47% of groups of four have none) packed to the front before the
//! square root and the division, which the profile shows the kernel waiting
//! on (0.967: the second pass's loads wait on the first's packed stores). The
//! 3/4 power as two square roots, tried again, changes the realisation of the
//! settling test so that a grain left bouncing on the still plate runs its
//! event budget out by t = 90 (see the notes on that test). The runner-up
//! sought over the whole path instead of seven subtrees: 0.996.
//!
//! Session 9. Every full scan of a pair, stale or plate event had listed its
//! 27 cells twice: once to fetch the candidates' records ahead, once in the
//! scan. The first list is now kept for the scan (`scan::Batch::keep`,
//! `scan::Batch::scan_kept`), valid while the grid's membership is
//! unchanged. By callgrind's count, 0.03 cycles of settled Bizon b (1.23e6
//! collisions, with the restore) ran 9.27e9 instructions before and 8.41e9
//! after; one after the other on one core, the layer ran 1.074 times as fast
//! (eight pairs, 1.05 to 1.15), the gas 1.052 (six pairs, 0.92 to 1.15). The
//! trajectories are unchanged. What did not pay: the square root and the
//! division of the contact times in single precision, as a probe of what a
//! single-precision filter could gain (0.98 on both, with its trajectories
//! no longer exact): the kernel does not wait on them.
//!
//! The guess of the next event (the calendar's runner-up at an event's
//! start) was right for 93.2% of the layer's events (0.1 cycles, 3.27e6
//! events), and for 6.0% of the pair events the guess was the partner, which
//! often holds the same collision and is re-predicted by it. Passed over
//! (`Tournament::runner_up`'s `skip`), the guess is right for 98.2%; the
//! layer ran 1.020 and 1.013 times as fast (two rounds of eight pairs), the
//! gas 0.994 (six pairs, 0.93 to 1.06). Of the misses left, two thirds have
//! the next event within 512 leaves of the winner, in subtrees the search
//! leaves out; searching ten subtrees instead of seven gained nothing
//! (0.990).
//!
//! With the guess that good, the partner's cell records of a guessed pair
//! event are fetched at the end of the event before (its cell coordinate
//! midway), for the partner's candidate list: layer 1.015 and 1.028 (two
//! rounds of eight pairs), gas 1.038 (six pairs). Fetching the partner's
//! flight, cold record and held pair midway as well gained nothing (1.003).
//! Nor did, on the layer: the cold record aligned to a whole line (1.006);
//! the calendar update without bounds checks, 1.9% fewer instructions but
//! 0.928 of the speed (eight pairs, all below 1); and the two updates of a
//! pair event in one walk, which share the path above the node where the
//! two leaves' paths meet (0.904, six pairs, with 2% more instructions: the
//! first update had run while the partner's scan did); the guessed pair
//! event's partner's calendar path fetched midway (0.995); and re-sorting
//! the storage every 10 N or 40 N events instead of 20 N (0.959 and 0.980).
//!
//! Measuring. This VM's wall clock drifts by up to ±20% within minutes. Two
//! builds run side by side on the two cores share the last-level cache and
//! the memory, and the ratio is biased: two copies of one binary gave 1.10
//! on the layer (six rounds, 0.91 to 1.17). Run one after the other on one
//! core, in the order ABBA, two copies gave 1.004 (0.96 to 1.03): the figures
//! from the cells on are measured so. The side-by-side ratios above are kept
//! as they were measured.
//!
//! Memory. At the same instructions per collision the rate falls with size:
//! before the prefetch below, 7.3e5 collisions per CPU second for a gas of
//! 4,000 spheres against 5.3e5–5.9e5 at 32,000, and 7.4e5 for the 5,403-grain
//! Bizon layer against 4.0e5–4.6e5 at 60,000. Each event is at a random place,
//! so its particle's own records (position, cold state, slot, held pair, cell,
//! tree path) are cold. Each event therefore starts fetching those of
//! the calendar's runner-up, which is most often the next event
//! (`prefetch_next`). Interleaved runs of the same trajectories: the gas of
//! 32,000 went from 5.7e5 to 6.2e5–6.4e5 collisions per CPU second, the Bizon
//! layer of 60,000 from 4.4e5–4.5e5 to 5.1e5–5.5e5. A walk over the whole
//! path to find the runner-up cost 8% more instructions; over the four
//! subtrees nearest the root only (right 15 times in 16) and with interior
//! cells scanned straight from the offset table, the count is below where it
//! was (gas of 4,000, 4.0e5 collisions: 3.29e9 instructions before, 3.27e9
//! after). What did not pay in wall time: prefetching the candidates' records
//! before a scan or at the event's start (with a linked list per cell, whose
//! walk was the cost; see Cells above for what pays now), prefetching the runner-up's partner
//! (a load that waits; the third earliest event's slot fetched one event
//! ahead; or the partner carried with each time in the calendar, which
//! doubles its leaves), cells numbered height first for the thin layer, slot
//! and held pair merged into one 64-byte record (fewer misses in cachegrind's
//! cache model, 8% slower here), and keeping the two earliest pairs so that a
//! stale event can fall back on the second without a scan (30% of stale
//! events in the gas and 49% in the layer did, but pruning against the second
//! costs 5% more instructions overall).

use super::calendar::{Calendar, Tournament};
use super::cells::{Grid, NONE};
use super::plate::{Flight, Plate, ascending_root, descending_root, next_contact};
use super::rules::{Body, Friction, K_SPHERE, Outcome, Restitution, Spin, collide, dot};
use super::scan::{Batch, Probe};
use super::{Config, EdmdError, ParticleInit, Sides, Vertical};

/// Storage is re-sorted by cell every `SORT_EVERY · N` events.
const SORT_EVERY: u64 = 20;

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

/// One processed event, reported to the caller of [`Engine::step`].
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

/// The event-driven engine, generic over the rotational state `S`
/// (`()` for smooth spheres, [`super::rules::Omega`] for rough ones).
#[derive(Clone, Debug)]
pub struct Engine<S: Spin> {
    pub(crate) cfg: Config,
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

impl<S: Spin> Engine<S> {
    /// Build an engine at time `t0` from particles; validates the configuration,
    /// the particles (inside the domain, no overlaps) and predicts every event.
    pub fn new(cfg: Config, init: &[ParticleInit], t0: f64) -> Result<Self, EdmdError> {
        for (i, q) in init.iter().enumerate() {
            let ok = q.diameter.is_finite()
                && q.diameter > 0.0
                && q.r
                    .iter()
                    .chain(q.v.iter())
                    .chain(q.w.iter())
                    .all(|x| x.is_finite());
            if !ok {
                return Err(EdmdError::Particle {
                    index: i,
                    reason: "non-finite or non-positive value".into(),
                });
            }
        }
        // Radii are kept in single precision; cells must fit the rounded ones.
        let dmax = init
            .iter()
            .map(|q| 2.0 * (0.5 * q.diameter) as f32 as f64)
            .fold(0.0, f64::max);
        let mut eng = Self::with_geometry(cfg, init.len(), dmax)?;
        eng.now = t0;
        if let Vertical::Plate { amplitude, .. } = eng.cfg.vertical {
            if eng.cfg.wall_restitution == Restitution::Constant(0.0) && init.len() > 1 {
                return Err(EdmdError::Param {
                    key: "wall_restitution".into(),
                    value: "0".into(),
                    allowed: format!(
                        "e = 0 against the plate (A = {amplitude}) only for a single particle: a \
                         particle riding the plate does not fly ballistically, so pair \
                         predictions with it would be wrong"
                    ),
                });
            }
        }
        for (i, q) in init.iter().enumerate() {
            let mut r = q.r;
            for axis in 0..3 {
                if eng.grid.periodic[axis] {
                    let l = eng.grid.len[axis];
                    r[axis] = r[axis].rem_euclid(l);
                    if r[axis] >= l {
                        r[axis] = 0.0;
                    }
                }
            }
            let rad = (0.5 * q.diameter) as f32;
            eng.check_inside(i, r, rad as f64, t0)?;
            let m = (2.0 * rad as f64).powi(3);
            eng.p.push(Particle {
                r,
                v: q.v,
                t: t0,
                rad,
                tag: 0,
            });
            eng.q.push(Cold {
                m,
                count: 0,
                last: f64::NEG_INFINITY,
                s: S::from_omega(q.w),
            });
            let c = eng.coords_of(r);
            eng.grid.insert(i, c);
        }
        eng.check_overlaps()?;
        for i in 0..init.len() {
            eng.predict(i);
        }
        Ok(eng)
    }

    /// Engine with its grid and boundaries for `n` particles of largest diameter
    /// `dmax`, but no particles yet.
    pub(crate) fn with_geometry(cfg: Config, n: usize, dmax: f64) -> Result<Self, EdmdError> {
        cfg.validate()?;
        if S::ROUGH != cfg.friction.is_some() {
            return Err(EdmdError::Internal(
                "engine spin type does not match the friction setting".into(),
            ));
        }
        if n == 0 {
            return Err(EdmdError::Param {
                key: "particles".into(),
                value: "0".into(),
                allowed: "at least one particle".into(),
            });
        }
        if n >= NONE as usize {
            return Err(EdmdError::Param {
                key: "particles".into(),
                value: n.to_string(),
                allowed: format!("fewer than {}", NONE),
            });
        }
        let rmax = 0.5 * dmax;
        let [lx, ly] = cfg.size;
        let periodic_side = cfg.sides == Sides::Periodic;
        let mut nc = [
            (lx / dmax).floor() as usize,
            (ly / dmax).floor() as usize,
            1,
        ];
        let mut w = [lx / nc[0].max(1) as f64, ly / nc[1].max(1) as f64, dmax];
        let mut lo = [0.0, 0.0, 0.0];
        let mut periodic = [periodic_side, periodic_side, false];
        let mut len = [lx, ly, 0.0];
        let (plate, lid) = match cfg.vertical {
            Vertical::Periodic { height } => {
                nc[2] = (height / dmax).floor() as usize;
                w[2] = height / nc[2].max(1) as f64;
                periodic[2] = true;
                len[2] = height;
                (None, None)
            }
            Vertical::Plate {
                amplitude,
                omega,
                lid,
                cell_top,
            } => {
                lo[2] = -amplitude;
                let top = match lid {
                    Some(h) => h,
                    None => cell_top,
                };
                nc[2] = (((top + amplitude) / dmax).ceil() as usize).max(1);
                (Some(Plate { amplitude, omega }), lid)
            }
        };
        for axis in 0..3 {
            let need = if periodic[axis] { 3 } else { 1 };
            if nc[axis] < need {
                let key = ["layer.box[0]", "layer.box[1]", "layer.height"][axis];
                return Err(EdmdError::Param {
                    key: key.into(),
                    value: format!("{}", [lx, ly, len[2]][axis]),
                    allowed: format!(
                        "at least {} largest diameters ({}) along a {} axis",
                        need,
                        need as f64 * dmax,
                        if periodic[axis] { "periodic" } else { "walled" }
                    ),
                });
            }
        }
        let grid = Grid::new(nc, w, lo, periodic, len, n);
        let (plate_layers, lid_layer) = match (plate, lid) {
            (Some(pl), l) => {
                let pk = ((2.0 * pl.amplitude + rmax) / dmax).ceil() as u32;
                // Layer k reaches up to (k+1) h_z - A; it can touch the lid when that
                // exceeds H - R_max. One layer of margin against rounding.
                let lk = match l {
                    Some(h) => (((h - rmax + pl.amplitude) / dmax).floor().max(0.0) as u32)
                        .saturating_sub(1),
                    None => u32::MAX,
                };
                (pk.max(1), lk.min(nc[2] as u32 - 1))
            }
            _ => (0, u32::MAX),
        };
        Ok(Engine {
            cal: Tournament::new(n),
            grid,
            slot: vec![
                Slot {
                    kind: EventKind::None,
                    partner: 0,
                    pcount: 0
                };
                n
            ],
            held: vec![Held::NONE; n],
            p: Vec::with_capacity(n),
            q: Vec::with_capacity(n),
            now: 0.0,
            stats: Stats::default(),
            riding: vec![false; n],
            id: (0..n as u32).collect(),
            since_sort: 0,
            plate,
            lid,
            plate_layers,
            lid_layer,
            walls: !periodic_side,
            rmax,
            plate_now: (f64::NAN, 0.0, 0.0),
            batch: Batch::new(),
            guess: usize::MAX,
            cfg,
        })
    }

    fn check_inside(&self, i: usize, r: [f64; 3], rad: f64, t: f64) -> Result<(), EdmdError> {
        let bad = |why: String| {
            Err(EdmdError::Particle {
                index: i,
                reason: why,
            })
        };
        if self.walls {
            for axis in 0..2 {
                let l = self.cfg.size[axis];
                if r[axis] < rad || r[axis] > l - rad {
                    return bad(format!("outside the walls along axis {axis}"));
                }
            }
        }
        if let Some(pl) = self.plate {
            if r[2] - rad < pl.z(t) {
                return bad(format!(
                    "below the plate (bottom at {}, plate at {})",
                    r[2] - rad,
                    pl.z(t)
                ));
            }
        }
        if let Some(h) = self.lid {
            if r[2] + rad > h {
                return bad(format!("above the lid at {h}"));
            }
        }
        Ok(())
    }

    fn check_overlaps(&self) -> Result<(), EdmdError> {
        for i in 0..self.p.len() {
            let mut err = None;
            self.for_neighbours(i, |j, dr, _| {
                if j > i {
                    let s = self.p[i].rad() + self.p[j].rad();
                    let d2 = dot(dr, dr);
                    if d2 < s * s * (1.0 - 1e-12) && err.is_none() {
                        err = Some((j, d2.sqrt()));
                    }
                }
            });
            if let Some((j, d)) = err {
                return Err(EdmdError::Overlap { i, j, distance: d });
            }
        }
        Ok(())
    }

    fn coords_of(&self, r: [f64; 3]) -> [u32; 3] {
        [
            self.grid.coord_of(0, r[0]),
            self.grid.coord_of(1, r[1]),
            self.grid.coord_of(2, r[2]),
        ]
    }

    /// Visit every particle `j` in the 27 cells around `i` with the displacement
    /// `r_j - r_i` and relative velocity at the present time.
    #[inline(always)]
    fn for_neighbours(&self, i: usize, f: impl FnMut(usize, [f64; 3], [f64; 3])) {
        let mut cells = [(0, 0); 27];
        let m = self.grid.around(self.grid.coord[i], &mut cells);
        self.for_cells(i, cells[..m].iter().copied(), f);
    }

    /// Visit every particle `j ≠ i` in `cells` with the displacement `r_j - r_i`
    /// and relative velocity at the present time.
    #[inline(always)]
    fn for_cells(
        &self,
        i: usize,
        cells: impl IntoIterator<Item = (u32, u8)>,
        mut f: impl FnMut(usize, [f64; 3], [f64; 3]),
    ) {
        let g = self.cfg.gravity;
        let now = self.now;
        let pi = &self.p[i];
        let (mut ri, mut vi) = (pi.r, pi.v);
        advance(&mut ri, &mut vi, now - pi.t, g);
        for (k, code) in cells {
            let s = self.grid.shifts[code as usize];
            self.grid.for_members(k as usize, |j| {
                let ju = j as usize;
                if ju != i {
                    let pj = &self.p[ju];
                    let dt = now - pj.t;
                    let dr = [
                        pj.r[0] + pj.v[0] * dt + s[0] - ri[0],
                        pj.r[1] + pj.v[1] * dt + s[1] - ri[1],
                        pj.r[2] + dt * (pj.v[2] - 0.5 * g * dt) + s[2] - ri[2],
                    ];
                    let dv = [pj.v[0] - vi[0], pj.v[1] - vi[1], pj.v[2] - g * dt - vi[2]];
                    f(ju, dr, dv);
                }
            });
        }
    }

    /// Advance particle `i`'s clock to the present.
    #[inline]
    fn sync(&mut self, i: usize) {
        let g = self.cfg.gravity;
        let now = self.now;
        let p = &mut self.p[i];
        let dt = now - p.t;
        advance(&mut p.r, &mut p.v, dt, g);
        p.t = now;
    }

    fn set_slot(&mut self, i: usize, t: f64, kind: EventKind, partner: u32, pcount: u32) {
        self.slot[i] = Slot {
            kind,
            partner,
            pcount,
        };
        self.cal.set(i, t);
    }

    /// Predict particle `i`'s earliest event from the present.
    fn predict(&mut self, i: usize) {
        self.predict_from(i, false);
    }

    /// `separating`: the particle has just left the plate with `h = h' = 0`
    /// analytically (completely inelastic landing or take-off).
    fn predict_from(&mut self, i: usize, separating: bool) {
        self.sync(i);
        let c = self.grid.coord[i];
        self.held[i] = match self.grid.interior(c) {
            // The common case straight from the offset table.
            Some(k) => {
                let probe = self.probe(i);
                let cells = self.grid.interior_cells(k);
                let found = self
                    .batch
                    .scan_kept(i as u32, &self.p, &self.grid, &probe, cells);
                self.held_of(found, Held::NONE)
            }
            None => {
                let mut cells = [(0, 0); 27];
                let m = self.grid.block(c, [-1; 3], [1; 3], &mut cells);
                self.earliest_pair_in(i, &cells[..m], Held::NONE)
            }
        };
        self.schedule(i, separating);
    }

    /// Particle `i` (synced) as the probe of a neighbour scan.
    #[inline(always)]
    fn probe(&self, i: usize) -> Probe {
        let pi = &self.p[i];
        Probe {
            r: pi.r,
            v: pi.v,
            rad: pi.rad(),
            now: self.now,
            g: self.cfg.gravity,
        }
    }

    /// The held pair for a scan's result: the contact found, or `held` if
    /// none was earlier.
    #[inline(always)]
    fn held_of(&self, found: Option<(f64, u32)>, held: Held) -> Held {
        match found {
            Some((t, j)) => Held {
                t,
                partner: j,
                pcount: self.p[j as usize].tag,
            },
            None => held,
        }
    }

    /// The earliest collision of particle `i` (synced) with a particle in
    /// `cells` (from [`Grid::block`]), or `held` if that is earlier. The
    /// result bounds every pair in `cells`.
    fn earliest_pair_in(&mut self, i: usize, cells: &[(u32, u8)], held: Held) -> Held {
        let probe = self.probe(i);
        let cells = cells.iter().copied();
        let found = if cells.clone().all(|(_, code)| code == 13) {
            self.batch
                .scan::<false>(&self.p, &self.grid, &probe, cells, held.t)
        } else {
            self.batch
                .scan::<true>(&self.p, &self.grid, &probe, cells, held.t)
        };
        self.held_of(found, held)
    }

    /// Schedule particle `i`'s (synced) earliest event: its held pair or a cell
    /// crossing, wall, lid or plate contact, whichever comes first.
    fn schedule(&mut self, i: usize, separating: bool) {
        let now = self.now;
        let g = self.cfg.gravity;
        let pi = self.p[i];
        let c = self.grid.coord[i];
        let h = self.held[i];
        let mut best = h.t;
        let mut kind = if h.t < f64::INFINITY {
            EventKind::Pair
        } else {
            EventKind::None
        };
        let (partner, pcount) = (h.partner, h.pcount);
        // Cell crossings, horizontal.
        for axis in 0..2 {
            let v = pi.v[axis];
            let (n, w) = (self.grid.n[axis] as u32, self.grid.w[axis]);
            let per = self.grid.periodic[axis];
            if v > 0.0 && (per || c[axis] + 1 < n) {
                let s = (((c[axis] + 1) as f64 * w - pi.r[axis]) / v).max(0.0);
                if now + s < best {
                    best = now + s;
                    kind = EventKind::Cell {
                        axis: axis as u8,
                        dir: 1,
                    };
                }
            } else if v < 0.0 && (per || c[axis] > 0) {
                let s = ((c[axis] as f64 * w - pi.r[axis]) / v).max(0.0);
                if now + s < best {
                    best = now + s;
                    kind = EventKind::Cell {
                        axis: axis as u8,
                        dir: 0,
                    };
                }
            }
        }
        // Cell crossings, vertical.
        {
            let (n, w, lo) = (self.grid.n[2] as u32, self.grid.w[2], self.grid.lo[2]);
            let per = self.grid.periodic[2];
            let vz = pi.v[2];
            if per || c[2] + 1 < n {
                let zu = lo + (c[2] + 1) as f64 * w;
                if let Some(s) = ascending_root(zu - pi.r[2], vz, g) {
                    if now + s < best {
                        best = now + s;
                        kind = EventKind::Cell { axis: 2, dir: 1 };
                    }
                }
            }
            if per || c[2] > 0 {
                let zl = lo + c[2] as f64 * w;
                let s = if g > 0.0 {
                    Some(descending_root(pi.r[2] - zl, vz, g))
                } else if vz < 0.0 {
                    Some(((zl - pi.r[2]) / vz).max(0.0))
                } else {
                    None
                };
                if let Some(s) = s {
                    if now + s < best {
                        best = now + s;
                        kind = EventKind::Cell { axis: 2, dir: 0 };
                    }
                }
            }
        }
        // Side walls.
        if self.walls {
            for axis in 0..2 {
                let v = pi.v[axis];
                if v < 0.0 && c[axis] == 0 {
                    let s = ((pi.r[axis] - pi.rad()) / -v).max(0.0);
                    if now + s < best {
                        best = now + s;
                        kind = EventKind::Wall {
                            axis: axis as u8,
                            side: 0,
                        };
                    }
                } else if v > 0.0 && c[axis] + 1 == self.grid.n[axis] as u32 {
                    let l = self.cfg.size[axis];
                    let s = ((l - pi.rad() - pi.r[axis]) / v).max(0.0);
                    if now + s < best {
                        best = now + s;
                        kind = EventKind::Wall {
                            axis: axis as u8,
                            side: 1,
                        };
                    }
                }
            }
        }
        // Lid.
        if let Some(h) = self.lid {
            if c[2] >= self.lid_layer {
                if let Some(s) = ascending_root(h - pi.rad() - pi.r[2], pi.v[2], g) {
                    if now + s < best {
                        best = now + s;
                        kind = EventKind::Lid;
                    }
                }
            }
        }
        // Plate (last: its search stops at the best time so far).
        if let Some(pl) = self.plate {
            if c[2] < self.plate_layers {
                let fl = Flight {
                    t0: now,
                    z0: pi.r[2],
                    vz: pi.v[2],
                    r: pi.rad(),
                    g,
                };
                // Rigorous skips. Without trigonometry: the bottom's path is a
                // concave parabola, lowest at an end of [now, best], and the plate
                // never rises above A.
                let dt = best - now;
                let bottom = |s: f64| pi.r[2] - pi.rad() + s * (pi.v[2] - 0.5 * g * s);
                let clear = bottom(0.0).min(bottom(dt)) > pl.amplitude + 1e-9;
                // Or: the plate's path lies below its tangent now plus ½Aω²s², so
                // the gap is above a concave parabola in s, lowest at an end of
                // [0, dt]. In settled Bizon b this skips half of the searches
                // the test above leaves (0.195 of 0.40 per collision), and half
                // of those still made find a contact (0.105).
                let clear = clear || {
                    let (zp, vp) = self.plate_now(&pl);
                    let gap = fl.z0 - fl.r - zp;
                    let curv = g + pl.amplitude * pl.omega * pl.omega;
                    gap.min(gap + dt * ((pi.v[2] - vp) - 0.5 * curv * dt)) > 1e-9
                };
                if !separating && clear {
                    self.set_slot(i, best, kind, partner, pcount);
                    return;
                }
                let t = if separating {
                    super::plate::next_contact_after_separation(&pl, &fl, best, self.cfg.plate_tol)
                } else {
                    next_contact(&pl, &fl, best, self.cfg.plate_tol)
                };
                if let Some(t) = t {
                    if t < best {
                        best = t;
                        kind = EventKind::Plate;
                    }
                }
            }
        }
        self.set_slot(i, best, kind, partner, pcount);
    }

    /// Plate height and velocity at the present, computed once per event time.
    #[inline]
    fn plate_now(&mut self, pl: &Plate) -> (f64, f64) {
        if self.plate_now.0 != self.now {
            self.plate_now = (self.now, pl.z(self.now), pl.vz(self.now));
        }
        (self.plate_now.1, self.plate_now.2)
    }

    /// Start fetching the records the event after this one will most likely
    /// read, the calendar's runner-up's, so that they arrive while this event
    /// is processed. `partner`: the pair event's other particle (`usize::MAX`
    /// if none or not known yet), which is passed over: it is often the
    /// runner-up (it may hold the same collision), and is re-predicted.
    #[inline]
    fn prefetch_next(&mut self, partner: usize) {
        let r = self.cal.runner_up(partner);
        self.guess = r;
        prefetch(&self.p[r]);
        prefetch(&self.q[r]);
        prefetch(&self.slot[r]);
        prefetch(&self.held[r]);
        prefetch(&self.grid.coord[r]);
        self.cal.path(r).for_each(prefetch);
    }

    /// Time of the next event (`+∞` if none).
    pub fn next_time(&self) -> f64 {
        self.cal.min().1
    }

    /// Process the next event; returns it, or `None` for a stale event (the
    /// particle was re-predicted) or when nothing is scheduled.
    pub fn step(&mut self) -> Option<Event> {
        let ev = self.step_inner();
        self.warm_next();
        ev
    }

    /// Start fetching the cell records the next event's full scan will list
    /// (the calendar's minimum is known once this event is done); the event
    /// then lists its candidates from them at its start, without waiting, and
    /// fetches their records while it computes the collision. If the next
    /// event is the one guessed at this event's start, its cell records were
    /// asked for midway (`fetch_guess_midway`) and its candidates' records are
    /// fetched now, with a pair event's partner's cell records (its cell
    /// coordinate was asked for midway too); so are a pair event's partner's
    /// records. A cell crossing scans other cells, so nothing is done for one.
    fn warm_next(&mut self) {
        let n = self.cal.min().0;
        let slot = self.slot[n];
        if matches!(slot.kind, EventKind::Cell { .. }) {
            return;
        }
        if slot.kind == EventKind::Pair {
            // The partner's records, read first thing by the collision.
            let j = slot.partner as usize;
            prefetch(&self.p[j]);
            prefetch(&self.q[j]);
            if n == self.guess {
                self.fetch_rows(j);
            }
        }
        if n == self.guess {
            self.fetch_candidates(n);
            return;
        }
        self.fetch_rows(n);
    }

    /// Start fetching the records of the candidates of particle `i`'s full
    /// scan (interior cells only: the common case).
    #[inline(always)]
    fn fetch_candidates(&mut self, i: usize) {
        if let Some(k) = self.grid.interior(self.grid.coord[i]) {
            let cells = self.grid.interior_cells(k);
            for &j in self.batch.keep(i as u32, &self.grid, cells) {
                prefetch(&self.p[j as usize]);
            }
        }
    }

    /// Start fetching the cell records of particle `i`'s full scan (interior
    /// cells only; its cell coordinate should be at hand).
    #[inline(always)]
    fn fetch_rows(&self, i: usize) {
        if let Some(k) = self.grid.interior(self.grid.coord[i]) {
            for (a, b) in self.grid.rows(k) {
                prefetch(a);
                prefetch(b);
            }
        }
    }

    /// Midway through an event, start fetching for the likely next event's
    /// particle its cell records (its cell, asked for at this event's start,
    /// has arrived by now) and the times its calendar update will compare
    /// with (the nodes of its path, asked for then too); and, for a pair
    /// event, its partner's cell coordinate.
    #[inline(always)]
    fn fetch_guess_midway(&self) {
        let r = self.guess;
        if r < self.p.len() {
            self.cal.rivals(r).for_each(prefetch);
            self.fetch_rows(r);
            let slot = self.slot[r];
            if slot.kind == EventKind::Pair {
                prefetch(&self.grid.coord[slot.partner as usize]);
            }
        }
    }

    fn step_inner(&mut self) -> Option<Event> {
        self.since_sort += 1;
        if self.since_sort >= SORT_EVERY * self.p.len() as u64 {
            self.sort_by_cell();
        }
        let (i, t) = self.cal.min();
        if !t.is_finite() {
            return None;
        }
        self.now = t;
        let fetched_ahead = self.guess == i;
        // The slot was fetched with the guess; otherwise it is not waited for.
        let partner = if fetched_ahead && self.slot[i].kind == EventKind::Pair {
            self.slot[i].partner as usize
        } else {
            usize::MAX
        };
        self.prefetch_next(partner);
        let slot = self.slot[i];
        // The candidates of the particle's full scan, whose cells were
        // fetched one event ahead (`warm_next`), unless their records were too.
        if !matches!(slot.kind, EventKind::Cell { .. }) && !fetched_ahead {
            self.fetch_candidates(i);
        }
        if slot.kind == EventKind::Pair {
            // The partner's held pair and cell, read by its scan below; its
            // flight and cold record were asked for one event ahead
            // (`warm_next`).
            let j = slot.partner as usize;
            prefetch(&self.held[j]);
            prefetch(&self.grid.coord[j]);
        }
        match slot.kind {
            EventKind::None => {
                self.predict(i);
                None
            }
            EventKind::Pair => {
                let j = slot.partner as usize;
                if self.p[j].tag != slot.pcount {
                    self.stats.stale += 1;
                    self.fetch_guess_midway();
                    self.predict(i);
                    return None;
                }
                let o = self.pair_collision(i, j);
                Some(Event {
                    t,
                    kind: EventKind::Pair,
                    i,
                    j,
                    outcome: Some(o),
                })
            }
            EventKind::Cell { axis, dir } => {
                self.cross(i, axis as usize, dir);
                Some(Event {
                    t,
                    kind: slot.kind,
                    i,
                    j: i,
                    outcome: None,
                })
            }
            EventKind::Plate => {
                let o = self.plate_collision(i);
                Some(Event {
                    t,
                    kind: EventKind::Plate,
                    i,
                    j: i,
                    outcome: Some(o),
                })
            }
            EventKind::Wall { axis, side } => {
                self.sync(i);
                let mut n = [0.0; 3];
                n[axis as usize] = if side == 0 { -1.0 } else { 1.0 };
                let o = self.static_collision(i, n, [0.0; 3]);
                self.stats.wall += 1;
                self.predict(i);
                Some(Event {
                    t,
                    kind: slot.kind,
                    i,
                    j: i,
                    outcome: Some(o),
                })
            }
            EventKind::Lid => {
                self.sync(i);
                let o = self.static_collision(i, [0.0, 0.0, 1.0], [0.0; 3]);
                self.stats.lid += 1;
                self.predict(i);
                Some(Event {
                    t,
                    kind: EventKind::Lid,
                    i,
                    j: i,
                    outcome: Some(o),
                })
            }
            EventKind::TakeOff => {
                self.take_off(i);
                Some(Event {
                    t,
                    kind: EventKind::TakeOff,
                    i,
                    j: i,
                    outcome: None,
                })
            }
        }
    }

    /// Process every event up to and including time `t_end`, then set the clock to
    /// `t_end`. Calls `on_event` for each processed event.
    pub fn run_until(&mut self, t_end: f64, mut on_event: impl FnMut(&Self, &Event)) {
        while self.cal.min().1 <= t_end {
            if let Some(ev) = self.step() {
                on_event(self, &ev);
            }
        }
        if t_end > self.now {
            self.now = t_end;
        }
    }

    fn body(&self, i: usize) -> Body {
        let (p, q) = (&self.p[i], &self.q[i]);
        Body {
            v: p.v,
            w: q.s.omega(),
            r: p.rad(),
            m: q.m,
        }
    }

    fn store(&mut self, i: usize, b: &Body) {
        let now = self.now;
        let q = &mut self.q[i];
        q.s = S::from_omega(b.w);
        q.count += 1;
        q.last = now;
        let p = &mut self.p[i];
        p.v = b.v;
        p.tag = q.count as u32;
    }

    /// Collision law and friction, elastic and smooth within the TC contact time.
    #[inline]
    fn law_for(&self, law: Restitution, last: f64) -> (Restitution, Option<Friction>) {
        let tc = self.cfg.contact_time;
        if tc > 0.0 && self.now - last < tc {
            (Restitution::Constant(1.0), None)
        } else {
            (law, self.cfg.friction)
        }
    }

    fn pair_collision(&mut self, i: usize, j: usize) -> Outcome {
        self.sync(i);
        self.sync(j);
        let mut dr = [0.0; 3];
        for (axis, d) in dr.iter_mut().enumerate() {
            let mut x = self.p[j].r[axis] - self.p[i].r[axis];
            if self.grid.periodic[axis] {
                let l = self.grid.len[axis];
                if x > 0.5 * l {
                    x -= l;
                } else if x < -0.5 * l {
                    x += l;
                }
            }
            *d = x;
        }
        let dist = dot(dr, dr).sqrt();
        let n = [dr[0] / dist, dr[1] / dist, dr[2] / dist];
        let (mut a, mut b) = (self.body(i), self.body(j));
        let last = self.q[i].last.max(self.q[j].last);
        let (law, fr) = self.law_for(self.cfg.pair_restitution, last);
        let o = collide::<S>(n, &mut a, &mut b, &law, fr);
        self.store(i, &a);
        self.store(j, &b);
        self.stats.pair += 1;
        self.stats.virial += dist * o.jn;
        // The partner's candidates arrive while the particle scans its own.
        self.fetch_candidates(j);
        self.fetch_guess_midway();
        self.predict(i);
        self.predict(j);
        o
    }

    fn static_collision(&mut self, i: usize, n: [f64; 3], vwall: [f64; 3]) -> Outcome {
        let mut a = self.body(i);
        let mut b = Body {
            v: vwall,
            w: [0.0; 3],
            r: 0.0,
            m: f64::INFINITY,
        };
        let (law, fr) = self.law_for(self.cfg.wall_restitution, self.q[i].last);
        let o = collide::<S>(n, &mut a, &mut b, &law, fr);
        self.store(i, &a);
        o
    }

    fn plate_collision(&mut self, i: usize) -> Outcome {
        let Some(pl) = self.plate else {
            return Outcome {
                vn: 0.0,
                e: 1.0,
                beta: -1.0,
                jn: 0.0,
                slip: 0.0,
            };
        };
        self.sync(i);
        let t = self.now;
        self.place_on_plate(i, &pl);
        let vp = pl.vz(t);
        let o = self.static_collision(i, [0.0, 0.0, -1.0], [0.0, 0.0, vp]);
        self.stats.plate += 1;
        self.fetch_guess_midway();
        if o.e == 0.0 {
            // Completely inelastic: the particle takes the plate's velocity exactly.
            self.p[i].v[2] = vp;
            let g = self.cfg.gravity;
            if -g - pl.az(t) < 0.0 {
                // The plate accelerates upwards faster than -g: the particle rides it.
                self.riding[i] = true;
                let t_off = self.take_off_time(&pl, t);
                self.set_slot(i, t_off, EventKind::TakeOff, 0, 0);
            } else {
                self.predict_from(i, true);
            }
        } else {
            self.predict(i);
        }
        o
    }

    /// Put particle `i` (synced) on the plate: gap at the present exactly ≥ 0.
    fn place_on_plate(&mut self, i: usize, pl: &Plate) {
        let t = self.now;
        let p = &mut self.p[i];
        let rad = p.rad();
        let gap = |z: f64| z - rad - pl.z(t);
        if gap(p.r[2]) < 0.0 || self.riding[i] {
            p.r[2] = pl.z(t) + rad;
        }
        while gap(p.r[2]) < 0.0 {
            p.r[2] = next_up(p.r[2]);
        }
    }

    /// Next time `≥ t` at which the plate's acceleration falls to `-g` while it moves up.
    fn take_off_time(&self, pl: &Plate, t: f64) -> f64 {
        let s = self.cfg.gravity / (pl.amplitude * pl.omega * pl.omega);
        if s >= 1.0 || s.is_nan() || pl.amplitude == 0.0 {
            return f64::INFINITY;
        }
        let th = s.asin();
        let tau = std::f64::consts::TAU;
        let k = ((pl.omega * t - th) / tau).floor() + 1.0;
        let mut t_off = (k * tau + th) / pl.omega;
        if t_off < t {
            t_off += tau / pl.omega;
        }
        t_off
    }

    fn take_off(&mut self, i: usize) {
        let Some(pl) = self.plate else {
            return;
        };
        let t = self.now;
        let p = &mut self.p[i];
        let dt = t - p.t;
        p.r[0] += p.v[0] * dt;
        p.r[1] += p.v[1] * dt;
        p.v[2] = pl.vz(t);
        p.t = t;
        self.place_on_plate(i, &pl);
        self.riding[i] = false;
        self.stats.takeoff += 1;
        let c = self.coords_of(self.p[i].r);
        self.grid.relocate(i, c);
        self.predict_from(i, true);
    }

    fn cross(&mut self, i: usize, axis: usize, dir: u8) {
        self.sync(i);
        let mut c = self.grid.coord[i];
        let n = self.grid.n[axis] as u32;
        if dir == 1 {
            if c[axis] + 1 == n {
                c[axis] = 0;
                self.p[i].r[axis] -= self.grid.len[axis];
            } else {
                c[axis] += 1;
            }
        } else if c[axis] == 0 {
            c[axis] = n - 1;
            self.p[i].r[axis] += self.grid.len[axis];
        } else {
            c[axis] -= 1;
        }
        self.grid.relocate(i, c);
        self.stats.cell += 1;
        // The trajectory is unchanged: the held pair still bounds every pair in
        // the cells kept, so only the layer of cells newly in reach is scanned.
        let held = self.held[i];
        self.held[i] = match self.grid.interior(c) {
            Some(k) => {
                let probe = self.probe(i);
                let cells = self.grid.face_cells(k, axis, dir);
                let found = self
                    .batch
                    .scan::<false>(&self.p, &self.grid, &probe, cells, held.t);
                self.held_of(found, held)
            }
            None => {
                let (mut lo, mut hi) = ([-1; 3], [1; 3]);
                let d = if dir == 1 { 1 } else { -1 };
                (lo[axis], hi[axis]) = (d, d);
                let mut cells = [(0, 0); 27];
                let m = self.grid.block(c, lo, hi, &mut cells);
                self.earliest_pair_in(i, &cells[..m], held)
            }
        };
        self.schedule(i, false);
    }

    /// Renumber the particle slots in cell order, so that particles that are
    /// neighbours in space are neighbours in memory (a neighbour scan then reads
    /// few cache lines). Partners, the calendar and the cell lists are remapped;
    /// [`Engine::id`] keeps each particle's original index. Done every
    /// `SORT_EVERY · N` events, a deterministic point, so checkpoints resume exactly.
    fn sort_by_cell(&mut self) {
        self.since_sort = 0;
        let n = self.p.len();
        let mut order = Vec::with_capacity(n);
        for k in 0..self.grid.cell_count() {
            // Members in index order: the renumbering is a function of the
            // state, not of the order the cells hold their members in.
            let from = order.len();
            self.grid.for_members(k, |j| order.push(j as usize));
            order[from..].sort_unstable();
        }
        let mut new_of = vec![0u32; n];
        for (new, &old) in order.iter().enumerate() {
            new_of[old] = new as u32;
        }
        let p: Vec<Particle> = order.iter().map(|&o| self.p[o]).collect();
        let q: Vec<Cold<S>> = order.iter().map(|&o| self.q[o]).collect();
        let riding: Vec<bool> = order.iter().map(|&o| self.riding[o]).collect();
        let id: Vec<u32> = order.iter().map(|&o| self.id[o]).collect();
        let coord: Vec<[u32; 3]> = order.iter().map(|&o| self.grid.coord[o]).collect();
        let times: Vec<f64> = order.iter().map(|&o| self.cal.time(o)).collect();
        let slot: Vec<Slot> = order
            .iter()
            .map(|&o| {
                let mut s = self.slot[o];
                if s.kind == EventKind::Pair {
                    s.partner = new_of[s.partner as usize];
                }
                s
            })
            .collect();
        let held: Vec<Held> = order
            .iter()
            .map(|&o| {
                let mut h = self.held[o];
                if h.t < f64::INFINITY {
                    h.partner = new_of[h.partner as usize];
                }
                h
            })
            .collect();
        self.held = held;
        self.p = p;
        self.q = q;
        self.riding = riding;
        self.id = id;
        self.slot = slot;
        self.grid.rebuild(&coord);
        self.cal = Tournament::from_times(&times);
    }

    /// Original index (position in the list given to [`Engine::new`]) of the
    /// particle now in slot `i`. Slots are renumbered in cell order from time to
    /// time for speed; outputs that name particles use this index.
    pub fn id(&self, i: usize) -> usize {
        self.id[i] as usize
    }

    /// Slot of the particle with original index `id` (O(N)).
    pub fn slot_of(&self, id: usize) -> Option<usize> {
        self.id.iter().position(|&x| x as usize == id)
    }

    // ----- observation (never changes the state) -----

    /// Present time.
    pub fn time(&self) -> f64 {
        self.now
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.p.len()
    }

    /// Whether there are no particles (never true for a built engine).
    pub fn is_empty(&self) -> bool {
        self.p.is_empty()
    }

    /// Event counts and sums so far.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// Diameter of particle `i`.
    pub fn diameter(&self, i: usize) -> f64 {
        2.0 * self.p[i].rad()
    }

    /// Mass of particle `i` (`d³` in units of the mass of a unit sphere).
    pub fn mass(&self, i: usize) -> f64 {
        self.q[i].m
    }

    /// Collisions particle `i` has taken part in.
    pub fn collision_count(&self, i: usize) -> u64 {
        self.q[i].count
    }

    /// Position, velocity and angular velocity of particle `i` at time `t ≥` its clock.
    pub fn state_at(&self, i: usize, t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let p = &self.p[i];
        if self.riding[i] {
            if let Some(pl) = self.plate {
                let dt = t - p.t;
                return (
                    [
                        p.r[0] + p.v[0] * dt,
                        p.r[1] + p.v[1] * dt,
                        pl.z(t) + p.rad(),
                    ],
                    [p.v[0], p.v[1], pl.vz(t)],
                    self.q[i].s.omega(),
                );
            }
        }
        let (mut r, mut v) = (p.r, p.v);
        advance(&mut r, &mut v, t - p.t, self.cfg.gravity);
        (r, v, self.q[i].s.omega())
    }

    /// Plate height and velocity at time `t` (zeros without a plate).
    pub fn plate_at(&self, t: f64) -> (f64, f64) {
        match self.plate {
            Some(pl) => (pl.z(t), pl.vz(t)),
            None => (0.0, 0.0),
        }
    }

    /// The plate, if any.
    pub fn plate(&self) -> Option<Plate> {
        self.plate
    }

    /// Translational kinetic energy at the present.
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .map(|i| {
                let (_, v, _) = self.state_at(i, self.now);
                0.5 * self.q[i].m * dot(v, v)
            })
            .sum()
    }

    /// Rotational kinetic energy (`I = K m R²`).
    pub fn rotational_energy(&self) -> f64 {
        if !S::ROUGH {
            return 0.0;
        }
        self.p
            .iter()
            .zip(&self.q)
            .map(|(p, q)| {
                let w = q.s.omega();
                0.5 * K_SPHERE * q.m * p.rad() * p.rad() * dot(w, w)
            })
            .sum()
    }

    /// Gravitational potential energy `Σ m g z` at the present.
    pub fn potential_energy(&self) -> f64 {
        let g = self.cfg.gravity;
        if g == 0.0 {
            return 0.0;
        }
        (0..self.len())
            .map(|i| self.q[i].m * g * self.state_at(i, self.now).0[2])
            .sum()
    }

    /// Total linear momentum at the present.
    pub fn momentum(&self) -> [f64; 3] {
        let mut m = [0.0; 3];
        for i in 0..self.len() {
            let (_, v, _) = self.state_at(i, self.now);
            for c in 0..3 {
                m[c] += self.q[i].m * v[c];
            }
        }
        m
    }

    /// Smallest `|r_ij| / (R_i + R_j) - 1` over neighbouring pairs (overlap if < 0).
    pub fn min_separation(&self) -> f64 {
        let mut worst = f64::INFINITY;
        for i in 0..self.len() {
            self.for_neighbours(i, |j, dr, _| {
                let s = self.p[i].rad() + self.p[j].rad();
                worst = worst.min(dot(dr, dr).sqrt() / s - 1.0);
            });
        }
        worst
    }

    /// Largest particle radius.
    pub fn max_radius(&self) -> f64 {
        self.rmax
    }

    /// The friction setting.
    pub fn friction(&self) -> Option<Friction> {
        self.cfg.friction
    }

    /// Restitution law for pairs.
    pub fn pair_law(&self) -> Restitution {
        self.cfg.pair_restitution
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
}
