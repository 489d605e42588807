//! Event calendars over one predicted event per particle.
//!
//! Each particle keeps only its earliest predicted event (Smallenburg 2022), so the
//! calendar holds exactly one time per particle and must support "change the time
//! of particle i" and "which particle has the earliest time". Two implementations:
//!
//! - [`Tournament`]: a complete binary tree over the particles (padded to a power
//!   of two); each internal node holds the winner (earliest) of its two children.
//!   An update replays the matches from the leaf towards the root and stops at
//!   the first node whose winner neither changed nor is the updated particle
//!   (its ancestors cannot change): at most `log2 P` comparisons, no allocation.
//! - [`IndexedHeap`]: a binary min-heap with a position index, for comparison.
//!
//! `benches/edmd.rs` (group `calendar`) times both on the same update pattern; the
//! engine uses the tournament tree, which was the faster (see the report).
//!
//! An eight-way tournament, each match reading one cache line of eight times,
//! was tried in the engine and dropped: for the gas of 4,000 (2.4e5 collisions)
//! its updates ran 2.20e8 instructions against the binary tree's 1.72e8, its
//! runner-up search 2.13e8 against 0.43e8, and the Bizon layer of 60,000 ran
//! at 0.85 of the binary tree's rate (one build after the other, five pairs).

/// The calendar interface the engine needs.
pub trait Calendar {
    /// A calendar for `n` particles, all at `+∞`.
    fn new(n: usize) -> Self;
    /// Set particle `i`'s next event time.
    fn set(&mut self, i: usize, t: f64);
    /// The particle with the earliest time and that time (ties: lowest index in
    /// tree order).
    fn min(&self) -> (usize, f64);
    /// Particle `i`'s time.
    fn time(&self, i: usize) -> f64;
}

/// The subtrees nearest the root that [`Tournament::runner_up`] searches. With
/// four, the settled Bizon b layer's next event was the runner-up found 86.6%
/// of the time; with seven the layer ran 1.021 and 1.057 times as fast (two
/// rounds of eight pairs, one build after the other on one core), the gas
/// 1.005. With seven and the pair event's partner passed over, the guess is
/// right for 98.2% of the layer's events (see the engine docs).
pub const RIVAL_SUBTREES: u32 = 7;

/// The levels above the leaf whose nodes [`Tournament::path`] gives.
const PATH_LEVELS: usize = 6;

/// Complete binary tournament tree.
#[derive(Clone, Debug)]
pub struct Tournament {
    p: usize,
    times: Vec<f64>,
    /// `winner[node]` for internal nodes `1..p`; leaves are implicit.
    winner: Vec<u32>,
}

impl Tournament {
    /// A tree over the given times, built bottom-up in O(n).
    pub fn from_times(t: &[f64]) -> Self {
        let p = t.len().max(2).next_power_of_two();
        let mut times = vec![f64::INFINITY; p];
        times[..t.len()].copy_from_slice(t);
        let mut winner = vec![0u32; p];
        // Build bottom-up.
        for node in (1..p).rev() {
            let (l, r) = (2 * node, 2 * node + 1);
            let wl = if l >= p { (l - p) as u32 } else { winner[l] };
            let wr = if r >= p { (r - p) as u32 } else { winner[r] };
            winner[node] = if times[wl as usize] <= times[wr as usize] {
                wl
            } else {
                wr
            };
        }
        Tournament { p, times, winner }
    }

    /// A particle with an early time other than the winner's and `skip`'s
    /// (`usize::MAX`: none): the earliest of the [`RIVAL_SUBTREES`] subtrees
    /// the winner beat nearest the root, most often the second earliest of
    /// all. Its event most often comes next, so the engine prefetches its
    /// records. A subtree that `skip` wins is searched without it.
    pub fn runner_up(&self, skip: usize) -> usize {
        let w = self.winner[1] as usize;
        let mut node = self.p + w;
        let mut best = (f64::INFINITY, w);
        let depth = self.p.trailing_zeros();
        // Only the subtrees beaten nearest the root: for times in no particular
        // order the runner-up lies in one of them with probability 127/128.
        node >>= depth.saturating_sub(RIVAL_SUBTREES);
        while node > 1 {
            let sib = node ^ 1;
            let s = self.winner_of(sib);
            let rival = if s == skip {
                self.earliest_without(sib, skip)
            } else {
                (self.times[s], s)
            };
            if rival.0 < best.0 {
                best = rival;
            }
            node >>= 1;
        }
        best.1
    }

