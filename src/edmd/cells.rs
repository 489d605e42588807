//! Cell list in 3D covering the layer.
//!
//! Cells are at least one largest diameter wide on every axis, so a particle can
//! only touch particles in its own and the 26 neighbouring cells. Horizontal axes
//! are periodic or walled; the vertical axis is periodic (bulk gas tests) or
//! starts at the plate's lowest point `-A` with layers of height `h_z`. With a
//! plate, the lowest layer extends down to `-∞` and the highest up to `+∞`: a
//! particle that flies above the covered height stays in the top layer of its
//! column (still binned horizontally), so high flights cost no extra cells and
//! need no special case.
//!
//! Membership: each cell holds its first [`INLINE`] members in place, with
//! their count, in one 16-byte record ([`Cell`]); any further members go on
//! an intrusive doubly linked overflow list. A scan copies a cell's members
//! with one load and one store and advances by the count, so walking the 27
//! cells takes no branch on how full they are and no load that waits for the
//! one before (a linked list per cell cost a mispredicted loop exit in about
//! every other cell, and a chain of dependent loads). A cell of width `w` holds
//! at most 8 non-overlapping spheres of diameter `≥ w · √3 / 2` (one per octant),
//! and rarely more than 2; a settled Bizon layer has at most 4 in any cell and
//! 4 in 7 of its 51,000 occupied cells, so overflow is the exception. Insert
//! and remove stay O(1) with no allocation after construction. The order of
//! members within a cell changes as they come and go; nothing depends on it
//! (scans break ties by particle index).

/// Sentinel for "no particle".
pub const NONE: u32 = u32::MAX;

/// Members a cell holds in place.
pub const INLINE: usize = 3;

/// Flag in [`Cell::n`]: the cell has members on its overflow list (the top bit).
const OVERFLOW: u32 = 1 << 31;

/// Position of a particle on its cell's overflow list (in [`Grid::at`]).
const ON_LIST: u8 = INLINE as u8;

/// A cell's first members, `m[..count]`, and `n`: the count, with
/// the top bit set while the overflow list is not empty.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(16))]
pub struct Cell {
    /// The first `INLINE` members' indices (those past the count are unused).
    pub m: [u32; INLINE],
    /// The number of members, the top bit set while the overflow list is not empty.
    pub n: u32,
}

/// Whether any of the cells whose [`Cell::n`] words were or-ed into `flags`
/// has an overflow list.
#[inline(always)]
pub fn any_overflow(flags: u32) -> bool {
    flags & OVERFLOW != 0
}

impl Cell {
    const EMPTY: Cell = Cell {
        m: [NONE; INLINE],
        n: 0,
    };

    /// Members held in place.
    #[inline(always)]
    pub fn count(&self) -> usize {
        (self.n & !OVERFLOW) as usize
    }

    /// Whether further members are on the overflow list.
    #[inline(always)]
    pub fn overflows(&self) -> bool {
        any_overflow(self.n)
    }
}

/// The grid and its membership lists.
#[derive(Clone, Debug)]
pub struct Grid {
    /// Cells per axis.
    pub n: [usize; 3],
    /// Cell widths per axis.
    pub w: [f64; 3],
    /// Lower edge of cell 0 on each axis (`-A` vertically with a plate).
    pub lo: [f64; 3],
    /// Periodic axes.
    pub periodic: [bool; 3],
    /// Period of each periodic axis.
    pub len: [f64; 3],
    pub(crate) cells: Vec<Cell>,
    /// First member of each cell's overflow list.
    over: Vec<u32>,
    /// Overflow list links.
    next: Vec<u32>,
    prev: Vec<u32>,
    /// Each particle's place in its cell: `m[at]`, or [`ON_LIST`].
    at: Vec<u8>,
    /// Cell coordinates of each particle.
    pub(crate) coord: Vec<[u32; 3]>,
    /// Image shifts by code `(z · 3 + y) · 3 + x`, each axis code as from
    /// [`Grid::neighbour`] (code 13: no shift).
    pub shifts: [[f64; 3]; 27],
    /// Linear-index offsets (two's complement) of the 27 cells around an
    /// interior cell, in the order [`Grid::block`] visits them.
    offsets: [u32; 27],
    /// The same for the 9 cells of each face of the block, by `2 · axis +
    /// side` (side 1: the upper face).
    faces: [[u32; 9]; 6],
    /// Membership changes so far: a list of members taken at one version
    /// holds while the version is the same.
    version: u64,
}

