//! The neighbour scan in passes with no branch on the data: list, gather,
//! kernel, minimum.
//!
//! A particle's earliest pair collision is the minimum over its candidates
//! (the particles in its 27 cells) of the contact time. Tested one by one
//! along the cells, each candidate costs two unpredictable branches (is the
//! pair approaching; can it beat the best so far) and its record is read only
//! when the walk reaches it. Here [`Batch::scan`] first lists the candidates,
//! copying each cell's record whole and advancing by its count (overflow
//! members, rare, are appended after); the gather then copies their flights
//! into columns, the kernel evaluates every contact time with no branch
//! ([`Batch::earliest`]), in a loop the compiler turns into vector code, and
//! the minimum is taken with selects: the earliest time, then the lowest index
//! that has it.
//!
//! The arithmetic is the one-at-a-time test's, operation for operation, so
//! the times are the same to the last bit. The only difference: that test
//! skipped the square root of a candidate whose lower bound `c / (-2b)` was
//! already later than the best, and the kernel takes every square root
//! (without a branch to skip it, it is cheaper to compute than to avoid).
//!
//! On a CPU with AVX2, a scan with no cell across a periodic seam (nearly
//! every scan) skips the columns ([`Batch::fused_avx2`]): each group of four
//! candidates' records is read in 16-byte halves straight into registers and
//! transposed there, and each of the four lanes keeps its own earliest
//! `(time, index)`, so the gather's scalar copies, the stores they forward
//! to the kernel's vector loads, and the two passes of the minimum are gone.
//! By callgrind's count, 0.01 cycles of the settled Bizon layer of 60,000
//! (4.5e5 collisions, with the restore) ran 4.10e9 instructions before and
//! 3.42e9 after, and the gas of 4,000 (5e5 collisions) 4.08e9 and 3.62e9.
//!
//! The engine lists a particle's candidates ahead of its full scan, to fetch
//! their records ([`Batch::keep`]); the list is kept, two at a time (the
//! particle of the coming event and its partner), and the scan reads it
//! instead of listing the same cells again ([`Batch::scan_kept`]) while the
//! grid's membership is unchanged ([`Grid::version`]).

use super::cells::{Grid, INLINE, NONE, any_overflow};
use super::particle::Particle;
use super::rules::dot;

/// Candidates evaluated per kernel call; a scan with more runs it again.
pub(crate) const BATCH: usize = 64;

/// Candidate list capacity: 27 cells' members held in place, the last copy's
/// spare word, and room for overflow members before a flush.
const LIST: usize = 128;

/// The list a scan builds for itself; lists `1` and `2` are kept ones.
const WORK: usize = 0;

/// A candidate list kept from a fetch ([`Batch::keep`]) for the full scan of
/// the same particle that follows, valid while the grid is unchanged.
#[derive(Clone, Copy, Debug)]
struct Kept {
    /// The particle (`NONE`: nothing kept).
    who: u32,
    /// The grid's version when it was listed.
    version: u64,
    /// Its length.
    n: usize,
}

/// Candidate flights in columns, and the contact times the kernel finds.
#[derive(Clone, Debug)]
pub(crate) struct Batch {
    /// Candidate indices: the scan's own list ([`WORK`]) and two kept ones,
    /// with the work list's image-shift codes.
    lists: [[u32; LIST]; 3],
    kept: [Kept; 2],
    /// The kept list to write next, unless one is already its particle's.
    turn: usize,
    code: [u8; LIST],
    x: [[f64; BATCH]; 3],
    v: [[f64; BATCH]; 3],
    t: [f64; BATCH],
    rad: [f64; BATCH],
    /// Image shifts, only read when the scan crosses a periodic seam.
    s: [[f64; BATCH]; 3],
    hit: [f64; BATCH],
    /// The CPU has AVX2 ([`Batch::evaluate`]).
    pub(crate) avx2: bool,
}

/// What a scan reads: the flights, the cells and the probe.
#[derive(Clone, Copy)]
struct Scope<'a> {
    p: &'a [Particle],
    grid: &'a Grid,
    probe: &'a Probe,
}

/// The particle whose collisions a scan looks for, at the present.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Probe {
    pub(crate) r: [f64; 3],
    pub(crate) v: [f64; 3],
    pub(crate) rad: f64,
    pub(crate) now: f64,
    pub(crate) g: f64,
}