    /// The particle that wins `node`: its own, at a leaf.
    #[inline(always)]
    fn winner_of(&self, node: usize) -> usize {
        if node >= self.p {
            node - self.p
        } else {
            self.winner[node] as usize
        }
    }

    /// The earliest particle under `top` other than `skip` (its winner), with
    /// its time: the earliest of the subtrees `skip` beat below `top` (`+∞`
    /// if `top` is its leaf).
    fn earliest_without(&self, top: usize, skip: usize) -> (f64, usize) {
        let mut node = self.p + skip;
        let mut best = (f64::INFINITY, skip);
        while node > top {
            let s = self.winner_of(node ^ 1);
            if self.times[s] < best.0 {
                best = (self.times[s], s);
            }
            node >>= 1;
        }
        best
    }

    /// The nodes an update of particle `i` replays first, nearest the leaf
    /// (the root's end of the path is shared by every update and stays cached).
    pub fn path(&self, i: usize) -> impl Iterator<Item = &u32> {
        (1..=PATH_LEVELS).filter_map(move |k| self.winner.get((self.p + i) >> k))
    }

    /// The times an update of particle `i` compares with first: those of the
    /// winners its path meets on the levels [`Tournament::path`] covers
    /// (read from those nodes, so best asked for once they have arrived).
    pub fn rivals(&self, i: usize) -> impl Iterator<Item = &f64> {
        // The leaf's own match, then one level above each node of the path.
        (1..=PATH_LEVELS + 1).filter_map(move |k| {
            let sib = ((self.p + i) >> (k - 1)) ^ 1;
            self.times.get(self.winner_of(sib))
        })
    }
}

impl Calendar for Tournament {
    fn new(n: usize) -> Self {
        Tournament::from_times(&vec![f64::INFINITY; n])
    }

    #[inline]
    fn set(&mut self, i: usize, t: f64) {
        self.times[i] = t;
        let p = self.p;
        let mut node = (p + i) >> 1;
        // Leaf level: children are leaves.
        let l = (node << 1) - p;
        let wl = l as u32;
        let wr = (l + 1) as u32;
        let mut w = if self.times[l] <= self.times[l + 1] {
            wl
        } else {
            wr
        };
        // A node whose winner is unchanged and is not `i` has unchanged
        // ancestors: stop there.
        while std::mem::replace(&mut self.winner[node], w) != w || w == i as u32 {
            node >>= 1;
            if node == 0 {
                break;
            }
            let a = self.winner[2 * node];
            let b = self.winner[2 * node + 1];
            w = if self.times[a as usize] <= self.times[b as usize] {
                a
            } else {
                b
            };
        }
    }

    #[inline]
    fn min(&self) -> (usize, f64) {
        let w = self.winner[1] as usize;
        (w, self.times[w])
    }

    #[inline]
    fn time(&self, i: usize) -> f64 {
        self.times[i]
    }
}

/// Binary min-heap with an index from particle to heap slot.
#[derive(Clone, Debug)]
pub struct IndexedHeap {
    heap: Vec<u32>,
    pos: Vec<u32>,
    times: Vec<f64>,
}

impl IndexedHeap {
    #[inline]
    fn less(&self, a: u32, b: u32) -> bool {
        let (ta, tb) = (self.times[a as usize], self.times[b as usize]);
        ta < tb || (ta == tb && a < b)
    }

    #[inline]
    fn swap(&mut self, i: usize, j: usize) {
        self.heap.swap(i, j);
        self.pos[self.heap[i] as usize] = i as u32;
        self.pos[self.heap[j] as usize] = j as u32;
    }

    fn sift_up(&mut self, mut k: usize) {
        while k > 0 {
            let parent = (k - 1) / 2;
            if self.less(self.heap[k], self.heap[parent]) {
                self.swap(k, parent);
                k = parent;
            } else {
                break;
            }
        }
    }

    fn sift_down(&mut self, mut k: usize) {
        let n = self.heap.len();
        loop {
            let l = 2 * k + 1;
            if l >= n {
                break;
            }
            let r = l + 1;
            let c = if r < n && self.less(self.heap[r], self.heap[l]) {
                r
            } else {
                l
            };
            if self.less(self.heap[c], self.heap[k]) {
                self.swap(c, k);
                k = c;
            } else {
                break;
            }
        }
    }
}