/// Up to 27 cells: linear index and image-shift code (see [`Grid::shifts`]).
pub type Cells = [(u32, u8); 27];

impl Grid {
    /// A grid for `np` particles.
    pub fn new(
        n: [usize; 3],
        w: [f64; 3],
        lo: [f64; 3],
        periodic: [bool; 3],
        len: [f64; 3],
        np: usize,
    ) -> Self {
        let mut shifts = [[0.0; 3]; 27];
        for (code, s) in shifts.iter_mut().enumerate() {
            let axis_code = [code % 3, code / 3 % 3, code / 9];
            for axis in 0..3 {
                s[axis] = (axis_code[axis] as f64 - 1.0) * len[axis];
            }
        }
        let mut offsets = [0u32; 27];
        let (n0, n1) = (n[0] as i64, n[1] as i64);
        for (m, o) in offsets.iter_mut().enumerate() {
            let d = [m as i64 % 3 - 1, m as i64 / 3 % 3 - 1, m as i64 / 9 - 1];
            *o = ((d[2] * n1 + d[1]) * n0 + d[0]) as i32 as u32;
        }
        let mut faces = [[0u32; 9]; 6];
        for (f, face) in faces.iter_mut().enumerate() {
            let (axis, d) = (f / 2, if f % 2 == 1 { 2 } else { 0 });
            let on_face = (0..27).filter(|m| m / [1, 3, 9][axis] % 3 == d);
            for (o, m) in face.iter_mut().zip(on_face) {
                *o = offsets[m];
            }
        }
        Grid {
            shifts,
            offsets,
            faces,
            n,
            w,
            lo,
            periodic,
            len,
            cells: vec![Cell::EMPTY; n[0] * n[1] * n[2]],
            over: vec![NONE; n[0] * n[1] * n[2]],
            next: vec![NONE; np],
            prev: vec![NONE; np],
            at: vec![0; np],
            coord: vec![[0; 3]; np],
            version: 0,
        }
    }

    /// Membership changes so far (see the field).
    #[inline(always)]
    pub fn version(&self) -> u64 {
        self.version
    }

    /// Linear index of cell coordinates.
    #[inline(always)]
    pub fn index(&self, c: [u32; 3]) -> usize {
        (c[2] as usize * self.n[1] + c[1] as usize) * self.n[0] + c[0] as usize
    }

    /// Cell coordinate of `x` on `axis` (clamped into the grid).
    #[inline]
    pub fn coord_of(&self, axis: usize, x: f64) -> u32 {
        let k = ((x - self.lo[axis]) / self.w[axis]).floor();
        let max = (self.n[axis] - 1) as f64;
        k.clamp(0.0, max) as u32
    }

    /// Insert particle `i` into cell `c`.
    pub fn insert(&mut self, i: usize, c: [u32; 3]) {
        self.version += 1;
        let k = self.index(c);
        let cell = &mut self.cells[k];
        let m = cell.count();
        if m < INLINE {
            cell.m[m] = i as u32;
            cell.n += 1;
            self.at[i] = m as u8;
        } else {
            cell.n |= OVERFLOW;
            let h = self.over[k];
            self.next[i] = h;
            self.prev[i] = NONE;
            if h != NONE {
                self.prev[h as usize] = i as u32;
            }
            self.over[k] = i as u32;
            self.at[i] = ON_LIST;
        }
        self.coord[i] = c;
    }