impl Batch {
    pub(crate) fn new() -> Box<Self> {
        Box::new(Batch {
            lists: [[NONE; LIST]; 3],
            kept: [Kept {
                who: NONE,
                version: 0,
                n: 0,
            }; 2],
            turn: 0,
            code: [13; LIST],
            x: [[0.0; BATCH]; 3],
            v: [[0.0; BATCH]; 3],
            t: [0.0; BATCH],
            rad: [0.0; BATCH],
            s: [[0.0; BATCH]; 3],
            hit: [0.0; BATCH],
            #[cfg(target_arch = "x86_64")]
            avx2: std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            avx2: false,
        })
    }

    /// The earliest contact of `probe` with a particle in `cells`, as
    /// `(time, partner)`, if earlier than `best`; ties go to the lower
    /// particle index, so the result does not depend on the order of members
    /// in the cells. `SHIFTED` when some cell lies across a periodic seam
    /// (image shift code other than 13).
    #[inline(always)]
    pub(crate) fn scan<const SHIFTED: bool>(
        &mut self,
        p: &[Particle],
        grid: &Grid,
        probe: &Probe,
        cells: impl IntoIterator<Item = (u32, u8)> + Clone,
        best: f64,
    ) -> Option<(f64, u32)> {
        let mut found = (f64::INFINITY, NONE);
        let on = Scope { p, grid, probe };
        let (mut n, flags) = self.collect_into::<SHIFTED>(WORK, grid, cells.clone());
        if any_overflow(flags) {
            for (k, code) in cells {
                grid.for_overflow(k as usize, |j| {
                    if n == LIST {
                        self.evaluate::<SHIFTED>(&on, WORK, n, &mut found);
                        n = 0;
                    }
                    self.lists[WORK][n] = j;
                    self.code[n] = code;
                    n += 1;
                });
            }
        }
        self.evaluate::<SHIFTED>(&on, WORK, n, &mut found);
        (found.0 < best).then_some(found)
    }

    /// The members that `cells` (none across a seam), the full block of
    /// particle `who`, hold in place, listed and kept for `who`'s next full
    /// scan ([`Batch::scan_kept`]) if no cell overflows.
    #[inline(always)]
    pub(crate) fn keep(
        &mut self,
        who: u32,
        grid: &Grid,
        cells: impl IntoIterator<Item = (u32, u8)>,
    ) -> &[u32] {
        let s = match self.kept.iter().position(|k| k.who == who) {
            Some(s) => s,
            None => {
                let s = self.turn;
                self.turn ^= 1;
                s
            }
        };
        let (n, flags) = self.collect_into::<false>(1 + s, grid, cells);
        let who = if any_overflow(flags) { NONE } else { who };
        self.kept[s] = Kept {
            who,
            version: grid.version(),
            n,
        };
        &self.lists[1 + s][..n]
    }

    /// [`Batch::scan`] of particle `who`'s full block `cells` (none across a
    /// seam) with no bound, from the list kept for it if the grid has not
    /// changed since: the same list, so the same result.
    #[inline(always)]
    pub(crate) fn scan_kept(
        &mut self,
        who: u32,
        p: &[Particle],
        grid: &Grid,
        probe: &Probe,
        cells: impl IntoIterator<Item = (u32, u8)> + Clone,
    ) -> Option<(f64, u32)> {
        let version = grid.version();
        match self
            .kept
            .iter()
            .position(|k| k.who == who && k.version == version)
        {
            Some(s) => {
                let mut found = (f64::INFINITY, NONE);
                let on = Scope { p, grid, probe };
                self.evaluate::<false>(&on, 1 + s, self.kept[s].n, &mut found);
                (found.0 < f64::INFINITY).then_some(found)
            }
            None => self.scan::<false>(p, grid, probe, cells, f64::INFINITY),
        }
    }

    /// List the members `cells` hold in place; returns how many, and the
    /// cells' count words or-ed (see [`any_overflow`]). Each cell's record is
    /// copied whole, its count word included, and the list advances by the
    /// count: no branch on how full the cell is.
    #[inline(always)]
    fn collect_into<const SHIFTED: bool>(
        &mut self,
        which: usize,
        grid: &Grid,
        cells: impl IntoIterator<Item = (u32, u8)>,
    ) -> (usize, u32) {
        let (mut n, mut flags) = (0, 0);
        for (k, code) in cells {
            let cell = grid.cells[k as usize];
            let words = [cell.m[0], cell.m[1], cell.m[2], cell.n];
            self.lists[which][n..n + INLINE + 1].copy_from_slice(&words);
            if SHIFTED {
                self.code[n..n + INLINE + 1].copy_from_slice(&[code; INLINE + 1]);
            }
            n += cell.count();
            flags |= cell.n;
        }
        (n, flags)
    }