impl Calendar for IndexedHeap {
    fn new(n: usize) -> Self {
        IndexedHeap {
            heap: (0..n as u32).collect(),
            pos: (0..n as u32).collect(),
            times: vec![f64::INFINITY; n],
        }
    }

    #[inline]
    fn set(&mut self, i: usize, t: f64) {
        let old = self.times[i];
        self.times[i] = t;
        let k = self.pos[i] as usize;
        if t < old {
            self.sift_up(k);
        } else {
            self.sift_down(k);
        }
    }

    #[inline]
    fn min(&self) -> (usize, f64) {
        let w = self.heap[0] as usize;
        (w, self.times[w])
    }

    #[inline]
    fn time(&self, i: usize) -> f64 {
        self.times[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    fn check<C: Calendar>() {
        let n = 37;
        let mut c = C::new(n);
        let mut naive = vec![f64::INFINITY; n];
        let mut rng = crate::seed::frozen::expanded(5);
        for _ in 0..5000 {
            let i = rng.random_range(0..n);
            let t: f64 = rng.random();
            c.set(i, t);
            naive[i] = t;
            let (w, tw) = c.min();
            let tmin = naive.iter().cloned().fold(f64::INFINITY, f64::min);
            assert_eq!(tw, tmin);
            assert_eq!(naive[w], tmin);
        }
    }

    #[test]
    fn tournament_matches_naive_minimum() {
        check::<Tournament>();
    }

    #[test]
    fn runner_up_is_the_second_earliest_with_probability_127_in_128() {
        let mut rng = crate::seed::frozen::expanded(9);
        let second = |t: &[f64]| {
            let mut s = t.to_vec();
            s.sort_by(f64::total_cmp);
            s[1]
        };
        // Up to 128 leaves every beaten subtree is looked at: always exact.
        for n in [2, 3, 9, 16, 128] {
            for _ in 0..50 {
                let t: Vec<f64> = (0..n).map(|_| rng.random()).collect();
                let c = Tournament::from_times(&t);
                assert_eq!(t[c.runner_up(usize::MAX)], second(&t), "n = {n}");
            }
        }
        // 1,000 leaves: the seven subtrees nearest the root hold 1,016 of the
        // other 1,023 leaves (0.993); one sigma over 2,000 trials is 0.002.
        let trials = 2000;
        let mut hits = 0;
        for _ in 0..trials {
            let t: Vec<f64> = (0..1000).map(|_| rng.random()).collect();
            let c = Tournament::from_times(&t);
            let r = c.runner_up(usize::MAX);
            assert_ne!(r, c.min().0);
            hits += (t[r] == second(&t)) as usize;
        }
        let rate = hits as f64 / trials as f64;
        assert!((0.985..0.999).contains(&rate), "hit rate {rate}");
    }

    #[test]
    fn runner_up_passes_over_the_particle_it_is_told_to_skip() {
        let mut rng = crate::seed::frozen::expanded(10);
        // Up to 128 leaves every beaten subtree is looked at: with the second
        // earliest skipped, the third earliest, wherever the two lie.
        for n in [3, 9, 16, 100, 128] {
            for _ in 0..50 {
                let t: Vec<f64> = (0..n).map(|_| rng.random()).collect();
                let mut order: Vec<usize> = (0..n).collect();
                order.sort_by(|&a, &b| t[a].total_cmp(&t[b]));
                let c = Tournament::from_times(&t);
                assert_eq!(c.runner_up(order[1]), order[2], "n = {n}");
                // Skipping a particle that is not the runner-up changes nothing.
                assert_eq!(c.runner_up(order[n - 1]), order[1], "n = {n}");
            }
        }
    }

    #[test]
    fn tournament_built_from_times_equals_one_built_by_updates() {
        let t: Vec<f64> = (0..37).map(|i| ((i * 7919) % 37) as f64 + 0.5).collect();
        let built = Tournament::from_times(&t);
        let mut updated = Tournament::new(t.len());
        for (i, &x) in t.iter().enumerate() {
            updated.set(i, x);
        }
        assert_eq!(built.winner, updated.winner);
        assert_eq!(built.min(), (0, 0.5));
    }

    #[test]
    fn heap_matches_naive_minimum() {
        check::<IndexedHeap>();
    }
}