    /// Remove particle `i` from its cell. A place freed in the cell's record
    /// goes to the last member held in place, and then to the first on the
    /// overflow list, so that overflow stays the exception.
    pub fn remove(&mut self, i: usize) {
        self.version += 1;
        let k = self.index(self.coord[i]);
        if self.at[i] == ON_LIST {
            self.unlink(k, i);
            return;
        }
        let cell = &mut self.cells[k];
        let last = cell.count() - 1;
        let moved = cell.m[last];
        cell.m[self.at[i] as usize] = moved;
        self.at[moved as usize] = self.at[i];
        cell.m[last] = NONE;
        cell.n -= 1;
        if cell.overflows() {
            let h = self.over[k] as usize;
            self.unlink(k, h);
            let cell = &mut self.cells[k];
            cell.m[last] = h as u32;
            cell.n += 1;
            self.at[h] = last as u8;
        }
    }

    /// Take particle `i` off cell `k`'s overflow list.
    fn unlink(&mut self, k: usize, i: usize) {
        let (p, nx) = (self.prev[i], self.next[i]);
        if p != NONE {
            self.next[p as usize] = nx;
        } else {
            self.over[k] = nx;
            if nx == NONE {
                self.cells[k].n &= !OVERFLOW;
            }
        }
        if nx != NONE {
            self.prev[nx as usize] = p;
        }
        self.next[i] = NONE;
        self.prev[i] = NONE;
    }

    /// Visit the members of cell `k` on its overflow list.
    #[inline]
    pub fn for_overflow(&self, k: usize, mut f: impl FnMut(u32)) {
        let mut j = self.over[k];
        while j != NONE {
            f(j);
            j = self.next[j as usize];
        }
    }

    /// Visit every member of cell `k`, in no particular order.
    #[inline]
    pub fn for_members(&self, k: usize, mut f: impl FnMut(u32)) {
        let cell = &self.cells[k];
        cell.m[..cell.count()].iter().for_each(|&j| f(j));
        if cell.overflows() {
            self.for_overflow(k, f);
        }
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.cells.len()
    }

    /// Empty every cell, then insert each particle `i` into cell `coord[i]`
    /// in index order.
    pub fn rebuild(&mut self, coord: &[[u32; 3]]) {
        self.cells.iter_mut().for_each(|c| *c = Cell::EMPTY);
        self.over.iter_mut().for_each(|h| *h = NONE);
        for (i, &c) in coord.iter().enumerate() {
            self.insert(i, c);
        }
    }

    /// Move particle `i` to cell `c`.
    #[inline]
    pub fn relocate(&mut self, i: usize, c: [u32; 3]) {
        self.remove(i);
        self.insert(i, c);
    }

    /// Neighbour coordinate along `axis` at offset `d ∈ {-1,0,1}` and the code
    /// of the image shift for positions found there (0: one period down, 1:
    /// none, 2: one period up), or `None` beyond a non-periodic edge.
    #[inline(always)]
    pub fn neighbour(&self, axis: usize, c: u32, d: i32) -> Option<(u32, u8)> {
        let n = self.n[axis] as i32;
        let k = c as i32 + d;
        if k < 0 {
            self.periodic[axis].then_some(((n - 1) as u32, 0))
        } else if k >= n {
            self.periodic[axis].then_some((0, 2))
        } else {
            Some((k as u32, 1))
        }
    }

    /// The cells at offsets `lo[a] ..= hi[a]` (each in `-1..=1`) from cell `c`
    /// along each axis that exist, into `out`; returns how many.
    #[inline(always)]
    pub fn block(&self, c: [u32; 3], lo: [i32; 3], hi: [i32; 3], out: &mut Cells) -> usize {
        let mut m = 0;
        for dz in lo[2]..=hi[2] {
            let Some((cz, sz)) = self.neighbour(2, c[2], dz) else {
                continue;
            };
            for dy in lo[1]..=hi[1] {
                let Some((cy, sy)) = self.neighbour(1, c[1], dy) else {
                    continue;
                };
                for dx in lo[0]..=hi[0] {
                    let Some((cx, sx)) = self.neighbour(0, c[0], dx) else {
                        continue;
                    };
                    out[m] = (self.index([cx, cy, cz]) as u32, (sz * 3 + sy) * 3 + sx);
                    m += 1;
                }
            }
        }
        m
    }

