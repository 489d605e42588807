//! Boundaries: landing on and taking off from the plate, crossing cell faces
//! (and periodic seams), and re-sorting storage by cell.

use super::{Engine, next_up};
use crate::edmd::calendar::{Calendar, Tournament};
use crate::edmd::particle::{Cold, EventKind, Held, Particle, Slot};
use crate::edmd::plate::Plate;
use crate::edmd::rules::Spin;

impl<S: Spin> Engine<S> {
    /// Put particle `i` (synced) on the plate: gap at the present exactly ≥ 0.
    pub(super) fn place_on_plate(&mut self, i: usize, pl: &Plate) {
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
    pub(super) fn take_off_time(&self, pl: &Plate, t: f64) -> f64 {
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

    pub(super) fn take_off(&mut self, i: usize) {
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

    pub(super) fn cross(&mut self, i: usize, axis: usize, dir: u8) {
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
    pub(super) fn sort_by_cell(&mut self) {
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
}