    /// Run the kernel over `lists[which][..n]`, in chunks of [`BATCH`];
    /// compiled for AVX2 when the CPU has it. Shifts only with [`WORK`].
    #[inline(always)]
    fn evaluate<const SHIFTED: bool>(
        &mut self,
        on: &Scope,
        which: usize,
        n: usize,
        found: &mut (f64, u32),
    ) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `avx2` is set only when the CPU reports AVX2 (`Batch::new`).
            return unsafe {
                if SHIFTED {
                    self.shifted_avx2(on, n, found)
                } else {
                    self.fused_avx2(on.p, on.probe, which, n, found)
                }
            };
        }
        self.evaluate_any::<SHIFTED>(on, which, n, found)
    }

    /// [`Batch::evaluate_any`] without image shifts, for AVX2, in one pass
    /// and in registers: four candidates at a time, each record read as four
    /// 16-byte halves and transposed into columns, the contact times
    /// computed, and each lane keeping its earliest `(time, index)`. The
    /// operations are the kernel's in the same order, so the same bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn fused_avx2(
        &mut self,
        p: &[Particle],
        pr: &Probe,
        which: usize,
        n: usize,
        found: &mut (f64, u32),
    ) {
        use std::arch::x86_64::*;
        if n == 0 {
            return;
        }
        // Pad to whole groups of four with the first candidate: a candidate
        // counted twice leaves the earliest unchanged.
        let groups = n.div_ceil(4);
        let list = &mut self.lists[which];
        let first = list[0];
        list[n..4 * groups].fill(first);
        let set = _mm256_set1_pd;
        let (now, g, hg) = (set(pr.now), set(pr.g), set(0.5 * pr.g));
        let (r0, r1, r2) = (set(pr.r[0]), set(pr.r[1]), set(pr.r[2]));
        let (w0, w1, w2) = (set(pr.v[0]), set(pr.v[1]), set(pr.v[2]));
        let (prad, zero, inf) = (set(pr.rad), _mm256_setzero_pd(), set(f64::INFINITY));
        let evens = _mm256_setr_epi32(0, 2, 4, 6, 0, 2, 4, 6);
        let (mut bt, mut bj) = (inf, _mm256_set1_epi64x(NONE as i64));
        for idx in list[..4 * groups].chunks_exact(4) {
            let rec = [0, 1, 2, 3].map(|l| (&p[idx[l] as usize] as *const Particle).cast::<f64>());
            // Columns of words `w` and `w + 1` of the four records: halves of
            // records 0 and 2, and of 1 and 3, interleaved.
            let pair = |w: usize| {
                // SAFETY: each pointer is to a whole 64-byte record (from a
                // reference), aligned to 64, and `w + 1 < 8`.
                let (a, b) = unsafe {
                    let half = |l: usize| _mm_load_pd(rec[l].add(w));
                    (
                        _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(half(0)), half(2)),
                        _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(half(1)), half(3)),
                    )
                };
                (_mm256_unpacklo_pd(a, b), _mm256_unpackhi_pd(a, b))
            };
            let ((x0, x1), (x2, v0), (v1, v2), (t, tag)) = (pair(0), pair(2), pair(4), pair(6));
            // The single-precision radius is the low half of the last word.
            let rad = _mm256_permutevar8x32_ps(_mm256_castpd_ps(tag), evens);
            let rad = _mm256_cvtps_pd(_mm256_castps256_ps128(rad));
            let (add, sub, mul) = (_mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd);
            let dt = sub(now, t);
            let y0 = add(x0, mul(v0, dt));
            let y1 = add(x1, mul(v1, dt));
            let y2 = add(x2, mul(dt, sub(v2, mul(hg, dt))));
            let (d0, d1, d2) = (sub(y0, r0), sub(y1, r1), sub(y2, r2));
            let (u0, u1, u2) = (sub(v0, w0), sub(v1, w1), sub(sub(v2, mul(g, dt)), w2));
            let dot = |a: [__m256d; 3], b: [__m256d; 3]| {
                add(add(mul(a[0], b[0]), mul(a[1], b[1])), mul(a[2], b[2]))
            };
            let b = dot([d0, d1, d2], [u0, u1, u2]);
            let sig = add(prad, rad);
            let c = sub(dot([d0, d1, d2], [d0, d1, d2]), mul(sig, sig));
            let a = dot([u0, u1, u2], [u0, u1, u2]);
            let disc = sub(mul(b, b), mul(a, c));
            let touching = _mm256_cmp_pd::<_CMP_LE_OQ>(c, zero);
            let tau = _mm256_andnot_pd(touching, _mm256_div_pd(c, sub(_mm256_sqrt_pd(disc), b)));
            let real = _mm256_or_pd(touching, _mm256_cmp_pd::<_CMP_GE_OQ>(disc, zero));
            let meets = _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(b, zero), real);
            let h = _mm256_blendv_pd(inf, add(now, tau), meets);
            // Each lane's earliest, ties to the lower index.
            // SAFETY: `idx` holds four `u32`, 16 bytes.
            let j = _mm256_cvtepu32_epi64(unsafe { _mm_loadu_si128(idx.as_ptr().cast()) });
            let lower = _mm256_castsi256_pd(_mm256_cmpgt_epi64(bj, j));
            let take = _mm256_or_pd(
                _mm256_cmp_pd::<_CMP_LT_OQ>(h, bt),
                _mm256_and_pd(_mm256_cmp_pd::<_CMP_EQ_OQ>(h, bt), lower),
            );
            bt = _mm256_blendv_pd(bt, h, take);
            bj = _mm256_castpd_si256(_mm256_blendv_pd(
                _mm256_castsi256_pd(bj),
                _mm256_castsi256_pd(j),
                take,
            ));
        }
        let (mut ts, mut js) = ([0.0; 4], [0u64; 4]);
        // SAFETY: both arrays hold four 8-byte lanes.
        unsafe {
            _mm256_storeu_pd(ts.as_mut_ptr(), bt);
            _mm256_storeu_si256(js.as_mut_ptr().cast(), bj);
        }
        for (t, j) in ts.into_iter().zip(js) {
            let j = j as u32;
            if t < found.0 || (t == found.0 && j < found.1) {
                *found = (t, j);
            }
        }
    }

    /// [`Batch::evaluate_any`] with image shifts, compiled for AVX2: four
    /// candidates per vector instruction in the kernel. The same operations
    /// in the same order (no fused multiply-add), so the same bits as on any
    /// other CPU.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn shifted_avx2(&mut self, on: &Scope, n: usize, found: &mut (f64, u32)) {
        self.evaluate_any::<true>(on, WORK, n, found)
    }

    /// The gather, kernel and minimum, any CPU.
    #[inline(always)]
    fn evaluate_any<const SHIFTED: bool>(
        &mut self,
        on: &Scope,
        which: usize,
        n: usize,
        found: &mut (f64, u32),
    ) {
        let Scope { p, grid, probe } = *on;
        let mut from = 0;
        while from < n {
            let m = (n - from).min(BATCH);
            for k in 0..m {
                let j = self.lists[which][from + k];
                let pj = &p[j as usize];
                for a in 0..3 {
                    self.x[a][k] = pj.r[a];
                    self.v[a][k] = pj.v[a];
                }
                if SHIFTED {
                    let s = grid.shifts[self.code[from + k] as usize];
                    for a in 0..3 {
                        self.s[a][k] = s[a];
                    }
                }
                self.t[k] = pj.t;
                self.rad[k] = pj.rad();
            }
            self.earliest::<SHIFTED>(probe, which, from, m, found);
            from += m;
        }
    }

    /// Contact times of the `n` gathered candidates `lists[which][from..]` with
    /// `probe` (`+∞` for none), then the earliest, if before `found` (ties:
    /// the lower index), into `found`. The probe's own record, gathered with
    /// its cell, needs no test: the probe is at the present, so its
    /// displacement from itself is exactly zero, `b = 0`, and it never meets.
    #[inline(always)]
    fn earliest<const SHIFTED: bool>(
        &mut self,
        pr: &Probe,
        which: usize,
        from: usize,
        n: usize,
        found: &mut (f64, u32),
    ) {
        let (now, g) = (pr.now, pr.g);
        let [x0, x1, x2] = &self.x;
        let [v0, v1, v2] = &self.v;
        let [s0, s1, s2] = &self.s;
        let (t, rad) = (&self.t[..n], &self.rad[..n]);
        for (k, h) in self.hit[..n].iter_mut().enumerate() {
            let dt = now - t[k];
            let (mut y0, mut y1) = (x0[k] + v0[k] * dt, x1[k] + v1[k] * dt);
            let mut y2 = x2[k] + dt * (v2[k] - 0.5 * g * dt);
            if SHIFTED {
                (y0, y1, y2) = (y0 + s0[k], y1 + s1[k], y2 + s2[k]);
            }
            let dr = [y0 - pr.r[0], y1 - pr.r[1], y2 - pr.r[2]];
            let dv = [v0[k] - pr.v[0], v1[k] - pr.v[1], v2[k] - g * dt - pr.v[2]];
            let b = dot(dr, dv);
            let sig = pr.rad + rad[k];
            let c = dot(dr, dr) - sig * sig;
            let a = dot(dv, dv);
            let disc = b * b - a * c;
            let tau = if c <= 0.0 {
                0.0
            } else {
                c / (-b + disc.sqrt())
            };
            let meets = (b < 0.0) & ((c <= 0.0) | (disc >= 0.0));
            *h = if meets { now + tau } else { f64::INFINITY };
        }
        // The earliest time, then the lowest index that has it: two passes of
        // selects, where one pass with a branch per new best mispredicts.
        let hit = &self.hit[..n];
        let t = hit
            .iter()
            .fold(f64::INFINITY, |m, &h| if h < m { h } else { m });
        let j = hit
            .iter()
            .zip(&self.lists[which][from..from + n])
            .fold(NONE, |m, (&h, &j)| if h == t { m.min(j) } else { m });
        if t < found.0 || (t == found.0 && j < found.1) {
            *found = (t, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    /// The one-at-a-time test the kernel replaces: prune on the lower bound
    /// `c / (-2b)`, else the exact root; ties to the lower index.
    fn one_at_a_time(p: &[Particle], cands: &[(u32, [f64; 3])], pr: &Probe) -> (f64, u32) {
        let mut best = (f64::INFINITY, NONE);
        for &(j, s) in cands {
            let q = &p[j as usize];
            let dt = pr.now - q.t;
            let g = pr.g;
            let dr = [
                q.r[0] + q.v[0] * dt + s[0] - pr.r[0],
                q.r[1] + q.v[1] * dt + s[1] - pr.r[1],
                q.r[2] + dt * (q.v[2] - 0.5 * g * dt) + s[2] - pr.r[2],
            ];
            let dv = [
                q.v[0] - pr.v[0],
                q.v[1] - pr.v[1],
                q.v[2] - g * dt - pr.v[2],
            ];
            let b = dot(dr, dv);
            if b >= 0.0 {
                continue;
            }
            let sig = pr.rad + q.rad();
            let c = dot(dr, dr) - sig * sig;
            if c > 0.0 && c > 2.0 * (-b) * (best.0 - pr.now) {
                continue;
            }
            let tau = if c <= 0.0 {
                0.0
            } else {
                let disc = b * b - dot(dv, dv) * c;
                if disc < 0.0 {
                    continue;
                }
                c / (-b + disc.sqrt())
            };
            let t = pr.now + tau;
            if t < best.0 || (t == best.0 && j < best.1) {
                best = (t, j);
            }
        }
        best
    }

    #[test]
    fn kernel_matches_the_one_at_a_time_test_bit_for_bit() {
        // A periodic 3×3×3 grid of unit cells holding up to 190 particles, so
        // that one scan runs the kernel several times and crosses every seam.
        kernel_matches_one_at_a_time(true, 11);
    }

    #[test]
    fn kernel_without_seams_matches_the_one_at_a_time_test_bit_for_bit() {
        // The same grid walled: no cell lies across a seam, and the scan takes
        // the path without image shifts (on AVX2, the fused one).
        kernel_matches_one_at_a_time(false, 12);
    }

    #[test]
    fn a_kept_list_serves_the_scan_until_the_grid_changes() {
        // Particle 0 at the centre of a walled 3×3×3 grid, at rest; particle 1
        // in a corner cell, moving away; particle 2, added after the list is
        // kept, heading straight for particle 0.
        let mut grid = Grid::new([3; 3], [1.0; 3], [0.0; 3], [false; 3], [3.0; 3], 3);
        let at = |r: [f64; 3], v: [f64; 3]| Particle {
            r,
            v,
            t: 0.0,
            rad: 0.25,
            tag: 0,
        };
        let p = [
            at([1.5; 3], [0.0; 3]),
            at([0.5; 3], [-1.0; 3]),
            at([2.5, 1.5, 1.5], [-1.0, 0.0, 0.0]),
        ];
        grid.insert(0, [1; 3]);
        grid.insert(1, [0; 3]);
        let k = grid.index([1; 3]) as u32;
        let pr = Probe {
            r: p[0].r,
            v: p[0].v,
            rad: p[0].rad(),
            now: 0.0,
            g: 0.0,
        };
        let corner = [(grid.index([0; 3]) as u32, 13)];
        for avx2 in [false, Batch::new().avx2] {
            let mut batch = Batch::new();
            batch.avx2 = avx2;
            // Kept while the grid is unchanged: the list serves the scan.
            assert_eq!(batch.keep(0, &grid, grid.interior_cells(k)), &[1, 0]);
            assert_eq!(
                batch.scan_kept(0, &p, &grid, &pr, grid.interior_cells(k)),
                None
            );
            // Particle 2 arrives: the list no longer holds, and is not used.
            let mut g2 = grid.clone();
            g2.insert(2, [2, 1, 1]);
            let found = batch.scan_kept(0, &p, &g2, &pr, g2.interior_cells(k));
            assert_eq!(found, Some((0.5, 2)), "avx2 {avx2}");
            // A list kept for another particle neither serves particle 0's
            // scan nor displaces its list (the scan is told only the corner),
            // in either order.
            let mut batch = Batch::new();
            batch.avx2 = avx2;
            batch.keep(5, &g2, corner);
            batch.keep(0, &g2, g2.interior_cells(k));
            let found = batch.scan_kept(0, &p, &g2, &pr, corner);
            assert_eq!(found, Some((0.5, 2)), "avx2 {avx2}");
            batch.keep(5, &g2, corner);
            let found = batch.scan_kept(0, &p, &g2, &pr, corner);
            assert_eq!(found, Some((0.5, 2)), "avx2 {avx2}");
        }
    }

    fn kernel_matches_one_at_a_time(periodic: bool, seed: u64) {
        let mut rng = crate::seed::frozen::expanded(seed);
        for trial in 0..200 {
            let np = rng.random_range(2..190);
            let mut grid = Grid::new([3; 3], [1.0; 3], [0.0; 3], [periodic; 3], [3.0; 3], np);
            let mut p = Vec::with_capacity(np);
            for i in 0..np {
                let mut u = || rng.random::<f64>();
                let r = [3.0 * u(), 3.0 * u(), 3.0 * u()];
                let v = [u() - 0.5, u() - 0.5, u() - 0.5];
                // Some overlapping pairs (c ≤ 0) and some at other clocks.
                let t = if u() < 0.3 { 1.0 - 0.1 * u() } else { 1.0 };
                let rad = 0.05 + 0.2 * u() as f32;
                p.push(Particle {
                    r,
                    v,
                    t,
                    rad,
                    tag: 0,
                });
                let c = [r[0] as u32, r[1] as u32, r[2] as u32];
                grid.insert(i, c.map(|x| x.min(2)));
            }
            // The probe is at the present, as the engine's always is; its own
            // record is gathered with its cell and must never be found.
            let i = rng.random_range(0..np);
            p[i].t = 1.0;
            let g = if trial % 2 == 0 { 0.0 } else { 1.0 };
            let pr = Probe {
                r: p[i].r,
                v: p[i].v,
                rad: p[i].rad(),
                now: 1.0,
                g,
            };
            let mut cells = [(0, 0); 27];
            let m = grid.block(grid.coord[i], [-1; 3], [1; 3], &mut cells);
            let mut cands = Vec::new();
            for &(k, code) in &cells[..m] {
                grid.for_members(k as usize, |j| {
                    if j as usize != i {
                        cands.push((j, grid.shifts[code as usize]));
                    }
                });
            }
            let want = one_at_a_time(&p, &cands, &pr);
            // Both builds of the kernel, where the CPU has AVX2.
            let mut batch = Batch::new();
            let builds = if batch.avx2 {
                [false, true]
            } else {
                [false, false]
            };
            for avx2 in builds {
                batch.avx2 = avx2;
                let cells = cells[..m].iter().copied();
                let mut scan = |best| {
                    if periodic {
                        batch.scan::<true>(&p, &grid, &pr, cells.clone(), best)
                    } else {
                        assert!(cells.clone().all(|(_, code)| code == 13));
                        batch.scan::<false>(&p, &grid, &pr, cells.clone(), best)
                    }
                };
                match scan(f64::INFINITY) {
                    Some((t, j)) => assert_eq!((t.to_bits(), j), (want.0.to_bits(), want.1)),
                    None => assert_eq!(want.1, NONE, "trial {trial}"),
                }
                // A bound that is earlier than everything leaves nothing found.
                assert_eq!(scan(0.5), None);
            }
        }
    }
}