    /// The linear index of cell `c` if it is interior: away from every edge
    /// and seam, so that its 27 cells are at fixed offsets with no image shift.
    #[inline(always)]
    pub fn interior(&self, c: [u32; 3]) -> Option<u32> {
        (0..3)
            .all(|a| c[a] >= 1 && c[a] as usize + 1 < self.n[a])
            .then(|| self.index(c) as u32)
    }

    /// The 27 cells around the interior cell `k`, from the offset table.
    #[inline(always)]
    pub fn interior_cells(&self, k: u32) -> impl Iterator<Item = (u32, u8)> + Clone + '_ {
        self.offsets.iter().map(move |&o| (k.wrapping_add(o), 13))
    }

    /// The 9 cells of the upper (`side` 1) or lower face of the interior
    /// cell `k`'s block along `axis`, from the offset table.
    #[inline(always)]
    pub fn face_cells(
        &self,
        k: u32,
        axis: usize,
        side: u8,
    ) -> impl Iterator<Item = (u32, u8)> + Clone + '_ {
        self.faces[2 * axis + side as usize]
            .iter()
            .map(move |&o| (k.wrapping_add(o), 13))
    }

    /// The records of the interior cell `k`'s 27 cells, as the nine rows of
    /// three consecutive cells they lie in: the first and the last record of
    /// each row.
    #[inline(always)]
    pub fn rows(&self, k: u32) -> impl Iterator<Item = (&Cell, &Cell)> + '_ {
        self.offsets.chunks_exact(3).map(move |o| {
            let first = k.wrapping_add(o[0]) as usize;
            (&self.cells[first], &self.cells[first + 2])
        })
    }

    /// The (up to) 27 cells around cell `c`, into `out`; returns how many.
    #[inline(always)]
    pub fn around(&self, c: [u32; 3], out: &mut Cells) -> usize {
        match self.interior(c) {
            Some(k) => {
                for (slot, cell) in out.iter_mut().zip(self.interior_cells(k)) {
                    *slot = cell;
                }
                27
            }
            None => self.block(c, [-1; 3], [1; 3], out),
        }
    }

    /// Number of particles in the cell with linear index `k`.
    pub fn occupancy(&self, k: usize) -> usize {
        let mut count = 0;
        self.for_members(k, |_| count += 1);
        count
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn insert_remove_keeps_lists_consistent() {
        let mut g = Grid::new([3, 3, 3], [1.0; 3], [0.0; 3], [true; 3], [3.0; 3], 5);
        for i in 0..5 {
            g.insert(i, [1, 1, 1]);
        }
        assert_eq!(g.occupancy(g.index([1, 1, 1])), 5);
        g.relocate(2, [0, 0, 0]);
        g.remove(4);
        g.remove(0);
        assert_eq!(g.occupancy(g.index([1, 1, 1])), 2);
        assert_eq!(g.occupancy(g.index([0, 0, 0])), 1);
        assert_eq!(g.neighbour(0, 0, -1), Some((2, 0)));
        assert_eq!(g.neighbour(0, 2, 1), Some((0, 2)));
        assert_eq!(g.shifts[0], [-3.0, -3.0, -3.0]);
        assert_eq!(g.shifts[13], [0.0; 3]);
    }

    /// The members of cell `k`, sorted, and whether the record is consistent:
    /// `m[..count]` filled, the rest empty, overflow only behind a full record.
    fn members_checked(g: &Grid, k: usize) -> Vec<u32> {
        let cell = g.cells[k];
        let m = cell.count();
        assert!(m <= INLINE);
        assert!(cell.m[..m].iter().all(|&j| j != NONE));
        assert!(cell.m[m..].iter().all(|&j| j == NONE));
        let mut listed = 0;
        g.for_overflow(k, |_| listed += 1);
        assert_eq!(cell.overflows(), listed > 0);
        assert!(
            !cell.overflows() || m == INLINE,
            "overflow behind a free place"
        );
        let mut all = Vec::new();
        g.for_members(k, |j| all.push(j));
        all.sort_unstable();
        all
    }

    #[test]
    fn random_moves_keep_every_cell_exactly_its_members() {
        // Twelve particles in a 3×3×3 grid, moved at random, mostly into
        // two cells so that records fill and overflow lists grow and shrink;
        // checked against a plain list of which particle is where.
        use rand::RngExt;
        let mut rng = crate::seed::frozen::expanded(5);
        let np = 12;
        let mut g = Grid::new([3; 3], [1.0; 3], [0.0; 3], [true; 3], [3.0; 3], np);
        let pick = |rng: &mut rand_pcg::Pcg64| -> [u32; 3] {
            match rng.random_range(0..4) {
                0 => [1, 1, 1],
                1 => [2, 0, 1],
                _ => [0, 1, 2].map(|_| rng.random_range(0..3)),
            }
        };
        let mut at = Vec::new();
        for i in 0..np {
            let c = pick(&mut rng);
            g.insert(i, c);
            at.push(c);
        }
        let (mut deepest, mut emptied) = (0, false);
        for _ in 0..5000 {
            let i = rng.random_range(0..np);
            let c = pick(&mut rng);
            g.relocate(i, c);
            at[i] = c;
            for k in 0..g.cell_count() {
                let want: Vec<u32> = (0..np as u32)
                    .filter(|&j| g.index(at[j as usize]) == k)
                    .collect();
                assert_eq!(members_checked(&g, k), want);
                assert_eq!(g.occupancy(k), want.len());
                deepest = deepest.max(want.len());
                emptied |= want.len() == INLINE && !g.cells[k].overflows();
            }
        }
        assert!(
            deepest >= INLINE + 3 && emptied,
            "the moves never filled a cell"
        );
        g.rebuild(&at);
        for k in 0..g.cell_count() {
            let want: Vec<u32> = (0..np as u32)
                .filter(|&j| g.index(at[j as usize]) == k)
                .collect();
            assert_eq!(members_checked(&g, k), want);
        }
    }

    #[test]
    fn interior_table_matches_the_general_block() {
        let g = Grid::new(
            [5, 4, 6],
            [1.0; 3],
            [0.0; 3],
            [true, true, false],
            [5.0, 4.0, 0.0],
            1,
        );
        let (mut a, mut b) = ([(0, 0); 27], [(0, 0); 27]);
        for c in [[1, 1, 1], [3, 2, 4], [2, 1, 3]] {
            assert_eq!(g.around(c, &mut a), 27);
            assert_eq!(g.block(c, [-1; 3], [1; 3], &mut b), 27);
            assert_eq!(a, b);
        }
        // Edges: a walled bottom layer has 18 neighbours, a periodic seam 27.
        assert_eq!(g.around([0, 0, 0], &mut a), 18);
        assert!(a[..18].iter().any(|&(_, code)| code % 3 == 0));
        assert_eq!(g.around([4, 3, 2], &mut a), 27);
        assert_eq!(g.block([2, 2, 2], [1, -1, -1], [1, 1, 1], &mut b), 9);
        // The face tables: the layer of 9 cells on each side of each axis.
        let c = [2, 2, 3];
        let k = g.interior(c).unwrap();
        for axis in 0..3 {
            for side in 0..2u8 {
                let (mut lo, mut hi) = ([-1; 3], [1; 3]);
                let d = if side == 1 { 1 } else { -1 };
                (lo[axis], hi[axis]) = (d, d);
                assert_eq!(g.block(c, lo, hi, &mut b), 9);
                let face: Vec<_> = g.face_cells(k, axis, side).collect();
                assert_eq!(face, b[..9]);
            }
        }
    }
}
